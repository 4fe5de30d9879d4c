#include "logpsm/core/error.h"
#include "logpsm/truth/ray_caster.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

namespace logpsm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void add_triangle(Scene& scene, Vec3 a, Vec3 b, Vec3 c) {
  const auto base = uint32_t(scene.positions.size());
  scene.positions.push_back(glm::vec3(a));
  scene.positions.push_back(glm::vec3(b));
  scene.positions.push_back(glm::vec3(c));
  scene.triangles.push_back({base, base + 1, base + 2});
}

// A flat grid of cells x cells quads spanning [-half, half]^2 in the plane through `centre`
// spanned by u and v (orthonormal); vertices shared so that edges are shared.
void add_grid(Scene& scene, Vec3 centre, Vec3 u, Vec3 v, double half, int cells) {
  const auto base = uint32_t(scene.positions.size());
  for (int j = 0; j <= cells; ++j) {
    for (int i = 0; i <= cells; ++i) {
      const double s = -half + 2 * half * i / cells, t = -half + 2 * half * j / cells;
      scene.positions.push_back(glm::vec3(centre + s * u + t * v));
    }
  }
  const auto at = [&](int i, int j) { return base + uint32_t(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      scene.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      scene.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
}

struct Box {
  Vec3 lo, hi;
};

void add_box(Scene& scene, const Box& box) {
  const auto base = uint32_t(scene.positions.size());
  for (int k = 0; k < 8; ++k) {
    scene.positions.push_back(glm::vec3((k & 1) ? box.hi.x : box.lo.x,
                                        (k & 2) ? box.hi.y : box.lo.y,
                                        (k & 4) ? box.hi.z : box.lo.z));
  }
  // Two triangles per face, windings deliberately mixed: the caster must not care.
  const std::array<std::array<uint32_t, 4>, 6> faces{
      {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}}};
  for (const auto& f : faces) {
    scene.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    scene.triangles.push_back({base + f[0], base + f[3], base + f[2]});
  }
}

// Slab test in double: entry distance of the ray into the box and the outward normal there.
std::optional<std::pair<double, Vec3>> ray_box(const Vec3& o, const Vec3& d, const Box& box) {
  double t0 = -kInf, t1 = kInf;
  Vec3 normal(0);
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0) {
      if (o[axis] < box.lo[axis] || o[axis] > box.hi[axis]) return std::nullopt;
      continue;
    }
    double a = (box.lo[axis] - o[axis]) / d[axis], b = (box.hi[axis] - o[axis]) / d[axis];
    Vec3 n(0);
    n[axis] = d[axis] > 0 ? -1 : 1;
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      normal = n;
    }
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t1 < 0) return std::nullopt;
  return std::make_pair(t0, normal);
}

View test_view(Vec3 eye, Vec3 target, int size) {
  View view;
  view.eye = eye;
  view.forward = glm::normalize(target - eye);
  const Vec3 right = glm::normalize(glm::cross(view.forward, Vec3(0, 1, 0)));
  view.up = glm::cross(right, view.forward);
  view.fov_y = 1.0471975511965976;
  view.near = 0.1;
  view.far = 1000;
  view.width = size;
  view.height = size;
  return view;
}

// --- Primary rays ---------------------------------------------------------------------------

TEST(PrimaryRays, DirectionHasUnitForwardComponentAndPixelConvention) {
  View view;  // eye at origin looking down -z, up +y
  view.width = 200;
  view.height = 100;
  const Vec3 centre = primary_ray_direction(view, 100, 50);
  EXPECT_NEAR(glm::length(centre - Vec3(0, 0, -1)), 0, 1e-15);
  const Vec3 top_left = primary_ray_direction(view, 0.5, 0.5);
  EXPECT_LT(top_left.x, 0);  // column 0 is on the left
  EXPECT_GT(top_left.y, 0);  // row 0 is at the top
  EXPECT_DOUBLE_EQ(glm::dot(top_left, view.forward), 1.0);
  // The image edge is at the field of view: tan(fov_y / 2) vertically, aspect times that across.
  const Vec3 top_edge = primary_ray_direction(view, 100, 0);
  EXPECT_NEAR(top_edge.y, std::tan(0.5 * view.fov_y), 1e-15);
  const Vec3 right_edge = primary_ray_direction(view, 200, 50);
  EXPECT_NEAR(right_edge.x, 2 * std::tan(0.5 * view.fov_y), 1e-15);
}

