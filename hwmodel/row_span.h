#pragma once
// The exact span of columns a triangle covers in one row (traversal_kernel.inc, row_spans): edge k
// covers column i of row j iff A_k i + e_k >= 0 (e_k = r_k(j), traversal.cpp), a half-line bounded
// at x = -e_k / A_k. In double, x = -e_k (1 / A_k) is within 2^-31 of the true value for
// |x| < 2^20 (one rounding of 1 / A_k, one of the product, e_k exact below 2^53 and relative error
// below 2^-51 above) and far outside any map otherwise; it is clamped to [x_lo, x_hi], two columns
// beyond the rectangle on either side. The rounded bound n is then at most one column from the
// true one, which two exact integer tests settle, because coverage is monotonic along the row.
#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define LOGPSM_HW_ROW_SPAN4 1  // covered_columns4 (AVX2) and covered_columns8 (AVX-512)
#endif

namespace logpsm::hw {

// x = clamp(-e (1 / A), x_lo, x_hi) in double.
inline double clamped_bound(int64_t e, double inverse_a, double x_lo, double x_hi) {
  return std::clamp(-double(e) * inverse_a, x_lo, x_hi);
}
// From x = clamped_bound(e, 1 / A, ...): for A > 0 the first column i with A i + e >= 0, for
// A < 0 the last. Columns outside the clamp window [x_lo + 1, x_hi - 1] come back as any value on
// the correct side of it (the caller intersects with its rectangle). The two exact tests run for
// every x, not only for those near an integer: a branch to skip them would depend on the data
// (edges through texel centres, clamped values) and mispredict more than the tests cost.
inline int64_t first_covered_column(int64_t A, int64_t e, double x) {
  const int64_t n = int64_t(std::ceil(x));
  return n - 1 + int64_t(A * (n - 1) + e < 0) + int64_t(A * n + e < 0);
}
inline int64_t last_covered_column(int64_t A, int64_t e, double x) {
  const int64_t n = int64_t(std::floor(x));
  return n + 1 - int64_t(A * (n + 1) + e < 0) - int64_t(A * n + e < 0);
}

// One edge that bounds the span of a row: A_k, B_k, the row-independent part of r_k
// (A_k 2^(sb-1) + C_k) and 1 / A_k. Left edges have A > 0, right edges A < 0.
struct RowSpanEdge {
  int64_t A, B, offset;
  double inverse_a;
};
struct RowSpanEdges {
  RowSpanEdge left[3], right[3];
  int n_left = 0, n_right = 0;
};

// The covered columns [lo, hi] of row P within [c0, c1] (lo > hi: none).
inline void covered_columns(const RowSpanEdges& edges, int64_t P, int sb, int64_t c0, int64_t c1,
                            int64_t& lo, int64_t& hi) {
  const double x_lo = double(c0) - 2.0, x_hi = double(c1) + 2.0;
  lo = c0;
  hi = c1;
  for (int a = 0; a < edges.n_left; ++a) {
    const RowSpanEdge& edge = edges.left[a];
    const int64_t e = (edge.B * P + edge.offset) >> sb;  // r_k(j)
    lo =
        std::max(lo, first_covered_column(edge.A, e, clamped_bound(e, edge.inverse_a, x_lo, x_hi)));
  }
  for (int a = 0; a < edges.n_right; ++a) {
    const RowSpanEdge& edge = edges.right[a];
    const int64_t e = (edge.B * P + edge.offset) >> sb;
    hi = std::min(hi, last_covered_column(edge.A, e, clamped_bound(e, edge.inverse_a, x_lo, x_hi)));
  }
}

#ifdef LOGPSM_HW_ROW_SPAN4
// covered_columns for four rows at once in AVX2: the same integers and the same double roundings
// in 64-bit lanes (x = e (-1 / A) is the scalar -e (1 / A) exactly, negation being exact), so the
// spans are covered_columns' bit for bit. AVX2 has no 64-bit multiply, arithmetic shift or
// int64 <-> double conversion, so the lanes need what covered_columns4_fits checks: |B| < 2^31
// and 0 <= P < 2^62 (products of 32-bit halves), |B P + offset| < 2^61 and |r_k| < 2^50 at the
// first and the last row (r_k is monotonic in the row, so at every row between: exact in double,
// and within the 2^52 + 2^51 conversion trick), and columns within +-2^30.
enum class RowSpanLanes { none, narrow, wide };
inline RowSpanLanes covered_columns4_fits(const RowSpanEdges& edges, int64_t P_first,
                                          int64_t P_last, int sb, int64_t c0, int64_t c1) {
  constexpr int64_t k31 = int64_t{1} << 31, k50 = int64_t{1} << 50, k30 = int64_t{1} << 30;
  if (P_first < 0 || P_last >= (int64_t{1} << 62) || c0 < -k30 || c1 > k30) {
    return RowSpanLanes::none;
  }
  bool wide = P_last >= k31;
  const auto fits = [&](const RowSpanEdge& edge) {
    // B P + offset before the shift within +-2^61 (the lanes' arithmetic shift adds 2^62), and
    // r_k after it within +-2^50; both are monotonic in P, so the two ends bound every row.
    const int64_t v0 = edge.B * P_first + edge.offset, v1 = edge.B * P_last + edge.offset;
    constexpr int64_t k61 = int64_t{1} << 61;
    if (!(edge.B > -k31 && edge.B < k31 && v0 > -k61 && v0 < k61 && v1 > -k61 && v1 < k61))
      return false;
    const int64_t e0 = v0 >> sb, e1 = v1 >> sb;
    return e0 > -k50 && e0 < k50 && e1 > -k50 && e1 < k50;
  };
  for (int a = 0; a < edges.n_left; ++a) {
    if (!fits(edges.left[a])) return RowSpanLanes::none;
    wide |= edges.left[a].A >= k31;
  }
  for (int a = 0; a < edges.n_right; ++a) {
    if (!fits(edges.right[a])) return RowSpanLanes::none;
    wide |= edges.right[a].A <= -k31;
  }
  return wide ? RowSpanLanes::wide : RowSpanLanes::narrow;
}

// The constants of covered_columns4's lanes.
struct RowSpan4Constants {
  __m128i shift;                // sb
  __m256i low31;                // 2^31 - 1
  __m256i bias, bias_shifted;   // 2^62, 2^62 >> sb: the arithmetic shift
  __m256i magic_i;              // the bits of 2^52 + 2^51: int64 <-> double
  __m256d magic_d, x_lo, x_hi;  // 2^52 + 2^51, the clamp window
};
// A n for |n| < 2^31 and any A of the edge budget: A = A_hi 2^31 + A_lo with A_lo in [0, 2^31),
// two exact 32 x 32 -> 64-bit products (edges spanning much of a log map in p have |A| > 2^31).
template <bool kWide>
[[gnu::target("avx2")]] inline __m256i times_column(const RowSpanEdge& edge, const __m256i& n) {
  if constexpr (!kWide) return _mm256_mul_epi32(_mm256_set1_epi64x(edge.A), n);  // |A| < 2^31
  const __m256i low = _mm256_mul_epi32(_mm256_set1_epi64x(edge.A & ((int64_t{1} << 31) - 1)), n);
  const __m256i high = _mm256_mul_epi32(_mm256_set1_epi64x(edge.A >> 31), n);
  return _mm256_add_epi64(low, _mm256_slli_epi64(high, 31));
}
// r_k of the four rows and the rounded bound n (ceil for a left edge, floor for a right one).
// kRounding is a template argument because _mm256_round_pd takes an immediate, which an
// unoptimised build does not propagate from a function argument.
template <bool kWide, int kRounding>
[[gnu::target("avx2")]] inline void row_span_bound4(const RowSpanEdge& edge, const __m256i& rows,
                                                    const RowSpan4Constants& c, __m256i& e,
                                                    __m256i& n) {
  // B P as B P_lo + (B P_hi) 2^31 with P = P_hi 2^31 + P_lo: two exact 32 x 32 -> 64 products
  // (log maps' row positions exceed 2^31).
  const __m256i B = _mm256_set1_epi64x(edge.B);
  if constexpr (kWide) {
    const __m256i low_part = _mm256_mul_epi32(_mm256_and_si256(rows, c.low31), B);
    const __m256i high_part =
        _mm256_slli_epi64(_mm256_mul_epi32(_mm256_srli_epi64(rows, 31), B), 31);
    e = _mm256_add_epi64(_mm256_add_epi64(low_part, high_part), _mm256_set1_epi64x(edge.offset));
  } else {  // P < 2^31
    e = _mm256_add_epi64(_mm256_mul_epi32(rows, B), _mm256_set1_epi64x(edge.offset));
  }
  // Arithmetic shift of |v| < 2^62: logical shift of v + 2^62, minus 2^62 >> sb.
  e = _mm256_sub_epi64(_mm256_srl_epi64(_mm256_add_epi64(e, c.bias), c.shift), c.bias_shifted);
  // int64 -> double for |v| < 2^51: add the bits of 2^52 + 2^51, reinterpret, subtract it.
  const __m256d ed = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_add_epi64(e, c.magic_i)), c.magic_d);
  __m256d x = _mm256_mul_pd(ed, _mm256_set1_pd(-edge.inverse_a));
  x = _mm256_min_pd(_mm256_max_pd(x, c.x_lo), c.x_hi);
  x = _mm256_round_pd(x, kRounding | _MM_FROUND_NO_EXC);
  n = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(x, c.magic_d)), c.magic_i);
}

