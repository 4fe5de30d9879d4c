#include "logpsm/sweep/request.h"

#include "logpsm/core/error.h"

#include <sstream>

namespace logpsm::sweep {

namespace fs = std::filesystem;

VariedKey parse_varied_key(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError("--vary \"" + text + "\": expected key=v1,v2,... (e.g. exp.entries=64,256)");
  VariedKey key{text.substr(0, eq), {}};
  std::stringstream values(text.substr(eq + 1));
  std::string value;
  while (std::getline(values, value, ','))
    if (!value.empty()) key.values.push_back(value);
  return key;
}

namespace {

// view.image "WxH", each in 1..16384 pixels; nullopt when empty (each view's own size).
std::optional<std::pair<int, int>> image_size(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const size_t x = text.find('x');
  int w = 0, h = 0;
  size_t used_w = 0, used_h = 0;
  try {
    if (x != std::string::npos) {
      w = std::stoi(text.substr(0, x), &used_w);
      h = std::stoi(text.substr(x + 1), &used_h);
    }
  } catch (const std::exception&) {
    used_w = 0;
  }
  if (x == std::string::npos || used_w != x || used_h != text.size() - x - 1 || w < 1 ||
      w > 16384 || h < 1 || h > 16384)
    throw InputError("view.image = '" + text +
                     "': expected WxH, width and height in 1..16384 "
                     "pixels");
  return std::pair{w, h};
}

SweepConfig sweep_settings(const SweepRequest& r) {
  const config::ExperimentConfig& c = r.config;
  SweepConfig sc;
  sc.algorithms = c.algorithms;
  sc.texels = r.texels.empty() ? std::vector<uint64_t>{c.shadow.texels} : r.texels;
  sc.lights = c.lights.count;
  sc.seed = c.lights.seed;
  sc.light_sphere = c.lights.sphere;
  sc.gammas_deg = c.lights.gammas_deg;
  sc.azimuth_deg = c.scene.azimuth_deg.value_or(0.0);
  sc.settings = c.shadow;
  sc.memory = {c.compression, c.memory};
  sc.vary = r.vary;
  sc.jobs = r.jobs;
  sc.dram = r.dram;
  sc.images = r.images;
  sc.hw_error = r.hw_error;
  sc.shard = r.shard;
  sc.out = r.out;
  return sc;
}

}  // namespace

PreparedSweep prepare_sweep(const SweepRequest& request, const SceneMemoryCheck& check) {
  config::validate_config(request.config);
  PreparedSweep p;
  p.config = sweep_settings(request);
  validate_sweep_settings(p.config);
  const std::vector<std::string> scenes =
      request.scenes.empty() ? std::vector<std::string>{request.config.scene.name} : request.scenes;
  std::vector<std::string> views = request.views;
  if (views.empty() && !request.config.scene.view_file.empty())
    views = {request.config.scene.view_file};
  for (const std::string& view : views) parse_view_light_json(view);
  const std::optional<std::pair<int, int>> image = image_size(request.config.scene.image);
  if (views.empty()) views = {""};
  // Each (scene, view) pair is resolved like `logpsm render` would (scene file camera, view
  // file, view.image); the scene itself is loaded once per name.
  for (const std::string& name : scenes) {
    std::unique_ptr<Scene> shared;
    for (const std::string& view : views) {
      SceneOptions options;
      options.scene = name;
      options.seed = request.config.scene.seed;
      if (!view.empty()) options.view_file = view;
      options.flags.origin = "configuration";
      if (image) {
        options.flags.width = image->first;
        options.flags.height = image->second;
      }
      ResolvedScene rs = resolve_scene(options, check);
      if (!shared) {
        p.scene_labels.push_back(rs.label);
        p.scene_warnings.push_back(summarize_warnings(rs.scene.warnings));
        shared = std::make_unique<Scene>(std::move(rs.scene));
      }
      SweepCase c;
      c.scene_label = rs.label;
      c.view_label = view.empty() ? "default" : fs::path(view).stem().string();
      c.scene = shared.get();
      c.view = rs.view;
      p.config.cases.push_back(c);
    }
    p.scenes.push_back(std::move(shared));
  }
  return p;
}

}  // namespace logpsm::sweep
