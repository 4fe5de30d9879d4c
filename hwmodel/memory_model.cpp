#include "logpsm/hw/memory_model.h"
#include "logpsm/core/error.h"

#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/raster.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace logpsm::hw {

void DepthTrafficReport::add(const DepthTrafficReport& o) {
  traced_accesses += o.traced_accesses;
  tile_accesses += o.tile_accesses;
  hits += o.hits;
  misses += o.misses;
  fills_from_clear += o.fills_from_clear;
  write_backs += o.write_backs;
  clean_evictions += o.clean_evictions;
  clear_bytes += o.clear_bytes;
  read_bytes += o.read_bytes;
  write_bytes += o.write_bytes;
  texels += o.texels;
  covered_texels += o.covered_texels;
  texels_covered += o.texels_covered;
  depth_tests += o.depth_tests;
  depth_passes += o.depth_passes;
  hiz_culled_accesses += o.hiz_culled_accesses;
  hiz_culled_tests += o.hiz_culled_tests;
  hiz_accepted_accesses += o.hiz_accepted_accesses;
  hiz_saved_bytes += o.hiz_saved_bytes;
}

DepthReplayInputs depth_replay_inputs(const ShadowMapRasterizer& raster,
                                      const RasterConfig& config) {
  DepthReplayInputs in;
  const DepthMap& map = raster.depth();
  in.width = map.width;
  in.height = map.height;
  in.rows = raster.row_positions();
  in.bias = make_depth_bias(config);
  in.max_value = map.max_value();
  in.depth_bits = map.depth_bits;
  return in;
}

namespace {

std::vector<size_t> immediate_order(const RasterTrace& trace) {
  std::vector<size_t> order(trace.tile_accesses.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  // Submission order (writer ids increase with it), then raster order of the tiles (row-major
  // tile indices); stable, so equal keys keep the trace's order.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const uint32_t wa = trace.access_writers[a], wb = trace.access_writers[b];
    if (wa != wb) return wa < wb;
    return trace.tile_accesses[a] < trace.tile_accesses[b];
  });
  return order;
}

// Fully associative LRU over tile indices as an intrusive list (arrays indexed by tile).
class TileCache {
 public:
  TileCache(size_t tiles, uint64_t capacity)
      : capacity_(capacity),
        prev_(tiles, kNone),
        next_(tiles, kNone),
        cached_(tiles, 0),
        dirty_(tiles, 0) {}
  bool contains(uint32_t tile) const { return cached_[tile] != 0; }
  bool full() const { return size_ >= capacity_; }
  uint32_t least_recent() const { return tail_; }
  bool dirty(uint32_t tile) const { return dirty_[tile] != 0; }
  void mark_dirty(uint32_t tile) { dirty_[tile] = 1; }
  void touch(uint32_t tile) {  // to the front (inserting it if absent)
    if (cached_[tile]) {
      unlink(tile);
    } else {
      cached_[tile] = 1;
      ++size_;
    }
    prev_[tile] = kNone;
    next_[tile] = head_;
    if (head_ != kNone) prev_[head_] = tile;
    head_ = tile;
    if (tail_ == kNone) tail_ = tile;
  }
  void evict(uint32_t tile) {
    unlink(tile);
    cached_[tile] = 0;
    dirty_[tile] = 0;
    --size_;
  }
  template <class F>
  void for_each(F&& f) const {  // most recent first
    for (uint32_t t = head_; t != kNone; t = next_[t]) f(t);
  }

 private:
  static constexpr uint32_t kNone = UINT32_MAX;
  void unlink(uint32_t tile) {
    if (prev_[tile] != kNone) {
      next_[prev_[tile]] = next_[tile];
    } else {
      head_ = next_[tile];
    }
    if (next_[tile] != kNone) {
      prev_[next_[tile]] = prev_[tile];
    } else {
      tail_ = prev_[tile];
    }
  }
  uint64_t capacity_;
  uint64_t size_ = 0;
  uint32_t head_ = kNone, tail_ = kNone;
  std::vector<uint32_t> prev_, next_;
  std::vector<uint8_t> cached_, dirty_;
};

struct CoveredTexel {
  int i = 0, j = 0;
  uint32_t z = 0;
  int hiz_slot = 0;  // the Hi-Z tile among the access's (0 when hiz tiles >= depth tiles)
};

