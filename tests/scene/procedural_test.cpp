// Procedural scenes: determinism, size, well-formed closed shapes, and that the default views see
// what the scenes were built for. The frustum checks are written out with the view's basis here,
// independently of View::view_matrix and View::projection_matrix.
#include "scene/procedural.h"
#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <numeric>
#include <utility>

namespace logpsm {
namespace {

struct Frame {
  Vec3 f, r, u;
};
Frame frame(const View& view) {
  const Vec3 f = glm::normalize(view.forward);
  const Vec3 r = glm::normalize(glm::cross(f, view.up));
  return {f, r, glm::cross(r, f)};
}
double depth_of(const View& view, const Vec3& p) {
  return glm::dot(p - view.eye, frame(view).f);
}
bool inside_frustum(const View& view, const Vec3& p) {
  const Frame b = frame(view);
  const Vec3 d = p - view.eye;
  const double depth = glm::dot(d, b.f), t = std::tan(0.5 * view.fov_y);
  return depth >= view.near && depth <= view.far && std::abs(glm::dot(d, b.u)) <= depth * t &&
         std::abs(glm::dot(d, b.r)) <= depth * t * view.aspect();
}

Vec3 vertex(const Scene& s, uint32_t i) {
  return Vec3(s.positions[i]);
}

double signed_volume(const Scene& s, const std::vector<size_t>& tris) {
  // Divergence theorem: sum of det(v0, v1, v2) / 6 over a closed, consistently wound surface is
  // its volume, positive when the winding is counter-clockwise seen from outside.
  double v = 0;
  for (size_t t : tris) {
    const glm::uvec3 tri = s.triangles[t];
    v += glm::dot(vertex(s, tri[0]), glm::cross(vertex(s, tri[1]), vertex(s, tri[2]))) / 6.0;
  }
  return v;
}

// Groups triangles into vertex-connected components (union-find over indices).
std::vector<std::vector<size_t>> components(const Scene& s) {
  std::vector<uint32_t> parent(s.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const glm::uvec3& t : s.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<uint32_t, std::vector<size_t>> groups;
  for (size_t i = 0; i < s.triangles.size(); ++i) groups[find(s.triangles[i][0])].push_back(i);
  std::vector<std::vector<size_t>> out;
  for (auto& [root, tris] : groups) out.push_back(std::move(tris));
  return out;
}

// Closed and consistently wound: every directed edge is matched by its reverse exactly once.
bool closed_and_consistent(const Scene& s, const std::vector<size_t>& tris) {
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t : tris) {
    for (int e = 0; e < 3; ++e) ++edges[{s.triangles[t][e], s.triangles[t][(e + 1) % 3]}];
  }
  for (const auto& [edge, count] : edges) {
    if (count != 1) return false;
    auto reverse = edges.find({edge.second, edge.first});
    if (reverse == edges.end() || reverse->second != 1) return false;
  }
  return true;
}

// Every shape but the ground is closed with outward winding; the rest are upward ground quads.
void expect_well_formed(const Scene& s) {
  size_t closed = 0, ground = 0;
  for (const std::vector<size_t>& part : components(s)) {
    if (closed_and_consistent(s, part)) {
      ++closed;
      EXPECT_GT(signed_volume(s, part), 0.0) << "inward-wound shape at triangle " << part[0];
      continue;
    }
    ++ground;
    for (size_t t : part) {
      const glm::uvec3 tri = s.triangles[t];
      const Vec3 n =
          glm::cross(vertex(s, tri[1]) - vertex(s, tri[0]), vertex(s, tri[2]) - vertex(s, tri[0]));
      ASSERT_EQ(s.positions[tri[0]].y, 0.0f) << "open shape off the ground, triangle " << t;
      ASSERT_GT(n.y, 0.0) << "ground triangle " << t << " faces down";
    }
  }
  EXPECT_GT(closed, 0u);
  EXPECT_GT(ground, 0u);
}

void expect_non_degenerate(const Scene& s) {
  ASSERT_FALSE(s.triangles.empty());
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3 tri = s.triangles[t];
    for (int k = 0; k < 3; ++k) ASSERT_LT(tri[k], s.positions.size());
    const Vec3 a = vertex(s, tri[0]), b = vertex(s, tri[1]), c = vertex(s, tri[2]);
    // The thinnest faces are 0.1 m x 0.1 m (lamp arms): area 0.005 m^2.
    ASSERT_GT(0.5 * glm::length(glm::cross(b - a, c - a)), 1e-3) << "triangle " << t;
  }
}

bool same_geometry(const Scene& a, const Scene& b) {
  return a.positions == b.positions && a.triangles == b.triangles;
}

TEST(ProceduralTown, SameSeedGivesIdenticalTriangles) {
  EXPECT_TRUE(same_geometry(make_town(7), make_town(7)));
  EXPECT_TRUE(same_geometry(make_town(0), make_procedural("town", 0)));
}

TEST(ProceduralTown, DifferentSeedGivesDifferentTown) {
  EXPECT_FALSE(same_geometry(make_town(1), make_town(2)));
}

TEST(ProceduralTown, TriangleCountInTargetRange) {
  // The brief's target for the default scene: 50k-200k triangles.
  for (uint64_t seed : {0u, 1u, 12345u}) {
    const Scene town = make_town(seed);
    std::printf("town seed %llu: %zu triangles, %zu vertices\n", (unsigned long long)seed,
                town.triangle_count(), town.positions.size());
    EXPECT_GE(town.triangle_count(), 50000u);
    EXPECT_LE(town.triangle_count(), 200000u);
  }
}

TEST(ProceduralTown, TrianglesAreNonDegenerateAndShapesClosed) {
  const Scene town = make_town(0);
  expect_non_degenerate(town);
  expect_well_formed(town);
}

TEST(ProceduralTown, BoundsContainTheDefaultEyeAboveTheGround) {
  const Scene town = make_town(0);
  const View view = default_view("town");
  EXPECT_EQ(town.name, "town");
  EXPECT_EQ(town.bounds.lo.y, 0.0);  // the ground
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(town.bounds.lo[k], view.eye[k]);
    EXPECT_GT(town.bounds.hi[k], view.eye[k]);
  }
  // Buildings of up to 40 m plus rooftop boxes.
  EXPECT_GT(town.bounds.hi.y, 30.0);
  EXPECT_LT(town.bounds.hi.y, 45.0);
}

