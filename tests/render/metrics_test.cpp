#include "logpsm/render/metrics.h"
#include "logpsm/render/mismatch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

View test_view() {
  View v;
  v.eye = {0, 2, 0};
  v.forward = glm::normalize(Vec3(0, -0.2, -1));
  v.up = glm::normalize(glm::cross(glm::cross(v.forward, Vec3(0, 1, 0)), v.forward));
  v.fov_y = 60 * kDeg;
  v.near = 0.5;
  v.far = 500;
  v.width = 640;
  v.height = 480;
  return v;
}

ShadowPlan test_plan(const View& v, const std::string& algo, double gamma_deg, double az_deg) {
  PlanInputs in;
  in.view = v;
  const Vec3 up_perp = glm::normalize(v.up - glm::dot(v.up, v.forward) * v.forward);
  const Vec3 right = glm::cross(v.forward, up_perp);
  const double g = gamma_deg * kDeg, a = az_deg * kDeg;
  const Vec3 to_light =
      std::cos(g) * v.forward + std::sin(g) * (std::cos(a) * up_perp + std::sin(a) * right);
  in.light.direction = -glm::normalize(to_light);
  in.scene_bounds.extend({-300, 0, -600});
  in.scene_bounds.extend({300, 30, 10});
  in.texels_total = 1024 * 1024;
  return build_plan(algo, in);
}

TEST(ImageJacobian, MatchesFiniteDifferences) {
  const View v = test_view();
  const Vec3 x(1.5, 0.0, -12.0);
  const ImageJacobian j = image_jacobian(v, x);
  auto pixel = [&](const Vec3& p) {
    const Vec4 c = v.projection_matrix() * v.view_matrix() * Vec4(p, 1.0);
    return glm::dvec2((c.x / c.w + 1) / 2 * v.width, (1 - c.y / c.w) / 2 * v.height);
  };
  const double h = 1e-5;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 e(0.0);
    e[axis] = h;
    const glm::dvec2 fd = (pixel(x + e) - pixel(x - e)) / (2 * h);
    EXPECT_NEAR(j.di[axis], fd.x, 1e-5 * (1 + std::abs(fd.x)));
    EXPECT_NEAR(j.dj[axis], fd.y, 1e-5 * (1 + std::abs(fd.y)));
  }
}

// The lookup computes a point's map position, texel metrics and receiver plane in one call; each
// value must be the one the separate functions give, bit for bit (the sweep's results must not
// depend on which form computed them).
TEST(LookupGeometry, EqualsTheSeparateFunctionsBitForBit) {
  const View v = test_view();
  const ImageProjection image(v);
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  size_t points = 0;
  for (const char* algo : {"standard", "p", "logp", "zp3+logp", "fpcs+logp"}) {
    SCOPED_TRACE(algo);
    const ShadowPlan plan = test_plan(v, algo, 70, 20);
    for (const Partition& part : plan.partitions) {
      const Vec3 to_light = -glm::normalize(part.projection.light.direction);
      for (int k = 0; k < 200; ++k) {
        // Ground and walls at many depths, some edge-on or facing away.
        const double u = (k % 20) / 19.0, w = (k / 20) / 9.0;
        const Vec3 x(-30 + 60 * u, 5 * w, -2 - 400 * w * w);
        const Vec3 n = k % 3 == 0   ? Vec3(0, 1, 0)
                       : k % 3 == 1 ? Vec3(1, 0, 0)
                                    : glm::normalize(Vec3(0.3, 0.1, 1));
        const LookupGeometry g = lookup_geometry(part, v, image, x, n, to_light);
        const MapPoint m = part.map(x);
        const TexelMetrics tm = texel_metrics(part, v, x, n, to_light);
        const ReceiverPlane rp = receiver_plane(part, x, n);
        const ImageJacobian a = image_jacobian(v, x), b = image_jacobian(image, x);
        for (int c = 0; c < 3; ++c) {
          EXPECT_TRUE(same(a.di[c], b.di[c]) && same(a.dj[c], b.dj[c]));
        }
        EXPECT_TRUE(same(g.map.s, m.s) && same(g.map.p, m.p) && same(g.map.t, m.t) &&
                    same(g.map.z, m.z) && g.map.in_front == m.in_front);
        EXPECT_TRUE(
            same(g.metrics.m_a, tm.m_a) && same(g.metrics.m_d, tm.m_d) &&
            same(g.metrics.persp_s, tm.persp_s) && same(g.metrics.persp_t, tm.persp_t) &&
            same(g.metrics.persp_d, tm.persp_d) && same(g.metrics.projection, tm.projection) &&
            same(g.metrics.depth_slope, tm.depth_slope) && g.metrics.degenerate == tm.degenerate);
        EXPECT_TRUE(same(g.plane.s0, rp.s0) && same(g.plane.p0, rp.p0) && same(g.plane.z0, rp.z0) &&
                    same(g.plane.dz_ds, rp.dz_ds) && same(g.plane.dz_dp, rp.dz_dp) &&
                    g.plane.valid == rp.valid);
        ++points;
      }
    }
  }
  EXPECT_GT(points, 1000u);
}

