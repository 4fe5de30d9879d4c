#pragma once
// Triangle setup: the fixed-point grid of a map (MapLayout), vertex snapping, integer edge
// functions with the top-left rule, and the depth plane. Bit budgets: see raster.h.
#include "hwmodel/raster.h"

#include <cstdint>

namespace logpsm::hw {

// Guard band in map units (raster.h, "Clipping"): s and p are clipped to [-1, 2].
inline constexpr double kGuardBandMin = -1.0;
inline constexpr double kGuardBandMax = 2.0;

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
  double c0 = 1, c1 = 0;     // the warp (Eq. 75), log maps only: the binner's row guess
  int depth_bits = 24;
};

// Validates config and target (std::invalid_argument naming the parameter) and chooses pb.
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
SnappedVertex snap_vertex(const MapLayout& layout, const ScreenVertex& v);

// Depth plane z = z0 + a (S - S0) + b (P - P0) evaluated in a fixed order, so the model and the
// reference produce bit-identical depths: per row base = z_col0 + dz_dP (P_j - P0), per texel
// z = base + dz_di i, where z_col0 = z0 + a (s_half - S0) is z at column 0 on P = P0.
struct DepthPlane {
  double z_col0 = 0;
  double dz_dP = 0;
  double dz_di = 0;  // a 2^sb: change per column
  int64_t P0 = 0;
  double row_base(int64_t row_P) const { return z_col0 + dz_dP * double(row_P - P0); }
  double at(double base, int column) const { return base + dz_di * double(column); }
};

// Oriented (counter-clockwise) snapped triangle with biased edge functions: a texel centre
// (S, P) is covered iff A[k] S + B[k] P + C[k] >= 0 for k = 0, 1, 2 (C includes the top-left bias).
struct SetupTriangle {
  int64_t A[3], B[3], C[3];
  int64_t S_min, S_max, P_min, P_max;  // vertex box in fixed point
  DepthPlane depth;
  // Texel box (filled by the binner): columns/rows whose centres lie in the vertex box.
  int col0 = 0, col1 = -1, row0 = 0, row1 = -1;
};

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
  return dP < 0 || (dP == 0 && dS > 0);
}

// Twice the signed area in fixed point (> 0: counter-clockwise in (s, p)).
inline int64_t doubled_area(const SnappedVertex& a, const SnappedVertex& b,
                            const SnappedVertex& c) {
  return (b.S - a.S) * (c.P - a.P) - (c.S - a.S) * (b.P - a.P);
}

// Orients v counter-clockwise (swapping v[1], v[2] when clockwise). Returns false for zero area.
bool orient_counter_clockwise(SnappedVertex v[3]);
// The depth plane of an oriented, non-degenerate triangle.
DepthPlane make_depth_plane(const MapLayout& layout, const SnappedVertex v[3]);
// Edge functions, bias and box; v must be oriented and non-degenerate.
SetupTriangle setup_triangle(const MapLayout& layout, const SnappedVertex v[3]);

}  // namespace logpsm::hw
