#include "hwmodel/memory_model.h"

#include <bit>
#include <cmath>
#include <list>
#include <stdexcept>
#include <unordered_map>

namespace logpsm::hw {

DepthTrafficReport simulate_depth_traffic(const RasterTrace& trace,
                                          std::span<const uint32_t> tile_bytes,
                                          const MemoryConfig& config) {
  const int n = trace.access_tile_size;
  const uint64_t raw_tile_bytes = uint64_t(n) * uint64_t(n) * 4;
  const size_t tiles = size_t(trace.tiles_x) * size_t(trace.tiles_y);
  if (tile_bytes.size() != tiles) {
    throw std::invalid_argument("memory model: tile_bytes has " +
                                std::to_string(tile_bytes.size()) + " entries, the trace " +
                                std::to_string(tiles) + " tiles");
  }
  const uint64_t capacity = std::max<uint64_t>(1, config.tile_cache_bytes / raw_tile_bytes);
  DepthTrafficReport r;
  // Bytes of each tile as stored in DRAM; fast clear leaves tiles in the cleared state (none).
  std::vector<uint64_t> stored(tiles, config.fast_clear ? 0 : raw_tile_bytes);
  std::vector<uint8_t> in_dram(tiles, config.fast_clear ? 0 : 1);
  if (!config.fast_clear) r.clear_bytes = raw_tile_bytes * tiles;

  // LRU: most recent at the front; every cached tile is dirty (see the header).
  std::list<uint32_t> lru;
  std::unordered_map<uint32_t, std::list<uint32_t>::iterator> where;
  where.reserve(size_t(std::min<uint64_t>(capacity, tiles)) * 2);
  const auto write_back = [&](uint32_t tile) {
    ++r.write_backs;
    r.write_bytes += tile_bytes[tile];
    stored[tile] = tile_bytes[tile];
    in_dram[tile] = 1;
  };
  for (const uint32_t tile : trace.tile_accesses) {
    ++r.tile_accesses;
    const auto it = where.find(tile);
    if (it != where.end()) {
      ++r.hits;
      lru.splice(lru.begin(), lru, it->second);
      continue;
    }
    ++r.misses;
    if (in_dram[tile]) {
      r.read_bytes += stored[tile];
    } else {
      ++r.fills_from_clear;
    }
    if (lru.size() == capacity) {
      const uint32_t victim = lru.back();
      lru.pop_back();
      where.erase(victim);
      write_back(victim);
    }
    lru.push_front(tile);
    where[tile] = lru.begin();
  }
  for (const uint32_t tile : lru) write_back(tile);  // end of frame: flush
  return r;
}

TextureCacheModel::TextureCacheModel(const MemoryConfig& config, std::span<const int> map_widths)
    : ways_(config.texture_cache_ways), line_bytes_(config.texture_line_bytes) {
  block_ = int(std::lround(std::sqrt(double(line_bytes_) / 4.0)));
  if (block_ * block_ * 4 != line_bytes_ || ways_ < 1) {
    throw std::invalid_argument("texture cache: line bytes must be 4 b^2 and ways >= 1");
  }
  sets_ =
      std::max<uint64_t>(1, config.texture_cache_bytes / (uint64_t(line_bytes_) * uint64_t(ways_)));
  // Partitions get disjoint line ranges; a map's rows of lines are lines_x wide. The height is
  // not needed: line indices only have to be distinct per (partition, row, column).
  uint64_t base = 0;
  for (const int width : map_widths) {
    line_base_.push_back(base);
    lines_x_.push_back((width + block_ - 1) / block_);
    base += uint64_t(1) << 40;  // room for any map (<= 2^15 x 2^15 texels)
  }
  tags_.assign(sets_ * uint64_t(ways_), UINT64_MAX);
  last_use_.assign(tags_.size(), 0);
}

void TextureCacheModel::fetch(const TexelFetch& f) {
  if (f.partition >= line_base_.size()) throw std::invalid_argument("texture cache: partition");
  ++report_.fetches;
  ++clock_;
  const uint64_t line = line_base_[f.partition] +
                        uint64_t(f.j / block_) * uint64_t(lines_x_[f.partition]) +
                        uint64_t(f.i / block_);
  // Spread partitions and rows over the sets (a multiplicative hash of the line index).
  const uint64_t set = (line * 0x9E3779B97F4A7C15ull >> 20) % sets_;
  uint64_t* tags = &tags_[set * uint64_t(ways_)];
  uint64_t* use = &last_use_[set * uint64_t(ways_)];
  int victim = 0;
  for (int w = 0; w < ways_; ++w) {
    if (tags[w] == line) {
      ++report_.hits;
      use[w] = clock_;
      return;
    }
    if (use[w] < use[victim]) victim = w;
  }
  ++report_.misses;
  report_.dram_bytes += uint64_t(line_bytes_);
  tags[victim] = line;
  use[victim] = clock_;
}

StorageReport map_storage(int width, int height, int tile_size,
                          std::span<const uint32_t> tile_bytes) {
  StorageReport s;
  s.raw_bytes = uint64_t(width) * uint64_t(height) * 4;
  const uint64_t tiles = uint64_t((width + tile_size - 1) / tile_size) *
                         uint64_t((height + tile_size - 1) / tile_size);
  s.metadata_bytes = (tiles * 4 + 7) / 8;
  for (const uint32_t b : tile_bytes) s.compressed_bytes += b;
  return s;
}

}  // namespace logpsm::hw
