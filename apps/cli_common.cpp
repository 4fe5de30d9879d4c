#include "cli_common.h"

#include "core/error.h"
#include "input_check.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdio>
#include <limits>

namespace logpsm::app {

// "512x384" -> (512, 384); "1024" -> (1024, 1024) when square_ok.
std::pair<long long, long long> parse_size(const std::string& text, const std::string& what,
                                           bool square_ok, const std::string& range) {
  const std::string valid = range.empty() ? "" : " (" + range + ")";
  auto number = [&](std::string_view s) {
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size() || v <= 0)
      throw InputError(what + " = '" + text + "': not a positive whole number" +
                       (square_ok ? " or WxH" : " WxH") + valid);
    return v;
  };
  const size_t x = text.find('x');
  if (x == std::string::npos) {
    if (!square_ok) throw InputError(what + " = '" + text + "': expected WxH" + valid);
    const long long v = number(text);
    return {v, v};
  }
  return {number(std::string_view(text).substr(0, x)),
          number(std::string_view(text).substr(x + 1))};
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    const std::string item =
        s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void add_scene_flags(CLI::App* cmd, SceneFlags& f) {
  cmd->add_option("--scene", f.scene, "town | plane-poles | street | a .gltf/.glb file")
      ->capture_default_str();
  cmd->add_option("--seed", f.seed_text, "seed of the procedural scene, 0..2^64-1")
      ->default_str("1");
  cmd->add_option("--view", f.view_file, "view/light JSON file (see data/views/)");
  cmd->add_option("--gamma", f.gamma, "light: angle to the view direction, [0, 180] degrees");
  cmd->add_option("--azimuth", f.azimuth,
                  "light: azimuth about the view direction, degrees (finite; needs --gamma)");
  cmd->add_option("--light-dir", f.light_dir, "light: direction it travels, X,Y,Z");
  cmd->add_option("--point-light", f.point_light, "light: point light position X,Y,Z");
  cmd->add_option("--camera-pos", f.camera_pos, "camera position X,Y,Z");
  cmd->add_option("--camera-target", f.camera_target, "camera target point X,Y,Z");
  cmd->add_option("--camera-dir", f.camera_dir, "camera view direction X,Y,Z");
  cmd->add_option("--up", f.up, "camera up vector X,Y,Z");
  cmd->add_option("--fov", f.fov, "vertical field of view, (0, 180) degrees");
  cmd->add_option("--near", f.near, "near plane distance, > 0, below --far");
  cmd->add_option("--far", f.far, "far plane distance, > 0");
  cmd->add_option("--fn", f.fn, "far/near ratio > 1: keeps far, sets near = far / fn");
  cmd->add_option("--image", f.image, "image size WxH, 1..16384 each (default 512x512)");
}

SceneOptions to_scene_options(const SceneFlags& f) {
  SceneOptions o;
  if (f.scene.empty()) throw InputError("--scene names no scene");
  o.scene = f.scene;
  o.seed = f.seed_text.empty()
               ? f.seed
               : parse_unsigned(f.seed_text, "--seed", 0, std::numeric_limits<uint64_t>::max(), "");
  if (!f.view_file.empty()) o.view_file = f.view_file;
  ViewLightSpec& s = o.flags;
  s.origin = "command line";
  // validate() below names the flags, not the view file's keys.
  s.key_names = {{"camera.position", "--camera-pos"},
                 {"camera.target", "--camera-target"},
                 {"camera.direction", "--camera-dir"},
                 {"camera.up", "--up"},
                 {"camera.fov", "--fov"},
                 {"camera.near", "--near"},
                 {"camera.far", "--far"},
                 {"camera.fn", "--fn"},
                 {"light", "--light-dir / --gamma / --point-light"},
                 {"light.direction", "--light-dir"},
                 {"light.point", "--point-light"},
                 {"light.gamma", "--gamma"},
                 {"light.azimuth", "--azimuth"}};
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
    const std::string range = "width and height in 1..16384 pixels";
    const auto [w, h] = parse_size(f.image, "--image", false, range);
    if (w > 16384 || h > 16384) throw InputError("--image = '" + f.image + "': " + range);
    s.width = int(w);
    s.height = int(h);
  }
  // Every value given as a flag, before a scene is loaded (the view file is checked when read).
  validate(s);
  return o;
}

hw::ExpMode parse_exp_mode(const std::string& s) {
  if (s == "exact") return hw::ExpMode::exact;
  if (s == "table") return hw::ExpMode::table;
  if (s == "table_lerp") return hw::ExpMode::table_lerp;
  throw InputError("--exp-mode: '" + s + "' is not one of exact, table, table_lerp");
}

int not_implemented(const char* what, int issue) {
  std::fprintf(stderr, "logpsm %s: not implemented in this build yet (planned in issue %d)\n", what,
               issue);
  return 2;
}

uint64_t parse_texel_budget(const std::string& text) {
  const std::string range = "N or WxH texels, 1..2^28 texels per algorithm";
  const auto [tw, th] = parse_size(text, "--texels", true, range);
  const bool pair = text.find('x') != std::string::npos;
  if (tw > (1LL << 28) || th > (1LL << 28) || (pair ? tw * th : tw) > (1LL << 28))
    throw InputError("--texels = '" + text + "': more than 2^28 texels (" + range + ")");
  return uint64_t(pair ? tw * th : tw);
}

}  // namespace logpsm::app
