#pragma once
// Building blocks shared by the plan builders (plan.cpp: single maps and z-partitions;
// face_partition.cpp: face partitioning). Internal to lib/param.
#include "logpsm/param/plan.h"

#include <map>
#include <string>
#include <vector>

namespace logpsm::detail {

// Plans fitted to the visible receivers (PlanFit::visible): the visible points each partition
// serves, by partition label, and the scene's bounds (padded) that casters lie in.
struct ReceiverFit {
  std::map<std::string, std::vector<Vec3>> points;
  Bounds3 scene_bounds;  // empty: no bounds known
};

// What one map is fitted to beyond its body's vertices: the receivers it serves (in its s, p and
// depth ranges) and the vertices of the column between them and the light inside the scene's
// bounds (casters: they extend the depth range towards the light only).
struct FitTargets {
  std::vector<Vec3> receivers;
  std::vector<Vec3> casters;
};

// For a plan fitted to receivers (fit non-null): clips `body` to the footprint of the receivers
// of partition `label` on the projection's image plane and to their eye-depth range, and fills
// `targets`; false when the partition serves no receiver (it is then left out of the plan).
// Without a fit, true and nothing changes.
bool fit_to_receivers(const ReceiverFit* fit, const std::string& label, const View& view,
                      const LightProjection& proj, ConvexPolyhedron& body, FitTargets& targets);

double eye_depth(const View& v, const Vec3& p);
// Half the field of view the analysis uses: the smaller of the vertical and horizontal half
// angles (Sec. 4.3: "a conservative bound theta = min(theta_x, theta_y)").
double analysis_theta(const View& v);
// Angle between the view direction and the direction to the light (at the eye, for a point
// light).
double gamma_of(const View& view, const Light& light);
Mat4 from_rows(const Vec4& r0, const Vec4& r1, const Vec4& r2, const Vec4& r3);
// y range of a body (and of the receivers in `targets`, if given) on a projection's image plane.
void y_range(const ConvexPolyhedron& body, const LightProjection& proj, double& y_min,
             double& y_max, const FitTargets* targets = nullptr);
// Eye-depth range of a body and the receivers in `targets` (if given), at least the near plane.
void eye_depth_range(const ConvexPolyhedron& body, const View& view, const FitTargets* targets,
                     double& near, double& far);
Partition fit_single_map(const ConvexPolyhedron& body, Parameterization kind, double k, double eta,
                         const LightProjection& proj, double x_c, const View& view,
                         const FitTargets* targets = nullptr);
// R_s, R_t, S at the body's vertices and, if given, the receivers in `targets`.
void critical_resolution_factors(Partition& part, const View& view, double theta,
                                 bool include_cos_theta, const FitTargets* targets = nullptr);

// Face partitioning (Sec. 6.1.3, 6.5): fills plan.partitions and plan.faces for `body` (the view
// frustum already clipped to the scene). variant: 0 FP, 1 FPc, 2 FPcs; kind: perspective (+P)
// or log_perspective (+LogP) for the side faces.
// fit: a plan fitted to receivers (fit_to_receivers), or null.
void build_face_partitions(ShadowPlan& plan, const PlanInputs& in, const ConvexPolyhedron& body,
                           int variant, Parameterization kind, const ReceiverFit* fit);

}  // namespace logpsm::detail
