// View and Light methods, and view/light specifications (JSON files, merge, resolve).
#include "logpsm/scene/view_spec.h"
#include "logpsm/core/error.h"
#include "logpsm/scene/procedural.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

namespace logpsm {
namespace {

const std::filesystem::path kViews = std::filesystem::path(LOGPSM_SOURCE_DIR) / "data" / "views";
constexpr double kDeg = std::numbers::pi / 180.0;

// A view that is neither axis-aligned nor at the origin, with an up that is not orthogonal to
// forward until made so.
View tilted_view() {
  View v;
  v.eye = Vec3(12.5, -3.25, 40.0);
  v.forward = glm::normalize(Vec3(0.3, -0.4, -1.0));
  v.up = glm::normalize(Vec3(0.1, 1.0, 0.2) - glm::dot(Vec3(0.1, 1.0, 0.2), v.forward) * v.forward);
  v.fov_y = 50 * kDeg;
  v.near = 0.25;
  v.far = 800;
  v.width = 640;
  v.height = 360;
  return v;
}

Vec3 transform_point(const Mat4& m, const Vec3& p) {
  return Vec3(m * Vec4(p, 1.0));
}
Vec4 clip(const View& v, const Vec3& p) {
  return v.projection_matrix() * v.view_matrix() * Vec4(p, 1.0);
}

void expect_near(const Vec3& a, const Vec3& b, double tol, const std::string& what = "") {
  EXPECT_NEAR(glm::length(a - b), 0.0, tol) << what << ": (" << a.x << ", " << a.y << ", " << a.z
                                            << ") vs (" << b.x << ", " << b.y << ", " << b.z << ")";
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// ---- View ----------------------------------------------------------------------------------

TEST(ViewMatrix, MapsEyeToOriginAndForwardToMinusZ) {
  const View v = tilted_view();
  const Mat4 m = v.view_matrix();
  expect_near(transform_point(m, v.eye), Vec3(0), 1e-12, "eye");
  expect_near(transform_point(m, v.eye + 7.0 * v.forward), Vec3(0, 0, -7), 1e-12, "forward");
  expect_near(transform_point(m, v.eye + v.up), Vec3(0, 1, 0), 1e-12, "up");
  expect_near(transform_point(m, v.eye + v.right()), Vec3(1, 0, 0), 1e-12, "right");
  // The same matrix as glm::lookAt (right-handed, camera looking down -z).
  const Mat4 look = glm::lookAt(v.eye, v.eye + v.forward, v.up);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[c][r], look[c][r], 1e-12) << c << "," << r;
  }
}

TEST(ViewProjection, MapsNearAndFarPlanesToClipMinusOneAndPlusOne) {
  const View v = tilted_view();
  const Vec3 off = 0.1 * v.right() + 0.05 * v.up;  // off-axis points on the planes
  for (auto [depth, ndc_z] : {std::pair{v.near, -1.0}, {v.far, 1.0}}) {
    const Vec4 c = clip(v, v.eye + depth * (v.forward + off));
    EXPECT_NEAR(c.w, depth, 1e-9 * depth);
    EXPECT_NEAR(c.z / c.w, ndc_z, 1e-9);
  }
  const Vec4 mid = clip(v, v.eye + 10.0 * v.forward);
  EXPECT_GT(mid.z / mid.w, -1.0);
  EXPECT_LT(mid.z / mid.w, 1.0);
}

TEST(ViewFrustum, CornersAreOnThePlanesInTheDocumentedOrder) {
  const View v = tilted_view();
  const std::array<Vec3, 8> corners = v.frustum_corners();
  // scene.h: near face then far face, each bottom-left, bottom-right, top-right, top-left.
  const std::array<glm::dvec2, 4> ndc{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
  for (int i = 0; i < 8; ++i) {
    const Vec4 c = clip(v, corners[size_t(i)]);
    EXPECT_NEAR(c.x / c.w, ndc[size_t(i % 4)].x, 1e-9) << i;
    EXPECT_NEAR(c.y / c.w, ndc[size_t(i % 4)].y, 1e-9) << i;
    EXPECT_NEAR(c.z / c.w, i < 4 ? -1.0 : 1.0, 1e-9) << i;
    EXPECT_NEAR(glm::dot(corners[size_t(i)] - v.eye, v.forward), i < 4 ? v.near : v.far, 1e-9);
  }
}

TEST(ViewFrustum, PolyhedronHasTheCornersAndContainsTheAxis) {
  const View v = tilted_view();
  const ConvexPolyhedron body = v.frustum();
  ASSERT_EQ(body.vertices().size(), 8u);
  ASSERT_EQ(body.planes().size(), 6u);
  for (const Vec3& corner : v.frustum_corners()) {
    for (const Plane& p : body.planes()) EXPECT_LE(p.signed_distance(corner), 1e-6);
  }
  const Vec3 inside = v.eye + 0.5 * (v.near + v.far) * v.forward;
  const Vec3 behind = v.eye - v.forward;
  bool outside_some = false;
  for (const Plane& p : body.planes()) {
    EXPECT_LT(p.signed_distance(inside), 0.0);
    outside_some = outside_some || p.signed_distance(behind) > 0;
  }
  EXPECT_TRUE(outside_some);
}

TEST(ViewValidate, AcceptsGoodViewsAndRejectsEachBadField) {
  EXPECT_NO_THROW(View{}.validate());
  EXPECT_NO_THROW(tilted_view().validate());
  const double nan = std::nan(""), inf = INFINITY;
  struct Case {
    const char* field;
    std::function<void(View&)> spoil;
  };
  const std::vector<Case> cases{
      {"eye", [&](View& v) { v.eye.y = nan; }},
      {"eye", [&](View& v) { v.eye.x = inf; }},
      {"forward", [](View& v) { v.forward = Vec3(0, 0, -2); }},
      {"forward", [&](View& v) { v.forward.z = nan; }},
      {"up", [](View& v) { v.up = Vec3(0, 0.5, 0); }},
      {"up", [](View& v) { v.up = Vec3(0, 0, -1); }},  // parallel to forward
      {"fov_y", [](View& v) { v.fov_y = 0; }},
      {"fov_y", [](View& v) { v.fov_y = std::numbers::pi; }},
      {"fov_y", [&](View& v) { v.fov_y = nan; }},
      {"near", [](View& v) { v.near = 0; }},
      {"near", [](View& v) { v.near = -1; }},
      {"near", [&](View& v) { v.near = nan; }},
      {"far", [](View& v) { v.far = v.near; }},
      {"far", [&](View& v) { v.far = inf; }},
      {"width", [](View& v) { v.width = 0; }},
      {"width", [](View& v) { v.width = 16385; }},
      {"height", [](View& v) { v.height = -3; }},
      {"height", [](View& v) { v.height = 100000; }},
  };
  for (const Case& c : cases) {
    View v;
    c.spoil(v);
    const std::string message = message_of([&] { v.validate(); });
    EXPECT_NE(message.find(c.field), std::string::npos) << c.field << ": " << message;
  }
  View edge;
  edge.width = 16384;  // the limit itself is allowed
  edge.height = 1;
  EXPECT_NO_THROW(edge.validate());
}

TEST(ViewLightValidate, RejectsNonFiniteAndNonUnit) {
  EXPECT_NO_THROW(Light{}.validate());
  Light l;
  l.direction = Vec3(0, -2, 0);
  EXPECT_NE(message_of([&] { l.validate(); }).find("direction"), std::string::npos);
  l.direction = Vec3(0, std::nan(""), 0);
  EXPECT_NE(message_of([&] { l.validate(); }).find("direction"), std::string::npos);
  Light p;
  p.kind = LightKind::point;
  p.direction = Vec3(0, 3, 0);  // unused by a point light
  EXPECT_NO_THROW(p.validate());
  p.position = Vec3(INFINITY, 0, 0);
  EXPECT_NE(message_of([&] { p.validate(); }).find("position"), std::string::npos);
}

// ---- Specs: presets ----------------------------------------------------------------------------

TEST(SpecPresets, EveryPresetParsesAndResolves) {
  int presets = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kViews)) {
    if (entry.path().extension() != ".json") continue;
    ++presets;
    SCOPED_TRACE(entry.path().string());
    const ViewLightSpec spec = parse_view_light_json(entry.path());
    const View view = resolve_view(spec, View{});
    EXPECT_NO_THROW(view.validate());
    const Light light = resolve_light(spec, view, Light{});
    EXPECT_NO_THROW(light.validate());
  }
  EXPECT_GE(presets, 5);
}

