#include "hwmodel/setup_lanes.h"

#include <bit>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>

#include "hwmodel/round_lanes.h"

// The whole file for AVX-512 F and DQ (setup_lanes8 runs only where clip_lanes_available()).
#pragma GCC push_options
#pragma GCC target("avx2,avx512f,avx512dq")
namespace logpsm::hw {
namespace {

constexpr __mmask8 kAll = 0xFF;
using I64 = int64_t __attribute__((vector_size(64)));  // GCC vector extensions: exact int64 ops

// max(a, b) and min(a, b) on doubles as std::max / std::clamp compare them (the masked forms with
// every lane: GCC 12's unmasked ones read an undefined register and warn). MAXPD(a, b) returns b
// when a > b fails (equal or unordered), so max_pd(lo, x) = x < lo ? lo : x and min_pd(hi, x) =
// hi < x ? hi : x, NaN passing through as in std::clamp.
[[gnu::always_inline]] inline __m512d max_pd(__m512d a, __m512d b) {
  return _mm512_mask_max_pd(a, kAll, a, b);
}
[[gnu::always_inline]] inline __m512d min_pd(__m512d a, __m512d b) {
  return _mm512_mask_min_pd(a, kAll, a, b);
}
// setup_detail::round_half_away in lanes (round_lanes.h).
[[gnu::always_inline]] inline I64 round_half_away(__m512d x) {
  return I64(round_half_away8(x));
}
[[gnu::always_inline]] inline __m512d to_double(I64 x) {
  return _mm512_cvtepi64_pd(__m512i(x));
}
[[gnu::always_inline]] inline I64 load(const int64_t* p) {
  return I64(_mm512_load_si512(p));
}
[[gnu::always_inline]] inline void store(int64_t* p, I64 x) {
  _mm512_store_si512(p, __m512i(x));
}
[[gnu::always_inline]] inline I64 min64(I64 a, I64 b) {
  return a < b ? a : b;
}
[[gnu::always_inline]] inline I64 max64(I64 a, I64 b) {
  return a < b ? b : a;
}

// binner.cpp's approximate_log in lanes (ln x for x > 0 within ~1e-6): only a guess, which the
// row table then confirms or not.
[[gnu::always_inline]] inline __m512d approximate_log(__m512d x) {
  const I64 bits = I64(_mm512_castpd_si512(x));
  I64 exponent = ((bits >> 52) & 0x7FF) - 1023;
  __m512d m = _mm512_castsi512_pd(
      __m512i((bits & int64_t(0x000FFFFFFFFFFFFF)) | int64_t(0x3FF0000000000000)));
  const __mmask8 high = _mm512_cmp_pd_mask(m, _mm512_set1_pd(1.4142135623730951), _CMP_GT_OQ);
  m = _mm512_mask_mul_pd(m, high, m, _mm512_set1_pd(0.5));
  exponent =
      I64(_mm512_mask_add_epi64(__m512i(exponent), high, __m512i(exponent), _mm512_set1_epi64(1)));
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d u = _mm512_div_pd(_mm512_sub_pd(m, one), _mm512_add_pd(m, one));
  const __m512d u2 = _mm512_mul_pd(u, u);
  const __m512d series =
      _mm512_add_pd(one, _mm512_mul_pd(u2, _mm512_add_pd(_mm512_set1_pd(1.0 / 3.0),
                                                         _mm512_mul_pd(u2, _mm512_set1_pd(0.2)))));
  return _mm512_add_pd(_mm512_mul_pd(to_double(exponent), _mm512_set1_pd(0.6931471805599453)),
                       _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.0), u), series));
}
// The warp's guess of the first row at or above P (binner.cpp, guess_row), clamped to [0, n].
[[gnu::always_inline]] inline I64 guess_rows(const MapLayout& layout, int64_t n, I64 P) {
  const __m512d p = _mm512_mul_pd(to_double(P), _mm512_set1_pd(layout.p_unit));
  const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  __m512d t = _mm512_mul_pd(
      _mm512_set1_pd(layout.c0),
      approximate_log(_mm512_add_pd(one, _mm512_mul_pd(_mm512_set1_pd(layout.c1), p))));
  t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(p, zero, _CMP_LE_OQ), t, zero);
  t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(p, one, _CMP_GE_OQ), t, one);
  const I64 guess = I64(_mm512_cvttpd_epi64(
      _mm512_add_pd(_mm512_mul_pd(t, _mm512_set1_pd(double(layout.height))), _mm512_set1_pd(0.5))));
  return min64(max64(guess, I64{} + 0), I64{} + n);
}
// Lanes where j is the first index in [0, n] with rows[j] >= value: rows[j - 1] < value (or
// j = 0) and rows[j] >= value (or j = n).
[[gnu::always_inline]] inline __mmask8 confirmed(const int64_t* rows, int64_t n, I64 j, I64 value) {
  const __mmask8 has_before = _mm512_cmpgt_epi64_mask(__m512i(j), _mm512_setzero_si512());
  const __mmask8 has_at = _mm512_cmplt_epi64_mask(__m512i(j), _mm512_set1_epi64(n));
  const __m512i zero = _mm512_setzero_si512();
  const I64 before = I64(_mm512_mask_i64gather_epi64(zero, has_before, __m512i(j - 1), rows, 8));
  const I64 at = I64(_mm512_mask_i64gather_epi64(zero, has_at, __m512i(j), rows, 8));
  const __mmask8 below = _mm512_cmplt_epi64_mask(__m512i(before), __m512i(value));
  const __mmask8 reaches = _mm512_cmpge_epi64_mask(__m512i(at), __m512i(value));
  return (below | __mmask8(~has_before)) & (reaches | __mmask8(~has_at));
}

}  // namespace

