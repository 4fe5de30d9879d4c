#include "logpsm/param/plan.h"

#include "logpsm/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

View paper_view(double fn = 1000.0) {
  View v;
  v.eye = {0, 0, 0};
  v.forward = {0, 0, -1};
  v.up = {0, 1, 0};
  v.fov_y = 60 * kDeg;
  v.near = 1.0;
  v.far = fn;
  v.width = v.height = 512;
  return v;
}

// A directional light at angle gamma to the view direction, in the view's vertical plane.
Light light_at_gamma(const View& v, double gamma) {
  Light l;
  const Vec3 to_light = std::cos(gamma) * v.forward + std::sin(gamma) * v.up;
  l.direction = -to_light;
  return l;
}

PlanInputs analytic_inputs(double gamma, double fn = 1000.0) {
  PlanInputs in;
  in.view = paper_view(fn);
  in.light = light_at_gamma(in.view, gamma);
  in.clip_to_scene = false;  // the whole frustum, as in the paper's analysis
  return in;
}

// Overhead light (gamma = 90): the closed forms of the Appendix without the cos(theta) factors,
// as Table IV counts them (theta = 30 deg, f/n = 1000, so 2 tan(theta) = 1.1547):
//   uniform:  R_s = f/n (Eq. 93), R_t = (f/n - 1) / (2 tan theta) (Eq. 94)  -> S = 8.65e5
//   P:        S = (f/n - 1) / (2 tan theta) (Eq. 100)                        -> 865
//   LogP:     R_s = 1 (Eq. 98 with a = 0), R_t = log(f/n) / (2 tan theta) (Eq. 88) -> 5.98
TEST(ShadowPlan, OverheadStorageFactorsMatchAppendixClosedForms) {
  const double fn = 1000.0, two_tan = 2 * std::tan(30 * kDeg);
  const PlanInputs in = analytic_inputs(90 * kDeg, fn);

  const ShadowPlan standard = build_plan("standard", in);
  ASSERT_EQ(standard.partitions.size(), 1u);
  EXPECT_NEAR(standard.partitions[0].R_s, fn, 1e-9 * fn);
  EXPECT_NEAR(standard.partitions[0].R_t, (fn - 1) / two_tan, 1e-9 * fn);
  EXPECT_NEAR(standard.storage_factor, fn * (fn - 1) / two_tan, 1e-6 * fn * fn);

  const ShadowPlan p = build_plan("p", in);
  EXPECT_NEAR(p.storage_factor, (fn - 1) / two_tan, 1e-6 * fn);
  EXPECT_NEAR(p.partitions[0].eta, 0.0, 1e-12);  // Eq. 76 with eta_c = 0 above gamma_c

  const ShadowPlan logp = build_plan("logp", in);
  EXPECT_NEAR(logp.partitions[0].R_s, 1.0, 1e-9);
  EXPECT_NEAR(logp.partitions[0].R_t, std::log(fn) / two_tan, 1e-9);
  EXPECT_NEAR(logp.storage_factor, std::log(fn) / two_tan, 1e-9);
  EXPECT_TRUE(logp.partitions[0].logarithmic());

  // Po at gamma = 90 is LiSPSM's n' = n + sqrt(n f), i.e. eta = 0 of Eq. 117: same as P.
  EXPECT_NEAR(build_plan("po", in).storage_factor, p.storage_factor, 1e-6 * p.storage_factor);
}

TEST(ShadowPlan, CosThetaFactorIsOptional) {
  PlanInputs in = analytic_inputs(90 * kDeg);
  const double without = build_plan("logp", in).storage_factor;
  in.include_cos_theta = true;
  const ShadowPlan with = build_plan("logp", in);
  EXPECT_TRUE(with.includes_cos_theta);
  const double c = std::cos(30 * kDeg);
  EXPECT_NEAR(with.storage_factor, without / (c * c), 1e-9 * without);
}

