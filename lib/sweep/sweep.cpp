#include "logpsm/sweep/sweep.h"

#include "logpsm/analysis/report.h"
#include "logpsm/analysis/storage.h"
#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
// The memory model's headers may carry 128-bit integers (a GCC extension) from the rasterizer's
// setup; they are not ISO C++, so -Wpedantic is silenced for these includes only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/memory_model.h"
#pragma GCC diagnostic pop
#include "logpsm/io/atomic_file.h"
#include "logpsm/render/report.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/plots.h"
#include "logpsm/sweep/sampling.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace logpsm::sweep {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string num(uint64_t v) {
  return std::to_string(v);
}

std::string row_key(const std::string& scene, const std::string& view, const std::string& light,
                    const std::string& algo, const std::string& texels) {
  return scene + '|' + view + '|' + light + '|' + algo + '|' + texels;
}

// A run's identity: its scene, view, light, algorithm and budget, and the value of every run key
// of its configuration (a rerun with another value of any key is another run).
std::string run_identity(const std::string& key, const std::vector<std::string>& config_values) {
  std::string id = key;
  for (const std::string& v : config_values) id += '|' + v;
  return id;
}

// One point of the varied keys' cross product: the run configuration and its key values.
struct Variant {
  config::ExperimentConfig config;
  std::vector<std::string> values;  // of run_config_keys(), in order
};

config::ExperimentConfig base_configuration(const SweepConfig& c) {
  config::ExperimentConfig e;
  e.shadow = c.settings;
  e.compression = c.memory.compression;
  e.memory = c.memory.memory;
  return e;
}

// The cross product of the varied keys over the base configuration, the first key slowest.
// Every point is validated here, before any work.
std::vector<Variant> variants(const SweepConfig& c) {
  std::vector<Variant> out;
  size_t count = 1;
  for (const VariedKey& v : c.vary) count *= v.values.size();
  const std::vector<std::string> keys = config::run_config_keys();
  for (size_t n = 0; n < count; ++n) {
    Variant v;
    v.config = base_configuration(c);
    size_t rest = n;
    for (size_t k = c.vary.size(); k-- > 0;) {
      const VariedKey& vk = c.vary[k];
      config::set_config(v.config, vk.key, vk.values[rest % vk.values.size()]);
      rest /= vk.values.size();
    }
    config::validate_config(v.config);
    for (const std::string& key : keys) v.values.push_back(config::get_config(v.config, key));
    out.push_back(std::move(v));
  }
  return out;
}

bool logarithmic_algorithm(const std::string& name) {
  return name.find("logp") != std::string::npos;
}

// Cost of the exp unit's table: N + 1 entries of F bits (exp_unit.h); none for a linear algorithm;
// empty for the exact unit (a model, not a table).
std::string exp_table_bits(const std::string& algorithm, const hw::RasterConfig& r) {
  if (!logarithmic_algorithm(algorithm)) return "0";
  if (r.exp.mode == hw::ExpMode::exact) return "";
  return std::to_string(uint64_t(r.exp.entries + 1) * uint64_t(r.exp.output_bits));
}

uint64_t counter(const hw::CounterGroup& g, const char* path) {
  const hw::Counter* c = g.find(path);
  return c ? c->value : 0;
}

// Held while a sweep writes its folder. Two sweeps into one folder would each run the keys
// neither has finished yet and append them twice. flock is released by the kernel however the
// process ends (a kill included), so it never needs cleaning up; the file itself stays.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const fs::path file = dir / ".sweep.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError("--out: cannot create " + file.filename().string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError("another logpsm sweep is writing to " + dir.string() +
                       ": wait for it to finish, or use another --out");
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

struct LightRun {
  size_t algorithm = 0, texels = 0, variant = 0;  // indices into the config's lists
  // false: the row is already in runs.csv and the run is rendered again only for the images.
  bool write_row = true;
};

struct LightJob {
  size_t case_index = 0;
  int light = 0;
  Vec3 to_light{0, 1, 0};
  std::vector<LightRun> runs;
};

// The folder of a case's images (light 0 at the largest budget).
fs::path images_dir(const SweepConfig& c, const SweepCase& sc) {
  return c.out / "images" / (sc.scene_label + "-" + sc.view_label);
}

// Algorithms a case's images/report.json holds at `texels` (empty when it is missing, does not
// parse, or is for another budget). It is written after every algorithm's images, so an
// algorithm listed there has all its image files.
std::set<std::string> algorithms_with_images(const fs::path& dir, uint64_t texels) {
  std::set<std::string> names;
  std::ifstream f(dir / "report.json");
  if (!f) return names;
  try {
    const Json j = Json::parse(f);
    // "texel_budget"; written as "texels_total" by earlier versions.
    const Json& in = j.at("inputs");
    const Json& budget =
        in.contains("texel_budget") ? in.at("texel_budget") : in.at("texels_total");
    if (budget.get<uint64_t>() != texels) return names;
    for (const Json& a : j.at("algorithms")) names.insert(a.at("algorithm").get<std::string>());
  } catch (const std::exception&) {
    names.clear();  // a foreign or damaged file: the images are made again
  }
  return names;
}

