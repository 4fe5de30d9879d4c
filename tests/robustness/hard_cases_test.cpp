// The hard-case matrix (docs/robustness.md, "The hard-case matrix"): every algorithm name against
// directional lights at gamma in {0, 1e-6, theta - 1e-3, theta + 1e-3, 90, 180 - 1e-6, 180} degrees
// (theta = 30: fov 60, image wider than tall) and f/n in {10, 1000, 1e5, 1e8, 1e12}, and against
// point lights inside the view frustum, on a face plane and far away. Each case renders plane-poles
// at 64 x 48 pixels with a 128 x 128 texel budget and checks that the plan and every per-pixel
// channel and report field are finite, that no pixel is looked up outside every map, and that every
// mismatch against Embree truth has a true shadow edge within one texel of it.
#include "logpsm/core/error.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"
#include "robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <numbers>
#include <tuple>

namespace logpsm {
namespace {

using robustness::all_algorithms;
using robustness::expect_finite_frame;
using robustness::takes_point_lights;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTheta = 30.0;  // half the vertical field of view; the smaller half-angle
const double kGammas[] = {0.0, 1e-6, kTheta - 1e-3, kTheta + 1e-3, 90.0, 180.0 - 1e-6, 180.0};
const double kFarOverNear[] = {10.0, 1000.0, 1e5, 1e8, 1e12};
constexpr uint64_t kTexels = 128 * 128;

// plane-poles seen from its default eye, raised a little above the horizon so that a light at
// gamma = 0 (straight at the eye) is above the ground and casts long shadows towards the eye.
View hard_case_view(double far_over_near) {
  ViewLightSpec spec;
  spec.camera_position = Vec3(-40, 2, 40);
  spec.camera_target = Vec3(0, 6, 0);
  spec.fov_deg = 2 * kTheta;
  spec.far = 150;
  spec.fn = far_over_near;
  spec.width = 64;
  spec.height = 48;
  return resolve_view(spec, default_view("plane-poles"));
}

// Point lights relative to the view: inside the frustum (20 m ahead, 1 m above the axis), on
// the plane of the left face (25 m along it), and far away above and ahead (outside).
enum class PointPlace { inside, on_face, far_away };
const char* to_string(PointPlace p) {
  return p == PointPlace::inside ? "inside" : p == PointPlace::on_face ? "on_face" : "far_away";
}
Vec3 point_light_position(const View& v, PointPlace place) {
  const Vec3 r = v.right();
  const double tan_x = std::tan(kTheta * kDeg) * v.aspect();
  switch (place) {
    case PointPlace::inside:
      return v.eye + 20.0 * v.forward + 1.0 * v.up;
    case PointPlace::on_face:
      return v.eye + 25.0 * (v.forward - tan_x * r);
    case PointPlace::far_away:
      return v.eye + 5000.0 * v.forward + 8000.0 * v.up;
  }
  return v.eye;
}

struct World {
  Scene scene = make_plane_poles(3);
  RayCaster caster{scene};
  std::map<std::string, std::unique_ptr<EyeFrame>> frames;

  const EyeFrame& frame(const std::string& key, const View& view, const Light& light) {
    auto& slot = frames[key];
    if (!slot) slot = std::make_unique<EyeFrame>(trace_eye_frame(caster, view, light));
    return *slot;
  }
};
World& world() {
  static World w;
  return w;
}

ShadowSettings settings() {
  ShadowSettings s;
  s.texels = kTexels;
  return s;
}

void expect_good_render(const std::string& algo, const EyeFrame& eye, const std::string& where) {
  World& w = world();
  ASSERT_GT(eye.visible_pixels, 0u) << where;
  AlgorithmFrame a;
  try {
    a = render_algorithm(algo, w.scene, eye, settings());
  } catch (const std::exception& e) {
    FAIL() << where << ": " << e.what();
  }
  expect_finite_frame(eye, a, algo, where);
  robustness::expect_mismatches_near_edges(a, where);
}

class DirectionalHardCase
    : public ::testing::TestWithParam<std::tuple<std::string, double, double>> {};

TEST_P(DirectionalHardCase, RendersFiniteWithMismatchesAtEdges) {
  const auto& [algo, gamma, fn] = GetParam();
  const View view = hard_case_view(fn);
  Light light;
  light.direction = -to_light_from_angles(view, gamma * kDeg, 0.0);
  const std::string where = algo + " gamma " + std::to_string(gamma) + " f/n " + std::to_string(fn);
  const EyeFrame& eye =
      world().frame("g" + std::to_string(gamma) + "/" + std::to_string(fn), view, light);
  expect_good_render(algo, eye, where);
}

std::string directional_name(
    const ::testing::TestParamInfo<std::tuple<std::string, double, double>>& info) {
  std::string name = std::get<0>(info.param);
  for (char& c : name)
    if (c == '+') c = '_';
  const int gi = int(std::find(std::begin(kGammas), std::end(kGammas), std::get<1>(info.param)) -
                     std::begin(kGammas));
  static const char* gamma_names[] = {"g0",  "g1e_6",      "g_theta_minus", "g_theta_plus",
                                      "g90", "g180_minus", "g180"};
  return name + "_" + gamma_names[gi] + "_fn" + std::to_string(int64_t(std::get<2>(info.param)));
}

INSTANTIATE_TEST_SUITE_P(Matrix, DirectionalHardCase,
                         ::testing::Combine(::testing::ValuesIn(all_algorithms()),
                                            ::testing::ValuesIn(kGammas),
                                            ::testing::ValuesIn(kFarOverNear)),
                         directional_name);

class PointLightHardCase
    : public ::testing::TestWithParam<std::tuple<std::string, PointPlace, double>> {};

TEST_P(PointLightHardCase, RendersOrRefuses) {
  const auto& [algo, place, fn] = GetParam();
  const View view = hard_case_view(fn);
  Light light;
  light.kind = LightKind::point;
  light.position = point_light_position(view, place);
  const std::string where =
      algo + " point light " + to_string(place) + " f/n " + std::to_string(fn);
  World& w = world();
  if (!takes_point_lights(algo)) {
    PlanInputs in;
    in.view = view;
    in.light = light;
    in.scene_bounds = w.scene.bounds;
    in.texels_total = kTexels;
    EXPECT_THROW(build_plan(algo, in), InputError) << where;
    return;
  }
  const EyeFrame& eye =
      w.frame(std::string("p") + to_string(place) + "/" + std::to_string(fn), view, light);
  expect_good_render(algo, eye, where);
}

std::string point_light_name(
    const ::testing::TestParamInfo<std::tuple<std::string, PointPlace, double>>& info) {
  std::string name = std::get<0>(info.param);
  for (char& c : name)
    if (c == '+') c = '_';
  return name + "_" + to_string(std::get<1>(info.param)) + "_fn" +
         std::to_string(int64_t(std::get<2>(info.param)));
}

INSTANTIATE_TEST_SUITE_P(Matrix, PointLightHardCase,
                         ::testing::Combine(::testing::ValuesIn(all_algorithms()),
                                            ::testing::Values(PointPlace::inside,
                                                              PointPlace::on_face,
                                                              PointPlace::far_away),
                                            ::testing::ValuesIn(kFarOverNear)),
                         point_light_name);

}  // namespace
}  // namespace logpsm
