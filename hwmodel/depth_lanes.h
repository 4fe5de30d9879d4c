#pragma once
// The depth unit's row bases (depth_plane.h, DepthPlane::row_base) of eight rows at once in AVX-512
// lanes, for the traversal's AVX-512 copy (traversal_kernel.inc). The same integers as the
// scalar: row_base(P) = floor((R + QP P) / 2^shift) modulo 2^64, whose 128-bit product the
// lanes build from 32-bit halves (AVX-512 has no high half of a 64-bit product):
//   QP = qh 2^32 + ql, P = ph 2^32 + pl   (ql, pl in [0, 2^32), qh, ph signed)
//   QP P = ql pl + (qh pl + ql ph) 2^32 + qh ph 2^64,
// exact in int64 lanes because |QP| < 2^61 (|qh| < 2^29) and |P| <= 2 Pw < 2^59 (the guard band
// [-Pw, 2Pw] with log2 Pw <= 57 by the int64 budget, docs/hardware-model.md), so |qh pl| < 2^61,
// |ql ph| < 2^59, |qh ph| < 2^56 and the middle sum is below 2^62. The 128-bit sum with R is
// two 64-bit words with the carries of the low word; the shift joins the two words.
#include "hwmodel/setup.h"

#include <cstdint>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define LOGPSM_HW_DEPTH_LANES8 1
#endif

namespace logpsm::hw {

#ifdef LOGPSM_HW_DEPTH_LANES8
// out[k] = plane.row_base(P[k]) for k < 8. GCC vector extensions where they express the operation
// (64-bit multiply, shifts by a scalar, compares as lane masks).
[[gnu::target("avx2,avx512f,avx512dq")]] inline void row_bases8(const DepthPlane& plane,
                                                                const int64_t P[8],
                                                                int64_t out[8]) {
  using I64 = int64_t __attribute__((vector_size(64)));
  using U64 = uint64_t __attribute__((vector_size(64)));
  constexpr int64_t kLow32 = 0xFFFFFFFF;
  const I64 rows = I64(_mm512_loadu_si512(P));
  const I64 pl = rows & kLow32, ph = rows >> 32;
  const int64_t ql = plane.QP & kLow32, qh = plane.QP >> 32;
  // ql pl by vpmuludq; the maskz form with every lane (GCC 12's unmasked one reads an
  // undefined register and warns).
  const U64 low_product = U64(_mm512_maskz_mul_epu32(0xFF, __m512i(pl), _mm512_set1_epi64(ql)));
  const I64 middle = pl * qh + ph * ql;
  const I64 high_product = ph * qh;
  // low word: R_lo + ql pl + (middle mod 2^32) 2^32, with its two carries into the high word.
  const U64 middle_low = U64(middle) << 32;
  const U64 sum1 = low_product + uint64_t(plane.R_lo);
  const U64 lo = sum1 + middle_low;
  // (a < b) is -1 in a lane where it holds: subtracting it adds the carry.
  const I64 hi =
      high_product + (middle >> 32) + plane.R_hi - I64(sum1 < low_product) - I64(lo < sum1);
  const int s = plane.shift;  // 0..62
  U64 t = lo;
  if (s > 0) t = (lo >> s) | (U64(hi) << (64 - s));
  _mm512_storeu_si512(out, __m512i(t));
}
#endif

}  // namespace logpsm::hw
