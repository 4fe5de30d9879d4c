// Continuity in the light direction: gamma swept finely over [0, 180] degrees, plus offsets of
// 1e-3 to 1e-7 degrees on both sides of every threshold of the planner, on plane-poles (64 x 48
// pixels, 128 x 128 texels, f/n = 1000), for every algorithm, with the default hardware
// configuration and with the exact exp unit. Asserted:
//  - neighbouring directions of the fine sweep differ in mismatching pixels by at most
//    kMaxStepChange (a shadow moves by a fraction of a pixel per step here);
//  - the two sides of a threshold, and a threshold and its sides, by at most kMaxThresholdChange;
//  - the default exp unit is error-neutral: at every direction its mismatch count is within 5%
//    (relative) or 0.01% of the pixels, whichever is larger, of the same plan with the exact
//    unit, plus kKnifeEdgePixels (below).
// docs/robustness.md, "Continuity in gamma", has the measured distribution behind the bounds.
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"
#include "robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTheta = 30.0;  // half the vertical field of view (fov 60, wider than tall)

// The steps of the fine sweep: 2000 over [0, 180] (0.09 degrees).
constexpr int kSteps = 2000;

// Thresholds of the planner in degrees (lib/param/warp.cpp ShapingFunction::eta, with
// gamma_c = theta + 0.3 (90 - theta); face partitioning's face sets change where the light
// crosses a face plane of the frustum, 90 -+ theta): each with its mirror 180 - g.
std::vector<double> thresholds() {
  const double gc = kTheta + 0.3 * (90.0 - kTheta);
  std::vector<double> g = {0.0, kTheta / 3, kTheta / 2, kTheta, gc, 90.0 - kTheta, 90.0};
  const size_t n = g.size();
  for (size_t i = 0; i < n; ++i) g.push_back(180.0 - g[i]);
  return g;
}

// Mismatching pixels out of about 2,900 visible; bounds measured with the exact unit, where a
// step of 0.09 degrees changed the count by at most 7 (docs/robustness.md), with margin.
constexpr int kMaxStepChange = 10;
constexpr int kMaxThresholdChange = 4;
// A pixel whose receiver-plane depth lies within the change of one row position of the stored
// depth flips with any change of the rows (docs/hardware-model.md, "Exp unit"): allowed once.
constexpr int kKnifeEdgePixels = 1;

View continuity_view() {
  ViewLightSpec spec;
  spec.camera_position = Vec3(-40, 2, 40);
  spec.camera_target = Vec3(0, 6, 0);
  spec.fov_deg = 2 * kTheta;
  spec.far = 150;
  spec.fn = 1000;
  spec.width = 64;
  spec.height = 48;
  return resolve_view(spec, default_view("plane-poles"));
}

const std::vector<std::string>& algorithms() {
  static const std::vector<std::string> names = {
      "standard", "p",     "po",     "logp",    "zp5",      "zp5+p",    "zp5+logp",
      "fp+p",     "fpc+p", "fpcs+p", "fp+logp", "fpc+logp", "fpcs+logp"};
  return names;
}

// Under AddressSanitizer (CI's second stage, 5-10x slower) the fine sweep keeps only the steps
// within 1 degree of a threshold, where the planner changes form: the same bounds on a fifth of
// the directions. The release stage runs the whole sweep.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kNearThresholdsOnly = true;
#else
constexpr bool kNearThresholdsOnly = false;
#endif

// The directions: the fine sweep, then the threshold offsets, sorted.
std::vector<double> sweep_gammas() {
  std::vector<double> gammas;
  for (int i = 0; i <= kSteps; ++i) {
    const double g = 180.0 * i / kSteps;
    bool near = !kNearThresholdsOnly;
    for (double t : thresholds()) near = near || std::abs(g - t) <= 1.0;
    if (near) gammas.push_back(g);
  }
  for (double g : thresholds())
    for (double d : {1e-3, 1e-5, 1e-7})
      for (double side : {-1.0, 1.0}) {
        const double x = g + side * d;
        if (x >= 0 && x <= 180) gammas.push_back(x);
      }
  std::sort(gammas.begin(), gammas.end());
  gammas.erase(std::unique(gammas.begin(), gammas.end()), gammas.end());
  return gammas;
}

bool fine_step(double g) {
  const double steps = g / 180.0 * kSteps;
  return std::abs(steps - std::nearbyint(steps)) < 1e-9;
}

int64_t mismatching(const AlgorithmFrame& a) {
  return int64_t(a.mismatch.false_lit + a.mismatch.false_shadow);
}

