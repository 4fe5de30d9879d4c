// The one-texel probe behind `mismatch.beyond_one_texel` (render/refine.cpp, refine_mismatches):
// its points must be where the map actually sampled, and its shadow rays must be cast as the
// truth's are. Both went wrong in the hard cases of docs/robustness.md (findings F1, F2, F4).
#include "common/ground_view.h"
#include "logpsm/render/frame.h"
#include "logpsm/render/metrics.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The hard-case frame of tests/robustness/hard_cases_test.cpp: plane-poles (seed 3) seen from
// (-40, 2, 40) towards (0, 6, 0), far 150 m, f/n = 1e5, 64 x 48 pixels, fov 60 degrees.
View hard_case_view() {
  ViewLightSpec spec;
  spec.camera_position = Vec3(-40, 2, 40);
  spec.camera_target = Vec3(0, 6, 0);
  spec.fov_deg = 60;
  spec.far = 150;
  spec.fn = 1e5;
  spec.width = 64;
  spec.height = 48;
  return resolve_view(spec, default_view("plane-poles"));
}

struct ProbeErrors {
  double exact = 0, linear = 0;  // largest distance (texels) from the texel centre aimed at
  size_t points = 0;
  MismatchStats mismatch;  // the frame's comparison with truth
};

// For every visible pixel: the point of its surface plane at the centre of the texel its lookup
// sampled (column centre, the rasterizer's row p), found exactly and by the Jacobian's linear
// step; how far each lands from that centre in the map, in texels.
ProbeErrors probe_errors(const std::string& algo, double gamma_deg) {
  const Scene scene = make_plane_poles(3);
  const RayCaster caster(scene);
  const View view = hard_case_view();
  Light light;
  light.direction = -to_light_from_angles(view, gamma_deg * kDeg, 0.0);
  const EyeFrame eye = trace_eye_frame(caster, view, light);
  ShadowSettings settings;
  settings.texels = 128 * 128;
  const AlgorithmFrame a = render_algorithm(algo, scene, eye, settings);
  ProbeErrors e;
  e.mismatch = a.mismatch;
  for (size_t i = 0; i < eye.hits.pixel_count(); ++i) {
    if (!eye.hits.hit[i]) continue;
    const Vec3& x = eye.hits.position[i];
    const Vec3& n = eye.hits.normal[i];
    const size_t pi = size_t(a.partition[i]);
    const Partition& part = a.plan.partitions[pi];
    const MapPoint mp = part.map(x);
    const long ti = long(std::clamp(std::floor(mp.s * part.res_s), 0.0, part.res_s - 1.0));
    const long tj = long(std::clamp(std::floor(mp.t * part.res_t), 0.0, part.res_t - 1.0));
    const double s_c = (double(ti) + 0.5) / part.res_s;
    const double p_c = a.row_p[pi][size_t(tj)];
    const double t_c = part.warp.t_of_p(p_c);
    auto texels_off = [&](const Vec3& q) {
      const MapPoint m = part.map(q);
      return std::max(std::abs(m.s - s_c) * part.res_s, std::abs(m.t - t_c) * part.res_t);
    };
    Vec3 q;
    if (!plane_point_at_map_position(part, x, n, s_c, p_c, q)) {
      ADD_FAILURE() << "no plane point for pixel " << i;
      continue;
    }
    EXPECT_LT(std::abs(glm::dot(q - x, n)), 1e-9 * (1 + glm::length(q - x))) << "off the plane";
    e.exact = std::max(e.exact, texels_off(q));
    Vec3 step(0.0);
    if (plane_step_for_map_step(part, x, n, s_c - mp.s, t_c - mp.t, step))
      e.linear = std::max(e.linear, texels_off(x + step));
    ++e.points;
  }
  return e;
}

// F1 (docs/robustness.md): fp+p at gamma = 0, f/n = 1e5. The far rows of the side maps hold
// texels up to 252 pixels across (report: max m_d 252), over which the map is far from linear on
// the ground plane; a thin pole shadow through a row's centres darkens the whole row. The
// linear step put the probe up to 0.3 texel from the texel centre, off that strip, so 25 such
// aliasing pixels read as "beyond one texel".
TEST(TexelProbe, LandsOnTheTexelCentreUnderAStrongPerspectiveWarp) {
  const ProbeErrors e = probe_errors("fp+p", 0.0);
  EXPECT_GT(e.points, 1000u);
  EXPECT_LT(e.exact, 1e-6);
  EXPECT_GT(e.linear, 0.1) << "the linear step was good enough here after all";
  EXPECT_GE(e.mismatch.false_shadow, 20u);  // the aliasing along the thin shadows is there
  EXPECT_EQ(e.mismatch.beyond_one_texel, 0u);
  std::printf("fp+p: linear step up to %.3f texel off, exact %.1e\n", e.linear, e.exact);
}

// F2: fp+logp at gamma = theta - 1e-3 = 29.999 degrees, f/n = 1e5 (k = 4.8e4, side maps only 6
// texels across): the linear step, and the texel centre taken in t instead of the exp unit's
// row position, missed a strip 0.025 texel away from the centre.
TEST(TexelProbe, LandsOnTheRowTheLogRasterizerTested) {
  const ProbeErrors e = probe_errors("fp+logp", 30.0 - 1e-3);
  EXPECT_GT(e.points, 1000u);
  EXPECT_LT(e.exact, 1e-6);
  EXPECT_GT(e.linear, 0.01) << "the linear step was good enough here after all";
  EXPECT_GE(e.mismatch.false_shadow, 1u);
  EXPECT_EQ(e.mismatch.beyond_one_texel, 0u);
  std::printf("fp+logp: linear step up to %.3f texel off, exact %.1e\n", e.linear, e.exact);
}

