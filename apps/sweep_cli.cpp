// `logpsm sweep`: flags and the runner (docs/sweeps.md).
#include "cli_common.h"
#include "sweep_command.h"

#include "core/error.h"
#include "input_check.h"

#include <CLI/CLI.hpp>

#include <limits>
#include <memory>
#include <optional>

namespace logpsm::app {

namespace {
struct SweepFlags {
  std::string scenes = "town", views, algos = "standard,p,logp", texels = "1024x1024", gammas, out,
              scene_seed = "1", seed = "1";
  std::optional<std::string> exp_mode, threads;
  std::optional<int> lights;
  bool no_dram = false, no_images = false;
  SweepOptions options;
};
}  // namespace

CommandHandle add_sweep_command(CLI::App& cli) {
  auto f = std::make_shared<SweepFlags>();
  SweepOptions& so = f->options;
  sweep::SweepConfig& sc = so.config;
  CLI::App* cmd = cli.add_subcommand(
      "sweep",
      "speed against error: scenes x views x lights x algorithms x texel budgets "
      "against ray-traced truth, one resumable CSV row per run");
  cmd->add_option("--scene", f->scenes,
                  "scenes, comma separated: town, plane-poles, street, FILE.glb")
      ->capture_default_str();
  cmd->add_option("--scene-seed", f->scene_seed, "seed of the procedural scenes, 0..2^64-1")
      ->capture_default_str();
  cmd->add_option("--view", f->views, "view files, comma separated (default: each scene's view)");
  cmd->add_option("--algo", f->algos, "algorithms, comma separated, each once")
      ->capture_default_str();
  cmd->add_option("--texels", f->texels,
                  "texel budgets, comma separated: N or WxH each, 64..2^28 texels")
      ->capture_default_str();
  cmd->add_option("--lights", f->lights,
                  "K light directions uniform on the upper hemisphere, 1..100000");
  cmd->add_option("--seed", f->seed, "seed of the light directions, 0..2^64-1")
      ->capture_default_str();
  cmd->add_option("--gamma", f->gammas,
                  "instead of --lights: gamma values in [0, 180] degrees, comma "
                  "separated (the view's convention)");
  cmd->add_option("--azimuth", sc.azimuth_deg, "azimuth for --gamma, degrees (finite)")
      ->capture_default_str();
  cmd->add_option("--image", so.image, "image size WxH of every view, 1..16384 each");
  cmd->add_option("--jobs", sc.jobs,
                  "lights rendered at once, 1..256 (1: each light uses every core)")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads,
                  "threads of ray caster and rasterizer, 0 = all cores, [0, 1024] (sets "
                  "raster.threads)");
  cmd->add_option("--alpha", sc.settings.alpha, "Eq. 81 resolution bias, in (0, 1)")
      ->capture_default_str();
  cmd->add_flag("--pseudo-near", sc.settings.pseudo_near, "fit plans to the visible depth range");
  cmd->add_option("--exp-mode", f->exp_mode,
                  "exact | table | table_lerp (sets exp.mode, default table_lerp)");
  cmd->add_flag("--no-dram", f->no_dram, "skip the memory model (empty DRAM columns)");
  cmd->add_flag("--no-images", f->no_images, "skip the images of light 0");
  cmd->add_option("--out", f->out, "output folder (a rerun resumes it)")->required();
  cmd->add_flag("--quiet", so.quiet, "no progress bar or summary");
  return {cmd, [f]() {
            SweepOptions o = f->options;
            o.scenes = split_commas(f->scenes);
            o.views = split_commas(f->views);
            o.scene_seed = parse_unsigned(f->scene_seed, "--scene-seed", 0,
                                          std::numeric_limits<uint64_t>::max(), "");
            o.config.seed =
                parse_unsigned(f->seed, "--seed", 0, std::numeric_limits<uint64_t>::max(), "");
            o.config.algorithms = split_commas(f->algos);
            check_algorithm_names(o.config.algorithms, "--algo");
            o.config.texels.clear();
            for (const std::string& t : split_commas(f->texels))
              o.config.texels.push_back(parse_texel_budget(t));
            if (f->lights) {
              check_integer("--lights", *f->lights, 1, 100000, "light directions");
              o.config.lights = *f->lights;
            }
            for (const std::string& g : split_commas(f->gammas))
              o.config.gammas_deg.push_back(
                  parse_number(g, "--gamma", NumberRange{0, 180, false, false, "degrees"}));
            if (!f->gammas.empty() && o.config.gammas_deg.empty())
              throw InputError("--gamma names no value (degrees in [0, 180], comma separated)");
            check_number("--azimuth", o.config.azimuth_deg, NumberRange{.unit = "degrees"});
            check_number("--alpha", o.config.settings.alpha,
                         NumberRange{0, 1, true, true, "(Eq. 81 resolution bias, no unit)"});
            check_integer("--jobs", o.config.jobs, 1, 256, "lights at once");
            o.config.settings.raster =
                hw_config_from_flags({{"--exp-mode", "exp.mode", f->exp_mode},
                                      {"--threads", "raster.threads", f->threads}})
                    .raster;
            o.config.dram = !f->no_dram;
            o.config.images = !f->no_images;
            o.config.out = f->out;
            return run_sweep_command(o);
          }};
}

CommandHandle add_report_command(CLI::App& cli) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = cli.add_subcommand(
      "report", "a self-contained HTML page from sweep and render outputs (docs/reports.md)");
  cmd->add_option("--from", o->from, "folder with a sweep and/or render outputs")->required();
  cmd->add_option("--out", o->out, "output folder for index.html and plots/")->required();
  return {cmd, [o]() { return run_report_command(*o); }};
}

}  // namespace logpsm::app
