// The hierarchy's events from corner tests (traversal_events.h). The walk mirrors the counted
// traversal of traversal_kernel.inc (walk, visit, descend, merged_sub_blocks, test_texels) with
// every texel operation left out; the arithmetic of the corner test is traversal.cpp's.
#include "hwmodel/traversal_events.h"

#include <algorithm>
#include <bit>

namespace logpsm::hw {
namespace {

enum class BlockClass { empty, full, partial };

class HierarchyCounter {
 public:
  HierarchyCounter(const MapLayout& layout, const int64_t* rows, const SetupTriangle& tri,
                   TraversalCounts& counts)
      : layout_(layout), rows_(rows), tri_(tri), counts_(counts) {
    steps32_ = steps32(tri, layout.tile_size);
    for (int k = 0; k < 3; ++k) row_offset_[k] = tri.A[k] * layout.s_half + tri.C[k];
  }

  void walk(const TexelRect& r) {
    if (!steps32_) ++counts_.triangles_step64;
    const int sub = layout_.sub_block_size, block = layout_.block_size;
    const int sub_shift = std::countr_zero(unsigned(sub));
    const int width = r.col1 - r.col0 + 1, height = r.row1 - r.row0 + 1;
    // The direct paths: a rectangle inside one aligned sub-block, or at most a block in both
    // directions, is tested at once without the classification above it.
    if (sub < block && r.col0 >> sub_shift == r.col1 >> sub_shift &&
        r.row0 >> sub_shift == r.row1 >> sub_shift) {
      ++counts_.direct_sub_block;
      test_texels(r);
    } else if (block < layout_.tile_size && width <= block && height <= block) {
      ++counts_.direct_block;
      test_texels(r);
    } else {
      visit(r, 0, row_terms(r.row0, r.row1));
    }
  }

 private:
  // r_k(j) of traversal.cpp: floor((A_k 2^(sb-1) + B_k P_j + C_k) / 2^sb).
  int64_t row_term(int k, int j) const {
    return (tri_.B[k] * rows_[j] + row_offset_[k]) >> layout_.subtexel_bits;
  }

  // The row terms of a rectangle's top and bottom rows, shared by the rectangles of one band.
  struct RowTerms {
    int64_t top[3], bottom[3];
  };
  RowTerms row_terms(int row0, int row1) const {
    RowTerms t;
    for (int k = 0; k < 3; ++k) {
      t.top[k] = row_term(k, row0);
      t.bottom[k] = row_term(k, row1);
    }
    return t;
  }

  // Over the rectangle, max e_k = A_k c + r_k(j) at the corner that maximises it: empty if one
  // edge is negative at every corner, full if every edge is non-negative at every corner.
  BlockClass classify(const TexelRect& r, const RowTerms& t) const {
    bool accept = true;
    for (int k = 0; k < 3; ++k) {
      const int64_t A = tri_.A[k], B = tri_.B[k];
      const int64_t r_hi = B > 0 ? t.bottom[k] : t.top[k], r_lo = B > 0 ? t.top[k] : t.bottom[k];
      if (A * (A > 0 ? r.col1 : r.col0) + r_hi < 0) return BlockClass::empty;
      accept &= A * (A > 0 ? r.col0 : r.col1) + r_lo >= 0;
    }
    return accept ? BlockClass::full : BlockClass::partial;
  }

  LevelCounts& level_counts(int level) {
    return level == 0 ? counts_.bins : level == 1 ? counts_.blocks : counts_.sub_blocks;
  }
  int level_size(int level) const {
    return level == 0   ? layout_.tile_size
           : level == 1 ? layout_.block_size
                        : layout_.sub_block_size;
  }

  void visit(const TexelRect& r, int level, const RowTerms& t) {
    switch (classify(r, t)) {
      case BlockClass::empty:
        ++level_counts(level).empty;
        return;
      case BlockClass::full:
        ++level_counts(level).full;
        return;
      case BlockClass::partial:
        ++level_counts(level).partial;
        descend(r, level + 1);
        return;
    }
  }

  // Whether the rectangles of `level` that classify partial have their texels tested, there being
  // no smaller level below (descend's rule).
  bool texels_below(int level) const {
    int next = level + 1;
    while (next <= 2 && level_size(next) >= level_size(next - 1)) ++next;
    return next > 2;
  }

  // A partial rectangle splits into the aligned blocks of the next level that is smaller than
  // its parent; below the last level its texels are tested.
  void descend(const TexelRect& r, int level) {
    while (level <= 2 && level_size(level) >= level_size(level - 1)) ++level;
    if (level > 2) {
      test_texels(r);
      return;
    }
    if (texels_below(level)) {
      classify_last_level(r, level);
      return;
    }
    const int size = level_size(level);
    const int shift = std::countr_zero(unsigned(size));
    for (int by = r.row0 >> shift; by <= r.row1 >> shift; ++by) {
      const int r0 = std::max(r.row0, by * size), r1 = std::min(r.row1, by * size + size - 1);
      const RowTerms t = row_terms(r0, r1);
      for (int bx = r.col0 >> shift; bx <= r.col1 >> shift; ++bx) {
        const int c0 = std::max(r.col0, bx * size), c1 = std::min(r.col1, bx * size + size - 1);
        visit(TexelRect{c0, c1, r0, r1}, level, t);
      }
    }
  }

