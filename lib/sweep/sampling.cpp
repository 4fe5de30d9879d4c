#include "sweep/sampling.h"

#include "scene/view_spec.h"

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

std::vector<Vec3> hemisphere_lights(uint64_t seed, int count) {
  std::vector<Vec3> out;
  out.reserve(size_t(std::max(count, 0)));
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    const double y = 1.0 - unit_double(rng);
    const double phi = 2.0 * std::numbers::pi * unit_double(rng);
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
