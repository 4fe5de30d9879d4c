#pragma once
// Subcommand entry points of the `logpsm` CLI. main.cpp parses flags (CLI11 lives only there)
// into these option structs; each run_* returns the process exit status and throws
// InputError for bad input (exit 2).
#include "logpsm/config/experiment.h"
#include "logpsm/render/frame.h"
#include "logpsm/scene/resolve.h"
#include "logpsm/scene/view_spec.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::app {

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

// resolve_scene (logpsm/scene/resolve.h) with the CLI's memory limit (memory_limit.h).
ResolvedScene resolve_scene_checked(const SceneOptions& options);

}  // namespace logpsm::app
