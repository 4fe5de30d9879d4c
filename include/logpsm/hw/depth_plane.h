#pragma once
// The depth plane of a set-up triangle in the depth unit's fixed point, and the slope-scaled
// bias: the part of triangle setup that the trace (trace.h) and the depth compressor
// (depth_compression.h) read back. The rest of setup is internal to the rasterizer.
#include "logpsm/hw/raster.h"

#include <bit>
#include <cstdint>
#include <vector>

namespace logpsm::hw {

// The depth unit's fixed point (docs/hardware-model.md, "Depth unit"). Depth is carried as
// Z = z * max_value * 2^G with G = kDepthFixedBits - depth_bits guard bits (G >= 14), so that
// one stored LSB is 2^G units and the quantizer is a shift: q = (clamp(Z, 0, Zmax) + 2^(G-1)) >> G
// = floor(clamp(z, 0, 1) max_value + 0.5), the rounding of DepthMap::quantize. Vertex depths
// saturate at +-kDepthVertexLimit (the unit's input range), so |Z| < 2^62 at every covered texel
// (a covered texel's depth is a convex combination of the vertices').
inline constexpr int kDepthFixedBits = 46;
// The row multiplier's 128-bit product (GCC/Clang extension; __extension__ keeps -Wpedantic quiet).
__extension__ typedef __int128 Int128;
inline constexpr double kDepthVertexLimit = 65536.0;  // 2^16: 2^16 * 2^46 = 2^62

struct DepthFormat {
  int guard_bits = 22;  // G
  int64_t z_max = 0;    // Zmax = max_value 2^G (z = 1)
  int64_t half = 0;     // 2^(G-1)
  explicit DepthFormat(uint32_t max_value = 0xFFFFFFu)
      : guard_bits(kDepthFixedBits - int(std::bit_width(max_value))),
        z_max(int64_t(max_value) << guard_bits),
        half(int64_t{1} << (guard_bits - 1)) {}
  // Stored value of a fixed-point depth (branch-free: two selects and a shift).
  uint32_t quantize(int64_t Z) const {
    Z = Z < 0 ? 0 : Z;
    Z = Z > z_max ? z_max : Z;
    return uint32_t((Z + half) >> guard_bits);
  }
};

// Depth plane in fixed point: P*s + Q*Y[row] + R, evaluated from the row table.
//   Z(S, P) = Z0 + round((QS (S - S0) + QP (P - P0)) / 2^shift),
// with QS, QP = dZ/dS, dZ/dP scaled by 2^shift (a per-triangle normalisation, as a float's
// exponent: the largest shift <= 62 with |QS|, |QP| < 2^61, so the products with |S - S0|,
// |P - P0| < 2^32 stay below 2^94 in the 128-bit row multiplier). Per row (once per row of a
// (triangle, bin) pair, from the row table's P_j, never a running sum across rows or bins):
//   base(P_j) = Z(S_ref, P_j) at the reference column col_ref = floor(S0 / 2^sb), S_ref its centre,
// and per texel z(i, j) = base(P_j) + (i - col_ref) dZi, dZi = round(QS 2^sb / 2^shift): the
// per-column step, so stepping and direct evaluation are the same integer. All adds are
// modulo 2^64 (uint64): far outside the triangle the plane may leave int64, but at a covered
// texel the exact value is below 2^62 and the modular result equals it.
// Error against the double plane: <= 0.5 (Z0) + 2^(32-shift) (QP) + 0.5 + 0.5 |i - col_ref|
// (dZi) units, i.e. below 2^13 units = 2^(13-G) LSB for |i - col_ref| < 2^14: within one step.
// Stored folded: every term of base that does not depend on P is one 128-bit constant,
//   R = QS (S_ref - S0) + 2^(shift-1) + Z0 2^shift - QP P0,
//   base(P) = floor((R + QP P) / 2^shift),
// the same integer modulo 2^64 (Z0 2^shift is a multiple of the divisor, QP (P - P0) expands
// exactly in 128 bits; |R| < 2^125 and |QP P| < 2^120 within the int64 budget), so that the
// traversal's record holds four words of the plane (SetupTriangle: 128 bytes, two lines).
struct DepthPlane {
  int64_t R_lo = 0;  // R's low word (its bits, as uint64)
  int64_t R_hi = 0;  // R's high word
  int64_t QP = 0;
  int64_t dZi = 0;
  int col_ref = 0;
  int shift = 0;
  Int128 R() const { return (Int128(R_hi) << 64) | Int128(uint64_t(R_lo)); }
  void set_R(Int128 r) {
    R_lo = int64_t(r);  // the low word's bits (modular)
    R_hi = int64_t(r >> 64);
  }
  [[gnu::always_inline]] inline int64_t row_base(int64_t row_P) const {
    // int128 -> int64 is modular in C++20
    return int64_t((R() + Int128(QP) * Int128(row_P)) >> shift);
  }
  int64_t at(int64_t base, int column) const {
    return int64_t(uint64_t(base) + uint64_t(int64_t(column) - col_ref) * uint64_t(dZi));
  }
};

// Slope-scaled depth bias in fixed point (RasterConfig::slope_bias, constant_bias). Per row j of
// a triangle (once per row, like the depth base):
//   m_j = |dZi| + |QP| dY_j / 2^shift   (Z units: depth change across one texel of row j,
//          one column plus one row step, dY_j = max(Y[j+1] - Y[j], Y[j] - Y[j-1]))
//   bias_j = floor(factor_q8 m_j / 256) + constant_bias 2^G,
// added to the row's depth base before the test. For a receiver point inside texel (i, j) the
// plane differs from its value at the texel centre by at most m_j / 2 plus the warp's asymmetry
// (a point half a row away in t is up to dY_j away in p), so factor 1/2 plus a few LSBs is the
// least bias without acne; docs/hardware-model.md gives the measured margin.
struct DepthBias {
  int64_t factor_q8 = 0;  // slope_bias in 1/256 steps
  int64_t constant = 0;   // constant_bias LSBs in Z units (<< G)
  bool enabled() const { return factor_q8 != 0 || constant != 0; }
};
inline int64_t slope_per_texel(const DepthPlane& plane, int64_t row_spacing) {
  const Int128 across_rows =
      (Int128(plane.QP < 0 ? -plane.QP : plane.QP) * Int128(row_spacing)) >> plane.shift;
  const Int128 m = Int128(plane.dZi < 0 ? -plane.dZi : plane.dZi) + across_rows;
  return m > Int128(INT64_MAX) ? INT64_MAX : int64_t(m);
}
inline int64_t depth_bias(const DepthPlane& plane, int64_t row_spacing, const DepthBias& bias) {
  const Int128 scaled = (Int128(bias.factor_q8) * Int128(slope_per_texel(plane, row_spacing))) >> 8;
  const Int128 total = scaled + Int128(bias.constant);
  return total > Int128(int64_t{1} << 62) ? int64_t{1} << 62 : int64_t(total);
}
// dY_j of the row table (the larger neighbouring spacing; a one-row map has spacing 0).
std::vector<int64_t> row_spacings(const std::vector<int64_t>& rows);
DepthBias make_depth_bias(const RasterConfig& config);

}  // namespace logpsm::hw
