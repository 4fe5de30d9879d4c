#include "logpsm/hw/exp_unit.h"
#include "logpsm/core/error.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace logpsm::hw {
namespace {

// exact: double precision, no table.
class ExactExpUnit final : public ExpUnit {
 public:
  ExpMode mode() const override { return ExpMode::exact; }
  double inverse_warp(const Warp& warp, double t) const override {
    return exact_inverse_warp(warp, t);
  }
};

// g(f) = (2^f - 1) / f, continuous at f = 0 (g(0) = ln 2); f in [-1, 0].
double g_of_f(double f) {
  return f == 0.0 ? std::numbers::ln2 : std::expm1(f * std::numbers::ln2) / f;
}

// v rounded to `bits` significant bits (round to nearest): the unit's floating-point output.
double round_significant(double v, int bits) {
  if (v == 0.0) return 0.0;
  int exponent = 0;
  const double fraction = std::frexp(v, &exponent);  // in [1/2, 1)
  return std::ldexp(std::nearbyint(std::ldexp(fraction, bits)), exponent - bits);
}

// table / table_lerp: g(f) from N + 1 entries with F fraction bits (exp_unit.h).
class TableExpUnit final : public ExpUnit {
 public:
  TableExpUnit(const ExpUnitConfig& config, bool interpolate)
      : interpolate_(interpolate), entries_(config.entries), output_bits_(config.output_bits) {
    const double scale = std::ldexp(1.0, config.output_bits);
    // G_i = round(g(-i/N) 2^F) / 2^F, i = 0..N.
    table_.resize(size_t(entries_) + 1);
    for (int i = 0; i <= entries_; ++i)
      table_[size_t(i)] = std::nearbyint(g_of_f(-double(i) / double(entries_)) * scale) / scale;
  }
  ExpMode mode() const override { return interpolate_ ? ExpMode::table_lerp : ExpMode::table; }

  double inverse_warp(const Warp& warp, double t) const override {
    // x = t / (c0 ln 2) <= 0 for t in [0,1] and c0 < 0; x = n + f, n = ceil(x), f in (-1, 0].
    const double x = t / (warp.c0 * std::numbers::ln2);
    const double n = std::ceil(x);
    const double f = x - n;                         // exact (Sterbenz) for |x| < 2^52
    const double position = -f * double(entries_);  // in [0, N)
    double g;
    if (interpolate_) {
      const double i = std::floor(position);
      const size_t index = size_t(i);
      const double u = position - i;
      g = table_[index] + (table_[index + 1] - table_[index]) * u;
    } else {
      g = table_[size_t(std::nearbyint(position))];
    }
    const double fg = f * g;  // 2^f - 1, in (-1/2, 0]
    double power_minus_one;
    if (n == 0.0) {
      power_minus_one = round_significant(fg, output_bits_);  // 2^x - 1, relative precision
    } else {
      const double power = round_significant(std::ldexp(1.0 + fg, int(n)), output_bits_);
      power_minus_one = power - 1.0;  // 2^x in (0, 1/2]: exact for 2^x >= 2^-(53-F)
    }
    return power_minus_one / warp.c1;  // Eq. 82
  }

 private:
  bool interpolate_;
  int entries_;
  int output_bits_;
  std::vector<double> table_;
};

}  // namespace

std::unique_ptr<ExpUnit> make_exp_unit(const ExpUnitConfig& config) {
  if (config.mode == ExpMode::exact) return std::make_unique<ExactExpUnit>();
  if (config.entries < 1 || config.entries > (1 << 20)) {
    throw InputError("exp_unit: ExpUnitConfig.entries = " + std::to_string(config.entries) +
                     " must be in [1, 2^20]");
  }
  // F <= 52 keeps every intermediate value an exact double.
  if (config.output_bits < 4 || config.output_bits > 52) {
    throw InputError("exp_unit: ExpUnitConfig.output_bits = " + std::to_string(config.output_bits) +
                     " must be in [4, 52]");
  }
  return std::make_unique<TableExpUnit>(config, config.mode == ExpMode::table_lerp);
}

double exp_unit_relative_error_bound(const ExpUnitConfig& config) {
  if (config.mode == ExpMode::exact) return 0.0;
  const double n = double(config.entries);
  const double ln2 = std::numbers::ln2;
  const double table_error =
      config.mode == ExpMode::table ? ln2 * ln2 / (2.0 * n) : ln2 * ln2 * ln2 / (12.0 * n * n);
  return table_error + 2.0 * std::ldexp(1.0, -config.output_bits);
}

double exp_unit_p_error_bound(const ExpUnitConfig& config, const Warp& /*warp*/) {
  return exp_unit_relative_error_bound(config);
}

double exp_unit_row_error_bound(const ExpUnitConfig& config, int height) {
  return exp_unit_relative_error_bound(config) * double(height) / std::numbers::ln2;
}

std::vector<int64_t> build_log_row_positions(const ExpUnit& unit, const Warp& warp, int height,
                                             int p_fraction_bits) {
  std::vector<int64_t> rows(static_cast<size_t>(height));
  const double scale = std::ldexp(1.0, p_fraction_bits);
  for (int j = 0; j < height; ++j) {
    const double t = (double(j) + 0.5) / double(height);
    rows[size_t(j)] = std::llround(unit.inverse_warp(warp, t) * scale);
    // The nearest-entry table's product f g(f_i) steps back where the entry changes (g is
    // increasing, f < 0); a comparator keeps the table non-decreasing, which setup's row search
    // needs. The kept row lies between two rows that are each within the error bound, so the
    // bound still holds.
    if (j > 0) rows[size_t(j)] = std::max(rows[size_t(j)], rows[size_t(j) - 1]);
  }
  return rows;
}

}  // namespace logpsm::hw
