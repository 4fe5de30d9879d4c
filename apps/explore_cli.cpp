// `logpsm explore`: flags (docs/sweeps.md, "Exploring designs: logpsm explore"); the runner is in
// explore_command.cpp.
#include "cli_common.h"
#include "explore_command.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace logpsm::app {

CommandHandle add_explore_command(CLI::App& cli) {
  auto o = std::make_shared<ExploreOptions>();
  auto by = std::make_shared<std::string>();
  CLI::App* cmd = cli.add_subcommand(
      "explore",
      "the designs of a sweep against an error budget: the Pareto front and the cheapest design "
      "meeting the budget");
  cmd->add_option("--from", o->from, "a sweep's --out folder (reads runs.csv)")->required();
  cmd->add_option("--budget", o->budget,
                  "conditions AGGREGATE OP NUMBER joined by ',' or '&&', OP one of <= < >= > ==, "
                  "e.g. 'hw_error_fraction.p95<=1e-4'")
      ->required();
  cmd->add_option("--minimize", o->minimize,
                  "the cost: a numeric column of runs.csv (its mean when it varies within a "
                  "design) or an aggregate such as dram_bytes.p95")
      ->required();
  cmd->add_option("--by", *by,
                  "group columns, comma separated (scene, view, algorithm, texels, configuration "
                  "keys): a front and a choice per group");
  cmd->add_option("--out", o->out,
                  "folder for explore.csv, explore.svg, explore.png (default: --from)");
  return {cmd, [o, by]() {
            ExploreOptions options = *o;
            options.by = split_commas(*by);
            return run_explore_command(options);
          }};
}

}  // namespace logpsm::app