Json light_definition(const SweepConfig& c) {
  Json j;
  j["lights"] = c.lights;
  j["seed"] = c.seed;
  j["gammas_deg"] = c.gammas_deg;
  j["azimuth_deg"] = c.azimuth_deg;
  j["light_sphere"] = c.light_sphere;
  // Every run key is part of each row's identity (run_identity): rows of other settings are
  // other runs, so they need not match here.
  Json views = Json::object();
  for (const SweepCase& sc : c.cases)
    views[sc.scene_label + "|" + sc.view_label] = {sc.view.width, sc.view.height, sc.view.near,
                                                   sc.view.far};
  j["views"] = views;
  return j;
}

// The run list of this invocation: what merge_shards compares between shards (a resume may
// change it; the light definition it may not). The cases with what identifies their scene and
// view beyond the labels, the axes, the varied keys, the base value of every run key and the
// optional outputs.
Json run_list(const SweepConfig& c) {
  Json r;
  Json cases = Json::array();
  for (const SweepCase& sc : c.cases) {
    const View& v = sc.view;
    cases.push_back({{"scene", sc.scene_label},
                     {"view", sc.view_label},
                     {"triangles", sc.scene->triangle_count()},
                     {"eye", {v.eye.x, v.eye.y, v.eye.z}},
                     {"forward", {v.forward.x, v.forward.y, v.forward.z}},
                     {"up", {v.up.x, v.up.y, v.up.z}},
                     {"fov_y", v.fov_y}});
  }
  r["cases"] = cases;
  r["algorithms"] = c.algorithms;
  r["texels"] = c.texels;
  Json vary = Json::array();
  for (const VariedKey& v : c.vary) vary.push_back({{"key", v.key}, {"values", v.values}});
  r["vary"] = vary;
  const config::ExperimentConfig base = base_configuration(c);
  Json keys = Json::object();
  for (const std::string& key : config::run_config_keys())
    keys[key] = config::get_config(base, key);
  r["configuration"] = keys;
  r["outputs"] = {{"dram", c.dram}, {"hw_error", c.hw_error}, {"images", c.images}};
  return r;
}

// sweep.json's keys that are not the light definition (check_manifest compares the rest).
bool manifest_bookkeeping(const std::string& key) {
  return key == "format" || key == "views" || key == "runs" || key == "shard";
}

// A rerun must describe the same lights, or its rows would be mixed with rows of a different
// experiment under the same keys. New scenes, views, algorithms, budgets and values of any run
// key may be added (their views are merged in). A shard's folder resumes only as that shard.
void check_manifest(const SweepConfig& c) {
  const fs::path file = c.out / "sweep.json";
  Json now;
  now["format"] = format_json<Json>(kSweepSchema);
  const Json lights = light_definition(c);
  for (const auto& [key, value] : lights.items()) now[key] = value;
  now["runs"] = run_list(c);
  if (c.shard)
    now["shard"] = {
        {"index", c.shard->index}, {"count", c.shard->count}, {"unit", "scene x view x light"}};
  if (fs::exists(file)) {
    std::ifstream f(file);
    Json old;
    try {
      old = Json::parse(f);
    } catch (const std::exception& e) {
      throw InputError("sweep.json in --out: not valid JSON (" + std::string(e.what()) + ")");
    }
    check_json_schema("sweep.json in --out", old, kSweepSchema);
    const auto shard_of = [](const Json& j) {
      return j.contains("shard") ? "shard " + std::to_string(j["shard"].value("index", 0)) + "/" +
                                       std::to_string(j["shard"].value("count", 0))
                                 : std::string("the whole sweep");
    };
    if (shard_of(old) != shard_of(now))
      throw InputError("--out holds " + shard_of(old) + ", this run is " + shard_of(now) +
                       ": resume it with the same --shard or use a new --out");
    for (auto it = now.begin(); it != now.end(); ++it) {
      if (manifest_bookkeeping(it.key())) continue;
      if (!old.contains(it.key()) || old[it.key()] != it.value())
        throw InputError("--out holds a sweep with " + it.key() + " = " +
                         (old.contains(it.key()) ? old[it.key()].dump() : "(none)") +
                         ", this run has " + it.value().dump() +
                         ": resume with the same lights or use a new --out");
    }
    for (auto it = now["views"].begin(); it != now["views"].end(); ++it) {
      if (old["views"].contains(it.key()) && old["views"][it.key()] != it.value())
        throw InputError("--out holds " + it.key() + " with image/near/far " +
                         old["views"][it.key()].dump() + ", this run has " + it.value().dump() +
                         ": use a new --out");
      old["views"][it.key()] = it.value();
    }
    now["views"] = old["views"];
  }
  write_text_atomically(file, now.dump(2) + "\n");
}

}  // namespace

