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
struct HwFlags {
  SceneFlags scene;
  std::string algo = "logp", texels = "1024x1024", hw_config, dump_coverage, dump_overdraw,
              dump_tile_visits, out, csv;
  std::vector<std::string> sets, params;
  bool json = false, no_lookup = false;
  double alpha = 0.5;
};

// Every value is checked here, before the scene is loaded.
HwOptions to_options(const HwFlags& f) {
  HwOptions o;
  o.scene = to_scene_options(f.scene);
  check_algorithm_names({f.algo}, "--algo");
  o.algorithm = f.algo;
  o.texels = parse_texel_budget(f.texels);
  check_number("--alpha", f.alpha,
               NumberRange{0, 1, true, true, "(Eq. 81 resolution bias, no unit)"});
  o.alpha = f.alpha;
  if (!f.hw_config.empty()) o.config = hw::load_hw_config(f.hw_config);
  for (const std::string& s : f.sets) hw::apply_hw_override(o.config, s);
  hw::validate(o.config);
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
  cmd->add_option("--algo", f.algo, "one algorithm (its maps; linear = warp disabled)")
      ->capture_default_str();
  cmd->add_option("--texels", f.texels, "texel budget: N or WxH, 1..2^28 texels")
      ->capture_default_str();
  cmd->add_option("--alpha", f.alpha, "Eq. 81 resolution bias, in (0, 1)")->capture_default_str();
  cmd->add_option("--hw-config", f.hw_config, "HwConfig JSON file (nested or dotted keys)");
  cmd->add_option("--set", f.sets, "HwConfig override key=value (repeatable), after --hw-config");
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