// The scene of Geometry.TriangleCrossingThePointLightPlane (tests/robustness), without the box:
// a ground, and a wall at x = -2 (8 m tall, from z = 5 to -15) past a point light at (0, 5, -3),
// seen from (0, 2, 10).
struct LampScene {
  View view;
  Light light;
  Scene scene;
  LampScene() {
    view = test::ground_view();  // the view of Geometry.TriangleCrossingThePointLightPlane
    light.kind = LightKind::point;
    light.position = Vec3(0, 5, -3);
    append_quad(scene, Vec3(-30, 0, -30), Vec3(-30, 0, 30), Vec3(30, 0, 30), Vec3(30, 0, -30));
    append_quad(scene, Vec3(-2, 0, 5), Vec3(-2, 0, -15), Vec3(-2, 8, -15), Vec3(-2, 8, 5));
    scene.compute_bounds();
  }
};

// F4: a point light lying on a surface. A probe's shadow ray aimed at the light from the
// surface point but started from the offset origin ends beside the light, past the surface
// through it, and hits that surface: every probe came back shadowed, so aliasing at the wall's
// true shadow edge counted as beyond one texel (2-3 pixels in the geometry test). The probes
// now go through the truth's own lit_by, aimed from the origin. A horizontal tile with the
// light at its centre changes neither the truth (rays from below reach the light without
// crossing it) nor the map (it is edge-on to the light), so the classes must not change.
TEST(TexelProbe, PointLightOnASurface) {
  const LampScene base;
  Scene with_tile = base.scene;
  append_quad(with_tile, Vec3(-0.5, 5, -3.5), Vec3(-0.5, 5, -2.5), Vec3(0.5, 5, -2.5),
              Vec3(0.5, 5, -3.5));
  with_tile.compute_bounds();
  ASSERT_EQ(with_tile.bounds.lo, base.scene.bounds.lo);  // the same plan with and without it
  ASSERT_EQ(with_tile.bounds.hi, base.scene.bounds.hi);
  ShadowSettings settings;
  settings.texels = 128 * 128;
  const RayCaster base_caster(base.scene), tile_caster(with_tile);
  const EyeFrame base_eye = trace_eye_frame(base_caster, base.view, base.light);
  const EyeFrame tile_eye = trace_eye_frame(tile_caster, base.view, base.light);
  for (const char* algo : {"fp+p", "fp+logp"}) {
    SCOPED_TRACE(algo);
    const AlgorithmFrame a = render_algorithm(algo, base.scene, base_eye, settings);
    const AlgorithmFrame b = render_algorithm(algo, with_tile, tile_eye, settings);
    EXPECT_GT(a.mismatch.false_lit, 0u);  // aliasing in true shadow, for the probes to explain
    EXPECT_EQ(a.mismatch.beyond_one_texel, 0u);
    EXPECT_EQ(b.mismatch.false_lit, a.mismatch.false_lit);
    EXPECT_EQ(b.mismatch.false_shadow, a.mismatch.false_shadow);
    EXPECT_EQ(b.mismatch.beyond_one_texel, 0u);
  }
}

// The lookup's receiver plane (frame.cpp) when the texel centre's light ray never meets it in
// front of the light. At 32 x 32 texels fp+p gives the far face a 1 x 1 map; the ray through
// its centre runs parallel to the wall (x = 0 while the wall is at x = -2), so the wall's plane
// "at the texel centre" is at infinity, and its linear depth extrapolated to 1.03, past the
// ground's 0.996 stored there: 41 wall pixels, lit in truth with nothing between them and the
// light, came out shadowed, 8 of them beyond one texel. They now compare their own depth.
TEST(TexelProbe, ReceiverPlaneMissingTheTexelCentreRay) {
  const LampScene lamp;
  const RayCaster caster(lamp.scene);
  const EyeFrame eye = trace_eye_frame(caster, lamp.view, lamp.light);
  ShadowSettings settings;
  settings.texels = 32 * 32;
  const AlgorithmFrame a = render_algorithm("fp+p", lamp.scene, eye, settings);
  bool one_texel_far_map = false;
  for (const Partition& p : a.plan.partitions)
    one_texel_far_map = one_texel_far_map || (p.label == "far" && p.res_s * p.res_t == 1);
  EXPECT_TRUE(one_texel_far_map) << "the case this test is about is gone";
  uint64_t wall_false_shadows = 0;
  for (size_t i = 0; i < eye.hits.pixel_count(); ++i)
    if (eye.hits.hit[i] && eye.hits.normal[i].x > 0.5 && eye.truth[i] == kLit &&
        a.lit[i] == kShadowed)
      ++wall_false_shadows;
  EXPECT_EQ(wall_false_shadows, 0u);
  EXPECT_EQ(a.mismatch.beyond_one_texel, 0u);
}

}  // namespace
}  // namespace logpsm
