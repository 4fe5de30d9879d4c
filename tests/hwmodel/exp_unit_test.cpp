// The exp unit (hwmodel/exp_unit.h): exactness of the exact model, the a priori error bound of
// the table models, and monotone convergence in N (entries) and F (output fraction bits).
#include "hwmodel/exp_unit.h"
#include "hwmodel/raster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

// Single-map LogP of the paper (Eq. 75) with k = f/n - 1: c1 = -k/(1+k), c0 = -1/log1p(k).
Warp log_warp(double far_over_near) {
  const double k = far_over_near - 1.0;
  return Warp{true, -1.0 / std::log1p(k), -k / (1.0 + k)};
}

double max_p_error(const ExpUnitConfig& config, const Warp& warp, int samples) {
  const auto unit = make_exp_unit(config);
  double worst = 0;
  for (int j = 0; j < samples; ++j) {
    const double t = (j + 0.5) / samples;
    worst = std::max(worst, std::fabs(unit->inverse_warp(warp, t) - exact_inverse_warp(warp, t)));
  }
  return worst;
}

TEST(ExpUnit, ExactModelInvertsEq75) {
  for (double fn : {10.0, 1e3, 1e6}) {
    const Warp warp = log_warp(fn);
    const auto unit = make_exp_unit({ExpMode::exact, 64, 24});
    EXPECT_EQ(unit->inverse_warp(warp, 0.0), 0.0);
    EXPECT_NEAR(unit->inverse_warp(warp, 1.0), 1.0, 1e-12);
    for (double t : {0.1, 0.5, 0.9}) {
      const double p = unit->inverse_warp(warp, t);
      EXPECT_NEAR(warp.c0 * std::log1p(warp.c1 * p), t, 1e-12) << "f/n " << fn;  // Eq. 75
    }
  }
}

TEST(ExpUnit, TableErrorWithinBoundAndFallingWithEntries) {
  const Warp warp = log_warp(1e3);
  for (ExpMode mode : {ExpMode::table, ExpMode::table_lerp}) {
    double previous = 1e9;
    for (int entries : {4, 8, 16, 32, 64, 128}) {
      const ExpUnitConfig config{mode, entries, 44};
      const double error = max_p_error(config, warp, 4099);
      EXPECT_LE(error, exp_unit_p_error_bound(config, warp)) << "N " << entries;
      EXPECT_LT(error, previous) << "N " << entries;
      previous = error;
    }
  }
}

TEST(ExpUnit, TableErrorWithinBoundAndFallingWithOutputBits) {
  const Warp warp = log_warp(1e2);
  for (ExpMode mode : {ExpMode::table, ExpMode::table_lerp}) {
    double previous = 1e9;
    // N = 4096 puts the table's own error below 2^-20 (lerp) so F dominates.
    const int entries = mode == ExpMode::table ? 1 << 18 : 4096;
    for (int bits : {6, 8, 10, 12, 16}) {
      const ExpUnitConfig config{mode, entries, bits};
      const double error = max_p_error(config, warp, 4099);
      EXPECT_LE(error, exp_unit_p_error_bound(config, warp)) << "F " << bits;
      EXPECT_LT(error, previous) << "F " << bits;
      previous = error;
    }
  }
}

// At the table's entry points (frac(x) = i/N) only rounding is left: the error is at most
// the two roundings 2^-(F+1) each over |c1|, far below the interpolation bound.
TEST(ExpUnit, EntryPointsAreExactUpToRounding) {
  const Warp warp = log_warp(1e3);
  const int entries = 16, bits = 24;
  for (ExpMode mode : {ExpMode::table, ExpMode::table_lerp}) {
    const auto unit = make_exp_unit({mode, entries, bits});
    for (int i : {1, entries - 1}) {                // just after 0 and just before N
      const double x = -1.0 + double(i) / entries;  // floor(x) = -1, frac = i/N
      const double t = x * warp.c0 * std::numbers::ln2;
      const double error = std::fabs(unit->inverse_warp(warp, t) - exact_inverse_warp(warp, t));
      EXPECT_LE(error, (std::ldexp(1.0, -bits) + 1e-12) / std::fabs(warp.c1)) << "entry " << i;
    }
  }
}

TEST(ExpUnit, RowTableIsMonotonicEvenForACrudeTable) {
  const Warp warp = log_warp(1e4);
  const auto unit = make_exp_unit({ExpMode::table, 4, 10});
  const std::vector<int64_t> rows = build_log_row_positions(*unit, warp, 512, 30);
  for (size_t j = 1; j < rows.size(); ++j) EXPECT_LE(rows[j - 1], rows[j]) << "row " << j;
}

TEST(ExpUnit, InvalidConfigurationNamesTheField) {
  try {
    make_exp_unit({ExpMode::table, 0, 24});
    FAIL() << "entries = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("entries"), std::string::npos);
  }
  EXPECT_THROW(make_exp_unit({ExpMode::table_lerp, 64, 60}), std::invalid_argument);
}

TEST(ExpUnit, RasterizerCountsOneLookupPerRowPerFrame) {
  RasterConfig config;
  MapTarget target{64, 48, log_warp(1e3)};
  ShadowMapRasterizer raster(config, target);
  EXPECT_EQ(raster.counters().find("exp_unit.row_lookups")->value, 48u);
  EXPECT_EQ(raster.counters().find("exp_unit.row_tables_table_lerp")->value, 1u);
  raster.clear();
  EXPECT_EQ(raster.counters().find("exp_unit.row_lookups")->value, 48u);
  MapTarget linear{64, 48, Warp{}};
  ShadowMapRasterizer linear_raster(config, linear);
  EXPECT_EQ(linear_raster.counters().find("exp_unit.row_lookups")->value, 0u);
}

}  // namespace
}  // namespace logpsm::hw