TEST(PrimaryRays, SingleTriangleHitsAnalyticPositionsNormalsAndDepths) {
  const Vec3 a(-1, -1, -5), b(1, -1, -5), c(0, 1, -5);
  for (const bool flipped : {false, true}) {
    Scene scene;
    if (flipped) {
      add_triangle(scene, a, c, b);
    } else {
      add_triangle(scene, a, b, c);
    }
    const RayCaster caster(scene, 1);
    View view;
    view.width = 64;
    view.height = 48;
    const EyeHits hits = caster.trace_primary(view);
    ASSERT_EQ(hits.hit.size(), 64u * 48u);
    int inside = 0;
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) {
        const Vec3 d = primary_ray_direction(view, x + 0.5, y + 0.5);
        const Vec3 p = 5.0 * d;  // the plane z = -5 at depth 5
        // Barycentric coordinates in the plane: skip pixels within 1e-6 of an edge.
        const double w_ab = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        const double w_bc = (c.x - b.x) * (p.y - b.y) - (c.y - b.y) * (p.x - b.x);
        const double w_ca = (a.x - c.x) * (p.y - c.y) - (a.y - c.y) * (p.x - c.x);
        const double margin = std::min({w_ab, w_bc, w_ca});
        if (std::abs(margin) < 1e-6) continue;
        const size_t i = hits.index(x, y);
        ASSERT_EQ(hits.hit[i], margin > 0 ? 1 : 0) << x << "," << y;
        if (margin < 0) {
          EXPECT_EQ(hits.primitive[i], kNoPrimitive);
          EXPECT_EQ(hits.depth[i], kInf);
          continue;
        }
        ++inside;
        EXPECT_EQ(hits.primitive[i], 0u);
        EXPECT_NEAR(glm::length(hits.position[i] - p), 0, 1e-12);
        EXPECT_EQ(hits.normal[i], Vec3(0, 0, 1));  // towards the eye, whatever the winding
        EXPECT_NEAR(hits.depth[i], 5.0, 1e-12);
        EXPECT_NEAR(hits.distance[i], 5.0 * glm::length(d), 1e-12);
      }
    }
    EXPECT_GT(inside, 100);
  }
}

TEST(PrimaryRays, RowZeroIsTheTopOfTheImage) {
  Scene scene;  // a triangle covering only the upper-left part of the view
  add_triangle(scene, Vec3(-3, 0.2, -5), Vec3(-0.2, 0.2, -5), Vec3(-0.2, 3, -5));
  const RayCaster caster(scene);
  View view;
  view.width = view.height = 32;
  const EyeHits hits = caster.trace_primary(view);
  int count = 0;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      if (!hits.hit[hits.index(x, y)]) continue;
      ++count;
      EXPECT_LT(x, 16);
      EXPECT_LT(y, 16);
    }
  }
  EXPECT_GT(count, 20);
}

TEST(PrimaryRays, NearAndFarArePlanesNotDistances) {
  Scene scene;  // a large quad at depth exactly 2
  add_triangle(scene, Vec3(-10, -10, -2), Vec3(10, -10, -2), Vec3(10, 10, -2));
  add_triangle(scene, Vec3(-10, -10, -2), Vec3(10, 10, -2), Vec3(-10, 10, -2));
  const RayCaster caster(scene);
  View view;
  view.width = view.height = 16;
  view.fov_y = 1.5;  // wide, so corner rays are long: distance 2 |d| > 2.2 there
  const auto hit_count = [&](double near, double far) {
    View v = view;
    v.near = near;
    v.far = far;
    const EyeHits hits = caster.trace_primary(v);
    int n = 0;
    for (uint8_t h : hits.hit) n += h;
    return n;
  };
  EXPECT_EQ(hit_count(1.9, 2.1), 256);
  // Were near a distance along the ray, the corner pixels (distance about 3) would still hit.
  EXPECT_EQ(hit_count(2.01, 100), 0);
  // Were far a distance along the ray, no pixel would hit (every distance is >= 2).
  EXPECT_EQ(hit_count(0.1, 1.99), 0);
}

