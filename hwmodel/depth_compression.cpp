// The compressor registry and the per-map report (depth_compression.h).
#include "logpsm/hw/depth_compression.h"
#include "logpsm/core/error.h"

#include "logpsm/hw/raster.h"
#include "logpsm/hw/trace.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

namespace logpsm::hw {

std::unique_ptr<DepthCompressor> make_depth_compressor(DepthCompressionMode mode) {
  switch (mode) {
    case DepthCompressionMode::raw:
      return make_raw_compressor();
    case DepthCompressionMode::plane_st:
      return make_plane_compressor(false);
    case DepthCompressionMode::plane_sy:
      return make_plane_compressor(true);
    case DepthCompressionMode::ddpcm:
      return make_ddpcm_compressor();
  }
  throw InputError("depth compression: unknown mode");
}

const CompressionModeStats* CompressionReport::find(const std::string& mode) const {
  for (const CompressionModeStats& m : modes) {
    if (m.mode == mode) return &m;
  }
  return nullptr;
}
namespace {
// A mode name of the report is a DepthCompressorKind's; any other name is a caller's typo, and
// an error rather than a ratio of 1.
void check_mode_name(const std::string& mode) {
  std::string names;
  for (const DepthCompressorKind kind :
       {DepthCompressorKind::raw, DepthCompressorKind::plane_st, DepthCompressorKind::plane_sy,
        DepthCompressorKind::ddpcm, DepthCompressorKind::linear_gpu,
        DepthCompressorKind::warp_aware}) {
    if (mode == to_string(kind)) return;
    names += std::string(names.empty() ? "" : ", ") + to_string(kind);
  }
  throw InputError("compression report: no mode " + mode + " (modes: " + names + ")");
}
}  // namespace

double CompressionReport::ratio(DepthCompressorKind mode) const {
  return ratio(std::string(to_string(mode)));
}
double CompressionReport::fraction_compressed(DepthCompressorKind mode) const {
  return fraction_compressed(std::string(to_string(mode)));
}
double CompressionReport::ratio(const std::string& mode) const {
  check_mode_name(mode);
  const CompressionModeStats* m = find(mode);
  return m == nullptr || m->bits == 0 ? 1.0 : double(raw_bits) / double(m->bits);
}
double CompressionReport::fraction_compressed(const std::string& mode) const {
  check_mode_name(mode);
  const CompressionModeStats* m = find(mode);
  const uint64_t written = tiles - tiles_cleared;
  return m == nullptr || written == 0 ? 0.0 : double(m->tiles_compressed) / double(written);
}

uint32_t stored_tile_bytes(uint64_t chosen_bits, uint64_t raw_bits, int width, int height,
                           int burst_bytes) {
  // Stored in whole bursts: ceil(bits / (8 burst)) bursts. Raw tiles are stored at 4 bytes per
  // texel (D24X8 / D32 layout), so raw = n^2 4 bytes whatever depth_bits is.
  const uint64_t burst_bits = uint64_t(burst_bytes) * 8;
  const uint64_t raw_bytes = uint64_t(width) * uint64_t(height) * 4;
  const uint64_t stored = chosen_bits >= raw_bits
                              ? raw_bytes
                              : (chosen_bits + burst_bits - 1) / burst_bits * uint64_t(burst_bytes);
  return uint32_t(std::min(stored, raw_bytes));
}

StoredTileSizer::StoredTileSizer(DepthCompressorKind kind, int burst_bytes)
    : kind_(kind), burst_bytes_(burst_bytes) {
  if (burst_bytes < 1) throw InputError("depth compression: burst_bytes must be >= 1");
  for (DepthCompressionMode m : kDepthCompressionModes)
    compressors_.push_back(make_depth_compressor(m));
}

uint32_t StoredTileSizer::bytes(const DepthTile& tile) const {
  bool cleared = true;
  for (int j = 0; j < tile.height && cleared; ++j) {
    for (int i = 0; i < tile.width && cleared; ++i) cleared = tile.at(i, j) == tile.clear_value;
  }
  if (cleared) return 0;
  // Only the modes the kind combines are encoded (indices of kDepthCompressionModes).
  const auto bits = [&](int mode) { return compressors_[size_t(mode)]->encode(tile).bits; };
  const uint64_t raw = tile.raw_bits();
  uint64_t chosen = raw;
  switch (kind_) {
    case DepthCompressorKind::raw:
      break;
    case DepthCompressorKind::plane_st:
      chosen = bits(1);
      break;
    case DepthCompressorKind::plane_sy:
      chosen = bits(2);
      break;
    case DepthCompressorKind::ddpcm:
      chosen = bits(3);
      break;
    case DepthCompressorKind::linear_gpu:
      chosen = std::min(bits(1), bits(3));
      break;
    case DepthCompressorKind::warp_aware:
      chosen = std::min(bits(2), bits(3));
      break;
  }
  return stored_tile_bytes(chosen, raw, tile.width, tile.height, burst_bytes_);
}

CompressionReport compress_depth_map(const ShadowMapRasterizer& raster, int tile_size,
                                     DepthCompressorKind memory_compressor, int burst_bytes,
                                     std::vector<uint32_t>* tile_bytes) {
  if (tile_size < 1 || burst_bytes < 1) {
    throw InputError("depth compression: tile_size and burst_bytes must be >= 1");
  }
  const DepthMap& map = raster.depth();
  const RasterTrace* trace = raster.trace();
  DepthTile base_tile;
  base_tile.depth = map.texels.data();
  base_tile.writer = trace != nullptr ? trace->writer.data() : nullptr;
  base_tile.stride = map.width;
  if (trace != nullptr) base_tile.planes = trace->planes;
  base_tile.rows = raster.row_positions().data();
  base_tile.clear_value = map.max_value();
  base_tile.depth_max = double(map.max_value());
  base_tile.depth_bits = map.depth_bits;

  const int modes = int(std::size(kDepthCompressionModes));
  CompressionReport report;
  report.tile_size = tile_size;
  for (DepthCompressionMode m : kDepthCompressionModes)
    report.modes.push_back({make_depth_compressor(m)->name(), 0, 0});
  report.modes.push_back({"linear_gpu", 0, 0});  // plane_st or ddpcm, whichever is smaller
  report.modes.push_back({"warp_aware", 0, 0});  // plane_sy or ddpcm
  const int tiles_x = (map.width + tile_size - 1) / tile_size;
  const int tiles_y = (map.height + tile_size - 1) / tile_size;
  report.tiles = uint64_t(tiles_x) * uint64_t(tiles_y);
  if (tile_bytes != nullptr) tile_bytes->assign(size_t(report.tiles), 0);

  // Tile rows are independent: each worker encodes whole rows with its own compressors into
  // its own counts, summed afterwards (integer sums, so the report does not depend on the split).
  struct Partial {
    std::vector<std::unique_ptr<DepthCompressor>> compressors;
    CompressionReport report;
  };
  const auto fresh = [&] {
    Partial p;
    for (DepthCompressionMode m : kDepthCompressionModes)
      p.compressors.push_back(make_depth_compressor(m));
    p.report.modes = report.modes;
    for (CompressionModeStats& m : p.report.modes) m.bits = m.tiles_compressed = 0;
    return p;
  };
  tbb::enumerable_thread_specific<Partial> partials(fresh);
  tbb::parallel_for(0, tiles_y, [&](int ty) {
    Partial& part = partials.local();
    CompressionReport& out = part.report;
    DepthTile tile = base_tile;
    std::vector<uint64_t> bits(static_cast<size_t>(modes));
    std::vector<bool> ok(static_cast<size_t>(modes));
    for (int tx = 0; tx < tiles_x; ++tx) {
      tile.x0 = tx * tile_size;
      tile.y0 = ty * tile_size;
      tile.width = std::min(tile_size, map.width - tile.x0);
      tile.height = std::min(tile_size, map.height - tile.y0);
      bool cleared = true;
      for (int j = 0; j < tile.height && cleared; ++j) {
        for (int i = 0; i < tile.width && cleared; ++i) cleared = tile.at(i, j) == tile.clear_value;
      }
      if (cleared) {
        ++out.tiles_cleared;
        continue;
      }
      out.raw_bits += tile.raw_bits();
      for (int m = 0; m < modes; ++m) {
        const EncodedTile e = part.compressors[size_t(m)]->encode(tile);
        bits[size_t(m)] = e.bits;
        ok[size_t(m)] = e.compressed;
        out.modes[size_t(m)].bits += e.bits;
        out.modes[size_t(m)].tiles_compressed += e.compressed ? 1 : 0;
      }
      // Combinations: per tile the smaller of a plane mode and ddpcm (indices as in
      // kDepthCompressionModes: 0 raw, 1 plane_st, 2 plane_sy, 3 ddpcm).
      const uint64_t linear_gpu = std::min(bits[1], bits[3]);
      const uint64_t warp_aware = std::min(bits[2], bits[3]);
      out.modes[size_t(modes)].bits += linear_gpu;
      out.modes[size_t(modes)].tiles_compressed += (ok[1] || ok[3]) ? 1 : 0;
      out.modes[size_t(modes) + 1].bits += warp_aware;
      out.modes[size_t(modes) + 1].tiles_compressed += (ok[2] || ok[3]) ? 1 : 0;
      if (tile_bytes != nullptr) {
        uint64_t chosen = bits[0];
        switch (memory_compressor) {
          case DepthCompressorKind::raw:
            chosen = bits[0];
            break;
          case DepthCompressorKind::plane_st:
            chosen = bits[1];
            break;
          case DepthCompressorKind::plane_sy:
            chosen = bits[2];
            break;
          case DepthCompressorKind::ddpcm:
            chosen = bits[3];
            break;
          case DepthCompressorKind::linear_gpu:
            chosen = linear_gpu;
            break;
          case DepthCompressorKind::warp_aware:
            chosen = warp_aware;
            break;
        }
        (*tile_bytes)[size_t(ty) * size_t(tiles_x) + size_t(tx)] =
            stored_tile_bytes(chosen, bits[0], tile.width, tile.height, burst_bytes);
      }
    }
  });
  for (const Partial& p : partials) {
    report.tiles_cleared += p.report.tiles_cleared;
    report.raw_bits += p.report.raw_bits;
    for (size_t m = 0; m < report.modes.size(); ++m) {
      report.modes[m].bits += p.report.modes[m].bits;
      report.modes[m].tiles_compressed += p.report.modes[m].tiles_compressed;
    }
  }
  return report;
}

}  // namespace logpsm::hw
