#pragma once
// Multi-channel float images in OpenEXR (docs/design.md sec. 7): one file per frame with channels
// such as "lit.sm", "lit.truth", "m_a", "depth.eye". Channels are 32-bit FLOAT (not HALF: eye
// depths and error factors need the precision) and round-trip bit-exactly, inf and NaN included.
// Dotted names form EXR layers in viewers ("lit.sm" and "lit.truth" are layer "lit").
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace logpsm {

// One channel, row-major, row 0 at the top of the image (the EXR and PNG convention, and the
// pixel order of truth::EyeHits), data.size() == width * height.
struct ExrChannel {
  std::string name;
  std::vector<float> data;
};

// Writes the channels losslessly (ZIP) through an AtomicOutput. Throws InputError if width or
// height is not positive, a channel's size is not width * height, a name is empty or repeated,
// or the file cannot be written.
void write_exr(const std::filesystem::path& path, int width, int height,
               std::span<const ExrChannel> channels);

// Reads every channel as FLOAT (HALF and UINT channels are converted by OpenEXR), in the file's
// order, which OpenEXR keeps alphabetical. Throws InputError naming the file if it is missing or
// not a readable scan-line EXR.
std::vector<ExrChannel> read_exr(const std::filesystem::path& path, int& width, int& height);

}  // namespace logpsm
