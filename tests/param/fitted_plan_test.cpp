// Plans fitted to the visible receivers (PlanFit::visible; docs/parameterizations.md, "Fitting to
// the visible receivers"): partitions no receiver selects are left out, every receiver lies in
// the map of the partition it selects, casters between the light and a receiver stay in that
// map's depth range, and the hard cases (one receiver, receivers on the near or far plane) give
// finite plans.
#include "logpsm/param/plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kGround = -2.0;  // the ground plane y = -2: the eye 2 m above it

// The eye at the origin looking along -z, fov 60 degrees, 4:3, near 1, far `far`.
View test_view(double far = 1000.0) {
  View v;
  v.eye = {0, 0, 0};
  v.forward = {0, 0, -1};
  v.up = {0, 1, 0};
  v.fov_y = 60 * kDeg;
  v.near = 1.0;
  v.far = far;
  v.width = 256;
  v.height = 192;
  return v;
}

// A directional light at angle gamma to the view direction, turned by `azimuth` about it.
Light light_at(const View& v, double gamma_deg, double azimuth_deg) {
  const Vec3 right = glm::cross(v.forward, v.up);
  const Vec3 side = std::cos(azimuth_deg * kDeg) * v.up + std::sin(azimuth_deg * kDeg) * right;
  Light l;
  l.direction = -(std::cos(gamma_deg * kDeg) * v.forward + std::sin(gamma_deg * kDeg) * side);
  return l;
}

// Ground points at eye depths in [d0, d1] (a grid of n x n), across 90% of the frustum's width.
// The ground is inside the frustum beyond eye depth 2 / tan(30 deg) = 3.46.
std::vector<Vec3> ground_points(const View& v, double d0, double d1, int n) {
  const double tan_x = std::tan(v.fov_y / 2) * v.aspect();
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = d0 + (d1 - d0) * (n == 1 ? 0.5 : double(i) / (n - 1));
      const double x = 0.9 * d * tan_x * (n == 1 ? 0.0 : 2.0 * double(j) / (n - 1) - 1.0);
      out.push_back({x, kGround, -d});
    }
  return out;
}

PlanInputs inputs(const View& v, const Light& l, std::vector<Vec3> points) {
  PlanInputs in;
  in.view = v;
  in.light = l;
  in.scene_bounds.lo = {-1000, kGround, -1000};
  in.scene_bounds.hi = {1000, 18, 0};
  in.texels_total = 512 * 512;
  in.fit = PlanFit::visible;
  in.visible_points = std::move(points);
  return in;
}

double eye_depth(const View& v, const Vec3& p) {
  return glm::dot(p - v.eye, v.forward);
}

// The properties every fitted plan has: fitted, every receiver inside the map of the partition it
// selects (the lookup's 1e-9 edge slack), every partition selected by a receiver, and the budget
// spent on those partitions alone (Eq. 81 rounds each side: within 2%).
void expect_fitted(const ShadowPlan& plan, const PlanInputs& in, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_EQ(plan.fit, PlanFit::visible);
  std::set<int> selected;
  for (const Vec3& p : in.visible_points) {
    const int i = plan.select_partition(p, eye_depth(in.view, p));
    ASSERT_GE(i, 0);
    selected.insert(i);
    const MapPoint m = plan.partitions[size_t(i)].map(p);
    EXPECT_TRUE(m.in_front);
    EXPECT_GE(m.s, -1e-9);
    EXPECT_LE(m.s, 1 + 1e-9);
    EXPECT_GE(m.t, -1e-9);
    EXPECT_LE(m.t, 1 + 1e-9);
  }
  EXPECT_EQ(selected.size(), plan.partitions.size()) << "a partition no receiver selects";
  uint64_t texels = 0;
  for (const Partition& p : plan.partitions) {
    EXPECT_TRUE(std::isfinite(p.S) && p.S > 0) << p.label << " S " << p.S;
    EXPECT_TRUE(std::isfinite(p.R_s) && std::isfinite(p.R_t)) << p.label;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_TRUE(std::isfinite(p.light_matrix[c][r])) << p.label;
    texels += uint64_t(p.res_s) * uint64_t(p.res_t);
  }
  EXPECT_NEAR(double(texels), double(in.texels_total), 0.02 * double(in.texels_total));
}