void expect_same_view(const View& a, const View& b) {
  expect_near(a.eye, b.eye, 1e-12, "eye");
  expect_near(a.forward, b.forward, 1e-12, "forward");
  expect_near(a.up, b.up, 1e-12, "up");
  EXPECT_NEAR(a.fov_y, b.fov_y, 1e-12);
  EXPECT_NEAR(a.near, b.near, 1e-12);
  EXPECT_NEAR(a.far, b.far, 1e-9);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
}

TEST(SpecPresets, AgreeWithTheDefaultViews) {
  for (auto [file, scene] : {std::pair{"town-default.json", "town"},
                             {"town-overhead.json", "town"},
                             {"town-dueling.json", "town"},
                             {"plane-poles-overhead.json", "plane-poles"},
                             {"plane-poles-low.json", "plane-poles"},
                             {"street-along.json", "street"},
                             {"street-default.json", "street"}}) {
    SCOPED_TRACE(file);
    // Resolved against a fallback that shares nothing with the default view.
    expect_same_view(resolve_view(parse_view_light_json(kViews / file), tilted_view()),
                     default_view(scene));
  }
}

TEST(SpecPresets, LightAnglesAreTheDocumentedOnes) {
  for (auto [file, gamma, azimuth] : {std::tuple{"town-default.json", 90.0, 60.0},
                                      {"town-overhead.json", 90.0, 0.0},
                                      {"town-dueling.json", 20.0, 0.0},
                                      {"plane-poles-overhead.json", 90.0, 0.0},
                                      {"plane-poles-low.json", 80.0, 75.0},
                                      {"street-along.json", 120.0, 0.0},
                                      {"street-default.json", 100.0, 60.0}}) {
    const ViewLightSpec spec = parse_view_light_json(kViews / file);
    EXPECT_EQ(spec.light_gamma_deg, gamma) << file;
    EXPECT_EQ(spec.light_azimuth_deg, azimuth) << file;
  }
}

