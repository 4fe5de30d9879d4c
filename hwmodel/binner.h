#pragma once
// The binner: texel boxes of set-up triangles and per-tile triangle lists (llvmpipe-style: setup
// bins, traversal only reads the bins).
#include "hwmodel/setup.h"
#include "logpsm/hw/page_table.h"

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
  // Rows of the entries' texel rectangles (bin intersected with box), summed: the rows whose edge
  // values traversal evaluates (the timing model's per-row products, timing.h). Per triangle its
  // box's rows times the model tiles it spans across.
  uint64_t entry_rows = 0;
  // Model bins with at least one entry, per pass, and their rows inside the map: the exp unit's
  // evaluations when it computes each non-empty bin's rows on the fly (timing.h, ExpSchedule).
  // Counted by bin_triangles with the model's bins, else by count_nonempty_model_bins.
  uint64_t nonempty_bins = 0, nonempty_bin_rows = 0;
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

// The most rows of one bin (traversal_kernel.inc: the walker's per-row arrays).
inline constexpr int kMaxBinRows = 256;

// A bin's extent in texels, both powers of two, the height at most kMaxBinRows: the model's
// square tiles (model_bins), or the functional traversal's wide bins (functional_bin_size).
struct BinSize {
  int width = 64, height = 64;
  bool operator==(const BinSize&) const = default;
};
inline BinSize model_bins(const MapLayout& layout) {
  return {layout.tile_size, layout.tile_size};
}

// Counting sort of the triangles' tile rectangles into bins of `bin` texels (reuses bins'
// storage), in parallel (TBB, in the caller's arena) with the same result for any thread count.
// boxes[i] is triangle i's texel box; an empty box (col1 < col0) is an unused slot, not a
// triangle. Counts are the model's whatever the bins (tile_entries counts (triangle, tile) pairs
// of layout.tile_size tiles).
void bin_triangles(const MapLayout& layout, BinSize bin, std::span<const TexelBox> boxes,
                   TileBins& bins, BinnerCounts& counts);
// The non-empty model bins of `boxes` (one pass) and their rows inside the map, into
// counts.nonempty_bins and nonempty_bin_rows: what bin_triangles counts when it bins at the
// model's tiles, for a draw binned at the functional bins whose counters describe the model's.
void count_nonempty_model_bins(const MapLayout& layout, std::span<const TexelBox> boxes,
                               BinnerCounts& counts);

// Whether model bin t (row-major over bins.tiles_x) lies in a marked page of `pages`.
bool bin_in_marked_page(const MapLayout& layout, const PageTable& pages, const TileBins& bins,
                        int t);
// The binner's counts of a sparse map: bins (the model's, from bin_triangles) whose page is
// unmarked get no entries, so tile_entries, entry_rows, triangles_binned and the non-empty bins
// count only the bins of marked pages. Added to `counts`.
void count_bins_in_pages(const MapLayout& layout, const PageTable& pages,
                         std::span<const TexelBox> boxes, const TileBins& bins,
                         BinnerCounts& counts);

// (triangle, tile) pairs of one texel box with tiles of 2^tile_shift texels (0 for an empty box).
inline uint64_t tile_entries(const TexelBox& box, int tile_shift) {
  if (box.col0 > box.col1) return 0;
  return uint64_t((box.col1 >> tile_shift) - (box.col0 >> tile_shift) + 1) *
         uint64_t((box.row1 >> tile_shift) - (box.row0 >> tile_shift) + 1);
}

// The bins of the functional traversal (counters and tracing off: raster.h,
// RasterConfig::count_events), which only the map can observe: the bins touch disjoint texels and
// keep each texel's triangles in submission order whatever their shape, so any shape gives the same
// map (docs/hardware-model.md, "Binning and hierarchical traversal", paragraph "Functional bins").
// Bands of whole map rows: a bin as wide as the map (the next power of two) cuts no triangle's rows
// into segments, and its texels are one contiguous run of memory (no cache-set conflicts, one
// stream for the prefetch); as many rows as fit in `bytes` of depth texels (at least
// kMinFunctionalBin, at most kMaxBinRows; a map too wide for kMinFunctionalBin rows in `bytes` gets
// narrower bins). With more than one thread, the height and then the width are halved, down to
// kMinFunctionalBin, while the threads would share fewer than kFunctionalBinsPerThread bins each
// (scenes crowd some bands: more bins balance the threads' loads).
inline constexpr int kMinFunctionalBin = 16;
inline constexpr int kFunctionalBinsPerThread = 16;
BinSize functional_bin_size(const MapLayout& layout, int threads, size_t bytes);
// The depth texels one functional bin should hold: half of this machine's per-core L2 cache
// (sysconf), within [256 KiB, 2 MiB]; 1 MiB when the OS does not say.
size_t functional_bin_bytes();

}  // namespace logpsm::hw
