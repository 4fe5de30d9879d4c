#pragma once
// Errors at the library boundary. apps/ turns InputError into exit status 2 and anything else
// into exit status 1 (see README "Exit statuses").
#include <stdexcept>
#include <string>

namespace logpsm {

// The user's input is at fault (malformed file, bad flag value, absurd size): the message says
// what is wrong and, where it can, how to fix it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Prefixes a message with the file it concerns: "scene.gltf: accessor 3 ...".
inline InputError file_error(const std::string& file, const std::string& what) {
  return InputError(file + ": " + what);
}

}  // namespace logpsm