// Möller-Trumbore (1997), for the shadow test below: does the ray o + t d, t in (eps, inf), hit
// the triangle?
bool ray_hits(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-12) return false;
  const Vec3 s = o - a;
  const double u = glm::dot(s, p) / det;
  if (u < 0 || u > 1) return false;
  const Vec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (v < 0 || u + v > 1) return false;
  return glm::dot(e2, q) / det > 1e-6;
}

TEST(SpecPresets, TownDefaultFrameHasShadowsAcrossTheStreetNearTheEye) {
  // The purpose of town-default.json: shadow edges on the road close to the near plane. Cast
  // shadow rays from road points (y = 0, |x| < 4) 3-20 m ahead of the eye, brute force.
  const Scene town = make_town(0);
  const ViewLightSpec spec = parse_view_light_json(kViews / "town-default.json");
  const View view = resolve_view(spec, View{});
  const Light light = resolve_light(spec, view, Light{});
  const Vec3 to_light = -light.direction;
  ASSERT_GT(to_light.y, 0.3);               // a sun of about 30 degrees
  std::vector<std::array<Vec3, 3>> nearby;  // triangles that can shadow the sampled road
  for (const glm::uvec3& t : town.triangles) {
    const std::array<Vec3, 3> tri{Vec3(town.positions[t[0]]), Vec3(town.positions[t[1]]),
                                  Vec3(town.positions[t[2]])};
    const Vec3 centre = (tri[0] + tri[1] + tri[2]) / 3.0;
    if (std::abs(centre.z - view.eye.z) < 80 && std::abs(centre.x - view.eye.x) < 120) {
      nearby.push_back(tri);
    }
  }
  int lit = 0, shadowed = 0, shadowed_within_10m = 0;
  for (double z = -3.0; z >= -20.0; z -= 0.5) {
    for (double x = -4.0; x <= 4.0; x += 0.5) {
      const Vec3 p(x, 0.0, z);
      bool blocked = false;
      for (const auto& tri : nearby) {
        if (ray_hits(p + 1e-4 * Vec3(0, 1, 0), to_light, tri[0], tri[1], tri[2])) {
          blocked = true;
          break;
        }
      }
      (blocked ? shadowed : lit)++;
      if (blocked && z >= -10.0) ++shadowed_within_10m;
    }
  }
  const int total = lit + shadowed;
  std::printf("town-default: road 3-20 m ahead: %d lit, %d shadowed (%d within 10 m)\n", lit,
              shadowed, shadowed_within_10m);
  EXPECT_GT(lit, total / 10);
  EXPECT_GT(shadowed, total / 20);
  EXPECT_GT(shadowed_within_10m, 0);
}

