#include "io/atomic_file.h"

#include "core/error.h"

#include <fcntl.h>
#include <unistd.h>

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

}  // namespace logpsm
