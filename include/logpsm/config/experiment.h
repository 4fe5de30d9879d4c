#pragma once
// The experiment configuration (docs/configuration.md): scene, view, light or light
// distribution, algorithms, texel budget, shadow settings and every hardware key, addressed by
// dotted keys through one registry. One parser (set_config, load_config), one validator
// (validate_config) and one printed resolved form (config_json) serve every subcommand.
#include "logpsm/render/frame.h"

// The hardware model's headers may carry 128-bit integers (a GCC extension) from the
// rasterizer's setup; they are not ISO C++, so -Wpedantic is silenced for this include only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "logpsm/hw/hw_config.h"
#pragma GCC diagnostic pop

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::config {

// Scene, camera and light as text, resolved by the apps exactly as their flags are (a view file,
// then these values over it). Empty or unset: the scene's or view file's own value.
struct SceneSpec {
  std::string name = "town";  // town | plane-poles | street | a .gltf/.glb file
  uint64_t seed = 1;          // of the procedural scenes
  std::string view_file;
  std::string image;  // "WxH"
  std::optional<double> fov_deg, near, far, far_over_near;
  std::string camera_position, camera_target, camera_direction, camera_up;  // "X,Y,Z"
  std::optional<double> gamma_deg, azimuth_deg;
  std::string light_direction, point_light;  // "X,Y,Z"
};

// A sweep's light distribution: `count` directions stratified over the hemisphere above the
// scene (or the whole sphere), or one light per gamma at the light's azimuth.
struct LightSampling {
  int count = 0;  // 0: use gammas_deg
  uint64_t seed = 1;
  bool sphere = false;
  std::vector<double> gammas_deg;
};

struct ExperimentConfig {
  SceneSpec scene;
  LightSampling lights;
  std::vector<std::string> algorithms{"standard", "p", "logp"};
  ShadowSettings shadow;  // shadow.* and, in shadow.raster, the rasterizer's hardware keys
  hw::CompressionConfig compression;
  hw::MemoryConfig memory;
  hw::TimingConfig timing;  // the timing model's keys: cycles only, never a map

  hw::HwConfig hw() const { return {shadow.raster, compression, memory, timing}; }
  void set_hw(const hw::HwConfig& c) {
    shadow.raster = c.raster;
    compression = c.compression;
    memory = c.memory;
    timing = c.timing;
  }
};

// What a key configures. `run` and `hardware` keys describe one run (a CSV row carries them as
// columns named by the key); `scene`, `light` and `lights` keys are a sweep's own axes.
enum class KeyScope { scene, light, lights, run, hardware };

struct ConfigKey {
  std::string key;
  std::string type;  // integer | real | boolean | choice | text | list | size | vector
  std::string unit;
  std::string default_value;
  std::string range;
  std::string description;
  KeyScope scope = KeyScope::run;
  // false for keys that never change a result (threads, counters): not part of a run's identity.
  bool affects_results = true;
  // true for keys that only matter to logarithmic maps (the exp unit, log-row precision).
  bool log_maps_only = false;
};

// Every key, in a stable order (docs/configuration.md's table is checked against it).
const std::vector<ConfigKey>& config_keys();
// nullptr for an unknown key.
const ConfigKey* find_config_key(const std::string& key);
// The keys that describe one run (run and hardware scope, affects_results): a CSV row's
// configuration columns, in registry order.
std::vector<std::string> run_config_keys();

// Sets one key from text. InputError naming the key, the value, its unit and range; an unknown
// key lists the nearest valid keys.
void set_config(ExperimentConfig& config, const std::string& key, const std::string& value);
// "key=value" (the CLI's --set).
void apply_config_override(ExperimentConfig& config, const std::string& assignment);
// The current value of a key as text (the inverse of set_config).
std::string get_config(const ExperimentConfig& config, const std::string& key);

// Every range and cross-field constraint. InputError naming the key.
void validate_config(const ExperimentConfig& config);

// A JSON object of nested objects ({"exp": {"entries": 64}}) or dotted keys; numbers, strings,
// booleans and, for list keys, arrays. Applied over `base` and validated. InputError naming
// the file.
ExperimentConfig parse_config_json(const std::string& text, const ExperimentConfig& base = {});
ExperimentConfig load_config(const std::filesystem::path& file, const ExperimentConfig& base = {});
// The resolved form: every key with its value as text, dotted keys, registry order.
std::string config_json(const ExperimentConfig& config);

// The text of `logpsm config --list`: key, type, default, unit, range, description.
std::string config_table();

}  // namespace logpsm::config
