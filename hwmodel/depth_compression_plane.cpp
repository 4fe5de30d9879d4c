// One- and two-plane encoding. A tile whose texels were written by at most two triangles (the
// clear value counts as a constant plane) is stored as those planes plus, for two, a 1-bit
// selection mask per texel; decoding evaluates the planes per texel. Two models:
//
//   plane_sy (warp-aware): z(i, j) = q(base(Y[j]) + (i - col_ref) dZi), Y[j] = P_j from
//     the row table: the depth unit's own evaluation (depth_plane.h, DepthPlane), so every tile
//     written by <= 2 triangles reproduces exactly, linear or log.
//   plane_st (linear hardware): the plane must be planar in the tile's (i, j). In a log map
//     depth is planar in (s, p) but p = W^-1(t) is curved in t, so the best a (s, t) plane can do
//     is agree with the triangle on the tile's first and last rows (the secant in j):
//       Y_st(j) = Y[j0] + (Y[j1] - Y[j0]) (j - j0) / (j1 - j0).
//     In a linear map Y[j] = (j + 0.5) 2^sb is affine in j, Y_st = Y exactly (integers below
//     2^53) and the mode equals plane_sy; in a log map it fails wherever the curvature of the
//     warp across the tile moves the depth by half an LSB or more, which is the point of the
//     warp-aware mode.
// q is the depth unit's fixed-point quantizer (depth_plane.h, DepthFormat). The encoder verifies
// every texel.
#include "logpsm/hw/depth_compression.h"

#include <cmath>

namespace logpsm::hw {
namespace {

class PlaneCompressor final : public DepthCompressor {
 public:
  explicit PlaneCompressor(bool warp_aware) : warp_aware_(warp_aware) {}
  const char* name() const override { return warp_aware_ ? "plane_sy" : "plane_st"; }

  EncodedTile encode(const DepthTile& tile) const override {
    EncodedTile e;
    e.bits = tile.raw_bits();
    if (tile.writer == nullptr) return e;
    // Distinct writers, at most two.
    int64_t ids[2] = {-1, -1};
    int distinct = 0;
    for (int j = 0; j < tile.height; ++j) {
      for (int i = 0; i < tile.width; ++i) {
        const int64_t w =
            tile.writer[size_t(tile.y0 + j) * size_t(tile.stride) + size_t(tile.x0 + i)];
        if (w == ids[0] || w == ids[1]) continue;
        if (distinct == 2) return e;
        ids[distinct++] = w;
      }
    }
    e.payload = {ids[0], ids[1]};
    std::vector<uint32_t> check(size_t(tile.width) * size_t(tile.height));
    decode(tile, e, check.data());
    for (int j = 0; j < tile.height; ++j) {
      for (int i = 0; i < tile.width; ++i) {
        if (check[size_t(j) * size_t(tile.width) + size_t(i)] != tile.at(i, j)) {
          e.payload.clear();
          return e;
        }
      }
    }
    e.compressed = true;
    e.bits =
        distinct == 1 ? kPlaneBits : 2 * kPlaneBits + uint64_t(tile.width) * uint64_t(tile.height);
    return e;
  }

  void decode(const DepthTile& tile, const EncodedTile& e, uint32_t* out) const override {
    const int j0 = tile.y0, j1 = tile.y0 + tile.height - 1;
    const double Y0 = double(tile.rows[j0]), Y1 = double(tile.rows[j1]);
    const DepthFormat format(uint32_t(tile.depth_max));
    for (int j = 0; j < tile.height; ++j) {
      const int row = tile.y0 + j;
      // The row position the plane is evaluated at (see the file comment).
      const double Y = warp_aware_ || j1 == j0
                           ? double(tile.rows[row])
                           : Y0 + (Y1 - Y0) * double(row - j0) / double(j1 - j0);
      for (int i = 0; i < tile.width; ++i) {
        const size_t index = size_t(row) * size_t(tile.stride) + size_t(tile.x0 + i);
        // The selection mask: which of the two planes (payload order) this texel uses.
        const int64_t id =
            tile.writer[index] == uint32_t(e.payload[0]) ? e.payload[0] : e.payload[1];
        uint32_t z;
        if (id == 0) {
          z = tile.clear_value;
        } else {
          const DepthPlane& plane = tile.planes[size_t(id - 1)];
          // plane_sy: exactly the depth unit's row_base; plane_st: the same form at Y_st
          // (rounded to the P grid, whose unit is far below a row).
          const int64_t base =
              warp_aware_ ? plane.row_base(tile.rows[row]) : plane.row_base(std::llround(Y));
          z = format.quantize(plane.at(base, tile.x0 + i));
        }
        out[size_t(j) * size_t(tile.width) + size_t(i)] = z;
      }
    }
  }

 private:
  bool warp_aware_;
};

}  // namespace

std::unique_ptr<DepthCompressor> make_plane_compressor(bool warp_aware) {
  return std::make_unique<PlaneCompressor>(warp_aware);
}

}  // namespace logpsm::hw