TEST(ProceduralTown, ExtendsBeyondTheDefaultFarPlane) {
  const Scene town = make_town(0);
  const View view = default_view("town");
  // The far face's corners (depth = far) stand over the town's ground.
  const Frame b = frame(view);
  const double t = std::tan(0.5 * view.fov_y);
  for (double sx : {-1.0, 1.0}) {
    const Vec3 corner = view.eye + view.far * (b.f + sx * t * view.aspect() * b.r - t * b.u);
    EXPECT_GT(corner.x, town.bounds.lo.x);
    EXPECT_LT(corner.x, town.bounds.hi.x);
    EXPECT_GT(corner.z, town.bounds.lo.z);
  }
}

TEST(ProceduralTown, DefaultViewSeesCastersNearTheNearPlane) {
  const Scene town = make_town(0);
  const View view = default_view("town");
  // Some vertex of a caster (above the kerb height) in view between 2 * near and 10 m deep.
  int near_casters = 0;
  for (const glm::vec3& p : town.positions) {
    const double depth = depth_of(view, Vec3(p));
    if (p.y > 0.2f && depth >= 2 * view.near && depth <= 10.0 && inside_frustum(view, Vec3(p))) {
      ++near_casters;
    }
  }
  EXPECT_GE(near_casters, 4) << "no pole or tree near the eye";
}

