#pragma once
// Light directions for sweeps (docs/sweeps.md): uniform on the hemisphere above the scene, or
// from a list of gamma values relative to a view.
#include "core/geometry.h"
#include "scene/scene.h"

#include <cstdint>
#include <vector>

namespace logpsm::sweep {

// `count` unit vectors towards the light (to_light, not the direction the light travels),
// uniform in solid angle on the hemisphere y > 0 (world up, glTF): by Archimedes' hat-box
// theorem the height y of a uniform point on the sphere is uniform, so
//   y = 1 - u1 in (0, 1],  phi = 2 pi u2,  to_light = (sqrt(1 - y^2) cos phi, y, sqrt(1 - y^2) sin
//   phi)
// with u1, u2 in [0, 1) the top 53 bits of consecutive std::mt19937_64 outputs (the standard
// fixes that engine's sequence; std::uniform_real_distribution is not portable). The i-th
// direction depends only on (seed, i), so adding lights to a sweep keeps the earlier ones.
std::vector<Vec3> hemisphere_lights(uint64_t seed, int count);

// to_light for gamma (degrees) and azimuth (degrees) in the view's convention
// (scene/view_spec.h, to_light_from_angles).
Vec3 light_from_gamma(const View& view, double gamma_deg, double azimuth_deg);

// Angle in degrees between the view direction and to_light (the paper's gamma, Fig. 28).
double gamma_deg_of(const View& view, const Vec3& to_light);

}  // namespace logpsm::sweep