TEST(PrimaryRays, MalformedViewsAreRejected) {
  Scene scene;
  add_triangle(scene, Vec3(0, 0, -1), Vec3(1, 0, -1), Vec3(0, 1, -1));
  const RayCaster caster(scene);
  const auto rejects = [&](auto modify) {
    View view;
    modify(view);
    EXPECT_THROW(caster.trace_primary(view), InputError);
  };
  rejects([](View& v) { v.near = 0; });
  rejects([](View& v) { v.far = v.near; });
  rejects([](View& v) { v.fov_y = 3.2; });
  rejects([](View& v) { v.width = 0; });
  rejects([](View& v) { v.up = v.forward; });
  rejects([](View& v) { v.eye.x = std::numeric_limits<double>::quiet_NaN(); });
}

TEST(RayCasterSetup, BadScenesAreRejectedWithTheProblem) {
  Scene scene;
  scene.name = "broken";
  add_triangle(scene, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  scene.triangles.push_back({0, 1, 7});
  try {
    RayCaster caster(scene);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("triangle 1"), std::string::npos) << e.what();
  }
  scene.triangles.pop_back();
  scene.positions[1].x = std::numeric_limits<float>::infinity();
  EXPECT_THROW(RayCaster{scene}, InputError);
}

TEST(RayCasterSetup, EmptySceneMissesEverywhereAndCasterIsMovable) {
  RayCaster empty{Scene{}};
  View view;
  view.width = view.height = 8;
  const EyeHits hits = empty.trace_primary(view);
  for (uint8_t h : hits.hit) EXPECT_EQ(h, 0);
  for (uint8_t v : empty.lit_by(hits, Light{})) EXPECT_EQ(v, kNoHit);

  Scene scene;
  add_triangle(scene, Vec3(-1, -1, -3), Vec3(1, -1, -3), Vec3(0, 1, -3));
  RayCaster first(scene);
  RayCaster moved(std::move(first));
  EXPECT_EQ(moved.trace_primary(view).hit[moved.trace_primary(view).index(4, 4)], 1);
  empty = std::move(moved);
  EXPECT_EQ(empty.trace_primary(view).hit[27], 1);
}

// --- Shadows --------------------------------------------------------------------------------

// A ground quad (two triangles) at y = 0 and a box floating above it.
constexpr double kGroundHalf = 10;
const Box kBox{Vec3(-1, 1, -1), Vec3(1, 2, 1)};

Scene ground_and_box() {
  Scene scene;
  add_grid(scene, Vec3(0), Vec3(1, 0, 0), Vec3(0, 0, 1), kGroundHalf, 1);
  add_box(scene, kBox);
  return scene;
}

// What a pixel should see, computed in double without Embree: surface id (-1 none, 0 ground,
// 1 + axis * 2 + side for box faces) and whether it is lit.
struct Expected {
  int surface = -1;
  bool lit = false;
  friend bool operator==(const Expected&, const Expected&) = default;
};

Expected expected_at(const View& view, double x, double y, const Light& light) {
  const Vec3 d = primary_ray_direction(view, x, y);
  const auto box_hit = ray_box(view.eye, d, kBox);
  const double t_ground = -view.eye.y / d.y;
  const Vec3 g = view.eye + t_ground * d;
  const bool ground_hit =
      t_ground > 0 && std::abs(g.x) <= kGroundHalf && std::abs(g.z) <= kGroundHalf;
  if (box_hit && (!ground_hit || box_hit->first < t_ground)) {
    const Vec3 p = view.eye + box_hit->first * d;
    const Vec3 n = box_hit->second;
    const int axis = n.x != 0 ? 0 : (n.y != 0 ? 1 : 2);
    // The box is convex and nothing is above it: a face is lit iff it faces the light.
    return {1 + 2 * axis + (n[axis] > 0 ? 1 : 0), glm::dot(n, light.to_light(p)) > 0};
  }
  if (!ground_hit) return {};
  const Vec3 to_light = light.to_light(g);
  const auto blocker = ray_box(g, to_light, kBox);
  bool shadowed = blocker.has_value();
  if (shadowed && light.kind == LightKind::point) {
    shadowed = blocker->first < glm::length(light.position - g);
  }
  return {0, !shadowed};
}

