#pragma once
// Tile traversal and the depth unit: for one tile, every binned triangle is trivially rejected,
// trivially accepted or tested texel by texel, and covered texels are depth tested (LESS) and
// written. Tiles touch disjoint texels, so tiles run in parallel without synchronisation.
#include "hwmodel/binner.h"
#include "hwmodel/setup.h"

#include <cstdint>
#include <span>

namespace logpsm::hw {

struct TraversalCounts {
  uint64_t tiles_trivially_rejected = 0;  // (triangle, tile) pairs
  uint64_t tiles_trivially_accepted = 0;
  uint64_t tiles_partial = 0;
  uint64_t texels_tested = 0;   // edge tests in partial tiles
  uint64_t texels_covered = 0;  // = depth tests
  uint64_t depth_passed = 0;    // LESS passed (each pass is a write)
  void add(const TraversalCounts& o) {
    tiles_trivially_rejected += o.tiles_trivially_rejected;
    tiles_trivially_accepted += o.tiles_trivially_accepted;
    tiles_partial += o.tiles_partial;
    texels_tested += o.texels_tested;
    texels_covered += o.texels_covered;
    depth_passed += o.depth_passed;
  }
};

struct TraversalTarget {
  uint32_t* depth = nullptr;     // row-major width x height
  uint32_t* coverage = nullptr;  // optional per-texel coverage counts (nullptr: off)
  double depth_max = 0;          // DepthMap::max_value()
};

// Processes tile (tile_x, tile_y) for the triangles listed in `entries` (submission order).
void traverse_tile(const MapLayout& layout, const int64_t* rows,
                   std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                   int tile_x, int tile_y, const TraversalTarget& target, TraversalCounts& counts);

}  // namespace logpsm::hw
