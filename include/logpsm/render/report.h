#pragma once
// Frame outputs (docs/design.md sec. 7; docs/outputs.md): per algorithm an EXR with every
// per-pixel channel and PNG previews; per run one report.json. All files are written atomically
// (temp name + rename).
#include "logpsm/render/frame.h"

// include/logpsm/hw/timing.h reaches the rasterizer's headers, whose 128-bit products are not ISO
// C++, so -Wpedantic is silenced for this include only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "logpsm/hw/timing.h"
#pragma GCC diagnostic pop

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm {

struct RunDescription {
  std::string scene;  // scene name or file name (never a machine path)
  uint64_t seed = 0;
  size_t triangles = 0;
  ShadowSettings settings;
  // Lines for report.json's "warnings": the loader's (summarize_warnings) and the plans'
  // (plan_warnings), as the CLI prints them.
  std::vector<std::string> warnings;
  // The resolved experiment configuration (config::config_json), report.json's
  // "configuration"; empty: none is written.
  std::string configuration_json;
  hw::TimingConfig timing;  // the timing model's throughputs (report.json's "timing")
};

// The timing model (include/logpsm/hw/timing.h) of each partition's map, from its counters and,
// when the memory model ran, its tile-cache accesses and depth DRAM bytes.
std::vector<hw::TimingReport> partition_timing(const AlgorithmFrame& frame,
                                               const hw::TimingConfig& config);
// The frame's maps one after the other (hw::frame_timing).
hw::TimingReport algorithm_timing(const AlgorithmFrame& frame, const hw::TimingConfig& config);

// Texels the plan allocated: the sum of r_s * r_t over its partitions (the budget minus what
// rounding and the 16384-per-side cap took).
uint64_t allocated_texels(const ShadowPlan& plan);
// One line per partition whose Eq. 81 resolution the 16384-texel side cap cut ("logp: partition
// frustum: r_t cut to 16384 by the 16384-texels-per-side cap; 1.6e+08 of the 2.7e+08-texel
// budget allocated"); none when no side was cut.
std::vector<std::string> plan_warnings(const std::string& algorithm, const ShadowPlan& plan);

// Writes <dir>/<algorithm>/frame.exr, md.png, shadow.png, mismatch.png, truth.png.
// Pixels within edge_radius of a true edge get the lighter mismatch tint.
void write_algorithm_images(const std::filesystem::path& dir, const EyeFrame& eye,
                            const AlgorithmFrame& frame, int edge_radius);

// The JSON report text for a run (all algorithms of one frame).
std::string report_json(const RunDescription& run, const EyeFrame& eye,
                        const std::vector<std::string>& algorithms,
                        const std::vector<AlgorithmFrame>& frames);

// EXR channel names in the order they are written (for docs and tests).
std::vector<std::string> exr_channel_names();

}  // namespace logpsm
