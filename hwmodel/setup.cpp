#include "hwmodel/setup.h"
#include "logpsm/core/error.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace logpsm::hw {
namespace {

[[noreturn]] void invalid(const std::string& unit, const std::string& what) {
  throw InputError(unit + ": " + what);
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
  layout.p_unit = 1.0 / layout.p_scale;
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

}  // namespace logpsm::hw
