#pragma once
// Triangle setup: the fixed-point grid of a map (MapLayout), vertex snapping, integer edge
// functions with the top-left rule, and the depth plane. Bit budgets: see raster.h.
#include "logpsm/hw/depth_plane.h"
#include "logpsm/hw/raster.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace logpsm::hw {

// Guard band in map units (raster.h, "Clipping"): s and p are clipped to [-1, 2].
inline constexpr double kGuardBandMin = -1.0;
inline constexpr double kGuardBandMax = 2.0;

// Setup runs per vertex and per triangle: its functions are inline, so that the setup loop
// (raster.cpp) compiles them into one body.
namespace setup_detail {
// std::llround without the libm call and without a branch (setup runs it nine times per
// triangle): half away from zero for |x| < 2^63. Adding the largest double below 1/2 with x's
// sign and truncating is exact: x + 0.5 would carry 0.49999999999999994 up to 1 and round
// x = 2^52 + 1 to even, but the sum with 1/2 - 2^-54 lies within half an ulp of the exact sum on
// the same side of every integer (x < n + 1/2 gives a sum below n + 1 - ulp/2; x >= n + 1/2 a sum
// of at least n + 1 - 2^-54, which rounds to n + 1; at |x| >= 2^52 the sum rounds back to x).
// SetupRounding.RoundHalfAwayIsLlround checks it against std::llround.
inline int64_t round_half_away(double x) {
  return int64_t(x + std::copysign(0.49999999999999994, x));
}

// 2^e as a double for |e| <= 1022 (exact; instead of the ldexp call).
inline double power_of_two(int e) {
  return std::bit_cast<double>(uint64_t(1023 + e) << 52);
}
}  // namespace setup_detail

// The fixed-point grid of one map. Built (and validated) once per rasterizer.
struct MapLayout {
  int width = 0;
  int height = 0;
  int tile_size = 64;  // bin size
  int block_size = 16;
  int sub_block_size = 4;
  int subtexel_bits = 8;
  int64_t s_one = 256;       // one texel in S units: 2^sb
  int64_t s_half = 128;      // a texel centre's offset: 2^(sb-1)
  double s_scale = 0;        // S units per unit s: width 2^sb
  bool logarithmic = false;  // rows from the exp unit (false also for the c1 fallback)
  int p_fraction_bits = 8;   // log: pb; linear: sb (P in row units)
  double p_scale = 0;        // P units per unit p: 2^pb (log) or height 2^sb (linear)
  double p_unit = 0;         // 1 / p_scale (exact for log maps)
  double c0 = 1, c1 = 0;     // the warp (Eq. 75), log maps only: the binner's row guess
  int depth_bits = 24;
};

// Validates config and target (InputError naming the parameter) and chooses pb.
MapLayout make_map_layout(const RasterConfig& config, const MapTarget& target);

// pb derived from the warp (raster.h): ceil(sb + log2(height c0 c1 / exp(1/c0))).
int derive_p_fraction_bits(int subtexel_bits, int height, const Warp& warp);
// The int64 budget: ceil(log2 width) + sb + pb + 5 <= 63.
int max_p_fraction_bits(int width, int subtexel_bits);
// True when log mode is used: a log warp with |c1| >= linear_fallback_c1.
bool uses_log_rows(const RasterConfig& config, const MapTarget& target);

// A clipped vertex after the perspective divide, in map units.
struct ScreenVertex {
  double s = 0, p = 0, z = 0;
};
struct SnappedVertex {
  int64_t S = 0, P = 0;
  double z = 0;
};
// S = round(s s_scale), P = round(p p_scale), after clamping s, p to the guard band (the clipper
// leaves them within it up to rounding of the cut points).
inline SnappedVertex snap_vertex(const MapLayout& layout, const ScreenVertex& v) {
  const double s = std::clamp(v.s, kGuardBandMin, kGuardBandMax);
  const double p = std::clamp(v.p, kGuardBandMin, kGuardBandMax);
  return {setup_detail::round_half_away(s * layout.s_scale),
          setup_detail::round_half_away(p * layout.p_scale), v.z};
}

