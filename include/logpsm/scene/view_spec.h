#pragma once
// View and light specifications from JSON files (data/views/*.json) and command-line flags.
// Every field is optional; a spec is resolved against a fallback view and light (the scene's
// default), and flags override a file through merge(). Angles are degrees here, radians in View.
//
// File format (every key optional; unknown keys, wrong types, non-finite numbers, zero vectors
// and out-of-range values are InputErrors naming the file and the key):
//   {
//     "description": "free text",
//     "camera": {
//       "position": [x, y, z],
//       "target": [x, y, z]  |  "direction": [x, y, z],    (one of them)
//       "up": [x, y, z],              made orthogonal to the view direction
//       "fov": 60,                    vertical field of view, degrees, in (0, 180)
//       "near": 0.5  |  "fn": 1000,   near distance, or the far/near ratio (> 1): near = far / fn
//       "far": 500,
//       "image": [512, 512]           width, height, integers in [1, 16384]
//     },
//     "light": {"direction": [x, y, z]}           the direction the light travels (directional)
//            | {"gamma": 60, "azimuth": 30}       directional, relative to the view (see below)
//            | {"point": [x, y, z]}               a point light's position
//   }
//
// gamma / azimuth (the project's convention; gamma is the paper's angle between the light and view
// directions, Fig. 28). With f the view's forward, u the camera up made orthogonal to f, and
// r = f x u (the view's right):
//   to_light = cos(gamma) f + sin(gamma) (cos(azimuth) u + sin(azimuth) r),
// and the light travels along -to_light. So gamma = 0 shines straight at the eye (the "dueling
// frusta" case), gamma = 90 with azimuth = 0 is overhead relative to the view, azimuth = 90 puts
// the light to the right of the view, gamma = 180 is a light from behind the eye. gamma is in
// [0, 180], azimuth any finite angle; azimuth defaults to 0.
#include "logpsm/scene/scene.h"

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace logpsm {

struct ViewLightSpec {
  // Where the spec came from ("views/town.json", "command line"), for error messages.
  std::string origin;
  // Names used in validate()'s messages in place of a key and the origin, for a spec built from
  // command-line flags: "camera.fov" -> "--fov" gives "--fov (camera.fov): ...".
  std::map<std::string, std::string> key_names;

  std::optional<Vec3> camera_position;
  std::optional<Vec3> camera_target;     // at most one of target and direction
  std::optional<Vec3> camera_direction;  // need not be unit
  std::optional<Vec3> camera_up;
  std::optional<double> fov_deg;
  std::optional<double> near;  // at most one of near and fn
  std::optional<double> far;
  std::optional<double> fn;  // far / near: keeps far, sets near = far / fn
  std::optional<int> width;
  std::optional<int> height;

  // At most one light mode: light_direction, (light_gamma_deg, light_azimuth_deg), light_point.
  std::optional<Vec3> light_direction;  // the direction the light travels; need not be unit
  std::optional<double> light_gamma_deg;
  std::optional<double> light_azimuth_deg;  // only with light_gamma_deg
  std::optional<Vec3> light_point;
};

// Reads a view/light file (format above). Throws InputError naming the file and the key.
ViewLightSpec parse_view_light_json(const std::filesystem::path& file);
// The same from JSON text; `origin` names it in error messages.
ViewLightSpec parse_view_light_json_text(std::string_view text, const std::string& origin);

// Checks what a spec can check alone (finite numbers, non-zero vectors, ranges, at most one of
// each exclusive group), naming fields by their JSON keys ("camera.fov", or the key_names given)
// with the valid range and unit. parse_view_light_json calls it; the CLI calls it on the spec
// built from flags before it loads a scene.
void validate(const ViewLightSpec& spec);

// `overrides` on top of `base` (flags over a file): each field set in overrides wins, and setting
// one member of an exclusive group drops the base's others (a --target flag replaces the file's
// direction; a gamma replaces the file's light direction or point, and keeps its azimuth when the
// overrides give none).
ViewLightSpec merge(const ViewLightSpec& base, const ViewLightSpec& overrides);

// The view: fallback's fields where the spec has none. The position, then the target (forward =
// normalize(target - position)) or direction, then up (made orthogonal to forward; fallback's up
// when not given). far from the spec or the fallback; near from the spec, else far / fn when fn is
// given, else the fallback's. Throws InputError when the target equals the position, up is
// parallel to forward, or the result fails View::validate().
View resolve_view(const ViewLightSpec& spec, const View& fallback);
// The light, relative to the resolved view for gamma/azimuth; fallback when the spec has no light.
Light resolve_light(const ViewLightSpec& spec, const View& view, const Light& fallback);

// to_light for the gamma/azimuth convention above (unit vector from the scene towards the light).
Vec3 to_light_from_angles(const View& view, double gamma_rad, double azimuth_rad);

// Parses "x,y,z" (a flag's value) into a finite vector; InputError naming `what` otherwise.
Vec3 parse_vec3(std::string_view text, const std::string& what);

}  // namespace logpsm