// Eqs. 83 and 85 computed independently: map a small square of plane coordinates around the
// point into (s, t) and into pixels, take finite differences, and form
// M_a = d(i,j)/d(s,t) diag(1/r_s, 1/r_t) from them.
TEST(TexelMetrics, AgreeWithFiniteDifferenceAliasingMatrix) {
  const View v = test_view();
  for (const char* algo : {"standard", "p", "logp"}) {
    const ShadowPlan plan = test_plan(v, algo, 80, 30);
    const Partition& part = plan.partitions[0];
    for (const Vec3& x : {Vec3(1.0, 0.0, -6.0), Vec3(-20.0, 0.0, -150.0), Vec3(3.0, 0.0, -40.0)}) {
      const Vec3 n(0, 1, 0), t1(1, 0, 0), t2(0, 0, 1);
      const Vec3 to_light = -glm::normalize(part.projection.light.direction);
      const TexelMetrics tm = texel_metrics(part, v, x, n, to_light);
      const double h = 1e-4 * std::max(1.0, -x.z / 10);
      auto st = [&](const Vec3& p) {
        const MapPoint m = part.map(p);
        return glm::dvec2(m.s, m.t);
      };
      auto ij = [&](const Vec3& p) {
        const Vec4 c = v.projection_matrix() * v.view_matrix() * Vec4(p, 1.0);
        return glm::dvec2((c.x / c.w + 1) / 2 * v.width, (1 - c.y / c.w) / 2 * v.height);
      };
      const glm::dvec2 st_u = (st(x + h * t1) - st(x - h * t1)) / (2 * h);
      const glm::dvec2 st_v = (st(x + h * t2) - st(x - h * t2)) / (2 * h);
      const glm::dvec2 ij_u = (ij(x + h * t1) - ij(x - h * t1)) / (2 * h);
      const glm::dvec2 ij_v = (ij(x + h * t2) - ij(x - h * t2)) / (2 * h);
      const glm::dmat2 A(st_u, st_v), B(ij_u, ij_v);  // columns
      const glm::dmat2 M = B * glm::inverse(A);
      const glm::dvec2 ds = M[0] / double(part.res_s), dt = M[1] / double(part.res_t);
      const double m_a = std::abs(ds.x * dt.y - ds.y * dt.x);
      const double m_d = std::max(glm::length(ds + dt), glm::length(ds - dt));
      EXPECT_NEAR(tm.m_a, m_a, 1e-4 * m_a) << algo;
      EXPECT_NEAR(tm.m_d, m_d, 1e-4 * m_d) << algo;
      EXPECT_FALSE(tm.degenerate);
      EXPECT_GT(tm.depth_slope, 0.0);
    }
  }
}

// LogP spreads error more evenly than standard along the view direction for a light
// perpendicular to it: the ratio of near to far m_d is far smaller (Sec. 7, Fig. 12).
TEST(TexelMetrics, LogPEvensOutErrorAlongTheView) {
  const View v = test_view();
  const Vec3 n(0, 1, 0);
  auto ratio = [&](const char* algo) {
    const ShadowPlan plan = test_plan(v, algo, 90, 0);
    const Vec3 to_light = -glm::normalize(plan.partitions[0].projection.light.direction);
    const double near_md = texel_metrics(plan.partitions[0], v, {0, 0, -8}, n, to_light).m_d;
    const double far_md = texel_metrics(plan.partitions[0], v, {0, 0, -400}, n, to_light).m_d;
    return near_md / far_md;
  };
  EXPECT_GT(ratio("standard"), 10 * ratio("logp"));
}

