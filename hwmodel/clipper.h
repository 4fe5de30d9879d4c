#pragma once
// The clipper: homogeneous clipping against the near plane w >= epsilon and the guard band
// s, p in [-1, 2], then the perspective divide (docs/hardware-model.md, "Clipping").
#include "hwmodel/setup.h"
#include "logpsm/hw/raster.h"

#include <cstdint>

namespace logpsm::hw {

// A convex triangle gains at most one vertex per clip plane (3 + 5 = 8). Rounding can make a
// nearly degenerate polygon slightly non-convex, and Sutherland-Hodgman can then emit up to
// twice its input per plane, so the buffers are sized for the worst case 3 * 2^5 = 96 rather
// than trusting convexity.
inline constexpr int kMaxClippedVertices = 96;

struct ClipperCounts {
  uint64_t triangles_in = 0;
  uint64_t triangles_clipped = 0;     // needed at least one cut
  uint64_t culled_behind_near = 0;    // all three vertices behind the near plane
  uint64_t culled_outside_guard = 0;  // nothing left inside the guard band
  uint64_t rejected_non_finite = 0;   // a NaN or infinite coordinate
  uint64_t triangles_out = 0;         // fan triangles handed to setup
  void add(const ClipperCounts& o) {
    triangles_in += o.triangles_in;
    triangles_clipped += o.triangles_clipped;
    culled_behind_near += o.culled_behind_near;
    culled_outside_guard += o.culled_outside_guard;
    rejected_non_finite += o.rejected_non_finite;
    triangles_out += o.triangles_out;
  }
};

// Clips one triangle and divides by w. Returns the polygon's vertex count (0 when culled, else
// 3..96, normally <= 8); the caller fans it as (out[0], out[i], out[i+1]) and adds count - 2 to
// triangles_out. The output depends only on the set of vertices, not on their order or winding.
int clip_triangle(const ClipTriangle& triangle, double w_epsilon,
                  ScreenVertex out[kMaxClippedVertices], ClipperCounts& counts);

// Eight snapped triangles in lanes (vertex k of lane l: S[k][l], P[k][l], z[k][l]).
inline constexpr int kClipLanes = 8;
struct SnappedLanes {
  alignas(64) int64_t S[3][kClipLanes];
  alignas(64) int64_t P[3][kClipLanes];
  alignas(64) double z[3][kClipLanes];
};

// The common case eight triangles at a time, where the CPU has AVX-512 (F, DQ): lanes whose
// triangle is finite and inside every plane (which clip_triangle leaves unclipped) get their three
// vertices divided, in canonical order and snapped (setup.h, snap_vertex) into `out`, with the
// counts clip_triangle would add; the returned mask has their bits. The caller passes every other
// lane to clip_triangle. The same comparisons, order, divisions and roundings as clip_triangle
// and snap_vertex, so the same bits (ClipperLanes tests).
bool clip_lanes_available();
unsigned clip_and_snap8(const ClipTriangle* triangles, double w_epsilon, const MapLayout& layout,
                        SnappedLanes& out, ClipperCounts& counts);

}  // namespace logpsm::hw
