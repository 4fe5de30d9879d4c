// Face partitioning (Sec. 6.1.3 after Kozlov's perspective-warped cube maps, and Sec. 6.5).
//
// The paper builds the partitions in the camera's post-perspective space: transform the light,
// take the exit faces of the unit cube relative to it (inverting the depth order when the light's
// w is negative, Fig. 6), hull(light, face) intersected with the cube, back to world space. The
// same sets are built here directly in world space, which needs no special case for w <= 0:
// when the light is in front of the eye plane the post-perspective exit faces are the world exit
// faces of the view frustum, when it is behind they are the world entry faces (exactly the
// choice of Eq. 46), and hull(light, face) intersected with the frustum is the frustum clipped by
// the planes through the light and the face's edges (for a directional light: the planes
// containing the light direction). So each partition is the set of points whose light ray leaves
// (or enters) the frustum through that face.
//
// Parameterization per partition: end faces (near, far) uniform; side faces perspective (+P,
// the LiSPSM parameter a = sqrt(y0 y1)) or log+perspective (+LogP, a = 0, Eq. 75), with the
// centre of projection at the eye, where the face's side edges meet. FP fits the map on the
// face's own plane (the parameterization "affixed to the face"; Sec. 4.3 chooses the light image
// plane to coincide with the face); FPc and FPcs (directional lights only, as in the paper) fit
// it on the plane perpendicular to the light with its axis along the bisector of the face's side
// edges as the light sees them; FPcs splits a face at that bisector when the angle tau between
// the side edges exceeds tau_0, easing into the halves' own bisectors over [tau_0, tau_1].
#include "logpsm/core/error.h"
#include "param/plan_detail.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace logpsm {

int FaceSelection::select(const Vec3& world) const {
  Vec3 dir;
  if (light.kind == LightKind::directional)
    dir = exit_faces ? light.direction : -light.direction;
  else
    dir = exit_faces ? world - light.position : light.position - world;
  double best_t = std::numeric_limits<double>::infinity();
  int best = -1;
  for (size_t f = 0; f < faces.size(); ++f) {
    const double denom = glm::dot(faces[f].plane.n, dir);
    if (!(denom > 0)) continue;
    const double t = -faces[f].plane.signed_distance(world) / denom;
    if (t < best_t) {
      best_t = t;
      best = int(f);
    }
  }
  if (best < 0) return -1;
  const Face& face = faces[size_t(best)];
  if (face.split && face.split->signed_distance(world) > 0) return face.partition_positive;
  return face.partition_negative;
}

namespace detail {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// FPcs thresholds on the angle between a face's side edges seen from the light. The paper asks
// for tau_0 > 90 degrees (so that no face is split twice) and gives no values; these are ours.
constexpr double kTau0 = 100.0 * kDeg;
constexpr double kTau1 = 120.0 * kDeg;

struct FrustumFace {
  const char* name;
  int corner[4];
  bool end;
};
// Corner order of View::frustum_corners: near bl, br, tr, tl, then far bl, br, tr, tl.
constexpr FrustumFace kFaces[6] = {
    {"near", {0, 1, 2, 3}, true},   {"far", {4, 5, 6, 7}, true},  {"bottom", {0, 1, 5, 4}, false},
    {"right", {1, 2, 6, 5}, false}, {"top", {2, 3, 7, 6}, false}, {"left", {3, 0, 4, 7}, false},
};

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Warp strength of a side face's map: the centre of projection at y_c on the image plane
// (the eye), the body spanning [y_min, y_max]: a = 0 for LogP, a = sqrt(y0 y1) for P, measured
// from the centre (Sec. 5.2, 5.3), so n' = (y_min - y_c) + a and k = W / n'.
double side_face_k(Parameterization kind, double y_min, double y_max, double y_c) {
  const double y0 = y_min - y_c, y1 = y_max - y_c;
  if (!(y0 > 1e-12 * std::max(1.0, std::abs(y1))) || !(y1 > y0)) return 0.0;
  const double a = kind == Parameterization::perspective ? std::sqrt(y0 * y1) : 0.0;
  return (y1 - y0) / (y0 + a);
}

}  // namespace

