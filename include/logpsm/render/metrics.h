#pragma once
// Per-pixel aliasing metrics from the analytic Jacobian of the map from shadow-map coordinates
// to image coordinates through the pixel's surface plane (docs/design.md sec. 6). No finite
// differences, so values are defined right up to partition boundaries.
#include "logpsm/core/geometry.h"
#include "logpsm/param/plan.h"
#include "logpsm/scene/scene.h"

namespace logpsm {

// Derivatives of the pixel coordinates (i right, j down, in pixels) with respect to world
// position, for a point in front of the camera.
struct ImageJacobian {
  Vec3 di, dj;
};
ImageJacobian image_jacobian(const View& view, const Vec3& world);
// The part of image_jacobian that depends on the view only (its projection times view matrix),
// for evaluating it at many points; image_jacobian(ImageProjection(view), x) equals
// image_jacobian(view, x) bit for bit.
struct ImageProjection {
  Mat4 clip_from_world{1.0};
  int width = 0, height = 0;
  explicit ImageProjection(const View& view);
};
ImageJacobian image_jacobian(const ImageProjection& image, const Vec3& world);

struct TexelMetrics {
  double m_a = 0;      // Eq. 83: area of a projected texel in pixels
  double m_d = 0;      // Eq. 85: longer diagonal of a projected texel in pixels
  double persp_s = 0;  // Eq. 29 per direction: |ds|, |dt| on the surface whose normal is the
  double persp_t = 0;  //   half-vector of eye and light directions (projection factor 1)
  // m_d's perspective part: the longer diagonal of the texel on that surface, in pixels. m_d is
  // about persp_d times the projection factor; algorithms differ in persp_d.
  double persp_d = 0;
  double projection = 0;  // cos(psi_e) / cos(psi_l)
  // Light depth change across one texel on this surface: |dz/ds| / r_s + |dz/dt| / r_t.
  double depth_slope = 0;
  bool degenerate = false;  // surface edge-on to the light or the eye; values capped
};

// Values above this are reported as this (a surface edge-on to the light has unbounded error;
// outputs must stay finite).
inline constexpr double kMaxTexelMetric = 1e9;

// The receiver plane's light depth as a function of map coordinates around a visible point:
// z(s, p) = z0 + dz_ds (s - s0) + dz_dp (p - p0) (exact for a planar surface, because depth is
// planar in (s, p)). The lookup compares the stored depth with this plane evaluated at the texel
// centre the map was sampled at ("receiver plane depth bias", Isidoro, GDC 2006), so the
// comparison does not suffer from the depth change across the texel, which after a strong
// perspective warp (z/w) can exceed the distance between occluder and receiver.
struct ReceiverPlane {
  double s0 = 0, p0 = 0, z0 = 0;
  double dz_ds = 0, dz_dp = 0;
  bool valid = false;  // false when the surface is edge-on to the light
  double at(double s, double p) const { return z0 + dz_ds * (s - s0) + dz_dp * (p - p0); }
};
ReceiverPlane receiver_plane(const Partition& part, const Vec3& world, const Vec3& normal);

// The world-space step on the plane through `world` with `normal` that moves its map position by
// (delta_s, delta_t); false when the plane is edge-on to the light.
bool plane_step_for_map_step(const Partition& part, const Vec3& world, const Vec3& normal,
                             double delta_s, double delta_t, Vec3& step);

// The point of the plane through `world` with `normal` whose map position is (s, p) (p before
// the warp along t), exactly: where the light ray through that map position meets the plane,
// solved from M_s's rows rather than through the Jacobian. A map step of one texel can be far
// from linear on the plane (a strong perspective warp whose texels span hundreds of pixels), and
// the linear step of plane_step_for_map_step then lands off the texel. False when the ray is
// parallel to the plane or the point lies behind the map's centre of projection (w <= 0).
bool plane_point_at_map_position(const Partition& part, const Vec3& world, const Vec3& normal,
                                 double s, double p, Vec3& point);

TexelMetrics texel_metrics(const Partition& part, const View& view, const Vec3& world,
                           const Vec3& normal, const Vec3& to_light);

// What the lookup (render_algorithm) needs at one visible point: part.map(world),
// texel_metrics(part, view, world, normal, to_light) and receiver_plane(part, world, normal),
// bit for bit, computed once: the three share M_s's product with the point, its Jacobian and the
// surface's tangent basis, and `image` holds the view's matrices.
struct LookupGeometry {
  MapPoint map;
  TexelMetrics metrics;
  ReceiverPlane plane;
};
LookupGeometry lookup_geometry(const Partition& part, const View& view,
                               const ImageProjection& image, const Vec3& world, const Vec3& normal,
                               const Vec3& to_light);

}  // namespace logpsm