// Continuity of one sequence of mismatch counts over sweep_gammas(); returns the largest change
// between neighbouring fine steps.
int64_t expect_continuous(const std::vector<double>& gammas, const std::vector<int64_t>& counts,
                          const std::string& what) {
  int64_t worst_step = 0;
  double previous_fine = -1;
  int64_t previous_fine_count = 0;
  for (size_t i = 0; i < gammas.size(); ++i) {
    const double g = gammas[i];
    const int64_t c = counts[i];
    if (fine_step(g)) {
      // Neighbouring steps only (the sanitizer build's sweep has gaps between thresholds).
      if (previous_fine >= 0 && g - previous_fine < 1.5 * 180.0 / kSteps) {
        worst_step = std::max(worst_step, std::abs(c - previous_fine_count));
        EXPECT_LE(std::abs(c - previous_fine_count), kMaxStepChange)
            << what << " gamma " << previous_fine << " -> " << g;
      }
      previous_fine = g;
      previous_fine_count = c;
    }
    // Threshold offsets: against the neighbouring direction at most 2e-3 degrees away.
    if (i > 0 && g - gammas[i - 1] <= 2e-3) {
      EXPECT_LE(std::abs(c - counts[i - 1]), kMaxThresholdChange)
          << what << " gamma " << gammas[i - 1] << " -> " << g;
    }
  }
  return worst_step;
}

class GammaContinuity : public ::testing::TestWithParam<std::string> {};

TEST_P(GammaContinuity, ContinuousAndErrorNeutral) {
  const std::string& algorithm = GetParam();
  const std::vector<double> gammas = sweep_gammas();
  const Scene scene = make_plane_poles(3);
  const RayCaster caster(scene);
  const View view = continuity_view();
  ShadowSettings table_lerp;
  table_lerp.texels = 128 * 128;
  ShadowSettings exact = table_lerp;
  exact.raster.exp.mode = hw::ExpMode::exact;
  std::vector<int64_t> default_counts, exact_counts;
  uint64_t pixels = 0;
  for (double g : gammas) {
    Light light;
    light.direction = -to_light_from_angles(view, g * kDeg, 0.0);
    const EyeFrame eye = trace_eye_frame(caster, view, light);
    pixels = eye.visible_pixels;
    default_counts.push_back(mismatching(render_algorithm(algorithm, scene, eye, table_lerp)));
    exact_counts.push_back(mismatching(render_algorithm(algorithm, scene, eye, exact)));
  }
  const int64_t worst_default = expect_continuous(gammas, default_counts, algorithm + " default");
  const int64_t worst_exact = expect_continuous(gammas, exact_counts, algorithm + " exact");
  if (std::getenv("LOGPSM_PRINT_CONTINUITY"))
    std::printf("%-10s largest step change %lld (default), %lld (exact) of %llu pixels\n",
                algorithm.c_str(), static_cast<long long>(worst_default),
                static_cast<long long>(worst_exact), static_cast<unsigned long long>(pixels));
  // The default exp unit is error-neutral.
  for (size_t i = 0; i < gammas.size(); ++i) {
    const double reference = double(exact_counts[i]);
    const double allowed = std::max(0.05 * reference, 1e-4 * double(pixels)) + kKnifeEdgePixels;
    EXPECT_LE(std::abs(double(default_counts[i]) - reference), allowed)
        << algorithm << " gamma " << gammas[i] << ": default " << default_counts[i] << ", exact "
        << exact_counts[i];
  }
}

// The thresholds at full resolution: town's default view (f/n = 1000, theta = 30, so
// gamma_a = 15 and 180 - gamma_a = 165) with 1024 x 1024 texels, where the row table has
// enough rows for a row error of 2^-F / |c1| (the textbook exp unit) to show: there the default
// unit gave 5.07% mismatch at gamma = 15.00001 against the exact unit's 1.13%. LogP and
// z-partitioned LogP, default against exact, within the error-neutrality bound above.
TEST(GammaThresholds, DefaultExpUnitIsErrorNeutralOnTown) {
  const Scene scene = make_procedural("town", 1);
  View view = default_view("town");
  view.width = 128;
  view.height = 128;
  const RayCaster caster(scene);
  ShadowSettings table_lerp;  // 1024 x 1024 texels by default
  ShadowSettings exact = table_lerp;
  exact.raster.exp.mode = hw::ExpMode::exact;
  for (double g : {15.0 + 1e-5, 15.0 + 1e-3, 15.1, 120.0, 165.0 - 1e-5, 165.0 - 1e-3}) {
    Light light;
    light.direction = -to_light_from_angles(view, g * kDeg, 0.0);
    const EyeFrame eye = trace_eye_frame(caster, view, light);
    for (const char* algorithm : {"logp", "zp4+logp"}) {
      const double reference = double(mismatching(render_algorithm(algorithm, scene, eye, exact)));
      const double got = double(mismatching(render_algorithm(algorithm, scene, eye, table_lerp)));
      const double allowed =
          std::max(0.05 * reference, 1e-4 * double(eye.visible_pixels)) + kKnifeEdgePixels;
      EXPECT_LE(std::abs(got - reference), allowed)
          << algorithm << " gamma " << g << ": default " << got << ", exact " << reference;
    }
  }
}

std::string algorithm_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name)
    if (c == '+') c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(EveryAlgorithm, GammaContinuity, ::testing::ValuesIn(algorithms()),
                         algorithm_name);

}  // namespace
}  // namespace logpsm
