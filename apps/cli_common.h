#pragma once
// Flag parsing shared by the subcommands. Each subcommand registers its flags in its own
// *_cli.cpp (CLI11 costs ~9 s per translation unit, so headers only forward-declare it) and
// returns a handle; main.cpp runs the one that was parsed.
#include "commands.h"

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
  std::string scene = "town";
  uint64_t seed = 1;
  std::string seed_text;  // --seed as given (parsed by to_scene_options); empty: `seed`
  std::string view_file, light_dir, point_light, camera_pos, camera_target, camera_dir, up, image;
  std::optional<double> gamma, azimuth, fn, fov, near, far;
};
void add_scene_flags(CLI::App* cmd, SceneFlags& flags);
// Parses and checks every value (validate(ViewLightSpec) with the flags' names), before any
// scene is loaded. InputError naming the flag.
SceneOptions to_scene_options(const SceneFlags& flags);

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

// For subcommands not built yet: prints that it is planned and returns exit status 2.
int not_implemented(const char* what, int issue);

}  // namespace logpsm::app
