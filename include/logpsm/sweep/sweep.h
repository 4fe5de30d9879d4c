#pragma once
// Speed-against-error sweeps (docs/sweeps.md): every (scene/view, light, algorithm, texel
// budget) rendered against Embree truth, one CSV row per run, resumable.
#include "logpsm/config/experiment.h"
#include "logpsm/render/frame.h"
#include "logpsm/sweep/shard.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::sweep {

// One scene seen from one view. The scene is shared (not owned) by the cases that use it.
struct SweepCase {
  std::string scene_label;  // "town", "2CylinderEngine.glb" (no folders)
  std::string view_label;   // "default" or a view file's stem
  const Scene* scene = nullptr;
  View view;
};

// One key varied by a sweep (`--vary key=v1,v2`), a run or hardware key of the configuration
// registry; its values as text.
struct VariedKey {
  std::string key;
  std::vector<std::string> values;
};

// What a sweep spends its time on (printed when it ends): summed over the runs of this
// invocation, in seconds. eye and truth are counted once per light.
struct StageSeconds {
  double eye = 0, truth = 0, plan = 0, transform = 0, raster = 0, lookup = 0, compare = 0,
         hw_error = 0, memory = 0, output = 0, total = 0;
};

struct SweepConfig {
  std::vector<SweepCase> cases;
  std::vector<std::string> algorithms;
  std::vector<uint64_t> texels;  // budgets per algorithm
  // Lights: `lights` directions stratified over the upper hemisphere (or the whole sphere with
  // light_sphere) from `seed` (sampling.h), or one light per value of `gammas_deg` at
  // `azimuth_deg` relative to each case's view.
  int lights = 0;
  uint64_t seed = 1;
  bool light_sphere = false;
  std::vector<double> gammas_deg;
  double azimuth_deg = 0;
  ShadowSettings settings;   // texels is overwritten per run
  MemoryModelConfig memory;  // depth compressor and memory of the memory model
  // Keys varied in a cross product with everything else; each is a CSV column like every run
  // key. A run's configuration is settings and memory with its values of the varied keys.
  std::vector<VariedKey> vary;
  // The hardware-induced error per run: the plan rasterized again in the reference
  // configuration (render/frame.h, reference_raster_config) and both lookups compared.
  bool hw_error = true;
  // Lights rendered at the same time. 1: one light after the other, each using every core
  // through the library's own parallelism (TBB inside the ray caster and the rasterizer).
  int jobs = 1;
  bool dram = true;    // hardware memory model per run: depth traffic and lookup fetches
  bool images = true;  // light 0 at the largest budget: PNG/EXR images and report.json
  // Only the (scene, view, light) groups of this shard (shard.h); none: the whole sweep.
  std::optional<ShardSpec> shard;
  std::filesystem::path out;
};

struct SweepProgress {
  size_t done = 0;     // rows finished in this invocation
  size_t total = 0;    // rows to run in this invocation
  size_t skipped = 0;  // rows found finished in the CSV
  double elapsed_s = 0;
};

struct SweepSummary {
  size_t rows = 0;  // every row of the sweep
  size_t run = 0, skipped = 0;
  size_t failed = 0;         // of the rows run now
  size_t failed_in_all = 0;  // of every row of the sweep (those found in runs.csv too)
  double seconds = 0;
  StageSeconds stages;
  // Once per varied key that cannot change some algorithms' results (exp keys with linear
  // maps): "exp.entries cannot affect standard, p (linear maps)".
  std::vector<std::string> notes;
};

// The CSV columns of runs.csv, in order (docs/sweeps.md describes each): the measurements, then
// `message`, then one column per run key of the configuration registry (run_config_keys()).
std::vector<std::string> run_columns();
std::vector<std::string> histogram_columns();

// The checks of every setting but the cases (run_sweep repeats them with the cases): the CLI
// calls it before it loads a scene. InputError naming the flag.
void validate_sweep_settings(const SweepConfig& config);

// Runs what runs.csv does not already hold, appending rows as they finish; then writes
// cdf.csv, curve.csv and plots/*.svg from everything in the folder. InputError for a bad
// configuration, or a folder holding a sweep with other light settings.
SweepSummary run_sweep(const SweepConfig& config,
                       const std::function<void(const SweepProgress&)>& progress = {});

// Per-pixel error histograms: bins of width 0.05 in log10(m) from 1e-3 to 1e6, plus one bin
// below and one above (degenerate pixels, capped at 1e9, fall in the last).
inline constexpr int kHistogramBins = 182;
double histogram_bin_upper(int bin);  // upper edge of a bin (the last: +inf)
int histogram_bin(double value);

// Writes DIR/cdf.csv from runs.csv and histograms.csv in DIR (scene, view, algorithm, texels,
// metric, x, cdf), metric m_a and m_d pooled over the pixels of all lights, and mismatch (per
// light mismatch percentage, its distribution over the lights).
void write_cdf_csv(const std::filesystem::path& dir);

}  // namespace logpsm::sweep
