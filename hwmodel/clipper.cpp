#include "hwmodel/clipper.h"

#include <cmath>
#include <utility>

namespace logpsm::hw {
namespace {

constexpr int kPlaneCount = 5;

// Signed distance-like value d(v) >= 0 inside, linear in the homogeneous coordinates.
inline double plane_value(int plane, const ClipVertex& v, double w_epsilon) {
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

inline bool lexicographically_less(const ClipVertex& a, const ClipVertex& b) {
  if (a.sh != b.sh) return a.sh < b.sh;
  if (a.ph != b.ph) return a.ph < b.ph;
  if (a.zh != b.zh) return a.zh < b.zh;
  return a.w < b.w;
}

// The cut point of edge (a, b) with the plane, computed from the lexicographically smaller
// endpoint so that both triangles sharing the edge get the same bits (watertightness).
ClipVertex cut(ClipVertex a, ClipVertex b, int plane, double w_epsilon) {
  if (lexicographically_less(b, a)) std::swap(a, b);
  const double da = plane_value(plane, a, w_epsilon);
  const double db = plane_value(plane, b, w_epsilon);
  const double u = da / (da - db);  // da, db have opposite signs
  ClipVertex x;
  x.sh = a.sh + u * (b.sh - a.sh);
  x.ph = a.ph + u * (b.ph - a.ph);
  x.zh = a.zh + u * (b.zh - a.zh);
  x.w = a.w + u * (b.w - a.w);
  return x;
}

bool finite(const ClipVertex& v) {
  return std::isfinite(v.sh) && std::isfinite(v.ph) && std::isfinite(v.zh) && std::isfinite(v.w);
}

ScreenVertex divide(const ClipVertex& v) {
  const double inv_w = 1.0 / v.w;
  return {v.sh * inv_w, v.ph * inv_w, v.zh * inv_w};
}

}  // namespace

int clip_triangle(const ClipTriangle& triangle, double w_epsilon,
                  ScreenVertex out[kMaxClippedVertices], ClipperCounts& counts) {
  ++counts.triangles_in;
  const ClipVertex* v = triangle.v;
  if (!finite(v[0]) || !finite(v[1]) || !finite(v[2])) {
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
  ClipVertex polygon[kMaxClippedVertices];
  polygon[0] = v[first];
  polygon[1] = v[second];
  polygon[2] = v[third];
  int count = 3;

  unsigned outside_mask[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    for (int plane = 0; plane < kPlaneCount; ++plane) {
      if (plane_value(plane, polygon[k], w_epsilon) < 0) outside_mask[k] |= 1u << plane;
    }
  }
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
    ClipVertex next_polygon[kMaxClippedVertices];
    for (int plane = 0; plane < kPlaneCount && count > 0; ++plane) {
      if (!(any_outside & (1u << plane))) continue;
      int next_count = 0;
      for (int k = 0; k < count; ++k) {
        const ClipVertex& a = polygon[k];
        const ClipVertex& b = polygon[(k + 1) % count];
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