// Receivers near the eye and far away only: the z-partitions between them see nothing and get
// no map, while the frustum-fitted plan (fitted to the same depth range) keeps all eight.
TEST(FittedPlan, ZPartitionsNoReceiverSelectsAreLeftOut) {
  const View v = test_view();
  std::vector<Vec3> points = ground_points(v, 4, 6, 12);
  for (const Vec3& p : ground_points(v, 500, 600, 12)) points.push_back(p);
  PlanInputs in = inputs(v, light_at(v, 60, 30), points);
  for (const char* algo : {"zp8", "zp8+p", "zp8+logp"}) {
    const ShadowPlan fitted = build_plan(algo, in);
    expect_fitted(fitted, in, algo);
    PlanInputs frustum = in;
    frustum.fit = PlanFit::frustum;
    frustum.pseudo_near = 4 * (1 - 1e-6);
    frustum.pseudo_far = 600 * (1 + 1e-6);
    EXPECT_EQ(build_plan(algo, frustum).partitions.size(), 8u) << algo;
    // Eq. 78 over [4, 600]: split points 4 * 150^(i/8) = 4, 7.48, 14.0, 26.2, 49.0, 91.7, 171,
    // 321, 600 (the fitted plan's margin moves them by 1e-6); the receivers lie in the first slab
    // and the last.
    ASSERT_EQ(fitted.partitions.size(), 2u) << algo;
    EXPECT_EQ(fitted.partitions[0].label, "z 1/8") << algo;
    EXPECT_EQ(fitted.partitions[1].label, "z 8/8") << algo;
  }
}

// A cluster of receivers a few metres across: face partitioning keeps only the faces whose
// partitions the cluster's light rays leave through, and every partition left is selected.
TEST(FittedPlan, FacePartitionsNoReceiverSelectsAreLeftOut) {
  const View v = test_view(100);
  std::vector<Vec3> cluster;
  for (const Vec3& p : ground_points(v, 20, 24, 8)) cluster.push_back({p.x * 0.1 + 3, p.y, p.z});
  for (double gamma : {20.0, 45.0, 100.0, 150.0})
    for (const char* algo : {"fp+p", "fp+logp", "fpc+logp", "fpcs+logp", "bound"}) {
      PlanInputs in = inputs(v, light_at(v, gamma, 35), cluster);
      const std::string where = std::string(algo) + " gamma " + std::to_string(gamma);
      const ShadowPlan fitted = build_plan(algo, in);
      expect_fitted(fitted, in, where);
      PlanInputs frustum = in;
      frustum.fit = PlanFit::frustum;
      EXPECT_LE(fitted.partitions.size(), build_plan(algo, frustum).partitions.size()) << where;
    }
}

// One visible pixel: one partition, fitted to a single point, finite, covering it.
TEST(FittedPlan, OneReceiver) {
  const View v = test_view();
  for (double gamma : {0.0, 30.0, 90.0, 180.0})
    for (const char* algo : {"standard", "p", "logp", "zp5+logp", "fp+logp", "fpcs+logp"}) {
      PlanInputs in = inputs(v, light_at(v, gamma, 20), ground_points(v, 50, 50, 1));
      const std::string where = std::string(algo) + " gamma " + std::to_string(gamma);
      const ShadowPlan plan = build_plan(algo, in);
      expect_fitted(plan, in, where);
      EXPECT_EQ(plan.partitions.size(), 1u) << where;
    }
}

// Receivers on the far plane and on the near plane, at f/n = 1000 and 1e12: the pseudo-near and
// far planes are the receivers' depth (less and plus the margin), and every receiver is covered.
TEST(FittedPlan, PseudoNearWithReceiversOnTheFarAndNearPlanes) {
  for (double fn : {1e3, 1e12}) {
    View v = test_view(1000);
    v.near = v.far / fn;
    // Points on a plane of constant eye depth d, across the middle half of the frustum.
    auto on_plane = [&](double d) {
      std::vector<Vec3> out;
      const double tan_y = std::tan(v.fov_y / 2);
      for (double a : {-0.5, 0.0, 0.5})
        for (double b : {-0.5, 0.0, 0.5}) out.push_back({a * d * tan_y, b * d * tan_y, -d});
      return out;
    };
    for (const char* algo : {"p", "logp", "zp5+logp", "fp+logp", "fpcs+logp"}) {
      for (bool far_plane : {true, false}) {
        const double d = far_plane ? v.far : v.near;
        PlanInputs in = inputs(v, light_at(v, 60, 30), on_plane(d));
        in.clip_to_scene = false;  // the points float in the frustum: no ground
        in.scene_bounds = {};
        const std::string where = std::string(algo) + (far_plane ? " far" : " near") +
                                  " plane, f/n " + std::to_string(fn);
        ShadowPlan plan;
        ASSERT_NO_THROW(plan = build_plan(algo, in)) << where;
        expect_fitted(plan, in, where);
        // The margin is 1e-6 of the coordinates' magnitude: of max(1, d) and of the frustum's
        // width at d (2.3 d), so within 1e-5 max(1, d) of the plane; the view's own depth range
        // is [d / f/n, d] or [d, d f/n].
        const double slack = 1e-5 * std::max(1.0, d);
        for (const Partition& p : plan.partitions) {
          EXPECT_GE(p.eye_depth_near, d - slack) << where << " " << p.label;
          EXPECT_LE(p.eye_depth_far, d + slack) << where << " " << p.label;
        }
      }
      // Both planes at once: the whole range, 1e12 at most.
      std::vector<Vec3> both = on_plane(v.near);
      for (const Vec3& p : on_plane(v.far)) both.push_back(p);
      PlanInputs in = inputs(v, light_at(v, 60, 30), both);
      in.clip_to_scene = false;
      in.scene_bounds = {};
      expect_fitted(build_plan(algo, in), in, std::string(algo) + " both planes");
    }
  }
}

