#pragma once
// Public interface of the simulated shadow-map rasterizer (namespace logpsm::hw).
//
// Input is plain data: triangles after the light matrix M_s in homogeneous coordinates, the map
// size and the warp along t. Nothing here knows about scenes, plans or Embree
// (docs/design.md sec. 3).
//
// The model's design (clipping, fixed point and bit budgets, top-left rule, traversal, depth)
// is written down in docs/hardware-model.md.
#include "logpsm/hw/counters.h"
#include "logpsm/hw/page_table.h"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace logpsm::hw {

// A vertex after M_s: (s, p, z) = (sh, ph, zh) / w. The map covers s, p in [0,1] (t = W(p) in
// [0,1] for log maps); z in [0,1] is light depth, smaller is closer (depth test LESS).
struct ClipVertex {
  double sh = 0, ph = 0, zh = 0, w = 1;
};
struct ClipTriangle {
  ClipVertex v[3];
};

// The warp along t. Linear: t = p. Logarithmic (Eq. 75): t = c0 * log1p(c1 * p), with c0 < 0,
// c1 in (-1, 0), so that p = 0 -> t = 0 and p = 1 -> t = 1; inverse p = expm1(t / c0) / c1
// (Eq. 82 in this normalisation).
// Made by the factories, which work c0 out so that t(1) = 1: c0 = 1 / log1p(c1).
struct Warp {
  bool logarithmic = false;
  double c0 = 1.0;
  double c1 = 0.0;

  static Warp linear() { return {}; }
  // The LogPSM warp of a frustum with k = (f - n) / n' (Eq. 75): c1 = -k / (1 + k),
  // c0 = -1 / log1p(k). InputError unless k is finite and positive.
  static Warp from_k(double k);
  // A log warp from c1 in (-1, 0): InputError otherwise.
  static Warp from_c1(double c1);
};

struct MapTarget {
  int width = 0;   // r_s texels
  int height = 0;  // r_t texels
  Warp warp;
};

enum class ExpMode { exact, table, table_lerp };

struct ExpUnitConfig {
  ExpMode mode = ExpMode::table_lerp;
  // 64 x 20 bits already keeps the hardware-induced error of a 2048^2 LogP map at most 1e-4 of
  // the pixels over the light sphere (docs/exploration.md); the default is the smallest table that
  // also adds no error of its own at any light direction and keeps the error continuous through an
  // edge-on wall (docs/hardware-model.md, "Exp unit").
  int entries = 256;     // N: table entries of g(f) (exp_unit.h)
  int output_bits = 24;  // F: fraction bits of the table output
};