// kWide: some |A| >= 2^31 or P >= 2^31 (covered_columns4_fits says which); the narrow lanes save
// the split products.
template <bool kWide>
[[gnu::target("avx2")]] inline void covered_columns4(const RowSpanEdges& edges, const int64_t P[4],
                                                     int sb, int64_t c0, int64_t c1, int64_t lo[4],
                                                     int64_t hi[4]) {
  RowSpan4Constants c;
  c.shift = _mm_cvtsi32_si128(sb);
  c.low31 = _mm256_set1_epi64x((int64_t{1} << 31) - 1);
  c.bias = _mm256_set1_epi64x(int64_t{1} << 62);
  c.bias_shifted = _mm256_set1_epi64x((int64_t{1} << 62) >> sb);
  c.magic_i = _mm256_set1_epi64x(0x4338000000000000);
  c.magic_d = _mm256_castsi256_pd(c.magic_i);
  c.x_lo = _mm256_set1_pd(double(c0) - 2.0);
  c.x_hi = _mm256_set1_pd(double(c1) + 2.0);
  const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi64x(1);
  const __m256i rows = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(P));
  __m256i low = _mm256_set1_epi64x(c0), high = _mm256_set1_epi64x(c1);
  for (int a = 0; a < edges.n_left; ++a) {  // n - 1 + [A (n - 1) + e < 0] + [A n + e < 0]
    const RowSpanEdge& edge = edges.left[a];
    __m256i e, n;
    row_span_bound4<kWide, _MM_FROUND_TO_POS_INF>(edge, rows, c, e, n);
    const __m256i A = _mm256_set1_epi64x(edge.A);
    const __m256i at_n = _mm256_add_epi64(times_column<kWide>(edge, n), e);
    const __m256i at_before = _mm256_sub_epi64(at_n, A);
    __m256i first = _mm256_sub_epi64(n, one);
    first = _mm256_sub_epi64(first, _mm256_cmpgt_epi64(zero, at_before));  // mask: -1 or 0
    first = _mm256_sub_epi64(first, _mm256_cmpgt_epi64(zero, at_n));
    low = _mm256_blendv_epi8(low, first, _mm256_cmpgt_epi64(first, low));
  }
  for (int a = 0; a < edges.n_right; ++a) {  // n + 1 - [A (n + 1) + e < 0] - [A n + e < 0]
    const RowSpanEdge& edge = edges.right[a];
    __m256i e, n;
    row_span_bound4<kWide, _MM_FROUND_TO_NEG_INF>(edge, rows, c, e, n);
    const __m256i A = _mm256_set1_epi64x(edge.A);
    const __m256i at_n = _mm256_add_epi64(times_column<kWide>(edge, n), e);
    const __m256i at_after = _mm256_add_epi64(at_n, A);
    __m256i last = _mm256_add_epi64(n, one);
    last = _mm256_add_epi64(last, _mm256_cmpgt_epi64(zero, at_after));
    last = _mm256_add_epi64(last, _mm256_cmpgt_epi64(zero, at_n));
    high = _mm256_blendv_epi8(high, last, _mm256_cmpgt_epi64(high, last));
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(lo), low);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(hi), high);
}

