#include "logpsm/io/png.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"

#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace logpsm {

namespace {

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

// A chunk: length, type, data, CRC-32 of type and data (PNG spec, sec. 5.3).
void put_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t size) {
  put_u32(out, uint32_t(size));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (size) out.insert(out.end(), data, data + size);
  put_u32(out, uint32_t(crc32(crc32(0L, Z_NULL, 0), out.data() + start, uInt(size + 4))));
}

// The image data: the filtered scanlines as one zlib stream, in IDAT chunks of at most 1 MiB.
// Every row but the first is filtered with Up (the byte above subtracted, filter type 2): plots
// and previews are mostly runs of flat colour, which Up turns into runs of zeros, and Z_RLE
// deflates runs several times faster than the default strategy's string matching (on the plots,
// also smaller than the stb writer used before).
void put_image_data(std::vector<uint8_t>& png, int width, int height, std::span<const uint8_t> rgb,
                    const std::string& file) {
  const size_t stride = size_t(width) * 3;
  z_stream z{};
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK)
    throw file_error(file, "cannot write PNG: zlib failed to initialise");
  const std::unique_ptr<z_stream, int (*)(z_stream*)> end(&z, deflateEnd);
  std::vector<uint8_t> line(stride + 1), chunk(size_t(1) << 20);
  z.next_out = chunk.data();
  z.avail_out = uInt(chunk.size());
  auto flush_chunk = [&] {
    put_chunk(png, "IDAT", chunk.data(), chunk.size() - z.avail_out);
    z.next_out = chunk.data();
    z.avail_out = uInt(chunk.size());
  };
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = rgb.data() + size_t(y) * stride;
    if (y == 0) {
      line[0] = 0;  // None
      std::memcpy(line.data() + 1, row, stride);
    } else {
      line[0] = 2;  // Up
      const uint8_t* above = row - stride;
      for (size_t x = 0; x < stride; ++x) line[x + 1] = uint8_t(row[x] - above[x]);
    }
    z.next_in = line.data();
    z.avail_in = uInt(line.size());
    const bool last = y + 1 == height;
    while (true) {
      const int status = deflate(&z, last ? Z_FINISH : Z_NO_FLUSH);
      if (status == Z_STREAM_ERROR) throw file_error(file, "cannot write PNG: zlib failed");
      if (status == Z_STREAM_END) break;
      if (z.avail_out == 0) {
        flush_chunk();
        continue;
      }
      if (!last && z.avail_in == 0) break;
    }
  }
  if (z.avail_out < chunk.size()) flush_chunk();
}

}  // namespace

void write_png_rgb(const std::filesystem::path& path, int width, int height,
                   std::span<const uint8_t> rgb) {
  const std::string file = path.string();
  // zlib takes a row's size as a 32-bit unsigned: keep every size well inside that range.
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
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> header;
  put_u32(header, uint32_t(width));
  put_u32(header, uint32_t(height));
  // 8 bits per sample, colour type 2 (RGB), deflate, adaptive filtering, no interlace.
  header.insert(header.end(), {8, 2, 0, 0, 0});
  put_chunk(png, "IHDR", header.data(), header.size());
  put_image_data(png, width, height, rgb, file);
  put_chunk(png, "IEND", nullptr, 0);

  AtomicOutput output(path);
  std::FILE* f = std::fopen(output.temp().c_str(), "wb");
  const bool written = f && std::fwrite(png.data(), 1, png.size(), f) == png.size();
  if ((f && std::fclose(f) != 0) || !written) {
    throw file_error(file, "cannot write PNG (disk full or not writable?)");
  }
  output.commit();
}

}  // namespace logpsm
