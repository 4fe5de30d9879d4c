#include "hwmodel/binner.h"
#include "logpsm/core/error.h"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace logpsm::hw {
namespace {

// floor(x / 2^bits) and ceil(x / 2^bits); >> on a negative int64 is floor division in C++20.
inline int64_t floor_shift(int64_t x, int bits) {
  return x >> bits;
}
inline int64_t ceil_shift(int64_t x, int bits) {
  return -((-x) >> bits);
}

// First index in [0, n) with rows[index] >= value (n if none): branch-free binary search (the
// comparison feeds a conditional move), ~log2(n) dependent loads from an L1-resident table.
inline int64_t first_row_at_or_above(const int64_t* rows, int64_t n, int64_t value) {
  const int64_t* base = rows;
  int64_t length = n;
  while (length > 1) {
    const int64_t half = length / 2;
    base = base[half - 1] < value ? base + half : base;
    length -= half;
  }
  return (base - rows) + (length == 1 && *base < value);
}

// First index in [0, n] with rows[index] >= value, searched from a guess near it: galloping down
// or up from the guess to bracket the answer, then a binary search inside the bracket; a few
// steps when the guess is within a few rows, about 2 log2(n) when it is far off.
inline int64_t first_row_at_or_above_near(const int64_t* rows, int64_t n, int64_t guess,
                                          int64_t value) {
  if (guess > 0 && rows[guess - 1] >= value) {  // the answer is below the guess
    int64_t high = guess - 1, step = 1;         // rows[high] >= value
    while (high - step >= 0 && rows[high - step] >= value) {
      high -= step;
      step *= 2;
    }
    const int64_t low = std::max<int64_t>(0, high - step);  // rows[low] < value, or low = 0
    return low + first_row_at_or_above(rows + low, high - low, value);
  }
  int64_t low = guess, step = 1;  // every row before low is < value
  while (low + step <= n && rows[low + step - 1] < value) {
    low += step;
    step *= 2;
  }
  const int64_t high = std::min(n, low + step);
  return low + first_row_at_or_above(rows + low, high - low, value);
}

// ln(x) for x > 0 within ~1e-6 (x = m 2^e with m in [sqrt(1/2), sqrt(2)), then three terms of
// 2 atanh((m - 1) / (m + 1))): the binner's row guess, ~4x cheaper than std::log1p. Only the
// search's starting point depends on it, never its result.
inline double approximate_log(double x) {
  const uint64_t bits = std::bit_cast<uint64_t>(x);
  int exponent = int((bits >> 52) & 0x7FF) - 1023;
  double m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
  const bool high = m > 1.4142135623730951;
  m = high ? 0.5 * m : m;
  exponent += high;
  const double u = (m - 1.0) / (m + 1.0), u2 = u * u;
  return double(exponent) * 0.6931471805599453 + 2.0 * u * (1.0 + u2 * (1.0 / 3.0 + u2 * 0.2));
}

// The warp's first row at or above P (Eq. 75, t = c0 ln(1 + c1 p); the first row centre
// (j + 1/2) / height >= t is j = ceil(t height - 1/2), rounded here), clamped to [0, n]: where
// the search of the row table starts. Good to ~1e-6 in t, so it is the answer except within
// ~1e-6 height of a half row, and the search's first test settles it: a predictable branch,
// where the floor of t height was the answer or the row before about equally often.
inline int64_t guess_row(const MapLayout& layout, int64_t n, int64_t P) {
  const double p = double(P) * layout.p_unit;  // p_scale is a power of two (log maps)
  const double t = p <= 0.0   ? 0.0
                   : p >= 1.0 ? 1.0
                              : layout.c0 * approximate_log(1.0 + layout.c1 * p);
  return std::clamp<int64_t>(int64_t(t * double(layout.height) + 0.5), 0, n);
}

}  // namespace