// ---- Specs: malformed files
// ----------------------------------------------------------------------

struct BadCase {
  const char* name;
  const char* json;
  std::vector<const char*> expected;  // substrings of the message
};

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.name << ": " << c.json;
}

class SpecMalformed : public testing::TestWithParam<BadCase> {};

TEST_P(SpecMalformed, GivesInputErrorNamingFileAndKey) {
  const BadCase& c = GetParam();
  const std::string message =
      message_of([&] { parse_view_light_json_text(c.json, "bad-view.json"); });
  EXPECT_NE(message.find("bad-view.json"), std::string::npos) << message;
  for (const char* part : c.expected) {
    EXPECT_NE(message.find(part), std::string::npos) << "want \"" << part << "\" in: " << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Spec, SpecMalformed,
    testing::Values(
        BadCase{"UnknownTopKey", R"({"camra": {}})", {"camra", "camera", "light"}},
        BadCase{"UnknownCameraKey", R"({"camera": {"fovy": 60}})", {"fovy", "fov", "near"}},
        BadCase{"UnknownLightKey", R"({"light": {"elevation": 3}})", {"light.elevation", "gamma"}},
        BadCase{"StringForNumber", R"({"camera": {"fov": "sixty"}})", {"camera.fov", "string"}},
        BadCase{"BoolForNumber", R"({"camera": {"far": true}})", {"camera.far", "boolean"}},
        BadCase{
            "StringInVector", R"({"camera": {"position": [1, "2", 3]}})", {"camera.position[1]"}},
        BadCase{"NaNLiteral", R"({"camera": {"fov": NaN}})", {"camera.fov", "invalid JSON"}},
        BadCase{"NaNInVector", R"({"light": {"point": [1, NaN, 2]}})", {"light.point"}},
        BadCase{"HugeNumber", R"({"camera": {"near": 1e309}})", {"camera.near", "finite"}},
        BadCase{"HugeInVector", R"({"camera": {"up": [0, 1e999, 0]}})", {"camera.up", "finite"}},
        BadCase{"ImageTooLarge",
                R"({"camera": {"image": [100000, 512]}})",
                {"camera.image[0]", "16384"}},
        BadCase{"ImageZero", R"({"camera": {"image": [512, 0]}})", {"camera.image[1]"}},
        BadCase{"ImageNotInteger", R"({"camera": {"image": [512.5, 512]}})", {"camera.image[0]"}},
        BadCase{"ImageOneNumber", R"({"camera": {"image": 512}})", {"camera.image"}},
        BadCase{"ZeroLightDirection",
                R"({"light": {"direction": [0, 0, 0]}})",
                {"light.direction", "zero"}},
        BadCase{"ZeroCameraDirection",
                R"({"camera": {"direction": [0, 0, 0]}})",
                {"camera.direction", "zero"}},
        BadCase{"ZeroUp", R"({"camera": {"up": [0, 0, 0]}})", {"camera.up", "zero"}},
        BadCase{"TargetAndDirection",
                R"({"camera": {"target": [0, 0, 0], "direction": [0, 0, -1]}})",
                {"camera.target", "camera.direction"}},
        BadCase{"NearAndFn", R"({"camera": {"near": 1, "fn": 1000}})", {"camera.near", "fn"}},
        BadCase{"NearBeyondFar", R"({"camera": {"near": 10, "far": 5}})", {"camera.near"}},
        BadCase{"FnBelowOne", R"({"camera": {"fn": 0.5}})", {"camera.fn"}},
        BadCase{"FovOutOfRange", R"({"camera": {"fov": 180}})", {"camera.fov"}},
        BadCase{"VectorOfTwo", R"({"camera": {"position": [1, 2]}})", {"camera.position"}},
        BadCase{"TwoLightModes",
                R"({"light": {"gamma": 30, "point": [0, 9, 0]}})",
                {"light", "light.point"}},
        BadCase{"AzimuthAlone", R"({"light": {"azimuth": 30}})", {"light.azimuth", "gamma"}},
        BadCase{"GammaOutOfRange", R"({"light": {"gamma": 200}})", {"light.gamma"}},
        BadCase{"DuplicateKey", R"({"camera": {"fov": 60, "fov": 70}})", {"camera.fov", "twice"}},
        BadCase{"CameraNotObject", R"({"camera": [1, 2, 3]})", {"camera", "object"}},
        BadCase{"TopNotObject", R"([1, 2, 3])", {"object"}},
        BadCase{"Truncated", R"({"camera": {"fov": 60)", {"invalid JSON", "camera"}},
        BadCase{"DescriptionNotString", R"({"description": 3})", {"description"}}),
    [](const testing::TestParamInfo<BadCase>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(SpecFile, MissingAndMalformedFilesNameTheFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path missing = dir / "logpsm-no-such-view.json";
  std::filesystem::remove(missing);
  EXPECT_NE(message_of([&] { parse_view_light_json(missing); }).find(missing.string()),
            std::string::npos);
  const std::filesystem::path bad = dir / "logpsm-spec-test-bad.json";
  std::ofstream(bad) << R"({"camera": {"fov": "wide"}})";
  const std::string message = message_of([&] { parse_view_light_json(bad); });
  EXPECT_NE(message.find(bad.string()), std::string::npos) << message;
  EXPECT_NE(message.find("camera.fov"), std::string::npos) << message;
  std::filesystem::remove(bad);
}

TEST(SpecParse, ReadsEveryField) {
  const ViewLightSpec s = parse_view_light_json_text(
      R"({"camera": {"position": [1, 2, 3], "target": [4, 5, 6], "up": [0, 0, 1], "fov": 45,
                     "far": 90, "fn": 300, "image": [640, 480]},
          "light": {"gamma": 33, "azimuth": -20}})",
      "t");
  EXPECT_EQ(s.camera_position, Vec3(1, 2, 3));
  EXPECT_EQ(s.camera_target, Vec3(4, 5, 6));
  EXPECT_FALSE(s.camera_direction);
  EXPECT_EQ(s.camera_up, Vec3(0, 0, 1));
  EXPECT_EQ(s.fov_deg, 45.0);
  EXPECT_EQ(s.far, 90.0);
  EXPECT_EQ(s.fn, 300.0);
  EXPECT_FALSE(s.near);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
  EXPECT_EQ(s.light_gamma_deg, 33.0);
  EXPECT_EQ(s.light_azimuth_deg, -20.0);
  const ViewLightSpec empty = parse_view_light_json_text("{}", "t");
  EXPECT_FALSE(empty.camera_position || empty.fov_deg || empty.light_gamma_deg);
}

