#pragma once
// One frame: the eye pass and the ray-traced truth (once per view and light), then for each
// algorithm the plan, shadow-map generation in the hardware model, the lookup pass, per-pixel
// metrics and the comparison with truth (docs/design.md sec. 2).
// The memory model's headers may carry 128-bit integers (a GCC extension) from the rasterizer's
// setup; they are not ISO C++, so -Wpedantic is silenced for these includes only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/page_table.h"
#include "logpsm/hw/raster.h"
#pragma GCC diagnostic pop
#include "logpsm/param/plan.h"
#include "logpsm/render/metrics.h"
#include "logpsm/render/mismatch.h"
#include "logpsm/scene/scene.h"
#include "logpsm/truth/ray_caster.h"

#include <optional>
#include <string>
#include <vector>

namespace logpsm {

struct ShadowSettings {
  uint64_t texels = 1024 * 1024;  // total budget over all partitions
  double alpha = 0.5;             // Eq. 81 bias
  bool clip_to_scene = true;
  bool pseudo_near = false;  // Sec. 7.1: fit the body to the visible depth range
  // PlanFit::visible: every partition fitted to the visible points it serves (PlanInputs::fit;
  // docs/parameterizations.md, "Fitting to the visible receivers").
  PlanFit fit = PlanFit::frustum;
  bool include_cos_theta = false;
  // Depth test in the lookup: the receiver's plane is evaluated at the centre of the texel the
  // point falls in (the same row position p_j the rasterizer used, from its exp unit), and
  //   z_receiver(texel centre) - bias <= stored  means lit, with
  //   bias = bias_constant * 2^-depth_bits + min(bias_slope * depth_slope, bias_slope_max),
  // depth_slope the light-depth change across one texel on the surface (render/metrics.h).
  // The receiver plane removes the sampling offset itself, so the slope term only covers
  // vertex snapping (2^-subtexel_bits texel) and depth rounding: a few percent suffice. Both
  // scale with depth_slope, so the slope term has no cap by default (bias_slope_max = 1, the
  // whole depth range): a cap of 1e-3 let vertex snapping alone (1/256 texel of a ground seen at
  // 2 degrees, depth_slope 0.55) shadow the whole ground at some light directions.
  double bias_constant = 4.0;
  double bias_slope = 0.05;
  double bias_slope_max = 1.0;
  int edge_radius = 2;  // "near a true shadow edge": within this many pixels
  // Checking mismatches against the truth more finely: pixels not near a pixel-level edge get
  // primary rays every 1/4 pixel within edge_radius; every mismatching pixel gets shadow rays
  // from a 5x5 grid of points on its surface plane spanning one texel either way in s and t.
  // At most refine_ray_budget rays per frame (then the report says the check is incomplete).
  uint64_t refine_ray_budget = 8u << 20;
  hw::RasterConfig raster;
};

struct Timings {
  double eye = 0, truth = 0, plan = 0, transform = 0, raster = 0, lookup = 0, metrics = 0;
  double memory = 0;  // the memory model's bookkeeping (compression, traffic, texture cache)
};

// Computed once per view and light; shared by every algorithm.
struct EyeFrame {
  View view;
  Light light;
  EyeHits hits;
  std::vector<uint8_t> truth;  // kLit / kShadowed / kNoHit per pixel
  // Pixels to the nearest pixel whose truth differs from a neighbour's (render/mismatch.h).
  std::vector<float> edge_distance;
  const RayCaster* caster = nullptr;  // for supersampling the truth around mismatches
  double visible_depth_min = 0, visible_depth_max = 0;  // over pixels that see geometry
  uint64_t visible_pixels = 0;
  Timings seconds;
};

EyeFrame trace_eye_frame(const RayCaster& caster, const View& view, const Light& light);

struct ErrorStats {
  double max = 0, mean = 0, p95 = 0;
};

// What a visible pixel's error metrics mean (docs/outputs.md, "Which pixels the statistics
// cover"). Only `defined` pixels enter the m_a, m_d, persp_d and projection statistics, the
// sweep's histograms and the md.png colours; the others are counted by cause, in this order.
enum class PixelClass : uint8_t {
  no_hit,       // sees no geometry
  defined,      // faces the light, inside a map, metrics finite
  edge_on,      // |n . l| <= kFacingTolerance: the light in the surface's plane
  facing_away,  // n . l < -kFacingTolerance: unlit whatever the map says
  outside_map,  // looked up outside every map
  undefined,    // metric capped for another reason (edge-on to the eye, say)
};
struct ExcludedPixels {
  uint64_t edge_on = 0, facing_away = 0, outside_map = 0, undefined = 0;
};

// A visible pixel's map position and receiver plane in its partition (render/metrics.h).
struct PixelGeometry {
  MapPoint map;
  ReceiverPlane plane;
};

struct AlgorithmFrame {
  ShadowPlan plan;
  std::vector<hw::DepthMap> maps;          // one per partition
  std::vector<std::vector<double>> row_p;  // per partition: p of each row centre
  std::vector<hw::CounterGroup> partition_counters;
  std::vector<uint64_t> triangles_culled, triangles_sent;  // per partition (partition culling)
  hw::CounterGroup counters;                               // summed over partitions
  std::vector<uint8_t> raster_logarithmic;  // per partition: the unit rasterized in log mode
  // Per partition: bits per entry of the row table (log rows: P fraction bits + 1; linear: 0).
  std::vector<int> row_p_bits;
  // Per pixel (row-major, row 0 at the top).
  std::vector<uint8_t> lit;  // shadow-map answer: kLit / kShadowed / kNoHit
  std::vector<float> m_a, m_d, persp_s, persp_t, persp_d, projection, partition;
  std::vector<float> light_cosine;    // n . l (signed)
  std::vector<double> depth_slope;    // light-depth change across one texel (the lookup's bias)
  std::vector<float> shading_weight;  // max(0, n . l), times 1/d^2 for a point light
  std::vector<PixelClass> pixel_class;
  std::vector<MismatchClass> mismatch_class;
  // The eye frame's edge distance, refined by supersampling the truth around mismatching
  // pixels (a shadow thinner than a pixel can fall between pixel centres).
  std::vector<float> edge_distance;
  // Per mismatching pixel: 1 if true visibility changes within one texel of the point in the
  // shadow map (probed on its surface plane), so aliasing explains the mismatch.
  std::vector<uint8_t> within_texel;
  uint64_t refined_pixels = 0, refinement_rays = 0;
  bool refinement_complete = true;  // false if the ray budget ran out
  MismatchStats mismatch;
  WeightedMismatch weighted;  // the headline error: mismatch weighted by n . l
  // Over `defined` pixels (PixelClass); persp_d over every visible pixel inside a map.
  ErrorStats m_a_stats, m_d_stats, persp_d_stats, projection_stats;
  ExcludedPixels excluded;
  uint64_t degenerate_pixels = 0;   // metric capped (surface edge-on to the light)
  uint64_t outside_map_pixels = 0;  // looked up outside every map (should stay 0)
  // Texels of the partitions at least one visible pixel selects (of the plan's allocated
  // sum of r_s r_t): what the view uses of the budget.
  uint64_t texels_selected = 0;
  // The memory model (when asked for): depth write-back traffic of the one rasterization's
  // trace, and the lookup's texel fetches through the texture cache, in DRAM bytes.
  bool memory_modelled = false;
  uint64_t depth_dram_bytes = 0, lookup_dram_bytes = 0;
  hw::DepthTrafficReport depth_traffic;  // summed over partitions (memory_model.h)
  // Per partition, when the memory model ran: (triangle, depth tile) accesses of the tile cache
  // and depth DRAM bytes, the timing model's memory inputs (include/logpsm/hw/timing.h).
  std::vector<uint64_t> partition_tile_accesses, partition_depth_dram_bytes;
  // Per partition, for sparse maps (raster.page_size > 0): the page table's pages and those the
  // marking pass marked (empty for dense maps).
  std::vector<uint64_t> partition_pages, partition_pages_marked;
  // Per pixel, when render_algorithm was asked to keep it: map position and receiver plane.
  std::vector<PixelGeometry> geometry;
  Timings seconds;
};

// The memory model's configuration, for the frame's memory stage.
struct MemoryModelConfig {
  hw::CompressionConfig compression;
  hw::MemoryConfig memory;
};

// One frame's stages for one algorithm, in order (docs/design.md): plan_frame; rasterize_maps
// (light transform, cull, the hardware rasterizer and, given a memory model, its trace's depth
// traffic); pixel_metrics (per-pixel error metrics, from the plan alone); shadow_lookup (the
// lookup unit's depth test); compare_with_truth (mismatch against the eye frame's truth,
// refined); frame_statistics. render_algorithm runs them all; a sweep also runs rasterize_maps
// and shadow_lookup a second time in the reference configuration for hardware_error.
// keep_geometry keeps each pixel's map position and receiver plane (AlgorithmFrame::geometry)
// for a second lookup in other maps of the same plan (the hardware-induced error).
AlgorithmFrame render_algorithm(const std::string& algorithm, const Scene& scene,
                                const EyeFrame& eye, const ShadowSettings& settings,
                                const MemoryModelConfig* memory = nullptr,
                                bool keep_geometry = false);

ShadowPlan plan_frame(const std::string& algorithm, const Scene& scene, const EyeFrame& eye,
                      const ShadowSettings& settings);

// The rasterizer's output for every partition of a plan.
struct ShadowMaps {
  std::vector<hw::DepthMap> maps;
  std::vector<std::vector<double>> row_p;
  std::vector<hw::CounterGroup> partition_counters;
  std::vector<uint64_t> triangles_culled, triangles_sent;
  std::vector<uint8_t> raster_logarithmic;
  std::vector<int> row_p_bits;
  bool memory_modelled = false;
  uint64_t depth_dram_bytes = 0;
  hw::DepthTrafficReport depth_traffic;  // summed over partitions (memory_model.h)
  std::vector<uint64_t> partition_tile_accesses, partition_depth_dram_bytes;
  // Per partition, for sparse maps (raster.page_size > 0): the page table's pages and those the
  // marking pass marked (empty for dense maps).
  std::vector<uint64_t> partition_pages, partition_pages_marked;  // memory model
  double seconds_transform = 0, seconds_raster = 0, seconds_memory = 0;
  // With the memory model and defer_depth_replay: each partition's trace and replay inputs,
  // which replay_depth_traffic turns into the traffic fields above.
  struct DepthReplay {
    hw::RasterTrace trace;
    hw::DepthReplayInputs inputs;
  };
  std::vector<DepthReplay> depth_replays;
};
// Rasterizes every partition of `plan`. With `memory`, each rasterization is traced and its depth
// traffic replayed (memory_model.h), at once or, with defer_depth_replay, when
// replay_depth_traffic is called: the replay is serial and needs only the trace, so a caller can
// run it beside other work on the maps.
// `pages`: a sparse map's page table per partition (mark_pages); null for dense maps.
ShadowMaps rasterize_maps(const Scene& scene, const ShadowPlan& plan,
                          const hw::RasterConfig& raster, const MemoryModelConfig* memory = nullptr,
                          bool defer_depth_replay = false,
                          const std::vector<hw::PageTable>* pages = nullptr);
// The marking pass of sparse maps (raster.page_size): per partition, the pages of the texels the
// lookup will read, from pixel_metrics' map positions (docs/hardware-model.md, "Sparse maps").
std::vector<hw::PageTable> mark_pages(const EyeFrame& eye, const AlgorithmFrame& frame,
                                      const std::vector<PixelGeometry>& geometry, int page_size);
// Replays maps.depth_replays (in partition order) and fills the traffic fields.
void replay_depth_traffic(ShadowMaps& maps, const MemoryModelConfig& memory);

// Fills the per-pixel metrics, pixel classes (but outside_map), partitions and depth slopes of
// `out` from out.plan; `geometry` (if given) receives each pixel's map position and plane for
// the lookup.
void pixel_metrics(const EyeFrame& eye, AlgorithmFrame& out,
                   std::vector<PixelGeometry>* geometry = nullptr);
// The lookup of every pixel in `maps` (the frame's own or another configuration's of the same
// plan): kLit / kShadowed / kNoHit. `outside` (if given) marks pixels outside every map;
// `geometry` (if given, from pixel_metrics) saves recomputing each pixel's position and plane.
std::vector<uint8_t> shadow_lookup(const EyeFrame& eye, const ShadowSettings& settings,
                                   const AlgorithmFrame& frame, const ShadowMaps& maps,
                                   std::vector<uint8_t>* outside = nullptr,
                                   const std::vector<PixelGeometry>* geometry = nullptr);
void compare_with_truth(const EyeFrame& eye, const ShadowSettings& settings, AlgorithmFrame& out);
// Error statistics, excluded pixels by cause and texels_selected, from the per-pixel channels.
void frame_statistics(AlgorithmFrame& out);
// The lookup's texel fetches, in pixel order, through the texture cache: DRAM bytes.
uint64_t lookup_dram_bytes(const EyeFrame& eye, const AlgorithmFrame& frame,
                           const hw::MemoryConfig& memory);

// The shadow error a hardware configuration adds (docs/outputs.md, "Hardware-induced error"):
// the frame's lookup against the lookup of the same plan rasterized in the reference
// configuration. Of the pixels that see geometry, those whose answers differ, split by the
// refined distance to a true shadow edge, and those where the reference gives the same answer
// at every texel within one of the looked-up one (no sub-texel shift explains the difference).
struct HwErrorStats {
  uint64_t pixels = 0, differing = 0, near_edge = 0, away_from_edge = 0, beyond_one_texel = 0;
  double fraction() const { return pixels ? double(differing) / double(pixels) : 0.0; }
};
HwErrorStats hardware_error(const EyeFrame& eye, const ShadowSettings& settings,
                            const AlgorithmFrame& frame, const ShadowMaps& reference,
                            const std::vector<uint8_t>& reference_lit);
// The reference: the run's configuration with an exact exp unit, 32-bit depth, 16 sub-texel bits
// (the most setup.subtexel_bits allows) and log-row P fraction bits derived from them.
hw::RasterConfig reference_raster_config(const hw::RasterConfig& run);
bool is_reference_raster_config(const hw::RasterConfig& run);

// Triangles of the scene after a partition's M_s (input to the rasterizer), with partition
// culling (Sec. 6.3): a triangle whose three vertices lie beyond the same edge of the map
// (s < 0, s > 1, p < 0 or p > 1, each in homogeneous form with w > 0) or all behind the light
// (w <= 0) cannot touch the map and is not sent. `culled` (if given) receives their number.
std::vector<hw::ClipTriangle> transform_to_light(const Scene& scene, const Partition& part,
                                                 uint64_t* culled = nullptr);
hw::MapTarget map_target(const Partition& part);

// The same triangles laid out for a linear rasterizer with only their vertices warped: each cut
// at w = 1e-3 (one Sutherland-Hodgman pass), divided, t = W(p) per vertex, fanned. A linear map
// of these covers the log map's texels up to the edges' curvature: the equal-work baseline the
// benchmarks compare logarithmic rasterization against.
std::vector<hw::ClipTriangle> vertex_warped(std::span<const hw::ClipTriangle> triangles,
                                            const LogWarp& warp);

}  // namespace logpsm
