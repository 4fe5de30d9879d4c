#pragma once
// From a scene name and view/light settings to the scene, view and light a frame renders: the
// rules `logpsm render`, `hw` and `sweep` share. A procedural name or a .gltf/.glb file; the
// view from the scene file's camera, else the scene's default (procedural) or a view fitted to
// its bounds, then the view file and the flags on top; the light likewise, with the default
// light at gamma 90 deg, azimuth 60 deg from the view when the scene has none.
#include "logpsm/scene/scene.h"
#include "logpsm/scene/view_spec.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace logpsm {

// The default light when neither flags, a view file nor the scene file give one: a low sun to
// the side of the view (gamma = 90 degrees, azimuth 60: about 30 degrees above a level view's
// horizon, from the right), as in data/views/town-default.json.
inline constexpr double kDefaultGammaDeg = 90.0;
inline constexpr double kDefaultAzimuthDeg = 60.0;

struct SceneOptions {
  std::string scene = "town";  // procedural name or a .gltf/.glb file
  uint64_t seed = 1;           // of a procedural scene
  std::optional<std::filesystem::path> view_file;
  ViewLightSpec flags;  // view/light values given one by one (override the file)
};

struct ResolvedScene {
  Scene scene;
  View view;
  Light light;
  std::string label;  // for reports: procedural name or the file's name (no folders)
};

// Called before the heavy work of a scene with its estimated bytes and a description ("scene
// town (36000 triangles)"): the CLI refuses scenes above its memory limit here (throw).
using SceneMemoryCheck = std::function<void(double bytes, const std::string& what)>;

// Estimated resident bytes of a scene's geometry and BVH (file_bytes: a file's contents while
// it is parsed).
double scene_bytes(double triangles, double vertices, double file_bytes = 0);

// InputError for an unknown scene name or file, a malformed file or view file, or a view or
// light out of range.
ResolvedScene resolve_scene(const SceneOptions& options, const SceneMemoryCheck& check = {});

}  // namespace logpsm