void validate_sweep_settings(const SweepConfig& c) {
  if (c.out.empty()) throw InputError("sweep: --out DIR is required");
  if (c.algorithms.empty()) throw InputError("sweep: --algo names no algorithm");
  for (const std::string& a : c.algorithms)
    if (!is_algorithm_name(a)) {
      std::string names;
      for (const auto& k : implemented_algorithms()) names += (names.empty() ? "" : ", ") + k;
      throw InputError("--algo: unknown algorithm '" + a + "' (implemented: " + names + ")");
    }
  if (c.texels.empty()) throw InputError("sweep: --texels names no budget");
  for (uint64_t t : c.texels)
    if (t < 64 || t > (uint64_t{1} << 28))
      throw InputError("--texels: a budget of " + std::to_string(t) +
                       " texels is outside 64..2^28 texels");
  const bool random = c.lights > 0, gammas = !c.gammas_deg.empty();
  if (c.lights < 0 || c.lights > 100000)
    throw InputError("--lights = " + std::to_string(c.lights) +
                     ": must be in [1, 100000] light directions");
  if (random == gammas)
    throw InputError(
        "sweep: give exactly one of --lights K (K in 1..100000 stratified directions) and --gamma "
        "list (degrees in [0, 180])");
  for (double g : c.gammas_deg)
    if (!(g >= 0 && g <= 180)) {
      char text[32];
      std::snprintf(text, sizeof text, "%.9g", g);
      throw InputError(std::string("--gamma = ") + text + ": must be in [0, 180] degrees");
    }
  if (!std::isfinite(c.azimuth_deg))
    throw InputError("--azimuth: must be a finite angle in degrees");
  if (c.jobs < 1 || c.jobs > 256)
    throw InputError("--jobs = " + std::to_string(c.jobs) + ": must be in [1, 256] lights at once");
  if (!(c.settings.alpha > 0 && c.settings.alpha < 1))
    throw InputError("--alpha: must be in (0, 1) (Eq. 81 resolution bias)");
  // A name or budget given twice would make two rows with the same key.
  for (size_t i = 0; i < c.algorithms.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.algorithms[i] == c.algorithms[j])
        throw InputError("--algo names " + c.algorithms[i] + " twice");
  for (size_t i = 0; i < c.texels.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.texels[i] == c.texels[j])
        throw InputError("--texels: the budget " + std::to_string(c.texels[i]) + " is given twice");
  for (size_t i = 0; i < c.vary.size(); ++i) {
    const VariedKey& v = c.vary[i];
    const config::ConfigKey* k = config::find_config_key(v.key);
    if (!k) {
      config::ExperimentConfig probe;
      config::get_config(probe, v.key);  // the registry's message for an unknown key
    }
    if (v.key == "run.algorithms" || v.key == "shadow.texels")
      throw InputError("--vary " + v.key + ": a sweep's own axis; use --" +
                       (v.key == "run.algorithms" ? "algo" : "texels") + " with a list");
    if (k->scope == config::KeyScope::scene || k->scope == config::KeyScope::light ||
        k->scope == config::KeyScope::lights)
      throw InputError("--vary " + v.key +
                       ": scenes, views and lights are a sweep's own axes (--scene, --view, "
                       "--lights, --gamma)");
    if (!k->affects_results)
      throw InputError("--vary " + v.key + ": never changes a result (nothing to sweep)");
    if (v.values.empty()) throw InputError("--vary " + v.key + ": names no value");
    for (size_t j = 0; j < i; ++j)
      if (c.vary[j].key == v.key) throw InputError("--vary " + v.key + ": the key is varied twice");
    for (size_t a = 0; a < v.values.size(); ++a)
      for (size_t b = 0; b < a; ++b)
        if (v.values[a] == v.values[b])
          throw InputError("--vary " + v.key + ": the value " + v.values[a] + " is given twice");
  }
  variants(c);  // every point of the cross product is a valid configuration
}

namespace {

void validate_config(const SweepConfig& c) {
  validate_sweep_settings(c);
  if (c.cases.empty()) throw InputError("sweep: --scene names no scene");
  std::set<std::string> names;
  for (const SweepCase& sc : c.cases) {
    if (!names.insert(sc.scene_label + "|" + sc.view_label).second)
      throw InputError("sweep: scene " + sc.scene_label + " with view " + sc.view_label +
                       " is given twice");
    if (sc.scene == nullptr) throw std::logic_error("SweepCase without a scene");
  }
  if (c.shard) {
    const ShardSpec& s = *c.shard;
    if (s.count < 1 || s.index < 1 || s.index > s.count)
      throw InputError("--shard " + shard_text(s) + ": K must be in 1..N");
    const size_t lights = c.lights > 0 ? size_t(c.lights) : c.gammas_deg.size();
    const size_t groups = c.cases.size() * lights;
    if (size_t(s.count) > groups)
      throw InputError("--shard " + shard_text(s) + ": this sweep has " + std::to_string(groups) +
                       " scene x view x light groups (the unit of a shard), so at most " +
                       std::to_string(groups) + " shards");
  }
}

// Over the pixels whose metrics are defined (PixelClass): no sentinel enters a histogram.
std::vector<std::string> histogram_line(const std::vector<std::string>& key, const char* metric,
                                        const std::vector<float>& values,
                                        const std::vector<PixelClass>& classes) {
  std::vector<uint64_t> counts(kHistogramBins, 0);
  for (size_t i = 0; i < values.size(); ++i)
    if (classes[i] == PixelClass::defined) ++counts[size_t(histogram_bin(values[i]))];
  std::string text;
  for (size_t b = 0; b < counts.size(); ++b) {
    if (b) text += ' ';
    text += std::to_string(counts[b]);
  }
  std::vector<std::string> row = key;
  row.push_back(metric);
  row.push_back(text);
  return row;
}

}  // namespace

