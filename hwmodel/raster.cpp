// ShadowMapRasterizer: orchestrates clipper -> setup -> binner -> traversal; the exp unit builds
// the row table once per frame (clear()). See raster.h for the model.
#include "logpsm/hw/raster.h"
#include "logpsm/core/error.h"

#include "hwmodel/binner.h"
#include "hwmodel/clipper.h"
#include "hwmodel/huge_pages.h"
#include "hwmodel/setup.h"
#include "hwmodel/setup_lanes.h"
#include "hwmodel/traversal.h"
#include "hwmodel/traversal_events.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/trace.h"

#include <tbb/blocked_range.h>

#include <tbb/combinable.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <cmath>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

namespace logpsm::hw {
namespace {

void check_access_tile_size(bool tracing, int access_tile_size) {
  if (tracing && (access_tile_size < 2 || access_tile_size > 128 ||
                  !std::has_single_bit(unsigned(access_tile_size)))) {
    throw InputError("raster: access_tile_size = " + std::to_string(access_tile_size) +
                     " texels must be a power of two in [2, 128]");
  }
}

// Input triangles per setup task: fixed, so the concatenated setup output (and hence every bin)
// is the same for any thread count.
constexpr size_t kSetupChunk = 4096;
// Tile entries per binning pass; a batch that would exceed it is flushed in submission order
// (depth results are unchanged; memory stays bounded and offsets fit in 32 bits).
constexpr uint64_t kMaxTileEntriesPerPass = uint64_t{1} << 24;

struct SetupCounts {
  uint64_t triangles_in = 0;
  uint64_t zero_area_dropped = 0;
  uint64_t triangles_set_up = 0;
  void add(const SetupCounts& o) {
    triangles_in += o.triangles_in;
    zero_area_dropped += o.zero_area_dropped;
    triangles_set_up += o.triangles_set_up;
  }
};

struct ExpCounts {
  uint64_t row_lookups = 0;
  uint64_t tables_exact = 0, tables_table = 0, tables_table_lerp = 0;
  uint64_t linear_fallbacks = 0;
};

struct SetupChunk {
  // The clipper's output buffer, kept with the chunk: ScreenVertex has member initializers, and a
  // local array of 96 would be filled on every triangle.
  std::array<ScreenVertex, kMaxClippedVertices> polygon;
  SnappedLanes snapped;  // clip_and_snap8's output
  SetupLanes lanes;      // setup_lanes8's
  std::vector<SetupTriangle> triangles;
  uint64_t tile_entries = 0;  // bin entries the triangles will make
  ClipperCounts clip;
  SetupCounts setup;
  BinnerCounts bin;  // only triangles_without_texels
};

using Clock = std::chrono::steady_clock;
double seconds_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

Counter counter(const char* name, const char* unit, const char* description, uint64_t value) {
  return Counter{name, unit, description, value};
}

}  // namespace

uint32_t DepthMap::quantize(double z) const {
  return quantize_depth(z, double(max_value()));
}

struct ShadowMapRasterizer::Impl {
  RasterConfig config;
  MapTarget target;
  MapLayout layout;
  // Setup clips, snaps and sets up eight triangles at a time where it can (clipper.h,
  // clip_and_snap8; setup_lanes.h): with the widest kernel only, so that RasterConfig::kernel =
  // baseline or avx2 runs (and times) the scalar setup.
  bool clip_lanes = false;
  // The functional traversal's bins (binner.h, functional_bin_size): the traced draws, those that
  // count coverage and those that walk the hierarchy for its counters bin at the model's tiles,
  // the others at these.
  BinSize functional_bins;
  std::unique_ptr<ExpUnit> exp_unit;  // log maps only
  std::vector<int64_t> rows;          // P_j
  // rows and eight copies of the last one: the traversal loads the row positions of eight rows
  // at a time (lanes past a rectangle's last row are computed and dropped).
  std::vector<int64_t> traversal_rows;
  std::vector<int64_t> spacing;  // dY_j (slope-scaled bias)
  DepthBias bias;
  DepthMap depth;
  bool count_coverage = false;
  std::vector<uint32_t> coverage;
  bool tracing = false;
  int access_tile_size = 8;
  bool drawn = false;                               // draw() since the last clear()
  PageTable pages;                                  // sparse maps: the marked pages
  std::unique_ptr<RasterTrace> trace;               // when tracing
  std::vector<std::vector<uint32_t>> bin_accesses;  // scratch per bin, per pass
  std::unique_ptr<tbb::task_arena> arena;           // config.threads > 0

