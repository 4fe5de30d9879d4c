// One facing tolerance for the truth and the lookup (scene/scene.h, faces_light): a wall
// edge-on to the light is unlit on both sides, whichever sign the rounding of the light
// direction gives n . l, so that azimuth 0 and 360 (a light moved by 3.5e-16) give the same
// frame. On town's default view at gamma 45 the side walls of the street are edge-on at azimuth
// 0; before the shared tolerance the truth called them lit at 360 (n . l = +3e-16) and the map
// shadowed, 2.1% mismatch against 0.57% at azimuth 0.
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(FacingTolerance, AzimuthZeroAndFullTurnGiveTheSameFrame) {
  const Scene scene = make_procedural("town", 1);
  View view = default_view("town");
  view.width = 128;
  view.height = 128;
  const RayCaster caster(scene);
  ShadowSettings settings;
  settings.texels = 256 * 256;
  std::vector<AlgorithmFrame> frames;
  std::vector<EyeFrame> eyes;
  for (double azimuth : {0.0, 360.0}) {
    Light light;
    light.direction = -to_light_from_angles(view, 45 * kDeg, azimuth * kDeg);
    eyes.push_back(trace_eye_frame(caster, view, light));
    frames.push_back(render_algorithm("logp", scene, eyes.back(), settings));
  }
  // The light really did move, by rounding only.
  const double moved = glm::length(eyes[0].light.direction - eyes[1].light.direction);
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 1e-14);
  size_t truth_differs = 0, map_differs = 0;
  for (size_t i = 0; i < eyes[0].truth.size(); ++i) {
    truth_differs += eyes[0].truth[i] != eyes[1].truth[i];
    map_differs += frames[0].lit[i] != frames[1].lit[i];
  }
  EXPECT_EQ(truth_differs, 0u);
  EXPECT_EQ(map_differs, 0u);
  EXPECT_EQ(frames[0].mismatch.false_lit + frames[0].mismatch.false_shadow,
            frames[1].mismatch.false_lit + frames[1].mismatch.false_shadow);
  EXPECT_EQ(frames[0].mismatch.beyond_one_texel, frames[1].mismatch.beyond_one_texel);
}

// The truth and the lookup agree on every point whose n . l is within the tolerance of zero:
// both call it unlit.
TEST(FacingTolerance, EdgeOnIsUnlitInTruthAndLookup) {
  const Vec3 n(1, 0, 0);
  EXPECT_FALSE(faces_light(n, Vec3(3e-16, 1, 0)));
  EXPECT_FALSE(faces_light(n, Vec3(-3e-16, 1, 0)));
  EXPECT_FALSE(faces_light(n, Vec3(0.5 * kFacingTolerance, 1, 0)));
  EXPECT_TRUE(faces_light(n, Vec3(2 * kFacingTolerance, 1, 0)));
  // A point light's unnormalised direction is scaled, not compared raw.
  EXPECT_FALSE(faces_light(n, Vec3(3e-4, 1000, 0)));  // n . l = 3e-7 after normalising
  EXPECT_TRUE(faces_light(n, Vec3(3e-2, 1000, 0)));   // 3e-5
}

}  // namespace
}  // namespace logpsm