std::vector<std::string> run_columns() {
  std::vector<std::string> columns = {"scene",
                                      "view",
                                      "light",
                                      "algorithm",
                                      "texels",
                                      "status",
                                      "light_x",
                                      "light_y",
                                      "light_z",
                                      "gamma_deg",
                                      "azimuth_deg",
                                      "elevation_deg",
                                      "image_w",
                                      "image_h",
                                      "visible_pixels",
                                      "partitions",
                                      "texels_allocated",
                                      "texels_selected",
                                      "atlas_w",
                                      "atlas_h",
                                      "atlas_bytes",
                                      "storage_factor",
                                      "eye_s",
                                      "truth_s",
                                      "plan_s",
                                      "transform_s",
                                      "raster_s",
                                      "lookup_s",
                                      "metrics_s",
                                      "raster_lookup_s",
                                      "triangles_sent",
                                      "triangles_culled",
                                      "triangles_set_up",
                                      "tile_entries",
                                      "texels_tested",
                                      "texels_covered",
                                      "depth_dram_bytes",
                                      "lookup_dram_bytes",
                                      "dram_bytes",
                                      "tile_cache_accesses",
                                      "tile_cache_misses",
                                      "depth_tests",
                                      "depth_passes",
                                      "overdraw",
                                      "hiz_culled_tests",
                                      "hiz_saved_bytes",
                                      "mismatch_fraction",
                                      "mismatch_pixels",
                                      "false_lit",
                                      "false_shadow",
                                      "near_edge",
                                      "away_from_edge",
                                      "beyond_one_texel",
                                      "weighted_mismatch",
                                      "terminator_pixels",
                                      "terminator_mismatches",
                                      "hw_error_fraction",
                                      "hw_error_pixels",
                                      "hw_error_near_edge",
                                      "hw_error_away_from_edge",
                                      "hw_error_beyond_one_texel",
                                      "exp_table_bits",
                                      "row_table_bits",
                                      "cycles",
                                      "bottleneck",
                                      "maps_per_second",
                                      "m_a_max",
                                      "m_a_mean",
                                      "m_a_p95",
                                      "m_d_max",
                                      "m_d_mean",
                                      "m_d_p95",
                                      "m_d_persp_max",
                                      "m_d_persp_mean",
                                      "m_d_persp_p95",
                                      "projection_max",
                                      "projection_mean",
                                      "projection_p95",
                                      "degenerate_pixels",
                                      "outside_map_pixels",
                                      "excluded_edge_on",
                                      "excluded_facing_away",
                                      "excluded_undefined",
                                      "message"};
  for (const std::string& key : config::run_config_keys()) columns.push_back(key);
  return columns;
}

std::vector<std::string> histogram_columns() {
  return {"scene", "view", "light", "algorithm", "texels", "metric", "counts"};
}

double histogram_bin_upper(int bin) {
  if (bin >= kHistogramBins - 1) return INFINITY;
  return std::pow(10.0, -3.0 + 0.05 * double(bin));
}

int histogram_bin(double v) {
  if (!(v >= 1e-3)) return 0;  // also NaN
  const int b = 1 + int(std::floor((std::log10(v) + 3.0) / 0.05));
  return std::clamp(b, 1, kHistogramBins - 1);
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

struct LightRunKeys {
  std::vector<std::string> key;  // scene, view, light, algorithm, texels
  std::string identity;
};

// The reference lookup of the last run, reused by the next if it has the same reference: runs
// of a light differ by algorithm, budget and run keys, and every run key but the precision keys
// the reference replaces changes the plan or the lookup. A light's variants are consecutive.
struct ReferenceCache {
  std::string identity;
  ShadowMaps maps;
  std::vector<uint8_t> lit;
};

std::string reference_identity(const std::string& algorithm, uint64_t texels,
                               const config::ExperimentConfig& run) {
  config::ExperimentConfig r = run;
  r.shadow.raster = reference_raster_config(run.shadow.raster);
  std::string id = algorithm + "|" + std::to_string(texels);
  for (const std::string& key : config::run_config_keys()) id += "|" + config::get_config(r, key);
  return id;
}

}  // namespace

// The runs a sweep's runs.csv already holds: run identity (row key and run keys) -> status.
std::map<std::string, std::string> finished_runs(const CsvTable& done_rows,
                                                 const std::vector<std::string>& config_keys) {
  std::map<std::string, std::string> finished;
  std::vector<size_t> config_columns;
  for (const std::string& key : config_keys)
    config_columns.push_back(done_rows.require(key, "runs.csv"));
  for (const auto& r : done_rows.rows) {
    std::vector<std::string> values;
    for (size_t col : config_columns) values.push_back(r[col]);
    finished[run_identity(row_key(r[0], r[1], r[2], r[3], r[4]), values)] = r[5];
  }
  return finished;
}

// Keys that only matter to logarithmic maps, varied next to linear algorithms: said once.
std::vector<std::string> log_only_key_notes(const SweepConfig& c) {
  std::vector<std::string> notes;
  for (const VariedKey& v : c.vary) {
    if (v.values.size() < 2 || !config::find_config_key(v.key)->log_maps_only) continue;
    std::string linear;
    for (const std::string& a : c.algorithms)
      if (!logarithmic_algorithm(a)) linear += (linear.empty() ? "" : ", ") + a;
    if (!linear.empty())
      notes.push_back(v.key + " cannot affect " + linear +
                      " (linear maps): their rows differ only in the key's column");
  }
  return notes;
}

