#include "logpsm/sweep/csv.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace logpsm::sweep {

namespace fs = std::filesystem;

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return int(i);
  return -1;
}

size_t CsvTable::require(const std::string& name, const std::string& origin) const {
  const int c = column(name);
  if (c < 0) throw InputError(origin + ": no column '" + name + "'");
  return size_t(c);
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string csv_field(const std::string& text) {
  std::string s = text;
  for (char& c : s) {
    if (c == ',') c = ';';
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

std::string join_csv(const std::vector<std::string>& fields) {
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) line += ',';
    line += fields[i];
  }
  return line;
}

uint64_t csv_u64(const std::string& text, const std::string& origin) {
  uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
    throw InputError(origin + ": '" + text + "' is not a whole number");
  return v;
}

double csv_double(const std::string& text, const std::string& origin) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
    throw InputError(origin + ": '" + text + "' is not a number");
  return v;
}

namespace {

// The file's complete lines and the byte length they occupy (a trailing partial line excluded).
std::vector<std::string> complete_lines(const fs::path& path, size_t& complete_bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.filename().string() + ": cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::vector<std::string> lines;
  size_t start = 0;
  complete_bytes = 0;
  while (start < text.size()) {
    const size_t nl = text.find('\n', start);
    if (nl == std::string::npos) break;
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
    complete_bytes = start;
  }
  return lines;
}

CsvTable parse_lines(const std::vector<std::string>& lines, const std::string& origin,
                     const Schema* expected) {
  CsvTable t;
  size_t first = 0;
  for (; first < lines.size() && lines[first].starts_with('#'); ++first)
    if (first == 0) t.schema = parse_csv_schema_line(lines[first], origin);
  if (t.schema) {
    const Schema* known = expected ? expected : find_schema(t.schema->name);
    if (!known)
      throw InputError(origin + ": holds " + t.schema->name + ", a format logpsm does not write");
    check_schema(origin, *t.schema, *known);
  }
  if (first == lines.size()) return t;
  t.header = split_csv_line(lines[first]);
  for (size_t i = first + 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    std::vector<std::string> row = split_csv_line(lines[i]);
    if (row.size() != t.header.size())
      throw InputError(origin + ": line " + std::to_string(i + 1) + " has " +
                       std::to_string(row.size()) + " fields, the header " +
                       std::to_string(t.header.size()));
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

CsvTable read_csv(const fs::path& path, const Schema* expected) {
  size_t bytes = 0;
  return parse_lines(complete_lines(path, bytes), path.filename().string(), expected);
}

void check_csv_format(const fs::path& path, const Schema& expected) {
  std::ifstream f(path, std::ios::binary);
  std::string first;
  if (!f || !std::getline(f, first)) return;
  const std::string origin = path.filename().string();
  if (const auto found = parse_csv_schema_line(first, origin))
    check_schema(origin, *found, expected);
}

std::string csv_text(const Schema& schema, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string text = csv_schema_line(schema) + "\n" + join_csv(header) + "\n";
  for (const auto& r : rows) text += join_csv(r) + "\n";
  return text;
}

CsvTable CsvAppender::open(const fs::path& path, const Schema& schema,
                           const std::vector<std::string>& header) {
  path_ = path;
  columns_ = header.size();
  const std::string origin = path.filename().string();
  if (!fs::exists(path)) write_text_atomically(path, csv_text(schema, header, {}));
  size_t bytes = 0;
  const std::vector<std::string> lines = complete_lines(path, bytes);
  CsvTable table = parse_lines(lines, origin, &schema);
  if (table.header != header)
    throw InputError(origin + ": its columns differ from this version's (" +
                     std::to_string(table.header.size()) + " vs " + std::to_string(header.size()) +
                     "): write the sweep to a new --out folder");
  if (fs::file_size(path) != bytes) fs::resize_file(path, bytes);  // drop a partial last line
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0)
    throw InputError(origin + ": cannot be opened for appending: " + std::strerror(errno));
  return table;
}

void CsvAppender::append(const std::vector<std::string>& fields) {
  if (fields.size() != columns_)
    throw std::logic_error("CsvAppender: row of " + std::to_string(fields.size()) + " fields for " +
                           std::to_string(columns_) + " columns");
  const std::string line = join_csv(fields) + "\n";
  const std::lock_guard<std::mutex> lock(mutex_);
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw InputError(path_.filename().string() + ": write failed: " + std::strerror(errno));
    done += size_t(n);
  }
  ::fsync(fd_);
}

CsvAppender::~CsvAppender() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace logpsm::sweep