// ---- Specs: resolve and merge -----------------------------------------------------------------

TEST(SpecResolve, FnKeepsFarAndSetsNear) {
  ViewLightSpec s;
  s.fn = 250;
  const View fallback = tilted_view();  // far 800
  View v = resolve_view(s, fallback);
  EXPECT_EQ(v.far, 800.0);
  EXPECT_DOUBLE_EQ(v.near, 800.0 / 250.0);
  s.far = 1000;
  v = resolve_view(s, fallback);
  EXPECT_EQ(v.far, 1000.0);
  EXPECT_DOUBLE_EQ(v.near, 4.0);
}

TEST(SpecResolve, CameraFieldsOverrideTheFallback) {
  ViewLightSpec s;
  s.camera_position = Vec3(1, 2, 3);
  s.camera_target = Vec3(1, 2, -7);
  s.camera_up = Vec3(0, 1, 1);  // made orthogonal to forward
  s.fov_deg = 90;
  s.near = 0.5;
  s.far = 50;
  s.width = 320;
  s.height = 200;
  const View v = resolve_view(s, tilted_view());
  expect_near(v.eye, Vec3(1, 2, 3), 0);
  expect_near(v.forward, Vec3(0, 0, -1), 1e-15);
  expect_near(v.up, Vec3(0, 1, 0), 1e-15);
  EXPECT_DOUBLE_EQ(v.fov_y, std::numbers::pi / 2);
  EXPECT_EQ(v.near, 0.5);
  EXPECT_EQ(v.far, 50.0);
  EXPECT_EQ(v.width, 320);
  EXPECT_EQ(v.height, 200);
  // Nothing in the spec: the fallback itself.
  expect_same_view(resolve_view(ViewLightSpec{}, tilted_view()), tilted_view());
}