// Every body vertex maps into the unit square in (s, t) and depth [0, 1]; the body's near side
// (towards the eye) maps to t = 0.
TEST(ShadowPlan, BodyMapsIntoUnitSquare) {
  for (const char* algo : {"standard", "po", "p", "logp"}) {
    for (double gamma : {5.0, 25.0, 45.0, 90.0, 135.0, 170.0}) {
      const ShadowPlan plan = build_plan(algo, analytic_inputs(gamma * kDeg));
      const Partition& part = plan.partitions[0];
      double t_min = 1, t_max = 0, s_min = 1, s_max = 0;
      for (const Vec3& v : part.body.vertices()) {
        const MapPoint m = part.map(v);
        ASSERT_TRUE(m.in_front);
        EXPECT_GE(m.s, -1e-9);
        EXPECT_LE(m.s, 1 + 1e-9);
        EXPECT_GE(m.t, -1e-9);
        EXPECT_LE(m.t, 1 + 1e-9);
        EXPECT_GE(m.z, -1e-9);
        EXPECT_LE(m.z, 1 + 1e-9);
        t_min = std::min(t_min, m.t), t_max = std::max(t_max, m.t);
        s_min = std::min(s_min, m.s), s_max = std::max(s_max, m.s);
      }
      // Tight fit: the extremes are reached.
      EXPECT_NEAR(t_min, 0, 1e-9) << algo << " " << gamma;
      EXPECT_NEAR(t_max, 1, 1e-9) << algo << " " << gamma;
      EXPECT_NEAR(s_min, 0, 1e-9) << algo << " " << gamma;
      EXPECT_NEAR(s_max, 1, 1e-9) << algo << " " << gamma;
      EXPECT_NEAR(part.map(plan.partitions[0].body.vertices()[0]).t,
                  part.warp.t_of_p(part.map(plan.partitions[0].body.vertices()[0]).p), 1e-15);
    }
  }
}

TEST(ShadowPlan, JacobianMatchesFiniteDifferences) {
  const ShadowPlan plan = build_plan("logp", analytic_inputs(70 * kDeg));
  const Partition& part = plan.partitions[0];
  const Vec3 x(3.0, -2.0, -40.0);
  const MapJacobian j = part.jacobian(x);
  const double h = 1e-4;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 e(0.0);
    e[axis] = h;
    const MapPoint a = part.map(x + e), b = part.map(x - e);
    EXPECT_NEAR(j.ds[axis], (a.s - b.s) / (2 * h), 1e-7);
    EXPECT_NEAR(j.dt[axis], (a.t - b.t) / (2 * h), 1e-7);
    EXPECT_NEAR(j.dz[axis], (a.z - b.z) / (2 * h), 1e-7);
  }
}

// As gamma goes to 0 (light in front) or 180 (behind), every warp degenerates continuously to
// the uniform map: Eq. 76 reaches eta = -1 at gamma_a (k = 0 exactly); Po's 1/sin(gamma)
// falloff reaches k = 0 only in the limit.
TEST(ShadowPlan, DegeneratesToUniformAsGammaGoesToZeroAnd180) {
  const double standard_S = build_plan("standard", analytic_inputs(1e-6 * kDeg)).storage_factor;
  for (double gamma : {0.0, 1e-6, 5.0, 175.0, 180.0 - 1e-6, 180.0}) {
    for (const char* algo : {"p", "logp"}) {
      const ShadowPlan plan = build_plan(algo, analytic_inputs(gamma * kDeg));
      EXPECT_EQ(plan.partitions[0].k, 0.0) << algo << " gamma " << gamma;
      EXPECT_FALSE(plan.partitions[0].logarithmic());
      EXPECT_TRUE(std::isfinite(plan.storage_factor));
    }
  }
  const ShadowPlan po = build_plan("po", analytic_inputs(1e-6 * kDeg));
  EXPECT_LT(po.partitions[0].k, 1e-6);
  EXPECT_NEAR(po.storage_factor, standard_S, 1e-4 * standard_S);
}

