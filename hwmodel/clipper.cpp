#include "hwmodel/clipper.h"

#include <cmath>
#include <cstddef>
#include <utility>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>

#include "hwmodel/round_lanes.h"
#endif

namespace logpsm::hw {
namespace {

constexpr int kPlaneCount = 5;

// The polygon buffers' vertex: ClipVertex without default member initializers, so that the
// 96-entry buffers below are not filled with (0, 0, 0, 1) on every call (that fill cost more
// than clipping an unclipped triangle).
struct HVertex {
  double sh, ph, zh, w;
};

// Signed distance-like value d(v) >= 0 inside, linear in the homogeneous coordinates.
inline double plane_value(int plane, const HVertex& v, double w_epsilon) {
  switch (plane) {
    case 0:
      return v.w - w_epsilon;  // near: w >= epsilon
    case 1:
      return v.sh - kGuardBandMin * v.w;  // s >= -1
    case 2:
      return kGuardBandMax * v.w - v.sh;  // s <= 2
    case 3:
      return v.ph - kGuardBandMin * v.w;  // p >= -1
    default:
      return kGuardBandMax * v.w - v.ph;  // p <= 2
  }
}

inline bool lexicographically_less(const HVertex& a, const HVertex& b) {
  if (a.sh != b.sh) return a.sh < b.sh;
  if (a.ph != b.ph) return a.ph < b.ph;
  if (a.zh != b.zh) return a.zh < b.zh;
  return a.w < b.w;
}

// The cut point of edge (a, b) with the plane, computed from the lexicographically smaller
// endpoint so that both triangles sharing the edge get the same bits (watertightness).
HVertex cut(HVertex a, HVertex b, int plane, double w_epsilon) {
  if (lexicographically_less(b, a)) std::swap(a, b);
  const double da = plane_value(plane, a, w_epsilon);
  const double db = plane_value(plane, b, w_epsilon);
  const double u = da / (da - db);  // da, db have opposite signs
  HVertex x;
  x.sh = a.sh + u * (b.sh - a.sh);
  x.ph = a.ph + u * (b.ph - a.ph);
  x.zh = a.zh + u * (b.zh - a.zh);
  x.w = a.w + u * (b.w - a.w);
  return x;
}

// x - x is 0 for a finite x and NaN for an infinite or NaN one, so the sum over the triangle is
// 0 exactly when all twelve coordinates are finite (branch-free, unlike twelve isfinite tests).
bool finite(const HVertex v[3]) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    sum += (v[k].sh - v[k].sh) + (v[k].ph - v[k].ph) + (v[k].zh - v[k].zh) + (v[k].w - v[k].w);
  }
  return sum == 0.0;
}

// Bit p set when the vertex is outside plane p (plane_value < 0), all five planes at once.
inline unsigned outside_planes(const HVertex& v, double w_epsilon) {
  return unsigned(v.w - w_epsilon < 0) | unsigned(v.sh - kGuardBandMin * v.w < 0) << 1 |
         unsigned(kGuardBandMax * v.w - v.sh < 0) << 2 |
         unsigned(v.ph - kGuardBandMin * v.w < 0) << 3 |
         unsigned(kGuardBandMax * v.w - v.ph < 0) << 4;
}

ScreenVertex divide(const HVertex& v) {
  const double inv_w = 1.0 / v.w;
  return {v.sh * inv_w, v.ph * inv_w, v.zh * inv_w};
}

}  // namespace