// covered_columns for eight rows at once in AVX-512 (F, DQ): the same integers and the same double
// roundings in 64-bit lanes, with none of covered_columns4's range conditions: AVX-512 has the
// exact 64-bit multiply (the low half, as the scalar int64 product), the arithmetic shift and the
// int64 <-> double conversions (rounding to nearest, as the scalar cast; the bound is an integer
// within the clamp window when it is converted back). Clamp and rounding use the masked forms
// with every lane selected: GCC 12's unmasked ones read an undefined register and warn.
// The bound one edge puts on the spans of the eight rows (P in `rows`): for a left edge (kLeft)
// the first covered column n - 1 + [A (n - 1) + e < 0] + [A n + e < 0] with n the ceiling of the
// clamped x, for a right edge the last, n + 1 - [A (n + 1) + e < 0] - [A n + e < 0] with n the
// floor: covered_columns' first_/last_covered_column in lanes.
template <bool kLeft>
[[gnu::target("avx2,avx512f,avx512dq"), gnu::always_inline]] inline __m512i edge_bound8(
    const RowSpanEdge& edge, const __m512i& rows, int sb, const __m512d& x_lo,
    const __m512d& x_hi) {
  using Int64Lanes = int64_t __attribute__((vector_size(64)));
  constexpr __mmask8 kAll = 0xFF;
  constexpr int kRounding = kLeft ? _MM_FROUND_TO_POS_INF : _MM_FROUND_TO_NEG_INF;
  const __m512i v = _mm512_add_epi64(_mm512_mullo_epi64(rows, _mm512_set1_epi64(edge.B)),
                                     _mm512_set1_epi64(edge.offset));
  const __m512i e = __m512i(Int64Lanes(v) >> sb);  // r_k (vpsraq)
  __m512d x = _mm512_mul_pd(_mm512_cvtepi64_pd(e), _mm512_set1_pd(-edge.inverse_a));
  x = _mm512_mask_min_pd(x, kAll, _mm512_mask_max_pd(x, kAll, x, x_lo), x_hi);
  x = _mm512_mask_roundscale_pd(x, kAll, x, kRounding | _MM_FROUND_NO_EXC);
  const __m512i n = _mm512_cvtpd_epi64(x);
  const __m512i A = _mm512_set1_epi64(edge.A), one = _mm512_set1_epi64(1);
  const __m512i at_n = _mm512_add_epi64(_mm512_mullo_epi64(A, n), e);
  // The neighbour outside the rounded bound: n - 1 for a left edge, n + 1 for a right one.
  const __m512i at_neighbour = kLeft ? _mm512_sub_epi64(at_n, A) : _mm512_add_epi64(at_n, A);
  __m512i bound = kLeft ? _mm512_sub_epi64(n, one) : _mm512_add_epi64(n, one);
  for (const __m512i& value : {at_neighbour, at_n}) {
    const __mmask8 negative = _mm512_movepi64_mask(value);
    bound = kLeft ? _mm512_mask_add_epi64(bound, negative, bound, one)
                  : _mm512_mask_sub_epi64(bound, negative, bound, one);
  }
  return bound;
}
[[gnu::target("avx2,avx512f,avx512dq")]] inline void covered_columns8(const RowSpanEdges& edges,
                                                                      const int64_t P[8], int sb,
                                                                      int64_t c0, int64_t c1,
                                                                      int64_t lo[8],
                                                                      int64_t hi[8]) {
  constexpr __mmask8 kAll = 0xFF;
  const __m512d x_lo = _mm512_set1_pd(double(c0) - 2.0), x_hi = _mm512_set1_pd(double(c1) + 2.0);
  const __m512i rows = _mm512_loadu_si512(P);
  __m512i low = _mm512_set1_epi64(c0), high = _mm512_set1_epi64(c1);
  for (int a = 0; a < edges.n_left; ++a) {
    low = _mm512_mask_max_epi64(low, kAll, low,
                                edge_bound8<true>(edges.left[a], rows, sb, x_lo, x_hi));
  }
  for (int a = 0; a < edges.n_right; ++a) {
    high = _mm512_mask_min_epi64(high, kAll, high,
                                 edge_bound8<false>(edges.right[a], rows, sb, x_lo, x_hi));
  }
  _mm512_storeu_si512(lo, low);
  _mm512_storeu_si512(hi, high);
}
#endif

}  // namespace logpsm::hw