TexelBox compute_texel_box(const MapLayout& layout, std::span<const int64_t> rows,
                           const VertexBox& box) {
  const int sb = layout.subtexel_bits;
  // Columns: S_i = i 2^sb + half in [S_min, S_max].
  const int64_t col0 = std::max<int64_t>(ceil_shift(box.S_min - layout.s_half, sb), 0);
  const int64_t col1 =
      std::min<int64_t>(floor_shift(box.S_max - layout.s_half, sb), layout.width - 1);
  int64_t row0, row1;
  if (layout.logarithmic) {
    // Rows: P_j in [P_min, P_max] by searching the (non-decreasing) row table, each end from
    // the warp's guess of its row (a row or two off; the table's rows are the truth, the guess
    // only shortens the search).
    const int64_t n = int64_t(rows.size());
    row0 = first_row_at_or_above_near(rows.data(), n, guess_row(layout, n, box.P_min), box.P_min);
    row1 =
        first_row_at_or_above_near(rows.data(), n, guess_row(layout, n, box.P_max), box.P_max + 1) -
        1;
  } else {
    row0 = std::max<int64_t>(ceil_shift(box.P_min - layout.s_half, sb), 0);
    row1 = std::min<int64_t>(floor_shift(box.P_max - layout.s_half, sb), layout.height - 1);
  }
  if (col0 > col1 || row0 > row1) return TexelBox{};
  return {int(col0), int(col1), int(row0), int(row1)};
}

BinSize functional_bin_size(const MapLayout& layout, int threads, size_t bytes) {
  constexpr int64_t kTexelBytes = sizeof(uint32_t);
  BinSize bin;
  bin.width = int(std::bit_ceil(unsigned(layout.width)));
  const int64_t rows = int64_t(bytes) / (kTexelBytes * bin.width);
  bin.height =
      int(std::bit_floor(uint64_t(std::clamp<int64_t>(rows, kMinFunctionalBin, kMaxBinRows))));
  while (bin.width > kMinFunctionalBin &&
         kTexelBytes * bin.width * bin.height > int64_t(std::max<size_t>(bytes, 1))) {
    bin.width /= 2;
  }
  const auto count = [&] {
    return int64_t((layout.width + bin.width - 1) / bin.width) *
           int64_t((layout.height + bin.height - 1) / bin.height);
  };
  while (threads > 1 && count() < int64_t{kFunctionalBinsPerThread} * threads) {
    if (bin.height > kMinFunctionalBin) {
      bin.height /= 2;
    } else if (bin.width > kMinFunctionalBin) {
      bin.width /= 2;
    } else {
      break;
    }
  }
  return bin;
}

size_t functional_bin_bytes() {
  constexpr size_t kKiB = 1024;
#ifdef _SC_LEVEL2_CACHE_SIZE
  const long l2 = sysconf(_SC_LEVEL2_CACHE_SIZE);
  if (l2 > 0) return std::clamp<size_t>(size_t(l2) / 2, 256 * kKiB, 2048 * kKiB);
#endif
  return 1024 * kKiB;
}

