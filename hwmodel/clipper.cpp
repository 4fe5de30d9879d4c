#include "hwmodel/clipper.h"

#include <cmath>
#include <utility>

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

}  // namespace logpsm::hw
