// The exp unit (include/logpsm/hw/exp_unit.h): exactness of the exact model, the a priori error
// bound of the table models, and monotone convergence in N (entries) and F (output fraction bits).
#include "logpsm/hw/exp_unit.h"
#include "log_warp.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

// Single-map LogP of the paper (Eq. 75) with k = f/n - 1: c1 = -k/(1+k), c0 = -1/log1p(k).
using test_warps::log_warp;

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

// At the table's entry points (f = -i/N in the n = 0 branch, x = -1 + i/N) only the two
// roundings are left: at most 2^-F relative each (exp_unit.h), far below the interpolation bound.
TEST(ExpUnit, EntryPointsAreExactUpToRounding) {
  const Warp warp = log_warp(1e3);
  const int entries = 16, bits = 24;
  for (ExpMode mode : {ExpMode::table, ExpMode::table_lerp}) {
    const auto unit = make_exp_unit({mode, entries, bits});
    for (int i : {1, entries - 1}) {                // just after -1 and just before 0
      const double x = -1.0 + double(i) / entries;  // ceil(x) = 0, f = x
      const double t = x * warp.c0 * std::numbers::ln2;
      const double exact = exact_inverse_warp(warp, t);
      const double error = std::fabs(unit->inverse_warp(warp, t) - exact);
      EXPECT_LE(error, 2.0 * std::ldexp(1.0, -bits) * std::fabs(exact) + 1e-15) << "entry " << i;
    }
  }
}

// The row error as a fraction of the local exact row spacing, max over the rows of a map.
double max_row_error(const ExpUnit& unit, const Warp& warp, int height) {
  double worst = 0;
  for (int j = 0; j < height; ++j) {
    const double t = (j + 0.5) / height;
    const double spacing = std::exp(t / warp.c0) / (warp.c0 * warp.c1) / height;  // dp/dt / H
    worst = std::max(worst,
                     std::fabs(unit.inverse_warp(warp, t) - exact_inverse_warp(warp, t)) / spacing);
  }
  return worst;
}

// The unit is well conditioned: its row error stays within exp_unit_row_error_bound, a bound
// independent of c1, from c1 -> 0 (k = 1e-9, where (2^x - 1) / c1 with 2^x rounded to F fraction
// bits would be off by 2^-F / |c1| = 6e1 in p, thousands of rows) to c1 -> -1 (k = 1e6), and
// across the branch switch at x = -1 (k = 1, where 1/(c0 ln 2) = 1 puts t = 1 on it). Beyond
// k = 1e6 the last rows are closer than double's 2^-53 near p = 1 (and than any P grid the int64
// budget allows), so the comparison would measure double rounding, not the unit.
TEST(ExpUnit, RowErrorWithinABoundIndependentOfC1) {
  const int height = 2048;
  for (ExpMode mode : {ExpMode::table, ExpMode::table_lerp}) {
    for (int entries : {16, 64, 1024}) {
      const ExpUnitConfig config{mode, entries, 24};
      const auto unit = make_exp_unit(config);
      const double bound = exp_unit_row_error_bound(config, height);
      double largest = 0;
      for (double k : {1e-9, 1e-7, 1e-4, 0.01, 0.5, 1.0, 1.0000001, 3.0, 999.0, 1e6}) {
        const Warp warp{true, -1.0 / std::log1p(k), -k / (1.0 + k)};
        const double error = max_row_error(*unit, warp, height);
        EXPECT_LE(error, bound) << to_string(mode) << " N " << entries << " k " << k;
        largest = std::max(largest, error);
      }
      // Not vacuous: the worst case over these warps is within 8x of the bound.
      EXPECT_GE(largest, bound / 8) << to_string(mode) << " N " << entries;
    }
  }
}

// Continuity in c1 at small |c1|: the row table of a nearly linear warp is the linear one to
// within the bound, on both sides of the default linear_fallback_c1 (1e-7), so handing over to
// linear rasterization there moves no row by more than a small fraction of a row.
TEST(ExpUnit, NearlyLinearWarpGivesNearlyLinearRows) {
  const int height = 4096;
  const ExpUnitConfig config{ExpMode::table_lerp, 64, 24};
  const auto unit = make_exp_unit(config);
  for (double c1 : {-1.01e-7, -0.99e-7, -1e-5}) {
    const double k = -c1 / (1.0 + c1);
    const Warp warp{true, -1.0 / std::log1p(k), c1};
    double worst = 0;
    for (int j = 0; j < height; ++j) {
      const double t = (j + 0.5) / height;
      worst = std::max(worst, std::fabs(unit->inverse_warp(warp, t) - t) * height);
    }
    // |p - t| <= |c1| / 8 (the warp's own departure from linear, Eq. 75 to second order) plus
    // the unit's error: in rows.
    EXPECT_LE(worst, std::fabs(c1) / 8 * height * 1.01 + exp_unit_row_error_bound(config, height))
        << "c1 " << c1;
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
  } catch (const logpsm::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("entries"), std::string::npos);
  }
  EXPECT_THROW(make_exp_unit({ExpMode::table_lerp, 64, 60}), logpsm::InputError);
}

TEST(ExpUnit, RasterizerCountsOneLookupPerRowPerFrame) {
  RasterConfig config;
  MapTarget target{64, 48, log_warp(1e3)};
  ShadowMapRasterizer raster(config, target);
  EXPECT_EQ(raster.counters().value("exp_unit.row_lookups"), 48u);
  EXPECT_EQ(raster.counters().value("exp_unit.row_tables_table_lerp"), 1u);
  raster.clear();
  EXPECT_EQ(raster.counters().value("exp_unit.row_lookups"), 48u);
  MapTarget linear{64, 48, Warp{}};
  ShadowMapRasterizer linear_raster(config, linear);
  EXPECT_EQ(linear_raster.counters().value("exp_unit.row_lookups"), 0u);
}

}  // namespace
}  // namespace logpsm::hw