void bin_triangles(const MapLayout& layout, BinSize bin, std::span<const TexelBox> boxes,
                   TileBins& bins, BinnerCounts& counts) {
  const auto valid = [](int extent, int most) {
    return extent >= 1 && extent <= most && std::has_single_bit(unsigned(extent));
  };
  if (!valid(bin.width, 1 << 16) || !valid(bin.height, kMaxBinRows)) {
    throw InputError("binner: bins of " + std::to_string(bin.width) + " x " +
                     std::to_string(bin.height) +
                     " texels; width and height must be powers of two, the height "
                     "at most " +
                     std::to_string(kMaxBinRows));
  }
  const int shift_x = std::countr_zero(unsigned(bin.width));
  const int shift_y = std::countr_zero(unsigned(bin.height));
  const int model_shift = std::countr_zero(unsigned(layout.tile_size));  // a power of two
  const bool model = shift_x == model_shift && shift_y == model_shift;
  bins.tiles_x = (layout.width + bin.width - 1) / bin.width;
  bins.tiles_y = (layout.height + bin.height - 1) / bin.height;
  const size_t tile_count = size_t(bins.tiles_x) * size_t(bins.tiles_y);
  // Counting sort in parallel, deterministic for any thread count: the triangles are split into
  // fixed slices; pass 1 counts each slice's entries per tile, the prefix sum runs over (tile,
  // slice) in that order, so pass 2 lets every slice write its entries of a tile after those of
  // the slices before it: each list is in submission order, as a serial sort would leave it.
  // The slices depend only on the triangle and tile counts, never on the threads; their number
  // is capped so that the per-slice counts stay within kMaxSliceCounters (large maps).
  const size_t max_slices = std::max<size_t>(1, kMaxSliceCounters / tile_count);
  const size_t slice_count =
      std::clamp<size_t>((boxes.size() + kBinSlice - 1) / kBinSlice, 1, max_slices);
  const size_t slice_size = (boxes.size() + slice_count - 1) / slice_count;
  bins.slice_counts.assign(slice_count * tile_count, 0);  // [slice][tile]
  const auto slice_range = [&](size_t slice) {
    const size_t begin = std::min(boxes.size(), slice * slice_size);
    return std::pair{begin, std::min(boxes.size(), begin + slice_size)};
  };
  // (Empty slots of the in-place setup, col1 < col0, make no entries and are not triangles.)
  tbb::combinable<uint64_t> binned([] { return uint64_t{0}; });
  tbb::combinable<uint64_t> model_entries([] { return uint64_t{0}; });
  tbb::combinable<uint64_t> entry_rows([] { return uint64_t{0}; });
  tbb::parallel_for(size_t{0}, slice_count, [&](size_t slice) {
    uint32_t* count = &bins.slice_counts[slice * tile_count];
    const auto [begin, end] = slice_range(slice);
    uint64_t& slice_binned = binned.local();
    uint64_t& slice_model_entries = model_entries.local();
    uint64_t& slice_entry_rows = entry_rows.local();
    for (size_t index = begin; index < end; ++index) {
      const TexelBox& tri = boxes[index];
      slice_binned += tri.col0 <= tri.col1;
      if (!model) slice_model_entries += tile_entries(tri, model_shift);
      if (tri.col0 <= tri.col1) {  // each model tile column's rectangles stack to the box's rows
        slice_entry_rows += uint64_t(tri.row1 - tri.row0 + 1) *
                            uint64_t((tri.col1 >> model_shift) - (tri.col0 >> model_shift) + 1);
      }
      const int tx0 = tri.col0 >> shift_x, tx1 = tri.col1 >> shift_x, ty0 = tri.row0 >> shift_y,
                ty1 = tri.row1 >> shift_y;
      for (int ty = ty0; ty <= ty1; ++ty) {
        uint32_t* row = count + size_t(ty) * size_t(bins.tiles_x);
        for (int tx = tx0; tx <= tx1; ++tx) ++row[tx];
      }
    }
  });
  // Offsets: tile-major, slices in order inside a tile; slice_counts becomes each slice's cursor.
  bins.offsets.assign(tile_count + 1, 0);
  uint32_t total = 0;
  for (size_t t = 0; t < tile_count; ++t) {
    bins.offsets[t] = total;
    for (size_t slice = 0; slice < slice_count; ++slice) {
      uint32_t& c = bins.slice_counts[slice * tile_count + t];
      const uint32_t n = c;
      c = total;
      total += n;
    }
  }
  bins.offsets[tile_count] = total;
  bins.entries.resize(total);
  tbb::parallel_for(size_t{0}, slice_count, [&](size_t slice) {
    uint32_t* cursor = &bins.slice_counts[slice * tile_count];
    const auto [begin, end] = slice_range(slice);
    for (size_t index = begin; index < end; ++index) {
      const TexelBox& tri = boxes[index];
      const int tx0 = tri.col0 >> shift_x, tx1 = tri.col1 >> shift_x, ty0 = tri.row0 >> shift_y,
                ty1 = tri.row1 >> shift_y;
      for (int ty = ty0; ty <= ty1; ++ty) {
        uint32_t* row = cursor + size_t(ty) * size_t(bins.tiles_x);
        for (int tx = tx0; tx <= tx1; ++tx) bins.entries[row[tx]++] = uint32_t(index);
      }
    }
  });
  counts.triangles_binned += binned.combine(std::plus<>());
  counts.tile_entries += model ? total : model_entries.combine(std::plus<>());
  counts.entry_rows += entry_rows.combine(std::plus<>());
  if (model) {
    for (size_t t = 0; t < tile_count; ++t) {
      if (bins.offsets[t + 1] == bins.offsets[t]) continue;
      const int row0 = int(t / size_t(bins.tiles_x)) * bin.height;
      ++counts.nonempty_bins;
      counts.nonempty_bin_rows += uint64_t(std::min(bin.height, layout.height - row0));
    }
  }
}

