#include "hwmodel/traversal.h"

#include <algorithm>
#include <bit>

namespace logpsm::hw {
namespace {

enum class BlockClass { empty, full, partial };

// A texel rectangle [c0, c1] x [r0, r1] (inclusive), already intersected with the triangle's
// texel box.
struct Rect {
  int c0, c1, r0, r1;
};

// Walks one triangle through one bin. kInstrumented adds coverage counting and the tracing of
// trace.h (writer ids, tile accesses), each when its buffer is given; the plain instantiation
// compiles them away.
template <bool kInstrumented>
class TriangleWalker {
 public:
  TriangleWalker(const MapLayout& layout, const int64_t* rows, const TraversalTarget& target,
                 TraversalCounts& counts, TraversalScratch& scratch,
                 std::vector<uint32_t>* accesses)
      : layout_(layout),
        rows_(rows),
        target_(target),
        counts_(counts),
        scratch_(scratch),
        accesses_(accesses) {}

  void walk(const SetupTriangle& tri, uint32_t writer, Rect bin_rect, int bin_col0,
            int bin_row0) {
    tri_ = &tri;
    writer_ = writer;
    if (kInstrumented && target_.writer != nullptr) begin_access_stamps(bin_col0, bin_row0);
    const int sub = layout_.sub_block_size, block = layout_.block_size;
    // Direct paths: the texel box inside one sub-block or one block skips the levels above
    // (every texel box lies in one bin here, since the sizes divide the bin size).
    if (sub < block && tri.col0 / sub == tri.col1 / sub && tri.row0 / sub == tri.row1 / sub) {
      ++counts_.direct_sub_block;
      test_texels(bin_rect);
      return;
    }
    if (block < layout_.tile_size && tri.col0 / block == tri.col1 / block &&
        tri.row0 / block == tri.row1 / block) {
      ++counts_.direct_block;
      descend(bin_rect, 2);
      return;
    }
    visit(bin_rect, 0);
  }

 private:
  // Corner tests: E is linear in S and affine in P, and P_j is monotonic in j, so over the
  // rectangle max E = A S_(A>0 ? hi : lo) + B P_(B>0 ? hi : lo) + C, min E the opposite; all
  // exact in int64 (setup.h bit budget), so the classes are exact in linear and log mode.
  BlockClass classify(const Rect& r) const {
    const int sb = layout_.subtexel_bits;
    const int64_t half = layout_.s_half;
    const int64_t S_lo = (int64_t(r.c0) << sb) + half, S_hi = (int64_t(r.c1) << sb) + half;
    const int64_t P_lo = rows_[r.r0], P_hi = rows_[r.r1];
    bool accept = true;
    for (int k = 0; k < 3; ++k) {
      const int64_t A = tri_->A[k], B = tri_->B[k], C = tri_->C[k];
      const int64_t e_max = A * (A > 0 ? S_hi : S_lo) + B * (B > 0 ? P_hi : P_lo) + C;
      if (e_max < 0) return BlockClass::empty;
      const int64_t e_min = A * (A > 0 ? S_lo : S_hi) + B * (B > 0 ? P_lo : P_hi) + C;
      accept &= e_min >= 0;
    }
    return accept ? BlockClass::full : BlockClass::partial;
  }

  LevelCounts& level_counts(int level) {
    return level == 0 ? counts_.bins : level == 1 ? counts_.blocks : counts_.sub_blocks;
  }
  // Block size of a level; a level whose size equals its parent's is skipped.
  int level_size(int level) const {
    return level == 0 ? layout_.tile_size : level == 1 ? layout_.block_size : layout_.sub_block_size;
  }

  void visit(const Rect& r, int level) {
    LevelCounts& counts = level_counts(level);
    switch (classify(r)) {
      case BlockClass::empty:
        ++counts.empty;
        return;
      case BlockClass::full:
        ++counts.full;
        fill(r);
        return;
      case BlockClass::partial:
        ++counts.partial;
        descend(r, level + 1);
        return;
    }
  }

  // r is partial at the level above `level`: split it into the blocks of `level` (skipping
  // levels no smaller than their parent), or test texel by texel below the last level.
  void descend(const Rect& r, int level) {
    while (level <= 2 && level_size(level) >= level_size(level - 1)) ++level;
    if (level > 2) {
      test_texels(r);
      return;
    }
    const int size = level_size(level);
    for (int by = r.r0 / size; by <= r.r1 / size; ++by) {
      const int r0 = std::max(r.r0, by * size), r1 = std::min(r.r1, by * size + size - 1);
      for (int bx = r.c0 / size; bx <= r.c1 / size; ++bx) {
        const int c0 = std::max(r.c0, bx * size), c1 = std::min(r.c1, bx * size + size - 1);
        visit(Rect{c0, c1, r0, r1}, level);
      }
    }
  }

  // Trivially accepted rectangle: every texel is covered.
  void fill(const Rect& r) {
    const DepthPlane& plane = tri_->depth;
    counts_.texels_covered += uint64_t(r.c1 - r.c0 + 1) * uint64_t(r.r1 - r.r0 + 1);
    for (int j = r.r0; j <= r.r1; ++j) {
      const double base = plane.row_base(rows_[j]);
      const size_t row = size_t(j) * size_t(layout_.width);
      for (int i = r.c0; i <= r.c1; ++i) shade(plane.at(base, i), row, i, j);
    }
  }