  // A fresh trace of the current map when tracing, none otherwise.
  void reset_trace() {
    trace.reset();
    if (!tracing) return;
    trace = std::make_unique<RasterTrace>();
    const int a = access_tile_size;
    trace->access_tile_size = a;
    trace->tiles_x = (layout.width + a - 1) / a;
    trace->tiles_y = (layout.height + a - 1) / a;
    trace->writer.assign(size_t(layout.width) * size_t(layout.height), 0);
  }

  ClipperCounts clip_counts;
  SetupCounts setup_counts;
  BinnerCounts bin_counts;
  TraversalCounts traversal_counts;
  ExpCounts exp_counts;
  RasterStageSeconds stage_seconds;

  std::vector<SetupChunk> chunks;  // scratch, reused between draws
  std::vector<SetupTriangle, HugePageAllocator<SetupTriangle>> pass_triangles;
  std::vector<TexelBox> pass_boxes;  // pass_triangles' texel boxes (binner.h, TexelBox)
  TileBins bins;

  template <class F>
  void run(F&& f) {
    if (arena) {
      arena->execute(std::forward<F>(f));
    } else {
      f();
    }
  }

  void build_rows() {
    rows.resize(size_t(layout.height));
    if (layout.logarithmic) {
      rows = build_log_row_positions(*exp_unit, target.warp, layout.height, layout.p_fraction_bits);
      exp_counts.row_lookups += uint64_t(layout.height);
      switch (exp_unit->mode()) {
        case ExpMode::exact:
          ++exp_counts.tables_exact;
          break;
        case ExpMode::table:
          ++exp_counts.tables_table;
          break;
        case ExpMode::table_lerp:
          ++exp_counts.tables_table_lerp;
          break;
      }
    } else {
      for (int j = 0; j < layout.height; ++j) {
        rows[size_t(j)] = (int64_t(j) << layout.subtexel_bits) + layout.s_half;  // (j + 0.5) 2^sb
      }
      if (target.warp.logarithmic) ++exp_counts.linear_fallbacks;
    }
    spacing = row_spacings(rows);
    traversal_rows = rows;
    traversal_rows.insert(traversal_rows.end(), kTraversalRowPadding, rows.back());
  }

  uint64_t tile_entries(const TexelBox& box) const {
    return hw::tile_entries(box, std::countr_zero(unsigned(layout.tile_size)));
  }

