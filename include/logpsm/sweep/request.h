#pragma once
// A sweep described as `logpsm sweep` and the Python module take it: one configuration
// (config/experiment.h) and the sweep's own axes (scenes, views, texel budgets, varied keys),
// turned into the SweepConfig that run_sweep runs, with its scenes loaded.
#include "logpsm/config/experiment.h"
#include "logpsm/scene/resolve.h"
#include "logpsm/sweep/sweep.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::sweep {

struct SweepRequest {
  // run.algorithms, lights.*, light.azimuth, shadow.*, the hardware keys, scene.seed, view.image.
  config::ExperimentConfig config;
  std::vector<std::string> scenes;  // names or files; empty: config.scene.name
  std::vector<std::string> views;   // view files; empty: config.scene.view_file, else the default
  std::vector<uint64_t> texels;     // budgets; empty: config.shadow.texels
  std::vector<VariedKey> vary;
  int jobs = 1;
  bool dram = true, images = true, hw_error = true;
  std::optional<ShardSpec> shard;
  std::filesystem::path out;
};

// The scenes a sweep loaded (its SweepCases point into them), their loaders' warnings, and the
// configuration run_sweep takes.
struct PreparedSweep {
  std::vector<std::unique_ptr<Scene>> scenes;
  std::vector<std::string> scene_labels;                 // per scene
  std::vector<std::vector<std::string>> scene_warnings;  // per scene (summarize_warnings)
  SweepConfig config;
};

// Every setting and view file is checked before a scene is loaded (InputError); each scene is
// loaded once, and resolved with each view like `logpsm render` would (resolve_scene).
PreparedSweep prepare_sweep(const SweepRequest& request, const SceneMemoryCheck& check = {});

// "key=v1,v2,...": one --vary.
VariedKey parse_varied_key(const std::string& text);

}  // namespace logpsm::sweep