// Oriented (counter-clockwise) snapped triangle with biased edge functions: a texel centre
// (S, P) is covered iff A[k] S + B[k] P + C[k] >= 0 for k = 0, 1, 2 (C includes the top-left bias).
// The record the traversal reads per (triangle, bin): two cache lines (the traversal reads the
// records of a bin at random across the pass, so their size is its memory traffic; 224 bytes
// with the vertex box and the unfolded plane cost 10-texel legs ~10%).
struct SetupTriangle {
  int64_t A[3], B[3], C[3];
  DepthPlane depth;
  // Texel box (filled by the binner): columns/rows whose centres lie in the vertex box.
  int col0 = 0, col1 = -1, row0 = 0, row1 = -1;
};
static_assert(sizeof(SetupTriangle) == 128, "two cache lines");

// The vertex box in fixed point (the binner's input, compute_texel_box in binner.h).
struct VertexBox {
  int64_t S_min = 0, S_max = -1, P_min = 0, P_max = -1;
};
inline VertexBox vertex_box(const SnappedVertex v[3]) {
  return {std::min({v[0].S, v[1].S, v[2].S}), std::max({v[0].S, v[1].S, v[2].S}),
          std::min({v[0].P, v[1].P, v[2].P}), std::max({v[0].P, v[1].P, v[2].P})};
}

// The 32-bit stepping budget (traversal.cpp, "32-bit stepping") for tiles of T texels: every
// |A_k| T <= 2^30, so the edge steps of a row inside a tile fit in 32 bits; otherwise the
// triangle steps in 64 bits.
inline bool steps32(const SetupTriangle& tri, int tile_size) {
  const int64_t limit = (int64_t{1} << 30) / tile_size;
  return std::abs(tri.A[0]) <= limit && std::abs(tri.A[1]) <= limit && std::abs(tri.A[2]) <= limit;
}

// The depth unit's conversion to the stored value (DepthMap::quantize uses it too):
// floor(clamp(z, 0, 1) max_value + 0.5); NaN never passes LESS, so it maps to max_value.
inline uint32_t quantize_depth(double z, double max_value) {
  if (z != z) return uint32_t(max_value);
  z = z < 0.0 ? 0.0 : z;
  z = z > 1.0 ? 1.0 : z;
  return uint32_t(z * max_value + 0.5);
}

// Top-left ownership of the directed edge (dS, dP) of a counter-clockwise triangle (raster.h):
// left (dP < 0) or top (dP == 0, dS > 0).
inline bool owns_edge(int64_t dS, int64_t dP) {
  return (dP < 0) | ((dP == 0) & (dS > 0));  // bitwise: no branch on the random edge direction
}

// Twice the signed area in fixed point (> 0: counter-clockwise in (s, p)).
inline int64_t doubled_area(const SnappedVertex& a, const SnappedVertex& b,
                            const SnappedVertex& c) {
  return (b.S - a.S) * (c.P - a.P) - (c.S - a.S) * (b.P - a.P);
}