  // Clip, fan, snap, set up and box the triangles of one chunk. With `slots`, the set-up
  // triangles go straight to slots[0 .. kSetupChunk) (the unused rest marked empty: a texel box
  // with col1 < col0, which the binner skips) and the function returns false if there were more
  // (clipping fans); without, they go to chunk.triangles.
  bool setup_chunk(std::span<const ClipTriangle> input, SetupChunk& chunk,
                   SetupTriangle* slots = nullptr, TexelBox* slot_boxes = nullptr) const {
    chunk.triangles.clear();
    chunk.tile_entries = 0;
    size_t written = 0;
    unsigned inside = 0;  // lanes of the current group of kClipLanes done by clip_and_snap8
    // One set-up triangle (oriented, non-degenerate, with its texel box) into the next slot: false
    // when the slots are full.
    const auto emit = [&](const TexelBox& box, const auto& set_up) {
      if (box.empty()) {
        ++chunk.bin.triangles_without_texels;
        return true;
      }
      chunk.tile_entries += tile_entries(box);
      if (slots != nullptr && written == kSetupChunk) return false;
      // In place, in the next slot (setup.h, setup_triangle).
      SetupTriangle& tri = slots != nullptr ? slots[written] : chunk.triangles.emplace_back();
      set_up(tri);
      tri.col0 = box.col0;
      tri.col1 = box.col1;
      tri.row0 = box.row0;
      tri.row1 = box.row1;
      if (slots != nullptr) slot_boxes[written++] = box;
      return true;
    };
    for (size_t index = 0; index < input.size(); ++index) {
      const int lane = int(index % kClipLanes);
      if (lane == 0) {
        inside = clip_lanes && input.size() - index >= kClipLanes
                     ? clip_and_snap8(&input[index], config.clip_w_epsilon, layout, chunk.snapped,
                                      chunk.clip)
                     : 0;
        if (inside != 0) setup_lanes8(layout, rows, chunk.snapped, chunk.lanes);
      }
      if (inside >> lane & 1u) {  // set up in lanes (setup_lanes.h)
        ++chunk.setup.triangles_in;
        if (!(chunk.lanes.oriented >> lane & 1u)) {
          ++chunk.setup.zero_area_dropped;
          continue;
        }
        ++chunk.setup.triangles_set_up;
        const TexelBox box =
            chunk.lanes.box_found >> lane & 1u
                ? lane_texel_box(chunk.lanes, lane)
                : compute_texel_box(layout, rows, lane_vertex_box(chunk.lanes, lane));
        const bool fits = emit(
            box, [&](SetupTriangle& tri) { finish_setup_lane(layout, chunk.lanes, lane, tri); });
        if (!fits) return false;
        continue;
      }
      const int count =
          clip_triangle(input[index], config.clip_w_epsilon, chunk.polygon.data(), chunk.clip);
      if (count == 0) continue;
      const ScreenVertex* polygon = chunk.polygon.data();
      const SnappedVertex first = snap_vertex(layout, polygon[0]);
      SnappedVertex previous = snap_vertex(layout, polygon[1]);
      for (int k = 2; k < count; ++k) {
        const SnappedVertex current = snap_vertex(layout, polygon[k]);
        SnappedVertex v[3] = {first, previous, current};
        previous = current;
        ++chunk.setup.triangles_in;
        if (!orient_counter_clockwise(v)) {
          ++chunk.setup.zero_area_dropped;
          continue;
        }
        ++chunk.setup.triangles_set_up;
        const TexelBox box = compute_texel_box(layout, rows, vertex_box(v));
        if (!emit(box, [&](SetupTriangle& tri) { setup_triangle(layout, v, tri); })) return false;
      }
    }
    if (slots != nullptr) {
      for (; written < kSetupChunk; ++written) {
        slots[written].col0 = 0;
        slots[written].col1 = -1;
        slots[written].row0 = 0;
        slots[written].row1 = -1;
        slot_boxes[written] = TexelBox{};
      }
    }
    return true;
  }

