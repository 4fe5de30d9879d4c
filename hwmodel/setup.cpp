#include "hwmodel/setup.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace logpsm::hw {
namespace {

[[noreturn]] void invalid(const std::string& unit, const std::string& what) {
  throw std::invalid_argument(unit + ": " + what);
}

// std::llround without the libm call (setup runs per vertex): half away from zero; |x| >= 2^52
// is already an integer (x + 0.5 would round to even there).
inline int64_t round_half_away(double x) {
  constexpr double kIntegral = 4503599627370496.0;  // 2^52
  if (!(std::fabs(x) < kIntegral)) return int64_t(x);
  const int64_t t = int64_t(x);       // toward zero
  const double frac = x - double(t);  // exact below 2^52
  return t + (frac >= 0.5) - (frac <= -0.5);
}

// 2^e as a double for |e| <= 1022 (exact; instead of the ldexp call).
inline double power_of_two(int e) {
  return std::bit_cast<double>(uint64_t(1023 + e) << 52);
}

int ceil_log2(int value) {
  return int(std::bit_width(unsigned(value - 1)));
}

}  // namespace

bool uses_log_rows(const RasterConfig& config, const MapTarget& target) {
  return target.warp.logarithmic && std::fabs(target.warp.c1) >= config.linear_fallback_c1;
}

int max_p_fraction_bits(int width, int subtexel_bits) {
  return 63 - 5 - ceil_log2(width) - subtexel_bits;
}

int derive_p_fraction_bits(int subtexel_bits, int height, const Warp& warp) {
  // dp/dt = exp(t / c0) / (c0 c1) (derivative of Eq. 82) is smallest at t = 1, and by the mean
  // value theorem p_{j+1} - p_j >= (1 / height) min_t dp/dt.
  const double min_spacing = std::exp(1.0 / warp.c0) / (warp.c0 * warp.c1 * double(height));
  return int(std::ceil(double(subtexel_bits) + std::log2(1.0 / min_spacing)));
}

