// Hierarchical traversal and the depth unit (traversal.h); the arithmetic is written down in
// docs/hardware-model.md ("Binning and hierarchical traversal", "Depth unit").
//
// Edge values in a bin. E_k(S_i, P_j) = A_k S_i + B_k P_j + C_k with S_i = i 2^sb + 2^(sb-1).
// Since A_k i 2^sb is a multiple of 2^sb,
//   e_k(i, j) = floor(E_k(S_i, P_j) / 2^sb) = A_k i + r_k(j),  r_k(j) = floor((A_k 2^(sb-1) +
//   B_k P_j + C_k) / 2^sb),
// and e_k >= 0 iff E_k >= 0 (floor by a positive power of two keeps the sign), so the texel
// test and the corner classification work on e exactly. r_k(j) is computed once per row of a
// (triangle, bin) pair from the row table (64-bit setup: two products), never as a running sum
// across rows, blocks or bins; r_k is monotonic in j (P_j is increasing), so corner values still
// bound a rectangle.
//
// 32-bit stepping. Inside a bin of the model's tile size T a row segment has at most T texels
// (the functional traversal's larger bins step edge lanes only over rectangles at most T wide,
// traversal_kernel.inc, walk). If |A_k| T <= 2^30
// (SetupTriangle::steps32, checked at setup for all three edges), the row's start value may be
// saturated to +-(2^30 - 1) without changing any sign in the segment: a true start beyond the
// bound keeps its sign for T - 1 steps of at most |A_k| (T - 1) < 2^30 - 1, and so does the
// saturated one, and |e + A_k i| < 2^31. So lanes are int32 (8 per chunk). Triangles over the
// budget (|dP| > 2^30 / T P units: in log maps, edges spanning more than 2^(30 - pb) / T of the
// map in p) step in int64 lanes with the same code; counted as traversal.triangles_step64.
//
// Chunks. A row segment [c0, c1] is processed 8 texels at a time; every chunk lies inside the bin
// (the last chunk is moved left to end at the bin's last column and the lanes outside the segment
// are masked), so no chunk touches a texel of another bin and bins stay independent. Per chunk:
// three lane adds per edge, one OR and a sign test, the depth plane as int64 lanes z = base +
// dZi (i - col_ref), a clamp, a shift, LESS and a select: no per-texel branch.
#include "hwmodel/traversal.h"

#include "hwmodel/depth_lanes.h"
#include "hwmodel/row_span.h"
#include "logpsm/hw/trace.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <type_traits>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>  // the AVX2 copy's row loop (row_avx2)
#endif

