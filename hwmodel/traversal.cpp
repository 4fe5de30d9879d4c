#include "hwmodel/traversal.h"

#include <algorithm>

namespace logpsm::hw {
namespace {

// Depth unit: clamp, quantize, LESS, write.
template <bool kCountCoverage>
inline void shade_texel(double z, uint32_t* depth_texel, uint32_t* coverage_texel, double depth_max,
                        uint64_t& passed) {
  if constexpr (kCountCoverage) ++*coverage_texel;
  const uint32_t q = quantize_depth(z, depth_max);
  if (q < *depth_texel) {
    *depth_texel = q;
    ++passed;
  }
}

template <bool kCountCoverage>
void traverse_tile_impl(const MapLayout& layout, const int64_t* rows,
                        std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                        int tile_x, int tile_y, const TraversalTarget& target,
                        TraversalCounts& counts) {
  const int T = layout.tile_size;
  const int tile_col0 = tile_x * T, tile_col1 = std::min(tile_col0 + T, layout.width) - 1;
  const int tile_row0 = tile_y * T, tile_row1 = std::min(tile_row0 + T, layout.height) - 1;
  const size_t width = size_t(layout.width);
  const int sb = layout.subtexel_bits;
  const int64_t half = layout.s_half;
  const double depth_max = target.depth_max;
  uint64_t rejected = 0, accepted = 0, partial = 0, tested = 0, covered = 0, passed = 0;

  for (const uint32_t index : entries) {
    const SetupTriangle& tri = triangles[index];
    // The texel rectangle: tile intersected with the triangle's texel box.
    const int c0 = std::max(tile_col0, tri.col0), c1 = std::min(tile_col1, tri.col1);
    const int r0 = std::max(tile_row0, tri.row0), r1 = std::min(tile_row1, tri.row1);
    const int64_t S_lo = (int64_t(c0) << sb) + half, S_hi = (int64_t(c1) << sb) + half;
    const int64_t P_lo = rows[r0], P_hi = rows[r1];
    // Corner tests: E is linear in S and affine in P, and P_j is monotonic in j, so over the
    // rectangle max E = A S_(A>0 ? hi : lo) + B P_(B>0 ? hi : lo) + C, min E the opposite.
    bool reject = false, accept = true;
    for (int k = 0; k < 3; ++k) {
      const int64_t A = tri.A[k], B = tri.B[k], C = tri.C[k];
      const int64_t e_max = A * (A > 0 ? S_hi : S_lo) + B * (B > 0 ? P_hi : P_lo) + C;
      const int64_t e_min = A * (A > 0 ? S_lo : S_hi) + B * (B > 0 ? P_lo : P_hi) + C;
      reject |= e_max < 0;
      accept &= e_min >= 0;
    }
    if (reject) {
      ++rejected;
      continue;
    }
    const DepthPlane& plane = tri.depth;
    if (accept) {
      ++accepted;
      covered += uint64_t(c1 - c0 + 1) * uint64_t(r1 - r0 + 1);
      for (int j = r0; j <= r1; ++j) {
        const double base = plane.row_base(rows[j]);
        uint32_t* depth_row = target.depth + size_t(j) * width;
        uint32_t* coverage_row = kCountCoverage ? target.coverage + size_t(j) * width : nullptr;
        for (int i = c0; i <= c1; ++i) {
          shade_texel<kCountCoverage>(plane.at(base, i), depth_row + i,
                                      kCountCoverage ? coverage_row + i : nullptr, depth_max,
                                      passed);
        }
      }
      continue;
    }
    ++partial;
    tested += uint64_t(c1 - c0 + 1) * uint64_t(r1 - r0 + 1);
    // One column is 2^sb units of S: the per-column step of E_k is A_k 2^sb.
    const int64_t A0 = tri.A[0] << sb, A1 = tri.A[1] << sb, A2 = tri.A[2] << sb;
    for (int j = r0; j <= r1; ++j) {
      // Per row: E from the row table's P_j (no running products across rows or tiles), then
      // stepped by A per column.
      const int64_t P = rows[j];
      int64_t e0 = tri.A[0] * S_lo + tri.B[0] * P + tri.C[0];
      int64_t e1 = tri.A[1] * S_lo + tri.B[1] * P + tri.C[1];
      int64_t e2 = tri.A[2] * S_lo + tri.B[2] * P + tri.C[2];
      const double base = plane.row_base(P);
      uint32_t* depth_row = target.depth + size_t(j) * width;
      uint32_t* coverage_row = kCountCoverage ? target.coverage + size_t(j) * width : nullptr;
      for (int i = c0; i <= c1; ++i) {
        if ((e0 | e1 | e2) >= 0) {  // all three non-negative: sign bits clear
          ++covered;
          shade_texel<kCountCoverage>(plane.at(base, i), depth_row + i,
                                      kCountCoverage ? coverage_row + i : nullptr, depth_max,
                                      passed);
        }
        e0 += A0;
        e1 += A1;
        e2 += A2;
      }
    }
  }
  counts.tiles_trivially_rejected += rejected;
  counts.tiles_trivially_accepted += accepted;
  counts.tiles_partial += partial;
  counts.texels_tested += tested;
  counts.texels_covered += covered;
  counts.depth_passed += passed;
}

}  // namespace

void traverse_tile(const MapLayout& layout, const int64_t* rows,
                   std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                   int tile_x, int tile_y, const TraversalTarget& target, TraversalCounts& counts) {
  if (target.coverage != nullptr) {
    traverse_tile_impl<true>(layout, rows, triangles, entries, tile_x, tile_y, target, counts);
  } else {
    traverse_tile_impl<false>(layout, rows, triangles, entries, tile_x, tile_y, target, counts);
  }
}

}  // namespace logpsm::hw