struct RasterConfig {
  // The tile hierarchy (docs/hardware-model.md, "Hierarchical traversal"): triangles are binned
  // into bins of tile_size x tile_size texels; inside a bin, partial rectangles descend to
  // block_size and then sub_block_size blocks. Powers of two with
  // tile_size in [8, 128]; a level larger than its parent is its parent (skipped).
  int tile_size = 64;  // bin size in texels
  int block_size = 16;
  int sub_block_size = 4;
  int subtexel_bits = 8;    // fixed-point fraction bits of s (texel units) and of linear p
  int p_fraction_bits = 0;  // log rows: fraction bits of p in [0,1] units; 0 = derive from warp
  ExpUnitConfig exp;
  int depth_bits = 24;  // 24 or 32
  // Below this |c1| a log warp is indistinguishable from linear (t = p to within |c1|/2) and the
  // log formulas cancel: the unit rasterizes linearly instead (docs/hardware-model.md, "Exp unit").
  double linear_fallback_c1 = 1e-7;
  int threads = 0;  // 0 = all available (TBB default)
  // Added: the near clip plane is w >= clip_w_epsilon (w in the units of M_s's last row).
  double clip_w_epsilon = 1e-6;
  // Added: the traversal and depth counters (texels, per-level classes) are kept when true.
  // They never change the map. false also selects the functional traversal (simulator, not
  // model, as gem5's functional mode): per row of a (triangle, bin) pair the exact span of covered
  // columns, then depth-only chunks, instead of the classified bin/block/sub-block hierarchy
  // whose classes the counters describe. Same texels, same depths, bit for bit
  // (docs/hardware-model.md, "Functional traversal").
  bool count_events = true;
  // Added (simulator, not model): how a counted draw that is neither traced nor counting coverage
  // gets the hierarchy's counters. `events`: the functional traversal draws the map and counts the
  // texels covered and passed, and the per-level classes and texels tested come from the
  // hierarchy's corner tests alone (hwmodel/traversal_events.h), at close to the functional speed.
  // `walk`: the classified hierarchy is walked texel by texel. Same map and same counters, bit
  // for bit, either way (tests/hwmodel/raster_test.cpp).
  enum class CounterSource { events, walk };
  CounterSource counter_source = CounterSource::events;
  // Added (simulator, not model): the traversal kernel's instruction set. `automatic` picks the
  // widest this machine runs (AVX-512, else AVX2, on x86-64 with GCC); `avx2` stops at AVX2 and
  // `baseline` forces the portable copy, so that tests can check the copies bit for bit against
  // each other. Results never depend on it.
  enum class Kernel { automatic, avx2, baseline };
  Kernel kernel = Kernel::automatic;
  // Added: polygon offset in log space (docs/hardware-model.md, "Slope-scaled depth bias"):
  // every written depth is raised by slope_bias * m_j + constant_bias LSBs, where m_j is the
  // triangle's depth change across one texel of row j, |dz/ds| + |dz/dp| dY_j with dY_j the
  // larger row spacing at row j from the row table (the slope along t changes per row in a log
  // map). slope_bias in [0, 64] is used in 1/256 steps; constant_bias in [0, 2^20] LSBs.
  double slope_bias = 0.0;
  int constant_bias = 0;
  // Sparse maps (page_table.h): the page size of the frame's marking pass, 0 = dense. The
  // rasterizer itself takes the marked pages as RasterOptions::pages.
  int page_size = 0;
};

// The traversal kernel copy `requested` runs on this machine ("avx512", "avx2" or "baseline"):
// the widest the machine supports, at most the one requested.
const char* kernel_instruction_set(RasterConfig::Kernel requested);

// Depth stored as unsigned fixed point with depth_bits bits; cleared to the maximum value.
struct DepthMap {
  int width = 0;
  int height = 0;
  int depth_bits = 24;
  std::vector<uint32_t> texels;  // row-major, row j is t in [j, j+1) / height

  uint32_t max_value() const { return depth_bits >= 32 ? 0xFFFFFFFFu : ((1u << depth_bits) - 1u); }
  uint32_t at(int i, int j) const { return texels[size_t(j) * size_t(width) + size_t(i)]; }
  // Converts a depth in [0,1] (clamped) to the stored fixed-point value:
  // floor(clamp(z, 0, 1) * max_value() + 0.5); NaN maps to max_value() (never passes LESS).
  uint32_t quantize(double z) const;
};

// Wall-clock seconds per stage since the last clear(), summed over draw() calls: setup (clip,
// fan, snap, edge and depth set-up, texel boxes), binning (the tile lists) and traversal (the
// bins' texels and the depth unit). Measurements, not part of the model: unlike the counters they
// vary from run to run, so they never go into a counter or a map.
struct RasterStageSeconds {
  double setup = 0, binning = 0, traversal = 0;
  double total() const { return setup + binning + traversal; }
};

struct RasterTrace;  // include/logpsm/hw/trace.h

// What the rasterizer records besides the map and its counters (both off by default; the map
// and the counters are identical either way).
struct RasterOptions {
  // The trace of the depth-compression and memory models (set_tracing), over depth tiles of
  // access_tile_size texels (a power of two in [2, 128]).
  bool tracing = false;
  int access_tile_size = 8;
  bool coverage_counts = false;  // set_coverage_counting
  // A sparse map (page_table.h): only the bins of marked pages are binned and traversed. The
  // table must be made for this map (PageTable::for_map(width, height, ...)) with pages of at
  // least the bin size (raster.bin_size). Default: dense.
  PageTable pages;
};