TEST(ShadowPlan, ResolutionAllocationFollowsEquation81) {
  PlanInputs in = analytic_inputs(60 * kDeg);
  in.texels_total = 1024 * 1024;
  const ShadowPlan plan = build_plan("p", in);
  const Partition& part = plan.partitions[0];
  const double texels = double(part.res_s) * part.res_t;
  EXPECT_NEAR(texels, 1024.0 * 1024.0, 2.0 * std::max(part.res_s, part.res_t));
  // alpha = 0.5: r_s / r_t = R_s / R_t (to rounding).
  EXPECT_NEAR(double(part.res_s) / part.res_t, part.R_s / part.R_t,
              0.01 * part.R_s / part.R_t + 2.0 / part.res_t);
  in.alpha = 0.8;  // biased towards t
  const ShadowPlan biased = build_plan("p", in);
  EXPECT_GT(biased.partitions[0].res_t, part.res_t);
}

TEST(ShadowPlan, RejectsUnknownAlgorithmsAndPointLights) {
  PlanInputs in = analytic_inputs(60 * kDeg);
  try {
    build_plan("lgop", in);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lgop"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("logp"), std::string::npos);  // lists valid names
  }
  in.light.kind = LightKind::point;
  in.light.position = {0, 10, -5};
  EXPECT_THROW(build_plan("logp", in), InputError);
}

TEST(ShadowPlan, ClipsBodyToSceneBounds) {
  PlanInputs in = analytic_inputs(90 * kDeg);
  in.clip_to_scene = true;
  in.scene_bounds.extend({-50, -2, -200});
  in.scene_bounds.extend({50, 0.5, 0});
  const ShadowPlan plan = build_plan("standard", in);
  EXPECT_LT(plan.body_volume, plan.frustum_volume);
  EXPECT_GT(plan.body_volume, 0.0);
  for (const Vec3& v : plan.partitions[0].body.vertices()) {
    EXPECT_GE(v.z, -200 - 1e-3);
    EXPECT_LE(v.y, 0.5 + 1e-3);
  }
  in.scene_bounds = Bounds3{};
  in.scene_bounds.extend({1000, 1000, 1000});
  in.scene_bounds.extend({1001, 1001, 1001});
  EXPECT_THROW(build_plan("standard", in), InputError);  // nothing in view
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// z-partitioning (Eqs. 77-79), overhead light: every sub-frustum has far/near ratio
// a = (f/n)^(1/k), so with the single-map closed forms above
//   ZPk:      S = k a (a - 1) / (2 tan theta)       (Table IV: ZP5 51.4, ZP7 27.4)
//   ZPk+P:    S = k (a - 1) / (2 tan theta)         (ZP5+P 12.9, ZP7+P 10.2)
//   ZPk+LogP: S = k log(a) / (2 tan theta) = log(f/n) / (2 tan theta), independent of k (5.98)
// Extreme depth ranges (plan.h, max_far_over_near = 1e5): below the limit the plan is the view's
// own; above it every f/n gives the limit's plan (near = far / 1e5), so k is continuous across
// the limit and finite where c1 = -k/(1+k) would otherwise round to -1 (f/n = 1e16). A known
// visible depth nearer than far / 1e5 lowers the plan's near plane to it.
TEST(ShadowPlan, ExtremeDepthRangesArePlannedFromTheLimit) {
  auto logp_k = [](double fn, std::optional<double> visible = std::nullopt) {
    PlanInputs in = analytic_inputs(60 * kDeg);
    in.view.near = 1000.0 / fn;
    in.view.far = 1000.0;
    in.visible_depth_min = visible;
    return build_plan("logp", in).partitions[0].k;
  };
  const double at_limit = logp_k(1e5);
  EXPECT_NEAR(at_limit, 1e5 - 1, 1e5 * 1e-6);  // eta = 1 at gamma 60: k = f/n - 1 (Eq. 117)
  EXPECT_NEAR(logp_k(0.999e5), 0.999e5 - 1, 1e5 * 1e-6);
  for (double fn : {1.001e5, 1e8, 1e12, 1e16, 1e30})
    EXPECT_NEAR(logp_k(fn), at_limit, 1e-6 * at_limit) << fn;
  // Visible geometry at depth 1e-4 (f/n 1e7 from it): planned from there.
  EXPECT_NEAR(logp_k(1e12, 1e-4), 1e7 - 1, 1e7 * 1e-6);
  // A visible depth beyond far / 1e5 does not raise the near plane further.
  EXPECT_NEAR(logp_k(1e12, 1.0), at_limit, 1e-6 * at_limit);
  // No limit (the analysis): the view as given, k = f/n - 1 at 1e8.
  PlanInputs unlimited = analytic_inputs(60 * kDeg);
  unlimited.view.near = 1000.0 / 1e8;
  unlimited.view.far = 1000.0;
  unlimited.max_far_over_near = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(build_plan("logp", unlimited).partitions[0].k, 1e8 - 1, 1e8 * 1e-6);
}

// The plan's precision limits are input errors naming the limit, not "contains none of the
// scene" (which a field of view of 1e-9 degrees or a far plane of 1e300 used to produce).
TEST(ShadowPlan, PrecisionLimitsAreNamed) {
  PlanInputs in = analytic_inputs(60 * kDeg);
  in.clip_to_scene = true;
  in.scene_bounds.lo = Vec3(-10, -10, -100);
  in.scene_bounds.hi = Vec3(10, 10, 0);
  for (double fov_deg : {1e-9, 1e-4}) {
    PlanInputs narrow = in;
    narrow.view.fov_y = fov_deg * kDeg;
    try {
      build_plan("logp", narrow);
      FAIL() << "fov " << fov_deg << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("precision limit"), std::string::npos) << e.what();
    }
  }
  PlanInputs fov_ok = in;
  fov_ok.view.fov_y = 2 * kMinPlanFovDeg * kDeg;
  EXPECT_NO_THROW(build_plan("logp", fov_ok));
  PlanInputs far = in;
  far.view.far = 1e300;
  try {
    build_plan("logp", far);
    FAIL() << "far 1e300 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("precision limit"), std::string::npos) << e.what();
  }
  PlanInputs far_ok = in;
  far_ok.view.far = 1e6;  // 1e4 times the extent (about 100)
  EXPECT_NO_THROW(build_plan("logp", far_ok));
}

