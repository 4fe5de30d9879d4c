// View and Light member functions declared in scene/scene.h.
#include "logpsm/core/error.h"
#include "logpsm/scene/scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace logpsm {
namespace {

// Unit-length and parallelism tolerances: loose enough for vectors normalised in float or read
// from a file with a few digits, tight enough that the camera basis stays orthonormal to well
// below any texel.
constexpr double kUnitTolerance = 1e-6;
constexpr double kParallelTolerance = 1e-6;  // |forward x up| below this counts as parallel
constexpr int kMaxImageSize = 16384;

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", x);
  return text;
}
std::string vector(const Vec3& v) {
  // Appended piece by piece: GCC 12 at -O3 reports a false -Wrestrict for "literal" + string.
  std::string text(1, '(');
  text += number(v.x);
  text += ", ";
  text += number(v.y);
  text += ", ";
  text += number(v.z);
  text += ')';
  return text;
}
bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void require_finite(const char* what, const Vec3& v) {
  if (!finite(v)) throw InputError(std::string(what) + " = " + vector(v) + " is not finite");
}
void require_unit(const char* what, const Vec3& v) {
  require_finite(what, v);
  if (std::abs(glm::length(v) - 1.0) > kUnitTolerance) {
    throw InputError(std::string(what) + " = " + vector(v) + " is not a unit vector (length " +
                     number(glm::length(v)) + ")");
  }
}

// The camera's orthonormal basis: up made orthogonal to forward (scene.h asks for that already;
// this keeps the matrices exact for a nearly orthogonal up as well).
struct Basis {
  Vec3 right, up, forward;
};
Basis basis(const View& view) {
  const Vec3 f = glm::normalize(view.forward);
  const Vec3 r = glm::normalize(glm::cross(f, view.up));
  return {r, glm::cross(r, f), f};
}

}  // namespace

Mat4 View::view_matrix() const {
  // What glm::lookAt(eye, eye + forward, up) builds, without forming eye + forward (which loses
  // the direction's low bits when the eye is far from the origin).
  const Basis b = basis(*this);
  Mat4 m(1.0);
  for (int c = 0; c < 3; ++c) {
    m[c][0] = b.right[c];
    m[c][1] = b.up[c];
    m[c][2] = -b.forward[c];
  }
  m[3][0] = -glm::dot(b.right, eye);
  m[3][1] = -glm::dot(b.up, eye);
  m[3][2] = glm::dot(b.forward, eye);
  return m;
}

Mat4 View::projection_matrix() const {
  // OpenGL clip space: z_ndc = -1 on the near plane, +1 on the far plane.
  return glm::perspective(fov_y, aspect(), near, far);
}

std::array<Vec3, 8> View::frustum_corners() const {
  const Basis b = basis(*this);
  const double tan_y = std::tan(0.5 * fov_y), tan_x = tan_y * aspect();
  std::array<Vec3, 8> corners;
  int i = 0;
  for (double depth : {near, far}) {
    const Vec3 centre = eye + depth * b.forward;
    const Vec3 dx = depth * tan_x * b.right, dy = depth * tan_y * b.up;
    // Counter-clockwise seen from the eye: bottom-left, bottom-right, top-right, top-left.
    corners[size_t(i++)] = centre - dx - dy;
    corners[size_t(i++)] = centre + dx - dy;
    corners[size_t(i++)] = centre + dx + dy;
    corners[size_t(i++)] = centre - dx + dy;
  }
  return corners;
}

ConvexPolyhedron View::frustum() const {
  return ConvexPolyhedron::frustum(frustum_corners());
}

void View::validate() const {
  require_finite("view eye", eye);
  require_unit("view forward", forward);
  require_unit("view up", up);
  if (glm::length(glm::cross(forward, up)) < kParallelTolerance) {
    throw InputError("view up = " + vector(up) + " is parallel to forward = " + vector(forward));
  }
  if (!std::isfinite(fov_y) || !(fov_y > 0) || !(fov_y < std::numbers::pi)) {
    throw InputError("view fov_y = " + number(fov_y) +
                     " rad must be in (0, pi) (0 to 180 degrees, exclusive)");
  }
  if (!std::isfinite(near) || !(near > 0)) {
    throw InputError("view near = " + number(near) + " must be finite and > 0");
  }
  if (!std::isfinite(far) || !(far > near)) {
    throw InputError("view far = " + number(far) + " must be finite and > near = " + number(near));
  }
  if (width < 1 || width > kMaxImageSize) {
    throw InputError("view width = " + std::to_string(width) + " must be in [1, " +
                     std::to_string(kMaxImageSize) + "]");
  }
  if (height < 1 || height > kMaxImageSize) {
    throw InputError("view height = " + std::to_string(height) + " must be in [1, " +
                     std::to_string(kMaxImageSize) + "]");
  }
}

void Light::validate() const {
  if (kind != LightKind::directional && kind != LightKind::point) {
    throw InputError("light kind " + std::to_string(int(kind)) +
                     " is neither directional nor point");
  }
  require_finite("light position", position);
  if (kind == LightKind::directional) {
    require_unit("light direction", direction);
  } else {
    require_finite("light direction", direction);
  }
}

}  // namespace logpsm
