#pragma once
// Building blocks shared by the plan builders (plan.cpp: single maps and z-partitions;
// face_partition.cpp: face partitioning). Internal to lib/param.
#include "param/plan.h"

namespace logpsm::detail {

double eye_depth(const View& v, const Vec3& p);
// Half the field of view the analysis uses: the smaller of the vertical and horizontal half
// angles (Sec. 4.3: "a conservative bound theta = min(theta_x, theta_y)").
double analysis_theta(const View& v);
// Angle between the view direction and the direction to the light (at the eye, for a point
// light).
double gamma_of(const View& view, const Light& light);
Mat4 from_rows(const Vec4& r0, const Vec4& r1, const Vec4& r2, const Vec4& r3);
void y_range(const ConvexPolyhedron& body, const LightProjection& proj, double& y_min,
             double& y_max);
Partition fit_single_map(const ConvexPolyhedron& body, Parameterization kind, double k, double eta,
                         const LightProjection& proj, double x_c, const View& view);
void critical_resolution_factors(Partition& part, const View& view, double theta,
                                 bool include_cos_theta);

// Face partitioning (Sec. 6.1.3, 6.5): fills plan.partitions and plan.faces for `body` (the view
// frustum already clipped to the scene). variant: 0 FP, 1 FPc, 2 FPcs; kind: perspective (+P)
// or log_perspective (+LogP) for the side faces.
void build_face_partitions(ShadowPlan& plan, const PlanInputs& in, const ConvexPolyhedron& body,
                           int variant, Parameterization kind);

}  // namespace logpsm::detail
