// The error-bound parameterization's numerical delta_b integration against the Appendix's closed
// forms (Lloyd et al. 2008, Eqs. 62, 86-88, 92-94, 98-102).
#include "logpsm/analysis/face.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace logpsm::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A directional light straight along the face's normal (cos(phi_l) = 1 everywhere: the position
// at which R_b reaches its maximum, Appendix before Eq. 86).
FaceLight over_face(const FaceFrame& f) {
  FaceLight l;
  l.to_light = f.z;
  return l;
}

struct Case {
  double fn, theta_deg;
};
const Case kCases[] = {{1000, 30}, {16, 30}, {1024, 45}, {1e5, 20}, {1.5, 60}};

// Eqs. 86-88 (cos(theta) kept, as the Appendix writes them).
TEST(FaceBound, AppendixClosedFormsForALightOverTheFace) {
  for (const Case& c : kCases) {
    Frustum fr = Frustum::from(c.fn, 2 * c.theta_deg);
    const double th = c.theta_deg * kDeg;
    for (FaceId id : kAllFaces) {
      const FaceFrame f = face_frame(fr, id);
      const FaceBound b = face_bound(fr, id, over_face(f), true);
      SCOPED_TRACE(std::string(to_string(id)) + " f/n " + std::to_string(c.fn) + " theta " +
                   std::to_string(c.theta_deg));
      if (f.end) {
        EXPECT_NEAR(b.R_t, 1 / std::cos(th), 1e-9);  // Eq. 86
        EXPECT_NEAR(b.R_s, 1 / std::cos(th), 1e-9);  // Eq. 86 with x for y (Sec. 4.3.1)
      } else {
        EXPECT_NEAR(b.R_s, 1 / std::cos(th), 1e-9);            // Eq. 87
        const double r88 = std::log(c.fn) / std::sin(2 * th);  // Eq. 88
        EXPECT_NEAR(b.R_t, r88, 1e-8 * r88);
        // Eq. 88's first form: y0 log(y1 / y0) / (W_e cos(theta)).
        EXPECT_NEAR(b.R_t, f.y0 * std::log(f.y1 / f.y0) / (fr.W_e() * std::cos(th)), 1e-8 * r88);
      }
    }
  }
}

// Without the cos(theta) of Eq. 47 (Table IV's convention) every R_b is cos(theta) times smaller.
TEST(FaceBound, DroppingCosThetaScalesByCosTheta) {
  Frustum fr = Frustum::from(1000, 60);
  const FaceFrame f = face_frame(fr, FaceId::bottom);
  const FaceBound with = face_bound(fr, FaceId::bottom, over_face(f), true);
  const FaceBound without = face_bound(fr, FaceId::bottom, over_face(f), false);
  EXPECT_NEAR(without.R_t, with.R_t * std::cos(fr.theta), 1e-9 * with.R_t);
  EXPECT_NEAR(without.R_s, with.R_s * std::cos(fr.theta), 1e-9);
}

// Max over v of M-tilde = delta_l / delta_b on a face for an analytic delta_l (normalised, Eqs.
// 89, 95, 96, 101), with the light over the face.
double max_ratio_t(const Frustum& fr, const FaceFrame& f,
                   double (*delta_l)(double y, double a, const FaceFrame&), double a) {
  double r = 0;
  const FaceLight l = over_face(f);
  for (int i = 0; i <= 4000; ++i) {
    const double v = i / 4000.0, y = f.y0 + (f.y1 - f.y0) * v;
    r = std::max(r, delta_l(y, a, f) * inv_delta_b_t(fr, f, l, v, true));
  }
  return r;
}
double max_ratio_s(const Frustum& fr, const FaceFrame& f,
                   double (*delta_l)(double y, double a, const FaceFrame&), double a) {
  double r = 0;
  const FaceLight l = over_face(f);
  for (int i = 0; i <= 400; ++i) {
    const double v = i / 400.0, y = f.y0 + (f.y1 - f.y0) * v;
    const double hw = f.half_width(y);
    for (int k = 0; k <= 8; ++k) {
      const double u = (f.W_lx / 2 - hw + 2 * hw * k / 8.0) / f.W_lx;
      r = std::max(r, delta_l(y, a, f) * inv_delta_b_s(fr, f, l, u, v, true));
    }
  }
  return r;
}
double uniform(double, double, const FaceFrame&) {
  return 1.0;
}  // Eq. 89
double persp_s(double y, double a, const FaceFrame& f) {
  return (y + a) / (f.y1 + a);
}  // Eq. 95
double persp_t(double y, double a, const FaceFrame& f) {  // Eq. 96
  return (y + a) * (y + a) / ((f.y0 + a) * (f.y1 + a));
}
double log_t(double y, double a, const FaceFrame& f) {  // Eq. 101
  return std::log((f.y1 + a) / (f.y0 + a)) * (y + a) / (f.y1 - f.y0);
}

