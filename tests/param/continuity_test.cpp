// S over gamma is continuous for every algorithm except where the paper documents a jump
// (FPcs, where a face starts being split: Sec. 7, "a small rise in FPcs+LogP can be seen at
// gamma = theta where a new face partition appears and is split"), and every hard direction
// gives finite factors.
#include "logpsm/core/error.h"
#include "logpsm/param/plan.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

View view(double fn) {
  View v;
  v.eye = {0, 0, 0};
  v.forward = {0, 0, -1};
  v.up = {0, 1, 0};
  v.fov_y = 60 * kDeg;
  v.near = 1;
  v.far = fn;
  v.width = v.height = 512;
  return v;
}

double storage(const std::string& algo, const View& v, double gamma_deg, double az_deg) {
  PlanInputs in;
  in.view = v;
  in.clip_to_scene = false;
  in.light.direction = -to_light_from_angles(v, gamma_deg * kDeg, az_deg * kDeg);
  return build_plan(algo, in).storage_factor;
}

// Continuity by refinement: take the largest step in log S on a 1-degree grid over (0, 180)
// (the endpoints are excluded: there the light-space frame of the single maps is undefined and
// its limit depends on the azimuth of approach); refine that interval tenfold. For a continuous
// S the largest step shrinks about tenfold; at a jump it stays.
TEST(StorageFactorContinuity, SmallerStepsShrinkTheLargestJump) {
  const View v = view(1000);
  for (const char* algo : {"standard", "po", "p", "logp", "zp5", "zp5+p", "zp5+logp", "fp+p",
                           "fpc+p", "fp+logp", "fpc+logp", "bound"}) {
    for (double az : {0.0, 30.0, 90.0}) {
      double worst = 0, worst_at = 1;
      double prev = storage(algo, v, 1.0, az);
      for (int i = 2; i <= 179; ++i) {
        const double s = storage(algo, v, i, az);
        const double jump = std::abs(std::log(s / prev));
        if (jump > worst) {
          worst = jump;
          worst_at = i - 1;
        }
        prev = s;
      }
      double refined = 0;
      prev = storage(algo, v, worst_at, az);
      for (int k = 1; k <= 10; ++k) {
        const double s = storage(algo, v, worst_at + 0.1 * k, az);
        refined = std::max(refined, std::abs(std::log(s / prev)));
        prev = s;
      }
      EXPECT_TRUE(worst < 0.02 || refined < 0.35 * worst)
          << algo << " az " << az << ": jump " << worst << " at gamma " << worst_at
          << " refines only to " << refined;
    }
  }
}

// FPcs does jump where a face is first split (documented by the paper near gamma = theta).
TEST(StorageFactorContinuity, FPcsJumpsWhereAFaceIsSplit) {
  const View v = view(1000);
  double worst_refined = 0;
  for (double g = 20; g < 40; g += 0.5) {
    const double a = storage("fpcs+logp", v, g, 30), b = storage("fpcs+logp", v, g + 0.5, 30);
    if (std::abs(std::log(b / a)) > 0.1) {
      double prev = a;
      for (int k = 1; k <= 50; ++k) {
        const double s = storage("fpcs+logp", v, g + 0.01 * k, 30);
        worst_refined = std::max(worst_refined, std::abs(std::log(s / prev)));
        prev = s;
      }
    }
  }
  EXPECT_GT(worst_refined, 0.1);  // a step that does not shrink with the grid: a jump
}

bool finite_plan(const ShadowPlan& plan) {
  if (!std::isfinite(plan.storage_factor) || plan.partitions.empty()) return false;
  for (const Partition& p : plan.partitions) {
    if (!std::isfinite(p.R_s) || !std::isfinite(p.R_t) || !std::isfinite(p.S) || p.S <= 0)
      return false;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(p.light_matrix[c][r])) return false;
    if (p.res_s < 1 || p.res_t < 1) return false;
  }
  return true;
}

const char* const kAll[] = {"standard", "po",       "p",         "logp",  "zp5",
                            "zp5+p",    "zp5+logp", "fp+p",      "fpc+p", "fpcs+p",
                            "fp+logp",  "fpc+logp", "fpcs+logp", "bound"};

// The hard directions (light along the view and against it, at the frustum's edge) at f/n up
// to 1e5: finite R, S and matrices for every algorithm.
TEST(HardCases, HardDirectionsGiveFiniteFactors) {
  const double theta = 30;
  for (double fn : {10.0, 1000.0, 1e5}) {
    const View v = view(fn);
    for (double g : {0.0, 1e-6, theta - 1e-3, theta + 1e-3, 90.0, 180 - 1e-6, 180.0})
      for (double az : {0.0, 45.0, 90.0})
        for (const char* algo : kAll) {
          PlanInputs in;
          in.view = v;
          in.clip_to_scene = false;
          in.light.direction = -to_light_from_angles(v, g * kDeg, az * kDeg);
          EXPECT_TRUE(finite_plan(build_plan(algo, in)))
              << algo << " fn " << fn << " gamma " << g << " az " << az;
        }
  }
}

// A directional light exactly parallel to a face plane (the bottom face at gamma = 90 - theta
// below the view, the left face edge-on at azimuth 90), and point lights inside the frustum, on
// a face plane, on the frustum's boundary (a corner, an edge) and far away.
TEST(HardCases, LightsOnFacePlanesAndBoundaries) {
  const View v = view(1000);
  const auto c = v.frustum_corners();
  const Vec3 bottom_normal = glm::normalize(glm::cross(c[1] - c[0], c[4] - c[0]));
  for (const Vec3& d : {glm::normalize(c[4] - c[0]), glm::normalize(c[5] - c[1]),
                        glm::normalize(glm::cross(bottom_normal, Vec3(1, 0, 0)))}) {
    for (const char* algo : kAll) {
      PlanInputs in;
      in.view = v;
      in.clip_to_scene = false;
      in.light.direction = d;
      EXPECT_TRUE(finite_plan(build_plan(algo, in))) << algo;
    }
  }
  const Vec3 on_face_plane = 0.5 * (c[0] + c[5]) + Vec3(0, 0, 0);  // on the bottom face
  for (const Vec3& pos : {Vec3(0, 0, -50), on_face_plane, c[6], 0.5 * (c[2] + c[6]),
                          Vec3(0, 0, 0.5) /* behind the eye */, Vec3(3e4, 2e4, -1e4)}) {
    for (const char* algo : {"fp+p", "fp+logp", "bound"}) {
      PlanInputs in;
      in.view = v;
      in.clip_to_scene = false;
      in.light.kind = LightKind::point;
      in.light.position = pos;
      EXPECT_TRUE(finite_plan(build_plan(algo, in)))
          << algo << " light at " << pos.x << "," << pos.y << "," << pos.z;
    }
    PlanInputs in;
    in.view = v;
    in.light.kind = LightKind::point;
    in.light.position = pos;
    EXPECT_THROW(build_plan("logp", in), InputError);
  }
}

}  // namespace
}  // namespace logpsm