DepthTrafficReport replay(const RasterTrace& trace, const DepthReplayInputs& depth,
                          const CompressionConfig& compression, const MemoryConfig& config,
                          bool hiz_enabled, std::vector<uint32_t>* final_depth) {
  const int n = trace.access_tile_size;
  const int words = access_coverage_words(n);
  const size_t accesses = trace.tile_accesses.size();
  const size_t tiles = size_t(trace.tiles_x) * size_t(trace.tiles_y);
  if (n < 1 || n > 16 || (n & (n - 1)) != 0 || trace.access_writers.size() != accesses ||
      trace.access_coverage.size() != accesses * size_t(words) ||
      trace.tiles_x != (depth.width + n - 1) / n || trace.tiles_y != (depth.height + n - 1) / n ||
      depth.rows.size() < size_t(depth.height)) {
    throw InputError(
        "memory model: the trace's accesses, writers, coverage and tiles do not match each other "
        "or the map");
  }
  const uint64_t raw_tile_bytes = uint64_t(n) * uint64_t(n) * 4;
  const uint64_t capacity = std::max<uint64_t>(1, config.tile_cache_bytes / raw_tile_bytes);
  const size_t width = size_t(depth.width);
  const DepthFormat format(depth.max_value);
  const std::vector<int64_t> spacing = row_spacings(depth.rows);

  DepthTrafficReport r;
  r.order = config.replay;
  r.texels = width * size_t(depth.height);
  // The replayed map and its writers (for the plane modes of the write-back compressor).
  std::vector<uint32_t> map(r.texels, depth.max_value), writer(r.texels, 0);
  std::vector<uint8_t> covered(r.texels, 0);
  // Bytes of each tile as stored in DRAM; fast clear leaves tiles in the cleared state (none).
  std::vector<uint64_t> stored(tiles, config.fast_clear ? 0 : raw_tile_bytes);
  std::vector<uint8_t> in_dram(tiles, config.fast_clear ? 0 : 1);
  if (!config.fast_clear) r.clear_bytes = raw_tile_bytes * tiles;

  // Hi-Z tiles of h texels; the access's Hi-Z tiles are slots of a (n / h)^2 grid when h < n.
  const int h = config.hiz.tile_size;
  const int hiz_x = (depth.width + h - 1) / h, hiz_y = (depth.height + h - 1) / h;
  const int per_side = hiz_enabled && h < n ? n / h : 1;
  std::vector<uint32_t> hiz_min, hiz_max;
  if (hiz_enabled) {
    if (h < 1 || (h & (h - 1)) != 0) throw InputError("memory model: hiz tile size");
    hiz_min.assign(size_t(hiz_x) * size_t(hiz_y), depth.max_value);
    hiz_max = hiz_min;
  }
  const auto hiz_index = [&](int i, int j) {
    return size_t(j / h) * size_t(hiz_x) + size_t(i / h);
  };

  DepthTile tile_view;
  tile_view.depth = map.data();
  tile_view.writer = writer.data();
  tile_view.stride = depth.width;
  tile_view.planes = trace.planes;
  tile_view.rows = depth.rows.data();
  tile_view.clear_value = depth.max_value;
  tile_view.depth_max = double(depth.max_value);
  tile_view.depth_bits = depth.depth_bits;
  const StoredTileSizer sizer(compression.compressor, config.burst_bytes);
  const auto write_back = [&](uint32_t tile) {
    tile_view.x0 = int(tile % uint32_t(trace.tiles_x)) * n;
    tile_view.y0 = int(tile / uint32_t(trace.tiles_x)) * n;
    tile_view.width = std::min(n, depth.width - tile_view.x0);
    tile_view.height = std::min(n, depth.height - tile_view.y0);
    const uint32_t bytes = sizer.bytes(tile_view);
    ++r.write_backs;
    r.write_bytes += bytes;
    stored[tile] = bytes;
    in_dram[tile] = 1;
  };
  TileCache cache(tiles, capacity);

  // One access of the tile cache: a hit, or a miss that reads the tile's stored bytes and, when
  // the cache is full, evicts the least recent tile (written back if dirty).
  const auto access_cache = [&](uint32_t tile) {
    ++r.tile_accesses;
    if (cache.contains(tile)) {
      ++r.hits;
    } else {
      ++r.misses;
      if (in_dram[tile]) {
        r.read_bytes += stored[tile];
      } else {
        ++r.fills_from_clear;
      }
      if (cache.full()) {
        const uint32_t victim = cache.least_recent();
        if (cache.dirty(victim)) {
          write_back(victim);
        } else {
          ++r.clean_evictions;
        }
        cache.evict(victim);
      }
    }
    cache.touch(tile);
  };
  std::vector<size_t> order;
  if (config.replay == ReplayOrder::immediate) order = immediate_order(trace);
  std::vector<CoveredTexel> texels;
  texels.reserve(size_t(n) * size_t(n));
  std::vector<uint64_t> mask(static_cast<size_t>(words));
  std::vector<uint32_t> slot_min(size_t(per_side) * size_t(per_side));
  std::vector<uint8_t> slot_culled(slot_min.size());
  std::vector<size_t> slot_tile(slot_min.size(), 0);  // the Hi-Z tile of each slot
  for (size_t k = 0; k < accesses;) {
    // One step: an access, or in immediate order all consecutive ones of a (writer, tile).
    const size_t first = order.empty() ? k : order[k];
    const uint32_t tile = trace.tile_accesses[first], id = trace.access_writers[first];
    std::fill(mask.begin(), mask.end(), 0);
    size_t next = k;
    do {
      const size_t a = order.empty() ? next : order[next];
      for (int w = 0; w < words; ++w)
        mask[size_t(w)] |= trace.access_coverage[a * size_t(words) + size_t(w)];
      ++next;
    } while (!order.empty() && next < accesses && trace.tile_accesses[order[next]] == tile &&
             trace.access_writers[order[next]] == id);
    r.traced_accesses += next - k;
    k = next;
    if (tile >= tiles || id == 0 || id > trace.planes.size()) {
      throw InputError("memory model: an access names a tile or plane the trace lacks");
    }
    // The covered texels' depths: the depth unit's evaluation (see DepthReplayInputs).
    const DepthPlane& plane = trace.planes[id - 1];
    const int col0 = int(tile % uint32_t(trace.tiles_x)) * n;
    const int row0 = int(tile / uint32_t(trace.tiles_x)) * n;
    // Calls f(i, j, z, slot) for each covered texel, row by row.
    const auto for_each_covered = [&](auto&& f) {
      const uint64_t row_mask = (uint64_t{1} << n) - 1;  // n <= 16
      for (int y = 0; y < n; ++y) {
        const int j = row0 + y;
        // Bit y n + x is texel (x, y) (trace.h); n divides 64, so a row lies in one word.
        const int b = y * n;
        const uint64_t row_bits = (mask[size_t(b / 64)] >> (b % 64)) & row_mask;
        if (row_bits == 0) continue;
        if (j >= depth.height) {
          throw InputError("memory model: coverage outside the map");
        }
        int64_t base = plane.row_base(depth.rows[size_t(j)]);
        if (depth.bias.enabled()) {
          base =
              int64_t(uint64_t(base) + uint64_t(depth_bias(plane, spacing[size_t(j)], depth.bias)));
        }
        for (uint64_t bits = row_bits; bits != 0; bits &= bits - 1) {
          const int x = std::countr_zero(bits);
          const int i = col0 + x;
          if (i >= depth.width) {
            throw InputError("memory model: coverage outside the map");
          }
          const int slot = per_side > 1 ? (y / h) * per_side + x / h : 0;
          f(i, j, format.quantize(plane.at(base, i)), slot);
        }
      }
    };
    // The depth tests (LESS) and writes of one covered texel.
    const auto test = [&](int i, int j, uint32_t z) {
      const size_t at = size_t(j) * width + size_t(i);
      if (!(z < map[at])) return;
      const uint32_t old = map[at];
      map[at] = z;
      writer[at] = id;
      ++r.depth_passes;
      cache.mark_dirty(tile);
      if (hiz_enabled) {
        const size_t ht = hiz_index(i, j);
        hiz_min[ht] = std::min(hiz_min[ht], z);
        if (old == hiz_max[ht]) {  // the maximum may have dropped: recompute it from the tile
          const int x0 = (i / h) * h, y0 = (j / h) * h;
          uint32_t m = 0;
          for (int y = y0; y < std::min(y0 + h, depth.height); ++y) {
            for (int x = x0; x < std::min(x0 + h, depth.width); ++x) {
              m = std::max(m, map[size_t(y) * width + size_t(x)]);
            }
          }
          hiz_max[ht] = m;
        }
      }
    };
    if (!hiz_enabled) {
      // Without Hi-Z every covered texel is tested, so the cache access does not wait for the
      // depths, and each texel is tested as it is evaluated (the victim written back on a miss
      // is another tile, which these tests do not touch).
      uint64_t count = 0;
      for (int w = 0; w < words; ++w) count += uint64_t(std::popcount(mask[size_t(w)]));
      r.covered_texels += count;
      r.depth_tests += count;
      access_cache(tile);
      for_each_covered([&](int i, int j, uint32_t z, int) {
        covered[size_t(j) * width + size_t(i)] = 1;
        test(i, j, z);
      });
      continue;
    }
    texels.clear();
    for_each_covered([&](int i, int j, uint32_t z, int slot) {
      texels.push_back({i, j, z, slot});
    });
    r.covered_texels += texels.size();
    for (const CoveredTexel& t : texels) covered[size_t(t.j) * width + size_t(t.i)] = 1;
    // Hi-Z: per Hi-Z tile of the access, the least depth against the tile's maximum.
    uint64_t tests = texels.size();
    if (hiz_enabled && !texels.empty()) {
      std::fill(slot_min.begin(), slot_min.end(), UINT32_MAX);
      uint32_t access_max = 0;
      for (const CoveredTexel& t : texels) {
        slot_min[size_t(t.hiz_slot)] = std::min(slot_min[size_t(t.hiz_slot)], t.z);
        slot_tile[size_t(t.hiz_slot)] = hiz_index(t.i, t.j);
        access_max = std::max(access_max, t.z);
      }
      bool below_min = true;
      for (size_t s = 0; s < slot_min.size(); ++s) {
        slot_culled[s] = slot_min[s] != UINT32_MAX && slot_min[s] >= hiz_max[slot_tile[s]];
        if (slot_min[s] != UINT32_MAX) below_min &= access_max < hiz_min[slot_tile[s]];
      }
      tests = 0;
      for (const CoveredTexel& t : texels) tests += slot_culled[size_t(t.hiz_slot)] ? 0 : 1;
      r.hiz_culled_tests += texels.size() - tests;
      if (tests == texels.size() && below_min) ++r.hiz_accepted_accesses;
      if (tests == 0) {
        ++r.hiz_culled_accesses;
        continue;  // every test fails: no tile-cache access
      }
    }
    r.depth_tests += tests;
    access_cache(tile);
    for (const CoveredTexel& t : texels) {
      if (!slot_culled[size_t(t.hiz_slot)]) test(t.i, t.j, t.z);
    }
  }
  // End of frame: flush the dirty tiles.
  cache.for_each([&](uint32_t tile) {
    if (cache.dirty(tile)) write_back(tile);
  });
  for (const uint8_t c : covered) r.texels_covered += c;
  if (final_depth != nullptr) *final_depth = std::move(map);
  return r;
}

}  // namespace

DepthTrafficReport simulate_depth_traffic(const RasterTrace& trace, const DepthReplayInputs& depth,
                                          const CompressionConfig& compression,
                                          const MemoryConfig& config,
                                          std::vector<uint32_t>* final_depth) {
  DepthTrafficReport r = replay(trace, depth, compression, config, config.hiz.enabled, final_depth);
  if (config.hiz.enabled) {
    const DepthTrafficReport without = replay(trace, depth, compression, config, false, nullptr);
    r.hiz_saved_bytes = int64_t(without.total_bytes()) - int64_t(r.total_bytes());
  }
  return r;
}

TextureCacheModel::TextureCacheModel(const MemoryConfig& config, std::span<const int> map_widths)
    : ways_(config.texture_cache_ways), line_bytes_(config.texture_line_bytes) {
  block_ = int(std::lround(std::sqrt(double(line_bytes_) / 4.0)));
  if (block_ * block_ * 4 != line_bytes_ || ways_ < 1) {
    throw InputError("texture cache: line bytes must be 4 b^2 and ways >= 1");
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
  if (f.partition >= line_base_.size()) throw InputError("texture cache: partition");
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