  void test_texels(const Rect& r) {
    const SetupTriangle& tri = *tri_;
    const DepthPlane& plane = tri.depth;
    const int sb = layout_.subtexel_bits;
    const int64_t S_lo = (int64_t(r.c0) << sb) + layout_.s_half;
    counts_.texels_tested += uint64_t(r.c1 - r.c0 + 1) * uint64_t(r.r1 - r.r0 + 1);
    // One column is 2^sb units of S: the per-column step of E_k is A_k 2^sb.
    const int64_t A0 = tri.A[0] << sb, A1 = tri.A[1] << sb, A2 = tri.A[2] << sb;
    uint64_t covered = 0;
    for (int j = r.r0; j <= r.r1; ++j) {
      // Per row: E from the row table's P_j (no running products across rows or blocks), then
      // stepped by A per column.
      const int64_t P = rows_[j];
      int64_t e0 = tri.A[0] * S_lo + tri.B[0] * P + tri.C[0];
      int64_t e1 = tri.A[1] * S_lo + tri.B[1] * P + tri.C[1];
      int64_t e2 = tri.A[2] * S_lo + tri.B[2] * P + tri.C[2];
      const double base = plane.row_base(P);
      const size_t row = size_t(j) * size_t(layout_.width);
      for (int i = r.c0; i <= r.c1; ++i) {
        if ((e0 | e1 | e2) >= 0) {  // all three non-negative: sign bits clear
          ++covered;
          shade(plane.at(base, i), row, i, j);
        }
        e0 += A0;
        e1 += A1;
        e2 += A2;
      }
    }
    counts_.texels_covered += covered;
  }

  // Depth unit: clamp, quantize, LESS, write.
  void shade(double z, size_t row, int i, int j) {
    const size_t index = row + size_t(i);
    const bool trace = kInstrumented && target_.writer != nullptr;
    if constexpr (kInstrumented) {
      if (target_.coverage != nullptr) ++target_.coverage[index];
      if (trace) touch(i, j);
    }
    const uint32_t q = quantize_depth(z, target_.depth_max);
    if (q < target_.depth[index]) {
      target_.depth[index] = q;
      ++counts_.depth_passed;
      if (trace) target_.writer[index] = writer_;
    }
  }

  // Tile-access tracing: a stamp per depth tile of the bin, fresh per (triangle, bin), so each
  // tile is recorded once per triangle in the order first touched.
  void begin_access_stamps(int bin_col0, int bin_row0) {
    const int shift = target_.access_tile_shift;
    tile_x0_ = bin_col0 >> shift;
    tile_y0_ = bin_row0 >> shift;
    stamp_stride_ = std::max(1, layout_.tile_size >> shift);
    const size_t needed = size_t(stamp_stride_) * size_t(stamp_stride_);
    if (scratch_.stamp.size() < needed) scratch_.stamp.assign(needed, 0);
    if (++scratch_.next_stamp == 0) {  // wrapped: forget every stamp
      std::fill(scratch_.stamp.begin(), scratch_.stamp.end(), 0);
      scratch_.next_stamp = 1;
    }
    stamp_ = scratch_.next_stamp;
  }
  void touch(int i, int j) {
    const int shift = target_.access_tile_shift;
    const int tx = i >> shift, ty = j >> shift;
    uint32_t& s = scratch_.stamp[size_t(ty - tile_y0_) * size_t(stamp_stride_) + size_t(tx - tile_x0_)];
    if (s == stamp_) return;
    s = stamp_;
    accesses_->push_back(uint32_t(ty) * uint32_t(target_.access_tiles_x) + uint32_t(tx));
  }

  const MapLayout& layout_;
  const int64_t* rows_;
  const TraversalTarget& target_;
  TraversalCounts& counts_;
  TraversalScratch& scratch_;
  std::vector<uint32_t>* accesses_;
  const SetupTriangle* tri_ = nullptr;
  uint32_t writer_ = 0;
  int tile_x0_ = 0, tile_y0_ = 0, stamp_stride_ = 1;
  uint32_t stamp_ = 0;
};

template <bool kInstrumented>
void traverse_tile_impl(const MapLayout& layout, const int64_t* rows,
                        std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                        int tile_x, int tile_y, const TraversalTarget& target,
                        TraversalCounts& counts, TraversalScratch& scratch,
                        std::vector<uint32_t>* accesses) {
  const int T = layout.tile_size;
  const int bin_col0 = tile_x * T, bin_col1 = std::min(bin_col0 + T, layout.width) - 1;
  const int bin_row0 = tile_y * T, bin_row1 = std::min(bin_row0 + T, layout.height) - 1;
  TriangleWalker<kInstrumented> walker(layout, rows, target, counts, scratch, accesses);
  for (const uint32_t index : entries) {
    const SetupTriangle& tri = triangles[index];
    // The texel rectangle: bin intersected with the triangle's texel box.
    const Rect r{std::max(bin_col0, tri.col0), std::min(bin_col1, tri.col1),
                 std::max(bin_row0, tri.row0), std::min(bin_row1, tri.row1)};
    walker.walk(tri, target.writer_base + index + 1, r, bin_col0, bin_row0);
  }
}

}  // namespace

void traverse_tile(const MapLayout& layout, const int64_t* rows,
                   std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                   int tile_x, int tile_y, const TraversalTarget& target, TraversalCounts& counts,
                   TraversalScratch& scratch, std::vector<uint32_t>* accesses) {
  if (target.writer != nullptr || target.coverage != nullptr) {
    traverse_tile_impl<true>(layout, rows, triangles, entries, tile_x, tile_y, target, counts,
                             scratch, accesses);
  } else {
    traverse_tile_impl<false>(layout, rows, triangles, entries, tile_x, tile_y, target, counts,
                              scratch, accesses);
  }
}

}  // namespace logpsm::hw
