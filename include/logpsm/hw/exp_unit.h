#pragma once
// The exp unit: produces the row table of a log map, p_j = W^-1(t_j) for every row centre
// t_j = (j + 0.5) / height, once per map. Eq. 82 in the normalisation of raster.h:
// p = expm1(t / c0) / c1 = (2^x - 1) / c1 with x = t / (c0 ln 2) <= 0.
//
// Hardware form (docs/hardware-model.md, "Exp unit"): x = n + f with the integer n = ceil(x) <= 0
// and the fraction f in (-1, 0]; one table holds g(f) = (2^f - 1) / f at f_i = -i/N, i = 0..N
// (g(0) = ln 2), each entry with F fraction bits, read as the nearest entry (`table`) or linearly
// interpolated between neighbours (`table_lerp`). The unit then forms
//   n = 0  (|x| < 1):  2^x - 1 = f g(f)                    (no cancellation as x -> 0)
//   n < 0:             2^x     = 2^n (1 + f g(f))          (2^x - 1 is exact from 2^x)
// and rounds the product to F significant bits (a floating-point output), so that its error is
// relative to 2^x - 1 near x = 0 and to 2^x where 2^x is small: in both regimes a fixed fraction
// of the local row spacing, whatever c1. The per-map constant 1/c1 is applied last. `exact`
// evaluates expm1(t / c0) / c1 in double.
#include "logpsm/hw/raster.h"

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

// Validates the configuration (throws InputError naming the field).
std::unique_ptr<ExpUnit> make_exp_unit(const ExpUnitConfig& config);

// The exact inverse warp, shared by the exact model and the reference.
inline double exact_inverse_warp(const Warp& warp, double t);

// A priori bound on the unit's relative error, eps (docs/hardware-model.md, "Exp unit"):
//   table:       g'(0) / N             = (ln 2)^2 / (2 N)     (nearest of entries 1/N apart, over
//                                                              min g = g(-1) = 1/2)
//   table_lerp:  g''(0) / (8 N^2) * 2  = (ln 2)^3 / (12 N^2)  (lerp error h^2/8 max g'')
//   both:        + 2^-F entry rounding (2^-(F+1) on g >= 1/2) + 2^-F output rounding.
// It bounds |dy| / |y| for y = 2^x - 1 in the n = 0 branch and |d(2^x)| / 2^x in the n < 0
// branch. 0 for `exact`.
double exp_unit_relative_error_bound(const ExpUnitConfig& config);

// A priori bound on |p_model - p_exact| for any t in [0,1] (before quantization to the P grid):
// eps |p| in the n = 0 branch and eps 2^x / |c1| <= eps in the n < 0 branch (reachable only with
// |c1| >= 1/2), so eps whatever the warp.
double exp_unit_p_error_bound(const ExpUnitConfig& config, const Warp& warp);

// A priori bound on |p_model - p_exact| at row j as a fraction of the exact row spacing there,
// for a map of `height` rows (before quantization to the P grid): eps height / ln 2, whatever the
// warp. Derivation: with dp/dt = 2^x / (c0 c1), the n = 0 branch gives eps p / (dp/dt) per unit
// t <= eps t (2^-x - 1) / (-x ln 2) <= eps / ln 2, the n < 0 branch eps |c0| <= eps / ln 2
// (|c0| <= 1 / ln 2 there); one row is 1/height in t.
double exp_unit_row_error_bound(const ExpUnitConfig& config, int height);

// The row table of a log map: P_j = round(W^-1(t_j) * 2^pb), made non-decreasing in j by a running
// maximum (the nearest-entry table can step back by a little where its entry changes).
std::vector<int64_t> build_log_row_positions(const ExpUnit& unit, const Warp& warp, int height,
                                             int p_fraction_bits);

inline double exact_inverse_warp(const Warp& warp, double t) {
  return std::expm1(t / warp.c0) / warp.c1;  // Eq. 82
}

}  // namespace logpsm::hw
