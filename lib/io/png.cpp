#include "io/png.h"

#include "core/error.h"
#include "io/atomic_file.h"

// Debian's libstb ships the implementation compiled (libstb.so): include the declarations only.
#include <stb/stb_image_write.h>

#include <string>

namespace logpsm {

void write_png_rgb(const std::filesystem::path& path, int width, int height,
                   std::span<const uint8_t> rgb) {
  const std::string file = path.string();
  // stb takes the row stride as an int, so keep every size well inside int range.
  if (width <= 0 || height <= 0 || width > (1 << 15) || height > (1 << 15)) {
    throw file_error(file, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is not in 1..32768");
  }
  const size_t expected = size_t(width) * size_t(height) * 3;
  if (rgb.size() != expected) {
    throw file_error(file, "RGB buffer has " + std::to_string(rgb.size()) + " bytes, expected " +
                               std::to_string(width) + "x" + std::to_string(height) +
                               "x3 = " + std::to_string(expected));
  }
  AtomicOutput output(path);
  if (stbi_write_png(output.temp().c_str(), width, height, 3, rgb.data(), width * 3) == 0) {
    throw file_error(file, "cannot write PNG (disk full or not writable?)");
  }
  output.commit();
}

}  // namespace logpsm
