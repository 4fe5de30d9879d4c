#pragma once
// setup_detail::round_half_away (setup.h) in eight AVX-512 lanes, for the lane setup
// (clipper.cpp clip_and_snap8, setup_lanes.cpp): add the largest double below 1/2 with x's sign
// and truncate, |x| < 2^63. The same integers as the scalar (ClipperLanes, SetupLanes tests).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>

#include <cstdint>

namespace logpsm::hw {

[[gnu::target("avx512f,avx512dq"), gnu::always_inline]] inline __m512i round_half_away8(__m512d x) {
  const __m512i sign = _mm512_and_si512(_mm512_castpd_si512(x), _mm512_set1_epi64(INT64_MIN));
  const __m512d half = _mm512_castsi512_pd(
      _mm512_or_si512(sign, _mm512_castpd_si512(_mm512_set1_pd(0.49999999999999994))));
  return _mm512_cvttpd_epi64(_mm512_add_pd(x, half));
}

}  // namespace logpsm::hw
#endif