TEST(ProceduralTown, DefaultViewSeesGroundBeyondEightTenthsOfFar) {
  const Scene town = make_town(0);
  const View view = default_view("town");
  // Sample each ground triangle (all y = 0) at vertices, edge midpoints and centroid.
  int far_ground = 0;
  for (const glm::uvec3& tri : town.triangles) {
    const Vec3 a = vertex(town, tri[0]), b = vertex(town, tri[1]), c = vertex(town, tri[2]);
    if (a.y != 0 || b.y != 0 || c.y != 0) continue;
    for (const Vec3& p :
         {a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (a + c), (a + b + c) / 3.0}) {
      if (depth_of(view, p) >= 0.8 * view.far && inside_frustum(view, p)) ++far_ground;
    }
  }
  EXPECT_GT(far_ground, 0);
}

TEST(ProceduralPlanePoles, SameSeedSameSceneDifferentSeedDifferent) {
  EXPECT_TRUE(same_geometry(make_plane_poles(3), make_plane_poles(3)));
  EXPECT_FALSE(same_geometry(make_plane_poles(3), make_plane_poles(4)));
}

TEST(ProceduralPlanePoles, ShapeAndSize) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scene s = make_plane_poles(seed);
    expect_non_degenerate(s);
    expect_well_formed(s);
    // 8 ground triangles plus 12 per pole, 5-9 poles.
    ASSERT_EQ((s.triangle_count() - 8) % 12, 0u);
    const size_t poles = (s.triangle_count() - 8) / 12;
    EXPECT_GE(poles, 5u);
    EXPECT_LE(poles, 9u);
    EXPECT_EQ(s.bounds.lo.x, -50.0);
    EXPECT_EQ(s.bounds.hi.z, 50.0);
    EXPECT_GE(s.bounds.hi.y, 3.0);
    EXPECT_LE(s.bounds.hi.y, 6.0);
  }
}

TEST(ProceduralPlanePoles, AllPolesInsideTheDefaultFrustum) {
  const View view = default_view("plane-poles");
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scene s = make_plane_poles(seed);
    // Pole vertices are the ones that are not corners of the ground quads.
    for (size_t t = 8; t < s.triangle_count(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = vertex(s, s.triangles[t][k]);
        EXPECT_TRUE(inside_frustum(view, p))
            << "seed " << seed << " vertex " << p.x << " " << p.y << " " << p.z;
      }
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(s.bounds.lo[k], view.eye[k]);
      EXPECT_GT(s.bounds.hi[k], view.eye[k]);
    }
  }
}

TEST(ProceduralRegistry, NamesAndUnknownName) {
  EXPECT_TRUE(is_procedural_name("town"));
  EXPECT_TRUE(is_procedural_name("plane-poles"));
  EXPECT_FALSE(is_procedural_name("Town"));
  EXPECT_EQ(procedural_names(), (std::vector<std::string>{"town", "plane-poles"}));
  EXPECT_EQ(make_procedural("plane-poles", 5).name, "plane-poles");
  try {
    make_procedural("city", 0);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("\"city\""), std::string::npos) << message;
    EXPECT_NE(message.find("\"town\""), std::string::npos) << message;
    EXPECT_NE(message.find("\"plane-poles\""), std::string::npos) << message;
  }
  EXPECT_THROW(default_view("city"), InputError);
}

TEST(ProceduralDefaultViews, AreValidAndAsDocumented) {
  for (const std::string& name : procedural_names()) {
    const View view = default_view(name);
    EXPECT_NO_THROW(view.validate()) << name;
    EXPECT_NEAR(view.far / view.near, 1000.0, 1e-9) << name;       // f/n of the paper's Fig. 12
    EXPECT_NEAR(view.fov_y, std::numbers::pi / 3, 1e-15) << name;  // theta = 30 degrees
    EXPECT_NEAR(glm::dot(view.forward, view.up), 0.0, 1e-15) << name;
    EXPECT_EQ(view.width, 512);
    EXPECT_EQ(view.height, 512);
  }
  const View town = default_view("town");
  EXPECT_EQ(town.eye, Vec3(3.2, 1.7, 0.0));
  EXPECT_NEAR(glm::length(town.forward - glm::normalize(Vec3(0, -0.1, -1))), 0.0, 1e-15);
  EXPECT_EQ(town.near, 0.5);
  EXPECT_EQ(town.far, 500.0);
}

