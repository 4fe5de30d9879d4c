#include "param/plan.h"

#include "core/error.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <cmath>
#include <limits>
#include <numbers>

namespace logpsm {

const char* to_string(Parameterization p) {
  switch (p) {
    case Parameterization::uniform: return "uniform";
    case Parameterization::perspective: return "perspective";
    case Parameterization::log_perspective: return "log_perspective";
  }
  return "?";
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

MapPoint Partition::map(const Vec3& world) const {
  const Vec4 h = light_matrix * Vec4(world, 1.0);
  MapPoint m;
  m.in_front = h.w > 0.0;
  m.s = h.x / h.w;
  m.p = h.y / h.w;
  m.z = h.z / h.w;
  m.t = warp.t_of_p(m.p);
  return m;
}

MapJacobian Partition::jacobian(const Vec3& world) const {
  const Vec4 h = light_matrix * Vec4(world, 1.0);
  // Rows of M_s (glm is column-major: row r is (M[0][r], M[1][r], M[2][r])).
  auto row = [&](int r) { return Vec3(light_matrix[0][r], light_matrix[1][r], light_matrix[2][r]); };
  const Vec3 rw = row(3);
  // d(h_r / h_w)/dX = (row_r - (h_r / h_w) row_w) / h_w
  auto quotient = [&](int r, double hr) { return (row(r) - (hr / h.w) * rw) / h.w; };
  MapJacobian j;
  j.ds = quotient(0, h.x);
  j.dp = quotient(1, h.y);
  j.dt = warp.dt_dp(h.y / h.w) * j.dp;
  j.dz = quotient(2, h.z);
  return j;
}

int ShadowPlan::select_partition(const Vec3& /*world*/, double eye_depth) const {
  // z-partitions are ordered near to far (the paper's "dot(zGreater, 1)" of Sec. 6.4);
  // single-map plans have one partition.
  for (size_t i = 0; i + 1 < partitions.size(); ++i)
    if (eye_depth < partitions[i].select_far) return int(i);
  return int(partitions.size()) - 1;
}

namespace {

constexpr double kPi = std::numbers::pi;

double eye_depth(const View& v, const Vec3& p) { return glm::dot(p - v.eye, v.forward); }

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

// Fits a single map with perspective strength k (0 = uniform) to `body`; the depth range also
// covers every scene point towards the light so casters outside the body are not clipped.
Partition fit_single_map(const ConvexPolyhedron& body, Parameterization kind, double k, double eta,
                         const LightFrame& frame, const View& view, const Bounds3& casters) {
  Partition part;
  part.kind = kind;
  part.body = body;
  part.frame = frame;
  part.k = k;
  part.eta = eta;

  const auto& verts = body.vertices();
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const Vec3& v : verts) {
    const double y = glm::dot(v, frame.y);
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  }
  const double W = std::max(y_max - y_min, 1e-12 * std::max(1.0, std::abs(y_max)));
  // y'' = (y - y_min) / W;  w = 1 + k y'';  p_h = (1 + k) y''   (see param/warp.h)
  const Vec4 ry(frame.y / W, -y_min / W);
  const Vec4 rw = k * ry + Vec4(0, 0, 0, 1);
  const Vec4 rp = (1.0 + k) * ry;
  // s: u = (x - x_c) / w with the centre of projection above the eye, fitted to [u_min, u_max].
  const double x_c = glm::dot(view.eye, frame.x);
  const Vec4 rx(frame.x, -x_c);
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  for (const Vec3& v : verts) {
    const Vec4 h(v, 1.0);
    const double u = glm::dot(rx, h) / glm::dot(rw, h);
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
  }
  const double U = std::max(u_max - u_min, 1e-12 * std::max(1.0, std::abs(u_max)));
  const Vec4 rs = (rx - u_min * rw) / U;
  // Depth: z_n = (z - z_min) / Z over the casters and the body, then z_n / w (planar in (s, p)
  // after the divide), renormalised to [0,1] over the same points.
  double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
  auto extend_z = [&](const Vec3& v) {
    const double z = glm::dot(v, frame.z);
    z_min = std::min(z_min, z);
    z_max = std::max(z_max, z);
  };
  for (const Vec3& v : verts) extend_z(v);
  double body_z_max = z_max;
  if (!casters.empty())
    for (const Vec3& c : casters.corners()) extend_z(c);
  z_max = body_z_max;  // receivers beyond the body are never looked up
  const double Z = std::max(z_max - z_min, 1e-12 * std::max(1.0, std::abs(z_max)));
  const Vec4 rz(frame.z / Z, -z_min / Z);
  // z_n / w ranges over [z_n / (1 + k), z_n]; fit d = z_n / w over body and casters' corners.
  double d_min = std::numeric_limits<double>::infinity(), d_max = -d_min;
  auto extend_d = [&](const Vec3& v) {
    const Vec4 h(v, 1.0);
    const double w = glm::dot(rw, h);
    if (w <= 0) return;
    const double d = glm::dot(rz, h) / w;
    d_min = std::min(d_min, d);
    d_max = std::max(d_max, d);
  };
  for (const Vec3& v : verts) extend_d(v);
  if (!casters.empty())
    for (const Vec3& c : casters.corners()) extend_d(c);
  const double D = std::max(d_max - d_min, 1e-12);
  const Vec4 rzd = (rz - d_min * rw) / D;
  part.light_matrix = from_rows(rs, rp, rzd, rw);
  part.warp = kind == Parameterization::log_perspective ? LogWarp(k) : LogWarp();

  part.eye_depth_near = std::numeric_limits<double>::infinity();
  part.eye_depth_far = -part.eye_depth_near;
  for (const Vec3& v : verts) {
    part.eye_depth_near = std::min(part.eye_depth_near, eye_depth(view, v));
    part.eye_depth_far = std::max(part.eye_depth_far, eye_depth(view, v));
  }
  part.eye_depth_near = std::max(part.eye_depth_near, view.near);
  return part;
}

// Eqs. 66-68 for a directional light on the light image plane perpendicular to the light
// (n_l / d_l = 1, cos(phi_l) = 1): delta_b = (W_e / W_l) (d_e / n_e) cos(theta) (Eq. 47), so
// with W_e = 2 n_e tan(theta)
//     delta_l / delta_b = (dx/ds) / (2 tan(theta) d_e) [/ cos(theta)]
// per direction, x the light-plane coordinate along s (resp. y along t). The maximum over the
// body is taken at its vertices: along each light ray delta_l is constant and d_e is linear, and
// for the uniform, perspective and log+perspective maps the ratio is linear-fractional
// (uniform, s, log t) or quadratic-over-linear (perspective t) in the world position, so its
// maximum over a convex body lies at a vertex.
void critical_resolution_factors(Partition& part, const View& view, double theta,
                                 bool include_cos_theta) {
  const double scale = 1.0 / (2.0 * std::tan(theta)) / (include_cos_theta ? std::cos(theta) : 1.0);
  double rs = 0, rt = 0;
  for (const Vec3& v : part.body.vertices()) {
    const MapJacobian j = part.jacobian(v);
    const double ds_dx = glm::dot(j.ds, part.frame.x);
    const double dt_dy = glm::dot(j.dt, part.frame.y);
    const double de = std::max(eye_depth(view, v), view.near);
    if (ds_dx > 0) rs = std::max(rs, scale / (ds_dx * de));
    if (dt_dy > 0) rt = std::max(rt, scale / (dt_dy * de));
  }
  part.R_s = rs;
  part.R_t = rt;
  part.S = rs * rt;
}

double gamma_of(const View& view, const Light& light) {
  const double c = std::clamp(glm::dot(view.forward, -glm::normalize(light.direction)), -1.0, 1.0);
  return std::acos(c);
}

struct AlgorithmSpec {
  std::string name;
  Parameterization kind;
  enum class Shaping { none, lispsm_sin, eq76_p, eq76_logp } shaping;
  int z_partitions = 1;  // k of ZPk; 1 = a single map over the body
};

const std::vector<AlgorithmSpec>& algorithm_table() {
  static const std::vector<AlgorithmSpec> table = {
      {"standard", Parameterization::uniform, AlgorithmSpec::Shaping::none},
      {"po", Parameterization::perspective, AlgorithmSpec::Shaping::lispsm_sin},
      {"p", Parameterization::perspective, AlgorithmSpec::Shaping::eq76_p},
      {"logp", Parameterization::log_perspective, AlgorithmSpec::Shaping::eq76_logp},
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
    case AlgorithmSpec::Shaping::none: break;
    case AlgorithmSpec::Shaping::lispsm_sin: k = k_lispsm_original(W, n_b, f_b, gamma); break;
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
    p.res_s = int(std::clamp(std::lround(rs), 1L, long(kMaxSide)));
    p.res_t = int(std::clamp(std::lround(budget / p.res_s), 1L, long(kMaxSide)));
  }
  plan.texels_total = texels_total;
}

ShadowPlan build_plan(const std::string& algorithm, const PlanInputs& in) {
  const auto& table = algorithm_table();
  const auto found = std::find_if(table.begin(), table.end(),
                                  [&](const AlgorithmSpec& a) { return a.name == algorithm; });
  std::optional<AlgorithmSpec> spec;
  if (found != table.end()) spec = *found;
  else spec = parse_z_partitioning(algorithm);
  if (!spec)
    throw InputError("unknown algorithm '" + algorithm + "' (implemented: " +
                     valid_names_message() + ")");
  if (in.light.kind != LightKind::directional)
    throw InputError("algorithm '" + algorithm +
                     "' covers directional lights only; point lights need face partitioning "
                     "(fp+p, fp+logp), which this build does not implement yet");
  in.view.validate();
  in.light.validate();

  ShadowPlan plan;
  plan.algorithm = algorithm;
  plan.includes_cos_theta = in.include_cos_theta;
  plan.gamma = gamma_of(in.view, in.light);
  plan.theta = analysis_theta(in.view);

  // The body: the view frustum, clipped to the scene bounds and the pseudo-near/far planes.
  const ConvexPolyhedron frustum = in.view.frustum();
  plan.frustum_volume = frustum.volume();
  ConvexPolyhedron body = frustum;
  if (in.clip_to_scene && !in.scene_bounds.empty()) {
    // Pad the bounds a little so geometry lying exactly on them (a ground plane) stays inside.
    Bounds3 padded = in.scene_bounds;
    const Vec3 pad(1e-6 * std::max(1.0, padded.diagonal()));
    padded.lo -= pad;
    padded.hi += pad;
    body = body.intersected(ConvexPolyhedron::box(padded));
  }
  if (in.pseudo_near)
    body = body.clipped(Plane::through(in.view.eye + *in.pseudo_near * in.view.forward, -in.view.forward));
  if (in.pseudo_far)
    body = body.clipped(Plane::through(in.view.eye + *in.pseudo_far * in.view.forward, in.view.forward));
  if (body.empty())
    throw InputError("the view frustum contains none of the scene: nothing to shadow "
                     "(check the camera position, direction and near/far planes)");
  plan.body_volume = body.volume();

  const LightFrame frame = LightFrame::directional(in.light.direction, in.view);
  // Only what the view contains: the body's own eye-depth range (at least the near plane).
  double n_b = std::numeric_limits<double>::infinity(), f_b = 0;
  for (const Vec3& v : body.vertices()) {
    n_b = std::min(n_b, eye_depth(in.view, v));
    f_b = std::max(f_b, eye_depth(in.view, v));
  }
  n_b = std::max(n_b, in.view.near);
  f_b = std::max(f_b, n_b * (1 + 1e-9));

  // Eqs. 77-78: split points with equal far/near ratio (a single map is k = 1).
  const int k_parts = spec->z_partitions;
  for (int i = 0; i < k_parts; ++i) {
    const double n_i = n_b * std::pow(f_b / n_b, double(i) / k_parts);
    const double f_i = i + 1 == k_parts ? f_b : n_b * std::pow(f_b / n_b, double(i + 1) / k_parts);
    ConvexPolyhedron slab = body;
    if (k_parts > 1) {
      if (i > 0) slab = slab.clipped(Plane::through(in.view.eye + n_i * in.view.forward, -in.view.forward));
      if (i + 1 < k_parts)
        slab = slab.clipped(Plane::through(in.view.eye + f_i * in.view.forward, in.view.forward));
    }
    if (slab.empty()) continue;  // the scene leaves this depth range empty: no map needed
    double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
    for (const Vec3& v : slab.vertices()) {
      y_min = std::min(y_min, glm::dot(v, frame.y));
      y_max = std::max(y_max, glm::dot(v, frame.y));
    }
    double eta = -1, k = 0;
    shape_warp(*spec, plan.gamma, plan.theta, n_i, f_i, y_max - y_min, eta, k);
    Partition part = fit_single_map(slab, spec->kind, k, eta, frame, in.view, in.scene_bounds);
    part.label = k_parts == 1 ? "frustum" : "z " + std::to_string(i + 1) + "/" + std::to_string(k_parts);
    part.select_far = f_i;
    critical_resolution_factors(part, in.view, plan.theta, in.include_cos_theta);
    plan.partitions.push_back(std::move(part));
  }
  if (plan.partitions.empty())
    throw InputError("the view frustum contains none of the scene: nothing to shadow");
  plan.storage_factor = 0;
  for (const Partition& p : plan.partitions) plan.storage_factor += p.S;
  allocate_resolution(plan, in.texels_total, in.alpha);
  return plan;
}

}  // namespace logpsm
