#include "logpsm/render/metrics.h"

#include <algorithm>
#include <cmath>

namespace logpsm {

ImageProjection::ImageProjection(const View& view)
    : clip_from_world(view.projection_matrix() * view.view_matrix()),
      width(view.width),
      height(view.height) {}

ImageJacobian image_jacobian(const ImageProjection& image, const Vec3& world) {
  const Mat4& m = image.clip_from_world;
  const Vec4 c = m * Vec4(world, 1.0);
  auto row = [&](int r) { return Vec3(m[0][r], m[1][r], m[2][r]); };
  // ndc = clip.xy / clip.w; i = (ndc_x + 1) / 2 * width, j = (1 - ndc_y) / 2 * height.
  const Vec3 dndc_x = (row(0) - (c.x / c.w) * row(3)) / c.w;
  const Vec3 dndc_y = (row(1) - (c.y / c.w) * row(3)) / c.w;
  return {0.5 * image.width * dndc_x, -0.5 * image.height * dndc_y};
}

ImageJacobian image_jacobian(const View& view, const Vec3& world) {
  return image_jacobian(ImageProjection(view), world);
}

namespace {

struct Mat2 {
  double a, b, c, d;  // [a b; c d]
  double det() const { return a * d - b * c; }
};

// The linear map from coordinates (u, v) on a surface plane with basis t1, t2 to two map
// coordinates whose world gradients are g1, g2: [g1.t1 g1.t2; g2.t1 g2.t2], with its inverse.
// Singular (ok = false) when the plane is edge-on to the map (relative determinant below 1e-12).
struct PlaneMap {
  Mat2 m{0, 0, 0, 0}, inv{0, 0, 0, 0};
  bool ok = false;

  PlaneMap(const Vec3& g1, const Vec3& g2, const Vec3& t1, const Vec3& t2) {
    m = {glm::dot(g1, t1), glm::dot(g1, t2), glm::dot(g2, t1), glm::dot(g2, t2)};
    const double det = m.det();
    const double scale = std::abs(m.a) + std::abs(m.b) + std::abs(m.c) + std::abs(m.d);
    ok = std::isfinite(det) && std::abs(det) > 1e-12 * scale * scale && std::abs(det) > 1e-300;
    if (ok) inv = {m.d / det, -m.b / det, -m.c / det, m.a / det};
  }
  // The plane step (du, dv) that moves the two map coordinates by (d1, d2).
  glm::dvec2 solve(double d1, double d2) const {
    return {inv.a * d1 + inv.b * d2, inv.c * d1 + inv.d * d2};
  }
  // A scalar with plane gradient (z1, z2), differentiated by the two map coordinates instead.
  glm::dvec2 pull_back(double z1, double z2) const {
    return {z1 * inv.a + z2 * inv.c, z1 * inv.b + z2 * inv.d};
  }
};

// Columns ds, dt of M_a = d(i,j)/d(s,t) diag(1/r_s, 1/r_t) on the plane spanned by t1, t2.
struct TexelSteps {
  glm::dvec2 ds, dt;
  bool ok = false;
};

// A = PlaneMap(mj.ds, mj.dt, t1, t2) = d(s,t)/d(plane coords).
TexelSteps texel_steps(const PlaneMap& A, const ImageJacobian& ij, const Vec3& t1, const Vec3& t2,
                       int res_s, int res_t) {
  // B = d(i,j)/d(plane coords); d(i,j)/d(s,t) = B A^-1.
  TexelSteps out;
  if (!A.ok) return out;
  const Mat2 B{glm::dot(ij.di, t1), glm::dot(ij.di, t2), glm::dot(ij.dj, t1), glm::dot(ij.dj, t2)};
  const Mat2& inv = A.inv;
  const Mat2 M{B.a * inv.a + B.b * inv.c, B.a * inv.b + B.b * inv.d, B.c * inv.a + B.d * inv.c,
               B.c * inv.b + B.d * inv.d};
  out.ds = glm::dvec2(M.a, M.c) / double(res_s);
  out.dt = glm::dvec2(M.b, M.d) / double(res_t);
  out.ok = std::isfinite(out.ds.x) && std::isfinite(out.ds.y) && std::isfinite(out.dt.x) &&
           std::isfinite(out.dt.y);
  return out;
}

void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  t1 = glm::normalize(glm::cross(n, a));
  t2 = glm::cross(n, t1);
}

double capped(double v) {
  return std::isfinite(v) ? std::min(std::abs(v), kMaxTexelMetric) : kMaxTexelMetric;
}

}  // namespace

namespace {

ReceiverPlane receiver_plane(const MapPoint& m, const MapJacobian& j, const Vec3& t1,
                             const Vec3& t2) {
  ReceiverPlane rp;
  rp.s0 = m.s;
  rp.p0 = m.p;
  rp.z0 = m.z;
  const PlaneMap A(j.ds, j.dp, t1, t2);
  if (!A.ok) return rp;
  const glm::dvec2 g = A.pull_back(glm::dot(j.dz, t1), glm::dot(j.dz, t2));
  rp.dz_ds = g.x;
  rp.dz_dp = g.y;
  rp.valid = std::isfinite(rp.dz_ds) && std::isfinite(rp.dz_dp);
  return rp;
}

}  // namespace

ReceiverPlane receiver_plane(const Partition& part, const Vec3& world, const Vec3& normal) {
  Vec3 t1, t2;
  tangent_basis(normal, t1, t2);
  return receiver_plane(part.map(world), part.jacobian(world), t1, t2);
}

