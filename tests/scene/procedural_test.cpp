// Procedural scenes: determinism, size, well-formed closed shapes, and that the default views see
// what the scenes were built for. The frustum checks are written out with the view's basis here,
// independently of View::view_matrix and View::projection_matrix.
#include "logpsm/scene/procedural.h"
#include "logpsm/core/error.h"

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

// min_area: the town's thinnest faces are 0.1 m x 0.1 m (lamp arms): 0.005 m^2 per triangle.
void expect_non_degenerate(const Scene& s, double min_area = 1e-3) {
  ASSERT_FALSE(s.triangles.empty());
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3 tri = s.triangles[t];
    for (int k = 0; k < 3; ++k) ASSERT_LT(tri[k], s.positions.size());
    const Vec3 a = vertex(s, tri[0]), b = vertex(s, tri[1]), c = vertex(s, tri[2]);
    ASSERT_GT(0.5 * glm::length(glm::cross(b - a, c - a)), min_area) << "triangle " << t;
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

// ---- street ------------------------------------------------------------------------------------

// The axis-aligned bounds of each closed shape (for the street's boxes, the box itself).
std::vector<Bounds3> closed_shape_bounds(const Scene& s) {
  std::vector<Bounds3> out;
  for (const std::vector<size_t>& part : components(s)) {
    if (!closed_and_consistent(s, part)) continue;
    Bounds3 b;
    for (size_t t : part) {
      for (int k = 0; k < 3; ++k) b.extend(vertex(s, s.triangles[t][k]));
    }
    out.push_back(b);
  }
  return out;
}

TEST(ProceduralStreet, SameSeedGivesIdenticalTriangles) {
  EXPECT_TRUE(same_geometry(make_street(7), make_street(7)));
  EXPECT_TRUE(same_geometry(make_street(1), make_procedural("street", 1)));
}

TEST(ProceduralStreet, DifferentSeedGivesDifferentStreet) {
  // Lots, heights and pole heights are drawn from the seed: two seeds that gave the same street
  // would mean the seed is not used.
  EXPECT_FALSE(same_geometry(make_street(1), make_street(2)));
  EXPECT_NE(make_street(1).positions, make_street(3).positions);
}

TEST(ProceduralStreet, TriangleCountInTargetRange) {
  // The brief's target: 5k-20k triangles (about 220 buildings, 120 street lights, 300 wires, 100
  // arcade columns, 12 triangles each). Outside the range a change of the generator has
  // changed the scene's character (e.g. lots far shorter or poles far denser).
  for (uint64_t seed : {0u, 1u, 2u, 12345u}) {
    const Scene street = make_street(seed);
    std::printf("street seed %llu: %zu triangles, %zu vertices\n", (unsigned long long)seed,
                street.triangle_count(), street.positions.size());
    EXPECT_GE(street.triangle_count(), 5000u);
    EXPECT_LE(street.triangle_count(), 20000u);
  }
}

TEST(ProceduralStreet, TrianglesAreNonDegenerateAndShapesClosed) {
  for (uint64_t seed : {1u, 2u}) {
    const Scene street = make_street(seed);
    // The thinnest faces are the wires' 0.05 m x 0.05 m ends: 0.00125 m^2 per triangle, so a
    // triangle below 1e-3 m^2 is a collapsed box (a lot or bay of zero length, say).
    expect_non_degenerate(street, 1e-3);
    expect_well_formed(street);
  }
}

TEST(ProceduralStreet, EveryNormalIsAxisAligned) {
  // Every face is a box face or a ground quad, so every normal is +-x, +-y or +-z; a wall off
  // the axes would not be edge-on to a light in the view's vertical plane.
  const Scene street = make_street(1);
  for (size_t t = 0; t < street.triangle_count(); ++t) {
    const glm::uvec3 tri = street.triangles[t];
    const Vec3 a = vertex(street, tri[0]), b = vertex(street, tri[1]), c = vertex(street, tri[2]);
    const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(n[k]) - 1.0) <= 1e-12) axis = k;
    }
    ASSERT_GE(axis, 0) << "triangle " << t << " normal " << n.x << " " << n.y << " " << n.z;
    for (int k = 0; k < 3; ++k) {
      if (k != axis) {
        ASSERT_LE(std::abs(n[k]), 1e-12) << "triangle " << t;
      }
    }
  }
}

TEST(ProceduralStreet, DefaultEyeStandsOnTheRoadOutsideEveryShape) {
  const View view = default_view("street");
  for (uint64_t seed : {0u, 1u, 2u}) {
    const Scene street = make_street(seed);
    // On the 14 m road (|x| < 7 m), above the ground.
    EXPECT_LT(std::abs(view.eye.x), 7.0);
    EXPECT_GT(view.eye.y, 0.15);
    const std::vector<Bounds3> shapes = closed_shape_bounds(street);
    EXPECT_GT(shapes.size(), 300u);
    for (const Bounds3& b : shapes) {
      // Inside a box (with the near plane's margin) the eye would see its inside faces only.
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        inside = inside && view.eye[k] > b.lo[k] - view.near && view.eye[k] < b.hi[k] + view.near;
      }
      EXPECT_FALSE(inside) << "seed " << seed << ": eye inside the box from " << b.lo.x << " "
                           << b.lo.y << " " << b.lo.z << " to " << b.hi.x << " " << b.hi.y << " "
                           << b.hi.z;
    }
  }
}

