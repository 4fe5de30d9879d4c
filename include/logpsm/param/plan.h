#pragma once
// ShadowPlan: what an algorithm name turns into before any rasterization (docs/design.md sec. 5).
// A plan is plain data: partitions, each with the convex body of the view it covers, the light
// matrix M_s, the warp along t, the resolution and the analytic error factors R_s, R_t, S.
#include "logpsm/core/geometry.h"
#include "logpsm/param/warp.h"
#include "logpsm/scene/scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace logpsm {

enum class Parameterization { uniform, perspective, log_perspective };
const char* to_string(Parameterization p);

// What a plan's maps are fitted to (docs/parameterizations.md, "Fitting to the visible
// receivers"): the body (the view frustum clipped to the scene), or the points the eye pass sees,
// each partition to the visible points its selection rule gives it.
enum class PlanFit { frustum, visible };
const char* to_string(PlanFit f);

// Orthonormal light-space frame for a directional light: z along the direction the light
// travels (depth grows away from the light), y along the view direction projected onto the
// plane perpendicular to z (the axis the warps act on, pointing away from the eye), x = y cross z.
// When the view direction is (anti)parallel to the light (gamma = 0 or 180 degrees) y is taken
// from the camera's up vector instead; the warps are uniform there (k = 0), so the frame's
// orientation only affects how tightly the map is fitted.
struct LightFrame {
  Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  static LightFrame directional(const Vec3& light_direction, const View& view);
  Vec3 to_light_space(const Vec3& p) const {
    return {glm::dot(p, x), glm::dot(p, y), glm::dot(p, z)};
  }
};

// The image plane a map is parameterized on, as homogeneous rows: for a world point P (w = 1),
// x = rx.P / rw.P, y = ry.P / rw.P on the plane, light depth z = rz.P / rw.P (increasing away
// from the light). Orthographic: the plane perpendicular to a directional light (rw = (0,0,0,1)).
// onto_plane: the plane through `origin` spanned by e_x, e_y (unit, orthogonal), reached along
// the light's rays (parallel projection for a directional light, central for a point light; the
// plane must face away from a point light). e_x, e_y, z_l and the light are kept for the error
// analysis (Eq. 47's cos(phi_l)).
struct LightProjection {
  Vec4 rx{1, 0, 0, 0}, ry{0, 1, 0, 0}, rz{0, 0, 1, 0}, rw{0, 0, 0, 1};
  Vec3 e_x{1, 0, 0}, e_y{0, 1, 0}, z_l{0, 0, 1};
  Light light;
  static LightProjection orthographic(const LightFrame& frame, const Light& light);
  static LightProjection onto_plane(const Vec3& origin, const Vec3& e_x, const Vec3& e_y,
                                    const Light& light);
};

// Position of a world point in a partition's map.
struct MapPoint {
  double s = 0, p = 0, t = 0, z = 0;  // z: light depth in [0,1] (depth test LESS)
  bool in_front = false;              // w > 0: in front of the perspective centre
};

// Derivatives of (s, p, t, z) with respect to world position (rows), analytic. p is the
// pre-warp coordinate (t = W(p)); depth z is planar in (s, p) for a planar surface.
struct MapJacobian {
  Vec3 ds, dp, dt, dz;
};

struct Partition {
  std::string label;  // "frustum" for single-map algorithms
  Parameterization kind = Parameterization::uniform;
  ConvexPolyhedron body;       // the region of the view this map must cover (world space)
  LightProjection projection;  // the image plane the map is parameterized on
  Mat4 light_matrix{1.0};      // M_s: world -> (sh, ph, zh, w); s, p, z = (sh, ph, zh) / w
  LogWarp warp;                // t = W(p); identity unless kind == log_perspective
  double eta = -1;             // warping parameter (Eq. 76/117); -1 = uniform
  double k = 0;                // W / n' of the perspective part (0 = uniform)
  double eye_depth_near = 0, eye_depth_far = 0;  // extent of the body along the view direction
  // Lookup selection for z-partitions: the partition covers eye depths below select_far
  // (Eq. 78's split point f_i); the last partition takes everything beyond.
  double select_far = 0;
  // Eqs. 66-68 evaluated on this body (see critical_resolution_factors in plan.cpp).
  double R_s = 0, R_t = 0, S = 0;
  int res_s = 0, res_t = 0;                         // Eq. 81
  bool res_s_capped = false, res_t_capped = false;  // Eq. 81's side cut to the 16384 cap
  int atlas_x = 0, atlas_y = 0;  // the map's corner in the plan's texel atlas (Sec. 6.2)

  MapPoint map(const Vec3& world) const;
  MapJacobian jacobian(const Vec3& world) const;
  // Both at once (M_s times the point computed once): the same values as map and jacobian.
  void map_with_jacobian(const Vec3& world, MapPoint& m, MapJacobian& j) const;
  bool logarithmic() const { return kind == Parameterization::log_perspective && !warp.identity(); }
};