// Casters between the light and a receiver: anywhere on the light ray from the receiver towards
// the light, inside the scene's bounds, a point maps to the receiver's texel position and to a
// depth in [0, the receiver's]: in the map, not clamped, in front (directional light, whose rays
// keep (s, p)).
TEST(FittedPlan, CastersBetweenLightAndReceiversStayInTheDepthRange) {
  const View v = test_view(200);
  const std::vector<Vec3> points = ground_points(v, 10, 60, 10);
  for (double gamma : {30.0, 60.0, 120.0})
    for (const char* algo : {"standard", "logp", "zp4+logp", "fp+logp", "fpc+logp"}) {
      const Light light = light_at(v, gamma, 30);
      PlanInputs in = inputs(v, light, points);
      const ShadowPlan plan = build_plan(algo, in);
      const std::string where = std::string(algo) + " gamma " + std::to_string(gamma);
      expect_fitted(plan, in, where);
      const Vec3 to_light = -glm::normalize(light.direction);
      if (to_light.y <= 0) continue;  // the light below the ground: nothing above casts
      for (const Vec3& r : points) {
        const Partition& part = plan.partitions[size_t(plan.select_partition(r, eye_depth(v, r)))];
        const MapPoint mr = part.map(r);
        // Up to where the ray leaves the scene's bounds, less a margin for their padding.
        double lambda_max = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
          if (to_light[a] > 0)
            lambda_max = std::min(lambda_max, (in.scene_bounds.hi[a] - r[a]) / to_light[a]);
          if (to_light[a] < 0)
            lambda_max = std::min(lambda_max, (in.scene_bounds.lo[a] - r[a]) / to_light[a]);
        }
        lambda_max -= 1e-3;
        for (double f : {0.25, 0.5, 1.0}) {
          const MapPoint mc = part.map(r + f * lambda_max * to_light);
          EXPECT_NEAR(mc.s, mr.s, 1e-9) << where;
          EXPECT_NEAR(mc.t, mr.t, 1e-9) << where;
          EXPECT_GE(mc.z, -1e-9) << where << " " << part.label;
          EXPECT_LE(mc.z, mr.z + 1e-9) << where;
        }
      }
    }
}

// A uniform map fitted to a cluster covers less than the body: its storage factor (Eqs. 66-68
// over what the map covers) shrinks, as the coarser texels the frustum fit spends suggest.
TEST(FittedPlan, StorageFactorIsRestrictedToTheFittedBounds) {
  const View v = test_view();
  std::vector<Vec3> cluster = ground_points(v, 30, 40, 6);
  PlanInputs in = inputs(v, light_at(v, 70, 10), cluster);
  const ShadowPlan fitted = build_plan("standard", in);
  PlanInputs frustum = in;
  frustum.fit = PlanFit::frustum;
  const ShadowPlan whole = build_plan("standard", frustum);
  EXPECT_LT(fitted.storage_factor, whole.storage_factor);
  EXPECT_LT(fitted.body_volume, whole.body_volume);
}

// Without visible points a fit to them is the frustum's plan.
TEST(FittedPlan, WithoutReceiversTheFrustumPlan) {
  const View v = test_view();
  PlanInputs in = inputs(v, light_at(v, 60, 30), {});
  PlanInputs frustum = in;
  frustum.fit = PlanFit::frustum;
  for (const char* algo : {"logp", "zp4+logp", "fpcs+logp"}) {
    const ShadowPlan a = build_plan(algo, in), b = build_plan(algo, frustum);
    EXPECT_EQ(a.fit, PlanFit::frustum);
    ASSERT_EQ(a.partitions.size(), b.partitions.size()) << algo;
    for (size_t i = 0; i < a.partitions.size(); ++i) {
      EXPECT_EQ(a.partitions[i].res_s, b.partitions[i].res_s) << algo;
      EXPECT_EQ(a.partitions[i].res_t, b.partitions[i].res_t) << algo;
      EXPECT_EQ(a.partitions[i].S, b.partitions[i].S) << algo;
    }
  }
}

}  // namespace
}  // namespace logpsm
