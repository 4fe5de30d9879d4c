// End-to-end frames on the small plane-poles scene, checked against Embree truth
// (docs/design.md sec. 9, whole-library tests).
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The poles seen from above at about 20 degrees, so that their shadows on the ground are long
// and many pixels see them (the scene's default view looks across the plane at eye height).
View overlooking_view() {
  ViewLightSpec spec;
  spec.camera_position = Vec3(-25, 10, 25);
  spec.camera_target = Vec3(0, 0, 0);
  return resolve_view(spec, default_view("plane-poles"));
}

struct Fixture {
  Scene scene = make_plane_poles(7);
  View view = overlooking_view();
  RayCaster caster{scene};

  EyeFrame frame(double gamma_deg, double azimuth_deg, const View& v) {
    Light light;
    light.direction = -to_light_from_angles(v, gamma_deg * kDeg, azimuth_deg * kDeg);
    return trace_eye_frame(caster, v, light);
  }
  EyeFrame frame(double gamma_deg, double azimuth_deg) {
    return frame(gamma_deg, azimuth_deg, view);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

ShadowSettings settings(uint64_t texels) {
  ShadowSettings s;
  s.texels = texels;
  return s;
}

// With a sensible bias every mismatch is aliasing at a shadow edge: no acne, no light leaks.
// Two criteria: (1) beyond_one_texel == 0 everywhere: every mismatch has a change of true
// visibility within one texel of it in the shadow map; (2) away_from_edge == 0 (all within
// 2 pixels of a visible true edge) where projected texels are small against 2 pixels (p95 of m_d
// below 1.5). Where texels project to many pixels, aliasing legitimately reaches farther, and an
// edge hidden behind its occluder (a pole's base) is not visible in the image at all.
TEST(PlanePoles, MismatchesLieNearTrueShadowEdges) {
  Fixture& f = fixture();
  uint64_t small_texel_cases = 0;
  for (double az : {0.0, 40.0}) {
    const EyeFrame eye = f.frame(70, az);
    ASSERT_GT(eye.visible_pixels, 100000u);
    for (uint64_t side : {512, 2048}) {
      for (const char* algo : {"standard", "po", "p", "logp"}) {
        const AlgorithmFrame a = render_algorithm(algo, f.scene, eye, settings(side * side));
        EXPECT_EQ(a.mismatch.beyond_one_texel, 0u) << algo << " az " << az << " " << side;
        EXPECT_TRUE(a.refinement_complete);
        EXPECT_EQ(a.outside_map_pixels, 0u) << algo;
        EXPECT_LT(a.mismatch.fraction(), 0.01) << algo;
        if (a.m_d_stats.p95 < 1.5 && az == 0.0) {
          ++small_texel_cases;
          EXPECT_EQ(a.mismatch.away_from_edge, 0u) << algo << " az " << az << " " << side;
        }
      }
    }
  }
  EXPECT_GE(small_texel_cases, 3u);  // the second criterion was exercised
}

// Seen at eye height across the plane the projected texels are long (m_d up to ~50 px at 512^2
// texels), so aliasing reaches beyond 2 pixels; it must still stay within one texel.
TEST(PlanePoles, GrazingViewMismatchesStayWithinOneTexelOfEdges) {
  Fixture& f = fixture();
  const EyeFrame eye = f.frame(70, 40, default_view("plane-poles"));
  for (const char* algo : {"standard", "po", "p", "logp"}) {
    const AlgorithmFrame a = render_algorithm(algo, f.scene, eye, settings(512 * 512));
    EXPECT_GT(a.mismatch.false_lit + a.mismatch.false_shadow, 0u) << algo;  // aliasing exists
    EXPECT_EQ(a.mismatch.beyond_one_texel, 0u) << algo;
    EXPECT_EQ(a.outside_map_pixels, 0u) << algo;
  }
}

// More texels, fewer mismatches: strictly falling over four budgets (each 4x the last).
TEST(PlanePoles, MismatchFallsAsTexelsGrow) {
  Fixture& f = fixture();
  const EyeFrame eye = f.frame(70, 30);
  for (const char* algo : {"standard", "logp"}) {
    uint64_t previous = ~0ull;
    for (uint64_t side : {128, 256, 512, 1024}) {
      const AlgorithmFrame a = render_algorithm(algo, f.scene, eye, settings(side * side));
      const uint64_t m = a.mismatch.false_lit + a.mismatch.false_shadow;
      EXPECT_LT(m, previous) << algo << " at " << side << "^2 texels";
      previous = m;
    }
  }
}

// An overhead light (gamma = 90) is LogP's best case: fewer mismatches than the standard map
// at the same texel budget (Table IV: S = 5.98 against 8.65e5 for the full frustum).
TEST(PlanePoles, LogPBeatsStandardForOverheadLight) {
  Fixture& f = fixture();
  const EyeFrame eye = f.frame(90, 0);
  const AlgorithmFrame standard = render_algorithm("standard", f.scene, eye, settings(512 * 512));
  const AlgorithmFrame logp = render_algorithm("logp", f.scene, eye, settings(512 * 512));
  const uint64_t ms = standard.mismatch.false_lit + standard.mismatch.false_shadow;
  const uint64_t ml = logp.mismatch.false_lit + logp.mismatch.false_shadow;
  EXPECT_LT(ml, ms);
  EXPECT_LT(logp.plan.storage_factor, standard.plan.storage_factor);
  EXPECT_LT(logp.m_d_stats.max, standard.m_d_stats.max);
}

}  // namespace
}  // namespace logpsm
