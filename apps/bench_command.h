#pragma once
// `logpsm bench` (docs/sweeps.md, "Benchmarks"): the project's workloads timed in-process with
// their own loop (medians over repetitions), printed next to their performance targets.
// Targets are reported, never asserted.
#include "commands.h"
#include "logpsm/hw/raster.h"

#include <optional>
#include <string>
#include <vector>

namespace logpsm::app {

struct BenchOptions {
  bool json = false;
  bool quick = false;    // fewer repetitions and smaller workloads: a smoke run
  std::string workload;  // empty: all; fill-rate, map-traffic, scene-map, log-ratio, lookup, truth,
                         // exp-unit, render
  // Parameters of a single workload (defaults: the full suite's values).
  std::string scene;      // scene-map, log-ratio, lookup, truth
  std::string light_dir;  // scene-map: X,Y,Z the light travels
  std::vector<int> res;   // scene-map, log-ratio: map sizes
  std::vector<int> threads;
  std::vector<int> legs;           // fill-rate
  std::string mode;                // fill-rate: linear | log (default both)
  std::string algorithm = "logp";  // lookup, log-ratio
  // Rasterizer workloads: time the hardware model with its event counters on (the classified
  // hierarchy of bins, blocks and sub-blocks) instead of the functional traversal (same map).
  bool counters = false;
  // Rasterizer workloads: the traversal kernel's widest instruction set (auto, avx2, baseline).
  std::string kernel = "auto";
  // Rasterizer workloads: the hardware keys of --config and --set (threads, counters and kernel
  // are the bench's own flags; a workload that fixes a key, such as fill-rate's 32-bit depth,
  // says so).
  hw::RasterConfig raster;
  int min_reps = 0;        // 0: 5 (quick: 2)
  double min_time_s = -1;  // < 0: 0.5 s (quick: 0.02 s)
};

int run_bench(const BenchOptions& options);

}  // namespace logpsm::app
