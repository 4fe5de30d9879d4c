// Continuity of the headline error as the light turns through the plane of a wall, on the two
// procedural scenes of axis-aligned box buildings seen down a street: town's default view at
// gamma 45 and the street canyon's (f/n = 4e4) at gamma 120, the light running along the street
// (data/views/street-along.json). At azimuth 0 the side walls are exactly edge-on to the light;
// at 0.001, 0.1 and 1 degree they are lit at n . l of about 1e-5, 1e-3 and 1e-2. The raw mismatch
// jumps there (0.13% to 1.09% for logp at 256 x 256: the truth calls the grazing walls lit, the map
// shadowed); the shading-weighted mismatch (render/mismatch.h) must not, for every algorithm. The
// statistics must hold no sentinel, and m_d's perspective part must not see the walls at all.
#include "logpsm/render/frame.h"
#include "logpsm/render/metrics.h"
#include "logpsm/render/mismatch.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const double kAzimuths[] = {0.0, 0.001, 0.1, 1.0};

struct World {
  Scene scene;
  RayCaster caster;
  double gamma_deg;
  explicit World(const std::string& name, double gamma)
      : scene(make_procedural(name, 1)), caster(scene), gamma_deg(gamma) {}
};
const World& world(const std::string& name) {
  static const World town("town", 45), street("street", 120);
  return name == "town" ? town : street;
}

using Case = std::tuple<std::string, std::string>;  // scene, algorithm
class AzimuthContinuity : public ::testing::TestWithParam<Case> {};

TEST_P(AzimuthContinuity, WeightedMismatchIsContinuousThroughAnEdgeOnWall) {
  const auto& [scene_name, algorithm] = GetParam();
  const World& w = world(scene_name);
  const Scene& scene = w.scene;
  const RayCaster& caster = w.caster;
  View view = default_view(scene_name);
  view.width = 128;
  view.height = 128;
  ShadowSettings settings;
  settings.texels = 512 * 512;
  std::vector<AlgorithmFrame> frames;
  std::vector<Vec3> lights;
  std::vector<double> weights;  // sum of the shading weights over visible pixels
  uint64_t pixels = 0;
  for (double azimuth : kAzimuths) {
    Light light;
    light.direction = -to_light_from_angles(view, w.gamma_deg * kDeg, azimuth * kDeg);
    lights.push_back(light.direction);
    const EyeFrame eye = trace_eye_frame(caster, view, light);
    frames.push_back(render_algorithm(algorithm, scene, eye, settings));
    double sum = 0;
    for (size_t i = 0; i < eye.truth.size(); ++i)
      if (eye.truth[i] != kVisNoHit) sum += frames.back().shading_weight[i];
    weights.push_back(sum);
    pixels = eye.visible_pixels;
  }
  // The walls are edge-on at azimuth 0 only, and counted apart there.
  EXPECT_GT(frames[0].excluded.edge_on, 100u);
  for (size_t k = 1; k < frames.size(); ++k) EXPECT_EQ(frames[k].excluded.edge_on, 0u);
  for (size_t k = 0; k < frames.size(); ++k) {
    const AlgorithmFrame& f = frames[k];
    // No sentinel in a statistic.
    for (const ErrorStats* s : {&f.m_a_stats, &f.m_d_stats, &f.persp_d_stats, &f.projection_stats})
      EXPECT_LT(s->max, kMaxTexelMetric) << "azimuth " << kAzimuths[k];
  }
  // Continuity. From azimuth 0 to 0.001 (the walls from edge-on to n . l = 1.2e-5) the weighted
  // mismatch may change by 2% of itself plus 1e-4: the raw mismatch jumped by a factor of 8
  // there. For the larger turns, a Lipschitz bound: turning the light from l_a to l_b changes
  // each pixel's weight by at most |l_a - l_b|, so re-weighting alone moves the weighted mismatch
  // by at most N |l_a - l_b| / W (N visible pixels, W the smaller weight sum); on top, the
  // aliasing pattern of a coarse map moves when its light frame turns by a degree (standard's
  // S is 5e5 here: 5.1% at 0.1 degree, 9.2% at 1), so half the value is allowed as well. That
  // still refuses a jump like the raw mismatch's.
  {
    const double a = frames[0].weighted.fraction, b = frames[1].weighted.fraction;
    EXPECT_LE(std::abs(a - b), 0.02 * std::max(a, b) + 1e-4)
        << "azimuth 0 -> 0.001: " << a << " " << b;
  }
  for (size_t k = 2; k < frames.size(); ++k) {
    const double a = frames[k - 1].weighted.fraction, b = frames[k].weighted.fraction;
    const double turn = glm::length(lights[k] - lights[k - 1]);
    const double allowed =
        0.5 * std::max(a, b) + 1e-4 + double(pixels) * turn / std::min(weights[k - 1], weights[k]);
    EXPECT_LE(std::abs(a - b), allowed)
        << "azimuth " << kAzimuths[k - 1] << " -> " << kAzimuths[k] << ": " << a << " " << b;
  }
  // m_d's perspective part is a property of the parameterization: the grazing walls, whose
  // projection factor grows as 1 / (n . l), leave its p95 within 10% across the turn, while
  // m_d's own p95 grows with the projection factor.
  for (size_t k = 1; k < frames.size(); ++k) {
    const double a = frames[k - 1].persp_d_stats.p95, b = frames[k].persp_d_stats.p95;
    EXPECT_LE(std::abs(a - b), 0.1 * std::max(a, b))
        << "persp_d p95, azimuth " << kAzimuths[k - 1] << " -> " << kAzimuths[k];
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = std::get<0>(info.param) + "_" + std::get<1>(info.param);
  for (char& c : name)
    if (c == '+') c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(EveryAlgorithm, AzimuthContinuity,
                         ::testing::Combine(::testing::Values("town", "street"),
                                            ::testing::Values("standard", "p", "po", "logp", "zp5",
                                                              "zp5+p", "zp5+logp", "fp+p", "fpc+p",
                                                              "fpcs+p", "fp+logp", "fpc+logp",
                                                              "fpcs+logp")),
                         case_name);

}  // namespace
}  // namespace logpsm
