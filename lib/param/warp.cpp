#include "logpsm/param/warp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace logpsm {

namespace {
// k / log1p(k), continuous at k = 0 (series 1 + k/2 - k^2/12 below 1e-6).
double k_over_log1p(double k) {
  if (k < 1e-6) return 1.0 + k / 2.0 - k * k / 12.0;
  return k / std::log1p(k);
}
}  // namespace

LogWarp::LogWarp(double k) : k_(k > 0.0 && std::isfinite(k) ? k : 0.0), log1p_k_(std::log1p(k_)) {}

double LogWarp::c0() const {
  return identity() ? -std::numeric_limits<double>::infinity() : -1.0 / log1p_k_;
}
double LogWarp::c1() const {
  return -k_ / (1.0 + k_);
}

double LogWarp::t_of_p(double p) const {
  if (identity()) return p;
  // t = -log1p(c1 p) / log1p(k). Both logs keep full relative precision for small arguments,
  // so their ratio does too (no cancellation as k -> 0). For p >= 1/2 the argument 1 + c1 p
  // approaches 1/(1+k) and log1p becomes ill-conditioned for large k; there the equivalent
  // t = 1 - log1p(k (1 - p)) / log1p(k) is exact in 1 - p (Sterbenz) and well-conditioned.
  if (p >= 0.5) return 1.0 - std::log1p(k_ * (1.0 - p)) / log1p_k_;
  return -std::log1p(c1() * p) / log1p_k_;
}

double LogWarp::p_of_t(double t) const {
  if (identity()) return t;
  // p = expm1(t / c0) / c1 = -(1 + k) / k * expm1(-t log1p(k))   (Eq. 82)
  return -(1.0 + k_) / k_ * std::expm1(-t * log1p_k_);
}

double LogWarp::dt_dp(double p) const {
  if (identity()) return 1.0;
  // dt/dp = c0 c1 / (1 + c1 p) = (k / log1p(k)) / (1 + k (1 - p))
  return k_over_log1p(k_) / (1.0 + k_ * (1.0 - p));
}

double ShapingFunction::eta(double gamma, double theta) const {
  const double quarter = std::numbers::pi / 2;
  double g = std::fmod(std::abs(gamma), 2 * std::numbers::pi);
  if (g > std::numbers::pi) g = 2 * std::numbers::pi - g;
  if (g > quarter) g = std::numbers::pi - g;  // symmetric about 90 degrees
  const double ga = gamma_a_over_theta * theta;
  const double gb = theta;
  const double gc = theta + 0.3 * (quarter - theta);
  if (g <= ga) return -1.0;
  if (g < gb) return -1.0 + (eta_b + 1.0) * (g - ga) / (gb - ga);
  if (g < gc) return eta_b + (eta_c - eta_b) * std::sin((g - gb) / (gc - gb) * quarter);
  return eta_c;
}

double k_from_eta(double eta, double alpha) {
  eta = std::clamp(eta, -1.0, 1.0);
  const double sa = std::sqrt(alpha);
  // n' / W = 1/(alpha - 1) * { (sqrt(a) + 1 - eta (a - 1)) / (eta + 1)   eta < 0
  //                          { (sqrt(a) + 1) / (eta sqrt(a) + 1)          eta >= 0
  // so k = W / n' is the reciprocal; eta = -1 gives k = 0 exactly.
  if (eta < 0.0) return (alpha - 1.0) * (eta + 1.0) / (sa + 1.0 - eta * (alpha - 1.0));
  return (alpha - 1.0) * (eta * sa + 1.0) / (sa + 1.0);
}

double k_lispsm_original(double W, double near, double far, double gamma) {
  const double s = std::abs(std::sin(gamma));
  const double nprime = (near + std::sqrt(near * far));
  return W * s / nprime;  // W / (nprime / sin gamma); 0 at gamma = 0 or 180 degrees
}

}  // namespace logpsm