TEST(SpecResolve, RejectsWhatOnlyTheCombinationMakesBad) {
  ViewLightSpec s;
  s.origin = "v.json";
  s.camera_target = tilted_view().eye;
  std::string m = message_of([&] { resolve_view(s, tilted_view()); });
  EXPECT_NE(m.find("camera.target"), std::string::npos) << m;
  EXPECT_NE(m.find("v.json"), std::string::npos) << m;

  ViewLightSpec down;
  down.camera_direction = Vec3(0, -1, 0);  // the fallback's up (0, 1, 0) is parallel to it
  m = message_of([&] { resolve_view(down, View{}); });
  EXPECT_NE(m.find("camera.up"), std::string::npos) << m;
  down.camera_up = Vec3(0, 0, -1);
  EXPECT_NO_THROW(resolve_view(down, View{}));

  ViewLightSpec far_below_near;
  far_below_near.far = 0.05;  // fallback near is 0.1
  m = message_of([&] { resolve_view(far_below_near, View{}); });
  EXPECT_NE(m.find("far"), std::string::npos) << m;
}

TEST(SpecMerge, OverridesWinAndReplaceExclusiveGroups) {
  ViewLightSpec file;
  file.origin = "f.json";
  file.camera_target = Vec3(0, 0, 0);
  file.camera_position = Vec3(0, 1, 5);
  file.near = 0.2;
  file.far = 100;
  file.light_direction = Vec3(0, -1, 0);
  ViewLightSpec flags;
  flags.origin = "flags";
  flags.camera_direction = Vec3(1, 0, 0);
  flags.fn = 500;
  flags.light_gamma_deg = 45;
  const ViewLightSpec m = merge(file, flags);
  EXPECT_EQ(m.origin, "f.json + flags");
  EXPECT_EQ(m.camera_position, Vec3(0, 1, 5));  // kept
  EXPECT_FALSE(m.camera_target);                // replaced by the direction
  EXPECT_EQ(m.camera_direction, Vec3(1, 0, 0));
  EXPECT_FALSE(m.near);  // replaced by fn
  EXPECT_EQ(m.fn, 500.0);
  EXPECT_EQ(m.far, 100.0);
  EXPECT_FALSE(m.light_direction);
  EXPECT_EQ(m.light_gamma_deg, 45.0);
  EXPECT_NO_THROW(validate(m));

  // A gamma override keeps the file's azimuth; a point override drops both angles.
  ViewLightSpec angles;
  angles.light_gamma_deg = 60;
  angles.light_azimuth_deg = 30;
  ViewLightSpec gamma_only;
  gamma_only.light_gamma_deg = 10;
  const ViewLightSpec g = merge(angles, gamma_only);
  EXPECT_EQ(g.light_gamma_deg, 10.0);
  EXPECT_EQ(g.light_azimuth_deg, 30.0);
  ViewLightSpec point;
  point.light_point = Vec3(1, 2, 3);
  const ViewLightSpec p = merge(angles, point);
  EXPECT_FALSE(p.light_gamma_deg || p.light_azimuth_deg);
  EXPECT_EQ(p.light_point, Vec3(1, 2, 3));
  EXPECT_EQ(merge(ViewLightSpec{}, ViewLightSpec{}).origin, "");
}

// ---- Specs: the gamma/azimuth convention
// ---------------------------------------------------------

Vec3 up_perp(const View& v) {
  return glm::normalize(v.up - glm::dot(v.up, v.forward) * v.forward);
}