  // boxes_ready: pass_boxes already holds the triangles' boxes (the in-place setup writes them).
  void bin_and_traverse(std::span<const SetupTriangle> triangles, bool boxes_ready = false) {
    if (triangles.empty()) return;
    const auto bin_start = Clock::now();
    if (!boxes_ready) {
      pass_boxes.resize(triangles.size());
      for (size_t k = 0; k < triangles.size(); ++k) pass_boxes[k] = texel_box(triangles[k]);
    }
    // Coverage and traces describe the model's tiles, and so do the counters of a walk of the
    // hierarchy; otherwise only the map and the texels covered and passed are observable, which
    // the larger functional bins give the same (binner.h). The hierarchy's counters then come
    // from its corner tests (traversal_events.h).
    const bool walks_hierarchy =
        config.count_events && config.counter_source == RasterConfig::CounterSource::walk;
    // A sparse map bins at the model's tiles, so that bins nest in pages (both powers of two,
    // pages at least a bin), and its binner and traversal skip the bins of unmarked pages.
    const bool sparse = pages.sparse();
    const bool functional = !walks_hierarchy && !count_coverage && !trace && !sparse;
    const BinSize bin = functional ? functional_bins : model_bins(layout);
    const std::span<const TexelBox> boxes(pass_boxes.data(), triangles.size());
    if (sparse) {
      BinnerCounts dense;  // what a dense binner would count; the sparse one counts its own
      bin_triangles(layout, bin, boxes, bins, dense);
      count_bins_in_pages(layout, pages, boxes, bins, bin_counts);
    } else {
      bin_triangles(layout, bin, boxes, bins, bin_counts);
    }
    const auto traverse_start = Clock::now();
    stage_seconds.binning += seconds_between(bin_start, traverse_start);
    TraversalTarget traversal_target;
    traversal_target.depth = depth.texels.data();
    traversal_target.coverage = count_coverage ? coverage.data() : nullptr;
    traversal_target.depth_max = double(depth.max_value());
    traversal_target.count_events = config.count_events;
    traversal_target.walk_hierarchy = !functional;
    traversal_target.model_tile_size = layout.tile_size;
    traversal_target.bin = bin;
    traversal_target.kernel = config.kernel;
    traversal_target.bias = bias;
    traversal_target.row_spacing = spacing.data();
    const int tile_count = bins.tiles_x * bins.tiles_y;
    if (trace) {
      traversal_target.writer = trace->writer.data();
      traversal_target.writer_base = uint32_t(trace->planes.size());
      traversal_target.access_tile_shift = std::countr_zero(unsigned(trace->access_tile_size));
      traversal_target.access_tiles_x = trace->tiles_x;
      if (trace->planes.size() + triangles.size() > UINT32_MAX - 1) {
        throw std::length_error("raster: more than 2^32 - 2 traced triangles in one frame");
      }
      for (const SetupTriangle& tri : triangles) trace->planes.push_back(tri.depth);
      bin_accesses.resize(size_t(tile_count));
      for (auto& list : bin_accesses) list.clear();
    }
    tbb::combinable<TraversalCounts> per_thread;
    tbb::combinable<TraversalScratch> scratch;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tile_count), [&](const tbb::blocked_range<int>& r) {
          TraversalCounts local;
          TraversalScratch& local_scratch = scratch.local();
          // The next non-empty bin of this range is prefetched while the current one is
          // traversed (traversal.h, prefetch_bin).
          auto next_bin = [&](int from) {
            while (from != r.end() &&
                   (bins.offsets[size_t(from)] == bins.offsets[size_t(from) + 1] ||
                    (sparse && !bin_in_marked_page(layout, pages, bins, from)))) {
              ++from;
            }
            return from;
          };
          int t = next_bin(r.begin());
          if (t != r.end())
            prefetch_bin(layout, depth.texels.data(), bin, t % bins.tiles_x, t / bins.tiles_x);
          for (; t != r.end();) {
            const int following = next_bin(t + 1);
            if (following != r.end()) {
              prefetch_bin(layout, depth.texels.data(), bin, following % bins.tiles_x,
                           following / bins.tiles_x);
            }
            const uint32_t begin = bins.offsets[size_t(t)], end = bins.offsets[size_t(t) + 1];
            traverse_tile(layout, traversal_rows.data(), triangles,
                          std::span<const uint32_t>(bins.entries.data() + begin, end - begin),
                          t % bins.tiles_x, t / bins.tiles_x, traversal_target, local,
                          local_scratch, trace ? &bin_accesses[size_t(t)] : nullptr);
            t = following;
          }
          per_thread.local().add(local);
        });
    per_thread.combine_each([&](const TraversalCounts& c) { traversal_counts.add(c); });
    if (functional && config.count_events) {
      count_hierarchy(triangles);
      // (Functional bins can be the model's own: bin_triangles counted them then.)
      if (bin.width != layout.tile_size || bin.height != layout.tile_size) {
        count_nonempty_model_bins(layout, std::span(pass_boxes.data(), triangles.size()),
                                  bin_counts);
      }
    }
    stage_seconds.traversal += seconds_between(traverse_start, Clock::now());
    if (trace) {  // bins in row-major order, this pass after the previous ones
      const size_t record = size_t(access_record_words(trace->access_tile_size));
      const size_t words = size_t(access_coverage_words(trace->access_tile_size));
      for (const auto& list : bin_accesses) {
        for (size_t r = 0; r + record <= list.size(); r += record) {  // trace.h's record
          trace->tile_accesses.push_back(list[r]);
          trace->access_writers.push_back(list[r + 1]);
          for (size_t w = 0; w < words; ++w) {
            trace->access_coverage.push_back(uint64_t(list[r + 2 + 2 * w]) |
                                             uint64_t(list[r + 3 + 2 * w]) << 32);
          }
        }
      }
    }
  }

  // The hierarchy's counters of a functional draw: every (triangle, model tile) pair of the
  // triangles' texel boxes, as the binner at the model's tiles lists them, through the corner
  // tests of traversal_events.h. The counts are sums, so the pairs go in any order.
  void count_hierarchy(std::span<const SetupTriangle> triangles) {
    tbb::combinable<TraversalCounts> per_thread;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, triangles.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) {
                        TraversalCounts& counts = per_thread.local();
                        for (size_t k = r.begin(); k != r.end(); ++k) {
                          const TexelBox box = pass_boxes[k];
                          if (box.empty()) continue;
                          count_hierarchy_events(layout, traversal_rows.data(), triangles[k],
                                                 TexelRect{box.col0, box.col1, box.row0, box.row1},
                                                 counts);
                        }
                      });
    per_thread.combine_each([&](const TraversalCounts& c) { traversal_counts.add(c); });
  }

  void draw(std::span<const ClipTriangle> input) {
    if (input.empty()) return;
    const size_t chunk_count = (input.size() + kSetupChunk - 1) / kSetupChunk;
    if (chunks.size() < chunk_count) chunks.resize(chunk_count);
    run([&] {
      const auto setup_start = Clock::now();
      // Usually the set-up triangles are written in place, chunk c at slots c kSetupChunk ..: no
      // copy into one list afterwards. Not with tracing (the trace numbers the triangles that
      // reach traversal, so it wants no empty slots), and not if a chunk's clipped fans
      // overflow its slots (then the whole draw is set up again into per-chunk lists).
      const bool in_place = !trace && chunk_count * kSetupChunk < size_t{UINT32_MAX};
      bool fits = in_place;
      if (in_place && pass_triangles.size() < chunk_count * kSetupChunk) {
        pass_triangles.resize(chunk_count * kSetupChunk);
      }
      if (in_place && pass_boxes.size() < chunk_count * kSetupChunk) {
        pass_boxes.resize(chunk_count * kSetupChunk);
      }
      const auto set_up = [&](bool into_slots) {
        tbb::combinable<bool> overflow([] { return false; });
        tbb::parallel_for(size_t{0}, chunk_count, [&](size_t c) {
          SetupChunk& chunk = chunks[c];
          chunk.clip = {};
          chunk.setup = {};
          chunk.bin = {};
          const size_t begin = c * kSetupChunk, end = std::min(input.size(), begin + kSetupChunk);
          SetupTriangle* slots = into_slots ? pass_triangles.data() + begin : nullptr;
          TexelBox* slot_boxes = into_slots ? pass_boxes.data() + begin : nullptr;
          if (!setup_chunk(input.subspan(begin, end - begin), chunk, slots, slot_boxes)) {
            overflow.local() = true;
          }
        });
        return !overflow.combine([](bool a, bool b) { return a || b; });
      };
      if (in_place) fits = set_up(true);
      if (!fits) set_up(false);
      uint64_t total_entries = 0;
      for (size_t c = 0; c < chunk_count; ++c) {
        const SetupChunk& chunk = chunks[c];
        clip_counts.add(chunk.clip);
        setup_counts.add(chunk.setup);
        bin_counts.triangles_without_texels += chunk.bin.triangles_without_texels;
        total_entries += chunk.tile_entries;
      }
      if (fits && total_entries <= kMaxTileEntriesPerPass) {
        stage_seconds.setup += seconds_between(setup_start, Clock::now());
        bin_and_traverse(std::span(pass_triangles.data(), chunk_count * kSetupChunk), true);
        return;
      }
      if (fits) {  // too many entries for one pass: the per-chunk lists after all
        set_up(false);
      }
      if (total_entries <= kMaxTileEntriesPerPass) {
        // One pass: the chunks are concatenated in parallel.
        std::vector<size_t> offset(chunk_count + 1, 0);
        for (size_t c = 0; c < chunk_count; ++c) {
          offset[c + 1] = offset[c] + chunks[c].triangles.size();
        }
        pass_triangles.resize(offset[chunk_count]);
        tbb::parallel_for(size_t{0}, chunk_count, [&](size_t c) {
          std::copy(chunks[c].triangles.begin(), chunks[c].triangles.end(),
                    pass_triangles.begin() + std::ptrdiff_t(offset[c]));
        });
        stage_seconds.setup += seconds_between(setup_start, Clock::now());
        bin_and_traverse(pass_triangles);
        return;
      }
      stage_seconds.setup += seconds_between(setup_start, Clock::now());
      // Merge in chunk order and flush whenever the pass's tile entries would exceed the cap.
      pass_triangles.clear();
      uint64_t pass_entries = 0;
      for (size_t c = 0; c < chunk_count; ++c) {
        for (const SetupTriangle& tri : chunks[c].triangles) {
          const uint64_t entries = tile_entries(texel_box(tri));
          if (pass_entries + entries > kMaxTileEntriesPerPass && !pass_triangles.empty()) {
            bin_and_traverse(pass_triangles);
            pass_triangles.clear();
            pass_entries = 0;
          }
          pass_triangles.push_back(tri);
          pass_entries += entries;
        }
      }
      bin_and_traverse(pass_triangles);
    });
  }

  CounterGroup counters() const {
    CounterGroup root;
    root.name = "raster";
    CounterGroup clipper{"clipper", {}, {}};
    clipper.counters = {
        counter("triangles_in", "triangles", "triangles submitted to draw()",
                clip_counts.triangles_in),
        counter("triangles_clipped", "triangles",
                "triangles with a vertex outside the near plane or the guard band (cut)",
                clip_counts.triangles_clipped),
        counter("culled_behind_near", "triangles",
                "triangles entirely behind the near plane w = clip_w_epsilon",
                clip_counts.culled_behind_near),
        counter("culled_outside_guard_band", "triangles",
                "triangles entirely outside the guard band s, p in [-1, 2]",
                clip_counts.culled_outside_guard),
        counter("rejected_non_finite", "triangles", "triangles with a NaN or infinite coordinate",
                clip_counts.rejected_non_finite),
        counter("triangles_out", "triangles", "fan triangles of the clipped polygons",
                clip_counts.triangles_out)};
    CounterGroup setup{"setup", {}, {}};
    setup.counters = {
        counter("triangles_in", "triangles", "triangles received from the clipper",
                setup_counts.triangles_in),
        counter("zero_area_dropped", "triangles", "triangles with zero area after snapping",
                setup_counts.zero_area_dropped),
        counter("triangles_set_up", "triangles", "triangles with edge functions set up",
                setup_counts.triangles_set_up),
        // Every set-up triangle's texel box (binner.h, compute_texel_box; setup_lanes.h) starts
        // the row search of each end of its P box from the warp's logarithm: two per triangle of
        // a log map, whichever path computed the box.
        counter("forward_log_evaluations", "evaluations",
                "logarithms of the warp for the texel boxes (two per set-up triangle of a log map)",
                layout.logarithmic ? 2 * setup_counts.triangles_set_up : 0)};
    CounterGroup binner{"binner", {}, {}};
    binner.counters = {
        counter("triangles_without_texels", "triangles",
                "set-up triangles whose box contains no texel centre of the map",
                bin_counts.triangles_without_texels),
        counter("triangles_binned", "triangles", "triangles written to tile lists",
                bin_counts.triangles_binned),
        counter("tile_entries", "entries", "(triangle, tile) entries in the tile lists",
                bin_counts.tile_entries),
        counter("entry_rows", "rows",
                "rows of the tile entries' texel rectangles (edge values evaluated per row)",
                bin_counts.entry_rows),
        counter("nonempty_bins", "bins",
                "bins with at least one entry, per pass (model bins only, else 0)",
                bin_counts.nonempty_bins),
        counter("nonempty_bin_rows", "rows",
                "map rows of the non-empty bins, per pass (model bins only, else 0)",
                bin_counts.nonempty_bin_rows)};
    CounterGroup traversal{"traversal", {}, {}};
    const auto level = [&](const char* prefix, const char* what, const LevelCounts& c) {
      const std::string p = prefix;
      const std::string w = what;
      traversal.counters.push_back(
          Counter{p + "_empty", p, "(triangle, " + w + ") pairs trivially rejected at the corners",
                  c.empty});
      traversal.counters.push_back(Counter{
          p + "_full", p, "(triangle, " + w + ") pairs trivially accepted at the corners", c.full});
      traversal.counters.push_back(Counter{
          p + "_partial", p, "(triangle, " + w + ") pairs refined at the next level", c.partial});
    };
    level("bins", "bin", traversal_counts.bins);
    level("blocks", "block", traversal_counts.blocks);
    level("sub_blocks", "sub-block", traversal_counts.sub_blocks);
    traversal.counters.push_back(
        counter("direct_sub_block", "triangles",
                "bin entries whose texel rectangle lies in one sub-block (texel tests at once)",
                traversal_counts.direct_sub_block));
    traversal.counters.push_back(
        counter("direct_block", "triangles",
                "bin entries whose texel rectangle is at most a block wide and high (texel "
                "tests row by row at once)",
                traversal_counts.direct_block));
    traversal.counters.push_back(
        counter("triangles_step64", "triangles",
                "bin entries of triangles with |A| T > 2^30 (edge steps need 64-bit lanes)",
                traversal_counts.triangles_step64));
    traversal.counters.push_back(counter("step64_rects", "rectangles",
                                         "texel-tested rectangles stepped with 64-bit lanes",
                                         traversal_counts.step64_rects));
    traversal.counters.push_back(counter("texels_tested", "texels",
                                         "texel centres edge-tested in partial leaves",
                                         traversal_counts.texels_tested));
    traversal.counters.push_back(counter("texels_covered", "texels",
                                         "texel centres covered (trivial accepts included)",
                                         traversal_counts.texels_covered));
    CounterGroup exp{"exp_unit", {}, {}};
    exp.counters = {
        counter("row_lookups", "lookups", "row-table evaluations of W^-1 (one per row per map)",
                exp_counts.row_lookups),
        counter("row_tables_exact", "maps", "row tables built in ExpMode::exact",
                exp_counts.tables_exact),
        counter("row_tables_table", "maps", "row tables built in ExpMode::table",
                exp_counts.tables_table),
        counter("row_tables_table_lerp", "maps", "row tables built in ExpMode::table_lerp",
                exp_counts.tables_table_lerp),
        counter("linear_fallbacks", "maps",
                "log maps rasterized linearly because |c1| < linear_fallback_c1",
                exp_counts.linear_fallbacks)};
    CounterGroup depth_group{"depth", {}, {}};
    depth_group.counters = {
        counter("tests", "texels", "depth tests (one per covered texel)",
                traversal_counts.texels_covered),
        counter("passed", "texels", "depth tests passed (LESS)", traversal_counts.depth_passed),
        counter("writes", "texels", "depth writes (every pass writes)",
                traversal_counts.depth_passed)};
    root.children = {std::move(clipper),   std::move(setup), std::move(binner),
                     std::move(traversal), std::move(exp),   std::move(depth_group)};
    return root;
  }
};

