// Geometry edge cases (docs/robustness.md, "Geometry edge cases"): triangles crossing the light
// plane or the eye plane, vertices at 1e7, slivers, zero-area and collinear triangles, a triangle
// covering the whole map, a scene of one triangle, an empty scene. Each scene is rendered with
// every algorithm (point-light cases with those that take point lights) and must give finite
// outputs, no pixel outside the maps, and mismatches only within one texel of a true shadow edge.
#include "common/ground_view.h"
#include "logpsm/core/error.h"
#include "logpsm/scene/gltf_loader.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"
#include "robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>

namespace logpsm {
namespace {

using robustness::all_algorithms;
using robustness::expect_finite_frame;
using robustness::takes_point_lights;

constexpr double kDeg = std::numbers::pi / 180.0;

using test::ground_view;  // the eye 2 m above a ground plane (tests/common)

Light sun(const View& v) {
  Light l;
  l.direction = -to_light_from_angles(v, 60 * kDeg, 30 * kDeg);
  return l;
}

Light lamp(const Vec3& position) {
  Light l;
  l.kind = LightKind::point;
  l.position = position;
  return l;
}

void add_ground(Scene& s, double half) {
  append_quad(s, Vec3(-half, 0, -half), Vec3(-half, 0, half), Vec3(half, 0, half),
              Vec3(half, 0, -half));
}

void add_triangle(Scene& s, const Vec3& a, const Vec3& b, const Vec3& c) {
  const uint32_t base = uint32_t(s.positions.size());
  s.positions.push_back(glm::vec3(a));
  s.positions.push_back(glm::vec3(b));
  s.positions.push_back(glm::vec3(c));
  s.triangles.push_back(glm::uvec3(base, base + 1, base + 2));
}

// How far the mismatch check can be trusted for a scene.
enum class TruthCheck {
  strict,
  // The truth's shadow-ray offset grows with the scene's diagonal (truth/ray_caster.h:
  // 2^-18 * (|p| + D)): with vertices at 1e7 it is about 100 m, so the shadow rays fly over the
  // occluders and the "truth" itself is wrong near them (finding F3, docs/robustness.md).
  untrusted,
};

// Renders `scene` with every algorithm that takes `light` and checks the outputs.
// known(algo) gives a known finding's description for an algorithm, or "".
void expect_all_algorithms_good(Scene scene, const View& view, const Light& light,
                                const std::string& what, TruthCheck check = TruthCheck::strict,
                                std::function<std::string(const std::string&)> known = {}) {
  scene.compute_bounds();
  const RayCaster caster(scene);
  const EyeFrame eye = trace_eye_frame(caster, view, light);
  ASSERT_GT(eye.visible_pixels, 0u) << what;
  ShadowSettings settings;
  settings.texels = 128 * 128;
  for (const std::string& algo : all_algorithms()) {
    if (light.kind == LightKind::point && !takes_point_lights(algo)) continue;
    const std::string where = what + ", " + algo;
    AlgorithmFrame a;
    try {
      a = render_algorithm(algo, scene, eye, settings);
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << ": " << e.what();
      continue;
    }
    expect_finite_frame(eye, a, algo, where);
    if (check == TruthCheck::strict)
      robustness::expect_mismatches_near_edges(a, where, known ? known(algo) : "");
  }
}

// A box on the ground as an occluder, so that there is a shadow edge to get right.
Scene ground_with_box(double half) {
  Scene s;
  add_ground(s, half);
  append_box(s, Vec3(-1, 0, -4), Vec3(1, 1.5, -2));
  return s;
}

TEST(Geometry, TriangleCrossingTheEyePlane) {
  const View v = ground_view();
  Scene s = ground_with_box(30);
  // A wall at x = 3 from 20 m behind the eye to 20 m ahead of it.
  append_quad(s, Vec3(3, 0, 30), Vec3(3, 0, -10), Vec3(3, 4, -10), Vec3(3, 4, 30));
  expect_all_algorithms_good(s, v, sun(v), "wall through the eye plane");
}

TEST(Geometry, TriangleCrossingThePointLightPlane) {
  const View v = ground_view();
  const Vec3 light(0, 5, -3);
  Scene s = ground_with_box(30);
  // A wall through the light's position, reaching from in front of the eye to behind the light.
  append_quad(s, Vec3(-2, 0, 5), Vec3(-2, 0, -15), Vec3(-2, 8, -15), Vec3(-2, 8, 5));
  // A roof tile above the box, at the light's height, crossing its horizontal plane.
  add_triangle(s, Vec3(-1, 4, -1), Vec3(1, 6, -1), Vec3(0, 5, -6));
  expect_all_algorithms_good(s, v, lamp(light), "triangles through the light's planes");
}

TEST(Geometry, TriangleCrossingTheDirectionalLightPlane) {
  // For a directional light the perspective warps put their centre of projection behind the
  // eye; a long ground plane and a tall wall behind the eye reach past it.
  const View v = ground_view();
  Scene s = ground_with_box(500);
  append_quad(s, Vec3(-50, 0, 200), Vec3(50, 0, 200), Vec3(50, 300, 200), Vec3(-50, 300, 200));
  for (double gamma : {30.0, 150.0}) {
    Light l;
    l.direction = -to_light_from_angles(v, gamma * kDeg, 0);
    expect_all_algorithms_good(s, v, l, "long ground, wall behind, gamma " + std::to_string(gamma));
  }
}

TEST(Geometry, HugeCoordinatesGround) {
  const View v = ground_view();
  const Scene s = ground_with_box(1e7);
  expect_all_algorithms_good(s, v, sun(v), "ground at 1e7", TruthCheck::untrusted);
  expect_all_algorithms_good(s, v, lamp(Vec3(0, 5, -3)), "ground at 1e7, point light",
                             TruthCheck::untrusted);
}

TEST(Geometry, HugeCoordinatesSpike) {
  const View v = ground_view();
  Scene s = ground_with_box(30);
  add_triangle(s, Vec3(5, 0, -5), Vec3(1e7, 1e7, -1e7), Vec3(6, 0, -5));  // a spike to 1e7
  expect_all_algorithms_good(s, v, sun(v), "spike to 1e7", TruthCheck::untrusted);
  expect_all_algorithms_good(s, v, lamp(Vec3(0, 5, -3)), "spike to 1e7, point light",
                             TruthCheck::untrusted);
}

TEST(Geometry, Slivers) {
  const View v = ground_view();
  Scene s = ground_with_box(30);
  for (int i = 0; i < 10; ++i) {
    const double x = -4 + 0.8 * i;
    add_triangle(s, Vec3(x, 0.01, 5), Vec3(x + 1e-5, 0.01, 5), Vec3(x, 2, -20));  // needles
  }
  add_triangle(s, Vec3(-5, 1, -6), Vec3(5, 1, -6), Vec3(0, 1 + 1e-6, -6));  // a flat sliver
  expect_all_algorithms_good(s, v, sun(v), "slivers");
}

TEST(Geometry, ZeroAreaAndCollinearTriangles) {
  const View v = ground_view();
  Scene s = ground_with_box(30);
  add_triangle(s, Vec3(0, 1, -3), Vec3(0, 1, -3), Vec3(0, 1, -3));   // coincident
  add_triangle(s, Vec3(-2, 1, -3), Vec3(0, 2, -3), Vec3(2, 3, -3));  // collinear
  add_triangle(s, Vec3(-2, 0, 0), Vec3(2, 0, 0), Vec3(-2, 0, 0));    // two coincide
  const uint32_t i = uint32_t(s.positions.size());  // a repeated index, as glTF could give
  s.positions.push_back(glm::vec3(1, 1, -1));
  s.positions.push_back(glm::vec3(2, 2, -1));
  s.triangles.push_back(glm::uvec3(i, i + 1, i));
  expect_all_algorithms_good(s, v, sun(v), "zero-area triangles");
}

TEST(Geometry, OneTriangleCoveringTheWholeMap) {
  const View v = ground_view();
  Scene s;
  add_triangle(s, Vec3(-1e4, 0, 1e4), Vec3(1e4, 0, 1e4), Vec3(0, 0, -1e4));
  expect_all_algorithms_good(s, v, sun(v), "one huge triangle");
  Scene with_box = s;
  append_box(with_box, Vec3(-1, 0, -4), Vec3(1, 1.5, -2));
  expect_all_algorithms_good(with_box, v, sun(v), "huge triangle and a box");
  expect_all_algorithms_good(with_box, v, lamp(Vec3(0, 5, -3)), "huge triangle and a box, lamp");
}

TEST(Geometry, OneSmallTriangle) {
  const View v = ground_view();
  Scene s;
  add_triangle(s, Vec3(-1, 0, -5), Vec3(1, 0, -5), Vec3(0, 1, -5));
  expect_all_algorithms_good(s, v, sun(v), "one small triangle");
}

// An empty scene cannot be loaded from glTF (the loader refuses "no triangles"); built in
// memory it must not crash: the view sees nothing, and the plan refuses or renders nothing.
TEST(Geometry, EmptyScene) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("logpsm-empty-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "empty.gltf";
  std::ofstream(file) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}]})";
  try {
    load_gltf(file);
    ADD_FAILURE() << "an empty glTF scene loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no triangles"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);

  Scene empty;
  empty.compute_bounds();
  const View v = ground_view();
  const RayCaster caster(empty);
  const EyeFrame eye = trace_eye_frame(caster, v, sun(v));
  EXPECT_EQ(eye.visible_pixels, 0u);
  for (const std::string& algo : all_algorithms()) {
    try {
      ShadowSettings settings;
      settings.texels = 128 * 128;
      const AlgorithmFrame a = render_algorithm(algo, empty, eye, settings);
      expect_finite_frame(eye, a, algo, "empty scene, " + algo);
    } catch (const InputError&) {
      // Refusing is fine ("the view frustum contains none of the scene").
    } catch (const std::exception& e) {
      ADD_FAILURE() << algo << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace logpsm