void count_nonempty_model_bins(const MapLayout& layout, std::span<const TexelBox> boxes,
                               BinnerCounts& counts) {
  const int shift = std::countr_zero(unsigned(layout.tile_size));
  const int tiles_x = (layout.width + layout.tile_size - 1) >> shift;
  const int tiles_y = (layout.height + layout.tile_size - 1) >> shift;
  std::vector<uint8_t> occupied(size_t(tiles_x) * size_t(tiles_y), 0);
  for (const TexelBox& box : boxes) {
    if (box.col0 > box.col1) continue;
    for (int ty = box.row0 >> shift; ty <= box.row1 >> shift; ++ty)
      for (int tx = box.col0 >> shift; tx <= box.col1 >> shift; ++tx)
        occupied[size_t(ty) * size_t(tiles_x) + size_t(tx)] = 1;
  }
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      if (!occupied[size_t(ty) * size_t(tiles_x) + size_t(tx)]) continue;
      ++counts.nonempty_bins;
      counts.nonempty_bin_rows +=
          uint64_t(std::min(layout.tile_size, layout.height - (ty << shift)));
    }
}

bool bin_in_marked_page(const MapLayout& layout, const PageTable& pages, const TileBins& bins,
                        int t) {
  const int tx = t % bins.tiles_x, ty = t / bins.tiles_x;
  return pages.page_marked(tx * layout.tile_size / pages.page_size,
                           ty * layout.tile_size / pages.page_size);
}

void count_bins_in_pages(const MapLayout& layout, const PageTable& pages,
                         std::span<const TexelBox> boxes, const TileBins& bins,
                         BinnerCounts& counts) {
  const int tile = layout.tile_size;
  std::vector<uint8_t> binned(boxes.size(), 0);
  for (int t = 0; t < bins.tiles_x * bins.tiles_y; ++t) {
    const uint32_t begin = bins.offsets[size_t(t)], end = bins.offsets[size_t(t) + 1];
    if (begin == end || !bin_in_marked_page(layout, pages, bins, t)) continue;
    const int row0 = (t / bins.tiles_x) * tile, row1 = std::min(row0 + tile, layout.height) - 1;
    ++counts.nonempty_bins;
    counts.nonempty_bin_rows += uint64_t(row1 - row0 + 1);
    counts.tile_entries += end - begin;
    for (uint32_t e = begin; e < end; ++e) {
      const TexelBox& box = boxes[bins.entries[e]];
      binned[bins.entries[e]] = 1;
      counts.entry_rows += uint64_t(std::min(box.row1, row1) - std::max(box.row0, row0) + 1);
    }
  }
  counts.triangles_binned += uint64_t(std::count(binned.begin(), binned.end(), uint8_t{1}));
}

}  // namespace logpsm::hw