Warp Warp::from_k(double k) {
  if (!std::isfinite(k) || !(k > 0.0))
    throw InputError("warp: k = " + std::to_string(k) + " must be finite and positive");
  // The same doubles as the plans' LogWarp (lib/param/warp.cpp), so that a map made from k here
  // is bit-identical to the map of a partition with that k.
  return {true, -1.0 / std::log1p(k), -k / (1.0 + k)};
}

Warp Warp::from_c1(double c1) {
  if (!std::isfinite(c1) || !(c1 > -1.0 && c1 < 0.0))
    throw InputError("warp: c1 = " + std::to_string(c1) + " must lie in (-1, 0)");
  return {true, 1.0 / std::log1p(c1), c1};
}

ShadowMapRasterizer::ShadowMapRasterizer(const RasterConfig& config, const MapTarget& target,
                                         const RasterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_access_tile_size(options.tracing, options.access_tile_size);
  impl_->tracing = options.tracing;
  impl_->access_tile_size = options.access_tile_size;
  impl_->count_coverage = options.coverage_counts;
  if (options.pages.sparse()) {
    const PageTable& p = options.pages;
    const PageTable expected = PageTable::for_map(target.width, target.height, p.page_size);
    if (p.pages_x != expected.pages_x || p.pages_y != expected.pages_y ||
        p.marked.size() != expected.marked.size())
      throw InputError("raster: the page table is not one of this " + std::to_string(target.width) +
                       " x " + std::to_string(target.height) + " map with pages of " +
                       std::to_string(p.page_size) + " texels");
    if (p.page_size < config.tile_size)
      throw InputError("raster: pages of " + std::to_string(p.page_size) +
                       " texels must be at least the bin size, " +
                       std::to_string(config.tile_size) + " texels");
    impl_->pages = p;
  }
  impl_->config = config;
  impl_->target = target;
  impl_->layout = make_map_layout(config, target);
  impl_->clip_lanes = config.kernel == RasterConfig::Kernel::automatic && clip_lanes_available();
  impl_->bias = make_depth_bias(config);
  if (impl_->layout.logarithmic) impl_->exp_unit = make_exp_unit(config.exp);
  if (config.threads > 0) impl_->arena = std::make_unique<tbb::task_arena>(config.threads);
  impl_->functional_bins = functional_bin_size(
      impl_->layout, config.threads > 0 ? config.threads : tbb::info::default_concurrency(),
      functional_bin_bytes());
  impl_->depth.width = target.width;
  impl_->depth.height = target.height;
  impl_->depth.depth_bits = config.depth_bits;
  clear();
}

