#include "logpsm/io/atomic_file.h"

#include "logpsm/core/error.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace logpsm {

namespace {

// Temporary names carry the pid (to tell whose leftovers they are after a crash) and a random
// number rather than a process-wide counter, so no mutable global state is needed; O_EXCL makes a
// collision an error we retry instead of two writers sharing one file.
std::filesystem::path create_temp_file(const std::filesystem::path& path) {
  const std::filesystem::path folder =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::random_device entropy;
  int last_errno = 0;
  for (int attempt = 0; attempt < 16; ++attempt) {
    // Appended piecewise: GCC 12 gives a false -Wrestrict for "." + std::string&&.
    std::string name = ".";
    name += path.filename().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    name += "-";
    name += std::to_string(entropy());
    std::filesystem::path candidate = folder / name;
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      return candidate;
    }
    last_errno = errno;
    if (last_errno != EEXIST) break;
  }
  throw file_error(path.string(), std::string("cannot create a temporary file in '") +
                                      folder.string() + "': " + std::strerror(last_errno) +
                                      " (does the folder exist and is it writable?)");
}

}  // namespace

AtomicOutput::AtomicOutput(std::filesystem::path path)
    : path_(std::move(path)), temp_(create_temp_file(path_)) {}

AtomicOutput::~AtomicOutput() {
  discard();
}

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : path_(std::move(other.path_)),
      temp_(std::exchange(other.temp_, {})),
      committed_(other.committed_) {}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& other) noexcept {
  if (this != &other) {
    discard();
    path_ = std::move(other.path_);
    temp_ = std::exchange(other.temp_, {});
    committed_ = other.committed_;
  }
  return *this;
}

void AtomicOutput::discard() noexcept {
  if (!committed_ && !temp_.empty()) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
  temp_.clear();
}

void AtomicOutput::commit() {
  if (committed_) throw std::logic_error("AtomicOutput::commit called twice for " + path_.string());
  if (temp_.empty()) throw std::logic_error("AtomicOutput::commit on a moved-from object");
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    throw file_error(path_.string(), std::string("cannot move the finished file into place: ") +
                                         std::strerror(error));
  }
  committed_ = true;
}

void write_text_atomically(const std::filesystem::path& path, std::string_view text) {
  AtomicOutput output(path);
  {
    std::ofstream stream(output.temp(), std::ios::binary | std::ios::trunc);
    stream.write(text.data(), static_cast<std::streamsize>(text.size()));
    stream.close();
    if (!stream) throw file_error(path.string(), "cannot write (disk full or not writable?)");
  }
  output.commit();
}

namespace {

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

// The writer of a temporary is gone: no such process (EPERM means one exists, not ours).
bool writer_gone(long pid) {
  if (pid <= 0 || pid == long(::getpid())) return false;
  return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

bool remove_if_stale(const std::filesystem::path& file) {
  long pid = 0;
  if (!parse_temporary_name(file.filename().string(), nullptr, &pid) || !writer_gone(pid))
    return false;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(file, ec)) || ec)
    return false;
  return std::filesystem::remove(file, ec) && !ec;
}

}  // namespace

bool parse_temporary_name(std::string_view filename, std::string* name, long* pid) {
  if (filename.size() < 2 || filename.front() != '.') return false;
  const size_t dash = filename.rfind('-');
  if (dash == std::string_view::npos || !all_digits(filename.substr(dash + 1))) return false;
  const std::string_view head = filename.substr(0, dash);  // ".<name>.tmp-<pid>"
  const size_t tmp = head.rfind(".tmp-");
  if (tmp == std::string_view::npos || tmp < 2) return false;
  const std::string_view pid_text = head.substr(tmp + 5);
  if (!all_digits(pid_text) || pid_text.size() > 9) return false;
  if (name) *name = std::string(head.substr(1, tmp - 1));
  if (pid) *pid = std::stol(std::string(pid_text));
  return true;
}

size_t remove_stale_temporaries(const std::vector<std::filesystem::path>& files) {
  size_t removed = 0;
  for (const std::filesystem::path& file : files) {
    const std::filesystem::path folder =
        file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
    const std::string final_name = file.filename().string();
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
         it.increment(ec)) {
      std::string name;
      if (!parse_temporary_name(it->path().filename().string(), &name) || name != final_name)
        continue;
      removed += remove_if_stale(it->path());
    }
  }
  return removed;
}

size_t remove_stale_temporaries_under(const std::filesystem::path& folder) {
  size_t removed = 0;
  std::error_code ec;
  std::vector<std::filesystem::path> stale;
  for (std::filesystem::recursive_directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (parse_temporary_name(it->path().filename().string())) stale.push_back(it->path());
  }
  for (const std::filesystem::path& file : stale) removed += remove_if_stale(file);
  return removed;
}

}  // namespace logpsm
