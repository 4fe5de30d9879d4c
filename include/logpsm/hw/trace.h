#pragma once
// What the rasterizer records for the depth-compression and memory models when tracing is on
// (ShadowMapRasterizer::set_tracing): the planes it set up, who wrote each texel, and the order
// in which bins touch depth tiles, with each touch's triangle and covered texels. Recording never
// changes the map or the counters.
#include "logpsm/hw/depth_plane.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace logpsm::hw {

// 64-bit words of one access's coverage mask in a depth tile of n x n texels (n = 4, 8, 16).
constexpr int access_coverage_words(int tile_size) {
  return std::max(1, tile_size * tile_size / 64);
}

// The traversal's per-bin access record (traversal.h, traverse_tile), in 32-bit words: the tile
// index, the writer id of the triangle (planes[id - 1]) and the coverage mask as
// 2 access_coverage_words(n) little-endian halves. raster.cpp unpacks the records into the
// parallel vectors of RasterTrace.
constexpr int access_record_words(int tile_size) {
  return 2 + 2 * access_coverage_words(tile_size);
}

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
  // Parallel to tile_accesses: the access's triangle as its writer id (planes[id - 1]); ids
  // increase in submission order across the passes of draw().
  std::vector<uint32_t> access_writers;
  // Parallel to tile_accesses, access_coverage_words(access_tile_size) words per access: the
  // texels of the tile the triangle covers, bit (j - tile row0) n + (i - tile col0) of the
  // mask (bit b in word b / 64).
  std::vector<uint64_t> access_coverage;
};

}  // namespace logpsm::hw
