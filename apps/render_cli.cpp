// `logpsm render`: flags and the runner.
#include "cli_common.h"

#include "core/error.h"
#include "hwmodel/hw_config.h"
#include "input_check.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>

namespace logpsm::app {

namespace {
struct RenderFlags {
  SceneFlags scene;
  std::string algos = "standard,p,logp", texels = "1024x1024", out;
  // Raster settings: each sets a HwConfig key (input_check.h), checked as `hw --set` checks it.
  std::optional<std::string> tile, subtexel_bits, depth_bits, exp_mode, exp_entries, exp_bits,
      threads;
  bool no_clip = false;
  RenderOptions options;
};

// "--exp-entries": "exp table entries N" + " (exp.entries, entries, default 256)".
std::string key_help(const char* what, const char* key) {
  std::string unit;
  for (const hw::HwConfigKey& k : hw::hw_config_keys())
    if (k.key == key) unit = k.unit.empty() ? "" : ", " + k.unit;
  return std::string(what) + " (sets " + key + unit + ", default " +
         hw::get_hw_config(hw::HwConfig{}, key) + ")";
}
}  // namespace

CommandHandle add_render_command(CLI::App& cli) {
  auto f = std::make_shared<RenderFlags>();
  RenderOptions& ro = f->options;
  CLI::App* render = cli.add_subcommand("render",
                                        "render one frame: shadow maps, lookup, truth, "
                                        "metrics, images and report.json");
  add_scene_flags(render, f->scene);
  render->add_option("--algo", f->algos, "algorithms, comma separated, each once")
      ->capture_default_str();
  render->add_option("--texels", f->texels, "texel budget per algorithm: N or WxH, 1..2^28")
      ->capture_default_str();
  render->add_option("--alpha", ro.settings.alpha, "Eq. 81 resolution bias towards t, in (0, 1)")
      ->capture_default_str();
  render->add_flag("--pseudo-near", ro.settings.pseudo_near,
                   "fit the plan to the visible depth range (Sec. 7.1)");
  render->add_flag("--no-scene-clip", f->no_clip, "fit the plan to the whole view frustum");
  render->add_flag("--cos-theta", ro.settings.include_cos_theta,
                   "include the 1/cos^2(theta) factor in S");
  render
      ->add_option("--bias-constant", ro.settings.bias_constant,
                   "lookup depth bias in depth LSBs, [0, 2^20]")
      ->capture_default_str();
  render
      ->add_option("--bias-slope", ro.settings.bias_slope,
                   "lookup slope-scaled bias, a factor of the depth change across one texel, "
                   "[0, 64]")
      ->capture_default_str();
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
  return {render, [f]() {
            RenderOptions o = f->options;
            o.scene = to_scene_options(f->scene);
            o.algorithms = split_commas(f->algos);
            o.settings.texels = parse_texel_budget(f->texels);
            o.settings.clip_to_scene = !f->no_clip;
            o.settings.raster =
                hw_config_from_flags({{"--tile", "raster.bin_size", f->tile},
                                      {"--subtexel-bits", "setup.subtexel_bits", f->subtexel_bits},
                                      {"--depth-bits", "depth.bits", f->depth_bits},
                                      {"--exp-mode", "exp.mode", f->exp_mode},
                                      {"--exp-entries", "exp.entries", f->exp_entries},
                                      {"--exp-bits", "exp.bits", f->exp_bits},
                                      {"--threads", "raster.threads", f->threads}})
                    .raster;
            o.out = f->out;
            return run_render(o);
          }};
}

}  // namespace logpsm::app