int clip_triangle(const ClipTriangle& triangle, double w_epsilon,
                  ScreenVertex out[kMaxClippedVertices], ClipperCounts& counts) {
  ++counts.triangles_in;
  const HVertex v[3] = {{triangle.v[0].sh, triangle.v[0].ph, triangle.v[0].zh, triangle.v[0].w},
                        {triangle.v[1].sh, triangle.v[1].ph, triangle.v[1].zh, triangle.v[1].w},
                        {triangle.v[2].sh, triangle.v[2].ph, triangle.v[2].zh, triangle.v[2].w}};
  if (!finite(v)) {
    ++counts.rejected_non_finite;
    return 0;
  }
  // Canonical order: the lexicographically smallest vertex first, then the smaller of the other
  // two, so rotations and reversals of the input give the same polygon (and the same fan).
  int first = 0;
  if (lexicographically_less(v[1], v[first])) first = 1;
  if (lexicographically_less(v[2], v[first])) first = 2;
  int second = (first + 1) % 3, third = (first + 2) % 3;
  if (lexicographically_less(v[third], v[second])) std::swap(second, third);
  // (Only the first `count` entries are ever read: no need to zero the rest.)
  HVertex polygon[kMaxClippedVertices];
  polygon[0] = v[first];
  polygon[1] = v[second];
  polygon[2] = v[third];
  int count = 3;

  const unsigned outside_mask[3] = {outside_planes(polygon[0], w_epsilon),
                                    outside_planes(polygon[1], w_epsilon),
                                    outside_planes(polygon[2], w_epsilon)};
  if (outside_mask[0] & outside_mask[1] & outside_mask[2]) {  // all out of one plane
    if (outside_mask[0] & outside_mask[1] & outside_mask[2] & 1u) {
      ++counts.culled_behind_near;
    } else {
      ++counts.culled_outside_guard;
    }
    return 0;
  }
  const unsigned any_outside = outside_mask[0] | outside_mask[1] | outside_mask[2];
  if (any_outside != 0) {
    ++counts.triangles_clipped;
    // Sutherland-Hodgman, one plane at a time; a vertex on the plane (d = 0) is inside.
    HVertex next_polygon[kMaxClippedVertices];
    for (int plane = 0; plane < kPlaneCount && count > 0; ++plane) {
      if (!(any_outside & (1u << plane))) continue;
      int next_count = 0;
      for (int k = 0; k < count; ++k) {
        const HVertex& a = polygon[k];
        const HVertex& b = polygon[(k + 1) % count];
        const bool a_in = plane_value(plane, a, w_epsilon) >= 0;
        const bool b_in = plane_value(plane, b, w_epsilon) >= 0;
        if (a_in) next_polygon[next_count++] = a;
        if (a_in != b_in) next_polygon[next_count++] = cut(a, b, plane, w_epsilon);
      }
      count = next_count;
      for (int k = 0; k < count; ++k) polygon[k] = next_polygon[k];
    }
    if (count < 3) {
      ++counts.culled_outside_guard;
      return 0;
    }
  }
  for (int k = 0; k < count; ++k) {
    // Cut points on the near plane have w = epsilon up to rounding; never divide by w <= 0.
    if (!(polygon[k].w > 0)) {
      ++counts.culled_behind_near;
      return 0;
    }
    out[k] = divide(polygon[k]);
  }
  counts.triangles_out += uint64_t(count - 2);
  return count;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
bool clip_lanes_available() {
  static const bool available =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  return available;
}

namespace {
// Lane-wise lexicographically_less of vertices a and b (coordinates sh, ph, zh, w): the first
// coordinate that differs decides.
[[gnu::target("avx512f,avx512dq")]] inline __mmask8 lanes_less(const __m512d a[4],
                                                               const __m512d b[4]) {
  __mmask8 less = 0, undecided = 0xFF;
  for (int c = 0; c < 4; ++c) {
    less |= undecided & _mm512_cmp_pd_mask(a[c], b[c], _CMP_LT_OQ);
    undecided &= _mm512_cmp_pd_mask(a[c], b[c], _CMP_EQ_OQ);
  }
  return less;
}
// setup.h's snap of one coordinate in lanes: clamp to [lo, hi], scale, round half away from zero
// (round_lanes.h).
[[gnu::target("avx512f,avx512dq")]] inline __m512i snap_lanes(__m512d x, __m512d scale, __m512d lo,
                                                              __m512d hi) {
  // (Min and max in their masked forms with every lane: GCC 12's unmasked ones read an undefined
  // register and warn.)
  constexpr __mmask8 kAll = 0xFF;
  x = _mm512_mask_min_pd(x, kAll, _mm512_mask_max_pd(x, kAll, x, lo), hi);
  return round_half_away8(_mm512_mul_pd(x, scale));
}
[[gnu::target("avx512f,avx512dq")]] inline __m512d select3(__mmask8 is1, __mmask8 is2, __m512d x0,
                                                           __m512d x1, __m512d x2) {
  return _mm512_mask_blend_pd(is2, _mm512_mask_blend_pd(is1, x0, x1), x2);
}
}  // namespace

[[gnu::target("avx512f,avx512dq")]] unsigned clip_and_snap8(const ClipTriangle* triangles,
                                                            double w_epsilon,
                                                            const MapLayout& layout,
                                                            SnappedLanes& out,
                                                            ClipperCounts& counts) {
  static_assert(sizeof(ClipVertex) == 4 * sizeof(double) &&
                sizeof(ClipTriangle) == 3 * sizeof(ClipVertex));
  constexpr int kStride = 12;  // doubles per triangle
  const __m512i lane_offset =
      _mm512_mullo_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7), _mm512_set1_epi64(kStride));
  const double* base = &triangles[0].v[0].sh;
  __m512d v[3][4];  // vertex, coordinate (sh, ph, zh, w)
  __m512d sum = _mm512_setzero_pd();
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 4; ++c) {
      // (The masked form with every lane: GCC 12's unmasked one reads an undefined register.)
      v[k][c] =
          _mm512_mask_i64gather_pd(_mm512_setzero_pd(), 0xFF, lane_offset, base + 4 * k + c, 8);
      sum = _mm512_add_pd(sum, _mm512_sub_pd(v[k][c], v[k][c]));  // 0, or NaN if not finite
    }
  }
  __mmask8 inside = _mm512_cmp_pd_mask(sum, _mm512_setzero_pd(), _CMP_EQ_OQ);
  const __m512d eps = _mm512_set1_pd(w_epsilon), lo = _mm512_set1_pd(kGuardBandMin),
                hi = _mm512_set1_pd(kGuardBandMax), zero = _mm512_setzero_pd();
  for (int k = 0; k < 3; ++k) {  // inside every plane: no plane value below 0 (outside_planes)
    const __m512d w = v[k][3];
    inside &= _mm512_cmp_pd_mask(_mm512_sub_pd(w, eps), zero, _CMP_NLT_UQ);
    inside &= _mm512_cmp_pd_mask(_mm512_sub_pd(v[k][0], _mm512_mul_pd(lo, w)), zero, _CMP_NLT_UQ);
    inside &= _mm512_cmp_pd_mask(_mm512_sub_pd(_mm512_mul_pd(hi, w), v[k][0]), zero, _CMP_NLT_UQ);
    inside &= _mm512_cmp_pd_mask(_mm512_sub_pd(v[k][1], _mm512_mul_pd(lo, w)), zero, _CMP_NLT_UQ);
    inside &= _mm512_cmp_pd_mask(_mm512_sub_pd(_mm512_mul_pd(hi, w), v[k][1]), zero, _CMP_NLT_UQ);
    inside &= _mm512_cmp_pd_mask(w, zero, _CMP_GT_OQ);  // clip_triangle's w > 0
  }
  if (inside == 0) return 0;
  // Canonical order, as clip_triangle: first = v1 if v1 < v0, then v2 if v2 < v[first]; the other
  // two in cyclic order, swapped when the later one is smaller.
  const __mmask8 l10 = lanes_less(v[1], v[0]), l20 = lanes_less(v[2], v[0]);
  const __mmask8 l21 = lanes_less(v[2], v[1]), l02 = lanes_less(v[0], v[2]);
  const __mmask8 first2 = (l10 & l21) | (~l10 & l20);
  const __mmask8 first1 = l10 & ~first2, first0 = ~(first1 | first2);
  const __mmask8 swap = (first0 & l21) | (first1 & l02) | (first2 & l10);
  // second: (first + 1) % 3 unless swapped, else (first + 2) % 3; third the other.
  const __mmask8 second1 = (first0 & ~swap) | (first2 & swap);
  const __mmask8 second2 = (first1 & ~swap) | (first0 & swap);
  const __mmask8 third1 = (first0 & swap) | (first2 & ~swap);
  const __mmask8 third2 = (first1 & swap) | (first0 & ~swap);
  const __mmask8 is1[3] = {first1, second1, third1}, is2[3] = {first2, second2, third2};
  // Divide, then snap (setup.h, snap_vertex: clamp to the guard band, scale, round half away by
  // adding the largest double below 1/2 with the sign and truncating).
  const __m512d s_scale = _mm512_set1_pd(layout.s_scale), p_scale = _mm512_set1_pd(layout.p_scale);
  const __m512d one = _mm512_set1_pd(1.0);
  for (int k = 0; k < 3; ++k) {
    const __m512d w = select3(is1[k], is2[k], v[0][3], v[1][3], v[2][3]);
    const __m512d inv_w = _mm512_div_pd(one, w);
    const __m512d sk = _mm512_mul_pd(select3(is1[k], is2[k], v[0][0], v[1][0], v[2][0]), inv_w);
    const __m512d pk = _mm512_mul_pd(select3(is1[k], is2[k], v[0][1], v[1][1], v[2][1]), inv_w);
    _mm512_store_si512(out.S[k], snap_lanes(sk, s_scale, lo, hi));
    _mm512_store_si512(out.P[k], snap_lanes(pk, p_scale, lo, hi));
    _mm512_store_pd(out.z[k],
                    _mm512_mul_pd(select3(is1[k], is2[k], v[0][2], v[1][2], v[2][2]), inv_w));
  }
  const int accepted = __builtin_popcount(inside);
  counts.triangles_in += uint64_t(accepted);
  counts.triangles_out += uint64_t(accepted);
  return inside;
}
#else
bool clip_lanes_available() {
  return false;
}
unsigned clip_and_snap8(const ClipTriangle*, double, const MapLayout&, SnappedLanes&,
                        ClipperCounts&) {
  return 0;
}
#endif

}  // namespace logpsm::hw
