#include "logpsm/analysis/face.h"

#include "logpsm/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace logpsm::analysis {

const char* to_string(FaceId f) {
  switch (f) {
    case FaceId::near:
      return "near";
    case FaceId::far:
      return "far";
    case FaceId::left:
      return "left";
    case FaceId::right:
      return "right";
    case FaceId::bottom:
      return "bottom";
    case FaceId::top:
      return "top";
  }
  return "?";
}

FaceId parse_face(const std::string& name, const std::string& flag) {
  for (FaceId f : kAllFaces)
    if (name == to_string(f)) return f;
  throw InputError(flag + " '" + name + "' is not a face (near, far, left, right, bottom, top)");
}

View Frustum::view() const {
  View v;
  v.eye = eye;
  v.forward = forward;
  v.up = up;
  v.fov_y = 2 * theta;
  v.near = near;
  v.far = far;
  v.width = v.height = 512;  // square: theta_x = theta_y = theta
  return v;
}

Frustum Frustum::from(double fn, double fov_deg) {
  if (!(std::isfinite(fn) && fn > 1 && fn <= 1e12))
    throw InputError("--fn must be a far/near ratio in (1, 1e12], got " + std::to_string(fn));
  if (!(std::isfinite(fov_deg) && fov_deg > 0 && fov_deg < 180))
    throw InputError("--fov must be a field of view in (0, 180) degrees, got " +
                     std::to_string(fov_deg));
  Frustum f;
  f.near = 1;
  f.far = fn;
  f.theta = fov_deg * std::acos(-1.0) / 360.0;
  return f;
}

double Frustum::W_e() const {
  return 2 * near * std::tan(theta);
}

double FaceFrame::half_width(double y_) const {
  return end ? W_lx / 2 : std::max(0.0, y_) * (W_lx / 2) / y1;
}

FaceFrame face_frame(const Frustum& fr, FaceId id) {
  FaceFrame f;
  f.id = id;
  const double c = std::cos(fr.theta), s = std::sin(fr.theta), t = std::tan(fr.theta);
  const Vec3 F = fr.forward, U = fr.up, R = fr.right;
  if (id == FaceId::near || id == FaceId::far) {
    const double d = id == FaceId::near ? fr.near : fr.far;
    f.end = true;
    f.origin = fr.eye + d * F;
    f.x = R;
    f.y = U;
    f.z = id == FaceId::near ? -F : F;
    f.W_lx = f.W_ly = 2 * d * t;  // W = W_e d_e / n_e
    f.y0 = -d * t;
    f.y1 = d * t;
    return f;
  }
  f.end = false;
  f.origin = fr.eye;
  // Centre line directions and outward normals (the face contains the eye).
  switch (id) {
    case FaceId::bottom:
      f.y = c * F - s * U;
      f.x = R;
      f.z = -(s * F + c * U);
      break;
    case FaceId::top:
      f.y = c * F + s * U;
      f.x = R;
      f.z = -s * F + c * U;
      break;
    case FaceId::left:
      f.y = c * F - s * R;
      f.x = U;
      f.z = -(s * F + c * R);
      break;
    case FaceId::right:
      f.y = c * F + s * R;
      f.x = U;
      f.z = -s * F + c * R;
      break;
    default:
      break;
  }
  f.y0 = fr.near / c;
  f.y1 = fr.far / c;
  f.W_ly = f.y1 - f.y0;
  f.W_lx = 2 * f.y1 * s;  // x1(y1) - x0(y1), Eq. 56
  return f;
}

FaceLight FaceLight::from(const Light& l) {
  FaceLight fl;
  fl.directional = l.kind == LightKind::directional;
  if (fl.directional) fl.to_light = -glm::normalize(l.direction);
  fl.position = l.position;
  return fl;
}

namespace {

// Direction of the light ray arriving at face point p (from the light towards p).
Vec3 ray_at(const FaceLight& light, const Vec3& p) {
  return light.directional ? -light.to_light : p - light.position;
}

double cos_of_projection(double along, double normal) {
  const double h = std::hypot(along, normal);
  return h > 0 ? std::abs(normal) / h : 1.0;
}

}  // namespace

