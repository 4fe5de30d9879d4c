#pragma once
// Hierarchical tile traversal and the depth unit. For one bin, every binned triangle is
// classified from corner values as empty (trivial reject), full (trivial accept) or partial;
// partial rectangles descend to block_size and then sub_block_size blocks, classified the same
// way, and partial leaves are tested texel by texel. Covered texels are depth tested (LESS) and
// written. Bins touch disjoint texels, so bins run in parallel without synchronisation.
#include "hwmodel/binner.h"
#include "hwmodel/setup.h"

#include <cstdint>
#include <span>
#include <vector>

namespace logpsm::hw {

// Per level of the hierarchy, (triangle, block) pairs by class (llvmpipe's lp_perf counts).
struct LevelCounts {
  uint64_t empty = 0, full = 0, partial = 0;
  void add(const LevelCounts& o) {
    empty += o.empty;
    full += o.full;
    partial += o.partial;
  }
};

struct TraversalCounts {
  LevelCounts bins, blocks, sub_blocks;
  // Bin entries whose texel rectangle lies inside one aligned sub-block, or is at most a block
  // wide and high: tested row by row at once, skipping the levels above.
  uint64_t direct_sub_block = 0, direct_block = 0;
  // 32-bit stepping budget (traversal.cpp): bin entries of triangles over it, and the partial
  // rectangles they tested with 64-bit lanes.
  uint64_t triangles_step64 = 0, step64_rects = 0;
  uint64_t texels_tested = 0;   // edge tests in partial leaves
  uint64_t texels_covered = 0;  // = depth tests
  uint64_t depth_passed = 0;    // LESS passed (each pass is a write)
  void add(const TraversalCounts& o) {
    bins.add(o.bins);
    blocks.add(o.blocks);
    sub_blocks.add(o.sub_blocks);
    direct_sub_block += o.direct_sub_block;
    direct_block += o.direct_block;
    triangles_step64 += o.triangles_step64;
    step64_rects += o.step64_rects;
    texels_tested += o.texels_tested;
    texels_covered += o.texels_covered;
    depth_passed += o.depth_passed;
  }
};

struct TraversalTarget {
  uint32_t* depth = nullptr;     // row-major width x height
  uint32_t* coverage = nullptr;  // optional per-texel coverage counts (nullptr: off)
  double depth_max = 0;          // DepthMap::max_value()
  bool count_events = true;      // false: the traversal counters stay 0 (RasterConfig)
  // With count_events: true walks the classified hierarchy, which counts its own events; false
  // walks the functional traversal, which counts only the texels covered and passed, and leaves
  // the hierarchy's counters to traversal_events.h (RasterConfig::counter_source).
  bool walk_hierarchy = true;
  // The model's tile size T, for which setup checked SetupTriangle::steps32 (32-bit edge lanes
  // over at most T columns); the functional traversal's bins may be larger (binner.h).
  int model_tile_size = 64;
  // The bins of this draw (binner.h): the model's tiles, or the functional traversal's.
  BinSize bin;
  RasterConfig::Kernel kernel = RasterConfig::Kernel::automatic;
  // Slope-scaled bias (depth_plane.h, DepthBias); row_spacing[j] = dY_j, used when bias.enabled().
  DepthBias bias;
  const int64_t* row_spacing = nullptr;
  // Tracing (trace.h); all off when writer == nullptr.
  uint32_t* writer = nullptr;  // per texel: writer_base + triangle index + 1 on a depth pass
  uint32_t writer_base = 0;
  int access_tile_shift = 3;  // depth tiles of 2^shift texels per side
  int access_tiles_x = 0;
};

// Per-thread scratch of the traversal (tile-access stamps when tracing, and per stamped tile
// the position of its record in the bin's access list).
struct TraversalScratch {
  std::vector<uint32_t> stamp;
  std::vector<size_t> record;
  uint32_t next_stamp = 0;
};

// Prefetches the depth texels of bin (tile_x, tile_y) of size `bin` for writing. The map is
// row-major, so a square bin's rows are separate runs, each in its own 4 KiB page for maps >= 1024
// wide: the hardware prefetchers do not follow them and the first touch of every row would wait
// for DRAM. Even a bin of whole rows (one run) is first touched at random, by the triangles in
// submission order. Issued for the next bin while the current one is processed (raster.cpp).
void prefetch_bin(const MapLayout& layout, const uint32_t* depth, BinSize bin, int tile_x,
                  int tile_y);

// Rows past the map's last that `rows` of traverse_tile must hold (any values): the AVX-512 copy
// loads the positions of eight rows at once.
inline constexpr int kTraversalRowPadding = 8;

// Processes bin (tile_x, tile_y) of size target.bin for the triangles listed in `entries`
// (submission order);
// `rows` is the row table followed by kTraversalRowPadding more entries.
// With tracing, appends the bin's depth-tile access records to `accesses` (trace.h,
// access_record_words).
void traverse_tile(const MapLayout& layout, const int64_t* rows,
                   std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                   int tile_x, int tile_y, const TraversalTarget& target, TraversalCounts& counts,
                   TraversalScratch& scratch, std::vector<uint32_t>* accesses);

}  // namespace logpsm::hw