  // The blocks of the last level, whose partial ones have their texels tested: the same
  // classification as visit()'s, counted without branches on its outcome (the outcomes do not
  // follow a pattern a branch predictor learns, and this level holds most of the tests).
  void classify_last_level(const TexelRect& r, int level) {
    const int size = level_size(level);
    const int shift = std::countr_zero(unsigned(size));
    // The column terms A_k c at each block column's maximising and minimising corner, shared by
    // every band: per block column, for the three edges.
    const int bx0 = r.col0 >> shift, bx1 = r.col1 >> shift;
    const int columns = bx1 - bx0 + 1;
    constexpr int kMaxColumns = 32;  // one batch; wider rectangles take several
    int64_t c_hi[3][kMaxColumns], c_lo[3][kMaxColumns];
    uint64_t widths[kMaxColumns];
    uint64_t empty = 0, full = 0, partial = 0, texels = 0;
    for (int batch0 = 0; batch0 < columns; batch0 += kMaxColumns) {
      const int count = std::min(kMaxColumns, columns - batch0);
      for (int m = 0; m < count; ++m) {
        const int bx = bx0 + batch0 + m;
        const int c0 = std::max(r.col0, bx * size), c1 = std::min(r.col1, bx * size + size - 1);
        widths[m] = uint64_t(c1 - c0 + 1);
        for (int k = 0; k < 3; ++k) {
          const int64_t A = tri_.A[k];
          c_hi[k][m] = A * (A > 0 ? c1 : c0);
          c_lo[k][m] = A * (A > 0 ? c0 : c1);
        }
      }
      for (int by = r.row0 >> shift; by <= r.row1 >> shift; ++by) {
        const int r0 = std::max(r.row0, by * size), r1 = std::min(r.row1, by * size + size - 1);
        const RowTerms t = row_terms(r0, r1);
        int64_t r_hi[3], r_lo[3];
        for (int k = 0; k < 3; ++k) {
          r_hi[k] = tri_.B[k] > 0 ? t.bottom[k] : t.top[k];
          r_lo[k] = tri_.B[k] > 0 ? t.top[k] : t.bottom[k];
        }
        const uint64_t height = uint64_t(r1 - r0 + 1);
        uint64_t band_partial_width = 0;
        for (int m = 0; m < count; ++m) {
          const bool is_empty =
              (c_hi[0][m] + r_hi[0] < 0) | (c_hi[1][m] + r_hi[1] < 0) | (c_hi[2][m] + r_hi[2] < 0);
          const bool is_full = (c_lo[0][m] + r_lo[0] >= 0) & (c_lo[1][m] + r_lo[1] >= 0) &
                               (c_lo[2][m] + r_lo[2] >= 0);
          const bool is_partial = !is_empty && !is_full;
          empty += is_empty;
          full += !is_empty && is_full;
          partial += is_partial;
          band_partial_width += uint64_t(is_partial) * widths[m];
        }
        texels += band_partial_width * height;
      }
    }
    LevelCounts& c = level_counts(level);
    c.empty += empty;
    c.full += full;
    c.partial += partial;
    counts_.texels_tested += texels;
    if (!steps32_) counts_.step64_rects += partial;
  }

  void test_texels(const TexelRect& r) {
    counts_.texels_tested += uint64_t(r.col1 - r.col0 + 1) * uint64_t(r.row1 - r.row0 + 1);
    if (!steps32_) ++counts_.step64_rects;
  }

  const MapLayout& layout_;
  const int64_t* rows_;
  const SetupTriangle& tri_;
  TraversalCounts& counts_;
  bool steps32_ = true;
  int64_t row_offset_[3] = {};  // A_k 2^(sb-1) + C_k
};

}  // namespace

void count_hierarchy_events(const MapLayout& layout, const int64_t* rows, const SetupTriangle& tri,
                            const TexelRect& box, TraversalCounts& counts) {
  HierarchyCounter counter(layout, rows, tri, counts);
  const int shift = std::countr_zero(unsigned(layout.tile_size));
  for (int ty = box.row0 >> shift; ty <= box.row1 >> shift; ++ty) {
    const int row0 = std::max(box.row0, ty << shift);
    const int row1 = std::min(box.row1, ((ty + 1) << shift) - 1);
    for (int tx = box.col0 >> shift; tx <= box.col1 >> shift; ++tx) {
      counter.walk(TexelRect{std::max(box.col0, tx << shift),
                             std::min(box.col1, ((tx + 1) << shift) - 1), row0, row1});
    }
  }
}

}  // namespace logpsm::hw
