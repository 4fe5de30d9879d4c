#pragma once
// `logpsm hw` and `logpsm hw sweep`: shadow maps of one plan under a HwConfig, with the
// hardware model's counters, depth compression, memory traffic and storage, linear and log
// side by side (docs/hardware-model.md, "The hw command").
#include "commands.h"
#include "logpsm/hw/hw_config.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::app {

struct HwOptions {
  SceneOptions scene;
  std::string algorithm = "logp";
  uint64_t texels = 1024 * 1024;
  double alpha = 0.5;
  hw::HwConfig config;
  config::ExperimentConfig configuration;  // the resolved form, for the JSON report
  bool json = false;
  bool lookup = true;  // trace the eye pass for the texture-cache model
  std::optional<std::filesystem::path> dump_coverage;
  std::optional<std::filesystem::path> dump_overdraw;     // EXR: fragments, overdraw per texel
  std::optional<std::filesystem::path> dump_tile_visits;  // EXR: visits per depth tile
  std::optional<std::filesystem::path> out;               // write the JSON report here as well
};
int run_hw(const HwOptions& options);

// One --param: a key and its values ("exp.entries=16,32,64").
struct SweepParam {
  std::string key;
  std::vector<std::string> values;
};
struct HwSweepOptions {
  HwOptions base;
  std::vector<SweepParam> params;
  std::optional<std::filesystem::path> csv;  // stdout when absent
};
SweepParam parse_sweep_param(const std::string& text);
int run_hw_sweep(const HwSweepOptions& options);

}  // namespace logpsm::app