struct PlanInputs {
  View view;
  Light light;
  Bounds3 scene_bounds;
  uint64_t texels_total = 1024 * 1024;
  double alpha = 0.5;              // Eq. 81 bias between s and t (0.5 = none)
  bool clip_to_scene = true;       // fit to view frustum intersected with the scene bounds
  bool include_cos_theta = false;  // Table IV leaves the 1/cos^2(theta) factor out
  // Sec. 7.1 pseudo-near (and far) plane: eye-depth range of the visible geometry, when known.
  std::optional<double> pseudo_near, pseudo_far;
  // Extreme depth ranges (docs/parameterizations.md, "Extreme depth ranges"): without a
  // pseudo-near plane, a view whose far/near exceeds max_far_over_near is planned as if its
  // near plane were far / max_far_over_near, lowered to the nearest visible depth when that is
  // known (visible_depth_min) and nearer, so that no visible surface leaves the maps. Below the
  // limit nothing changes, and the plan is continuous in f/n across it.
  // Infinity plans every view as given (the paper's scene-independent analysis does).
  double max_far_over_near = 1e5;
  std::optional<double> visible_depth_min;
  // PlanFit::visible: every partition is fitted to the points of visible_points it serves (the
  // eye pass's visible world positions), a partition serving none is left out, and the
  // pseudo-near and far planes come from the points' eye-depth range unless given. Without
  // points the plan is fitted to the body (PlanFit::frustum).
  PlanFit fit = PlanFit::frustum;
  std::vector<Vec3> visible_points;
};

// The near plane build_plan fits a plan to without a pseudo-near plane (see PlanInputs): the
// view's near, or the one max_far_over_near implies.
double plan_near(const PlanInputs& inputs);

// The precision limits of the plan's geometry in double precision (docs/parameterizations.md,
// "Extreme depth ranges"): the field of view is at least kMinPlanFovDeg degrees, and the far
// plane at most kMaxFarOverSceneExtent times the scene's extent (its bounds' diagonal plus the
// eye's distance from their centre). Beyond them the frustum's clipping against the scene
// loses the scene in rounding. InputError naming the limit; build_plan checks it first.
inline constexpr double kMinPlanFovDeg = 1e-3;
inline constexpr double kMaxFarOverSceneExtent = 1e9;
void check_plan_precision(const PlanInputs& inputs);

// Per-pixel partition selection for face partitioning, as a small cube-map lookup would do it
// (Sec. 6.4): follow the light ray through the point to where it leaves the view frustum
// through one of the selected faces (exit faces, or entry faces when the light is behind the
// eye: Eq. 46); that face's entry gives the partition, or one of two when the face was split,
// by the side of its splitting plane (negative side first, Sec. 6.5).
struct FaceSelection {
  struct Face {
    Plane plane;  // outward normal
    int partition_negative = -1, partition_positive = -1;
    std::optional<Plane> split;  // splitting plane through the light and the face's bisector
    std::string name;            // "near", "far", "left", "right", "bottom", "top"
  };
  std::vector<Face> faces;  // the selected faces only
  Light light;
  bool exit_faces = true;  // false: entry faces (light behind the eye)

  int select(const Vec3& world) const;
};

struct ShadowPlan {
  std::string algorithm;
  std::vector<Partition> partitions;
  double storage_factor = 0;  // sum of the partitions' S
  bool includes_cos_theta = false;
  double gamma = 0;  // angle between view direction and direction to the light (radians)
  double theta = 0;  // half the field of view used by the analysis (radians)
  double frustum_volume = 0, body_volume = 0;  // how much of the frustum the plan covers
  uint64_t texels_total = 0;
  // All partitions' maps live in one texel atlas, as the paper's experiments held them
  // (Sec. 6.2): storage is counted as the hardware would hold it.
  int atlas_width = 0, atlas_height = 0;
  uint64_t atlas_texels() const { return uint64_t(atlas_width) * uint64_t(atlas_height); }
  std::optional<FaceSelection> faces;  // face-partitioned plans
  // What the maps were fitted to: PlanFit::visible only when fitted to visible points (a
  // request without points, or whose fit did not settle, gives a frustum-fitted plan).
  PlanFit fit = PlanFit::frustum;

  // Index of the partition a visible world point is looked up in (eye_depth along the view).
  int select_partition(const Vec3& world, double eye_depth) const;
};

// The algorithm names this build implements, for messages and --help ("zpK" stands for the
// family), and whether a concrete name ("zp5+logp") is one of them.
std::vector<std::string> implemented_algorithms();
bool is_algorithm_name(const std::string& name);
// Builds the plan for an algorithm name: "standard", "po", "p", "logp", z-partitioning "zpK",
// "zpK+p", "zpK+logp" (K >= 1; Eqs. 77-78), or face partitioning "fp+p", "fpc+p", "fpcs+p",
// "fp+logp", "fpc+logp", "fpcs+logp" (Sec. 6.1.3, 6.5; fp+p and fp+logp also take point lights),
// or "bound", the error-bound parameterization of Sec. 4 (exact for directional lights, an
// approximation for point lights; see plan.cpp).
// Throws InputError for unknown names (listing the valid ones), lights an algorithm cannot
// cover, or a view that sees none of the scene.
ShadowPlan build_plan(const std::string& algorithm, const PlanInputs& inputs);

// Eq. 81: splits the budget over partitions by S_i and within each between s and t by R_s, R_t;
// then packs the maps into the atlas (pack_atlas).
void allocate_resolution(ShadowPlan& plan, uint64_t texels_total, double alpha);
// Shelf packing, tallest first, sides rounded up to multiples of 8 texels; of the atlas widths
// "widest map", "square root of the total" and "all side by side" the smallest atlas is kept.
void pack_atlas(ShadowPlan& plan);

}  // namespace logpsm
