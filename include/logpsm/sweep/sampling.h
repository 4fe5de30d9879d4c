#pragma once
// Light directions for sweeps (docs/sweeps.md): uniform on the hemisphere above the scene, or
// from a list of gamma values relative to a view.
#include "logpsm/core/geometry.h"
#include "logpsm/scene/scene.h"

#include <cstdint>
#include <vector>

namespace logpsm::sweep {

// `count` unit vectors towards the light (to_light, not the direction the light travels),
// stratified in solid angle over the hemisphere y > 0 (world up, glTF), or over the whole sphere.
// By Archimedes' hat-box theorem the height y of a uniform point on the sphere is uniform, so
// equal steps of y cut equal-area bands; light i takes band i at a random height within it and
// a golden-ratio azimuth with a random offset:
//   y_i = 1 - (i + u1) / count        (hemisphere; sphere: 1 - 2 (i + u1) / count),
//   phi_i = 2 pi frac(i / golden + u2),  to_light = (sqrt(1 - y^2) cos phi, y, sqrt(1 - y^2) sin
//   phi)
// with u1, u2 in [0, 1) the top 53 bits of consecutive std::mt19937_64 outputs (the standard
// fixes that engine's sequence; std::uniform_real_distribution is not portable). Every band holds
// exactly one light, so the worst case over the hemisphere is found with far fewer lights than
// with independent samples; the directions depend on (seed, count).
std::vector<Vec3> stratified_lights(uint64_t seed, int count, bool whole_sphere = false);

// to_light for gamma (degrees) and azimuth (degrees) in the view's convention
// (scene/view_spec.h, to_light_from_angles).
Vec3 light_from_gamma(const View& view, double gamma_deg, double azimuth_deg);

// Angle in degrees between the view direction and to_light (the paper's gamma, Fig. 28).
double gamma_deg_of(const View& view, const Vec3& to_light);
// The azimuth in degrees, in (-180, 180], of to_light about the view direction in the same
// convention (0 towards the view's up, 90 towards its right); 0 when to_light is along the view
// direction.
double azimuth_deg_of(const View& view, const Vec3& to_light);

}  // namespace logpsm::sweep
