#pragma once
// The memory check every subcommand that loads a scene or renders runs before the heavy work
// (docs/robustness.md, "Resource limits"): a run whose estimate is above the limit is refused
// with one InputError (exit status 2) saying how much it needs and how to change the limit,
// rather than being killed by the kernel half-way with nothing written.
//
// The estimates are upper bounds fitted to peak RSS measured with /usr/bin/time -v (the numbers
// are in docs/robustness.md); they leave out the ~15 MB every run needs anyway.
#include <cstddef>
#include <cstdint>
#include <string>

namespace logpsm::app {

// LOGPSM_MEMORY_LIMIT_GB if set (an InputError if it is not a positive number), else half of the
// smaller of physical memory and the cgroup's memory limit (cgroup v2 memory.max or v1
// memory.limit_in_bytes: in a container, physical memory is the host's).
double memory_limit_bytes();

// One frame of `pixels` with `algorithms` frames kept (their channels and image buffers) and
// maps of `texels` rasterized one at a time: 160 bytes per pixel for the eye hits, truth and
// edge distances, 32 per pixel per algorithm, 9 per texel (the rasterizer's depth and tile
// bookkeeping, the depth map it hands out, and the sweep's traced pass for the DRAM model; the
// maps are dropped once the frame's lookup is done, so they do not add up over algorithms).
double frame_bytes(double pixels, size_t algorithms, double texels);

// `logpsm hw`: every partition rasterized linear and log with tracing and coverage counting,
// all kept for the report: 40 bytes per texel of the budget.
double hw_map_bytes(double texels);

// Refuses (InputError) when `bytes` is above memory_limit_bytes(): "<what> needs about N GB of
// memory, more than the limit of L GB (<where the limit comes from>): <advice>".
void require_memory(double bytes, const std::string& what, const std::string& advice);

}  // namespace logpsm::app
