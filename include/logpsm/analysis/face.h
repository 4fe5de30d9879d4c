#pragma once
// Spacing distributions on the faces of the view frustum and the error-bound parameterization
// F_b of Section 4 (Eqs. 46-65; Appendix Eqs. 86-88), evaluated numerically.
//
// Every face carries the coordinate system of Fig. 5:
//   end faces (near, far): origin at the face centre, x along the view's right, y along its up,
//     z the outward normal; the face is x, y in [-W/2, W/2] with W = W_e d_e / n_e;
//   side faces (left, right, bottom, top): origin at the eye, y along the face's centre line
//     (from the eye through the middle of its near and far edges), z the outward normal, x across
//     the face; the face is y in [y0, y1] = [n_e, f_e] / cos(theta), |x| <= x1(y) = y sin(theta)
//     (Eq. 56 with W_e = 2 n_e tan(theta)).
// The light image plane coincides with the face (Sec. 4.3), so n_l / d_l = 1 and Eq. 47 per
// direction reads
//     delta_b,t(v)   = (W_e / W_ly) (d_e / n_e) cos(theta) / cos(phi_ly)         (Eqs. 54, 58)
//     delta_b,s(u,v) = (W_e / W_lx) (d_e / n_e) cos(theta) / cos(phi_lx)         (Eqs. 54, 57)
// with W_ly = y1 - y0, W_lx the face's widest extent in x, phi_lx (phi_ly) the angle between the
// face normal and the light ray projected into the face's x-z (y-z) plane. The frustum is square
// (theta the half field of view in both directions), as the paper's analysis assumes.
#include "logpsm/core/geometry.h"
#include "logpsm/scene/scene.h"

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::analysis {

enum class FaceId { near, far, left, right, bottom, top };
inline constexpr std::array<FaceId, 6> kAllFaces = {FaceId::near,  FaceId::far,    FaceId::left,
                                                    FaceId::right, FaceId::bottom, FaceId::top};
const char* to_string(FaceId f);
// "near" -> FaceId::near; InputError naming `flag` otherwise.
FaceId parse_face(const std::string& name, const std::string& flag);

// The paper's symmetric view frustum: eye, orthonormal forward/up/right, near n_e, far f_e and
// half field of view theta (the same horizontally and vertically).
struct Frustum {
  Vec3 eye{0, 0, 0}, forward{0, 0, -1}, up{0, 1, 0}, right{1, 0, 0};
  double near = 1, far = 1000, theta = 0.5235987755982988;
  // A square View with these parameters (what build_plan is given).
  View view() const;
  static Frustum from(double fn, double fov_deg);  // n_e = 1, f_e = fn
  double eye_depth(const Vec3& p) const { return glm::dot(p - eye, forward); }
  double W_e() const;  // 2 n_e tan(theta): the image plane's width at the near distance
};

struct FaceFrame {
  FaceId id = FaceId::near;
  bool end = true;        // near or far face
  Vec3 origin;            // face centre (end) or the eye (side)
  Vec3 x, y, z;           // z: outward normal
  double y0 = 0, y1 = 0;  // extent along y (end: -W/2..W/2; side: n_e/cos, f_e/cos)
  double W_lx = 0, W_ly = 0;
  // Lateral half-width of the face at coordinate y (end faces: constant W/2).
  double half_width(double y) const;
  Vec3 point(double x_, double y_) const { return origin + x_ * x + y_ * y; }
};
FaceFrame face_frame(const Frustum& fr, FaceId id);

// A light for the face analysis: directional (to_light, unit, from the scene towards the light)
// or a point light at `position`.
struct FaceLight {
  bool directional = true;
  Vec3 to_light{0, 1, 0};
  Vec3 position{0, 0, 0};
  static FaceLight from(const Light& l);
};

// Eq. 46: the faces delta_b is taken on. z_e = -forward; with l-hat the direction towards a
// directional light (or l - e for a point light): z_e . l-hat > 0 (light behind the eye) selects
// the faces where the light's rays enter the frustum, otherwise the faces where they leave it
// (at 0 both give the same B; the exit faces are taken; |z_e . l-hat| <= 1e-12 counts as 0, as
// rounding leaves cos(90 deg) at 6e-17). Faces seen edge-on (|normal . l-hat| <= 1e-12, the light
// in their plane) are left out: their share of the light image plane is empty.
std::vector<FaceId> bound_faces(const Frustum& fr, const FaceLight& light);

// cos(phi_lx) and cos(phi_ly) at face coordinates (x, y) (Eq. 53 and its x analogue). For a
// directional light both are constant. A projection of zero length (light exactly along the other
// axis) gives 1 (the factor is then irrelevant: the other direction's cosine is 0).
struct CosPhi {
  double x = 1, y = 1;
};
CosPhi cos_phi(const FaceFrame& f, const FaceLight& light, double x, double y);

// Eq. 47 per direction on the face (see the header comment). `with_cos_theta` = false drops the
// cos(theta) factor of Eq. 47, as Table IV does (then every R is cos(theta) times smaller and
// every S cos^2(theta) times smaller). The reciprocal forms are what the integrals use: they stay
// finite when cos(phi_l) = 0 (delta_b itself is then infinite; the *_clamped forms floor
// cos(phi_l) at 1e-12 for output).
double inv_delta_b_t(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double v,
                     bool with_cos_theta);
double inv_delta_b_s(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double u,
                     double v, bool with_cos_theta);

// The F_b normalisation constants (Eqs. 51, 59-61) by adaptive Simpson quadrature of
// 1/delta_b (relative tolerance 1e-10):
//   rho_b,t     = int_0^1 dv / delta_b,t(v)
//   rho_b,s(v)  = int_{u0(v)}^{u1(v)} du / delta_b,s(u, v)       (Eq. 65 for side faces)
// and, since F_b makes delta_l = rho_b delta_b, R_b = rho_b (Eq. 67); R_b,s = max_v rho_b,s(v)
// (Appendix, after Eq. 85), the maximum taken over 17 equally spaced v in [0, 1] and refined by
// golden-section search around the best one (skipped when the scan is flat to 1e-12).
struct FaceBound {
  FaceId face = FaceId::near;
  double R_s = 0, R_t = 0, S = 0;
};
double rho_b_t(const Frustum& fr, const FaceFrame& f, const FaceLight& light, bool with_cos_theta);
double rho_b_s(const Frustum& fr, const FaceFrame& f, const FaceLight& light, double v,
               bool with_cos_theta);
FaceBound face_bound(const Frustum& fr, FaceId id, const FaceLight& light, bool with_cos_theta);

// The error-bound parameterization over the whole frustum: one F_b map per face of Eq. 46,
// S = sum of R_b,s R_b,t over those faces.
struct Bound {
  std::vector<FaceBound> faces;
  double S = 0;
  int maps = 0;  // faces with S > 0
};
Bound error_bound(const Frustum& fr, const FaceLight& light, bool with_cos_theta);

// Adaptive Simpson quadrature of f over [a, b] to relative tolerance `rel_tol` (public for tests).
double integrate(const std::function<double(double)>& f, double a, double b, double rel_tol);

}  // namespace logpsm::analysis