void build_face_partitions(ShadowPlan& plan, const PlanInputs& in, const ConvexPolyhedron& body,
                           int variant, Parameterization kind, const ReceiverFit* fit) {
  const View& view = in.view;
  const Light& light = in.light;
  const bool directional = light.kind == LightKind::directional;
  if (!directional && variant != 0)
    throw InputError("algorithm '" + plan.algorithm +
                     "': coordinate-frame adjustment and face splitting are defined for "
                     "directional lights only (Sec. 6.5); use fp+p or fp+logp for point lights");
  const Vec3 D = directional ? glm::normalize(light.direction) : Vec3(0.0);
  const auto corners = view.frustum_corners();
  Vec3 centre(0.0);
  for (const Vec3& c : corners) centre += c / 8.0;

  const bool in_front = directional ? glm::dot(view.forward, -D) > 0
                                    : glm::dot(view.forward, light.position - view.eye) > 0;
  FaceSelection selection;
  selection.light = light;
  selection.exit_faces = in_front;
  // A partition is kept unless it is degenerate in its own scale (volume below 1e-9 of its
  // bounding box's): the near face's partition is tiny next to the frustum at f/n = 1000 (about
  // 1e-9 of its volume) but holds every visible point next to the near plane.
  auto degenerate = [](const ConvexPolyhedron& b) {
    if (b.empty()) return true;
    const double d = b.bounds().diagonal();
    return !(b.volume() > 1e-9 * d * d * d);
  };

  // Fitted to receivers, a partition's body shrinks to the receivers it serves (fit_to_receivers)
  // before its map is fitted; one serving none is left out, as an empty one is.
  auto add_partition = [&](Partition part, const std::string& label, const FitTargets* targets) {
    part.label = label;
    critical_resolution_factors(part, view, plan.theta, in.include_cos_theta, targets);
    plan.partitions.push_back(std::move(part));
    return int(plan.partitions.size()) - 1;
  };
  FitTargets targets;
  const FitTargets* fitted = fit ? &targets : nullptr;

  for (const FrustumFace& ff : kFaces) {
    const Vec3 a = corners[size_t(ff.corner[0])], b = corners[size_t(ff.corner[1])],
               c = corners[size_t(ff.corner[2])], d = corners[size_t(ff.corner[3])];
    const Vec3 face_centre = (a + b + c + d) / 4.0;
    Vec3 n = glm::normalize(glm::cross(b - a, d - a));
    if (glm::dot(n, face_centre - centre) < 0) n = -n;
    const Plane face_plane = Plane::through(face_centre, n);
    // Which side of the face the light is on: > 0 means its rays leave the frustum here.
    const double side = directional ? glm::dot(n, D) : glm::dot(n, face_centre - light.position);
    const double scale = directional ? 1.0 : glm::length(face_centre - light.position);
    // A face within 1e-6 radians of edge-on to the light is left out: its partition would be a
    // sliver made of rounding error (at gamma = theta exactly a side face is edge-on).
    if (in_front ? !(side > 1e-6 * scale) : !(side < -1e-6 * scale)) continue;

    // hull(light, face) intersected with the body: clip by the planes through the light and
    // each of the face's edges, keeping the side the face lies on.
    ConvexPolyhedron part_body = body;
    const Vec3 quad[4] = {a, b, c, d};
    for (int e = 0; e < 4 && !part_body.empty(); ++e) {
      const Vec3& p = quad[e];
      const Vec3& q = quad[(e + 1) % 4];
      Vec3 m = directional ? glm::cross(q - p, D) : glm::cross(q - p, light.position - p);
      if (!(glm::length(m) > 1e-12 * glm::length(q - p))) continue;
      if (glm::dot(m, face_centre - p) > 0) m = -m;
      part_body = part_body.clipped(Plane::through(p, m));
    }
    Vec3 z_away = directional ? D : (side > 0 ? n : -n);  // the face's normal, away from the light
    if (!directional && !part_body.empty()) {
      // Surfaces closer to a point light than 1% of its distance to the face plane are left
      // out of the map (the unshadowed region near the light that Sec. 6.1 describes): there
      // the central projection's depth and coordinates blow up.
      const double dist = std::abs(face_plane.signed_distance(light.position));
      part_body = part_body.clipped(Plane::through(light.position + 0.01 * dist * z_away, -z_away));
    }
    if (degenerate(part_body)) continue;

    FaceSelection::Face sel;
    sel.plane = face_plane;
    sel.name = ff.name;

    if (ff.end) {
      // End faces: uniform (Sec. 6.1.3), affixed to the face (the camera's right and up span
      // it), so the map's rectangle is the face's own and does not turn with the light.
      Vec3 ex = view.right(), ey = glm::normalize(glm::cross(ex, view.forward));
      if (glm::dot(glm::cross(ex, ey), z_away) < 0) ex = -ex;
      const LightProjection proj = LightProjection::onto_plane(face_centre, ex, ey, light);
      if (!fit_to_receivers(fit, ff.name, view, proj, part_body, targets)) continue;
      Partition part =
          fit_single_map(part_body, Parameterization::uniform, 0.0, -1.0, proj, 0.0, view, fitted);
      sel.partition_negative = sel.partition_positive =
          add_partition(std::move(part), ff.name, fitted);
      selection.faces.push_back(sel);
      continue;
    }

    // Side faces. The face's far edge midpoint gives its centre line from the eye (Fig. 5).
    Vec3 far_mid(0.0);
    Vec3 far_corners[2];
    int nf = 0;
    for (int k = 0; k < 4; ++k)
      if (ff.corner[k] >= 4) far_corners[nf++] = corners[size_t(ff.corner[k])];
    far_mid = 0.5 * (far_corners[0] + far_corners[1]);
    const Vec3 eye = view.eye;

    if (variant == 0) {
      // FP: on the face's plane, y along its centre line, origin (and centre of projection) at
      // the eye.
      const Vec3 ey = glm::normalize(far_mid - eye);
      Vec3 ex = glm::normalize(glm::cross(ey, n));
      if (glm::dot(glm::cross(ex, ey), z_away) < 0) ex = -ex;
      const LightProjection proj = LightProjection::onto_plane(eye, ex, ey, light);
      if (!fit_to_receivers(fit, ff.name, view, proj, part_body, targets)) continue;
      double y_min, y_max;
      y_range(part_body, proj, y_min, y_max, fitted);
      const double k = side_face_k(kind, y_min, y_max, 0.0);
      Partition part =
          fit_single_map(part_body, kind, k, kind == Parameterization::log_perspective ? 1.0 : 0.0,
                         proj, 0.0, view, fitted);
      sel.partition_negative = sel.partition_positive =
          add_partition(std::move(part), ff.name, fitted);
      selection.faces.push_back(sel);
      continue;
    }

    // FPc / FPcs: the plane perpendicular to the light; the axis along the bisector of the side
    // edges as the light sees them, the centre of projection at the eye's image.
    auto project = [&](const Vec3& v) { return v - glm::dot(v, D) * D; };
    const Vec3 p1 = project(far_corners[0] - eye), p2 = project(far_corners[1] - eye);
    const double l1 = glm::length(p1), l2 = glm::length(p2);
    Vec3 bis = l1 > 0 && l2 > 0 ? p1 / l1 + p2 / l2 : Vec3(0.0);
    if (!(glm::length(bis) > 1e-9))
      bis = project(far_mid - eye);             // edges opposite: use the centre line
    if (!(glm::length(bis) > 1e-12)) continue;  // face seen exactly edge-on
    bis = glm::normalize(bis);
    const double tau =
        l1 > 0 && l2 > 0 ? std::acos(std::clamp(glm::dot(p1 / l1, p2 / l2), -1.0, 1.0)) : 0.0;
    // The map of `half` with its axis along `axis`, added as partition `label`; -1 when a fit to
    // receivers leaves it out.
    auto add_with_axis = [&](ConvexPolyhedron half, const Vec3& axis, const std::string& label) {
      LightFrame frame;
      frame.z = D;
      frame.y = glm::normalize(axis);
      frame.x = glm::normalize(glm::cross(frame.y, frame.z));
      const LightProjection proj = LightProjection::orthographic(frame, light);
      if (!fit_to_receivers(fit, label, view, proj, half, targets)) return -1;
      double y_min, y_max;
      y_range(half, proj, y_min, y_max, fitted);
      const double k = side_face_k(kind, y_min, y_max, glm::dot(eye, frame.y));
      return add_partition(
          fit_single_map(half, kind, k, kind == Parameterization::log_perspective ? 1.0 : 0.0, proj,
                         glm::dot(eye, frame.x), view, fitted),
          label, fitted);
    };
    if (variant == 1 || tau <= kTau0) {
      const int id = add_with_axis(part_body, bis, ff.name);
      if (id < 0) continue;
      sel.partition_negative = sel.partition_positive = id;
      selection.faces.push_back(sel);
      continue;
    }
    // FPcs: split at the bisector (the plane through the eye containing the light direction and
    // the bisector); each half's axis eases from the bisector to the half's own bisector.
    const Vec3 m = glm::normalize(glm::cross(D, bis));
    const Plane split = Plane::through(eye, m);
    const double lambda = smoothstep((tau - kTau0) / (kTau1 - kTau0));
    const ConvexPolyhedron halves[2] = {part_body.clipped(split),
                                        part_body.clipped(Plane{-split.n, -split.d})};
    const Vec3 edges[2] = {glm::dot(p1, m) <= 0 ? p1 / l1 : p2 / l2,
                           glm::dot(p1, m) <= 0 ? p2 / l2 : p1 / l1};
    int ids[2] = {-1, -1};
    for (int h = 0; h < 2; ++h) {
      if (degenerate(halves[h])) continue;
      const Vec3 own = glm::normalize(bis + edges[h]);
      const Vec3 axis = (1 - lambda) * bis + lambda * own;
      ids[h] = add_with_axis(halves[h], axis, std::string(ff.name) + (h == 0 ? " a" : " b"));
    }
    sel.split = split;
    sel.partition_negative = ids[0] >= 0 ? ids[0] : ids[1];
    sel.partition_positive = ids[1] >= 0 ? ids[1] : ids[0];
    if (sel.partition_negative >= 0) selection.faces.push_back(sel);
  }
  plan.faces = std::move(selection);
}

}  // namespace detail
}  // namespace logpsm
