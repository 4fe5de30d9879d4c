#pragma once
// The scene as every later stage sees it: a flat world-space triangle list with its bounds,
// plus the camera and light the file itself carried (glTF cameras, KHR_lights_punctual).
#include "logpsm/core/geometry.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace logpsm {

// A perspective camera. forward and up are unit vectors, up orthogonal to forward.
struct View {
  Vec3 eye{0, 0, 0};
  Vec3 forward{0, 0, -1};
  Vec3 up{0, 1, 0};
  double fov_y = 1.0471975511965976;  // radians (60 degrees)
  double near = 0.1;
  double far = 100.0;
  int width = 512;
  int height = 512;

  double aspect() const { return double(width) / double(height); }
  Vec3 right() const { return glm::normalize(glm::cross(forward, up)); }
  // World to camera space (camera looks down -z), and camera space to clip space (OpenGL).
  Mat4 view_matrix() const;
  Mat4 projection_matrix() const;
  // The eight corners of the view frustum in world space: near face first (counter-clockwise
  // seen from the eye: bottom-left, bottom-right, top-right, top-left), then far face.
  std::array<Vec3, 8> frustum_corners() const;
  ConvexPolyhedron frustum() const;
  // Throws InputError naming the field when a value is non-finite or out of range.
  void validate() const;
};

enum class LightKind { directional, point };

struct Light {
  LightKind kind = LightKind::directional;
  // Directional: the unit direction the light travels (from the light into the scene).
  Vec3 direction{0, -1, 0};
  // Point: the light's position.
  Vec3 position{0, 10, 0};

  // Unit vector from a surface point towards the light.
  Vec3 to_light(const Vec3& p) const {
    return kind == LightKind::directional ? -direction : glm::normalize(position - p);
  }
  void validate() const;
};

// The one facing test of the truth (truth/ray_caster.cpp) and the lookup (render/frame.cpp): a
// surface faces the light when n . l > kFacingTolerance for its unit normal n and the unit
// direction l towards the light. Below that the light lies in the surface's plane to within the
// rounding of the light direction and of normals computed from float vertices, and both sides
// call the point unlit: a wall edge-on to the light gets one answer whether the rounding of the
// direction leaves n . l at +3e-16 or -3e-16 (azimuth 360 against 0).
inline constexpr double kFacingTolerance = 1e-6;
// to_light need not be unit length (a point light's position - p).
inline bool faces_light(const Vec3& unit_normal, const Vec3& to_light) {
  return glm::dot(unit_normal, to_light) > kFacingTolerance * glm::length(to_light);
}

struct Scene {
  std::string name;                   // "town", "plane-poles" or the file name
  std::vector<glm::vec3> positions;   // world space (float, as Embree and the GPU take them)
  std::vector<glm::uvec3> triangles;  // indices into positions, all in range
  Bounds3 bounds;                     // of the positions referenced by triangles
  std::optional<View> camera;         // the file's first camera, if any
  std::optional<Light> light;         // the file's first punctual light, if any
  std::vector<std::string> warnings;  // e.g. "mesh 2 primitive 0: mode LINES ignored"

  size_t triangle_count() const { return triangles.size(); }
  void compute_bounds();
};

// Loader warnings, one line per kind: "mesh 0 primitive 1: mode LINES ignored" and its like on
// other primitives become "mode LINES ignored: 3 times (mesh 0 primitive 1, mesh 2 primitive 0,
// mesh 4 primitive 0)". A warning is "LOCATION: TEXT" when it starts with a mesh, node, camera,
// light or accessor number; its kind is TEXT with every number replaced, in order of first
// appearance. Others are kept as they are (repeats counted).
std::vector<std::string> summarize_warnings(const std::vector<std::string>& warnings);

}  // namespace logpsm
