#pragma once
// The memory model (docs/hardware-model.md, "Memory"): DRAM bytes of shadow-map generation
// (clear, depth read-modify-write through a tile cache, compressed write-back) and of the lookup
// pass (texel fetches through a small set-associative texture cache), and storage per plan.
#include "hwmodel/hw_config.h"
#include "hwmodel/trace.h"

#include <cstdint>
#include <span>
#include <vector>

namespace logpsm::hw {

struct DepthTrafficReport {
  uint64_t tile_accesses = 0;  // (triangle, depth tile) touches from the trace
  uint64_t hits = 0, misses = 0;
  uint64_t fills_from_clear = 0;  // misses on a fast-cleared tile: no DRAM read
  uint64_t write_backs = 0;       // dirty evictions and the final flush
  uint64_t clear_bytes = 0;       // writing the clear value (0 with fast clear)
  uint64_t read_bytes = 0;        // tile fills from DRAM (stored, possibly compressed, size)
  uint64_t write_bytes = 0;       // compressed write-backs
  uint64_t total_bytes() const { return clear_bytes + read_bytes + write_bytes; }
};

// Replays the trace's tile accesses through a fully associative LRU cache of
// tile_cache_bytes / (4 n^2) uncompressed tiles. Every access may write, so a touched tile is
// dirty (a conservative choice: the trace does not say whether the depth test passed). A miss
// reads the tile's stored bytes unless it is still in the fast-cleared state; an eviction of a
// dirty tile and the final flush write `tile_bytes[tile]` (the compressed size of the tile's
// final content: exact when each tile is written back once, which holds when the cache holds a
// bin's tiles, since bins are processed one after the other). Without fast clear, the clear
// writes every tile raw and fills read raw tiles until written back.
DepthTrafficReport simulate_depth_traffic(const RasterTrace& trace,
                                          std::span<const uint32_t> tile_bytes,
                                          const MemoryConfig& config);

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
