// `logpsm render`: flags and the runner.
#include "cli_common.h"

#include "core/error.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace logpsm::app {

namespace {
struct RenderFlags {
  SceneFlags scene;
  std::string algos = "standard,p,logp", texels = "1024x1024", exp_mode = "table_lerp", out;
  bool no_clip = false;
  RenderOptions options;
};
}  // namespace

CommandHandle add_render_command(CLI::App& cli) {
  auto f = std::make_shared<RenderFlags>();
  RenderOptions& ro = f->options;
  CLI::App* render = cli.add_subcommand("render",
                                        "render one frame: shadow maps, lookup, truth, "
                                        "metrics, images and report.json");
  add_scene_flags(render, f->scene);
  render->add_option("--algo", f->algos, "algorithms, comma separated")->capture_default_str();
  render->add_option("--texels", f->texels, "texel budget per algorithm: N or WxH")
      ->capture_default_str();
  render->add_option("--alpha", ro.settings.alpha, "Eq. 81 resolution bias towards t")
      ->capture_default_str();
  render->add_flag("--pseudo-near", ro.settings.pseudo_near,
                   "fit the plan to the visible depth range (Sec. 7.1)");
  render->add_flag("--no-scene-clip", f->no_clip, "fit the plan to the whole view frustum");
  render->add_flag("--cos-theta", ro.settings.include_cos_theta,
                   "include the 1/cos^2(theta) factor in S");
  render->add_option("--bias-constant", ro.settings.bias_constant, "depth bias in depth LSBs")
      ->capture_default_str();
  render
      ->add_option("--bias-slope", ro.settings.bias_slope,
                   "slope-scaled bias, in depth change across one texel")
      ->capture_default_str();
  render->add_option("--tile", ro.settings.raster.tile_size, "rasterizer tile size")
      ->capture_default_str();
  render->add_option("--subtexel-bits", ro.settings.raster.subtexel_bits, "vertex snapping bits")
      ->capture_default_str();
  render->add_option("--depth-bits", ro.settings.raster.depth_bits, "24 or 32")
      ->capture_default_str();
  render->add_option("--exp-mode", f->exp_mode, "exact | table | table_lerp")
      ->capture_default_str();
  render->add_option("--exp-entries", ro.settings.raster.exp.entries, "exp table entries N")
      ->capture_default_str();
  render->add_option("--exp-bits", ro.settings.raster.exp.output_bits, "exp output bits F")
      ->capture_default_str();
  render->add_option("--threads", ro.settings.raster.threads, "0 = all cores")
      ->capture_default_str();
  render->add_option("--out", f->out, "output folder")->required();
  render->add_flag("--quiet", ro.quiet, "no summary table");
  return {render, [f]() {
            RenderOptions o = f->options;
            o.scene = to_scene_options(f->scene);
            o.algorithms = split_commas(f->algos);
            o.settings.texels = parse_texel_budget(f->texels);
            o.settings.clip_to_scene = !f->no_clip;
            o.settings.raster.exp.mode = parse_exp_mode(f->exp_mode);
            if (o.settings.raster.depth_bits != 24 && o.settings.raster.depth_bits != 32)
              throw InputError("--depth-bits must be 24 or 32");
            o.out = f->out;
            return run_render(o);
          }};
}

}  // namespace logpsm::app