Light light_at(const View& view, double gamma_deg, std::optional<double> azimuth_deg) {
  ViewLightSpec s;
  s.light_gamma_deg = gamma_deg;
  s.light_azimuth_deg = azimuth_deg;
  return resolve_light(s, view, Light{});
}

TEST(SpecAngles, CardinalDirections) {
  View v = tilted_view();
  v.up = glm::normalize(v.up + 0.3 * v.forward);  // not orthogonal: the convention orthogonalises
  const Vec3 f = v.forward, u = up_perp(v), r = glm::cross(f, u);
  // gamma = 90, azimuth = 0: overhead relative to the view; to_light = up_perp.
  expect_near(-light_at(v, 90, 0.0).direction, u, 1e-12, "overhead");
  expect_near(-light_at(v, 90, std::nullopt).direction, u, 1e-12, "azimuth defaults to 0");
  // gamma = 0: the light shines straight at the eye (travels along -forward).
  expect_near(light_at(v, 0, 0.0).direction, -f, 1e-12, "dueling");
  // gamma = 180: from behind the eye (travels along forward).
  expect_near(light_at(v, 180, 0.0).direction, f, 1e-12, "behind");
  // azimuth = 90: to the right of the view.
  expect_near(-light_at(v, 90, 90.0).direction, r, 1e-12, "right");
  expect_near(r, v.right(), 1e-12, "right = forward x up");
  EXPECT_EQ(light_at(v, 90, 0.0).kind, LightKind::directional);
}

TEST(SpecAngles, AngleToForwardIsGammaAndAzimuthIsAroundForward) {
  const View v = tilted_view();
  const Vec3 f = v.forward, u = up_perp(v), r = glm::cross(f, u);
  std::mt19937_64 rng(2024);  // raw words only: the sequence is fixed by the standard
  for (int i = 0; i < 50; ++i) {
    const double gamma = double(rng() % 18001) / 100.0;          // [0, 180] degrees
    const double azimuth = double(rng() % 72001) / 100.0 - 360;  // [-360, 360] degrees
    const Vec3 to_light = -light_at(v, gamma, azimuth).direction;
    EXPECT_NEAR(glm::length(to_light), 1.0, 1e-12);
    const double angle = std::atan2(glm::length(glm::cross(f, to_light)), glm::dot(f, to_light));
    EXPECT_NEAR(angle / kDeg, gamma, 1e-9) << "gamma " << gamma << " azimuth " << azimuth;
    if (gamma > 1 && gamma < 179) {
      // The azimuth is measured from up_perp towards right, around forward.
      const double az = std::atan2(glm::dot(to_light, r), glm::dot(to_light, u)) / kDeg;
      EXPECT_NEAR(std::remainder(az - azimuth, 360.0), 0.0, 1e-7) << gamma << " " << azimuth;
    }
  }
}

TEST(SpecAngles, DirectionAndPointLights) {
  const View v = tilted_view();
  ViewLightSpec s;
  s.light_direction = Vec3(0, -2, 0);
  Light l = resolve_light(s, v, Light{});
  EXPECT_EQ(l.kind, LightKind::directional);
  expect_near(l.direction, Vec3(0, -1, 0), 1e-15);
  s = ViewLightSpec{};
  s.light_point = Vec3(3, 20, -4);
  l = resolve_light(s, v, Light{});
  EXPECT_EQ(l.kind, LightKind::point);
  expect_near(l.position, Vec3(3, 20, -4), 0);
  Light fallback;
  fallback.direction = glm::normalize(Vec3(1, -1, 0));
  expect_near(resolve_light(ViewLightSpec{}, v, fallback).direction, fallback.direction, 0);
}

TEST(SpecParseVec3, ParsesAndRejects) {
  EXPECT_EQ(parse_vec3("1,2.5,-3", "--eye"), Vec3(1, 2.5, -3));
  EXPECT_EQ(parse_vec3(" 1 , 2 , 3e2 ", "--eye"), Vec3(1, 2, 300));
  for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1,,3", "1,2,nan", "1,2,1e999", ""}) {
    const std::string m = message_of([&] { parse_vec3(bad, "--eye"); });
    EXPECT_NE(m.find("--eye"), std::string::npos) << bad << ": " << m;
  }
}

}  // namespace
}  // namespace logpsm