MapLayout make_map_layout(const RasterConfig& config, const MapTarget& target) {
  constexpr int kMaxSize = 1 << 15;
  if (target.width < 1 || target.width > kMaxSize) {
    invalid("raster",
            "MapTarget.width = " + std::to_string(target.width) + " must be in [1, 32768]");
  }
  if (target.height < 1 || target.height > kMaxSize) {
    invalid("raster",
            "MapTarget.height = " + std::to_string(target.height) + " must be in [1, 32768]");
  }
  // The hierarchy: powers of two, so that every level's blocks tile its parent exactly; a level
  // larger than its parent is its parent (the level is skipped).
  if (config.tile_size < 8 || config.tile_size > 128 ||
      !std::has_single_bit(unsigned(config.tile_size))) {
    invalid("binner", "RasterConfig.tile_size = " + std::to_string(config.tile_size) +
                          " texels must be a power of two in [8, 128]");
  }
  if (config.block_size < 2 || config.block_size > 128 ||
      !std::has_single_bit(unsigned(config.block_size))) {
    invalid("traversal", "RasterConfig.block_size = " + std::to_string(config.block_size) +
                             " texels must be a power of two in [2, 128]");
  }
  if (config.sub_block_size < 2 || config.sub_block_size > 128 ||
      !std::has_single_bit(unsigned(config.sub_block_size))) {
    invalid("traversal", "RasterConfig.sub_block_size = " + std::to_string(config.sub_block_size) +
                             " texels must be a power of two in [2, 128]");
  }
  if (config.subtexel_bits < 1 || config.subtexel_bits > 16) {
    invalid("setup", "RasterConfig.subtexel_bits = " + std::to_string(config.subtexel_bits) +
                         " must be in [1, 16]");
  }
  if (config.depth_bits < 8 || config.depth_bits > 32) {
    invalid("depth", "RasterConfig.depth_bits = " + std::to_string(config.depth_bits) +
                         " must be in [8, 32]");
  }
  if (config.threads < 0) {
    invalid("raster", "RasterConfig.threads = " + std::to_string(config.threads) +
                          " must be >= 0 (0 = TBB default)");
  }
  if (!(config.clip_w_epsilon > 0.0) || !std::isfinite(config.clip_w_epsilon)) {
    invalid("clipper", "RasterConfig.clip_w_epsilon must be finite and > 0");
  }
  if (!(config.linear_fallback_c1 >= 0.0)) {
    invalid("exp_unit", "RasterConfig.linear_fallback_c1 must be >= 0");
  }
  if (!(config.slope_bias >= 0.0 && config.slope_bias <= 64.0)) {
    invalid("depth", "RasterConfig.slope_bias must be in [0, 64]");
  }
  if (config.constant_bias < 0 || config.constant_bias > (1 << 20)) {
    invalid("depth", "RasterConfig.constant_bias = " + std::to_string(config.constant_bias) +
                         " LSBs must be in [0, 2^20]");
  }
  if (config.p_fraction_bits < 0) {
    invalid("setup", "RasterConfig.p_fraction_bits = " + std::to_string(config.p_fraction_bits) +
                         " must be >= 0 (0 = derive from the warp)");
  }
  const Warp& warp = target.warp;
  if (warp.logarithmic) {
    if (!(warp.c1 > -1.0 && warp.c1 < 0.0) || !(warp.c0 < 0.0) || !std::isfinite(warp.c0)) {
      invalid("exp_unit",
              "Warp: a logarithmic warp needs c0 < 0 and c1 in (-1, 0) (Eq. 75), got c0 = " +
                  std::to_string(warp.c0) + ", c1 = " + std::to_string(warp.c1));
    }
  }

  MapLayout layout;
  layout.width = target.width;
  layout.height = target.height;
  layout.tile_size = config.tile_size;
  layout.block_size = std::min(config.block_size, config.tile_size);
  layout.sub_block_size = std::min(config.sub_block_size, layout.block_size);
  layout.subtexel_bits = config.subtexel_bits;
  layout.s_one = int64_t{1} << config.subtexel_bits;
  layout.s_half = layout.s_one / 2;
  layout.s_scale = double(target.width) * double(layout.s_one);
  layout.depth_bits = config.depth_bits;
  layout.logarithmic = uses_log_rows(config, target);
  const int pb_max = max_p_fraction_bits(target.width, config.subtexel_bits);
  if (layout.logarithmic) {
    int pb = config.p_fraction_bits;
    if (pb == 0) {
      pb = std::min(derive_p_fraction_bits(config.subtexel_bits, target.height, warp), pb_max);
    } else if (pb > pb_max) {
      invalid("setup", "RasterConfig.p_fraction_bits = " + std::to_string(pb) +
                           " exceeds the int64 edge budget " + std::to_string(pb_max) +
                           " (58 - ceil(log2 width) - subtexel_bits)");
    }
    layout.p_fraction_bits = pb;
    layout.p_scale = std::ldexp(1.0, pb);
    layout.c0 = warp.c0;
    layout.c1 = warp.c1;
  } else {
    layout.p_fraction_bits = config.subtexel_bits;
    layout.p_scale = double(target.height) * double(layout.s_one);
  }
  // Bit budget (raster.h): log2(Sw) + log2(Pw) + 5 <= 63.
  const int p_bits =
      layout.logarithmic ? layout.p_fraction_bits : ceil_log2(target.height) + config.subtexel_bits;
  if (ceil_log2(target.width) + config.subtexel_bits + p_bits + 5 > 63) {
    invalid("setup", "map size and subtexel_bits exceed the int64 edge-function budget");
  }
  return layout;
}

std::vector<int64_t> row_spacings(const std::vector<int64_t>& rows) {
  std::vector<int64_t> out(rows.size(), 0);
  for (size_t j = 0; j < rows.size(); ++j) {
    const int64_t up = j + 1 < rows.size() ? rows[j + 1] - rows[j] : 0;
    const int64_t down = j > 0 ? rows[j] - rows[j - 1] : 0;
    out[j] = std::max(up, down);
  }
  return out;
}

DepthBias make_depth_bias(const RasterConfig& config) {
  const DepthFormat format(config.depth_bits >= 32 ? 0xFFFFFFFFu : (1u << config.depth_bits) - 1u);
  DepthBias bias;
  bias.factor_q8 = std::llround(config.slope_bias * 256.0);
  bias.constant = int64_t(config.constant_bias) << format.guard_bits;
  return bias;
}

SnappedVertex snap_vertex(const MapLayout& layout, const ScreenVertex& v) {
  const double s = std::clamp(v.s, kGuardBandMin, kGuardBandMax);
  const double p = std::clamp(v.p, kGuardBandMin, kGuardBandMax);
  return {round_half_away(s * layout.s_scale), round_half_away(p * layout.p_scale), v.z};
}

