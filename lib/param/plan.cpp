#include "logpsm/param/plan.h"

#include "logpsm/core/error.h"
#include "param/plan_detail.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>

namespace logpsm {

const char* to_string(PlanFit f) {
  return f == PlanFit::visible ? "visible" : "frustum";
}

const char* to_string(Parameterization p) {
  switch (p) {
    case Parameterization::uniform:
      return "uniform";
    case Parameterization::perspective:
      return "perspective";
    case Parameterization::log_perspective:
      return "log_perspective";
  }
  return "?";
}

LightProjection LightProjection::orthographic(const LightFrame& f, const Light& light) {
  LightProjection p;
  p.rx = Vec4(f.x, 0.0);
  p.ry = Vec4(f.y, 0.0);
  p.rz = Vec4(f.z, 0.0);
  p.rw = Vec4(0, 0, 0, 1);
  p.e_x = f.x;
  p.e_y = f.y;
  p.z_l = f.z;
  p.light = light;
  return p;
}

LightProjection LightProjection::onto_plane(const Vec3& origin, const Vec3& e_x, const Vec3& e_y,
                                            const Light& light) {
  LightProjection p;
  p.e_x = e_x;
  p.e_y = e_y;
  p.z_l = glm::normalize(glm::cross(e_x, e_y));
  p.light = light;
  const Vec3& n = p.z_l;
  if (light.kind == LightKind::directional) {
    // Parallel projection along D onto the plane n.(X - origin) = 0:
    //   X' = X - D n.(X - origin) / n.D, coordinates e.(X' - origin).
    const Vec3 D = glm::normalize(light.direction);
    const double nd = glm::dot(n, D);
    auto row = [&](const Vec3& e) {
      const Vec3 a = e - (glm::dot(e, D) / nd) * n;
      return Vec4(a, -glm::dot(a, origin));
    };
    p.rx = row(e_x);
    p.ry = row(e_y);
    p.rz = Vec4(D, 0.0);  // depth along the light
    p.rw = Vec4(0, 0, 0, 1);
  } else {
    // Central projection from L onto the plane: X' = L + (X - L) c / n.(X - L), c = n.(origin - L)
    // (the plane must face away from the light: c > 0). Homogeneous with w0 = n.(X - L):
    //   x w0 = e.(L - origin) w0 + c e.(X - L).
    const Vec3& L = light.position;
    const double c = glm::dot(n, origin - L);
    const Vec4 w0(n, -glm::dot(n, L));
    auto row = [&](const Vec3& e) {
      return glm::dot(e, L - origin) * w0 + c * Vec4(e, -glm::dot(e, L));
    };
    p.rx = row(e_x);
    p.ry = row(e_y);
    p.rz = Vec4(0, 0, 0, -1);  // z = -1 / w0: increases with distance from the light
    p.rw = w0;
  }
  return p;
}

LightFrame LightFrame::directional(const Vec3& light_direction, const View& view) {
  LightFrame f;
  f.z = glm::normalize(light_direction);
  Vec3 y = view.forward - glm::dot(view.forward, f.z) * f.z;
  // Below this the projected view direction is dominated by rounding; use the camera's up.
  if (glm::length(y) < 1e-9) {
    y = view.up - glm::dot(view.up, f.z) * f.z;
    if (glm::length(y) < 1e-9) y = glm::cross(view.right(), f.z);
  }
  f.y = glm::normalize(y);
  f.x = glm::normalize(glm::cross(f.y, f.z));
  return f;
}

namespace {

MapPoint map_point(const Partition& part, const Vec4& h) {
  MapPoint m;
  m.in_front = h.w > 0.0;
  m.s = h.x / h.w;
  m.p = h.y / h.w;
  m.z = h.z / h.w;
  m.t = part.warp.t_of_p(m.p);
  return m;
}

MapJacobian map_jacobian(const Partition& part, const Vec4& h) {
  const Mat4& light_matrix = part.light_matrix;
  // Rows of M_s (glm is column-major: row r is (M[0][r], M[1][r], M[2][r])).
  auto row = [&](int r) {
    return Vec3(light_matrix[0][r], light_matrix[1][r], light_matrix[2][r]);
  };
  const Vec3 rw = row(3);
  // d(h_r / h_w)/dX = (row_r - (h_r / h_w) row_w) / h_w
  auto quotient = [&](int r, double hr) { return (row(r) - (hr / h.w) * rw) / h.w; };
  MapJacobian j;
  j.ds = quotient(0, h.x);
  j.dp = quotient(1, h.y);
  j.dt = part.warp.dt_dp(h.y / h.w) * j.dp;
  j.dz = quotient(2, h.z);
  return j;
}

}  // namespace

MapPoint Partition::map(const Vec3& world) const {
  return map_point(*this, light_matrix * Vec4(world, 1.0));
}

MapJacobian Partition::jacobian(const Vec3& world) const {
  return map_jacobian(*this, light_matrix * Vec4(world, 1.0));
}

void Partition::map_with_jacobian(const Vec3& world, MapPoint& m, MapJacobian& j) const {
  const Vec4 h = light_matrix * Vec4(world, 1.0);
  m = map_point(*this, h);
  j = map_jacobian(*this, h);
}

int ShadowPlan::select_partition(const Vec3& world, double eye_depth) const {
  if (faces) {
    const int i = faces->select(world);
    if (i >= 0) return i;
    // Not on any selected face's ray (rounding at a partition edge, or a face whose partition
    // was empty): the partition whose body the point is least outside of.
    int best = 0;
    double best_out = std::numeric_limits<double>::infinity();
    for (size_t p = 0; p < partitions.size(); ++p) {
      double out = -std::numeric_limits<double>::infinity();
      for (const Plane& pl : partitions[p].body.planes())
        out = std::max(out, pl.signed_distance(world));
      if (out < best_out) {
        best_out = out;
        best = int(p);
      }
    }
    return best;
  }
  // z-partitions are ordered near to far (the paper's "dot(zGreater, 1)" of Sec. 6.4);
  // single-map plans have one partition.
  for (size_t i = 0; i + 1 < partitions.size(); ++i)
    if (eye_depth < partitions[i].select_far) return int(i);
  return int(partitions.size()) - 1;
}

namespace detail {

double eye_depth(const View& v, const Vec3& p) {
  return glm::dot(p - v.eye, v.forward);
}

// Half the field of view the analysis uses: the smaller of the vertical and horizontal half
// angles (Sec. 4.3: "a conservative bound theta = min(theta_x, theta_y)").
double analysis_theta(const View& v) {
  const double ty = v.fov_y / 2;
  const double tx = std::atan(std::tan(ty) * v.aspect());
  return std::min(tx, ty);
}

// Rows of M_s as 4-vectors (world homogeneous -> one output coordinate).
Mat4 from_rows(const Vec4& r0, const Vec4& r1, const Vec4& r2, const Vec4& r3) {
  return glm::transpose(Mat4(r0, r1, r2, r3));
}

// y range of a body (and of the receivers a fit adds) on a projection's image plane.
void y_range(const ConvexPolyhedron& body, const LightProjection& proj, double& y_min,
             double& y_max, const FitTargets* targets) {
  y_min = std::numeric_limits<double>::infinity();
  y_max = -y_min;
  auto add = [&](const Vec3& v) {
    const Vec4 h(v, 1.0);
    const double w = glm::dot(proj.rw, h);
    if (!(w > 0)) return;
    const double y = glm::dot(proj.ry, h) / w;
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  };
  for (const Vec3& v : body.vertices()) add(v);
  if (targets)
    for (const Vec3& v : targets->receivers) add(v);
}

void eye_depth_range(const ConvexPolyhedron& body, const View& view, const FitTargets* targets,
                     double& near, double& far) {
  near = std::numeric_limits<double>::infinity();
  far = -near;
  auto add = [&](const Vec3& v) {
    near = std::min(near, eye_depth(view, v));
    far = std::max(far, eye_depth(view, v));
  };
  for (const Vec3& v : body.vertices()) add(v);
  if (targets)
    for (const Vec3& v : targets->receivers) add(v);
  near = std::max(near, view.near);
  far = std::max(far, near);
}

namespace {

// The half-space h . (P, 1) >= 0 as a Plane (outward unit normal); nullopt when h has no
// spatial part (the half-space is everything or nothing).
std::optional<Plane> half_space(const Vec4& h) {
  const Vec3 n(h);
  const double len = glm::length(n);
  if (!(len > 0)) return std::nullopt;
  return Plane{-n / len, -h.w / len};
}

}  // namespace

bool fit_to_receivers(const ReceiverFit* fit, const std::string& label, const View& view,
                      const LightProjection& proj, ConvexPolyhedron& body, FitTargets& targets) {
  targets = {};
  if (!fit) return true;
  const auto found = fit->points.find(label);
  if (found == fit->points.end() || found->second.empty()) return false;
  // Receivers in front of the projection's centre (all of them for a directional light).
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min, w_min = x_min;
  double e_min = x_min, e_max = -x_min;
  for (const Vec3& v : found->second) {
    const Vec4 h(v, 1.0);
    const double w = glm::dot(proj.rw, h);
    if (!(w > 0)) continue;
    targets.receivers.push_back(v);
    const double x = glm::dot(proj.rx, h) / w, y = glm::dot(proj.ry, h) / w;
    x_min = std::min(x_min, x);
    x_max = std::max(x_max, x);
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
    w_min = std::min(w_min, w);
    e_min = std::min(e_min, eye_depth(view, v));
    e_max = std::max(e_max, eye_depth(view, v));
  }
  if (targets.receivers.empty()) return false;
  // A margin of 1e-6 of the footprint, and at least 1e-6 of the body's size and of the
  // coordinates' magnitude, keeps the receivers strictly inside the clipped body despite
  // rounding: ConvexPolyhedron merges vertices closer than 1e-8 of that magnitude, so a footprint
  // of one point would otherwise leave no body and a map 1e-12 wide, all rounding.
  double scale = std::max(1.0, body.empty() ? 0.0 : body.bounds().diagonal());
  for (const Vec3& v : targets.receivers)
    scale = std::max({scale, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  const double pad_xy = 1e-6 * std::max({x_max - x_min, y_max - y_min, scale});
  const double pad_e = 1e-6 * std::max(e_max - e_min, scale);
  // The receivers' footprint on the image plane: x >= x_min is (rx - x_min rw) . P >= 0, and
  // likewise for the other three sides (for a point light these are planes through the light).
  std::vector<Plane> footprint;
  for (const Vec4& h : {proj.rx - (x_min - pad_xy) * proj.rw, (x_max + pad_xy) * proj.rw - proj.rx,
                        proj.ry - (y_min - pad_xy) * proj.rw, (y_max + pad_xy) * proj.rw - proj.ry})
    if (const auto plane = half_space(h)) footprint.push_back(*plane);
  ConvexPolyhedron clipped = body;
  for (const Plane& pl : footprint) clipped = clipped.clipped(pl);
  clipped =
      clipped.clipped(Plane::through(view.eye + (e_min - pad_e) * view.forward, -view.forward));
  clipped =
      clipped.clipped(Plane::through(view.eye + (e_max + pad_e) * view.forward, view.forward));
  body = clipped;  // may be empty for a footprint of a few points: the receivers still count
  // Casters: the scene's bounds inside the footprint, the part nearer the light than the
  // receivers being what matters; for a point light only beyond half the receivers' nearest
  // distance along the projection's axis (nearer casters clamp to depth 0, still in front).
  if (!fit->scene_bounds.empty()) {
    ConvexPolyhedron column = ConvexPolyhedron::box(fit->scene_bounds);
    for (const Plane& pl : footprint) column = column.clipped(pl);
    if (const auto near_light = half_space(proj.rw - Vec4(0, 0, 0, 0.5 * w_min)))
      column = column.clipped(*near_light);
    targets.casters = column.vertices();
  }
  return true;
}

// Fits a single map with perspective strength k (0 = uniform) to `body` on the image plane of
// `proj` (all in homogeneous rows, so point lights' central projections compose too). x_c is
// the centre of projection's x on the image plane. `targets` (a plan fitted to receivers) adds
// the receivers to every range and the casters to the depth range's near end.
Partition fit_single_map(const ConvexPolyhedron& body, Parameterization kind, double k, double eta,
                         const LightProjection& proj, double x_c, const View& view,
                         const FitTargets* targets) {
  Partition part;
  part.kind = kind;
  part.body = body;
  part.projection = proj;
  part.k = k;
  part.eta = eta;

  std::vector<Vec3> verts = body.vertices();
  if (targets) verts.insert(verts.end(), targets->receivers.begin(), targets->receivers.end());
  double y_min, y_max;
  y_range(body, proj, y_min, y_max, targets);
  const double W = std::max(y_max - y_min, 1e-12 * std::max(1.0, std::abs(y_max)));
  // With y = Y/w0 on the image plane (w0 = rw.P, 1 for orthographic light projections):
  //   y'' = (y - y_min) / W,  w = 1 + k y'',  p = (1 + k) y'' / w     (see param/warp.h)
  // and in homogeneous form, multiplying through by w0:
  const Vec4 ry = (proj.ry - y_min * proj.rw) / W;  // y'' w0
  const Vec4 rw = proj.rw + k * ry;                 // w w0
  const Vec4 rp = (1.0 + k) * ry;                   // p w w0
  // s: u = (x - x_c) / w, fitted to [u_min, u_max] over the body.
  const Vec4 rx = proj.rx - x_c * proj.rw;
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  for (const Vec3& v : verts) {
    const Vec4 h(v, 1.0);
    const double wv = glm::dot(rw, h);
    if (!(wv > 0)) continue;
    const double u = glm::dot(rx, h) / wv;
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
  }
  const double U = std::max(u_max - u_min, 1e-12 * std::max(1.0, std::abs(u_max)));
  const Vec4 rs = (rx - u_min * rw) / U;
  // Depth: the projection's light depth z = rz.P / w0 (increasing away from the light), then
  // z / w (planar in (s, p) after the divide), fitted to [0,1] over the body alone. Casters
  // between the light and the body lie nearer than every receiver and are clamped to depth 0
  // by the depth unit (depth clamping, Sec. 6.1), which is all a shadow test needs of them, so
  // the whole depth precision goes to the receivers the view contains. A plan fitted to
  // receivers extends the near end to the casters' column within the scene's bounds, so that
  // no receiver sits at the clamped depth 0 of the casters in front of it.
  double d_min = std::numeric_limits<double>::infinity(), d_max = -d_min;
  auto depth_of = [&](const Vec3& v, double& d) {
    const Vec4 h(v, 1.0);
    const double wv = glm::dot(rw, h);
    if (!(wv > 0)) return false;
    d = glm::dot(proj.rz, h) / wv;
    return std::isfinite(d);
  };
  for (const Vec3& v : verts) {
    double d = 0;
    if (!depth_of(v, d)) continue;
    d_min = std::min(d_min, d);
    d_max = std::max(d_max, d);
  }
  if (targets)
    for (const Vec3& v : targets->casters) {
      double d = 0;
      if (depth_of(v, d)) d_min = std::min(d_min, d);
    }
  const double D =
      std::max(d_max - d_min, 1e-300 + 1e-12 * std::max(std::abs(d_max), std::abs(d_min)));
  const Vec4 rzd = (proj.rz - d_min * rw) / D;
  part.light_matrix = from_rows(rs, rp, rzd, rw);
  part.warp = kind == Parameterization::log_perspective ? LogWarp(k) : LogWarp();

  eye_depth_range(body, view, targets, part.eye_depth_near, part.eye_depth_far);
  part.select_far = part.eye_depth_far;
  return part;
}

// Eqs. 66-68, per direction, on the partition's own light image plane (axes e_x, e_y, normal
// z_l): Eq. 47 gives delta_b = (W_e / W_l)(n_l / n_e)(d_e / d_l) cos(theta) / cos(phi_l), and
// delta_l = dv/dt; with W_e = 2 n_e tan(theta) and the light-plane coordinate y = v W_l,
//     delta_l / delta_b = (dy/dt)(d_l / n_l) cos(phi_ly) / (2 tan(theta) d_e)   [/ cos(theta)]
// where dy/dt (d_l / n_l) = 1 / (grad t . e_y) for a world step e_y at the point (a step of
// d_l/n_l on the image plane for a point light, of 1 for a directional one), and phi_ly is the
// angle between z_l and the light ray projected into the y_l z_l plane (Sec. 4.3). Likewise for
// s with e_x and phi_lx. On the plane perpendicular to a directional light cos(phi) = 1 and
// this is (dx/ds) / (2 tan(theta) d_e).
// The maximum over the body is taken at its vertices: along each light ray delta_l is constant
// and d_e is linear, and for the uniform, perspective and log+perspective maps the ratio is
// linear-fractional (uniform; s; t of log+perspective) or quadratic-over-linear (t of the
// perspective map) in the world position, so its maximum over a convex body lies at a vertex.
// A plan fitted to receivers also evaluates at its receivers: inside the body they change nothing
// (the maximum is at a vertex), and they are all a body clipped to a point or two has.
void critical_resolution_factors(Partition& part, const View& view, double theta,
                                 bool include_cos_theta, const FitTargets* targets) {
  const double scale = 1.0 / (2.0 * std::tan(theta)) / (include_cos_theta ? std::cos(theta) : 1.0);
  const LightProjection& pr = part.projection;
  // Evaluation points: the body's vertices, and for a point light also the point of each face
  // nearest the light (Sec. 6.2), where delta_b's cos(phi_l) term peaks.
  std::vector<Vec3> points = part.body.vertices();
  if (targets) points.insert(points.end(), targets->receivers.begin(), targets->receivers.end());
  if (pr.light.kind == LightKind::point) {
    const double tol = 1e-9 * std::max(1.0, part.body.bounds().diagonal());
    for (const Plane& face : part.body.planes()) {
      const Vec3 q = pr.light.position - face.signed_distance(pr.light.position) * face.n;
      bool inside = true;
      for (const Plane& other : part.body.planes())
        inside = inside && other.signed_distance(q) <= tol;
      if (inside) points.push_back(q);
    }
  }
  double rs = 0, rt = 0;
  for (const Vec3& v : points) {
    const MapJacobian j = part.jacobian(v);
    const Vec3 ray = pr.light.kind == LightKind::directional
                         ? glm::normalize(pr.light.direction)
                         : glm::normalize(v - pr.light.position);
    auto cos_phi = [&](const Vec3& axis) {
      const double a = glm::dot(ray, axis), c = glm::dot(ray, pr.z_l);
      const double len = std::sqrt(a * a + c * c);
      return len > 0 ? std::abs(c) / len : 1.0;
    };
    const double ds_dx = std::abs(glm::dot(j.ds, pr.e_x));
    const double dt_dy = std::abs(glm::dot(j.dt, pr.e_y));
    const double de = std::max(eye_depth(view, v), view.near);
    if (ds_dx > 0) rs = std::max(rs, scale * cos_phi(pr.e_x) / (ds_dx * de));
    if (dt_dy > 0) rt = std::max(rt, scale * cos_phi(pr.e_y) / (dt_dy * de));
  }
  part.R_s = rs;
  part.R_t = rt;
  part.S = rs * rt;
}

double gamma_of(const View& view, const Light& light) {
  const Vec3 to_light = light.kind == LightKind::directional
                            ? -glm::normalize(light.direction)
                            : glm::normalize(light.position - view.eye);
  const double c = std::clamp(glm::dot(view.forward, to_light), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace detail

namespace {

using namespace detail;

struct AlgorithmSpec {
  std::string name;
  Parameterization kind;
  enum class Shaping { none, lispsm_sin, eq76_p, eq76_logp } shaping;
  int z_partitions = 1;   // k of ZPk; 1 = a single map over the body
  int face_variant = -1;  // face partitioning: 0 FP, 1 FPc, 2 FPcs; -1 none
};

const std::vector<AlgorithmSpec>& algorithm_table() {
  using S = AlgorithmSpec::Shaping;
  constexpr auto P = Parameterization::perspective;
  constexpr auto LP = Parameterization::log_perspective;
  static const std::vector<AlgorithmSpec> table = {
      {"standard", Parameterization::uniform, S::none},
      {"po", P, S::lispsm_sin},
      {"p", P, S::eq76_p},
      {"logp", LP, S::eq76_logp},
      {"fp+p", P, S::none, 1, 0},
      {"fpc+p", P, S::none, 1, 1},
      {"fpcs+p", P, S::none, 1, 2},
      {"fp+logp", LP, S::none, 1, 0},
      {"fpc+logp", LP, S::none, 1, 1},
      {"fpcs+logp", LP, S::none, 1, 2},
      // The error-bound parameterization F_b (Sec. 4), rendered as face partitioning with the
      // log+perspective map (a = 0, b = infinity) on every side face and the uniform map on the
      // end faces. For a directional light that is F_b itself: on the plane of a face cos(phi_l)
      // is constant, so delta_b is linear in y on a side face (Eqs. 57, 58) and constant on an
      // end face (Eq. 54), which is exactly the spacing of those maps (Eqs. 95, 101: R = rho_b).
      // For a point light cos(phi_l) varies over the face and this is an approximation.
      {"bound", LP, S::none, 1, 0},
  };
  return table;
}

constexpr int kMaxZPartitions = 64;

// "zpK", "zpK+p", "zpK+logp" -> spec; nullopt for anything else.
std::optional<AlgorithmSpec> parse_z_partitioning(const std::string& name) {
  if (name.size() < 3 || name.compare(0, 2, "zp") != 0) return std::nullopt;
  size_t i = 2, k = 0;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) {
    k = k * 10 + size_t(name[i] - '0');
    if (k > size_t(kMaxZPartitions)) return std::nullopt;
    ++i;
  }
  if (i == 2 || k < 1) return std::nullopt;
  const std::string rest = name.substr(i);
  AlgorithmSpec spec{name, Parameterization::uniform, AlgorithmSpec::Shaping::none, int(k)};
  if (rest == "+p") {
    spec.kind = Parameterization::perspective;
    spec.shaping = AlgorithmSpec::Shaping::eq76_p;
  } else if (rest == "+logp") {
    spec.kind = Parameterization::log_perspective;
    spec.shaping = AlgorithmSpec::Shaping::eq76_logp;
  } else if (!rest.empty()) {
    return std::nullopt;
  }
  return spec;
}

std::string valid_names_message() {
  std::string names;
  for (const auto& a : algorithm_table()) names += (names.empty() ? "" : ", ") + a.name;
  return names + ", zpK, zpK+p, zpK+logp (K = 1.." + std::to_string(kMaxZPartitions) + ")";
}

}  // namespace

std::vector<std::string> implemented_algorithms() {
  std::vector<std::string> names;
  for (const auto& a : algorithm_table()) names.push_back(a.name);
  for (const char* zp : {"zpK", "zpK+p", "zpK+logp"}) names.push_back(zp);
  return names;
}

bool is_algorithm_name(const std::string& name) {
  const auto& table = algorithm_table();
  return std::any_of(table.begin(), table.end(),
                     [&](const AlgorithmSpec& a) { return a.name == name; }) ||
         parse_z_partitioning(name).has_value();
}

namespace {

// Warp strength for one map over a body with eye-depth range [n_b, f_b] and extent W along y.
void shape_warp(const AlgorithmSpec& spec, double gamma, double theta, double n_b, double f_b,
                double W, double& eta, double& k) {
  const double alpha_fn = std::max(f_b / n_b, 1.0 + 1e-9);
  eta = -1;
  k = 0;
  switch (spec.shaping) {
    case AlgorithmSpec::Shaping::none:
      break;
    case AlgorithmSpec::Shaping::lispsm_sin:
      k = k_lispsm_original(W, n_b, f_b, gamma);
      break;
    case AlgorithmSpec::Shaping::eq76_p:
      eta = ShapingFunction::p().eta(gamma, theta);
      k = k_from_eta(eta, alpha_fn);
      break;
    case AlgorithmSpec::Shaping::eq76_logp:
      eta = ShapingFunction::logp().eta(gamma, theta);
      k = k_from_eta(eta, alpha_fn);
      break;
  }
}

}  // namespace

void allocate_resolution(ShadowPlan& plan, uint64_t texels_total, double alpha) {
  if (!(alpha > 0 && alpha < 1)) throw InputError("resolution bias alpha must be in (0, 1)");
  constexpr int kMaxSide = 16384;  // the rasterizer's coordinate range (2^14 texels)
  double total_S = 0;
  for (const Partition& p : plan.partitions) total_S += p.S;
  for (Partition& p : plan.partitions) {
    const double sigma = total_S > 0 ? p.S / total_S : 1.0 / double(plan.partitions.size());
    const double budget = sigma * double(texels_total);
    const double ratio = (p.R_s > 0 && p.R_t > 0) ? p.R_s / p.R_t : 1.0;
    // Eq. 81: r_s = sqrt((1-a)/a * R_s/R_t * sigma T), r_t = sqrt(a/(1-a) * R_t/R_s * sigma T)
    const double rs = std::sqrt((1 - alpha) / alpha * ratio * budget);
    p.res_s_capped = std::lround(rs) > long(kMaxSide);
    p.res_s = int(std::clamp(std::lround(rs), 1L, long(kMaxSide)));
    p.res_t_capped = std::lround(budget / p.res_s) > long(kMaxSide);
    p.res_t = int(std::clamp(std::lround(budget / p.res_s), 1L, long(kMaxSide)));
  }
  plan.texels_total = texels_total;
  pack_atlas(plan);
}

void pack_atlas(ShadowPlan& plan) {
  auto round8 = [](uint64_t v) { return int((v + 7) / 8 * 8); };
  uint64_t total = 0, sum_widths = 0;
  int widest = 0;
  for (const Partition& p : plan.partitions) {
    total += uint64_t(p.res_s) * uint64_t(p.res_t);
    widest = std::max(widest, p.res_s);
    sum_widths += uint64_t(round8(uint64_t(p.res_s)));
  }
  std::vector<size_t> order(plan.partitions.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return plan.partitions[a].res_t > plan.partitions[b].res_t;
  });
  // Shelf packing at a given atlas width; returns the height and, if `place`, sets offsets.
  auto pack = [&](int width, bool place) {
    int x = 0, y = 0, shelf = 0;
    for (size_t i : order) {
      Partition& p = plan.partitions[i];
      if (x > 0 && x + p.res_s > width) {
        y += shelf;
        x = 0;
        shelf = 0;
      }
      if (place) {
        p.atlas_x = x;
        p.atlas_y = y;
      }
      x += round8(uint64_t(p.res_s));
      shelf = std::max(shelf, round8(uint64_t(p.res_t)));
    }
    return round8(uint64_t(y + shelf));
  };
  // Candidate widths: the widest map (one column of shelves), the square root of the total,
  // and all maps side by side; keep the smallest atlas.
  int best_width = round8(uint64_t(widest));
  uint64_t best_area = ~0ull;
  for (uint64_t w : {uint64_t(widest), uint64_t(std::ceil(std::sqrt(double(total)))), sum_widths}) {
    const int width = round8(std::max<uint64_t>(w, uint64_t(widest)));
    const uint64_t area = uint64_t(width) * uint64_t(pack(width, false));
    if (area < best_area) {
      best_area = area;
      best_width = width;
    }
  }
  plan.atlas_width = best_width;
  plan.atlas_height = pack(best_width, true);
}

namespace {

// The scene's bounds padded a little, so that geometry lying exactly on them (a ground plane)
// stays inside.
Bounds3 padded_bounds(Bounds3 b) {
  const Vec3 pad(1e-6 * std::max(1.0, b.diagonal()));
  b.lo -= pad;
  b.hi += pad;
  return b;
}

// S of the plan (each partition needs S_i times the image's pixels in texels, so they add up),
// then the texel budget (Eq. 81) and the atlas.
ShadowPlan finish_plan(ShadowPlan plan, const PlanInputs& in) {
  if (plan.partitions.empty())
    throw InputError("the view frustum contains none of the scene: nothing to shadow");
  plan.storage_factor = 0;
  for (const Partition& p : plan.partitions) plan.storage_factor += p.S;
  allocate_resolution(plan, in.texels_total, in.alpha);
  return plan;
}

}  // namespace

double plan_near(const PlanInputs& in) {
  const View& v = in.view;
  if (!(v.far > v.near * in.max_far_over_near)) return v.near;
  double n = v.far / in.max_far_over_near;
  if (in.visible_depth_min) n = std::min(n, *in.visible_depth_min);
  return std::max(n, v.near);
}

void check_plan_precision(const PlanInputs& in) {
  const double fov_deg = in.view.fov_y * 180.0 / std::numbers::pi;
  // The narrower of the two angles: the horizontal one is narrower when the image is taller.
  const double narrow_deg = in.view.aspect() >= 1.0
                                ? fov_deg
                                : 2.0 * std::atan(std::tan(in.view.fov_y / 2) * in.view.aspect()) *
                                      180.0 / std::numbers::pi;
  if (!(narrow_deg >= kMinPlanFovDeg)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the view's field of view (%.3g degrees across its narrower side) is below the "
                  "plan's precision limit of %g degrees",
                  narrow_deg, kMinPlanFovDeg);
    throw InputError(text);
  }
  if (in.clip_to_scene && !in.scene_bounds.empty()) {
    const Vec3 centre = 0.5 * (in.scene_bounds.lo + in.scene_bounds.hi);
    const double extent = in.scene_bounds.diagonal() + glm::length(in.view.eye - centre);
    if (extent > 0 && !(in.view.far <= kMaxFarOverSceneExtent * extent)) {
      char text[240];
      std::snprintf(text, sizeof text,
                    "the view's far plane (%.3g) is %.3g times the scene's extent (%.3g); the "
                    "plan's precision limit is %g times (lower the far plane)",
                    in.view.far, in.view.far / extent, extent, kMaxFarOverSceneExtent);
      throw InputError(text);
    }
  }
}

namespace {

// The body and its partitions for an algorithm (the inputs' view already carrying the plan's
// near plane); fit: fitted to receivers (fit_to_receivers) or null.
ShadowPlan build_partitions(const AlgorithmSpec& spec, const PlanInputs& in,
                            const ReceiverFit* fit) {
  ShadowPlan plan;
  plan.algorithm = spec.name;
  plan.includes_cos_theta = in.include_cos_theta;
  plan.gamma = gamma_of(in.view, in.light);
  plan.theta = analysis_theta(in.view);

  // The body: the view frustum, clipped to the scene bounds and the pseudo-near/far planes.
  const ConvexPolyhedron frustum = in.view.frustum();
  plan.frustum_volume = frustum.volume();
  ConvexPolyhedron body = frustum;
  if (in.clip_to_scene && !in.scene_bounds.empty())
    body = body.intersected(ConvexPolyhedron::box(padded_bounds(in.scene_bounds)));
  if (in.pseudo_near)
    body = body.clipped(
        Plane::through(in.view.eye + *in.pseudo_near * in.view.forward, -in.view.forward));
  if (in.pseudo_far)
    body = body.clipped(
        Plane::through(in.view.eye + *in.pseudo_far * in.view.forward, in.view.forward));
  if (body.empty())
    throw InputError(
        "the view frustum contains none of the scene: nothing to shadow "
        "(check the camera position, direction and near/far planes)");
  plan.body_volume = body.volume();

  if (spec.face_variant >= 0) {
    build_face_partitions(plan, in, body, spec.face_variant, spec.kind, fit);
    return finish_plan(std::move(plan), in);
  }

  const LightFrame frame = LightFrame::directional(in.light.direction, in.view);
  const LightProjection proj = LightProjection::orthographic(frame, in.light);
  const double x_c = glm::dot(in.view.eye, frame.x);
  // Only what the view contains: the body's own eye-depth range (at least the near plane).
  double n_b = std::numeric_limits<double>::infinity(), f_b = 0;
  for (const Vec3& v : body.vertices()) {
    n_b = std::min(n_b, eye_depth(in.view, v));
    f_b = std::max(f_b, eye_depth(in.view, v));
  }
  n_b = std::max(n_b, in.view.near);
  f_b = std::max(f_b, n_b * (1 + 1e-9));

  // Eqs. 77-78: split points with equal far/near ratio (a single map is k = 1).
  const int k_parts = spec.z_partitions;
  for (int i = 0; i < k_parts; ++i) {
    const double n_i = n_b * std::pow(f_b / n_b, double(i) / k_parts);
    const double f_i = i + 1 == k_parts ? f_b : n_b * std::pow(f_b / n_b, double(i + 1) / k_parts);
    ConvexPolyhedron slab = body;
    if (k_parts > 1) {
      if (i > 0)
        slab = slab.clipped(Plane::through(in.view.eye + n_i * in.view.forward, -in.view.forward));
      if (i + 1 < k_parts)
        slab = slab.clipped(Plane::through(in.view.eye + f_i * in.view.forward, in.view.forward));
    }
    if (slab.empty()) continue;  // the scene leaves this depth range empty: no map needed
    const std::string label =
        k_parts == 1 ? "frustum" : "z " + std::to_string(i + 1) + "/" + std::to_string(k_parts);
    // Fitted to receivers: the slab shrinks to its receivers (none: no map), and the warp is
    // shaped for their depth range, the partition's own pseudo-near plane.
    FitTargets targets;
    if (!fit_to_receivers(fit, label, in.view, proj, slab, targets)) continue;
    const FitTargets* fitted = fit ? &targets : nullptr;
    double y_min, y_max;
    y_range(slab, proj, y_min, y_max, fitted);
    double n_w = n_i, f_w = f_i;
    if (fitted) eye_depth_range(slab, in.view, fitted, n_w, f_w);
    double eta = -1, k = 0;
    shape_warp(spec, plan.gamma, plan.theta, n_w, f_w, y_max - y_min, eta, k);
    Partition part = fit_single_map(slab, spec.kind, k, eta, proj, x_c, in.view, fitted);
    part.label = label;
    part.select_far = f_i;
    critical_resolution_factors(part, in.view, plan.theta, in.include_cos_theta, fitted);
    plan.partitions.push_back(std::move(part));
  }
  return finish_plan(std::move(plan), in);
}

// The visible points each partition of `plan` serves, by label: the lookup's own selection.
std::map<std::string, std::vector<Vec3>> receivers_by_partition(const ShadowPlan& plan,
                                                                const View& view,
                                                                const std::vector<Vec3>& points) {
  std::map<std::string, std::vector<Vec3>> out;
  for (const Vec3& p : points) {
    const int i = plan.select_partition(p, eye_depth(view, p));
    out[plan.partitions[size_t(i)].label].push_back(p);
  }
  return out;
}

// Every receiver inside the map of the partition it selects (the lookup's edge slack).
bool maps_cover(const ShadowPlan& plan, const View& view, const std::vector<Vec3>& points) {
  constexpr double kSlack = 1e-9;
  for (const Vec3& p : points) {
    const Partition& part = plan.partitions[size_t(plan.select_partition(p, eye_depth(view, p)))];
    const MapPoint m = part.map(p);
    if (!(m.in_front && m.s >= -kSlack && m.s <= 1 + kSlack && m.t >= -kSlack && m.t <= 1 + kSlack))
      return false;
  }
  return true;
}

// A fit changes the partitions' bodies, and face partitioning's selection falls back on the
// bodies for points on no selected face's ray; refitting until the selection stops changing
// settles in one or two rounds.
constexpr int kMaxFitRounds = 4;

}  // namespace

ShadowPlan build_plan(const std::string& algorithm, const PlanInputs& inputs) {
  const auto& table = algorithm_table();
  const auto found = std::find_if(table.begin(), table.end(),
                                  [&](const AlgorithmSpec& a) { return a.name == algorithm; });
  std::optional<AlgorithmSpec> spec;
  if (found != table.end())
    spec = *found;
  else
    spec = parse_z_partitioning(algorithm);
  if (!spec)
    throw InputError("unknown algorithm '" + algorithm +
                     "' (implemented: " + valid_names_message() + ")");
  if (inputs.light.kind != LightKind::directional && spec->face_variant < 0)
    throw InputError("algorithm '" + algorithm +
                     "' covers directional lights only; for point lights use face partitioning "
                     "(fp+p, fp+logp)");
  inputs.view.validate();
  inputs.light.validate();
  check_plan_precision(inputs);
  if (!(inputs.max_far_over_near >= 2))
    throw InputError("plan: max_far_over_near = " + std::to_string(inputs.max_far_over_near) +
                     " must be >= 2 (infinity: no limit)");
  // The plan's own view: its near plane raised where f/n exceeds the limit (plan.h), so that
  // the frustum's faces and corners (face partitioning's planes) are computed from it too; a
  // near face 1e-10 from the eye makes a side face's normal 1e-4 radians wrong.
  PlanInputs in = inputs;
  in.visible_points.clear();
  const bool fit_visible = inputs.fit == PlanFit::visible && !inputs.visible_points.empty();
  if (!fit_visible) {
    if (!in.pseudo_near) in.view.near = plan_near(inputs);
    return build_partitions(*spec, in, nullptr);
  }
  // Fitted to the visible points: their eye-depth range, less and plus a margin, is the plan's
  // own near and far plane (the pseudo-near plane of Sec. 7.1 and its far counterpart) unless
  // pseudo planes are given. The plan's frustum is built between them rather than clipped from
  // the view's: ConvexPolyhedron's tolerance follows the size of the polyhedron clipped, and a
  // slab of receivers 1e-9 from the eye clipped from a frustum 1000 deep would be lost in it.
  // The margin is 1e-6 of the depth range and at least 1e-6 of the coordinates' magnitude
  // (fit_to_receivers pads the same way), so one receiver, or receivers on the view's near or
  // far plane, still leave a body around them.
  double e_min = std::numeric_limits<double>::infinity(), e_max = -e_min;
  double scale = 1.0;
  for (const Vec3& p : inputs.visible_points) {
    e_min = std::min(e_min, eye_depth(inputs.view, p));
    e_max = std::max(e_max, eye_depth(inputs.view, p));
    scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  }
  const double margin = 1e-6 * std::max(e_max - e_min, scale);
  PlanInputs limits = inputs;
  limits.visible_points.clear();
  limits.visible_depth_min = std::min(inputs.visible_depth_min.value_or(e_min), e_min - margin);
  const double near = std::max(plan_near(limits), in.pseudo_near.value_or(e_min - margin));
  const double far =
      std::min(inputs.view.far, std::max(in.pseudo_far.value_or(e_max + margin), near + margin));
  View view_frustum = inputs.view;  // the frustum the plan's body would otherwise come from
  view_frustum.near = plan_near(limits);
  in.view.near = near;
  in.view.far = far;
  in.pseudo_near.reset();
  in.pseudo_far.reset();
  const ShadowPlan frustum_plan = build_partitions(*spec, in, nullptr);

  ReceiverFit fit;
  if (!inputs.scene_bounds.empty()) fit.scene_bounds = padded_bounds(inputs.scene_bounds);
  fit.points = receivers_by_partition(frustum_plan, in.view, inputs.visible_points);
  for (int round = 0; round < kMaxFitRounds; ++round) {
    ShadowPlan plan = build_partitions(*spec, in, &fit);
    auto again = receivers_by_partition(plan, in.view, inputs.visible_points);
    if (again == fit.points && maps_cover(plan, in.view, inputs.visible_points)) {
      plan.fit = PlanFit::visible;
      plan.frustum_volume = view_frustum.frustum().volume();
      plan.body_volume = 0;
      for (const Partition& p : plan.partitions) plan.body_volume += p.body.volume();
      return plan;
    }
    fit.points = std::move(again);
  }
  return frustum_plan;  // the fit did not settle: the body's plan covers every visible point
}

}  // namespace logpsm