CosPhi cos_phi(const FaceFrame& f, const FaceLight& light, double x, double y) {
  // phi_lx depends on x only and phi_ly on y only (Eq. 53): project the ray at (x, 0) into the
  // x-z plane and the ray at (0, y) into the y-z plane. For an end face the reference points are
  // on its centre lines; for a side face (0, y) is on the centre line.
  const double y_ref = f.end ? 0.0 : f.y0;
  const Vec3 rx = ray_at(light, f.point(x, y_ref));
  const Vec3 ry = ray_at(light, f.point(0, y));
  CosPhi c;
  c.x = cos_of_projection(glm::dot(rx, f.x), glm::dot(rx, f.z));
  c.y = cos_of_projection(glm::dot(ry, f.y), glm::dot(ry, f.z));
  return c;
}

namespace {

double y_of_v(const FaceFrame& f, double v) {
  return f.y0 + (f.y1 - f.y0) * v;
}

// (d_e / n_e) cos(theta) at face coordinate y: the part of Eq. 47 besides W_e / W_l and cos(phi).
double depth_factor(const Frustum& fr, const FaceFrame& f, double y, bool with_cos_theta) {
  const double de = std::max(fr.eye_depth(f.point(0, y)), fr.near);
  return (de / fr.near) * (with_cos_theta ? std::cos(fr.theta) : 1.0);
}

}  // namespace

double inv_delta_b_t(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double v,
                     bool with_cos_theta) {
  const double y = y_of_v(f, v);
  const double cy = cos_phi(f, light, 0, y).y;
  // 1 / delta_b,t = W_ly cos(phi_ly) / (W_e (d_e / n_e) cos(theta))   (Eqs. 47, 54, 58)
  return f.W_ly * cy / (fr.W_e() * depth_factor(fr, f, y, with_cos_theta));
}

double inv_delta_b_s(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double u,
                     double v, bool with_cos_theta) {
  const double y = y_of_v(f, v);
  const double x = -f.W_lx / 2 + f.W_lx * u;
  const double cx = cos_phi(f, light, x, y).x;
  // 1 / delta_b,s = W_lx cos(phi_lx) / (W_e (d_e / n_e) cos(theta))   (Eqs. 47, 54, 57)
  return f.W_lx * cx / (fr.W_e() * depth_factor(fr, f, y, with_cos_theta));
}

namespace {

double simpson_step(const std::function<double(double)>& f, double a, double fa, double m,
                    double fm, double b, double fb, double whole, double tol, int depth) {
  const double lm = (a + m) / 2, rm = (m + b) / 2;
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6 * (fa + 4 * flm + fm);
  const double right = (b - m) / 6 * (fm + 4 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15 * tol) return left + right + delta / 15;
  return simpson_step(f, a, fa, lm, flm, m, fm, left, tol / 2, depth - 1) +
         simpson_step(f, m, fm, rm, frm, b, fb, right, tol / 2, depth - 1);
}

}  // namespace

double integrate(const std::function<double(double)>& f, double a, double b, double rel_tol) {
  if (!(b > a)) return 0.0;
  // A coarse first pass fixes the absolute tolerance; 16 panels keep peaked integrands (a point
  // light close to the face) from converging falsely on the first Simpson estimate.
  constexpr int kPanels = 16;
  double coarse = 0;
  std::vector<double> xs(2 * kPanels + 1), fs(2 * kPanels + 1);
  for (int i = 0; i <= 2 * kPanels; ++i) {
    xs[i] = a + (b - a) * i / (2.0 * kPanels);
    fs[i] = f(xs[i]);
  }
  for (int i = 0; i < kPanels; ++i)
    coarse += (xs[2 * i + 2] - xs[2 * i]) / 6 * (fs[2 * i] + 4 * fs[2 * i + 1] + fs[2 * i + 2]);
  const double tol = std::max(rel_tol * std::abs(coarse), std::numeric_limits<double>::min());
  double sum = 0;
  for (int i = 0; i < kPanels; ++i) {
    const double whole =
        (xs[2 * i + 2] - xs[2 * i]) / 6 * (fs[2 * i] + 4 * fs[2 * i + 1] + fs[2 * i + 2]);
    sum += simpson_step(f, xs[2 * i], fs[2 * i], xs[2 * i + 1], fs[2 * i + 1], xs[2 * i + 2],
                        fs[2 * i + 2], whole, tol / kPanels, 40);
  }
  return sum;
}

namespace {
constexpr double kRelTol = 1e-10;
}