namespace logpsm::hw {
namespace {
enum class BlockClass { empty, full, partial };
// A texel rectangle [c0, c1] x [r0, r1] (inclusive), already intersected with the triangle's
// texel box.
struct Rect {
  int c0, c1, r0, r1;
};
constexpr int32_t kSaturate32 = (int32_t{1} << 30) - 1;
}  // namespace

// Three copies of the kernel: the baseline (SSE2 on x86-64, 4 lanes) and, on x86-64 with GCC,
// an AVX2 copy (8 lanes) and an AVX-512 one (16-lane rows), chosen at run time. All are the same
// integer arithmetic, so the map and the counters do not depend on the machine.
namespace kernel_base {
namespace {
#define LOGPSM_HW_LANES 4
#include "hwmodel/traversal_kernel.inc"
#undef LOGPSM_HW_LANES
}  // namespace
}  // namespace kernel_base

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define LOGPSM_HW_AVX2 1
#pragma GCC push_options
#pragma GCC target("avx2")
namespace kernel_avx2 {
namespace {
#define LOGPSM_HW_LANES 8
#define LOGPSM_HW_AVX2_ROW 1  // the row loop in AVX2 intrinsics (traversal_kernel.inc, row_avx2)
#include "hwmodel/traversal_kernel.inc"
#undef LOGPSM_HW_AVX2_ROW
#undef LOGPSM_HW_LANES
}  // namespace
}  // namespace kernel_avx2
#pragma GCC pop_options
// The AVX-512 copy: the AVX2 copy with its row loop in 16-lane AVX-512 (row_avx512: masked
// loads and stores, 64-bit min/max, the narrowing by one permute).
#pragma GCC push_options
#pragma GCC target("avx2,bmi2,avx512f,avx512dq,avx512bw,avx512vl")
namespace kernel_avx512 {
namespace {
#define LOGPSM_HW_LANES 8
#define LOGPSM_HW_AVX2_ROW 1
#define LOGPSM_HW_AVX512_ROW 1
#include "hwmodel/traversal_kernel.inc"
#undef LOGPSM_HW_AVX512_ROW
#undef LOGPSM_HW_AVX2_ROW
#undef LOGPSM_HW_LANES
}  // namespace
}  // namespace kernel_avx512
#pragma GCC pop_options
#endif

void prefetch_bin(const MapLayout& layout, const uint32_t* depth, BinSize bin, int tile_x,
                  int tile_y) {
  const int col0 = tile_x * bin.width, col1 = std::min(col0 + bin.width, layout.width) - 1;
  const int row0 = tile_y * bin.height, row1 = std::min(row0 + bin.height, layout.height) - 1;
  constexpr int kLineTexels = 16;  // 64-byte lines
  for (int j = row0; j <= row1; ++j) {
    const uint32_t* row = depth + size_t(j) * size_t(layout.width);
    for (int i = col0; i <= col1; i += kLineTexels) __builtin_prefetch(row + i, 1, 3);
    __builtin_prefetch(row + col1, 1, 3);
  }
}

namespace {
enum class KernelCopy { baseline, avx2, avx512 };
// The copy a request runs on this machine: the widest it supports, at most the one requested.
KernelCopy kernel_copy(RasterConfig::Kernel requested) {
#ifdef LOGPSM_HW_AVX2
  // Properties of the machine (and its OS: the checks include the saved register state), fixed
  // for the process.
  static const bool avx2 = __builtin_cpu_supports("avx2");
  static const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                             __builtin_cpu_supports("avx512dq") &&
                             __builtin_cpu_supports("avx512bw") &&
                             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("bmi2");
  if (avx512 && requested == RasterConfig::Kernel::automatic) return KernelCopy::avx512;
  if (avx2 && requested != RasterConfig::Kernel::baseline) return KernelCopy::avx2;
#else
  (void)requested;
#endif
  return KernelCopy::baseline;
}
}  // namespace

const char* kernel_instruction_set(RasterConfig::Kernel requested) {
  switch (kernel_copy(requested)) {
    case KernelCopy::avx512:
      return "avx512";
    case KernelCopy::avx2:
      return "avx2";
    case KernelCopy::baseline:
      break;
  }
  return "baseline";
}

void traverse_tile(const MapLayout& layout, const int64_t* rows,
                   std::span<const SetupTriangle> triangles, std::span<const uint32_t> entries,
                   int tile_x, int tile_y, const TraversalTarget& target, TraversalCounts& counts,
                   TraversalScratch& scratch, std::vector<uint32_t>* accesses) {
  switch (kernel_copy(target.kernel)) {
#ifdef LOGPSM_HW_AVX2
    case KernelCopy::avx512:
      kernel_avx512::traverse_tile_any(layout, rows, triangles, entries, tile_x, tile_y, target,
                                       counts, scratch, accesses);
      return;
    case KernelCopy::avx2:
      kernel_avx2::traverse_tile_any(layout, rows, triangles, entries, tile_x, tile_y, target,
                                     counts, scratch, accesses);
      return;
#endif
    default:
      kernel_base::traverse_tile_any(layout, rows, triangles, entries, tile_x, tile_y, target,
                                     counts, scratch, accesses);
  }
}

}  // namespace logpsm::hw
