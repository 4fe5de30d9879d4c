// raw: the tile as stored, depth_bits per texel; the baseline of every ratio.
#include "logpsm/hw/depth_compression.h"

namespace logpsm::hw {
namespace {

class RawCompressor final : public DepthCompressor {
 public:
  const char* name() const override { return "raw"; }
  EncodedTile encode(const DepthTile& tile) const override {
    EncodedTile e;
    e.bits = tile.raw_bits();
    e.payload.reserve(size_t(tile.width) * size_t(tile.height));
    for (int j = 0; j < tile.height; ++j) {
      for (int i = 0; i < tile.width; ++i) e.payload.push_back(tile.at(i, j));
    }
    return e;
  }
  void decode(const DepthTile& tile, const EncodedTile& e, uint32_t* out) const override {
    for (size_t k = 0; k < size_t(tile.width) * size_t(tile.height); ++k)
      out[k] = uint32_t(e.payload[k]);
  }
};

}  // namespace

std::unique_ptr<DepthCompressor> make_raw_compressor() {
  return std::make_unique<RawCompressor>();
}

}  // namespace logpsm::hw
