// `logpsm render`: flags and the runner.
#include "cli_common.h"

#include "input_check.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/hw_config.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>

namespace logpsm::app {

namespace {
// Every flag but --out, --quiet and --memory-model is an alias of a configuration key
// (config/experiment.h).
struct RenderFlags {
  SceneFlags scene;
  ConfigFlags config;
  std::optional<std::string> algos, texels, alpha, bias_constant, bias_slope, tile, subtexel_bits,
      depth_bits, exp_mode, exp_entries, exp_bits, threads;
  bool pseudo_near = false, no_clip = false, cos_theta = false;
  std::string out;
  RenderOptions options;
};

// "--exp-entries": "exp table entries N" + " (sets exp.entries, entries, default 256)".
std::string key_help(const char* what, const char* key) {
  const config::ConfigKey* k = config::find_config_key(key);
  const std::string unit = k && !k->unit.empty() && k->unit != "1" ? ", " + k->unit : "";
  return std::string(what) + " (sets " + key + unit + ", default " +
         (k ? k->default_value : std::string()) + ")";
}
}  // namespace

CommandHandle add_render_command(CLI::App& cli) {
  auto f = std::make_shared<RenderFlags>();
  RenderOptions& ro = f->options;
  CLI::App* render = cli.add_subcommand("render",
                                        "render one frame: shadow maps, lookup, truth, "
                                        "metrics, images and report.json");
  add_scene_flags(render, f->scene);
  add_config_flags(render, f->config);
  render->add_option("--algo", f->algos,
                     key_help("algorithms, comma separated, each once", "run.algorithms"));
  render->add_option("--texels", f->texels,
                     key_help("texel budget per algorithm: N or WxH, 1..2^28", "shadow.texels"));
  render->add_option("--alpha", f->alpha,
                     key_help("Eq. 81 resolution bias towards t, in (0, 1)", "shadow.alpha"));
  render->add_flag("--pseudo-near", f->pseudo_near,
                   "fit the plan to the visible depth range, Sec. 7.1 (sets shadow.pseudo_near)");
  render->add_flag("--no-scene-clip", f->no_clip,
                   "fit the plan to the whole view frustum (sets shadow.clip_to_scene=false)");
  render->add_flag("--cos-theta", f->cos_theta,
                   "include the 1/cos^2(theta) factor in S (sets shadow.cos_theta)");
  render->add_option(
      "--bias-constant", f->bias_constant,
      key_help("lookup depth bias in depth LSBs, [0, 2^20]", "shadow.bias_constant"));
  render->add_option("--bias-slope", f->bias_slope,
                     key_help("lookup slope-scaled bias, a factor of the depth change across one "
                              "texel, [0, 64]",
                              "shadow.bias_slope"));
  render->add_option(
      "--tile", f->tile,
      key_help("rasterizer bin size in texels, a power of two in [8, 128]", "raster.bin_size"));
  render->add_option("--subtexel-bits", f->subtexel_bits,
                     key_help("vertex snapping bits, [1, 16]", "setup.subtexel_bits"));
  render->add_option("--depth-bits", f->depth_bits, key_help("24 or 32", "depth.bits"));
  render->add_option("--exp-mode", f->exp_mode, key_help("exact | table | table_lerp", "exp.mode"));
  render->add_option("--exp-entries", f->exp_entries,
                     key_help("exp table entries N, [1, 2^20]", "exp.entries"));
  render->add_option("--exp-bits", f->exp_bits,
                     key_help("exp output fraction bits F, [4, 52]", "exp.bits"));
  render->add_option("--threads", f->threads,
                     key_help("threads, 0 = all cores, [0, 1024]", "raster.threads"));
  render->add_option("--out", f->out, "output folder")->required();
  render->add_flag("--quiet", ro.quiet, "no summary table or warnings");
  render->add_flag("--memory-model", ro.memory_model,
                   "run the memory model (depth and lookup DRAM traffic, overdraw, Hi-Z) into "
                   "report.json, with the configuration's depth.*, memory.* and hiz.* keys");
  return {render, [f]() {
            const auto flag = [](bool given, const char* value) {
              return given ? std::optional<std::string>(value) : std::nullopt;
            };
            std::vector<KeyAlias> aliases = scene_aliases(f->scene);
            for (KeyAlias a : std::vector<KeyAlias>{
                     {"--algo", "run.algorithms", f->algos},
                     {"--texels", "shadow.texels", f->texels},
                     {"--alpha", "shadow.alpha", f->alpha},
                     {"--pseudo-near", "shadow.pseudo_near", flag(f->pseudo_near, "true")},
                     {"--no-scene-clip", "shadow.clip_to_scene", flag(f->no_clip, "false")},
                     {"--cos-theta", "shadow.cos_theta", flag(f->cos_theta, "true")},
                     {"--bias-constant", "shadow.bias_constant", f->bias_constant},
                     {"--bias-slope", "shadow.bias_slope", f->bias_slope},
                     {"--tile", "raster.bin_size", f->tile},
                     {"--subtexel-bits", "setup.subtexel_bits", f->subtexel_bits},
                     {"--depth-bits", "depth.bits", f->depth_bits},
                     {"--exp-mode", "exp.mode", f->exp_mode},
                     {"--exp-entries", "exp.entries", f->exp_entries},
                     {"--exp-bits", "exp.bits", f->exp_bits},
                     {"--threads", "raster.threads", f->threads}})
              aliases.push_back(a);
            const config::ExperimentConfig c = resolve_experiment(f->config, aliases);
            RenderOptions o = f->options;
            o.scene = to_scene_options(scene_flags_of(c.scene));
            o.algorithms = c.algorithms;
            o.settings = c.shadow;
            o.configuration = c;
            o.out = f->out;
            return run_render(o);
          }};
}

}  // namespace logpsm::app