// Compares lit_by with the analytic answer on every pixel whose whole 1-pixel neighbourhood has
// the same analytic answer (the shadow boundary and silhouettes are more than a pixel away).
void expect_analytic_shadow(const View& view, const Light& light, int min_shadowed) {
  const RayCaster caster(ground_and_box());
  const EyeHits hits = caster.trace_primary(view);
  const std::vector<uint8_t> lit = caster.lit_by(hits, light);
  int compared = 0, shadowed = 0, skipped = 0;
  for (int y = 0; y < view.height; ++y) {
    for (int x = 0; x < view.width; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const Expected centre = expected_at(view, cx, cy, light);
      bool uniform = true;
      for (int k = 0; k < 24 && uniform; ++k) {
        const double radius = k < 16 ? 1.0 : 0.5;
        const double angle = 2 * std::numbers::pi * k / (k < 16 ? 16 : 8);
        uniform = expected_at(view, cx + radius * std::cos(angle), cy + radius * std::sin(angle),
                              light) == centre;
      }
      if (!uniform) {
        ++skipped;
        continue;
      }
      const size_t i = hits.index(x, y);
      const uint8_t want = centre.surface < 0 ? kNoHit : (centre.lit ? kLit : kShadowed);
      ASSERT_EQ(lit[i], want) << "pixel " << x << "," << y << " surface " << centre.surface;
      ++compared;
      shadowed += want == kShadowed && centre.surface == 0;
    }
  }
  EXPECT_GT(compared, view.width * view.height * 3 / 4) << "skipped " << skipped;
  EXPECT_GE(shadowed, min_shadowed);
}

TEST(Shadows, BoxShadowOnGroundMatchesAnalyticDirectional) {
  const View view = test_view(Vec3(0, 9, 12), Vec3(0, 0, 0), 160);
  Light light;
  light.direction = glm::normalize(Vec3(0.4, -1, 0.25));
  expect_analytic_shadow(view, light, 150);
}

TEST(Shadows, BoxShadowOnGroundMatchesAnalyticPointLightInsideScene) {
  const View view = test_view(Vec3(3, 10, 11), Vec3(0, 0, 0), 160);
  Light light;
  light.kind = LightKind::point;
  light.position = Vec3(0.5, 3.5, 0.3);  // just above the box: a wide umbra on the ground
  expect_analytic_shadow(view, light, 500);
}

TEST(Shadows, BackFacingPointsAreShadowedWithoutOccluders) {
  Scene scene;
  add_triangle(scene, Vec3(-1, -1, -5), Vec3(1, -1, -5), Vec3(0, 1, -5));
  const RayCaster caster(scene);
  View view;
  view.width = view.height = 32;
  const EyeHits hits = caster.trace_primary(view);
  for (const Vec3 direction : {Vec3(0, 0, 1), Vec3(0.3, 0.2, 1)}) {
    Light light;  // travelling towards the eye: it lights the triangle's far side
    light.direction = glm::normalize(direction);
    const std::vector<uint8_t> lit = caster.lit_by(hits, light);
    int hit_pixels = 0;
    for (size_t i = 0; i < lit.size(); ++i) {
      EXPECT_EQ(lit[i], hits.hit[i] ? kShadowed : kNoHit);
      hit_pixels += hits.hit[i];
    }
    EXPECT_GT(hit_pixels, 50);
    light.direction = -light.direction;  // now from the eye's side: all lit
    const std::vector<uint8_t> lit_front = caster.lit_by(hits, light);
    for (size_t i = 0; i < lit.size(); ++i) {
      EXPECT_EQ(lit_front[i], hits.hit[i] ? kLit : kNoHit);
    }
  }
  Light point;
  point.kind = LightKind::point;
  point.position = Vec3(0, 0, -8);  // behind the triangle
  const std::vector<uint8_t> lit_point = caster.lit_by(hits, point);
  for (size_t i = 0; i < hits.hit.size(); ++i) {
    EXPECT_EQ(lit_point[i], hits.hit[i] ? kShadowed : kNoHit);
  }
}