// The lights to render, each with the runs it still lacks (in this shard): every row of the
// sweep is counted in `summary` (rows, skipped, failed_in_all), the finished ones are skipped
// unless light 0's images must be made again.
std::vector<LightJob> plan_light_jobs(const SweepConfig& c, const std::vector<Variant>& points,
                                      const std::map<std::string, std::string>& finished,
                                      size_t max_texels_index, SweepSummary& summary) {
  const uint64_t max_texels = c.texels[max_texels_index];
  const std::vector<Vec3> sampled_lights = stratified_lights(c.seed, c.lights, c.light_sphere);
  std::vector<LightJob> jobs;
  for (size_t ci = 0; ci < c.cases.size(); ++ci) {
    const SweepCase& sc = c.cases[ci];
    const int count = c.lights > 0 ? c.lights : int(c.gammas_deg.size());
    const auto identity = [&](int l, size_t a, size_t t, size_t v) {
      return run_identity(row_key(sc.scene_label, sc.view_label, std::to_string(l), c.algorithms[a],
                                  std::to_string(c.texels[t])),
                          points[v].values);
    };
    // The images of light 0 hold every algorithm at the largest budget (and the first value of
    // every varied key) in one report.json. A sweep killed during light 0 has some of those rows
    // but not their images, and one that adds algorithms lacks theirs: then light 0's
    // largest-budget runs are all rendered again (the finished ones only for the images), or
    // report.json would miss algorithms.
    bool redo_images = false;
    if (c.images && count > 0) {
      const std::set<std::string> have = algorithms_with_images(images_dir(c, sc), max_texels);
      for (size_t a = 0; a < c.algorithms.size(); ++a) {
        const auto it = finished.find(identity(0, a, max_texels_index, 0));
        // A failed run has no images; an unfinished one is rendered anyway.
        if (it == finished.end() || (it->second == "ok" && !have.count(c.algorithms[a])))
          redo_images = true;
      }
    }
    for (int l = 0; l < count; ++l) {
      if (c.shard && !shard_holds_group(*c.shard, ci * size_t(count) + size_t(l))) continue;
      LightJob job;
      job.case_index = ci;
      job.light = l;
      job.to_light = c.lights > 0
                         ? sampled_lights[size_t(l)]
                         : light_from_gamma(sc.view, c.gammas_deg[size_t(l)], c.azimuth_deg);
      // The variants innermost: runs that differ only in hardware keys share one reference.
      for (size_t a = 0; a < c.algorithms.size(); ++a)
        for (size_t t = 0; t < c.texels.size(); ++t)
          for (size_t v = 0; v < points.size(); ++v) {
            ++summary.rows;
            const auto it = finished.find(identity(l, a, t, v));
            if (it == finished.end()) {
              job.runs.push_back({a, t, v, true});
              continue;
            }
            ++summary.skipped;
            if (it->second != "ok") ++summary.failed_in_all;
            if (l == 0 && v == 0 && redo_images && t == max_texels_index && it->second == "ok")
              job.runs.push_back({a, t, v, false});
          }
      if (!job.runs.empty()) jobs.push_back(std::move(job));
    }
  }

  return jobs;
}