bool orient_counter_clockwise(SnappedVertex v[3]) {
  const int64_t area = doubled_area(v[0], v[1], v[2]);
  if (area == 0) return false;
  if (area < 0) std::swap(v[1], v[2]);
  return true;
}

DepthPlane make_depth_plane(const MapLayout& layout, const SnappedVertex v[3]) {
  // The depth unit's input range: vertex depths saturate at +-2^16 (setup.h).
  const auto zin = [](double z) { return std::clamp(z, -kDepthVertexLimit, kDepthVertexLimit); };
  const double z0 = zin(v[0].z), z1 = zin(v[1].z), z2 = zin(v[2].z);
  // Solve [dS1 dP1; dS2 dP2] [a; b] = [dz1; dz2] by Cramer's rule; det = twice the area
  // (an integer >= 1, so a and b are finite).
  const double dS1 = double(v[1].S - v[0].S), dP1 = double(v[1].P - v[0].P);
  const double dS2 = double(v[2].S - v[0].S), dP2 = double(v[2].P - v[0].P);
  const double dz1 = z1 - z0, dz2 = z2 - z0;
  const double det = double(doubled_area(v[0], v[1], v[2]));
  const DepthFormat format(layout.depth_bits >= 32 ? 0xFFFFFFFFu : (1u << layout.depth_bits) - 1u);
  const double z_scale =
      double(format.z_max >> format.guard_bits) * power_of_two(format.guard_bits);
  const double a = (dz1 * dP2 - dz2 * dP1) / det * z_scale;  // dZ/dS
  const double b = (dS1 * dz2 - dS2 * dz1) / det * z_scale;  // dZ/dP
  // Normalisation: the largest shift <= 62 with |a|, |b| 2^shift < 2^61.
  const double largest = std::max(std::fabs(a), std::fabs(b));
  int shift = 62;
  if (largest > 0.0) {  // ilogb from the exponent field (largest is finite and positive)
    const int exponent = int((std::bit_cast<uint64_t>(largest) >> 52) & 0x7FF) - 1023;
    shift = std::clamp(60 - exponent, 0, 62);
  }
  DepthPlane plane;
  plane.Z0 = round_half_away(z0 * z_scale);
  plane.QS = round_half_away(a * power_of_two(shift));
  plane.QP = round_half_away(b * power_of_two(shift));
  plane.shift = shift;
  plane.S0 = v[0].S;
  plane.P0 = v[0].P;
  const int sb = layout.subtexel_bits;
  plane.col_ref = int(v[0].S >> sb);  // floor; S in [-Sw, 2Sw] so the column fits in int
  const int64_t S_ref = (int64_t(plane.col_ref) << sb) + layout.s_half;
  const Int128 round = shift > 0 ? Int128(1) << (shift - 1) : 0;
  plane.RS = Int128(plane.QS) * Int128(S_ref - plane.S0) + round;
  plane.dZi = int64_t(((Int128(plane.QS) << sb) + round) >> shift);
  return plane;
}

SetupTriangle setup_triangle(const MapLayout& layout, const SnappedVertex v[3]) {
  SetupTriangle tri;
  for (int k = 0; k < 3; ++k) {
    const SnappedVertex& from = v[k];
    const SnappedVertex& to = v[(k + 1) % 3];
    const int64_t dS = to.S - from.S;
    const int64_t dP = to.P - from.P;
    // E_k = dS (P - P_k) - dP (S - S_k) = A S + B P + C; bias -1 for edges not owned.
    tri.A[k] = -dP;
    tri.B[k] = dS;
    tri.C[k] = dP * from.S - dS * from.P - (owns_edge(dS, dP) ? 0 : 1);
  }
  tri.S_min = std::min({v[0].S, v[1].S, v[2].S});
  tri.S_max = std::max({v[0].S, v[1].S, v[2].S});
  tri.P_min = std::min({v[0].P, v[1].P, v[2].P});
  tri.P_max = std::max({v[0].P, v[1].P, v[2].P});
  tri.depth = make_depth_plane(layout, v);
  // 32-bit stepping budget (traversal.cpp): |A_k| T <= 2^30 for every edge.
  const int64_t limit = (int64_t{1} << 30) / layout.tile_size;
  tri.steps32 =
      std::abs(tri.A[0]) <= limit && std::abs(tri.A[1]) <= limit && std::abs(tri.A[2]) <= limit;
  return tri;
}

}  // namespace logpsm::hw
