// `logpsm hw` and `logpsm hw sweep`: flags (hw_command.h has the runners).
#include "cli_common.h"
#include "hw_command.h"
#include "input_check.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <optional>

namespace logpsm::app {

namespace {
// --algo, --texels, --alpha and the scene flags are aliases of configuration keys; --hw-config
// is --config (a HwConfig file is an experiment configuration of hardware keys).
struct HwFlags {
  SceneFlags scene;
  ConfigFlags config;
  std::optional<std::string> algo, texels, alpha;
  std::string hw_config, dump_coverage, dump_overdraw, dump_tile_visits, out, csv;
  std::vector<std::string> params;
  bool json = false, no_lookup = false;
};

// Every value is checked here, before the scene is loaded.
HwOptions to_options(const HwFlags& f) {
  HwOptions o;
  ConfigFlags files = f.config;
  if (!f.hw_config.empty()) {
    if (!files.file.empty()) throw InputError("give one of --config and --hw-config");
    files.file = f.hw_config;
  }
  std::vector<KeyAlias> aliases = scene_aliases(f.scene);
  aliases.push_back({"--algo", "run.algorithms", f.algo});
  aliases.push_back({"--texels", "shadow.texels", f.texels});
  aliases.push_back({"--alpha", "shadow.alpha", f.alpha});
  config::ExperimentConfig base;
  base.algorithms = {"logp"};
  const config::ExperimentConfig c = resolve_experiment(files, aliases, base);
  if (c.algorithms.size() != 1)
    throw InputError("hw: --algo (run.algorithms) names " + std::to_string(c.algorithms.size()) +
                     " algorithms; hw takes one");
  o.scene = to_scene_options(scene_flags_of(c.scene));
  check_algorithm_names(c.algorithms, "--algo");
  o.algorithm = c.algorithms.front();
  o.texels = c.shadow.texels;
  o.alpha = c.shadow.alpha;
  o.config = c.hw();
  o.configuration = c;
  o.json = f.json;
  o.lookup = !f.no_lookup;
  const auto file = [](const std::string& path, const char* flag,
                       std::optional<std::filesystem::path>& into) {
    if (path.empty()) return;
    check_output_file(path, flag);
    into = path;
  };
  file(f.dump_coverage, "--dump-coverage", o.dump_coverage);
  file(f.dump_overdraw, "--dump-overdraw", o.dump_overdraw);
  file(f.dump_tile_visits, "--dump-tile-visits", o.dump_tile_visits);
  file(f.out, "--out", o.out);
  return o;
}

void add_common(CLI::App* cmd, HwFlags& f) {
  add_scene_flags(cmd, f.scene);
  add_config_flags(cmd, f.config);
  cmd->add_option("--algo", f.algo,
                  "one algorithm (its maps; linear = warp disabled; sets run.algorithms, default "
                  "logp)");
  cmd->add_option("--texels", f.texels,
                  "texel budget: N or WxH, 1..2^28 texels (sets shadow.texels, default 1024x1024)");
  cmd->add_option("--alpha", f.alpha,
                  "Eq. 81 resolution bias, in (0, 1) (sets shadow.alpha, default 0.5)");
  cmd->add_option("--hw-config", f.hw_config,
                  "the same as --config (a HwConfig file holds hardware keys only)");
}
}  // namespace

CommandHandle add_hw_command(CLI::App& cli) {
  auto f = std::make_shared<HwFlags>();
  CLI::App* hw = cli.add_subcommand(
      "hw",
      "hardware-model report: counters, depth compression, memory traffic and storage, "
      "linear vs log");
  add_common(hw, *f);
  hw->add_flag("--json", f->json, "print the report as JSON");
  hw->add_option("--out", f->out, "also write the JSON report to this file");
  hw->add_flag("--no-lookup", f->no_lookup, "skip the eye pass (no texture-cache model)");
  hw->add_option("--dump-coverage", f->dump_coverage,
                 "EXR with channel 'coverage': fragments passing the coverage test per texel of "
                 "the first partition (log side), before the depth test");
  hw->add_option("--dump-overdraw", f->dump_overdraw,
                 "EXR heatmap with channels 'fragments' (coverage passes per texel) and "
                 "'overdraw' (fragments beyond the first) of the first partition (log side)");
  hw->add_option("--dump-tile-visits", f->dump_tile_visits,
                 "EXR heatmap with channel 'visits': (triangle, depth tile) visits per depth tile "
                 "(one pixel per depth.tile tile) of the first partition (log side)");
  auto sf = std::make_shared<HwFlags>();
  CLI::App* sweep =
      hw->add_subcommand("sweep", "cross product over HwConfig fields; CSV per point");
  add_common(sweep, *sf);
  sweep->add_option("--param", sf->params, "key=v1,v2,... (repeatable)")->required();
  sweep->add_option("--csv", sf->csv, "write the CSV here (default: stdout)");
  return {hw, [hw, sweep, f, sf]() {
            if (sweep->parsed()) {
              HwSweepOptions o;
              o.base = to_options(*sf);
              o.base.lookup = false;
              for (const std::string& p : sf->params) o.params.push_back(parse_sweep_param(p));
              if (!sf->csv.empty()) {
                check_output_file(sf->csv, "--csv");
                o.csv = sf->csv;
              }
              return run_hw_sweep(o);
            }
            return run_hw(to_options(*f));
          }};
}

}  // namespace logpsm::app