ShadowMapRasterizer::~ShadowMapRasterizer() = default;
ShadowMapRasterizer::ShadowMapRasterizer(ShadowMapRasterizer&&) noexcept = default;
ShadowMapRasterizer& ShadowMapRasterizer::operator=(ShadowMapRasterizer&&) noexcept = default;

void ShadowMapRasterizer::clear() {
  Impl& impl = *impl_;
  const size_t texel_count = size_t(impl.layout.width) * size_t(impl.layout.height);
  impl.depth.texels.assign(texel_count, impl.depth.max_value());
  if (impl.count_coverage) impl.coverage.assign(texel_count, 0);
  impl.reset_trace();
  impl.drawn = false;
  impl.clip_counts = {};
  impl.setup_counts = {};
  impl.bin_counts = {};
  impl.traversal_counts = {};
  impl.exp_counts = {};
  impl.stage_seconds = {};
  impl.build_rows();
}

void ShadowMapRasterizer::draw(std::span<const ClipTriangle> triangles) {
  impl_->drawn = true;
  impl_->draw(triangles);
}

const DepthMap& ShadowMapRasterizer::depth() const {
  return impl_->depth;
}

std::vector<double> ShadowMapRasterizer::row_p() const {
  std::vector<double> p(impl_->rows.size());
  for (size_t j = 0; j < p.size(); ++j) p[j] = double(impl_->rows[j]) / impl_->layout.p_scale;
  return p;
}

