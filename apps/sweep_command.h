#pragma once
// `logpsm sweep` (docs/sweeps.md): scenes x views x lights x algorithms x texel budgets against
// Embree truth, into a resumable CSV; and `logpsm report` (docs/reports.md).
#include "commands.h"
#include "logpsm/sweep/sweep.h"

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::app {

struct SweepOptions {
  std::vector<std::string> scenes{"town"};
  std::vector<std::string> views;  // view files; empty: each scene's default view
  uint64_t scene_seed = 1;
  std::string image;                       // WxH override of every view's image size
  sweep::SweepConfig config;               // cases are filled from scenes and views
  config::ExperimentConfig configuration;  // the resolved form (printed with the summary)
  bool quiet = false;
};
int run_sweep_command(const SweepOptions& options);

// `logpsm sweep merge DIR... --out DIR` (docs/sweeps.md, "Shards").
struct MergeOptions {
  std::vector<std::filesystem::path> shards;
  std::filesystem::path out;
  bool quiet = false;
};
int run_sweep_merge_command(const MergeOptions& options);

struct ReportOptions {
  std::filesystem::path from, out;
};
int run_report_command(const ReportOptions& options);

}  // namespace logpsm::app
