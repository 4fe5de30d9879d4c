#pragma once
// Triangle setup eight triangles at a time in AVX-512 lanes (F, DQ), for the setup loop
// (raster.cpp) after clip_and_snap8 (clipper.h): orientation, edge functions, the depth plane's
// floating-point part and the texel box; what stays per triangle is the
// plane's 128-bit constant R and its step (setup.h, finish_depth_plane). The same integers and
// the same double roundings as setup.h's orient_counter_clockwise, setup_triangle and binner.h's
// compute_texel_box, operation for operation (SetupLanes tests), so the maps do not depend on
// which path set a triangle up.
#include "hwmodel/binner.h"
#include "hwmodel/clipper.h"
#include "hwmodel/setup.h"

#include <cstdint>
#include <span>

namespace logpsm::hw {

// Per lane: the oriented triangle's edges (SetupTriangle::A, B, C), the depth plane's QS, QP, Z0,
// shift and col_ref, vertex 0 after orientation (S0, P0: the reference of R), the vertex box and
// the texel box; `oriented` has the lanes of non-zero area (the others are dropped, as by
// orient_counter_clockwise).
struct SetupLanes {
  alignas(64) int64_t A[3][kClipLanes];
  alignas(64) int64_t B[3][kClipLanes];
  alignas(64) int64_t C[3][kClipLanes];
  alignas(64) int64_t QS[kClipLanes];
  alignas(64) int64_t QP[kClipLanes];
  alignas(64) int64_t Z0[kClipLanes];
  alignas(64) int64_t shift[kClipLanes];
  alignas(64) int64_t col_ref[kClipLanes];
  alignas(64) int64_t S0[kClipLanes];
  alignas(64) int64_t P0[kClipLanes];
  alignas(64) int64_t vertex_box[4][kClipLanes];  // S_min, S_max, P_min, P_max
  alignas(64) int64_t box[4][kClipLanes];         // col0, col1, row0, row1
  unsigned oriented = 0;
  unsigned box_found = 0;  // lanes whose box is in `box` (the others: compute_texel_box)
};

// Sets up the lanes of `in` (all eight are computed; the caller reads the ones it needs).
// `rows` is the map's row table. A log map's rows come from the warp's guess of each end of
// the P box (binner.cpp, guess_row), kept where the table confirms it (the row before is below
// the end, the row at or above it); lanes where it does not are left to compute_texel_box's
// search. Requires clip_lanes_available().
void setup_lanes8(const MapLayout& layout, std::span<const int64_t> rows, const SnappedLanes& in,
                  SetupLanes& out);

// The texel box of lane l (empty as TexelBox{} when no texel centre lies in it).
inline TexelBox lane_texel_box(const SetupLanes& lanes, int l) {
  const TexelBox box{int(lanes.box[0][l]), int(lanes.box[1][l]), int(lanes.box[2][l]),
                     int(lanes.box[3][l])};
  return box.empty() ? TexelBox{} : box;
}
inline VertexBox lane_vertex_box(const SetupLanes& lanes, int l) {
  return {lanes.vertex_box[0][l], lanes.vertex_box[1][l], lanes.vertex_box[2][l],
          lanes.vertex_box[3][l]};
}

// Lane l into tri: edges and the whole depth plane (setup.h, finish_depth_plane). Not the texel
// box.
inline void finish_setup_lane(const MapLayout& layout, const SetupLanes& lanes, int l,
                              SetupTriangle& tri) {
  for (int k = 0; k < 3; ++k) {
    tri.A[k] = lanes.A[k][l];
    tri.B[k] = lanes.B[k][l];
    tri.C[k] = lanes.C[k][l];
  }
  tri.depth.QP = lanes.QP[l];
  tri.depth.shift = int(lanes.shift[l]);
  tri.depth.col_ref = int(lanes.col_ref[l]);
  finish_depth_plane(layout, lanes.QS[l], lanes.Z0[l], lanes.S0[l], lanes.P0[l], tri.depth);
}

}  // namespace logpsm::hw
