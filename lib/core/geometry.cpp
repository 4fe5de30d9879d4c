#include "logpsm/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace logpsm {

std::array<Vec3, 8> Bounds3::corners() const {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] = Vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  }
  return c;
}

Plane Plane::through(const Vec3& point, const Vec3& normal) {
  const Vec3 n = glm::normalize(normal);
  return Plane{n, -glm::dot(n, point)};
}

namespace {

// Tolerance for "on the plane", relative to the size of the polyhedron: vertices are
// intersections of three planes and carry rounding error of that order.
double tolerance_for(const std::vector<Vec3>& pts) {
  double scale = 1.0;
  for (const Vec3& p : pts) scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return 1e-9 * scale;
}

bool intersect_three(const Plane& a, const Plane& b, const Plane& c, Vec3& out) {
  const Vec3 bc = glm::cross(b.n, c.n);
  const double det = glm::dot(a.n, bc);
  if (std::abs(det) < 1e-12) return false;
  out = (-a.d * bc - b.d * glm::cross(c.n, a.n) - c.d * glm::cross(a.n, b.n)) / det;
  return std::isfinite(out.x) && std::isfinite(out.y) && std::isfinite(out.z);
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::box(const Bounds3& b) {
  ConvexPolyhedron p;
  if (b.empty()) return p;
  p.planes_ = {Plane{{-1, 0, 0}, b.lo.x}, Plane{{1, 0, 0}, -b.hi.x}, Plane{{0, -1, 0}, b.lo.y},
               Plane{{0, 1, 0}, -b.hi.y}, Plane{{0, 0, -1}, b.lo.z}, Plane{{0, 0, 1}, -b.hi.z}};
  const auto c = b.corners();
  p.vertices_.assign(c.begin(), c.end());
  return p;
}

ConvexPolyhedron ConvexPolyhedron::frustum(const std::array<Vec3, 8>& c) {
  // Faces as vertex quads; the outward normal is found by pointing away from the centroid, so
  // the winding of the input does not matter.
  static constexpr int kFaces[6][3] = {{0, 1, 2}, {4, 5, 6}, {0, 1, 5},
                                       {1, 2, 6}, {2, 3, 7}, {3, 0, 4}};
  Vec3 centre(0.0);
  for (const Vec3& v : c) centre += v / 8.0;
  ConvexPolyhedron p;
  for (const auto& f : kFaces) {
    Vec3 n = glm::cross(c[f[1]] - c[f[0]], c[f[2]] - c[f[0]]);
    if (glm::dot(n, c[f[0]] - centre) < 0) n = -n;
    p.planes_.push_back(Plane::through(c[f[0]], n));
  }
  p.vertices_.assign(c.begin(), c.end());
  return p;
}

void ConvexPolyhedron::rebuild_vertices(double tol) {
  std::vector<Vec3> candidates;
  const size_t n = planes_.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        Vec3 v;
        if (intersect_three(planes_[i], planes_[j], planes_[k], v)) candidates.push_back(v);
      }
  // The tolerance comes from the polyhedron being clipped (the caller), never from the
  // candidates: two nearly parallel planes meet far away, and such a point must not inflate it.
  std::vector<Vec3> kept;
  for (const Vec3& v : candidates) {
    bool inside = true;
    for (const Plane& pl : planes_) {
      if (pl.signed_distance(v) > tol) {
        inside = false;
        break;
      }
    }
    if (!inside) continue;
    bool duplicate = false;
    for (const Vec3& k : kept) {
      if (glm::length(k - v) <= 10 * tol) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) kept.push_back(v);
  }
  vertices_ = std::move(kept);
  if (vertices_.size() < 4) vertices_.clear();
}

ConvexPolyhedron ConvexPolyhedron::clipped(const Plane& plane) const {
  if (empty()) return *this;
  const double tol = tolerance_for(vertices_);
  bool any_outside = false, any_inside = false;
  for (const Vec3& v : vertices_) {
    const double d = plane.signed_distance(v);
    any_outside |= d > tol;
    any_inside |= d < -tol;
  }
  if (!any_outside) return *this;
  ConvexPolyhedron out;
  if (!any_inside) return out;  // entirely outside (or flat on the plane)
  out.planes_ = planes_;
  out.planes_.push_back(plane);
  out.rebuild_vertices(tol);
  if (out.empty()) out.planes_.clear();
  return out;
}

ConvexPolyhedron ConvexPolyhedron::intersected(const ConvexPolyhedron& other) const {
  ConvexPolyhedron result = *this;
  for (const Plane& pl : other.planes_) {
    result = result.clipped(pl);
    if (result.empty()) break;
  }
  return result;
}

std::vector<std::array<int, 2>> ConvexPolyhedron::edges() const {
  const double tol = 10 * tolerance_for(vertices_);
  std::vector<std::vector<int>> on_plane(vertices_.size());
  for (size_t v = 0; v < vertices_.size(); ++v)
    for (size_t p = 0; p < planes_.size(); ++p)
      if (std::abs(planes_[p].signed_distance(vertices_[v])) <= tol) on_plane[v].push_back(int(p));
  std::vector<std::array<int, 2>> result;
  for (size_t a = 0; a < vertices_.size(); ++a)
    for (size_t b = a + 1; b < vertices_.size(); ++b) {
      int shared = 0;
      for (int pa : on_plane[a])
        if (std::find(on_plane[b].begin(), on_plane[b].end(), pa) != on_plane[b].end()) ++shared;
      if (shared < 2) continue;
      // Two vertices on two common planes lie on the same line; they form an edge only if no
      // third vertex of that line lies between them.
      bool interior_vertex = false;
      for (size_t c = 0; c < vertices_.size() && !interior_vertex; ++c) {
        if (c == a || c == b) continue;
        const Vec3 ab = vertices_[b] - vertices_[a], ac = vertices_[c] - vertices_[a];
        const double t = glm::dot(ac, ab) / glm::dot(ab, ab);
        interior_vertex = t > 0 && t < 1 && glm::length(ac - t * ab) <= tol;
      }
      if (!interior_vertex) result.push_back({int(a), int(b)});
    }
  return result;
}

Bounds3 ConvexPolyhedron::bounds() const {
  Bounds3 b;
  for (const Vec3& v : vertices_) b.extend(v);
  return b;
}

double ConvexPolyhedron::volume() const {
  if (empty()) return 0.0;
  Vec3 inner(0.0);
  for (const Vec3& v : vertices_) inner += v / double(vertices_.size());
  const double tol = 10 * tolerance_for(vertices_);
  double total = 0.0;
  for (const Plane& pl : planes_) {
    std::vector<Vec3> face;
    for (const Vec3& v : vertices_)
      if (std::abs(pl.signed_distance(v)) <= tol) face.push_back(v);
    if (face.size() < 3) continue;
    Vec3 fc(0.0);
    for (const Vec3& v : face) fc += v / double(face.size());
    // Order the face's vertices by angle around its centroid, then sum the fan's area.
    const Vec3 u = glm::normalize(face[0] - fc);
    const Vec3 w = glm::cross(pl.n, u);
    std::sort(face.begin(), face.end(), [&](const Vec3& a, const Vec3& b) {
      return std::atan2(glm::dot(a - fc, w), glm::dot(a - fc, u)) <
             std::atan2(glm::dot(b - fc, w), glm::dot(b - fc, u));
    });
    double area = 0.0;
    for (size_t i = 0; i < face.size(); ++i)
      area += 0.5 * glm::dot(glm::cross(face[i] - fc, face[(i + 1) % face.size()] - fc), pl.n);
    total += std::abs(area) * std::abs(pl.signed_distance(inner)) / 3.0;
  }
  return total;
}

}  // namespace logpsm