bool plane_step_for_map_step(const Partition& part, const Vec3& world, const Vec3& normal,
                             double delta_s, double delta_t, Vec3& step) {
  const MapJacobian j = part.jacobian(world);
  Vec3 t1, t2;
  tangent_basis(normal, t1, t2);
  const PlaneMap A(j.ds, j.dt, t1, t2);
  if (!A.ok) return false;
  const glm::dvec2 uv = A.solve(delta_s, delta_t);
  step = uv.x * t1 + uv.y * t2;
  return std::isfinite(step.x) && std::isfinite(step.y) && std::isfinite(step.z);
}

bool plane_point_at_map_position(const Partition& part, const Vec3& world, const Vec3& normal,
                                 double s, double p, Vec3& point) {
  // Rows of M_s (glm is column-major: row r is (M[0][r], M[1][r], M[2][r], M[3][r])).
  const Mat4& m = part.light_matrix;
  auto row = [&](int r) { return Vec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
  const Vec4 rs = row(0), rp = row(1), rw = row(3);
  // X = world + d with (rs - s rw).(X, 1) = 0, (rp - p rw).(X, 1) = 0 and normal.d = 0. Written
  // relative to `world` the right-hand sides are the map offsets times w there, so a small
  // step is not lost to cancellation against the rows' constant terms.
  const Vec4 h(world, 1.0);
  const Vec4 a = rs - s * rw, b = rp - p * rw;
  const glm::dmat3 A = glm::transpose(glm::dmat3(Vec3(a), Vec3(b), normal));
  const double det = glm::determinant(A);
  const double scale = glm::length(Vec3(a)) * glm::length(Vec3(b)) * glm::length(normal);
  if (!(std::abs(det) > 1e-12 * scale)) return false;
  const Vec3 d = glm::inverse(A) * Vec3(-glm::dot(a, h), -glm::dot(b, h), 0.0);
  point = world + d;
  return std::isfinite(point.x) && std::isfinite(point.y) && std::isfinite(point.z) &&
         glm::dot(rw, Vec4(point, 1.0)) > 0;
}

namespace {

// texel_metrics with the point's map and image Jacobians and the surface's tangent basis given.
TexelMetrics texel_metrics(const Partition& part, const View& view, const MapJacobian& mj,
                           const ImageJacobian& ij, const Vec3& world, const Vec3& normal,
                           const Vec3& t1, const Vec3& t2, const Vec3& to_light) {
  TexelMetrics out;
  const Vec3 to_eye = glm::normalize(view.eye - world);

  const PlaneMap A(mj.ds, mj.dt, t1, t2);  // the surface plane's map to (s, t)
  const TexelSteps steps = texel_steps(A, ij, t1, t2, part.res_s, part.res_t);
  if (steps.ok) {
    out.m_a = capped(steps.ds.x * steps.dt.y - steps.ds.y * steps.dt.x);
    out.m_d = capped(std::max(glm::length(steps.ds + steps.dt), glm::length(steps.ds - steps.dt)));
  } else {
    out.m_a = out.m_d = kMaxTexelMetric;
    out.degenerate = true;
  }

  // Perspective error: the same on a surface facing the half-vector (projection factor 1).
  const Vec3 h = to_eye + to_light;
  if (glm::length(h) > 1e-12) {
    Vec3 h1, h2;
    tangent_basis(glm::normalize(h), h1, h2);
    const TexelSteps ps =
        texel_steps(PlaneMap(mj.ds, mj.dt, h1, h2), ij, h1, h2, part.res_s, part.res_t);
    out.persp_s = ps.ok ? capped(glm::length(ps.ds)) : kMaxTexelMetric;
    out.persp_t = ps.ok ? capped(glm::length(ps.dt)) : kMaxTexelMetric;
    out.persp_d = ps.ok ? capped(std::max(glm::length(ps.ds + ps.dt), glm::length(ps.ds - ps.dt)))
                        : kMaxTexelMetric;
  } else {
    // The eye looking straight into the light.
    out.persp_s = out.persp_t = out.persp_d = kMaxTexelMetric;
  }

  const double cos_e = std::abs(glm::dot(normal, to_eye));
  const double cos_l = std::abs(glm::dot(normal, to_light));
  out.projection = cos_l > 0 ? capped(cos_e / cos_l) : kMaxTexelMetric;

  // Depth slope per texel on the surface plane: grad_(s,t) z = (dz on plane) A^-1.
  if (A.ok) {
    const glm::dvec2 g = A.pull_back(glm::dot(mj.dz, t1), glm::dot(mj.dz, t2));
    out.depth_slope = capped(std::abs(g.x) / part.res_s + std::abs(g.y) / part.res_t);
  } else {
    out.depth_slope = kMaxTexelMetric;
  }
  out.degenerate = out.degenerate || out.m_a >= kMaxTexelMetric;
  return out;
}

}  // namespace

TexelMetrics texel_metrics(const Partition& part, const View& view, const Vec3& world,
                           const Vec3& normal, const Vec3& to_light) {
  Vec3 t1, t2;
  tangent_basis(normal, t1, t2);
  return texel_metrics(part, view, part.jacobian(world), image_jacobian(view, world), world, normal,
                       t1, t2, to_light);
}

LookupGeometry lookup_geometry(const Partition& part, const View& view,
                               const ImageProjection& image, const Vec3& world, const Vec3& normal,
                               const Vec3& to_light) {
  LookupGeometry g;
  MapJacobian j;
  part.map_with_jacobian(world, g.map, j);
  Vec3 t1, t2;
  tangent_basis(normal, t1, t2);
  g.metrics =
      texel_metrics(part, view, j, image_jacobian(image, world), world, normal, t1, t2, to_light);
  g.plane = receiver_plane(g.map, j, t1, t2);
  return g;
}

}  // namespace logpsm
