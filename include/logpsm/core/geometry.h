#pragma once
// Small geometric value types in double precision: bounds, planes, convex polyhedra.
// World space is right-handed, y up (glTF); see docs/design.md sec. 8.
#include <glm/glm.hpp>

#include <array>
#include <limits>
#include <vector>

namespace logpsm {

using Vec3 = glm::dvec3;
using Vec4 = glm::dvec4;
using Mat4 = glm::dmat4;

struct Bounds3 {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void extend(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Vec3 centre() const { return 0.5 * (lo + hi); }
  Vec3 extent() const { return hi - lo; }
  double diagonal() const { return empty() ? 0.0 : glm::length(hi - lo); }
  std::array<Vec3, 8> corners() const;
};

// The plane n.x + d = 0 with unit normal n; signed_distance > 0 on the side n points to.
struct Plane {
  Vec3 n{0, 1, 0};
  double d = 0;

  static Plane through(const Vec3& point, const Vec3& normal);
  double signed_distance(const Vec3& p) const { return glm::dot(n, p) + d; }
};

// A convex polyhedron kept as its vertex set and the half-spaces that bound it
// (inside: signed_distance <= 0). Clipping by a plane keeps both in step, which is all the plan
// builders need (fit a map to the vertices, evaluate error at the vertices).
class ConvexPolyhedron {
 public:
  ConvexPolyhedron() = default;
  static ConvexPolyhedron box(const Bounds3& b);
  // The frustum with the given eight corners (near face 0..3, far face 4..7, same winding).
  static ConvexPolyhedron frustum(const std::array<Vec3, 8>& corners);

  // Keeps the part with signed_distance <= 0.
  ConvexPolyhedron clipped(const Plane& plane) const;
  ConvexPolyhedron intersected(const ConvexPolyhedron& other) const;

  bool empty() const { return vertices_.size() < 4; }
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Plane>& planes() const { return planes_; }
  // Edges as index pairs into vertices(): pairs of vertices that share at least two planes.
  std::vector<std::array<int, 2>> edges() const;
  Bounds3 bounds() const;
  double volume() const;

 private:
  std::vector<Vec3> vertices_;
  std::vector<Plane> planes_;
  void rebuild_vertices(double tolerance);
};

}  // namespace logpsm