TEST(FaceBound, UniformPerspectiveAndLogClosedForms) {
  for (const Case& c : kCases) {
    Frustum fr = Frustum::from(c.fn, 2 * c.theta_deg);
    const double th = c.theta_deg * kDeg, fn = c.fn, ct = std::cos(th), s2 = std::sin(2 * th);
    SCOPED_TRACE("f/n " + std::to_string(fn) + " theta " + std::to_string(c.theta_deg));
    const FaceFrame end = face_frame(fr, FaceId::far), side = face_frame(fr, FaceId::bottom);
    const double tol = 1e-6;
    // Eq. 92: uniform on an end face.
    EXPECT_NEAR(max_ratio_t(fr, end, uniform, 0), 1 / ct, tol / ct);
    // Eqs. 93, 94: uniform on a side face.
    EXPECT_NEAR(max_ratio_s(fr, side, uniform, 0), fn / ct, tol * fn / ct);
    EXPECT_NEAR(max_ratio_t(fr, side, uniform, 0), (fn - 1) / s2, tol * fn / s2);
    // Eq. 98: perspective s with a = 0.
    EXPECT_NEAR(max_ratio_s(fr, side, persp_s, 0), 1 / ct, tol / ct);
    // Eq. 99 (first form): R_p,t at a = sqrt(y0 y1) is y0 (y1 - y0) / (W_e sqrt(y0 y1) cos).
    // In terms of f/n that is (f/n - 1) / (sin(2 theta) sqrt(f/n)); the transcription's last
    // form carries one 1/cos(theta) more, which does not follow from its first form.
    const double a_l = std::sqrt(side.y0 * side.y1);
    const double r99 = side.y0 * (side.y1 - side.y0) / (fr.W_e() * a_l * ct);
    EXPECT_NEAR(r99, (fn - 1) / (s2 * std::sqrt(fn)), 1e-9 * r99);
    EXPECT_NEAR(max_ratio_t(fr, side, persp_t, a_l), r99, tol * r99);
    // Eq. 100 (first form): S_p = (y1 - y0) / (W_e cos^2(theta)) for a = sqrt(y0 y1) and a = 0.
    const double s100 = (side.y1 - side.y0) / (fr.W_e() * ct * ct);
    EXPECT_NEAR(max_ratio_s(fr, side, persp_s, a_l) * max_ratio_t(fr, side, persp_t, a_l), s100,
                1e-5 * s100);
    EXPECT_NEAR(max_ratio_s(fr, side, persp_s, 0) * max_ratio_t(fr, side, persp_t, 0), s100,
                1e-5 * s100);
    // Eq. 102: logarithmic t with a = 0 equals the bound's R_b,t (Eq. 88).
    const double r102 = std::log(fn) / s2;
    EXPECT_NEAR(max_ratio_t(fr, side, log_t, 0), r102, tol * r102);
    EXPECT_NEAR(face_bound(fr, FaceId::bottom, over_face(side), true).R_t, r102, 1e-8 * r102);
  }
}

// Eq. 62: for a point light, rho_b,t on an end face is C l_z [asinh((y1 - l_y)/l_z) -
// asinh((y0 - l_y)/l_z)] with C = 1 / ((y1 - y0) cos(theta)).
TEST(FaceBound, EndFacePointLightMatchesEq62) {
  Frustum fr = Frustum::from(1000, 90);
  const FaceFrame f = face_frame(fr, FaceId::far);
  const double W = f.y1 - f.y0;
  for (double sigma : {0.1, 0.2, 0.5, 1.0})
    for (double ly : {0.0, 0.3 * W, -0.8 * W}) {
      FaceLight l;
      l.directional = false;
      const double lz = sigma * W;
      l.position = f.point(0, ly) + lz * f.z;  // outside the far face, above its centre line
      const double C = 1 / (W * std::cos(fr.theta));
      const double expect = C * lz * (std::asinh((f.y1 - ly) / lz) - std::asinh((f.y0 - ly) / lz));
      EXPECT_NEAR(rho_b_t(fr, f, l, true), expect, 1e-8 * expect) << sigma << " " << ly;
    }
}

// Eq. 46: a light straight ahead (gamma = 0) selects the near face and the four side faces (exit
// faces); a light behind the eye selects the entry faces, which are the same set; an overhead
// light one side face.
TEST(FaceBound, FaceSelection) {
  Frustum fr = Frustum::from(1000, 60);
  FaceLight ahead;
  ahead.to_light = fr.forward;  // the light is in front of the eye, shining at it
  EXPECT_EQ(bound_faces(fr, ahead).size(), 5u);
  FaceLight behind;
  behind.to_light = -fr.forward;
  EXPECT_EQ(bound_faces(fr, behind).size(), 5u);
  FaceLight overhead;
  overhead.to_light = fr.up;
  const auto sel = bound_faces(fr, overhead);
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0], FaceId::bottom);
}

TEST(FaceBound, IntegrateIsAccurate) {
  EXPECT_NEAR(integrate([](double x) { return 1 / x; }, 1, 1e5, 1e-12), std::log(1e5), 1e-9);
  EXPECT_NEAR(integrate([](double x) { return std::sin(x); }, 0, std::numbers::pi, 1e-12), 2,
              1e-10);
  EXPECT_EQ(integrate([](double) { return 1.0; }, 1, 1, 1e-12), 0.0);
}

}  // namespace
}  // namespace logpsm::analysis
