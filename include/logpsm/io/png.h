#pragma once
// PNG previews (docs/design.md sec. 7). The colour maps that fill them live in colour_map.h,
// included here so that one include gives a preview writer everything it needs.
#include "logpsm/io/colour_map.h"

#include <cstdint>
#include <filesystem>
#include <span>

namespace logpsm {

// Writes an 8-bit RGB image, row-major, row 0 at the top, through an AtomicOutput.
// Throws InputError if the size is not positive, rgb.size() != w * h * 3, or writing fails.
void write_png_rgb(const std::filesystem::path& path, int width, int height,
                   std::span<const uint8_t> rgb);

}  // namespace logpsm
