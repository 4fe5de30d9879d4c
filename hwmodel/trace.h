#pragma once
// What the rasterizer records for the depth-compression and memory models when tracing is on
// (ShadowMapRasterizer::set_tracing): the planes it set up, who wrote each texel, and the order
// in which bins touch depth tiles. Recording never changes the map or the counters.
#include "hwmodel/setup.h"

#include <cstdint>
#include <vector>

namespace logpsm::hw {

struct RasterTrace {
  int access_tile_size = 8;  // depth tiles of the access stream, texels per side
  int tiles_x = 0, tiles_y = 0;
  // Depth planes of the triangles that reached traversal, in submission order: writer n > 0
  // refers to planes[n - 1].
  std::vector<DepthPlane> planes;
  // Per texel (row-major): the plane whose depth is stored, 0 for the clear value.
  std::vector<uint32_t> writer;
  // Depth-tile indices (ty tiles_x + tx) in the order the depth unit first touches them per
  // (triangle, bin): bins in row-major order, a bin's triangles in submission order, and each
  // pass of draw() after the previous one. A tile appears once per triangle that covers one of
  // its texels (covered = passed the coverage test, whatever the depth test says).
  std::vector<uint32_t> tile_accesses;
};

}  // namespace logpsm::hw