// A large, finely tessellated ground (shared edges everywhere) lit at 5 degrees elevation must
// be lit everywhere: any shadowed pixel is self-shadowing speckle.
void expect_no_speckle(const Vec3& centre, const Vec3& normal) {
  const Vec3 u = glm::normalize(glm::cross(normal, Vec3(0, 0, 1)));
  const Vec3 v = glm::cross(u, normal);
  Scene scene;
  add_grid(scene, centre, u, v, 200, 40);
  const RayCaster caster(scene, 2);
  const View view = test_view(centre + 12.0 * normal + 30.0 * v + 5.0 * u, centre, 192);
  const EyeHits hits = caster.trace_primary(view);
  const double elevation = 5 * std::numbers::pi / 180;
  for (double azimuth : {0.0, 0.7, 2.0, 3.1, 4.4}) {
    const Vec3 along = std::cos(azimuth) * u + std::sin(azimuth) * v;
    Light light;
    light.direction = -(std::cos(elevation) * along + std::sin(elevation) * normal);
    const std::vector<uint8_t> lit = caster.lit_by(hits, light);
    int hit_pixels = 0, shadowed = 0;
    for (size_t i = 0; i < lit.size(); ++i) {
      if (!hits.hit[i]) continue;
      ++hit_pixels;
      shadowed += lit[i] != kLit;
    }
    EXPECT_GT(hit_pixels, 192 * 192 / 2);
    EXPECT_EQ(shadowed, 0) << "azimuth " << azimuth << " centre " << centre.x;
  }
  // And at 5 degrees below the horizon every point is shadowed (back-facing), none unlit by error.
  Light below;
  below.direction = glm::normalize(Vec3(0.99 * u + 0.087 * normal));
  const std::vector<uint8_t> lit_below = caster.lit_by(hits, below);
  for (size_t i = 0; i < hits.hit.size(); ++i) {
    if (hits.hit[i]) {
      EXPECT_EQ(lit_below[i], kShadowed);
    }
  }
}

TEST(Shadows, NoSelfShadowSpeckleAtGrazingLight) {
  expect_no_speckle(Vec3(0), Vec3(0, 1, 0));
  expect_no_speckle(Vec3(0), glm::normalize(Vec3(0.2, 1, 0.1)));
}

TEST(Shadows, NoSelfShadowSpeckleFarFromTheOrigin) {
  expect_no_speckle(Vec3(1e4, 1e4, 1e4), Vec3(0, 1, 0));
  expect_no_speckle(Vec3(1e4, -1e4, 1e4), glm::normalize(Vec3(0.2, 1, 0.1)));
}

TEST(Shadows, ShadowRayOffsetFormula) {
  const RayCaster caster(ground_and_box());
  const double diagonal = std::sqrt(20.0 * 20 + 2 * 2 + 20 * 20);
  EXPECT_NEAR(caster.scene_diagonal(), diagonal, 1e-12);
  EXPECT_DOUBLE_EQ(caster.shadow_ray_offset(Vec3(0)), std::ldexp(diagonal, -18));
  EXPECT_DOUBLE_EQ(caster.shadow_ray_offset(Vec3(3, -1e4, 2)), std::ldexp(1e4 + diagonal, -18));
}