// Configure once, draw any number of triangle batches, read the map and the counters.
// Invalid configuration throws InputError naming the parameter.
class ShadowMapRasterizer {
 public:
  ShadowMapRasterizer(const RasterConfig& config, const MapTarget& target,
                      const RasterOptions& options = {});
  ~ShadowMapRasterizer();
  ShadowMapRasterizer(ShadowMapRasterizer&&) noexcept;
  ShadowMapRasterizer& operator=(ShadowMapRasterizer&&) noexcept;

  // Starts a frame: depth to max_value(), coverage counts to 0, counters to 0, and the exp unit
  // rebuilds the row table (counted as `height` row lookups).
  void clear();
  void draw(std::span<const ClipTriangle> triangles);

  const DepthMap& depth() const;
  // p of each row centre as the rasterizer tests it: the exp unit's output after quantization to
  // the P grid, P_j / p_scale() (linear maps: exactly (j + 0.5) / height).
  std::vector<double> row_p() const;
  bool rasterizes_logarithmically() const;  // false for linear maps and the c1 fallback
  // The counters as an owned tree (a copy): keep the returned value before reading it, since
  // CounterGroup::find on the temporary does not compile (counters.h).
  CounterGroup counters() const;
  RasterStageSeconds stage_seconds() const;

  // Added: the fixed-point grid, for tests and tools that build exactly representable geometry.
  // S = round(s * s_scale()), P = round(p * p_scale()); row_positions()[j] = P_j.
  double s_scale() const;
  double p_scale() const;
  int p_fraction_bits() const;  // pb for log maps; subtexel_bits for linear maps
  const std::vector<int64_t>& row_positions() const;

  // Added (instrumentation for the depth-compression and memory models, depth_compression.h and
  // memory_model.h, which read the RasterTrace of include/logpsm/hw/trace.h): when enabled, the
  // rasterizer keeps the depth plane of every triangle it set up and, per texel, which triangle
  // wrote the stored depth (0 = the clear value, n = planes()[n - 1]), and records the order in
  // which bins touch depth tiles of access_tile_size texels (the input of the tile-cache model).
  // Off by default; results are identical either way. Takes effect at once when nothing was drawn
  // since the last clear() (or construction); after a draw() it throws InputError, since the
  // trace would miss the triangles already drawn: clear() first, or pass RasterOptions.
  void set_tracing(bool enabled, int access_tile_size);
  const RasterTrace* trace() const;  // nullptr when disabled

  // Added (debug/test hook): when enabled, every covered texel of every triangle increments a
  // per-texel counter (independent of the depth test), read back row-major by coverage_counts().
  // Used for watertightness tests and overdraw heatmaps. Off by default; the hot loop is
  // instantiated twice, so the disabled path costs nothing. Like set_tracing, it throws
  // InputError after a draw() without a clear().
  void set_coverage_counting(bool enabled);
  const std::vector<uint32_t>& coverage_counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The oracle (the paper's Fig. 8): for every texel centre invert the warp exactly and test the
// triangle's edge functions in double precision; no tiles, no incremental stepping.
// `snapped` = true tests the vertices after the same fixed-point snapping and row quantisation
// as ShadowMapRasterizer in ExpMode::exact, so the two must agree texel for texel.
// (snapped = true evaluates the edge products in long double, whose 64-bit significand holds
// them exactly under the bit budget above; snapped = false works in double on the clipped,
// unsnapped vertices and exact rows p_j = expm1(t_j / c0) / c1.)
DepthMap rasterize_reference(const RasterConfig& config, const MapTarget& target,
                             std::span<const ClipTriangle> triangles, bool snapped);

}  // namespace logpsm::hw