SweepSummary run_sweep(const SweepConfig& c,
                       const std::function<void(const SweepProgress&)>& progress) {
  validate_config(c);
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(c.out);
  const FolderLock folder_lock(c.out);
  // Files of a format this logpsm does not read are refused before sweep.json is rewritten.
  check_csv_format(c.out / "runs.csv", kRunsSchema);
  check_csv_format(c.out / "histograms.csv", kHistogramsSchema);
  check_manifest(c);
  const std::vector<Variant> points = variants(c);
  const std::vector<std::string> config_keys = config::run_config_keys();
  const std::vector<std::string> columns = run_columns();

  CsvAppender runs, hists;
  const CsvTable done_rows = runs.open(c.out / "runs.csv", kRunsSchema, columns);
  hists.open(c.out / "histograms.csv", kHistogramsSchema, histogram_columns());
  const std::map<std::string, std::string> finished = finished_runs(done_rows, config_keys);
  const uint64_t max_texels = *std::max_element(c.texels.begin(), c.texels.end());
  const size_t max_texels_index = size_t(
      std::distance(c.texels.begin(), std::find(c.texels.begin(), c.texels.end(), max_texels)));

  SweepSummary summary;
  summary.notes = log_only_key_notes(c);

  const std::vector<LightJob> jobs =
      plan_light_jobs(c, points, finished, max_texels_index, summary);

  // One ray caster per distinct scene: its BVH is the expensive part, and it is thread-safe.
  std::map<const Scene*, std::unique_ptr<RayCaster>> casters;
  for (const LightJob& job : jobs) {
    const Scene* s = c.cases[job.case_index].scene;
    if (!casters.count(s)) casters[s] = std::make_unique<RayCaster>(*s, c.settings.raster.threads);
  }

  std::mutex progress_mutex;
  SweepProgress prog;
  prog.skipped = summary.skipped;
  prog.total = summary.rows - summary.skipped;
  size_t failed = 0;
  StageSeconds stages;
  const auto report_done = [&](bool ok) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++prog.done;
    if (!ok) ++failed;
    prog.elapsed_s = seconds_since(start);
    if (progress) progress(prog);
  };
  if (progress) progress(prog);

  const auto run_job = [&](const LightJob& job) {
    const SweepCase& sc = c.cases[job.case_index];
    StageSeconds spent;
    Light light;
    light.kind = LightKind::directional;
    light.direction = -glm::normalize(job.to_light);
    const EyeFrame eye = trace_eye_frame(*casters.at(sc.scene), sc.view, light);
    spent.eye += eye.seconds.eye;
    spent.truth += eye.seconds.truth;
    ReferenceCache references;
    std::vector<std::string> algos_for_images;
    std::vector<AlgorithmFrame> frames_for_images;
    for (const LightRun& lr : job.runs) {
      const std::string& algo = c.algorithms[lr.algorithm];
      const Variant& point = points[lr.variant];
      ShadowSettings settings = point.config.shadow;
      settings.texels = c.texels[lr.texels];
      const MemoryModelConfig memory{point.config.compression, point.config.memory};
      const std::vector<std::string> key = {sc.scene_label, sc.view_label,
                                            std::to_string(job.light), algo,
                                            std::to_string(settings.texels)};
      std::vector<std::string> row = key;
      const auto add = [&row](std::string s) { row.push_back(std::move(s)); };
      const Vec3 d = light.direction;
      const auto light_fields = [&] {
        add("ok");
        add(num(d.x));
        add(num(d.y));
        add(num(d.z));
        add(num(gamma_deg_of(sc.view, job.to_light)));
        add(num(azimuth_deg_of(sc.view, job.to_light)));
        add(num(std::asin(std::clamp(job.to_light.y, -1.0, 1.0)) * 180 / std::numbers::pi));
        add(num(uint64_t(sc.view.width)));
        add(num(uint64_t(sc.view.height)));
        add(num(eye.visible_pixels));
      };
      const auto config_fields = [&] {
        for (const std::string& v : point.values) add(v);
      };
      std::string message;
      std::optional<AlgorithmFrame> frame;
      std::optional<HwErrorStats> hw_error;
      if (eye.visible_pixels == 0) {
        message = "the view sees no geometry";
      } else {
        try {
          frame = render_algorithm(algo, *sc.scene, eye, settings, c.dram ? &memory : nullptr,
                                   c.hw_error && lr.write_row);
          const Timings& t = frame->seconds;
          spent.plan += t.plan;
          spent.transform += t.transform;
          spent.raster += t.raster;
          spent.lookup += t.lookup;
          spent.compare += t.metrics;
          spent.memory += t.memory;
          if (c.hw_error && lr.write_row) {
            const auto t0 = std::chrono::steady_clock::now();
            ShadowSettings ref = settings;
            ref.raster = reference_raster_config(settings.raster);
            if (is_reference_raster_config(settings.raster)) {
              // The run is its own reference: every answer agrees.
              hw_error = HwErrorStats{};
              for (uint8_t v : frame->lit) hw_error->pixels += v != kNoHit;
            } else {
              const std::string id = reference_identity(algo, settings.texels, point.config);
              if (references.identity != id) {
                references.maps = rasterize_maps(*sc.scene, frame->plan, ref.raster);
                references.lit =
                    shadow_lookup(eye, ref, *frame, references.maps, nullptr, &frame->geometry);
                references.identity = id;
              }
              hw_error = hardware_error(eye, ref, *frame, references.maps, references.lit);
            }
            spent.hw_error += seconds_since(t0);
          }
          // Only the lookups read the depth maps and the pixels' geometry: the images frames
          // would otherwise keep 4 bytes per texel and about 100 bytes per pixel per algorithm.
          frame->maps = {};
          frame->geometry = {};
        } catch (const InputError& e) {
          message = e.what();
        }
      }
      const auto t_output = std::chrono::steady_clock::now();
      light_fields();
      const bool images =
          c.images && job.light == 0 && settings.texels == max_texels && lr.variant == 0;
      if (!lr.write_row) {
        // Rendered again for the images only; its row and histograms are in the folder.
        if (frame) {
          algos_for_images.push_back(algo);
          frames_for_images.push_back(std::move(*frame));
        }
        continue;
      }
      if (!frame) {
        row[5] = "failed";
        while (row.size() + 1 + config_keys.size() < columns.size()) add("");
        add(csv_field(message));
        config_fields();
        runs.append(row);
        report_done(false);
        continue;
      }
      const AlgorithmFrame& f = *frame;
      uint64_t allocated = 0, sent = 0, culled = 0, row_bits = 0;
      for (size_t k = 0; k < f.plan.partitions.size(); ++k) {
        const Partition& p = f.plan.partitions[k];
        allocated += uint64_t(p.res_s) * uint64_t(p.res_t);
      }
      for (uint64_t v : f.triangles_sent) sent += v;
      for (uint64_t v : f.triangles_culled) culled += v;
      for (size_t k = 0; k < f.row_p_bits.size(); ++k)
        row_bits += uint64_t(f.plan.partitions[k].res_t) * uint64_t(f.row_p_bits[k]);
      add(num(uint64_t(f.plan.partitions.size())));
      add(num(allocated));
      add(num(f.texels_selected));
      add(num(uint64_t(f.plan.atlas_width)));
      add(num(uint64_t(f.plan.atlas_height)));
      add(num(f.plan.atlas_texels() * 4));  // 32-bit depth per texel
      add(num(f.plan.storage_factor));
      const Timings& t = f.seconds;
      for (double v : {eye.seconds.eye, eye.seconds.truth, t.plan, t.transform, t.raster, t.lookup,
                       t.metrics, t.transform + t.raster + t.lookup})
        add(num(v));
      add(num(sent));
      add(num(culled));
      add(num(counter(f.counters, "setup.triangles_set_up")));
      add(num(counter(f.counters, "binner.tile_entries")));
      add(num(counter(f.counters, "traversal.texels_tested")));
      add(num(counter(f.counters, "traversal.texels_covered")));
      if (f.memory_modelled) {
        add(num(f.depth_dram_bytes));
        add(num(f.lookup_dram_bytes));
        add(num(f.depth_dram_bytes + f.lookup_dram_bytes));
        const hw::DepthTrafficReport& traffic = f.depth_traffic;  // memory_model.h
        for (const uint64_t v :
             {traffic.tile_accesses, traffic.misses, traffic.depth_tests, traffic.depth_passes})
          add(num(v));
        add(num(traffic.overdraw()));
        add(num(traffic.hiz_culled_tests));
        add(std::to_string(traffic.hiz_saved_bytes));
      } else {
        for (int k = 0; k < 10; ++k) add("");
      }
      const MismatchStats& m = f.mismatch;
      add(num(m.fraction()));
      add(num(m.false_lit + m.false_shadow));
      add(num(m.false_lit));
      add(num(m.false_shadow));
      add(num(m.near_edge));
      add(num(m.away_from_edge));
      add(num(m.beyond_one_texel));
      add(num(f.weighted.fraction));
      add(num(f.weighted.terminator_pixels));
      add(num(f.weighted.terminator_mismatches));
      if (hw_error) {
        add(num(hw_error->fraction()));
        add(num(hw_error->differing));
        add(num(hw_error->near_edge));
        add(num(hw_error->away_from_edge));
        add(num(hw_error->beyond_one_texel));
      } else {
        for (int k = 0; k < 5; ++k) add("");
      }
      add(exp_table_bits(algo, settings.raster));
      add(num(row_bits));
      {  // the timing model (include/logpsm/hw/timing.h): the frame's maps one after the other
        const hw::TimingReport timing = algorithm_timing(f, point.config.timing);
        add(num(timing.total_cycles));
        add(hw::to_string(timing.bottleneck));
        add(num(timing.maps_per_second));
      }
      for (const ErrorStats* st :
           {&f.m_a_stats, &f.m_d_stats, &f.persp_d_stats, &f.projection_stats}) {
        add(num(st->max));
        add(num(st->mean));
        add(num(st->p95));
      }
      add(num(f.degenerate_pixels));
      add(num(f.outside_map_pixels));
      add(num(f.excluded.edge_on));
      add(num(f.excluded.facing_away));
      add(num(f.excluded.undefined));
      add(f.refinement_complete ? "" : "edge refinement incomplete (ray budget)");
      config_fields();
      // Histograms first: a row in runs.csv is what marks the run finished, so a histogram
      // without its row (a kill in between) is simply written again on resume.
      const std::vector<std::string> hist_key = {key[0], key[1], key[2], key[3], key[4]};
      hists.append(histogram_line(hist_key, "m_a", f.m_a, f.pixel_class));
      hists.append(histogram_line(hist_key, "m_d", f.m_d, f.pixel_class));
      runs.append(row);
      spent.output += seconds_since(t_output);
      if (images) {
        algos_for_images.push_back(algo);
        frames_for_images.push_back(std::move(*frame));
      }
      report_done(true);
    }
    const auto t_images = std::chrono::steady_clock::now();
    if (!frames_for_images.empty()) {
      const fs::path dir = images_dir(c, sc);
      for (size_t i = 0; i < frames_for_images.size(); ++i)
        write_algorithm_images(dir / algos_for_images[i], eye, frames_for_images[i],
                               c.settings.edge_radius);
      RunDescription run;
      run.scene = sc.scene_label;
      run.triangles = sc.scene->triangle_count();
      run.settings = points.front().config.shadow;
      run.settings.texels = max_texels;
      config::ExperimentConfig shown = points.front().config;
      shown.shadow.texels = max_texels;
      shown.algorithms = algos_for_images;
      run.configuration_json = config::config_json(shown);
      run.timing = shown.timing;
      for (const std::string& w : summarize_warnings(sc.scene->warnings))
        run.warnings.push_back("scene " + sc.scene_label + ": " + w);
      for (size_t i = 0; i < frames_for_images.size(); ++i)
        for (std::string& w : plan_warnings(algos_for_images[i], frames_for_images[i].plan))
          run.warnings.push_back(std::move(w));
      fs::create_directories(dir);
      write_text_atomically(dir / "report.json",
                            report_json(run, eye, algos_for_images, frames_for_images));
    }
    spent.output += seconds_since(t_images);
    const std::lock_guard<std::mutex> lock(progress_mutex);
    for (auto [sum, part] : {std::pair{&stages.eye, spent.eye},
                             {&stages.truth, spent.truth},
                             {&stages.plan, spent.plan},
                             {&stages.transform, spent.transform},
                             {&stages.raster, spent.raster},
                             {&stages.lookup, spent.lookup},
                             {&stages.compare, spent.compare},
                             {&stages.hw_error, spent.hw_error},
                             {&stages.memory, spent.memory},
                             {&stages.output, spent.output}})
      *sum += part;
  };

  if (c.jobs == 1) {
    for (const LightJob& job : jobs) run_job(job);
  } else {
    tbb::task_arena arena(c.jobs);
    arena.execute(
        [&] { tbb::parallel_for(size_t(0), jobs.size(), [&](size_t i) { run_job(jobs[i]); }); });
  }
  summary.run = prog.done;
  summary.failed = failed;
  summary.failed_in_all += failed;

  const auto t_summaries = std::chrono::steady_clock::now();
  // S against gamma for these algorithms and the first view's frustum (analysis, no scene).
  {
    const View& v = c.cases.front().view;
    std::vector<std::string> names = c.algorithms;
    names.insert(names.begin(), analysis::kBoundName);
    try {
      const auto points_s = analysis::compute_curve(names, v.far / v.near,
                                                    v.fov_y * 180 / std::numbers::pi, 90, 0, false);
      write_text_atomically(c.out / "curve.csv", analysis::curve_csv(points_s));
    } catch (const InputError& e) {
      std::fprintf(stderr, "logpsm sweep: curve.csv not written: %s\n", e.what());
    }
  }
  write_cdf_csv(c.out);
  write_sweep_plots(c.out, c.out / "plots");
  stages.output += seconds_since(t_summaries);
  summary.seconds = seconds_since(start);
  stages.total = summary.seconds;
  summary.stages = stages;
  return summary;
}