// Orients v counter-clockwise (swapping v[1], v[2] when clockwise). Returns false for zero area.
inline bool orient_counter_clockwise(SnappedVertex v[3]) {
  const int64_t area = doubled_area(v[0], v[1], v[2]);
  if (area == 0) return false;
  if (area < 0) std::swap(v[1], v[2]);
  return true;
}
// The integer part of the depth plane, from its rounded slopes QS (dZ/dS) and plane.QP (dZ/dP)
// at plane.shift, the depth Z0 at vertex 0 (S0, P0) and plane.col_ref: the folded constant R and
// the column step dZi (setup_lanes.h shares it).
inline void finish_depth_plane(const MapLayout& layout, int64_t QS, int64_t Z0, int64_t S0,
                               int64_t P0, DepthPlane& plane) {
  const int sb = layout.subtexel_bits, shift = plane.shift;
  const int64_t S_ref = (int64_t(plane.col_ref) << sb) + layout.s_half;
  const Int128 round = shift > 0 ? Int128(1) << (shift - 1) : 0;
  // R = QS (S_ref - S0) + 2^(shift-1) + Z0 2^shift - QP P0.
  plane.set_R(Int128(QS) * Int128(S_ref - S0) + round + (Int128(Z0) << shift) -
              Int128(plane.QP) * Int128(P0));
  plane.dZi = int64_t(((Int128(QS) << sb) + round) >> shift);
}
// Z units per unit of depth: max_value 2^G (DepthFormat), as a double.
inline double depth_z_scale(const MapLayout& layout) {
  const DepthFormat format(layout.depth_bits >= 32 ? 0xFFFFFFFFu : (1u << layout.depth_bits) - 1u);
  return double(format.z_max >> format.guard_bits) * setup_detail::power_of_two(format.guard_bits);
}
// The depth plane of an oriented, non-degenerate triangle, into plane (in place, as
// setup_triangle).
inline void set_depth_plane(const MapLayout& layout, const SnappedVertex v[3], DepthPlane& plane) {
  // The depth unit's input range: vertex depths saturate at +-2^16 (setup.h).
  const auto zin = [](double z) { return std::clamp(z, -kDepthVertexLimit, kDepthVertexLimit); };
  const double z0 = zin(v[0].z), z1 = zin(v[1].z), z2 = zin(v[2].z);
  // Solve [dS1 dP1; dS2 dP2] [a; b] = [dz1; dz2] by Cramer's rule; det = twice the area
  // (an integer >= 1, so a and b are finite).
  const double dS1 = double(v[1].S - v[0].S), dP1 = double(v[1].P - v[0].P);
  const double dS2 = double(v[2].S - v[0].S), dP2 = double(v[2].P - v[0].P);
  const double dz1 = z1 - z0, dz2 = z2 - z0;
  const double det = double(doubled_area(v[0], v[1], v[2]));
  const double z_scale = depth_z_scale(layout);
  const double a = (dz1 * dP2 - dz2 * dP1) / det * z_scale;  // dZ/dS
  const double b = (dS1 * dz2 - dS2 * dz1) / det * z_scale;  // dZ/dP
  // Normalisation: the largest shift <= 62 with |a|, |b| 2^shift < 2^61.
  const double largest = std::max(std::fabs(a), std::fabs(b));
  int shift = 62;
  if (largest > 0.0) {  // ilogb from the exponent field (largest is finite and positive)
    const int exponent = int((std::bit_cast<uint64_t>(largest) >> 52) & 0x7FF) - 1023;
    shift = std::clamp(60 - exponent, 0, 62);
  }
  const int64_t Z0 = setup_detail::round_half_away(z0 * z_scale);
  const int64_t QS = setup_detail::round_half_away(a * setup_detail::power_of_two(shift));
  plane.QP = setup_detail::round_half_away(b * setup_detail::power_of_two(shift));
  plane.shift = shift;
  plane.col_ref = int(v[0].S >> layout.subtexel_bits);  // floor; S in [-Sw, 2Sw]: fits in int
  finish_depth_plane(layout, QS, Z0, v[0].S, v[0].P, plane);
}
inline DepthPlane make_depth_plane(const MapLayout& layout, const SnappedVertex v[3]) {
  DepthPlane plane;
  set_depth_plane(layout, v, plane);
  return plane;
}
// Edge functions and depth plane into tri (its texel box: compute_texel_box, binner.h); v must
// be oriented and non-degenerate. In place: the setup loop writes straight into the pass's slot
// (built on the stack and copied, each 16-byte load of the copy waited for the two 8-byte stores
// before it: no store forwarding).
inline void setup_triangle(const MapLayout& layout, const SnappedVertex v[3], SetupTriangle& tri) {
  for (int k = 0; k < 3; ++k) {
    const SnappedVertex& from = v[k];
    const SnappedVertex& to = v[(k + 1) % 3];
    const int64_t dS = to.S - from.S;
    const int64_t dP = to.P - from.P;
    // E_k = dS (P - P_k) - dP (S - S_k) = A S + B P + C; bias -1 for edges not owned.
    tri.A[k] = -dP;
    tri.B[k] = dS;
    tri.C[k] = dP * from.S - dS * from.P - (owns_edge(dS, dP) ? 0 : 1);
  }
  set_depth_plane(layout, v, tri.depth);
}

}  // namespace logpsm::hw