TEST(ProceduralStreet, DefaultViewSeesDownTheStreetBeyond1000m) {
  const View view = default_view("street");
  for (uint64_t seed : {0u, 1u, 2u}) {
    const Scene street = make_street(seed);
    // The line of sight straight ahead (x = eye.x, y = eye.y along -z) passes no shape before the
    // building that closes the street: nothing stands on the road, no wire or arm hangs as low
    // as the eye. That first shape must be more than 1000 m away and inside the far plane.
    double first = INFINITY;
    for (const Bounds3& b : closed_shape_bounds(street)) {
      if (b.lo.x <= view.eye.x && b.hi.x >= view.eye.x && b.lo.y <= view.eye.y &&
          b.hi.y >= view.eye.y && b.lo.z < view.eye.z) {
        first = std::min(first, view.eye.z - b.hi.z);
      }
    }
    EXPECT_GT(first, 1000.0) << "seed " << seed;
    EXPECT_LT(first, view.far) << "seed " << seed;
    // And the view sees geometry there: vertices in the frustum deeper than 1000 m.
    int deep = 0;
    for (const glm::vec3& p : street.positions) {
      if (depth_of(view, Vec3(p)) > 1000.0 && inside_frustum(view, Vec3(p))) ++deep;
    }
    EXPECT_GT(deep, 100) << "seed " << seed;
  }
}

TEST(ProceduralStreet, DefaultViewSeesThinCastersNearTheEye) {
  // The street light 8 m ahead (its arm over the road) and the first arcade columns from 24 m
  // on: vertices above the kerb in view within 30 m.
  const Scene street = make_street(1);
  const View view = default_view("street");
  int near_casters = 0;
  for (const glm::vec3& p : street.positions) {
    const double depth = depth_of(view, Vec3(p));
    if (p.y > 0.2f && depth <= 30.0 && inside_frustum(view, Vec3(p))) ++near_casters;
  }
  EXPECT_GE(near_casters, 8) << "no pole or column near the eye";
}

TEST(ProceduralStreet, BoundsAsDocumented) {
  for (uint64_t seed : {0u, 1u, 2u}) {
    const Scene street = make_street(seed);
    EXPECT_EQ(street.name, "street");
    EXPECT_EQ(street.bounds.lo.y, 0.0);  // the ground
    // The ground's 80 m width, 40 m behind the start (z = 20 m) to beyond the closing building
    // (z = -1995 m).
    EXPECT_EQ(street.bounds.lo.x, -40.0);
    EXPECT_EQ(street.bounds.hi.x, 40.0);
    EXPECT_EQ(street.bounds.hi.z, 60.0);
    EXPECT_LE(street.bounds.lo.z, -1995.0);
    EXPECT_GE(street.bounds.lo.z, -2040.0);
    // Buildings of up to 40 m plus roof boxes of up to 3 m; of about 220 buildings some are
    // above 30 m (each with probability 0.16).
    EXPECT_GT(street.bounds.hi.y, 30.0);
    EXPECT_LE(street.bounds.hi.y, 43.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(street.bounds.lo[k], default_view("street").eye[k]);
      EXPECT_GT(street.bounds.hi[k], default_view("street").eye[k]);
    }
  }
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
  EXPECT_TRUE(is_procedural_name("street"));
  EXPECT_EQ(procedural_names(), (std::vector<std::string>{"town", "plane-poles", "street"}));
  EXPECT_EQ(make_procedural("plane-poles", 5).name, "plane-poles");
  EXPECT_EQ(make_procedural("street", 5).name, "street");
  try {
    make_procedural("city", 0);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("\"city\""), std::string::npos) << message;
    EXPECT_NE(message.find("\"town\""), std::string::npos) << message;
    EXPECT_NE(message.find("\"plane-poles\""), std::string::npos) << message;
    EXPECT_NE(message.find("\"street\""), std::string::npos) << message;
  }
  EXPECT_THROW(default_view("city"), InputError);
}

TEST(ProceduralDefaultViews, AreValidAndAsDocumented) {
  for (const std::string& name : procedural_names()) {
    const View view = default_view(name);
    EXPECT_NO_THROW(view.validate()) << name;
    // f/n of the paper's Fig. 12; the street's 2 km canyon seen from 0.05 m: 40000.
    const double fn = name == "street" ? 40000.0 : 1000.0;
    EXPECT_NEAR(view.far / view.near, fn, 1e-9 * fn) << name;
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
  // The street's view is exactly level and along -z: the building fronts (x = const) are exactly
  // parallel to its vertical plane, which a light at azimuth 0 then keeps them edge-on to.
  const View street = default_view("street");
  EXPECT_EQ(street.eye, Vec3(4.5, 1.7, 0.0));
  EXPECT_EQ(street.forward, Vec3(0, 0, -1));
  EXPECT_EQ(street.up, Vec3(0, 1, 0));
  EXPECT_EQ(street.near, 0.05);
  EXPECT_EQ(street.far, 2000.0);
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
