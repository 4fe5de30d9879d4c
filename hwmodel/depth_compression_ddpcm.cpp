// ddpcm: a DDPCM-style residual coder (differential DPCM as in DeRoo et al.'s patent and
// Hasselgren & Akenine-Moller, "Efficient Depth Buffer Compression", Graphics Hardware 2006).
// Second-order differences along j in every column, then along i in every row:
//   d[0] = z[0], d[1] = z[1] - z[0], d[k] = z[k] - 2 z[k-1] + z[k-2]  (k >= 2),
// leave the anchor z(0,0), two slopes at (1,0) and (0,1) and residuals elsewhere that are zero
// for an exact plane in (i, j) and in {-1, 0, 1}-ish for a plane rounded to integers. Encoding:
// anchor depth_bits + slopes 2 (depth_bits + 1) + a 5-bit width header + (n^2 - 3) residuals of
// the smallest signed width w holding them all (w = 0 when all are zero). Compressed when that
// is smaller than raw. A simplification of the hardware coders (which fix w = 2 and add a
// second plane's break point): the width adapts, so a warp's curvature shows as wider
// residuals rather than as a failure.
#include "logpsm/hw/depth_compression.h"

#include <algorithm>
#include <bit>
#include <cstdlib>

namespace logpsm::hw {
namespace {

// In place on n values with stride: forward and inverse second-order differencing.
void difference(int64_t* v, int n, int stride) {
  for (int k = n - 1; k >= 2; --k) v[k * stride] -= 2 * v[(k - 1) * stride] - v[(k - 2) * stride];
  if (n >= 2) v[stride] -= v[0];
}
void integrate(int64_t* v, int n, int stride) {
  if (n >= 2) v[stride] += v[0];
  for (int k = 2; k < n; ++k) v[k * stride] += 2 * v[(k - 1) * stride] - v[(k - 2) * stride];
}

// Bits of the smallest two's-complement width holding v (0 for v = 0).
int signed_width(int64_t v) {
  if (v == 0) return 0;
  const uint64_t magnitude = v < 0 ? uint64_t(-(v + 1)) : uint64_t(v);
  return int(std::bit_width(magnitude)) + 1;
}

class DdpcmCompressor final : public DepthCompressor {
 public:
  const char* name() const override { return "ddpcm"; }
  EncodedTile encode(const DepthTile& tile) const override {
    const int w = tile.width, h = tile.height;
    EncodedTile e;
    e.payload.resize(size_t(w) * size_t(h));
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) e.payload[size_t(j) * size_t(w) + size_t(i)] = tile.at(i, j);
    }
    int64_t* v = e.payload.data();
    for (int i = 0; i < w; ++i) difference(v + i, h, w);                      // along j
    for (int j = 0; j < h; ++j) difference(v + size_t(j) * size_t(w), w, 1);  // along i
    int width = 0;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        if ((i == 0 && j == 0) || (i == 1 && j == 0) || (i == 0 && j == 1)) continue;
        width = std::max(width, signed_width(v[size_t(j) * size_t(w) + size_t(i)]));
      }
    }
    const uint64_t residuals = uint64_t(w) * uint64_t(h) - uint64_t(std::min(w * h, 3));
    const uint64_t bits = uint64_t(tile.depth_bits) + 2 * uint64_t(tile.depth_bits + 1) + 5 +
                          residuals * uint64_t(width);
    e.compressed = bits < tile.raw_bits();
    e.bits = e.compressed ? bits : tile.raw_bits();
    return e;
  }
  void decode(const DepthTile& tile, const EncodedTile& e, uint32_t* out) const override {
    const int w = tile.width, h = tile.height;
    std::vector<int64_t> v = e.payload;
    for (int j = 0; j < h; ++j) integrate(v.data() + size_t(j) * size_t(w), w, 1);
    for (int i = 0; i < w; ++i) integrate(v.data() + i, h, w);
    for (size_t k = 0; k < v.size(); ++k) out[k] = uint32_t(v[k]);
  }
};

}  // namespace

std::unique_ptr<DepthCompressor> make_ddpcm_compressor() {
  return std::make_unique<DdpcmCompressor>();
}

}  // namespace logpsm::hw
