#pragma once
// `logpsm explore` (docs/sweeps.md, "Exploring designs: logpsm explore"): the designs of a
// sweep's runs.csv against an error budget; flags are parsed in explore_cli.cpp.
#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::app {

struct ExploreOptions {
  std::filesystem::path from;  // a sweep's --out folder (runs.csv)
  std::filesystem::path out;   // empty: `from`
  std::string budget, minimize;
  std::vector<std::string> by;
};
// 0 when a design meets the budget (in every group), 1 when none does (the outputs are
// written all the same); InputError (exit 2) for bad input, before anything is written.
int run_explore_command(const ExploreOptions& options);

}  // namespace logpsm::app
