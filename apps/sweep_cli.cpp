// `logpsm sweep`: flags and the runner (docs/sweeps.md).
#include "cli_common.h"
#include "sweep_command.h"

#include "logpsm/sweep/request.h"

#include "input_check.h"
#include "logpsm/core/error.h"

#include <CLI/CLI.hpp>

#include <limits>
#include <memory>
#include <optional>

namespace logpsm::app {

namespace {
// --scene, --view and --texels are the sweep's own axes (lists); every other setting is an alias
// of a configuration key (config/experiment.h), so --config and --set reach all of them.
struct SweepFlags {
  ConfigFlags config;
  std::optional<std::string> scenes, views, texels, algos, gammas, scene_seed, seed, exp_mode,
      threads, lights, azimuth, alpha, image, jobs, shard;
  std::vector<std::string> vary;
  bool pseudo_near = false, light_sphere = false, no_dram = false, no_images = false,
       no_hw_error = false;
  std::string out;
  SweepOptions options;
  MergeOptions merge;
};

std::vector<sweep::VariedKey> parse_vary(const std::vector<std::string>& flags) {
  std::vector<sweep::VariedKey> out;
  for (const std::string& f : flags) out.push_back(sweep::parse_varied_key(f));
  return out;
}
}  // namespace

CommandHandle add_sweep_command(CLI::App& cli) {
  auto f = std::make_shared<SweepFlags>();
  SweepOptions& so = f->options;
  CLI::App* cmd = cli.add_subcommand(
      "sweep",
      "speed against error: scenes x views x lights x algorithms x texel budgets x varied keys "
      "against ray-traced truth, one resumable CSV row per run");
  add_config_flags(cmd, f->config);
  cmd->add_option("--scene", f->scenes,
                  "scenes, comma separated: town, plane-poles, street, FILE.glb (default: "
                  "scene.name)");
  cmd->add_option("--scene-seed", f->scene_seed,
                  "seed of the procedural scenes, 0..2^64-1 (sets scene.seed)");
  cmd->add_option("--view", f->views,
                  "view files, comma separated (default: view.file, else each scene's view)");
  cmd->add_option("--algo", f->algos,
                  "algorithms, comma separated, each once (sets run.algorithms, default "
                  "standard,p,logp)");
  cmd->add_option("--texels", f->texels,
                  "texel budgets, comma separated: N or WxH each, 64..2^28 texels (default: "
                  "shadow.texels)");
  cmd->add_option("--vary", f->vary,
                  "key=v1,v2,...: a run or hardware key of `logpsm config --list` in a cross "
                  "product with everything else (repeatable)");
  cmd->add_option("--lights", f->lights,
                  "K light directions stratified over the upper hemisphere, 1..100000 (sets "
                  "lights.count)");
  cmd->add_flag("--light-sphere", f->light_sphere,
                "--lights over the whole sphere of directions (sets lights.sphere)");
  cmd->add_option("--seed", f->seed, "seed of the light directions, 0..2^64-1 (sets lights.seed)");
  cmd->add_option("--gamma", f->gammas,
                  "instead of --lights: gamma values in [0, 180] degrees, comma separated, the "
                  "view's convention (sets lights.gammas)");
  cmd->add_option("--azimuth", f->azimuth,
                  "azimuth for --gamma, degrees (finite; sets light.azimuth, default 0)");
  cmd->add_option("--image", f->image,
                  "image size WxH of every view, 1..16384 each (sets view.image)");
  cmd->add_option("--jobs", f->jobs,
                  "lights rendered at once, 1..256 (1: each light uses every core)");
  cmd->add_option("--threads", f->threads,
                  "threads of ray caster and rasterizer, 0 = all cores, [0, 1024] (sets "
                  "raster.threads)");
  cmd->add_option("--alpha", f->alpha, "Eq. 81 resolution bias, in (0, 1) (sets shadow.alpha)");
  cmd->add_flag("--pseudo-near", f->pseudo_near,
                "fit plans to the visible depth range (sets shadow.pseudo_near)");
  cmd->add_option("--exp-mode", f->exp_mode,
                  "exact | table | table_lerp (sets exp.mode, default table_lerp)");
  cmd->add_flag("--no-dram", f->no_dram, "skip the memory model (empty DRAM columns)");
  cmd->add_flag("--no-hw-error", f->no_hw_error,
                "skip the hardware-induced error (empty hw_error columns)");
  cmd->add_flag("--no-images", f->no_images, "skip the images of light 0");
  cmd->add_option("--shard", f->shard,
                  "K/N: only shard K of N (1 <= K <= N), the scene x view x light groups g "
                  "with g mod N = K - 1; `logpsm sweep merge` joins the N folders");
  cmd->add_option("--out", f->out, "output folder (a rerun resumes it)");
  cmd->add_flag("--quiet", so.quiet, "no progress bar or summary");
  CLI::App* merge = cmd->add_subcommand(
      "merge",
      "merge the --out folders of shards 1/N..N/N into the folder one unsharded sweep "
      "writes (docs/sweeps.md, \"Shards\")");
  merge->add_option("DIR", f->merge.shards, "the shards' folders, in any order")->required();
  merge->add_option("--out", f->merge.out, "the merged folder (new or empty)")->required();
  merge->add_flag("--quiet", f->merge.quiet, "no summary");
  cmd->require_subcommand(0, 1);
  return {cmd, [f, merge]() {
            if (merge->parsed()) return run_sweep_merge_command(f->merge);
            if (f->out.empty()) throw InputError("sweep: --out DIR is required");
            const auto flag = [](bool given, const char* value) {
              return given ? std::optional<std::string>(value) : std::nullopt;
            };
            const std::vector<KeyAlias> aliases = {
                {"--scene-seed", "scene.seed", f->scene_seed},
                {"--image", "view.image", f->image},
                {"--algo", "run.algorithms", f->algos},
                {"--lights", "lights.count", f->lights},
                {"--light-sphere", "lights.sphere", flag(f->light_sphere, "true")},
                {"--seed", "lights.seed", f->seed},
                {"--gamma", "lights.gammas", f->gammas},
                {"--azimuth", "light.azimuth", f->azimuth},
                {"--alpha", "shadow.alpha", f->alpha},
                {"--pseudo-near", "shadow.pseudo_near", flag(f->pseudo_near, "true")},
                {"--exp-mode", "exp.mode", f->exp_mode},
                {"--threads", "raster.threads", f->threads}};
            if (f->lights && *f->lights == "0")
              throw InputError("--lights = 0: must be in [1, 100000] light directions");
            const config::ExperimentConfig c = resolve_experiment(f->config, aliases);
            SweepOptions o = f->options;
            o.configuration = c;
            o.scenes =
                f->scenes ? split_commas(*f->scenes) : std::vector<std::string>{c.scene.name};
            if (f->views)
              o.views = split_commas(*f->views);
            else if (!c.scene.view_file.empty())
              o.views = {c.scene.view_file};
            o.scene_seed = c.scene.seed;
            o.image = c.scene.image;
            sweep::SweepConfig& sc = o.config;
            sc.algorithms = c.algorithms;
            check_algorithm_names(sc.algorithms, "--algo");
            sc.texels.clear();
            if (f->texels) {
              for (const std::string& t : split_commas(*f->texels))
                sc.texels.push_back(parse_texel_budget(t));
            } else {
              sc.texels.push_back(c.shadow.texels);
            }
            sc.lights = c.lights.count;
            sc.seed = c.lights.seed;
            sc.light_sphere = c.lights.sphere;
            sc.gammas_deg = c.lights.gammas_deg;
            if (f->gammas && sc.gammas_deg.empty())
              throw InputError("--gamma names no value (degrees in [0, 180], comma separated)");
            sc.azimuth_deg = c.scene.azimuth_deg.value_or(0.0);
            sc.settings = c.shadow;
            sc.memory = {c.compression, c.memory};
            sc.vary = parse_vary(f->vary);
            if (f->jobs) {
              sc.jobs = int(parse_unsigned(*f->jobs, "--jobs", 1, 256, "lights at once"));
            }
            sc.dram = !f->no_dram;
            sc.images = !f->no_images;
            sc.hw_error = !f->no_hw_error;
            sc.out = f->out;
            if (f->shard) sc.shard = sweep::parse_shard(*f->shard);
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
