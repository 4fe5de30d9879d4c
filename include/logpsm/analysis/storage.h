#pragma once
// Storage factor S over light directions (Table IV), S(gamma) curves (Figs. 17, 30, 31) and
// spacing profiles along a face (Figs. 19-27), all computed through build_plan (the renderer's
// code path) on the paper's scene-independent setting: the whole view frustum
// (PlanInputs::clip_to_scene = false), a directional light, n_e = 1, f_e = f/n, square image.
#include "logpsm/analysis/face.h"
#include "logpsm/param/plan.h"

#include <optional>
#include <string>
#include <vector>

namespace logpsm::analysis {

// The name of the error-bound reference row (Sec. 4; not a build_plan algorithm).
inline constexpr const char* kBoundName = "bound";

// Table IV's rows in the paper's order, then the bound.
std::vector<std::string> table4_algorithms();
// Names the paper compares that build_plan may not accept yet (face partitioning). Used to tell
// "not implemented (yet)" from a typo.
bool is_paper_algorithm(const std::string& name);

// One light direction of the sampling grid and its share of the sphere's solid angle.
struct Direction {
  double gamma = 0, azimuth = 0;  // radians, the project's convention (scene/view_spec.h)
  double weight = 0;              // solid angle / (4 pi); the weights sum to 1
};
// Deterministic grid over the whole sphere of directions towards the light: gamma_i =
// i * 180 / (N - 1) degrees, i = 0..N-1 (N odd, so gamma = 90 is on the grid; an even N is
// raised by one), and for 0 < gamma < 180 the 2 (N - 1) azimuths j * 360 / (2 (N - 1)) (so
// azimuth 0, 90, 180, 270 are on it). The poles gamma = 0 and 180 are one direction each.
// Weights: the poles the cap of half a gamma step, every other point its cell
// [gamma_i +- step/2] x [azimuth_j, azimuth_j + azimuth step] (exact solid angles).
std::vector<Direction> sphere_grid(int n_gamma);
int grid_gamma_count(int requested);  // the N sphere_grid actually uses

PlanInputs analysis_inputs(const Frustum& fr, double gamma, double azimuth, bool cos_theta);

// S and the number of maps of one algorithm (or "bound") for one light direction.
struct Sample {
  double S = 0, R_s = 0, R_t = 0;  // R_s, R_t: the largest over the plan's partitions
  int maps = 0;
};
Sample evaluate(const std::string& algorithm, const Frustum& fr, double gamma, double azimuth,
                bool cos_theta);

struct Table4Row {
  std::string algorithm;
  enum class Status { ok, not_implemented, failed } status = Status::ok;
  std::string message;  // why not ok
  double min_s = 0, max_s = 0, mean_s = 0, mean_maps = 0;
  double rel_mean = 0;  // mean_s / the reference row's mean_s (0 when there is no reference)
  Direction argmin, argmax;
  int nonfinite = 0;  // samples whose S was NaN or infinite (reported, never averaged)
};
struct Table4 {
  double fn = 1000, fov_deg = 60;
  bool cos_theta = false;
  int n_gamma = 0, n_azimuth = 0, directions = 0;
  std::string rel_reference;  // the row rel_mean is relative to ("" if none)
  std::vector<Table4Row> rows;
  double seconds = 0;
};
Table4 compute_table4(double fn, double fov_deg, int samples, bool cos_theta,
                      const std::vector<std::string>& algorithms);

// S, R_s, R_t against gamma in [0, 180] degrees (steps + 1 values) at a fixed azimuth.
struct CurvePoint {
  std::string algorithm;
  double gamma_deg = 0, azimuth_deg = 0;
  Sample sample;
};
std::vector<CurvePoint> compute_curve(const std::vector<std::string>& algorithms, double fn,
                                      double fov_deg, int steps, double azimuth_deg,
                                      bool cos_theta);

// delta_b, delta_l and M-tilde along a face (see docs/analysis.md for the conventions).
struct FacePoint {
  double v = 0;
  Vec3 world;
  double d_e = 0, cos_phi_lx = 1, cos_phi_ly = 1;
  double delta_b_t = 0, delta_b_s = 0;  // Eq. 47 on the face plane, normalised by W_ly, W_lx
  double rho_b_t = 0, rho_b_s = 0;      // F_b's M-tilde (constant along t; rho_b,s(v) along s)
  bool has_plan = false;
  int partition = -1;
  double delta_l_t = 0, delta_l_s = 0, M_t = 0, M_s = 0;  // the algorithm's plan
};
struct FaceProfile {
  FaceId face = FaceId::near;
  bool selected = false;  // one of the faces Eq. 46 picks for this light
  FaceBound bound;
  std::string plan_note;  // why there are no plan columns, if there are none
  std::vector<FacePoint> points;
};
FaceProfile compute_face_profile(const Frustum& fr, FaceId face, const Light& light,
                                 const std::string& algorithm, int steps, bool cos_theta);

}  // namespace logpsm::analysis