void write_cdf_csv(const fs::path& dir) {
  const CsvTable runs = read_csv(dir / "runs.csv", &kRunsSchema);
  const CsvTable hists = read_csv(dir / "histograms.csv", &kHistogramsSchema);
  const std::string origin = "runs.csv";
  const size_t c_status = runs.require("status", origin);
  // The distribution over lights of the headline error (docs/outputs.md).
  const size_t c_mis = runs.require("weighted_mismatch", origin);
  using Group =
      std::tuple<std::string, std::string, std::string, uint64_t>;  // scene view algo texels
  std::set<std::string> ok_keys;
  std::map<Group, std::vector<double>> mismatch;
  for (const auto& r : runs.rows) {
    if (r[c_status] != "ok") continue;
    ok_keys.insert(row_key(r[0], r[1], r[2], r[3], r[4]));
    mismatch[{r[0], r[1], r[3], csv_u64(r[4], origin)}].push_back(100.0 *
                                                                  csv_double(r[c_mis], origin));
  }
  // The last histogram line of a finished run wins (a rerun after a kill may repeat one).
  std::map<std::pair<std::string, std::string>, const std::vector<std::string>*> last;
  for (const auto& h : hists.rows) {
    const std::string key = row_key(h[0], h[1], h[2], h[3], h[4]);
    if (ok_keys.count(key)) last[{key, h[5]}] = &h;
  }
  std::map<std::pair<Group, std::string>, std::vector<uint64_t>> pooled;
  for (const auto& [k, h] : last) {
    std::vector<uint64_t>& acc =
        pooled[{Group{(*h)[0], (*h)[1], (*h)[3], csv_u64((*h)[4], "histograms.csv")}, (*h)[5]}];
    acc.resize(kHistogramBins, 0);
    std::istringstream ss((*h)[6]);
    for (int b = 0; b < kHistogramBins; ++b) {
      uint64_t v = 0;
      if (!(ss >> v))
        throw InputError("histograms.csv: a counts field has fewer than " +
                         std::to_string(kHistogramBins) + " bins");
      acc[size_t(b)] += v;
    }
  }
  std::string out = csv_schema_line(kCdfSchema) + "\nscene,view,algorithm,texels,metric,x,cdf\n";
  const auto prefix = [](const Group& g) {
    return std::get<0>(g) + "," + std::get<1>(g) + "," + std::get<2>(g) + "," +
           std::to_string(std::get<3>(g)) + ",";
  };
  for (const auto& [gm, counts] : pooled) {
    uint64_t total = 0;
    for (uint64_t v : counts) total += v;
    if (total == 0) continue;
    uint64_t acc = 0;
    for (int b = 0; b < kHistogramBins; ++b) {
      acc += counts[size_t(b)];
      const double x = b == kHistogramBins - 1 ? 1e9 : histogram_bin_upper(b);
      out += prefix(gm.first) + gm.second + "," + num(x) + "," + num(double(acc) / double(total)) +
             "\n";
    }
  }
  for (auto& [g, values] : mismatch) {
    std::sort(values.begin(), values.end());
    for (size_t i = 0; i < values.size(); ++i)
      out += prefix(g) + "weighted_mismatch_percent," + num(values[i]) + "," +
             num(double(i + 1) / double(values.size())) + "\n";
  }
  write_text_atomically(dir / "cdf.csv", out);
}

}  // namespace logpsm::sweep
