#pragma once
// Flag parsing shared by the subcommands. Each subcommand registers its flags in its own
// *_cli.cpp (CLI11 costs ~9 s per translation unit, so headers only forward-declare it) and
// returns a handle; main.cpp runs the one that was parsed.
#include "commands.h"
#include "logpsm/config/experiment.h"

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}

namespace logpsm::app {

// A registered subcommand: run() is called when its App was parsed.
struct CommandHandle {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// Scene, view and light flags (render, hw, and later subcommands share them).
struct SceneFlags {
  std::string scene;  // empty: not given (scene.name's value, "town" by default)
  uint64_t seed = 1;
  std::string seed_text;  // --seed as given (parsed by to_scene_options); empty: `seed`
  std::string view_file, light_dir, point_light, camera_pos, camera_target, camera_dir, up, image;
  std::optional<double> gamma, azimuth, fn, fov, near, far;
};
void add_scene_flags(CLI::App* cmd, SceneFlags& flags);
// Parses and checks every value (validate(ViewLightSpec) with the flags' names), before any
// scene is loaded. InputError naming the flag.
SceneOptions to_scene_options(const SceneFlags& flags);

// The experiment configuration's flags, shared by every subcommand that runs the model:
// --config FILE.json (every key of `logpsm config --list`) and repeatable --set key=value.
struct ConfigFlags {
  std::string file;
  std::vector<std::string> sets;
};
void add_config_flags(CLI::App* cmd, ConfigFlags& flags);
// A convenience flag that is an alias of one key (`--exp-entries` sets exp.entries): applied
// when given, its errors named by the flag.
struct KeyAlias {
  std::string flag, key;
  std::optional<std::string> value;
};
// The resolved configuration: the defaults, then --config, then the aliases given, then --set
// in order; validated. InputError naming the file, flag or key.
config::ExperimentConfig resolve_experiment(const ConfigFlags& flags,
                                            const std::vector<KeyAlias>& aliases,
                                            config::ExperimentConfig base = {});
// The scene flags as aliases of the scene.*, view.*, camera.* and light.* keys.
std::vector<KeyAlias> scene_aliases(const SceneFlags& flags);
// The scene flags that select what a configuration's scene keys say (for to_scene_options).
SceneFlags scene_flags_of(const config::SceneSpec& spec);
// A real flag value as an alias's text (shortest round-trip form).
std::optional<std::string> alias_text(const std::optional<double>& value);

// "512x384" -> (512, 384); "1024" -> (1024, 1024) when square_ok. InputError otherwise.
// `range` (e.g. "width and height in 1..16384 pixels") is added to the messages.
std::pair<long long, long long> parse_size(const std::string& text, const std::string& what,
                                           bool square_ok, const std::string& range = "");
// A texel budget given as N or WxH.
uint64_t parse_texel_budget(const std::string& text);
std::vector<std::string> split_commas(const std::string& s);
hw::ExpMode parse_exp_mode(const std::string& s);

CommandHandle add_render_command(CLI::App& cli);   // render_cli.cpp
CommandHandle add_analyze_command(CLI::App& cli);  // analyze_cli.cpp
CommandHandle add_hw_command(CLI::App& cli);       // hw_cli.cpp
CommandHandle add_sweep_command(CLI::App& cli);    // sweep_cli.cpp
CommandHandle add_report_command(CLI::App& cli);   // sweep_cli.cpp
CommandHandle add_bench_command(CLI::App& cli);    // bench_cli.cpp
CommandHandle add_config_command(CLI::App& cli);   // config_cli.cpp
CommandHandle add_explore_command(CLI::App& cli);  // explore_cli.cpp

// For subcommands not built yet: prints that it is planned and returns exit status 2.
int not_implemented(const char* what, int issue);

}  // namespace logpsm::app
