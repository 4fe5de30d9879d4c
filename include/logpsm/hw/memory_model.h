#pragma once
// The memory model (docs/hardware-model.md, "Memory"): DRAM bytes of shadow-map generation
// (clear, depth read-modify-write through a tile cache in binned or immediate order, compressed
// write-back, a Hi-Z unit), overdraw, the lookup pass's texel fetches through a small
// set-associative texture cache, and storage per plan.
#include "logpsm/hw/depth_plane.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/trace.h"

#include <cstdint>
#include <span>
#include <vector>

namespace logpsm::hw {

// The memory model's depth side as plain numbers (the input of a timing model): the replay of
// the trace's (triangle, depth tile) accesses in `memory.replay` order through the tile cache,
// the depth unit's work on them (overdraw) and, with `hiz.enabled`, what the Hi-Z unit saved.
struct DepthTrafficReport {
  ReplayOrder order = ReplayOrder::binned;
  uint64_t traced_accesses = 0;  // (triangle, depth tile) accesses replayed
  uint64_t tile_accesses = 0;    // of them, those that reached the tile cache (not Hi-Z culled)
  uint64_t hits = 0, misses = 0;
  uint64_t fills_from_clear = 0;  // misses on a fast-cleared tile: no DRAM read
  uint64_t write_backs = 0;       // dirty evictions and the final flush
  uint64_t clean_evictions = 0;   // evictions of tiles no depth test wrote since their fill
  uint64_t clear_bytes = 0;       // writing the clear value (0 with fast clear)
  uint64_t read_bytes = 0;        // tile fills from DRAM (stored, possibly compressed, size)
  uint64_t write_bytes = 0;       // compressed write-backs
  // Overdraw: (triangle, texel) coverage, the depth tests made of it and their passes (writes).
  uint64_t texels = 0;          // of the map
  uint64_t covered_texels = 0;  // coverage-test passes: the depth tests without Hi-Z
  uint64_t texels_covered = 0;  // texels covered by at least one triangle
  uint64_t depth_tests = 0;     // covered_texels less those Hi-Z culled
  uint64_t depth_passes = 0;    // LESS passed: depth writes
  // Hi-Z (zero when disabled): whole accesses culled (no tile-cache access, no test), the depth
  // tests culled (within partly culled accesses too), accesses whose every test was known to
  // pass (all depths below the Hi-Z tile's minimum), and the DRAM bytes of the same replay
  // without Hi-Z less these (signed: culled accesses change the cache's reuse).
  uint64_t hiz_culled_accesses = 0;
  uint64_t hiz_culled_tests = 0;
  uint64_t hiz_accepted_accesses = 0;
  int64_t hiz_saved_bytes = 0;
  uint64_t total_bytes() const { return clear_bytes + read_bytes + write_bytes; }
  // Covered texels per texel covered at least once (1 = no overdraw; 0 for an empty map).
  double overdraw() const {
    return texels_covered == 0 ? 0.0 : double(covered_texels) / double(texels_covered);
  }
  void add(const DepthTrafficReport& o);
};

// What the replay needs besides the trace to give every covered texel the depth the depth unit
// stored: the traversal's quantize(base_j + (i - col_ref) dZi) with base_j = row_base(P_j) plus
// the row's polygon offset depth_bias(plane, dY_j, bias) (depth_plane.h; traversal_kernel.inc,
// depth_base), from the same row table.
struct DepthReplayInputs {
  int width = 0, height = 0;
  std::vector<int64_t> rows;      // P_j (ShadowMapRasterizer::row_positions())
  DepthBias bias;                 // make_depth_bias(the rasterizer's RasterConfig)
  uint32_t max_value = 0xFFFFFF;  // DepthMap::max_value(): the clear value
  int depth_bits = 24;
};
DepthReplayInputs depth_replay_inputs(const ShadowMapRasterizer& raster,
                                      const RasterConfig& config);

// Replays the trace's accesses (include/logpsm/hw/trace.h) in config.replay order:
//   binned     the trace's order: bins in row-major order, a bin's triangles in submission
//              order, a (triangle, bin)'s tiles as first touched;
//   immediate  triangle by triangle in submission order, each triangle's tiles in raster
//              (row-major) order; the accesses of one triangle to one tile from several bins
//              (depth.tile > raster.bin_size) are one access.
// Every access re-evaluates its covered texels' depths from the trace's planes and tests them
// (LESS) against the replayed map, so the final map equals the rasterizer's bit for bit (given
// back in `final_depth` when asked for). Both orders keep submission order per texel, so the
// tests, their passes and the final map are the same in both; the tile cache sees different
// reuse. The tile cache is fully associative LRU of tile_cache_bytes / (4 n^2) uncompressed
// tiles; a miss reads the tile's stored bytes unless it is still fast-cleared; a tile is dirty
// once a test wrote it; a dirty eviction and the final flush write the compressed size of the
// tile's content at that moment (StoredTileSizer under compression.compressor), which a later
// miss reads back. With Hi-Z (config.hiz) an access is split by Hi-Z tile; where the minimum of
// its depths over its covered texels of a Hi-Z tile is >= the tile's maximum stored depth (every
// test there fails) those tests are skipped, and an access all of whose tests are skipped never
// reaches the tile cache. The Hi-Z minimum and maximum are exact (kept from the replayed map) and
// on chip (no DRAM traffic). Hi-Z never changes the map.
DepthTrafficReport simulate_depth_traffic(const RasterTrace& trace, const DepthReplayInputs& depth,
                                          const CompressionConfig& compression,
                                          const MemoryConfig& config,
                                          std::vector<uint32_t>* final_depth = nullptr);

// One lookup-pass texel fetch: nearest texel (i, j) of a partition's map.
struct TexelFetch {
  uint32_t partition = 0;
  int32_t i = 0, j = 0;
};

struct TextureCacheReport {
  uint64_t fetches = 0, hits = 0, misses = 0;
  uint64_t dram_bytes = 0;  // misses * line bytes (the maps are read uncompressed)
};

// Set-associative LRU texture cache over tiled texels: a line holds a b x b block of 4-byte
// texels (b = sqrt(line / 4)); line address = (partition, j / b, i / b), set = line index mod
// sets. map_widths[p] is partition p's width in texels.
class TextureCacheModel {
 public:
  TextureCacheModel(const MemoryConfig& config, std::span<const int> map_widths);
  void fetch(const TexelFetch& f);
  const TextureCacheReport& report() const { return report_; }

 private:
  int block_ = 4, ways_ = 4;
  uint64_t sets_ = 1;
  int line_bytes_ = 64;
  std::vector<uint64_t> line_base_;  // first line index of each partition
  std::vector<int> lines_x_;
  std::vector<uint64_t> tags_;  // sets x ways, UINT64_MAX = invalid
  std::vector<uint64_t> last_use_;
  uint64_t clock_ = 0;
  TextureCacheReport report_;
};

// Storage of one map: raw 4 bytes per texel, plus 4 bits of compression metadata per depth
// tile (mode), and the compressed footprint (sum of tile_bytes) for reference.
struct StorageReport {
  uint64_t raw_bytes = 0, metadata_bytes = 0, compressed_bytes = 0;
};
StorageReport map_storage(int width, int height, int tile_size,
                          std::span<const uint32_t> tile_bytes);

}  // namespace logpsm::hw