TEST(Mismatch, EdgeDistanceAndClasses) {
  // 8x4 truth: left half lit, right half shadowed; one sky pixel.
  const int w = 8, h = 4;
  std::vector<uint8_t> truth(w * h), sm(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) truth[y * w + x] = x < 4 ? kVisLit : kVisShadowed;
  truth[0] = kVisNoHit;
  const std::vector<float> d = shadow_edge_distance(truth, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Edge pixels are columns 3 and 4; distance is to the nearer of them.
      const float expect = x <= 3 ? float(3 - x) : float(x - 4);
      EXPECT_FLOAT_EQ(d[y * w + x], expect) << x << "," << y;
    }
  sm = truth;
  sm[1 * w + 2] = kVisShadowed;  // false shadow, 1 px from the edge
  sm[2 * w + 7] = kVisLit;       // false lit, 3 px from the edge
  sm[0] = kVisLit;               // sky pixels never count
  // The texel probe found a visibility change for the false shadow only.
  std::vector<uint8_t> within_texel(w * h, 1);
  within_texel[2 * w + 7] = 0;
  std::vector<MismatchClass> cls;
  const MismatchStats s = classify_mismatch(truth, sm, d, 1.0, within_texel, &cls);
  EXPECT_EQ(s.pixels, uint64_t(w * h - 1));
  EXPECT_EQ(s.false_shadow, 1u);
  EXPECT_EQ(s.false_lit, 1u);
  EXPECT_EQ(s.near_edge, 1u);
  EXPECT_EQ(s.away_from_edge, 1u);
  EXPECT_EQ(s.false_lit_away, 1u);
  EXPECT_EQ(s.beyond_one_texel, 1u);
  EXPECT_EQ(cls[1 * w + 2], MismatchClass::false_shadow_near_edge);
  EXPECT_EQ(cls[2 * w + 7], MismatchClass::false_lit_away);
  EXPECT_NEAR(s.fraction(), 2.0 / 31.0, 1e-15);
  EXPECT_EQ(classify_mismatch(truth, sm, d, 1.0, {}, nullptr).beyond_one_texel, 0u);  // no probe
  EXPECT_EQ(classify_mismatch(truth, sm, d, 3.0, {}, nullptr).away_from_edge, 0u);
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// The exact distance transform against brute force on a random truth image.
TEST(Mismatch, EdgeDistanceIsExactEuclidean) {
  const int w = 37, h = 23;
  std::vector<uint8_t> truth(w * h);
  uint64_t state = 12345;
  for (auto& t : truth) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    t = (state >> 60) < 2 ? kVisShadowed : kVisLit;  // sparse shadow specks
  }
  truth[5] = kVisNoHit;
  const std::vector<float> d = shadow_edge_distance(truth, w, h);
  // Edge pixels found independently: geometry whose truth differs from an 8-neighbour's.
  auto is_edge = [&](int u, int v) {
    const uint8_t c = truth[v * w + u];
    if (c == kVisNoHit) return false;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int a = u + du, b = v + dv;
        if (a < 0 || b < 0 || a >= w || b >= h) continue;
        const uint8_t n = truth[b * w + a];
        if (n != kVisNoHit && n != c) return true;
      }
    return false;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = w + h;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (is_edge(u, v)) best = std::min(best, std::hypot(double(u - x), double(v - y)));
      EXPECT_NEAR(d[y * w + x], best, 1e-4) << x << "," << y;
    }
}

}  // namespace
}  // namespace logpsm

namespace logpsm {
namespace {

// The shading-weighted mismatch by hand: four visible pixels with weights 1, 0.5, 0.02, 0 (n . l
// clamped at 0) and one without geometry; the second and third mismatch. Weighted: (0.5 +
// 0.02) / (1 + 0.5 + 0.02 + 0) = 0.3421...; raw 2 of 4. The third (n . l = 0.02) is in the
// terminator band (n . l < 0.05), and mismatching; the fourth (n . l = -0.3) is not in it.
TEST(ShadingWeightedMismatch, WeightsEachPixelByItsCosine) {
  const std::vector<uint8_t> truth = {kVisLit, kVisLit, kVisLit, kVisShadowed, kVisNoHit};
  const std::vector<uint8_t> map = {kVisLit, kVisShadowed, kVisShadowed, kVisShadowed, kVisLit};
  const std::vector<float> weight = {1.0f, 0.5f, 0.02f, 0.0f, 1.0f};
  const std::vector<float> cosine = {1.0f, 0.5f, 0.02f, -0.3f, 1.0f};
  const WeightedMismatch w = shading_weighted_mismatch(truth, map, weight, cosine);
  EXPECT_NEAR(w.fraction, (0.5 + 0.02) / 1.52, 1e-6);
  EXPECT_EQ(w.terminator_pixels, 1u);
  EXPECT_EQ(w.terminator_mismatches, 1u);
  // Nothing lit: no weight, no error.
  const std::vector<float> zero(5, 0.0f);
  EXPECT_EQ(shading_weighted_mismatch(truth, map, zero, cosine).fraction, 0.0);
}

}  // namespace
}  // namespace logpsm
