#pragma once
// The binner: texel boxes of set-up triangles and per-tile triangle lists (llvmpipe-style: setup
// bins, traversal only reads the bins).
#include "hwmodel/setup.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace logpsm::hw {

// A set-up triangle's texel box (SetupTriangle::col0 .. row1), on its own: the binner reads only
// this, twice per triangle, and a dense array of 16-byte boxes streams where the triangles'
// 128-byte records (one cache line of two read) would wait on memory.
struct TexelBox {
  int col0 = 0, col1 = -1, row0 = 0, row1 = -1;  // empty (no texel) by default
  bool empty() const { return col0 > col1 || row0 > row1; }
};
inline TexelBox texel_box(const SetupTriangle& tri) {
  return {tri.col0, tri.col1, tri.row0, tri.row1};
}

// The texel box of a vertex box: columns col0..col1 (centres S_i = i 2^sb + 2^(sb-1) in
// [S_min, S_max]) and rows row0..row1 (P_j in [P_min, P_max]; rows is the non-decreasing row
// table, so the t box is the warp of the p box), clamped to the map; empty (TexelBox{}) when no
// texel centre lies in the box. By value: the setup loop keeps it in registers (stored field by
// field and reloaded as one 16-byte word, it stalled setup on the failed store forwarding).
TexelBox compute_texel_box(const MapLayout& layout, std::span<const int64_t> rows,
                           const VertexBox& box);

struct BinnerCounts {
  uint64_t triangles_binned = 0;
  uint64_t triangles_without_texels = 0;  // no texel centre in the box (e.g. off the map)
  uint64_t tile_entries = 0;
};

// Per-tile lists in submission order: the triangles of tile t are
// entries[offsets[t] .. offsets[t+1]), tiles numbered row-major (t = ty tiles_x + tx).
struct TileBins {
  int tiles_x = 0;
  int tiles_y = 0;
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> entries;
  std::vector<uint32_t> slice_counts;  // scratch of the parallel sort: per slice, per tile
};

// Triangles per slice of the parallel counting sort (bin_triangles), and the most per-slice tile
// counters it keeps (16 MB).
inline constexpr size_t kBinSlice = 8192;
inline constexpr size_t kMaxSliceCounters = size_t{1} << 22;

// Counting sort of the triangles' tile rectangles into bins of bin_size texels (reuses bins'
// storage), in parallel (TBB, in the caller's arena) with the same result for any thread count.
// boxes[i] is triangle i's texel box; an empty box (col1 < col0) is an unused slot, not a
// triangle. bin_size is a power of two >= layout.tile_size: the model's tiles, or the larger bins
// of the functional traversal (functional_bin_size); counts are the model's either way
// (tile_entries counts (triangle, tile) pairs of layout.tile_size tiles).
void bin_triangles(const MapLayout& layout, int bin_size, std::span<const TexelBox> boxes,
                   TileBins& bins, BinnerCounts& counts);

// (triangle, tile) pairs of one texel box with tiles of 2^tile_shift texels (0 for an empty box).
inline uint64_t tile_entries(const TexelBox& box, int tile_shift) {
  if (box.col0 > box.col1) return 0;
  return uint64_t((box.col1 >> tile_shift) - (box.col0 >> tile_shift) + 1) *
         uint64_t((box.row1 >> tile_shift) - (box.row0 >> tile_shift) + 1);
}

// The largest functional traversal's bins, in texels (traversal_kernel.inc: its per-row arrays).
inline constexpr int kMaxFunctionalBin = 256;
// The bin size of the functional traversal (counters and tracing off: raster.h,
// RasterConfig::count_events), which only the map can observe: the bins touch disjoint texels
// and keep each texel's triangles in submission order whatever their size, so any size gives the
// same map, and larger ones cut triangles into fewer (triangle, bin) walks and row segments
// (docs/hardware-model.md, "Functional bins"). kMaxFunctionalBin, halved while more than one
// thread would share fewer than 8 bins each, and never below the model's tile_size.
int functional_bin_size(const MapLayout& layout, int threads);

}  // namespace logpsm::hw