bool ShadowMapRasterizer::rasterizes_logarithmically() const {
  return impl_->layout.logarithmic;
}
CounterGroup ShadowMapRasterizer::counters() const {
  return impl_->counters();
}
RasterStageSeconds ShadowMapRasterizer::stage_seconds() const {
  return impl_->stage_seconds;
}
double ShadowMapRasterizer::s_scale() const {
  return impl_->layout.s_scale;
}
double ShadowMapRasterizer::p_scale() const {
  return impl_->layout.p_scale;
}
int ShadowMapRasterizer::p_fraction_bits() const {
  return impl_->layout.p_fraction_bits;
}
const std::vector<int64_t>& ShadowMapRasterizer::row_positions() const {
  return impl_->rows;
}

void ShadowMapRasterizer::set_coverage_counting(bool enabled) {
  if (impl_->drawn)
    throw InputError(
        "raster: set_coverage_counting after draw(): call clear() first, or pass "
        "RasterOptions::coverage_counts to the constructor");
  impl_->count_coverage = enabled;
  if (enabled) {
    impl_->coverage.assign(impl_->depth.texels.size(), 0);
  } else {
    impl_->coverage.clear();
  }
}

void ShadowMapRasterizer::set_tracing(bool enabled, int access_tile_size) {
  check_access_tile_size(enabled, access_tile_size);
  if (impl_->drawn)
    throw InputError(
        "raster: set_tracing after draw(): the trace would miss what was drawn; "
        "call clear() first, or pass RasterOptions::tracing to the constructor");
  impl_->tracing = enabled;
  impl_->access_tile_size = access_tile_size;
  impl_->reset_trace();
}

const RasterTrace* ShadowMapRasterizer::trace() const {
  return impl_->trace.get();
}

const std::vector<uint32_t>& ShadowMapRasterizer::coverage_counts() const {
  return impl_->coverage;
}

}  // namespace logpsm::hw
