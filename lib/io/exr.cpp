#include "logpsm/io/exr.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <cstdint>
#include <exception>
#include <set>

namespace logpsm {

void write_exr(const std::filesystem::path& path, int width, int height,
               std::span<const ExrChannel> channels) {
  const std::string file = path.string();
  if (width <= 0 || height <= 0) {
    throw file_error(file, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is not positive");
  }
  if (channels.empty()) throw file_error(file, "no channels to write");
  const size_t pixels = size_t(width) * size_t(height);
  std::set<std::string> names;
  for (const ExrChannel& channel : channels) {
    if (channel.name.empty()) throw file_error(file, "a channel has an empty name");
    if (!names.insert(channel.name).second) {
      throw file_error(file, "channel '" + channel.name + "' appears twice");
    }
    if (channel.data.size() != pixels) {
      throw file_error(file, "channel '" + channel.name + "' has " +
                                 std::to_string(channel.data.size()) + " values, expected " +
                                 std::to_string(width) + "x" + std::to_string(height) + " = " +
                                 std::to_string(pixels));
    }
  }

  AtomicOutput output(path);
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    for (const ExrChannel& channel : channels) {
      header.channels().insert(channel.name, Imf::Channel(Imf::FLOAT));
      // OpenEXR's Slice takes a char* for reading and writing alike; writePixels only reads.
      char* base = const_cast<char*>(reinterpret_cast<const char*>(channel.data.data()));
      frame.insert(channel.name,
                   Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(width)));
    }
    Imf::OutputFile exr(output.temp().c_str(), header);
    exr.setFrameBuffer(frame);
    exr.writePixels(height);
  } catch (const std::exception& e) {
    throw file_error(file, std::string("cannot write EXR: ") + e.what());
  }
  output.commit();
}

std::vector<ExrChannel> read_exr(const std::filesystem::path& path, int& width, int& height) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw file_error(file, "no such file");
  try {
    Imf::InputFile exr(file.c_str());
    const Imath::Box2i window = exr.header().dataWindow();
    const int64_t w = int64_t(window.max.x) - window.min.x + 1;
    const int64_t h = int64_t(window.max.y) - window.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > (int64_t(1) << 31)) {
      throw file_error(file, "data window of " + std::to_string(w) + "x" + std::to_string(h) +
                                 " pixels is empty or too large");
    }
    std::vector<ExrChannel> channels;
    for (auto it = exr.header().channels().begin(); it != exr.header().channels().end(); ++it) {
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1) {
        throw file_error(
            file, std::string("channel '") + it.name() + "' is subsampled, which is not supported");
      }
      channels.push_back({it.name(), std::vector<float>(size_t(w * h))});
    }
    Imf::FrameBuffer frame;
    for (ExrChannel& channel : channels) {
      // Slice::Make handles a data window that does not start at (0, 0).
      frame.insert(channel.name, Imf::Slice::Make(Imf::FLOAT, channel.data.data(), window));
    }
    exr.setFrameBuffer(frame);
    exr.readPixels(window.min.y, window.max.y);
    width = int(w);
    height = int(h);
    return channels;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw file_error(file, std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace logpsm