void setup_lanes8(const MapLayout& layout, std::span<const int64_t> rows, const SnappedLanes& in,
                  SetupLanes& out) {
  I64 S[3], P[3];
  __m512d z[3];
  for (int k = 0; k < 3; ++k) {
    S[k] = load(in.S[k]);
    P[k] = load(in.P[k]);
    z[k] = _mm512_load_pd(in.z[k]);
  }
  // orient_counter_clockwise: twice the signed area; clockwise lanes swap vertices 1 and 2.
  const I64 area = (S[1] - S[0]) * (P[2] - P[0]) - (S[2] - S[0]) * (P[1] - P[0]);
  out.oriented = _mm512_cmpneq_epi64_mask(__m512i(area), _mm512_setzero_si512());
  const I64 clockwise = area < 0;  // -1 where the lanes swap
  const I64 S1 = clockwise ? S[2] : S[1], S2 = clockwise ? S[1] : S[2];
  const I64 P1 = clockwise ? P[2] : P[1], P2 = clockwise ? P[1] : P[2];
  const __mmask8 swap = _mm512_movepi64_mask(__m512i(clockwise));
  const __m512d z1 = _mm512_mask_blend_pd(swap, z[1], z[2]);
  const __m512d z2 = _mm512_mask_blend_pd(swap, z[2], z[1]);
  S[1] = S1;
  S[2] = S2;
  P[1] = P1;
  P[2] = P2;
  // setup_triangle's edges: E_k = A S + B P + C from vertex k to k + 1, C biased by -1 where the
  // edge is not owned (owns_edge: dP < 0, or dP == 0 and dS > 0).
  for (int k = 0; k < 3; ++k) {
    const int n = (k + 1) % 3;
    const I64 dS = S[n] - S[k], dP = P[n] - P[k];
    const I64 owned = (dP < 0) | ((dP == 0) & (dS > 0));  // -1 or 0
    store(out.A[k], -dP);
    store(out.B[k], dS);
    store(out.C[k], dP * S[k] - dS * P[k] - (owned + 1));
  }
  // set_depth_plane's floating-point part, operation for operation.
  const __m512d limit = _mm512_set1_pd(kDepthVertexLimit), low = _mm512_set1_pd(-kDepthVertexLimit);
  const auto zin = [&](__m512d x) { return min_pd(limit, max_pd(low, x)); };
  const __m512d z0c = zin(z[0]), z1c = zin(z1), z2c = zin(z2);
  const __m512d dS1 = to_double(S[1] - S[0]), dP1 = to_double(P[1] - P[0]);
  const __m512d dS2 = to_double(S[2] - S[0]), dP2 = to_double(P[2] - P[0]);
  const __m512d dz1 = _mm512_sub_pd(z1c, z0c), dz2 = _mm512_sub_pd(z2c, z0c);
  const __m512d det = to_double(clockwise ? -area : area);  // the oriented triangle's
  const __m512d z_scale = _mm512_set1_pd(depth_z_scale(layout));
  const __m512d a = _mm512_mul_pd(
      _mm512_div_pd(_mm512_sub_pd(_mm512_mul_pd(dz1, dP2), _mm512_mul_pd(dz2, dP1)), det), z_scale);
  const __m512d b = _mm512_mul_pd(
      _mm512_div_pd(_mm512_sub_pd(_mm512_mul_pd(dS1, dz2), _mm512_mul_pd(dS2, dz1)), det), z_scale);
  // The largest shift <= 62 with |a|, |b| 2^shift < 2^61, from the exponent of the larger.
  const __m512d magnitude = _mm512_castsi512_pd(_mm512_set1_epi64(INT64_MAX));
  const __m512d abs_a = _mm512_and_pd(a, magnitude), abs_b = _mm512_and_pd(b, magnitude);
  const __m512d largest =
      _mm512_mask_blend_pd(_mm512_cmp_pd_mask(abs_a, abs_b, _CMP_LT_OQ), abs_a, abs_b);  // std::max
  const I64 exponent = ((I64(_mm512_castpd_si512(largest)) >> 52) & 0x7FF) - 1023;
  const I64 clamped = min64(max64(60 - exponent, I64{} + 0), I64{} + 62);
  const __mmask8 positive = _mm512_cmp_pd_mask(largest, _mm512_setzero_pd(), _CMP_GT_OQ);
  const I64 shift = I64(_mm512_mask_blend_epi64(positive, _mm512_set1_epi64(62), __m512i(clamped)));
  const __m512d scale = _mm512_castsi512_pd(__m512i((shift + 1023) << 52));  // 2^shift
  store(out.Z0, round_half_away(_mm512_mul_pd(z0c, z_scale)));
  store(out.QS, round_half_away(_mm512_mul_pd(a, scale)));
  store(out.QP, round_half_away(_mm512_mul_pd(b, scale)));
  store(out.shift, shift);
  const int sb = layout.subtexel_bits;
  store(out.col_ref, S[0] >> sb);
  store(out.S0, S[0]);
  store(out.P0, P[0]);
  // vertex_box and compute_texel_box's linear rows and columns: ceil((min - half) / 2^sb) and
  // floor((max - half) / 2^sb), clamped to the map.
  const I64 S_min = min64(min64(S[0], S[1]), S[2]), S_max = max64(max64(S[0], S[1]), S[2]);
  const I64 P_min = min64(min64(P[0], P[1]), P[2]), P_max = max64(max64(P[0], P[1]), P[2]);
  store(out.vertex_box[0], S_min);
  store(out.vertex_box[1], S_max);
  store(out.vertex_box[2], P_min);
  store(out.vertex_box[3], P_max);
  const int64_t half = layout.s_half;
  store(out.box[0], max64(-((half - S_min) >> sb), I64{} + 0));
  store(out.box[1], min64((S_max - half) >> sb, I64{} + (layout.width - 1)));
  if (!layout.logarithmic) {
    store(out.box[2], max64(-((half - P_min) >> sb), I64{} + 0));
    store(out.box[3], min64((P_max - half) >> sb, I64{} + (layout.height - 1)));
    out.box_found = kAll;
    return;
  }
  // A log map's rows: [first row >= P_min, first row >= P_max + 1), from the warp's guesses.
  const int64_t n = int64_t(rows.size());
  const I64 first = guess_rows(layout, n, P_min), past = guess_rows(layout, n, P_max);
  out.box_found =
      confirmed(rows.data(), n, first, P_min) & confirmed(rows.data(), n, past, P_max + 1);
  store(out.box[2], first);
  store(out.box[3], past - 1);
}

}  // namespace logpsm::hw
#pragma GCC pop_options
#else
namespace logpsm::hw {
void setup_lanes8(const MapLayout&, std::span<const int64_t>, const SnappedLanes&, SetupLanes&) {}
}  // namespace logpsm::hw
#endif
