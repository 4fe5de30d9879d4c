#pragma once
// The exp unit: produces the row table of a log map, p_j = W^-1(t_j) for every row centre
// t_j = (j + 0.5) / height, once per map (DESIGN.md sec. 5). Eq. 82 in the normalisation of
// raster.h: p = expm1(t / c0) / c1 = (2^x - 1) / c1 with x = t / (c0 ln 2) <= 0.
//
// Hardware form: 2^x = 2^floor(x) * 2^frac(x); the exponent is a shift, the mantissa
// 2^frac(x) in [1, 2] comes from a table of N entries E_i = 2^(i/N) (stored with F fraction
// bits; the endpoint E_N = 2 is the exponent increment, not a stored entry), either the nearest
// entry (`table`) or linearly interpolated between neighbours (`table_lerp`). The result 2^x is
// rounded to F fraction bits (the shift-with-rounding of the mantissa), then 1 is subtracted and
// the per-map constant 1/c1 applied. `exact` evaluates expm1(t / c0) / c1 in double.
#include "hwmodel/raster.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace logpsm::hw {

class ExpUnit {
 public:
  virtual ~ExpUnit() = default;
  virtual ExpMode mode() const = 0;
  // Eq. 82: p = W^-1(t) for a logarithmic warp.
  virtual double inverse_warp(const Warp& warp, double t) const = 0;
};

// Validates the configuration (throws std::invalid_argument naming the field).
std::unique_ptr<ExpUnit> make_exp_unit(const ExpUnitConfig& config);

// The exact inverse warp, shared by the exact model and the reference.
inline double exact_inverse_warp(const Warp& warp, double t);

// A priori bound on |p_model - p_exact| for any t in [0,1] (before quantization to the P grid):
//   table:      |dm| <= 2 (2^(1/(2N)) - 1)  (nearest of entries 1/N apart, slope of 2^f <= 2 ln 2)
//   table_lerp: |dm| <= (ln 2)^2 / (4 N^2)  (lerp error h^2/8 max|f''|, f'' = (ln 2)^2 2^f <= 2
//   ln^2 2) both:       + 2^-(F+1) entry rounding + 2^-(F+1) output rounding,
// and 2^x = m 2^floor(x) with 2^floor(x) <= 1, p = (2^x - 1) / c1, so |dp| <= |dm| / |c1|.
double exp_unit_p_error_bound(const ExpUnitConfig& config, const Warp& warp);

// The row table of a log map: P_j = round(W^-1(t_j) * 2^pb), non-decreasing in j.
std::vector<int64_t> build_log_row_positions(const ExpUnit& unit, const Warp& warp, int height,
                                             int p_fraction_bits);

inline double exact_inverse_warp(const Warp& warp, double t) {
  return std::expm1(t / warp.c0) / warp.c1;  // Eq. 82
}

}  // namespace logpsm::hw
