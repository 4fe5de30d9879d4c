#pragma once
// Ray-traced truth (docs/design.md sections 2 and 6): Embree primary rays give each pixel its
// visible surface point, and an occlusion ray from that point towards the light says whether it is
// lit. Everything the shadow-map pipeline computes is compared against these two passes.
//
// Pixel convention (shared with the EXR and PNG outputs): pixel (x, y), column x = 0 at the left,
// row y = 0 at the TOP of the image, stored row-major at index y * width + x. Each pixel casts one
// ray through its centre, (x + 0.5, y + 0.5) in image coordinates.
#include "logpsm/core/geometry.h"
#include "logpsm/scene/scene.h"

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace logpsm {

// Per-pixel visibility values, as lit_by returns them (io/colour_map.h uses the same values).
inline constexpr uint8_t kShadowed = 0;
inline constexpr uint8_t kLit = 1;
inline constexpr uint8_t kNoHit = 255;

inline constexpr uint32_t kNoPrimitive = 0xFFFFFFFFu;

// The direction of the primary ray through image point (x, y) (pixel centres at +0.5), scaled so
// that its component along the view's forward axis is exactly 1: the ray parameter t of
// eye + t * direction is then the eye-space depth, and the near and far planes are t = near and
// t = far for every pixel. Uses the OpenGL frustum of `view`: vertical field of view fov_y,
// horizontal extent aspect() times the vertical one, up re-orthogonalised against forward.
Vec3 primary_ray_direction(const View& view, double x, double y);

// What each pixel's primary ray saw. Arrays are row-major, width * height long (see the pixel
// convention above). Pixels whose ray hit nothing between the near and far planes have hit = 0,
// position and normal (0,0,0), distance and depth +inf, primitive kNoPrimitive.
struct EyeHits {
  int width = 0;
  int height = 0;
  Vec3 eye{0};
  std::vector<uint8_t> hit;
  // The hit point: the intersection, in double precision, of the pixel-centre ray with the plane
  // of the triangle Embree reports. It lies on the triangle's plane to double rounding, which is
  // what makes the shadow-ray offset below reliable, and on the ray, so depth is exact. (If that
  // intersection disagrees with Embree's hit distance by more than 1e-4 relative, as for a ray
  // parallel to the plane or grazing a curved mesh, the point comes from Embree's barycentrics.)
  std::vector<Vec3> position;
  // Unit geometric normal of the hit triangle, computed in double from its vertices and flipped
  // to face the eye (the side the ray came from), whatever the triangle's winding.
  std::vector<Vec3> normal;
  std::vector<double> distance;     // |position - eye|
  std::vector<double> depth;        // eye-space depth: dot(position - eye, forward)
  std::vector<uint32_t> primitive;  // index into Scene::triangles

  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  size_t pixel_count() const { return size_t(width) * size_t(height); }
};

// Owns an Embree device and the scene's BVH (RAII; movable, not copyable). The const members may
// be called from several threads at once. All ray queries run on the caster's own TBB arena, so
// `threads` bounds the parallelism of every call; results do not depend on it (every ray is
// independent, the tiling is fixed).
class RayCaster {
 public:
  // threads = 0 uses TBB's default (all cores). Throws InputError if the scene has non-finite
  // positions or out-of-range indices, std::runtime_error with Embree's error text if Embree
  // fails (unsupported CPU, out of memory).
  explicit RayCaster(const Scene& scene, int threads = 0);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // One ray per pixel centre, traced in 4x4-pixel packets. Only surfaces between the near and far
  // PLANES count: tnear = near and tfar = far in the units of primary_ray_direction, i.e. a
  // distance of near / cos(angle to forward) along the ray. Throws InputError naming the field if
  // the view is malformed (non-finite values, near <= 0, far <= near, fov_y outside (0, pi),
  // size outside 1..32768, forward parallel to up).
  EyeHits trace_primary(const View& view) const;

  // Primary rays through arbitrary image points (pixel units, (0,0) the top-left corner of the
  // image, so pixel centres are at +0.5). The result is laid out as width = points.size(),
  // height = 1, in the order of `points`; lit_by works on it unchanged. Used to supersample
  // the truth around mismatching pixels.
  EyeHits trace_image_points(const View& view, std::span<const glm::dvec2> points) const;

  // Per pixel: kLit, kShadowed, or kNoHit where the primary ray hit nothing. A visible point p
  // with normal n (facing the eye) is
  //  - kShadowed without casting when dot(n, L) <= 0, L = light.to_light(p): the surface faces
  //    away from the light, so it shadows itself (no offset can make that ray meaningful);
  //  - otherwise tested with an occlusion ray from o = p + shadow_ray_offset(p) * n towards the
  //    light: directional lights along -direction with tfar = inf; point lights along
  //    normalize(position - o) with tfar = |position - o| * (1 - 2^-17), so geometry at the
  //    light itself does not count; a point light closer than the offset counts as lit.
  // Throws InputError if the hit arrays do not match width * height or the light is malformed.
  std::vector<uint8_t> lit_by(const EyeHits& hits, const Light& light) const;

  // General occlusion query (benchmarks, tools): for each i, 1 if a triangle is hit by the ray
  // origins[i] + t * directions[i] with 0 <= t <= tfar[i] (t in units of the direction's length;
  // tfar may be +inf), else 0. Rays are traced in packets of 16 consecutive entries, so callers
  // who order rays coherently (tiles) get packet speed. Throws InputError if the spans differ in
  // length, or a ray has a non-finite origin or direction, a zero direction, or tfar < 0 or NaN.
  std::vector<uint8_t> occluded(std::span<const Vec3> origins, std::span<const Vec3> directions,
                                std::span<const double> tfar) const;

  // The distance a shadow ray's origin is moved off the surface at p, along the normal:
  //   eps(p) = 2^-18 * (max(|p.x|, |p.y|, |p.z|) + D),  D = diagonal of the scene's bounds.
  // Embree intersects in single precision: rounding the origin to float moves it by up to
  // 2^-24 max|p_i| per axis, and the intersection test's plane distance carries errors of a few
  // 2^-24 times the size of the triangle and its distance from the origin, both at most D. The
  // offset keeps a margin of 64 such units on each term (a simpler scaled epsilon rather than the
  // integer-ulp offset of Wächter and Binder, "A Fast and Robust Method for Avoiding
  // Self-Intersection", Ray Tracing Gems ch. 6; ours must also cover the float rounding of the
  // double-precision hit point). Relative to the scene it is 4e-6: far below a pixel's footprint
  // in any sane view, so contact shadows are not lost.
  double shadow_ray_offset(const Vec3& p) const;
  // The same with D = the diagonal of the hit triangle's bounds instead of the scene's: what
  // lit_by uses, so that a far-away vertex elsewhere in the scene does not inflate the offset.
  double shadow_ray_offset(const Vec3& p, uint32_t primitive) const;

  double scene_diagonal() const;
  int threads() const;  // the arena's concurrency

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  template <class LaneRay>
  void trace_packets(const View& view, size_t packets, const LaneRay& lane_ray,
                     EyeHits& hits) const;
  const Impl& impl() const;
};

}  // namespace logpsm
