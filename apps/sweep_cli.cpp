// `logpsm sweep`: flags and the runner (docs/sweeps.md).
#include "cli_common.h"
#include "sweep_command.h"

#include "core/error.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <memory>

namespace logpsm::app {

namespace {
struct SweepFlags {
  std::string scenes = "town", views, algos = "standard,p,logp", texels = "1024x1024", gammas, out,
              exp_mode = "table_lerp";
  bool no_dram = false, no_images = false;
  SweepOptions options;
};

double parse_number(const std::string& text, const std::string& what) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw InputError(what + ": '" + text + "' is not a number");
  return v;
}
}  // namespace

CommandHandle add_sweep_command(CLI::App& cli) {
  auto f = std::make_shared<SweepFlags>();
  SweepOptions& so = f->options;
  sweep::SweepConfig& sc = so.config;
  CLI::App* cmd = cli.add_subcommand(
      "sweep",
      "speed against error: scenes x views x lights x algorithms x texel budgets "
      "against ray-traced truth, one resumable CSV row per run");
  cmd->add_option("--scene", f->scenes, "scenes, comma separated: town, plane-poles, FILE.glb")
      ->capture_default_str();
  cmd->add_option("--scene-seed", so.scene_seed, "seed of the procedural scenes")
      ->capture_default_str();
  cmd->add_option("--view", f->views, "view files, comma separated (default: each scene's view)");
  cmd->add_option("--algo", f->algos, "algorithms, comma separated")->capture_default_str();
  cmd->add_option("--texels", f->texels, "texel budgets, comma separated: N or WxH each")
      ->capture_default_str();
  cmd->add_option("--lights", sc.lights, "K light directions uniform on the upper hemisphere");
  cmd->add_option("--seed", sc.seed, "seed of the light directions")->capture_default_str();
  cmd->add_option("--gamma", f->gammas,
                  "instead of --lights: gamma values in degrees, comma "
                  "separated (the view's convention)");
  cmd->add_option("--azimuth", sc.azimuth_deg, "azimuth for --gamma, degrees")
      ->capture_default_str();
  cmd->add_option("--image", so.image, "image size WxH of every view");
  cmd->add_option("--jobs", sc.jobs, "lights rendered at once (1: each light uses every core)")
      ->capture_default_str();
  cmd->add_option("--threads", sc.settings.raster.threads,
                  "threads of ray caster and rasterizer, "
                  "0 = all cores")
      ->capture_default_str();
  cmd->add_option("--alpha", sc.settings.alpha, "Eq. 81 resolution bias")->capture_default_str();
  cmd->add_flag("--pseudo-near", sc.settings.pseudo_near, "fit plans to the visible depth range");
  cmd->add_option("--exp-mode", f->exp_mode, "exact | table | table_lerp")->capture_default_str();
  cmd->add_flag("--no-dram", f->no_dram, "skip the memory model (empty DRAM columns)");
  cmd->add_flag("--no-images", f->no_images, "skip the images of light 0");
  cmd->add_option("--out", f->out, "output folder (a rerun resumes it)")->required();
  cmd->add_flag("--quiet", so.quiet, "no progress bar or summary");
  return {cmd, [f]() {
            SweepOptions o = f->options;
            o.scenes = split_commas(f->scenes);
            o.views = split_commas(f->views);
            o.config.algorithms = split_commas(f->algos);
            o.config.texels.clear();
            for (const std::string& t : split_commas(f->texels))
              o.config.texels.push_back(parse_texel_budget(t));
            for (const std::string& g : split_commas(f->gammas))
              o.config.gammas_deg.push_back(parse_number(g, "--gamma"));
            o.config.settings.raster.exp.mode = parse_exp_mode(f->exp_mode);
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