TEST(Shadows, ResultsDoNotDependOnThreadCount) {
  const Scene scene = ground_and_box();
  const RayCaster one(scene, 1);
  const RayCaster two(scene, 2);
  EXPECT_EQ(one.threads(), 1);
  EXPECT_EQ(two.threads(), 2);
  const View view = test_view(Vec3(2, 7, 9), Vec3(0, 0.5, 0), 123);  // not a multiple of 4
  const EyeHits a = one.trace_primary(view);
  const EyeHits b = two.trace_primary(view);
  ASSERT_EQ(a.hit, b.hit);
  ASSERT_EQ(a.primitive, b.primitive);
  ASSERT_EQ(a.depth, b.depth);
  ASSERT_EQ(a.distance, b.distance);
  ASSERT_EQ(0, std::memcmp(a.position.data(), b.position.data(), a.position.size() * sizeof(Vec3)));
  ASSERT_EQ(0, std::memcmp(a.normal.data(), b.normal.data(), a.normal.size() * sizeof(Vec3)));
  Light light;
  light.direction = glm::normalize(Vec3(-0.5, -1, 0.3));
  EXPECT_EQ(one.lit_by(a, light), two.lit_by(b, light));
  light.kind = LightKind::point;
  light.position = Vec3(1, 4, -1);
  EXPECT_EQ(one.lit_by(a, light), two.lit_by(b, light));
}

TEST(Occluded, GeneralRays) {
  const RayCaster caster(ground_and_box());
  const std::vector<Vec3> origins{Vec3(0, 5, 0), Vec3(5, 5, 5), Vec3(0, 5, 0), Vec3(0, 0.5, 0),
                                  Vec3(0, 0.5, 0)};
  const std::vector<Vec3> directions{Vec3(0, -1, 0), Vec3(0, -1, 0), Vec3(0, -2, 0), Vec3(0, 1, 0),
                                     Vec3(0, 1, 0)};
  // Through the box; to the ground; stopping short of the box top (y = 2 at t = 1.5 with a
  // direction of length 2); up into the box bottom; up but stopping short of it.
  const std::vector<double> tfar{kInf, kInf, 1.4, kInf, 0.4};
  EXPECT_EQ(caster.occluded(origins, directions, tfar), (std::vector<uint8_t>{1, 1, 0, 1, 0}));
  // More than one packet, with a partial last one.
  std::vector<Vec3> many_origins(37, Vec3(0, 5, 0)), many_directions(37, Vec3(0, 1, 0));
  std::vector<double> many_tfar(37, kInf);
  many_directions[20] = Vec3(0, -1, 0);
  many_directions[36] = Vec3(0.1, -1, 0);
  std::vector<uint8_t> expected(37, 0);
  expected[20] = expected[36] = 1;
  EXPECT_EQ(caster.occluded(many_origins, many_directions, many_tfar), expected);

  EXPECT_THROW(caster.occluded(origins, directions, std::vector<double>(2, 1.0)), InputError);
  std::vector<Vec3> zero = directions;
  zero[1] = Vec3(0);
  EXPECT_THROW(caster.occluded(origins, zero, tfar), InputError);
  std::vector<double> nan_tfar = tfar;
  nan_tfar[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(caster.occluded(origins, directions, nan_tfar), InputError);
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// A vertex far away (1e7) must not push shadow rays off small surfaces near the origin: with the
// hit triangle known, the offset scales with that triangle and |p|, not the scene's diagonal.
TEST(Shadows, FarVertexDoesNotInflateTheOffsetOfSmallTriangles) {
  Scene scene;
  scene.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {1e7, 0, 0}, {1e7, 1, 0}, {1e7, 0, 1}};
  scene.triangles = {{0, 1, 2}, {3, 4, 5}};
  scene.compute_bounds();
  const RayCaster caster(scene, 1);
  const Vec3 p(0.2, 0, 0.2);
  EXPECT_GT(caster.shadow_ray_offset(p), 10.0);     // 2^-18 (0.2 + 1e7): about 38 m
  EXPECT_LT(caster.shadow_ray_offset(p, 0), 1e-5);  // 2^-18 (0.2 + sqrt 2)
  EXPECT_NEAR(caster.shadow_ray_offset(p, 0), std::ldexp(0.2 + std::sqrt(2.0), -18), 1e-12);
}

}  // namespace
}  // namespace logpsm
