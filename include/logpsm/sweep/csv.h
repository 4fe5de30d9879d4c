#pragma once
// Plain CSV as the sweep writes it: a format line ("# schema=logpsm.runs version=1 tool=...",
// core/schema.h), one header line, comma separated, no quoting (writers keep commas and newlines
// out of fields, csv_field()), '\n' line ends.
#include "logpsm/core/schema.h"

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::sweep {

struct CsvTable {
  std::optional<FoundSchema> schema;  // the format line; none in a file written before them
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Index of a column; -1 when absent.
  int column(const std::string& name) const;
  // The column's index; InputError naming `origin` when absent.
  size_t require(const std::string& name, const std::string& origin) const;
};

std::vector<std::string> split_csv_line(const std::string& line);
// Replaces commas, CR and LF with ';' and ' ' so that free text fits in one field.
std::string csv_field(const std::string& text);
std::string join_csv(const std::vector<std::string>& fields);
// A whole field as a number; InputError naming `origin` and the text otherwise (a hand-edited
// or foreign CSV is bad input, not a bug).
uint64_t csv_u64(const std::string& text, const std::string& origin);
double csv_double(const std::string& text, const std::string& origin);

// Reads a whole file. A last line without '\n' (an interrupted append) is ignored; a complete
// line with the wrong number of fields is an InputError naming the file and the line. Lines
// starting with '#' before the header are comments; the first may be the format line, which is
// checked against `expected` when given (check_schema), else against the format of that name
// logpsm writes (a newer version or an unknown format is refused).
CsvTable read_csv(const std::filesystem::path& path, const Schema* expected = nullptr);
// Checks only the format line of `path` (check_schema; nothing when the file does not exist or
// has no format line), so that a resume can refuse a file before it writes anything.
void check_csv_format(const std::filesystem::path& path, const Schema& expected);
// A whole CSV file's text: the format line, the header and the rows.
std::string csv_text(const Schema& schema, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows);

// An append-only CSV that survives being killed: each row is one write(2) of a complete line
// followed by fsync, so after a crash the file holds whole rows plus at most one partial line,
// which open() cuts off. Thread-safe appends.
class CsvAppender {
 public:
  // Creates the file with the format line of `schema` and `header` if it does not exist
  // (atomically: a reader never sees a file without its header), otherwise checks its format
  // (check_schema; a file without a format line is taken as version 1) and that its header
  // equals `header` (InputError naming the file otherwise) and truncates a partial last line.
  // Returns the rows already there. The format line of an existing file is kept: it names the
  // logpsm that created the file.
  CsvTable open(const std::filesystem::path& path, const Schema& schema,
                const std::vector<std::string>& header);
  void append(const std::vector<std::string>& fields);
  ~CsvAppender();
  CsvAppender() = default;
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;

 private:
  std::filesystem::path path_;
  size_t columns_ = 0;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace logpsm::sweep
