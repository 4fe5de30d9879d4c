// The brute-force oracle (the paper's Fig. 8): for every texel centre, invert the warp exactly
// and test the triangle's linear edge functions; no tiles, no incremental stepping, no row
// table from the exp unit. Shares only the clipper and (for snapped = true) the snapping and
// depth-plane setup with the model, so it checks binning, traversal, the edge arithmetic and
// the row handling.
#include "hwmodel/clipper.h"
#include "hwmodel/setup.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

// Edge test of Fig. 8 with the top-left rule of raster.h, for an oriented triangle.
template <class Real>
inline bool inside_edge(Real dS, Real dP, Real S0, Real P0, Real S, Real P) {
  const Real e = dS * (P - P0) - dP * (S - S0);  // E_k, positive inside
  if (e > 0) return true;
  if (e < 0) return false;
  return dP < 0 || (dP == 0 && dS > 0);  // left or top edge
}

void write_depth(DepthMap& map, int i, int j, double z) {
  uint32_t& texel = map.texels[size_t(j) * size_t(map.width) + size_t(i)];
  const uint32_t q = map.quantize(z);
  if (q < texel) texel = q;
}
void write_depth(DepthMap& map, int i, int j, uint32_t q) {
  uint32_t& texel = map.texels[size_t(j) * size_t(map.width) + size_t(i)];
  if (q < texel) texel = q;
}

// snapped = true: model vertices and rows; edge products in long double (exact: each product
// is an integer below 2^62 by the bit budget, the significand has 64 bits).
void rasterize_snapped(const MapLayout& layout, const std::vector<int64_t>& rows,
                       const DepthBias& bias, const ScreenVertex* polygon, int count,
                       DepthMap& map) {
  const std::vector<int64_t> spacing = row_spacings(rows);
  const SnappedVertex first = snap_vertex(layout, polygon[0]);
  for (int k = 2; k < count; ++k) {
    SnappedVertex v[3] = {first, snap_vertex(layout, polygon[k - 1]),
                          snap_vertex(layout, polygon[k])};
    if (!orient_counter_clockwise(v)) continue;
    const DepthPlane plane = make_depth_plane(layout, v);
    const DepthFormat format(map.max_value());
    for (int j = 0; j < layout.height; ++j) {
      const int64_t P = rows[size_t(j)];
      int64_t base = plane.row_base(P);
      if (bias.enabled()) {
        base = int64_t(uint64_t(base) + uint64_t(depth_bias(plane, spacing[size_t(j)], bias)));
      }
      for (int i = 0; i < layout.width; ++i) {
        const int64_t S = (int64_t(i) << layout.subtexel_bits) + layout.s_half;
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const SnappedVertex& a = v[e];
          const SnappedVertex& b = v[(e + 1) % 3];
          using Real = long double;
          inside = inside_edge<Real>(Real(b.S - a.S), Real(b.P - a.P), Real(a.S), Real(a.P),
                                     Real(S), Real(P));
        }
        if (inside) write_depth(map, i, j, format.quantize(plane.at(base, i)));
      }
    }
  }
}

// snapped = false: the clipped double vertices, texel centres (s_i, p_j) with exact p_j.
void rasterize_unsnapped(const MapTarget& target, const std::vector<double>& row_p,
                         const ScreenVertex* polygon, int count, DepthMap& map) {
  for (int k = 2; k < count; ++k) {
    ScreenVertex v[3] = {polygon[0], polygon[k - 1], polygon[k]};
    const double area =
        (v[1].s - v[0].s) * (v[2].p - v[0].p) - (v[2].s - v[0].s) * (v[1].p - v[0].p);
    if (area == 0 || !std::isfinite(area)) continue;
    if (area < 0) std::swap(v[1], v[2]);
    // Depth plane z = z0 + a (s - s0) + b (p - p0).
    const double ds1 = v[1].s - v[0].s, dp1 = v[1].p - v[0].p;
    const double ds2 = v[2].s - v[0].s, dp2 = v[2].p - v[0].p;
    const double dz1 = v[1].z - v[0].z, dz2 = v[2].z - v[0].z;
    const double det = std::fabs(area);
    const double a = (dz1 * dp2 - dz2 * dp1) / det, b = (ds1 * dz2 - ds2 * dz1) / det;
    for (int j = 0; j < target.height; ++j) {
      const double p = row_p[size_t(j)];
      for (int i = 0; i < target.width; ++i) {
        const double s = (double(i) + 0.5) / double(target.width);
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const ScreenVertex& from = v[e];
          const ScreenVertex& to = v[(e + 1) % 3];
          inside = inside_edge<double>(to.s - from.s, to.p - from.p, from.s, from.p, s, p);
        }
        if (inside) write_depth(map, i, j, v[0].z + a * (s - v[0].s) + b * (p - v[0].p));
      }
    }
  }
}

}  // namespace

DepthMap rasterize_reference(const RasterConfig& config, const MapTarget& target,
                             std::span<const ClipTriangle> triangles, bool snapped) {
  const MapLayout layout = make_map_layout(config, target);
  if (snapped) {
    // Every edge product must be exact in long double (raster.h bit budget: < 2^62).
    const int p_bits = layout.logarithmic ? layout.p_fraction_bits
                                          : int(std::ceil(std::log2(double(target.height)))) +
                                                config.subtexel_bits;
    const int product_bits =
        int(std::ceil(std::log2(double(target.width)))) + config.subtexel_bits + p_bits + 4;
    if (product_bits > std::numeric_limits<long double>::digits) {
      throw InputError("reference: edge products need " + std::to_string(product_bits) +
                       " bits, long double holds " +
                       std::to_string(std::numeric_limits<long double>::digits));
    }
  }
  DepthMap map;
  map.width = target.width;
  map.height = target.height;
  map.depth_bits = config.depth_bits;
  map.texels.assign(size_t(map.width) * size_t(map.height), map.max_value());

  // Rows: exact inverse warp per texel row (Fig. 8: p.y = d0 exp(d1 t) + d2, Eq. 82).
  std::vector<double> row_p(static_cast<size_t>(target.height));
  std::vector<int64_t> rows(static_cast<size_t>(target.height));
  for (int j = 0; j < target.height; ++j) {
    const double t = (double(j) + 0.5) / double(target.height);
    if (layout.logarithmic) {
      row_p[size_t(j)] = exact_inverse_warp(target.warp, t);
      rows[size_t(j)] = std::llround(row_p[size_t(j)] * layout.p_scale);
    } else {
      row_p[size_t(j)] = t;
      rows[size_t(j)] = (int64_t(j) << config.subtexel_bits) + layout.s_half;
    }
  }

  ClipperCounts counts;
  ScreenVertex polygon[kMaxClippedVertices];
  for (const ClipTriangle& triangle : triangles) {
    const int count = clip_triangle(triangle, config.clip_w_epsilon, polygon, counts);
    if (count == 0) continue;
    if (snapped) {
      rasterize_snapped(layout, rows, make_depth_bias(config), polygon, count, map);
    } else {
      rasterize_unsnapped(target, row_p, polygon, count, map);
    }
  }
  return map;
}

}  // namespace logpsm::hw
