#pragma once
// Public interface of the simulated shadow-map rasterizer (namespace logpsm::hw).
//
// Input is plain data: triangles after the light matrix M_s in homogeneous coordinates, the map
// size and the warp along t. Nothing here knows about scenes, plans or Embree (DESIGN.md sec. 3).
#include "hwmodel/counters.h"

#include <memory>

#include <cstdint>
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
struct Warp {
  bool logarithmic = false;
  double c0 = 1.0;
  double c1 = 0.0;
};

struct MapTarget {
  int width = 0;   // r_s texels
  int height = 0;  // r_t texels
  Warp warp;
};

enum class ExpMode { exact, table, table_lerp };

struct ExpUnitConfig {
  ExpMode mode = ExpMode::table_lerp;
  int entries = 64;     // N: table entries for 2^frac(x)
  int output_bits = 24; // F: fraction bits of the table output
};

struct RasterConfig {
  int tile_size = 8;       // T x T texel tiles (4..64)
  int subtexel_bits = 8;   // fixed-point fraction bits of s (texel units) and of linear p
  int p_fraction_bits = 0; // log rows: fraction bits of p in [0,1] units; 0 = derive from warp
  ExpUnitConfig exp;
  int depth_bits = 24;     // 24 or 32
  // Below this |c1| a log warp is indistinguishable from linear (t = p to within |c1|/2) and the
  // log formulas cancel: the unit rasterizes linearly instead (DESIGN.md sec. 5).
  double linear_fallback_c1 = 1e-7;
  int threads = 0;         // 0 = all available (TBB default)
};

// Depth stored as unsigned fixed point with depth_bits bits; cleared to the maximum value.
struct DepthMap {
  int width = 0;
  int height = 0;
  int depth_bits = 24;
  std::vector<uint32_t> texels;  // row-major, row j is t in [j, j+1) / height

  uint32_t max_value() const { return depth_bits >= 32 ? 0xFFFFFFFFu : ((1u << depth_bits) - 1u); }
  uint32_t at(int i, int j) const { return texels[size_t(j) * size_t(width) + size_t(i)]; }
  // Converts a depth in [0,1] (clamped) to the stored fixed-point value.
  uint32_t quantize(double z) const;
};

// Configure once, draw any number of triangle batches, read the map and the counters.
class ShadowMapRasterizer {
 public:
  ShadowMapRasterizer(const RasterConfig& config, const MapTarget& target);
  ~ShadowMapRasterizer();
  ShadowMapRasterizer(ShadowMapRasterizer&&) noexcept;
  ShadowMapRasterizer& operator=(ShadowMapRasterizer&&) noexcept;

  void clear();
  void draw(std::span<const ClipTriangle> triangles);

  const DepthMap& depth() const;
  // p of each row centre as the exp unit produced it (linear maps: (j + 0.5) / height).
  std::vector<double> row_p() const;
  bool rasterizes_logarithmically() const;  // false for linear maps and the c1 fallback
  CounterGroup counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The oracle (the paper's Fig. 8): for every texel centre invert the warp exactly and test the
// triangle's edge functions in double precision; no tiles, no incremental stepping.
// `snapped` = true tests the vertices after the same fixed-point snapping and row quantisation
// as ShadowMapRasterizer in ExpMode::exact, so the two must agree texel for texel.
DepthMap rasterize_reference(const RasterConfig& config, const MapTarget& target,
                             std::span<const ClipTriangle> triangles, bool snapped);

}  // namespace logpsm::hw
