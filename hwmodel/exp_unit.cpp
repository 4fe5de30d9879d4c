#include "hwmodel/exp_unit.h"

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

// table / table_lerp: the mantissa 2^frac(x) from N entries with F fraction bits.
class TableExpUnit final : public ExpUnit {
 public:
  TableExpUnit(const ExpUnitConfig& config, bool interpolate)
      : interpolate_(interpolate),
        entries_(config.entries),
        fraction_scale_(std::ldexp(1.0, config.output_bits)) {
    // E_i = round(2^(i/N) 2^F) / 2^F, i = 0..N; E_N = 2 exactly.
    table_.resize(size_t(entries_) + 1);
    for (int i = 0; i <= entries_; ++i) {
      table_[size_t(i)] =
          std::nearbyint(std::exp2(double(i) / double(entries_)) * fraction_scale_) /
          fraction_scale_;
    }
  }
  ExpMode mode() const override { return interpolate_ ? ExpMode::table_lerp : ExpMode::table; }

  double inverse_warp(const Warp& warp, double t) const override {
    // x = t / (c0 ln 2) <= 0 for t in [0,1] and c0 < 0.
    const double x = t / (warp.c0 * std::numbers::ln2);
    double exponent = std::floor(x);
    double fraction = x - exponent;  // in [0, 1], = 1 only by rounding for tiny negative x
    if (fraction >= 1.0) {
      exponent += 1.0;
      fraction = 0.0;
    }
    const double position = fraction * double(entries_);
    double mantissa;
    if (interpolate_) {
      const double i = std::floor(position);
      const size_t index = size_t(i);
      const double u = position - i;
      mantissa = table_[index] + (table_[index + 1] - table_[index]) * u;
    } else {
      mantissa = table_[size_t(std::nearbyint(position))];
    }
    // 2^x = mantissa 2^floor(x), rounded to F fraction bits (a right shift with rounding).
    const double power =
        std::nearbyint(std::ldexp(mantissa, int(exponent)) * fraction_scale_) / fraction_scale_;
    return (power - 1.0) / warp.c1;  // Eq. 82
  }

 private:
  bool interpolate_;
  int entries_;
  double fraction_scale_;
  std::vector<double> table_;
};

}  // namespace

std::unique_ptr<ExpUnit> make_exp_unit(const ExpUnitConfig& config) {
  if (config.mode == ExpMode::exact) return std::make_unique<ExactExpUnit>();
  if (config.entries < 1 || config.entries > (1 << 20)) {
    throw std::invalid_argument("exp_unit: ExpUnitConfig.entries = " +
                                std::to_string(config.entries) + " must be in [1, 2^20]");
  }
  // F <= 52 keeps every intermediate value an exact double.
  if (config.output_bits < 4 || config.output_bits > 52) {
    throw std::invalid_argument("exp_unit: ExpUnitConfig.output_bits = " +
                                std::to_string(config.output_bits) + " must be in [4, 52]");
  }
  return std::make_unique<TableExpUnit>(config, config.mode == ExpMode::table_lerp);
}

double exp_unit_p_error_bound(const ExpUnitConfig& config, const Warp& warp) {
  if (config.mode == ExpMode::exact) return 0.0;
  const double n = double(config.entries);
  const double rounding = std::ldexp(1.0, -config.output_bits);  // entry + output, 2^-(F+1) each
  const double ln2 = std::numbers::ln2;
  const double mantissa_error = config.mode == ExpMode::table
                                    ? 2.0 * (std::exp2(1.0 / (2.0 * n)) - 1.0)
                                    : ln2 * ln2 / (4.0 * n * n);
  return (mantissa_error + rounding) / std::fabs(warp.c1);
}

std::vector<int64_t> build_log_row_positions(const ExpUnit& unit, const Warp& warp, int height,
                                             int p_fraction_bits) {
  std::vector<int64_t> rows(static_cast<size_t>(height));
  const double scale = std::ldexp(1.0, p_fraction_bits);
  for (int j = 0; j < height; ++j) {
    const double t = (double(j) + 0.5) / double(height);
    rows[size_t(j)] = std::llround(unit.inverse_warp(warp, t) * scale);
  }
  return rows;
}

}  // namespace logpsm::hw
