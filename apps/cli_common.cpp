#include "cli_common.h"

#include "input_check.h"
#include "logpsm/core/error.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
  cmd->add_option("--scene", f.scene,
                  "town | plane-poles | street | a .gltf/.glb file (sets scene.name, default "
                  "town)");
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

void add_config_flags(CLI::App* cmd, ConfigFlags& f) {
  cmd->add_option("--config", f.file,
                  "experiment configuration JSON (nested or dotted keys of `logpsm config "
                  "--list`)");
  cmd->add_option("--set", f.sets,
                  "key=value of `logpsm config --list` (repeatable; after --config and the "
                  "flags)");
}

std::optional<std::string> alias_text(const std::optional<double>& value) {
  if (!value) return std::nullopt;
  // Non-finite values are passed on as text, so that the key's own check refuses them.
  if (std::isnan(*value)) return std::string("nan");
  if (std::isinf(*value)) return std::string(*value > 0 ? "inf" : "-inf");
  char s[64];
  const auto r = std::to_chars(s, s + sizeof s, *value);  // the shortest text that reads back
  return std::string(s, r.ptr);
}

namespace {
// "config: KEY = ..." from the registry, as "FLAG (sets KEY) = ..." when an alias set KEY.
[[noreturn]] void rethrow_named(const InputError& e, const std::vector<KeyAlias>& aliases) {
  const std::string what = e.what();
  for (const KeyAlias& a : aliases) {
    if (!a.value) continue;
    const std::string prefix = "config: " + a.key;
    if (what.rfind(prefix, 0) == 0 && (what.size() == prefix.size() || what[prefix.size()] == ' '))
      throw InputError(a.flag + " (sets " + a.key + ")" + what.substr(prefix.size()));
  }
  throw e;
}
}  // namespace

config::ExperimentConfig resolve_experiment(const ConfigFlags& flags,
                                            const std::vector<KeyAlias>& aliases,
                                            config::ExperimentConfig c) {
  if (!flags.file.empty()) c = config::load_config(flags.file, c);
  try {
    for (const KeyAlias& a : aliases)
      if (a.value) config::set_config(c, a.key, *a.value);
  } catch (const InputError& e) {
    rethrow_named(e, aliases);
  }
  for (const std::string& s : flags.sets) config::apply_config_override(c, s);
  try {
    config::validate_config(c);
  } catch (const InputError& e) {
    // A range checked across fields is named by the flag that set it, unless --set did.
    bool by_set = false;
    for (const std::string& s : flags.sets)
      by_set |= std::string(e.what()).rfind("config: " + s.substr(0, s.find('=')) + " ", 0) == 0;
    if (by_set) throw;
    rethrow_named(e, aliases);
  }
  return c;
}

std::vector<KeyAlias> scene_aliases(const SceneFlags& f) {
  const auto text = [](const std::string& s) {
    return s.empty() ? std::nullopt : std::optional<std::string>(s);
  };
  return {{"--scene", "scene.name", text(f.scene)},
          {"--seed", "scene.seed", text(f.seed_text)},
          {"--view", "view.file", text(f.view_file)},
          {"--image", "view.image", text(f.image)},
          {"--fov", "view.fov", alias_text(f.fov)},
          {"--near", "view.near", alias_text(f.near)},
          {"--far", "view.far", alias_text(f.far)},
          {"--fn", "view.far_over_near", alias_text(f.fn)},
          {"--camera-pos", "camera.position", text(f.camera_pos)},
          {"--camera-target", "camera.target", text(f.camera_target)},
          {"--camera-dir", "camera.direction", text(f.camera_dir)},
          {"--up", "camera.up", text(f.up)},
          {"--gamma", "light.gamma", alias_text(f.gamma)},
          {"--azimuth", "light.azimuth", alias_text(f.azimuth)},
          {"--light-dir", "light.direction", text(f.light_dir)},
          {"--point-light", "light.point", text(f.point_light)}};
}

SceneFlags scene_flags_of(const config::SceneSpec& s) {
  SceneFlags f;
  f.scene = s.name;
  f.seed = s.seed;
  f.view_file = s.view_file;
  f.image = s.image;
  f.fov = s.fov_deg;
  f.near = s.near;
  f.far = s.far;
  f.fn = s.far_over_near;
  f.camera_pos = s.camera_position;
  f.camera_target = s.camera_target;
  f.camera_dir = s.camera_direction;
  f.up = s.camera_up;
  f.gamma = s.gamma_deg;
  f.azimuth = s.azimuth_deg;
  f.light_dir = s.light_direction;
  f.point_light = s.point_light;
  return f;
}

SceneOptions to_scene_options(const SceneFlags& f) {
  SceneOptions o;
  o.scene = f.scene.empty() ? std::string("town") : f.scene;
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