TEST(ProceduralBuilders, BoxAndOctahedronAreClosedOutwardAndExact) {
  Scene s;
  append_box(s, Vec3(1, 2, 3), Vec3(2, 4, 7));
  ASSERT_EQ(s.triangle_count(), 12u);
  std::vector<size_t> all(12);
  std::iota(all.begin(), all.end(), size_t(0));
  EXPECT_TRUE(closed_and_consistent(s, all));
  EXPECT_NEAR(signed_volume(s, all), 1.0 * 2.0 * 4.0, 1e-9);

  Scene o;
  // yaw (0.6, 0.8): a rotated but exact unit vector.
  append_octahedron(o, Vec3(5, 6, 7), 2.0, 3.0, 1.5, 0.6, 0.8);
  ASSERT_EQ(o.triangle_count(), 8u);
  std::vector<size_t> eight(8);
  std::iota(eight.begin(), eight.end(), size_t(0));
  EXPECT_TRUE(closed_and_consistent(o, eight));
  // The octahedron's volume: (4/3) rx ry rz.
  EXPECT_NEAR(signed_volume(o, eight), 4.0 / 3.0 * 2.0 * 3.0 * 1.5, 1e-5);
  for (const glm::uvec3& t : o.triangles) {
    const Vec3 a = vertex(o, t[0]), b = vertex(o, t[1]), c = vertex(o, t[2]);
    EXPECT_GT(glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0 - Vec3(5, 6, 7)), 0.0);
  }
}

TEST(ProceduralFitView, WholeModelInViewFromTheDocumentedEye) {
  Bounds3 b;
  b.extend(Vec3(-3, 1, -20));
  b.extend(Vec3(17, 9, 4));
  const View view = fit_view_to_bounds(b);
  EXPECT_NO_THROW(view.validate());
  EXPECT_DOUBLE_EQ(view.eye.x, 7.0);        // c.x
  EXPECT_DOUBLE_EQ(view.eye.y, 1.0 + 2.0);  // lo.y + e.y / 4
  EXPECT_GT(view.eye.z, b.hi.z);            // outside on the +z side
  EXPECT_NEAR(glm::length(b.centre() - view.eye), 0.5 * glm::length(b.extent()) / 0.5, 1e-9);
  EXPECT_NEAR(view.near, view.far / 1000.0, 1e-15);
  double max_depth = 0;
  for (int v = 0; v < 8; ++v) {
    const Vec3 corner(v & 1 ? b.hi.x : b.lo.x, v & 2 ? b.hi.y : b.lo.y, v & 4 ? b.hi.z : b.lo.z);
    EXPECT_TRUE(inside_frustum(view, corner)) << "corner " << v;
    max_depth = std::max(max_depth, depth_of(view, corner));
  }
  EXPECT_NEAR(view.far, 1.01 * max_depth, 1e-9);
}

TEST(ProceduralFitView, RejectsEmptyAndPointBounds) {
  EXPECT_THROW(fit_view_to_bounds(Bounds3{}), InputError);
  Bounds3 point;
  point.extend(Vec3(1, 2, 3));
  EXPECT_THROW(fit_view_to_bounds(point), InputError);
  Bounds3 flat;  // a ground plane alone has no height: still a valid view
  flat.extend(Vec3(-10, 0, -10));
  flat.extend(Vec3(10, 0, 10));
  EXPECT_NO_THROW(fit_view_to_bounds(flat).validate());
}

}  // namespace
}  // namespace logpsm
