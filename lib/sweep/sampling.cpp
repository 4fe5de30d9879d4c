#include "logpsm/sweep/sampling.h"

#include "logpsm/scene/view_spec.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace logpsm::sweep {

namespace {
double unit_double(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}
}  // namespace

std::vector<Vec3> stratified_lights(uint64_t seed, int count, bool whole_sphere) {
  std::vector<Vec3> out;
  out.reserve(size_t(std::max(count, 0)));
  std::mt19937_64 rng(seed);
  const double inverse_golden = 2.0 / (1.0 + std::sqrt(5.0));
  const double span = whole_sphere ? 2.0 : 1.0;
  for (int i = 0; i < count; ++i) {
    const double u1 = unit_double(rng), u2 = unit_double(rng);
    const double y = 1.0 - span * (double(i) + u1) / double(count);
    const double turn = double(i) * inverse_golden + u2;
    const double phi = 2.0 * std::numbers::pi * (turn - std::floor(turn));
    const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
    out.push_back(Vec3(r * std::cos(phi), y, r * std::sin(phi)));
  }
  return out;
}

Vec3 light_from_gamma(const View& view, double gamma_deg, double azimuth_deg) {
  constexpr double deg = std::numbers::pi / 180.0;
  return to_light_from_angles(view, gamma_deg * deg, azimuth_deg * deg);
}

double gamma_deg_of(const View& view, const Vec3& to_light) {
  const double c =
      std::clamp(glm::dot(glm::normalize(view.forward), glm::normalize(to_light)), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

}  // namespace logpsm::sweep

namespace logpsm::sweep {

double azimuth_deg_of(const View& view, const Vec3& to_light) {
  const Vec3 f = glm::normalize(view.forward);
  const Vec3 u = glm::normalize(view.up - glm::dot(view.up, f) * f);
  const Vec3 r = glm::cross(f, u);
  const Vec3 d = glm::normalize(to_light);
  const double x = glm::dot(d, u), y = glm::dot(d, r);
  if (x == 0 && y == 0) return 0;
  return std::atan2(y, x) * 180.0 / std::numbers::pi;
}

}  // namespace logpsm::sweep