TEST(ZPartitioning, OverheadStorageFactorsMatchClosedForms) {
  const double fn = 1000.0, two_tan = 2 * std::tan(30 * kDeg);
  const PlanInputs in = analytic_inputs(90 * kDeg, fn);
  for (int k : {1, 2, 5, 7}) {
    const double a = std::pow(fn, 1.0 / k);
    const std::string zp = "zp" + std::to_string(k);
    const ShadowPlan uniform = build_plan(zp, in);
    ASSERT_EQ(uniform.partitions.size(), size_t(k));
    EXPECT_NEAR(uniform.storage_factor, k * a * (a - 1) / two_tan, 1e-6 * uniform.storage_factor);
    EXPECT_NEAR(build_plan(zp + "+p", in).storage_factor, k * (a - 1) / two_tan, 1e-6 * k * a);
    EXPECT_NEAR(build_plan(zp + "+logp", in).storage_factor, std::log(fn) / two_tan, 1e-9);
  }
}

TEST(ZPartitioning, SplitPointsAndSelection) {
  const PlanInputs in = analytic_inputs(60 * kDeg, 1000.0);
  const ShadowPlan plan = build_plan("zp5+logp", in);
  ASSERT_EQ(plan.partitions.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const Partition& p = plan.partitions[size_t(i)];
    // Eq. 77/78: n_i = n (f/n)^((i-1)/k), f_i = n (f/n)^(i/k) with n = 1, f = 1000.
    EXPECT_NEAR(p.eye_depth_near, std::pow(1000.0, i / 5.0), 1e-9 * p.eye_depth_far);
    EXPECT_NEAR(p.eye_depth_far, std::pow(1000.0, (i + 1) / 5.0), 1e-9 * p.eye_depth_far);
    const double mid = std::sqrt(p.eye_depth_near * p.eye_depth_far);
    EXPECT_EQ(plan.select_partition(Vec3(0, 0, -mid), mid), i);
  }
  // The budget is split by S_i (Eq. 81), and every partition's body maps into its map.
  uint64_t texels = 0;
  for (const Partition& p : plan.partitions) {
    texels += uint64_t(p.res_s) * uint64_t(p.res_t);
    for (const Vec3& v : p.body.vertices()) {
      const MapPoint m = p.map(v);
      EXPECT_GE(m.t, -1e-9);
      EXPECT_LE(m.t, 1 + 1e-9);
    }
  }
  EXPECT_NEAR(double(texels), double(in.texels_total), 0.01 * double(in.texels_total));
  for (const char* bad : {"zp", "zp0", "zpx", "zp5+q", "zp999", "zp5+"})
    EXPECT_THROW(build_plan(bad, in), InputError) << bad;
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// Face partitioning, overhead light: only the bottom face is an exit face (Eq. 46), so the plan
// is one side-face map; its S equals the single-map closed forms (Table IV: FP+P min 865,
// FP+LogP min 5.98 — the same as P and LogP at gamma = 90).
TEST(FacePartitioning, OverheadIsOneSideFaceWithTheClosedFormS) {
  const double fn = 1000.0, two_tan = 2 * std::tan(30 * kDeg);
  const PlanInputs in = analytic_inputs(90 * kDeg, fn);
  for (const char* fp : {"fp", "fpc", "fpcs"}) {
    const ShadowPlan logp = build_plan(std::string(fp) + "+logp", in);
    ASSERT_EQ(logp.partitions.size(), 1u) << fp;
    EXPECT_EQ(logp.partitions[0].label, "bottom");
    EXPECT_NEAR(logp.storage_factor, std::log(fn) / two_tan, 1e-6 * logp.storage_factor) << fp;
    const ShadowPlan p = build_plan(std::string(fp) + "+p", in);
    EXPECT_NEAR(p.storage_factor, (fn - 1) / two_tan, 1e-6 * p.storage_factor) << fp;
  }
}

// Partitions cover the frustum without overlap: their volumes add up to the frustum's, every
// body vertex maps into its own map, and the per-pixel selector picks the partition whose body
// contains the point, for lights in front of, beside and behind the eye.
TEST(FacePartitioning, PartitionsTileTheFrustumAndSelectionIsConsistent) {
  for (double gamma : {10.0, 25.0, 45.0, 60.0, 100.0, 135.0, 170.0}) {
    for (double az : {0.0, 35.0}) {
      PlanInputs in = analytic_inputs(gamma * kDeg, 100.0);
      const Vec3 up = in.view.up, right = glm::cross(in.view.forward, up);
      const Vec3 to_light =
          std::cos(gamma * kDeg) * in.view.forward +
          std::sin(gamma * kDeg) * (std::cos(az * kDeg) * up + std::sin(az * kDeg) * right);
      in.light.direction = -to_light;
      for (const char* algo : {"fp+logp", "fpc+p", "fpcs+logp"}) {
        const ShadowPlan plan = build_plan(algo, in);
        ASSERT_TRUE(plan.faces.has_value());
        double volume = 0;
        for (const Partition& part : plan.partitions) {
          volume += part.body.volume();
          for (const Vec3& v : part.body.vertices()) {
            const MapPoint m = part.map(v);
            ASSERT_TRUE(m.in_front) << algo;
            EXPECT_GE(m.s, -1e-6);
            EXPECT_LE(m.s, 1 + 1e-6);
            EXPECT_GE(m.t, -1e-6);
            EXPECT_LE(m.t, 1 + 1e-6);
          }
          EXPECT_GT(part.S, 0.0);
          EXPECT_TRUE(std::isfinite(part.S));
        }
        EXPECT_NEAR(volume, plan.frustum_volume, 1e-6 * plan.frustum_volume)
            << algo << " gamma " << gamma << " az " << az;
        // Sample points inside the frustum: the selected partition's body contains them.
        const auto c = in.view.frustum_corners();
        for (int i = 1; i < 8; ++i)
          for (int j = 1; j < 8; ++j)
            for (int k = 1; k < 8; ++k) {
              const double u = i / 8.0, v = j / 8.0, w = std::pow(k / 8.0, 3.0);
              const Vec3 nearp = glm::mix(glm::mix(c[0], c[1], u), glm::mix(c[3], c[2], u), v);
              const Vec3 farp = glm::mix(glm::mix(c[4], c[5], u), glm::mix(c[7], c[6], u), v);
              const Vec3 x = glm::mix(nearp, farp, w);
              const int sel = plan.select_partition(x, glm::dot(x - in.view.eye, in.view.forward));
              ASSERT_GE(sel, 0);
              double out = -1e300;
              for (const Plane& pl : plan.partitions[size_t(sel)].body.planes())
                out = std::max(out, pl.signed_distance(x));
              EXPECT_LE(out, 1e-6 * in.view.far) << algo << " gamma " << gamma;
            }
      }
    }
  }
}

TEST(FacePartitioning, PointLightsInsideAndOutsideTheFrustum) {
  PlanInputs in = analytic_inputs(60 * kDeg, 100.0);
  in.light.kind = LightKind::point;
  for (const Vec3& pos : {Vec3(0, 0, -30), Vec3(0, 20, -30), Vec3(5, 3, 10), Vec3(0, 200, -50)}) {
    in.light.position = pos;
    for (const char* algo : {"fp+p", "fp+logp"}) {
      const ShadowPlan plan = build_plan(algo, in);
      double volume = 0;
      for (const Partition& part : plan.partitions) {
        volume += part.body.volume();
        EXPECT_TRUE(std::isfinite(part.S)) << algo;
        for (const Vec3& v : part.body.vertices()) {
          const MapPoint m = part.map(v);
          ASSERT_TRUE(m.in_front);
          EXPECT_GE(m.t, -1e-6);
          EXPECT_LE(m.t, 1 + 1e-6);
          EXPECT_GE(m.z, -1e-6);
          EXPECT_LE(m.z, 1 + 1e-6);
        }
      }
      // The region within 1% of the light's distance to each face is left out (Sec. 6.1).
      EXPECT_GT(volume, 0.98 * plan.frustum_volume) << algo;
      EXPECT_LE(volume, plan.frustum_volume * (1 + 1e-6)) << algo;
    }
    // A light inside the frustum sees all six faces as exit faces.
    if (pos == Vec3(0, 0, -30)) {
      EXPECT_EQ(build_plan("fp+logp", in).partitions.size(), 6u);
    }
    EXPECT_THROW(build_plan("fpc+logp", in), InputError);
    EXPECT_THROW(build_plan("logp", in), InputError);
  }
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// The atlas holds every map without overlap, each within its bounds.
TEST(Atlas, MapsArePackedWithoutOverlap) {
  PlanInputs in = analytic_inputs(40 * kDeg, 1000.0);
  for (const char* algo : {"logp", "zp7+p", "fpcs+logp", "fp+p"}) {
    const ShadowPlan plan = build_plan(algo, in);
    uint64_t used = 0;
    for (size_t a = 0; a < plan.partitions.size(); ++a) {
      const Partition& pa = plan.partitions[a];
      used += uint64_t(pa.res_s) * pa.res_t;
      EXPECT_GE(pa.atlas_x, 0);
      EXPECT_GE(pa.atlas_y, 0);
      EXPECT_LE(pa.atlas_x + pa.res_s, plan.atlas_width) << algo;
      EXPECT_LE(pa.atlas_y + pa.res_t, plan.atlas_height) << algo;
      for (size_t b = a + 1; b < plan.partitions.size(); ++b) {
        const Partition& pb = plan.partitions[b];
        const bool apart =
            pa.atlas_x + pa.res_s <= pb.atlas_x || pb.atlas_x + pb.res_s <= pa.atlas_x ||
            pa.atlas_y + pa.res_t <= pb.atlas_y || pb.atlas_y + pb.res_t <= pa.atlas_y;
        EXPECT_TRUE(apart) << algo << " " << a << " " << b;
      }
    }
    EXPECT_GE(plan.atlas_texels(), used);
    EXPECT_EQ(plan.atlas_width % 8, 0);
    EXPECT_EQ(plan.atlas_height % 8, 0);
  }
}

}  // namespace
}  // namespace logpsm
