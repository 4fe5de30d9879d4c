#pragma once
// Frame outputs (DESIGN.md sec. 8): per algorithm an EXR with every per-pixel channel and PNG
// previews; per run one report.json. All files are written atomically (temp name + rename).
#include "render/frame.h"

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm {

struct RunDescription {
  std::string scene;  // scene name or file name (never a machine path)
  uint64_t seed = 0;
  size_t triangles = 0;
  ShadowSettings settings;
};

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
