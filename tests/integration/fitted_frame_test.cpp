// Whole frames with plans fitted to the visible receivers (shadow.fit = visible;
// docs/parameterizations.md, "Fitting to the visible receivers"), checked against Embree truth:
// a caster outside the view still shadows the receivers it hides from the light, every
// partition left in a fitted plan is selected by a visible pixel, and a view of one pixel works.
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace logpsm {
namespace {

// A 100 m ground square at y = 0 and a wall 10 m tall at x in [-1, 1], z in [-4, 4].
Scene ground_and_wall() {
  Scene s;
  s.name = "ground-and-wall";
  append_quad(s, Vec3(-50, 0, -50), Vec3(-50, 0, 50), Vec3(50, 0, 50), Vec3(50, 0, -50));
  append_box(s, Vec3(-1, 0, -4), Vec3(1, 10, 4));
  s.compute_bounds();
  return s;
}

// Straight down from 5 m above (12, 0, 0), fov 60 degrees: the ground x in 12 +- 2.9,
// z in +- 2.9 (5 tan 30 = 2.89), and none of the wall (x <= 1).
View down_view(int width, int height) {
  View v;
  v.eye = {12, 5, 0};
  v.forward = {0, -1, 0};
  v.up = {0, 0, -1};
  v.fov_y = 60 * std::numbers::pi / 180;
  v.near = 0.1;
  v.far = 100;
  v.width = width;
  v.height = height;
  return v;
}

// The light travels along +x and down at slope 1/2: the wall's top edge (x = 1, y = 10) casts
// to x = 1 + 10 / 0.5 = 21, so the wall's shadow covers the view's ground for |z| < 4.
Light low_light() {
  Light l;
  l.direction = glm::normalize(Vec3(1, -0.5, 0));
  return l;
}

ShadowSettings fitted_settings(uint64_t texels) {
  ShadowSettings s;
  s.texels = texels;
  s.fit = PlanFit::visible;
  return s;
}

// The wall is outside the view and outside every fitted map's receivers; its shadow on the
// visible ground must still be found: the fitted map keeps the casters between the light and
// its receivers. In the truth, the band |z| < 4 of the view is shadowed (the view's ground
// spans |z| < 2.9, so every visible pixel is); a lookup that lost the wall would see it lit.
TEST(FittedFrame, CasterOutsideTheViewStillShadows) {
  const Scene scene = ground_and_wall();
  const RayCaster caster(scene);
  const EyeFrame eye = trace_eye_frame(caster, down_view(64, 64), low_light());
  ASSERT_EQ(eye.visible_pixels, 64u * 64u);
  uint64_t truth_shadowed = 0;
  for (uint8_t t : eye.truth) truth_shadowed += t == kShadowed;
  ASSERT_EQ(truth_shadowed, eye.visible_pixels);  // the whole view lies in the wall's shadow
  for (const char* algo : {"standard", "logp", "zp4+logp", "fp+logp", "fpcs+logp"}) {
    const AlgorithmFrame a = render_algorithm(algo, scene, eye, fitted_settings(128 * 128));
    EXPECT_EQ(a.plan.fit, PlanFit::visible) << algo;
    EXPECT_EQ(a.outside_map_pixels, 0u) << algo;
    uint64_t lit = 0;
    for (uint8_t v : a.lit) lit += v == kLit;
    EXPECT_EQ(lit, 0u) << algo << ": pixels in the wall's shadow looked up as lit";
  }
}

// A ground view partly in the wall's shadow: every partition a fitted plan keeps is selected by
// some visible pixel (texels_selected is the whole allocation), while the frustum-fitted plan of
// the same frame leaves z-partitioning's slabs above the ground unselected.
TEST(FittedFrame, EveryPartitionLeftIsSelected) {
  const Scene scene = ground_and_wall();
  const RayCaster caster(scene);
  View v = down_view(96, 72);
  v.eye = {12, 3, 3};  // the ground z in 3 +- 2.3: the wall's shadow edge z = 4 crosses it
  const EyeFrame eye = trace_eye_frame(caster, v, low_light());
  ASSERT_EQ(eye.visible_pixels, 96u * 72u);
  for (const char* algo : {"logp", "zp8+logp", "fp+logp", "fpcs+logp"}) {
    const AlgorithmFrame a = render_algorithm(algo, scene, eye, fitted_settings(256 * 256));
    uint64_t allocated = 0;
    for (const Partition& p : a.plan.partitions) allocated += uint64_t(p.res_s) * p.res_t;
    EXPECT_EQ(a.plan.fit, PlanFit::visible) << algo;
    EXPECT_EQ(a.texels_selected, allocated) << algo;
    EXPECT_EQ(a.outside_map_pixels, 0u) << algo;
    EXPECT_EQ(a.mismatch.beyond_one_texel, 0u) << algo;
  }
  // The frustum's plan of the same frame: the body reaches from the near plane (0.1) down to the
  // ground, and the view looks straight down, so every visible point lies at eye depth 3 and
  // selects zp8's last slab; the seven others get texels no pixel looks up.
  ShadowSettings frustum = fitted_settings(256 * 256);
  frustum.fit = PlanFit::frustum;
  const AlgorithmFrame f = render_algorithm("zp8+logp", scene, eye, frustum);
  uint64_t allocated = 0;
  for (const Partition& p : f.plan.partitions) allocated += uint64_t(p.res_s) * p.res_t;
  EXPECT_LT(f.texels_selected, allocated);
}

// A view of one pixel: one receiver; the plan has one partition per selected map, finite, and
// the pixel's answer is the truth's.
TEST(FittedFrame, OnePixel) {
  const Scene scene = ground_and_wall();
  const RayCaster caster(scene);
  for (const Vec3 eye_pos : {Vec3(12, 5, 0), Vec3(12, 5, 6)}) {  // in the shadow; out of it
    View v = down_view(1, 1);
    v.eye = eye_pos;
    const EyeFrame eye = trace_eye_frame(caster, v, low_light());
    ASSERT_EQ(eye.visible_pixels, 1u);
    for (const char* algo : {"standard", "p", "logp", "zp5+logp", "fp+logp", "fpcs+logp"}) {
      const std::string where = std::string(algo) + " z " + std::to_string(eye_pos.z);
      const AlgorithmFrame a = render_algorithm(algo, scene, eye, fitted_settings(64 * 64));
      EXPECT_EQ(a.plan.fit, PlanFit::visible) << where;
      EXPECT_EQ(a.plan.partitions.size(), 1u) << where;
      EXPECT_EQ(a.outside_map_pixels, 0u) << where;
      EXPECT_EQ(a.lit[0], eye.truth[0]) << where;
      for (const Partition& p : a.plan.partitions)
        EXPECT_TRUE(std::isfinite(p.S) && p.S > 0) << where;
    }
  }
}

}  // namespace
}  // namespace logpsm
