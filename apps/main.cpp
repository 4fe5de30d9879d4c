// logpsm: command-line front end. Parses flags (CLI11 is included here only: it costs ~9 s a
// translation unit) into the option structs of commands.h, runs the subcommand and maps errors
// to exit statuses: 0 success, 2 bad input or arguments, 1 internal error.
#include "commands.h"

#include "core/error.h"
#include "param/plan.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdio>
#include <exception>
#include <string>

namespace {

using namespace logpsm;

// "512x384" -> (512, 384); "1024" -> (1024, 1024) when square_ok.
std::pair<long long, long long> parse_size(const std::string& text, const std::string& what,
                                           bool square_ok) {
  auto number = [&](std::string_view s) {
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size() || v <= 0)
      throw InputError(what + ": '" + text + "' is not a positive whole number or WxH");
    return v;
  };
  const size_t x = text.find('x');
  if (x == std::string::npos) {
    if (!square_ok) throw InputError(what + ": expected WxH, got '" + text + "'");
    const long long v = number(text);
    return {v, v};
  }
  return {number(std::string_view(text).substr(0, x)), number(std::string_view(text).substr(x + 1))};
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

struct SceneFlags {
  std::string scene = "town";
  uint64_t seed = 1;
  std::string view_file, light_dir, point_light, camera_pos, camera_target, camera_dir, up, image;
  std::optional<double> gamma, azimuth, fn, fov, near, far;
};

void add_scene_flags(CLI::App* cmd, SceneFlags& f) {
  cmd->add_option("--scene", f.scene, "town | plane-poles | a .gltf/.glb file")
      ->capture_default_str();
  cmd->add_option("--seed", f.seed, "seed of the procedural scene")->capture_default_str();
  cmd->add_option("--view", f.view_file, "view/light JSON file (see data/views/)");
  cmd->add_option("--gamma", f.gamma, "light: angle to the view direction, degrees");
  cmd->add_option("--azimuth", f.azimuth, "light: azimuth about the view direction, degrees");
  cmd->add_option("--light-dir", f.light_dir, "light: direction it travels, X,Y,Z");
  cmd->add_option("--point-light", f.point_light, "light: point light position X,Y,Z");
  cmd->add_option("--camera-pos", f.camera_pos, "camera position X,Y,Z");
  cmd->add_option("--camera-target", f.camera_target, "camera target point X,Y,Z");
  cmd->add_option("--camera-dir", f.camera_dir, "camera view direction X,Y,Z");
  cmd->add_option("--up", f.up, "camera up vector X,Y,Z");
  cmd->add_option("--fov", f.fov, "vertical field of view, degrees");
  cmd->add_option("--near", f.near, "near plane distance");
  cmd->add_option("--far", f.far, "far plane distance");
  cmd->add_option("--fn", f.fn, "far/near ratio: keeps far, sets near = far / fn");
  cmd->add_option("--image", f.image, "image size WxH (default 512x512)");
}

app::SceneOptions to_scene_options(const SceneFlags& f) {
  app::SceneOptions o;
  o.scene = f.scene;
  o.seed = f.seed;
  if (!f.view_file.empty()) o.view_file = f.view_file;
  ViewLightSpec& s = o.flags;
  s.origin = "command line";
  if (!f.light_dir.empty()) s.light_direction = parse_vec3(f.light_dir, "--light-dir");
  if (!f.point_light.empty()) s.light_point = parse_vec3(f.point_light, "--point-light");
  if (f.gamma) s.light_gamma_deg = *f.gamma;
  if (f.azimuth) {
    if (!f.gamma) throw InputError("--azimuth needs --gamma");
    s.light_azimuth_deg = *f.azimuth;
  }
  if (!f.camera_pos.empty()) s.camera_position = parse_vec3(f.camera_pos, "--camera-pos");
  if (!f.camera_target.empty()) s.camera_target = parse_vec3(f.camera_target, "--camera-target");
  if (!f.camera_dir.empty()) s.camera_direction = parse_vec3(f.camera_dir, "--camera-dir");
  if (!f.up.empty()) s.camera_up = parse_vec3(f.up, "--up");
  s.fov_deg = f.fov;
  s.near = f.near;
  s.far = f.far;
  s.fn = f.fn;
  if (!f.image.empty()) {
    const auto [w, h] = parse_size(f.image, "--image", false);
    if (w > 16384 || h > 16384) throw InputError("--image: at most 16384x16384, got " + f.image);
    s.width = int(w);
    s.height = int(h);
  }
  return o;
}

hw::ExpMode parse_exp_mode(const std::string& s) {
  if (s == "exact") return hw::ExpMode::exact;
  if (s == "table") return hw::ExpMode::table;
  if (s == "table_lerp") return hw::ExpMode::table_lerp;
  throw InputError("--exp-mode: '" + s + "' is not one of exact, table, table_lerp");
}

int not_yet(const char* what, int issue) {
  std::fprintf(stderr, "logpsm %s: not implemented in this build yet (planned in issue %d)\n",
               what, issue);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"logpsm: a reference simulator for logarithmic perspective shadow maps"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", "logpsm 0.1.0");

  SceneFlags render_flags;
  std::string algos = "standard,p,logp", texels = "1024x1024", exp_mode = "table_lerp", out;
  app::RenderOptions ro;
  CLI::App* render = cli.add_subcommand("render", "render one frame: shadow maps, lookup, truth, "
                                                  "metrics, images and report.json");
  add_scene_flags(render, render_flags);
  render->add_option("--algo", algos, "algorithms, comma separated")->capture_default_str();
  render->add_option("--texels", texels, "texel budget per algorithm: N or WxH")
      ->capture_default_str();
  render->add_option("--alpha", ro.settings.alpha, "Eq. 81 resolution bias towards t")
      ->capture_default_str();
  render->add_flag("--pseudo-near", ro.settings.pseudo_near,
                   "fit the plan to the visible depth range (Sec. 7.1)");
  bool no_clip = false;
  render->add_flag("--no-scene-clip", no_clip, "fit the plan to the whole view frustum");
  render->add_flag("--cos-theta", ro.settings.include_cos_theta,
                   "include the 1/cos^2(theta) factor in S");
  render->add_option("--bias-constant", ro.settings.bias_constant, "depth bias in depth LSBs")
      ->capture_default_str();
  render->add_option("--bias-slope", ro.settings.bias_slope,
                     "slope-scaled bias, in depth change across one texel")
      ->capture_default_str();
  render->add_option("--tile", ro.settings.raster.tile_size, "rasterizer tile size")
      ->capture_default_str();
  render->add_option("--subtexel-bits", ro.settings.raster.subtexel_bits, "vertex snapping bits")
      ->capture_default_str();
  render->add_option("--depth-bits", ro.settings.raster.depth_bits, "24 or 32")
      ->capture_default_str();
  render->add_option("--exp-mode", exp_mode, "exact | table | table_lerp")->capture_default_str();
  render->add_option("--exp-entries", ro.settings.raster.exp.entries, "exp table entries N")
      ->capture_default_str();
  render->add_option("--exp-bits", ro.settings.raster.exp.output_bits, "exp output bits F")
      ->capture_default_str();
  render->add_option("--threads", ro.settings.raster.threads, "0 = all cores")
      ->capture_default_str();
  render->add_option("--out", out, "output folder")->required();
  render->add_flag("--quiet", ro.quiet, "no summary table");

  cli.add_subcommand("analyze", "analytic error: Table IV, S(gamma) curves, face spacing "
                                "(planned, issue 3)")
      ->allow_extras();
  cli.add_subcommand("hw", "hardware-model report and design-space sweeps (planned, issue 4)")
      ->allow_extras();
  cli.add_subcommand("sweep", "speed-against-error sweeps (planned, issue 5)")->allow_extras();
  cli.add_subcommand("bench", "benchmarks (planned, issue 5; see logpsm_bench)")->allow_extras();

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (render->parsed()) {
      ro.scene = to_scene_options(render_flags);
      ro.algorithms = split_commas(algos);
      const auto [tw, th] = parse_size(texels, "--texels", true);
      const bool square = texels.find('x') != std::string::npos;
      const long long budget = square ? tw * th : tw;
      if (budget > (1LL << 28))
        throw InputError("--texels: at most 2^28 texels per algorithm, got " + texels);
      ro.settings.texels = uint64_t(budget);
      ro.settings.clip_to_scene = !no_clip;
      ro.settings.raster.exp.mode = parse_exp_mode(exp_mode);
      if (ro.settings.raster.depth_bits != 24 && ro.settings.raster.depth_bits != 32)
        throw InputError("--depth-bits must be 24 or 32");
      ro.out = out;
      return app::run_render(ro);
    }
    if (cli.got_subcommand("analyze")) return not_yet("analyze", 3);
    if (cli.got_subcommand("hw")) return not_yet("hw", 4);
    if (cli.got_subcommand("sweep")) return not_yet("sweep", 5);
    if (cli.got_subcommand("bench")) return not_yet("bench", 5);
  } catch (const InputError& e) {
    std::fprintf(stderr, "logpsm: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logpsm: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