double rho_b_t(const Frustum& fr, const FaceFrame& f, const FaceLight& light, bool with_cos_theta) {
  // Eq. 51 / 59 / 61: rho_b,t = int_0^1 dv / delta_b,t(v).
  return integrate([&](double v) { return inv_delta_b_t(fr, f, light, v, with_cos_theta); }, 0, 1,
                   kRelTol);
}

double rho_b_s(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double v,
               bool with_cos_theta) {
  // Eq. 60 with Eq. 65: the u range the face covers at this v.
  const double y = y_of_v(f, v);
  const double hw = f.half_width(y);
  const double u0 = (f.W_lx / 2 - hw) / f.W_lx, u1 = (f.W_lx / 2 + hw) / f.W_lx;
  return integrate([&](double u) { return inv_delta_b_s(fr, f, light, u, v, with_cos_theta); }, u0,
                   u1, kRelTol);
}

FaceBound face_bound(const Frustum& fr, FaceId id, const FaceLight& light, bool with_cos_theta) {
  const FaceFrame f = face_frame(fr, id);
  FaceBound b;
  b.face = id;
  b.R_t = rho_b_t(fr, f, light, with_cos_theta);
  // R_b,s = max_v rho_b,s(v): a coarse scan, then golden-section refinement around the best.
  constexpr int kScan = 16;
  int best = 0;
  double best_val = -1;
  std::array<double, kScan + 1> vals{};
  for (int i = 0; i <= kScan; ++i) {
    vals[i] = rho_b_s(fr, f, light, double(i) / kScan, with_cos_theta);
    if (vals[i] > best_val) best_val = vals[i], best = i;
  }
  const auto [mn, mx] = std::minmax_element(vals.begin(), vals.end());
  if (*mx - *mn <= 1e-12 * *mx) {  // flat (a directional light: rho_b,s does not depend on v)
    b.R_s = best_val;
    b.S = b.R_s * b.R_t;
    return b;
  }
  double lo = std::max(0, best - 1) / double(kScan), hi = std::min(kScan, best + 1) / double(kScan);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = hi - g * (hi - lo), c = lo + g * (hi - lo);
  double fa = rho_b_s(fr, f, light, a, with_cos_theta),
         fc = rho_b_s(fr, f, light, c, with_cos_theta);
  for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
    if (fa > fc) {
      hi = c, c = a, fc = fa, a = hi - g * (hi - lo), fa = rho_b_s(fr, f, light, a, with_cos_theta);
    } else {
      lo = a, a = c, fa = fc, c = lo + g * (hi - lo), fc = rho_b_s(fr, f, light, c, with_cos_theta);
    }
  }
  b.R_s = std::max({best_val, fa, fc});
  b.S = b.R_s * b.R_t;
  return b;
}

std::vector<FaceId> bound_faces(const Frustum& fr, const FaceLight& light) {
  // Eq. 46 with z_e = -forward.
  const Vec3 toward = light.directional ? light.to_light : light.position - fr.eye;
  // Directions are unit vectors (point lights: normalised), so 1e-12 separates "in the plane"
  // from rounding in the light direction (cos(90 deg) is 6e-17, not 0).
  constexpr double kEdgeOn = 1e-12;
  const double toward_len = glm::length(toward);
  const bool entry = toward_len > 0 && glm::dot(-fr.forward, toward) / toward_len > kEdgeOn;
  std::vector<FaceId> out;
  for (FaceId id : kAllFaces) {
    const FaceFrame f = face_frame(fr, id);
    // Which side of the face's plane the light is on: > 0 outside (the face is an entry face for
    // the light's rays), < 0 inside (an exit face).
    double side;
    if (light.directional) {
      side = glm::dot(f.z, glm::normalize(light.to_light));
    } else {
      const Vec3 d = light.position - f.origin;
      const double len = glm::length(d);
      side = len > 0 ? glm::dot(f.z, d) / len : 0.0;
    }
    if (std::abs(side) <= kEdgeOn) continue;  // edge-on
    if ((side > 0) == entry) out.push_back(id);
  }
  return out;
}

Bound error_bound(const Frustum& fr, const FaceLight& light, bool with_cos_theta) {
  Bound b;
  for (FaceId id : bound_faces(fr, light)) {
    FaceBound fb = face_bound(fr, id, light, with_cos_theta);
    if (!(fb.S > 0)) continue;
    b.S += fb.S;
    ++b.maps;
    b.faces.push_back(fb);
  }
  return b;
}

}  // namespace logpsm::analysis
