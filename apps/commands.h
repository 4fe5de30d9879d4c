#pragma once
// Subcommand entry points of the `logpsm` CLI. main.cpp parses flags (CLI11 lives only there)
// into these option structs; each run_* returns the process exit status and throws
// InputError for bad input (exit 2).
#include "config/experiment.h"
#include "render/frame.h"
#include "scene/view_spec.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::app {

// The default light when neither flags, a view file nor the scene file give one: a low sun to
// the side of the view (gamma = 90 degrees, azimuth 60: about 30 degrees above a level view's
// horizon, from the right), as in data/views/town-default.json.
inline constexpr double kDefaultGammaDeg = 90.0;
inline constexpr double kDefaultAzimuthDeg = 60.0;

struct SceneOptions {
  std::string scene = "town";  // procedural name or a .gltf/.glb file
  uint64_t seed = 1;
  std::optional<std::filesystem::path> view_file;
  ViewLightSpec flags;  // view/light values given as flags (override the file)
};

struct RenderOptions {
  SceneOptions scene;
  std::vector<std::string> algorithms{"standard", "p", "logp"};
  ShadowSettings settings;
  config::ExperimentConfig configuration;  // the resolved form, for report.json
  std::filesystem::path out;
  bool quiet = false;
  bool memory_model = false;  // the memory model per algorithm (report.json "memory")
};

int run_render(const RenderOptions& options);

// Loaded scene plus the resolved view and light (shared by render and later subcommands).
struct ResolvedScene {
  Scene scene;
  View view;
  Light light;
  std::string label;  // for reports: procedural name or the file's name (no folders)
};
ResolvedScene resolve_scene(const SceneOptions& options);

}  // namespace logpsm::app
