#pragma once
// Atomic file output: a file is either absent, or complete. Writers produce a temporary file in
// the destination folder and rename it into place (rename(2) is atomic within one file system),
// so a reader never sees a half-written EXR, PNG or report, and a failed run leaves nothing behind
// (docs/design.md sec. 8, atomic outputs).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace logpsm {

// Owns a temporary file next to `path`, named ".<filename>.tmp-<pid>-<random>". The constructor
// creates it (empty, exclusively, so two writers never share one); write to temp() by any means,
// then commit(). If commit() is never reached (an exception, an early return), the destructor
// removes the temporary file and `path` is left untouched.
//
// commit() does not fsync: the guarantee is against readers and failed runs, not power loss.
class AtomicOutput {
 public:
  // Throws InputError naming `path` if the folder does not exist or is not writable.
  explicit AtomicOutput(std::filesystem::path path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&& other) noexcept;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp() const { return temp_; }
  bool committed() const { return committed_; }

  // Renames temp() to path(), replacing any existing file. Throws InputError naming path() if the
  // rename fails (the temporary file is then removed by the destructor), std::logic_error if
  // called twice.
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  bool committed_ = false;
  void discard() noexcept;
};

// Writes `text` to `path` through an AtomicOutput. Throws InputError naming the path on failure.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

// Stale temporaries: what a killed writer leaves. A file is one when its name is exactly
// ".<name>.tmp-<pid>-<number>" (the pattern above: <name> not empty, <pid> and <number> decimal)
// and no process <pid> exists any more (kill(pid, 0) fails with ESRCH); a live process's,
// this process's own and every other file are never touched.
//
// Removes the stale temporaries of these final files (".report.json.tmp-..." next to
// report.json); returns how many were removed. Errors are ignored (a leftover stays).
size_t remove_stale_temporaries(const std::vector<std::filesystem::path>& files);
// Removes every stale temporary in `folder` and its subfolders, whatever its <name> (for a
// folder the tool owns, such as a sweep's --out); returns how many were removed.
size_t remove_stale_temporaries_under(const std::filesystem::path& folder);
// True when `filename` has the temporary pattern; *name and *pid receive its parts.
bool parse_temporary_name(std::string_view filename, std::string* name = nullptr,
                          long* pid = nullptr);

}  // namespace logpsm
