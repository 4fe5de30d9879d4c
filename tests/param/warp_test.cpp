#include "logpsm/param/warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Eq. 75: the warp maps p = 0 (the body's near side) to t = 0 and p = 1 to t = 1.
TEST(LogWarp, MapsEndpointsToUnitInterval) {
  for (double k : {1e-9, 1e-3, 0.5, 9.0, 999.0, 1e4 - 1, 1e6}) {
    const LogWarp w(k);
    EXPECT_NEAR(w.t_of_p(0.0), 0.0, 1e-15) << k;
    EXPECT_NEAR(w.t_of_p(1.0), 1.0, 1e-12) << k;
  }
}

TEST(LogWarp, InverseRoundTripsTo1e12) {
  for (double k : {1e-12, 1e-6, 0.1, 31.0, 999.0, 99999.0}) {
    const LogWarp w(k);
    for (int i = 0; i <= 100; ++i) {
      const double p = i / 100.0;
      EXPECT_NEAR(w.p_of_t(w.t_of_p(p)), p, 1e-12) << "k=" << k << " p=" << p;
      EXPECT_NEAR(w.t_of_p(w.p_of_t(p)), p, 1e-12) << "k=" << k << " t=" << p;
    }
  }
}

// Eq. 75 constants: c1 = -(y1 - y0)/(y1 + a), c0 = -1/log((y1 + a)/(y0 + a)); with y0 = 0,
// y1 = W, a = n' and k = W/n' these are -k/(1+k) and -1/log(1+k). Checked against the
// unnormalised form t = c0 log(c1 p + 1) computed directly.
TEST(LogWarp, MatchesEquation75Constants) {
  const double W = 999.0, nprime = 1.0;  // the paper's overhead LogP: n' = n_e, W = f - n
  const double c1 = -W / (W + nprime), c0 = -1.0 / std::log((W + nprime) / nprime);
  const LogWarp w(W / nprime);
  EXPECT_NEAR(w.c0(), c0, 1e-15);
  EXPECT_NEAR(w.c1(), c1, 1e-15);
  for (double p : {0.001, 0.1, 0.5, 0.9})
    EXPECT_NEAR(w.t_of_p(p), c0 * std::log(c1 * p + 1), 1e-13);
}

// The c1 -> 0 limit (eta -> -1, n' -> infinity) is continuous with the uniform map: t - p is
// O(k) (first-order term -k p (1 - p) / 2, from the series of log1p).
TEST(LogWarp, DegeneratesContinuouslyToUniform) {
  const LogWarp identity;
  for (double k : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
    const LogWarp w(k);
    for (double p : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      EXPECT_NEAR(w.t_of_p(p), identity.t_of_p(p), k) << "k=" << k;
      EXPECT_NEAR(w.t_of_p(p) - p, -k * p * (1 - p) / 2, 2 * k * k + 4e-16) << "k=" << k;
      EXPECT_NEAR(w.dt_dp(p), 1.0, 2 * k) << "k=" << k;
    }
  }
}

TEST(LogWarp, DerivativeMatchesCentralDifference) {
  for (double k : {0.5, 30.0, 999.0}) {
    const LogWarp w(k);
    for (double p : {0.01, 0.3, 0.7, 0.99}) {
      const double h = 1e-6;
      const double fd = (w.t_of_p(p + h) - w.t_of_p(p - h)) / (2 * h);
      EXPECT_NEAR(w.dt_dp(p), fd, 1e-6 * std::abs(fd)) << k << " " << p;
    }
  }
}

// Eq. 76 (with the corrections of docs/parameterizations.md, "Warp strength: the algorithms")
// is continuous at gamma_a, gamma_b and gamma_c.
TEST(ShapingFunction, ContinuousAtBreakpoints) {
  const double theta = 30 * kDeg;
  for (const ShapingFunction& f : {ShapingFunction::logp(), ShapingFunction::p()}) {
    const double ga = f.gamma_a_over_theta * theta, gb = theta,
                 gc = theta + 0.3 * (std::numbers::pi / 2 - theta);
    for (double g : {ga, gb, gc}) {
      const double eps = 1e-9;
      EXPECT_NEAR(f.eta(g - eps, theta), f.eta(g + eps, theta), 1e-6) << g / kDeg;
    }
    EXPECT_DOUBLE_EQ(f.eta(0.0, theta), -1.0);      // rises from -1 (errata)
    EXPECT_NEAR(f.eta(gb, theta), f.eta_b, 1e-12);  // eta_b at gamma_b = theta
    EXPECT_DOUBLE_EQ(f.eta(89 * kDeg, theta), f.eta_c);
    // Symmetric about 90 degrees: a light behind the eye is shaped like one in front.
    EXPECT_DOUBLE_EQ(f.eta(120 * kDeg, theta), f.eta(60 * kDeg, theta));
    // Monotone non-decreasing on [0, 90].
    double prev = -2;
    for (int i = 0; i <= 900; ++i) {
      const double e = f.eta(i * 0.1 * kDeg, theta);
      EXPECT_GE(e, prev - 1e-15);
      prev = e;
    }
  }
}

// Eq. 117: eta = -1 -> n' = infinity (k = 0), eta = 0 -> n' = n + sqrt(n f) for an overhead
// light (W = f - n), eta = 1 -> n' = n.
TEST(ShapingFunction, Equation117Anchors) {
  const double n = 1, f = 1000, alpha = f / n, W = f - n;
  EXPECT_DOUBLE_EQ(k_from_eta(-1.0, alpha), 0.0);
  EXPECT_NEAR(W / k_from_eta(0.0, alpha), n + std::sqrt(n * f), 1e-9);
  EXPECT_NEAR(W / k_from_eta(1.0, alpha), n, 1e-12);
  EXPECT_NEAR(k_from_eta(-1e-12, alpha), k_from_eta(1e-12, alpha), 1e-8);  // continuous at 0
}

TEST(ShapingFunction, LispsmOriginalFalloff) {
  // Po at gamma = 90: n' = n + sqrt(n f); at gamma -> 0 the warp vanishes.
  const double n = 1, f = 1000, W = f - n;
  EXPECT_NEAR(W / k_lispsm_original(W, n, f, std::numbers::pi / 2), n + std::sqrt(n * f), 1e-9);
  EXPECT_NEAR(k_lispsm_original(W, n, f, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(k_lispsm_original(W, n, f, std::numbers::pi), 0.0, 1e-12);
}

}  // namespace
}  // namespace logpsm
