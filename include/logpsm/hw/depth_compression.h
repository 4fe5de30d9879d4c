#pragma once
// Depth compression per tile (docs/design.md sec. 4; docs/hardware-model.md, "Depth compression").
// One interface, one model per file (ramulator2 style):
//   raw       depth_compression_raw.cpp    n^2 depth_bits, never "compressed"
//   plane_st  depth_compression_plane.cpp  one or two planes in (s, t), what linear hardware does
//   plane_sy  depth_compression_plane.cpp  the same planes in (s, Y[row]), Y the row table
//   ddpcm     depth_compression_ddpcm.cpp  second-order differences, variable-width residuals
// Every encoding is lossless: an encoder only reports success when decode() reproduces the tile.
#include "logpsm/hw/depth_plane.h"
#include "logpsm/hw/hw_config.h"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace logpsm::hw {

class ShadowMapRasterizer;

// What a compressor sees of one tile: the stored depths and, for the plane modes, who wrote
// them (the rasterizer's trace: a tile written by <= 2 triangles is encodable as their planes,
// the way plane-encoding hardware keeps the plane equations of the triangles it rasterized).
struct DepthTile {
  int x0 = 0, y0 = 0, width = 0, height = 0;  // texel rectangle (smaller at the map border)
  const uint32_t* depth = nullptr;            // map texels, row stride `stride`
  const uint32_t* writer = nullptr;           // same layout; nullptr = unknown (no trace)
  int stride = 0;
  std::span<const DepthPlane> planes;  // writer n > 0 is planes[n - 1]; 0 is the clear value
  const int64_t* rows = nullptr;       // P_j, the row table (Y[row] of the warp-aware mode)
  uint32_t clear_value = 0;
  double depth_max = 0;  // DepthMap::max_value() as double (the depth unit's quantizer)
  int depth_bits = 24;
  uint32_t at(int i, int j) const {
    return depth[size_t(y0 + j) * size_t(stride) + size_t(x0 + i)];
  }
  uint64_t raw_bits() const { return uint64_t(width) * uint64_t(height) * uint64_t(depth_bits); }
};

struct EncodedTile {
  bool compressed = false;  // false: stored raw (bits = raw_bits)
  uint64_t bits = 0;        // payload size; per-tile mode bits live in metadata, not here
  std::vector<int64_t> payload;
};

class DepthCompressor {
 public:
  virtual ~DepthCompressor() = default;
  virtual const char* name() const = 0;
  virtual EncodedTile encode(const DepthTile& tile) const = 0;
  // Writes tile.width * tile.height depths, row-major. Precondition: e came from encode(tile's
  // context); for raw payloads the depths are the payload.
  virtual void decode(const DepthTile& context, const EncodedTile& e, uint32_t* out) const = 0;
};

enum class DepthCompressionMode { raw, plane_st, plane_sy, ddpcm };
inline constexpr DepthCompressionMode kDepthCompressionModes[] = {
    DepthCompressionMode::raw, DepthCompressionMode::plane_st, DepthCompressionMode::plane_sy,
    DepthCompressionMode::ddpcm};
std::unique_ptr<DepthCompressor> make_depth_compressor(DepthCompressionMode mode);
std::unique_ptr<DepthCompressor> make_raw_compressor();                   // raw.cpp
std::unique_ptr<DepthCompressor> make_plane_compressor(bool warp_aware);  // plane.cpp
std::unique_ptr<DepthCompressor> make_ddpcm_compressor();                 // ddpcm.cpp

// Payload budgets (bits), written down once: a plane is three 32-bit coefficients (anchor and
// two slopes, as the depth unit uses them), two planes add a 1-bit selection mask per texel.
inline constexpr uint64_t kPlaneBits = 96;

// Per map, per tile size: how many tiles each mode compresses and the bits it needs.
struct CompressionModeStats {
  std::string mode;               // raw, plane_st, plane_sy, ddpcm, linear_gpu, warp_aware
  uint64_t tiles_compressed = 0;  // among the written (not cleared) tiles
  uint64_t bits = 0;              // over written tiles, raw fallback included
};
struct CompressionReport {
  int tile_size = 8;
  uint64_t tiles = 0;          // tiles of the map
  uint64_t tiles_cleared = 0;  // never written: no payload in any mode (fast-clear state)
  uint64_t raw_bits = 0;       // of the written tiles
  std::vector<CompressionModeStats> modes;
  const CompressionModeStats* find(const std::string& mode) const;  // nullptr if absent
  double ratio(DepthCompressorKind mode) const;                     // raw_bits / bits
  double fraction_compressed(DepthCompressorKind mode) const;       // of written tiles
  // By name (to_string(DepthCompressorKind)): InputError for a name that is no mode.
  double ratio(const std::string& mode) const;
  double fraction_compressed(const std::string& mode) const;
};

// The stored size in bytes of a tile whose smallest encoding under the write-back compressor
// needs `chosen_bits` (raw_bits: the raw encoding's): whole bursts, and raw tiles at 4 bytes per
// texel (the D24X8 / D32 layout), never more than raw.
uint32_t stored_tile_bytes(uint64_t chosen_bits, uint64_t raw_bits, int width, int height,
                           int burst_bytes);

// The write-back compressor of the memory model as one object: the stored size of a tile's
// current content (0 for a tile in the cleared state), as compress_depth_map's tile_bytes.
class StoredTileSizer {
 public:
  StoredTileSizer(DepthCompressorKind kind, int burst_bytes);
  uint32_t bytes(const DepthTile& tile) const;

 private:
  DepthCompressorKind kind_;
  int burst_bytes_;
  std::vector<std::unique_ptr<DepthCompressor>> compressors_;  // kDepthCompressionModes order
};

// Compresses every tile of the rasterizer's map (tracing must have been on for the plane
// modes; without a trace they compress nothing). Also fills, when given, the stored size of
// every tile in bytes under `memory_compressor` rounded up to whole bursts (0 for cleared
// tiles), row-major tiles of tile_size: the input of the memory model.
CompressionReport compress_depth_map(
    const ShadowMapRasterizer& raster, int tile_size,
    DepthCompressorKind memory_compressor = DepthCompressorKind::warp_aware, int burst_bytes = 32,
    std::vector<uint32_t>* tile_bytes = nullptr);

}  // namespace logpsm::hw
