// `logpsm bench` (bench_command.h). Each workload times only the work it names: map clears,
// triangle generation and transforms happen outside the timed region.
#include "bench_command.h"

#include "cli_common.h"
#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"
#include "logpsm/param/plan.h"
#include "logpsm/render/frame.h"
#include "logpsm/scene/view_spec.h"
#include "logpsm/truth/ray_caster.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <thread>

extern char** environ;

namespace logpsm::app {

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr const char* kEngineModel =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

struct Loop {
  int min_reps = 5;
  double min_time = 0.5;
  int max_reps = 1000;
};

struct Timing {
  double median = 0, min = 0;
  int reps = 0;
};

// Runs prepare() untimed and work() timed until both min_reps repetitions and min_time seconds
// of timed work are reached; the median is robust to the other agents sharing the machine.
// warm_up_s > 0: first untimed repetitions for that long (at least two), for a measurement that
// follows one at another thread count (see fill_rate).
template <class Prepare, class Work>
Timing time_loop(const Loop& loop, Prepare&& prepare, Work&& work, double warm_up_s = 0) {
  if (warm_up_s > 0) {
    const auto start = Clock::now();
    for (int rep = 0;
         rep < 2 || std::chrono::duration<double>(Clock::now() - start).count() < warm_up_s;
         ++rep) {
      prepare();
      work();
    }
  }
  std::vector<double> t;
  double total = 0;
  while ((int(t.size()) < loop.min_reps || total < loop.min_time) &&
         int(t.size()) < loop.max_reps) {
    prepare();
    const auto start = Clock::now();
    work();
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    t.push_back(s);
    total += s;
  }
  std::vector<double> sorted = t;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  return {n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]), sorted.front(),
          int(n)};
}

// Times `count` variants (thread counts) of one workload in blocks of consecutive repetitions:
// two rounds, each a block per variant (A B A B, so that a change of machine speed between them
// hits all of them), each block after untimed repetitions (at least two, for 30% of the minimum
// time with more than one variant), then timed for a quarter of the minimum time and half the
// minimum repetitions. prepare(k) runs untimed before each work(k), after(k) after each timed
// one. Not alternating repetition by repetition: on this 2-core VM a single thread's draws right
// after two-thread ones ran 15-20% slower at 50-texel legs than on their own and recovered over
// a few tenths of a second (the machine's clock and caches follow the load), so single
// alternating repetitions timed the single thread in the two-thread state and inflated the
// speed-ups (up to 2.2x on two cores). Returns each variant's times.
template <class Prepare, class Work, class After>
std::vector<std::vector<double>> time_blocks(const Loop& loop, size_t count, Prepare&& prepare,
                                             Work&& work, After&& after) {
  constexpr int kRounds = 2, kMinWarmUps = 2;
  const int block_reps = (loop.min_reps + kRounds - 1) / kRounds;
  const int block_max = std::max(1, loop.max_reps / kRounds);
  const double block_time = loop.min_time / (2 * kRounds);
  const double warm_up_time = count > 1 ? 0.3 * loop.min_time : 0.0;
  const auto since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  std::vector<std::vector<double>> times(count);
  for (int round = 0; round < kRounds; ++round) {
    for (size_t k = 0; k < count; ++k) {
      const auto block_start = Clock::now();
      for (int warm = 0; warm < kMinWarmUps || since(block_start) < warm_up_time; ++warm) {
        prepare(k);
        work(k);
      }
      double timed = 0;
      for (int rep = 0; (rep < block_reps || timed < block_time) && rep < block_max; ++rep) {
        prepare(k);
        const auto start = Clock::now();
        work(k);
        const double seconds = since(start);
        times[k].push_back(seconds);
        after(k);
        timed += seconds;
      }
    }
  }
  return times;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

uint64_t counter(const hw::CounterGroup& g, const char* path) {
  const hw::Counter* c = g.find(path);
  return c ? c->value : 0;
}

// --kernel: the widest traversal kernel copy allowed (raster.h, RasterConfig::kernel).
hw::RasterConfig::Kernel requested_kernel(const std::string& name) {
  if (name == "auto") return hw::RasterConfig::Kernel::automatic;
  if (name == "avx2") return hw::RasterConfig::Kernel::avx2;
  if (name == "baseline") return hw::RasterConfig::Kernel::baseline;
  throw InputError("--kernel: '" + name + "' is not one of auto, avx2, baseline");
}

// The rasterizer configuration of a timed workload: counters off by default, so that the
// traversal is the functional one (raster.h, RasterConfig::count_events), which gives the same
// map as the classified hierarchy that the counters describe.
hw::RasterConfig timed_config(const BenchOptions& o, int threads) {
  hw::RasterConfig config = o.raster;
  config.threads = threads;
  config.count_events = o.counters;
  config.kernel = requested_kernel(o.kernel);
  return config;
}

// Texels covered by one draw (the traversal counter; an extra, untimed, counted draw when the
// timed rasterizer has its counters off).
uint64_t texels_covered(const hw::ShadowMapRasterizer& timed, const hw::RasterConfig& config,
                        const hw::MapTarget& target, std::span<const hw::ClipTriangle> tris) {
  if (config.count_events) return counter(timed.counters(), "traversal.texels_covered");
  hw::RasterConfig counted = config;
  counted.count_events = true;
  hw::ShadowMapRasterizer raster(counted, target);
  raster.draw(tris);
  return counter(raster.counters(), "traversal.texels_covered");
}

hw::Warp log_warp_k999() {  // f/n = 1000 (Eq. 75 with k = 999), as in apps/bench/raster_bench.cpp
  return hw::Warp::from_k(999.0);
}

// ---- fill rate (Intel MaskedOcclusionCulling's FillrateTest, adapted to a depth map) ----

// Right-isosceles triangles with legs `leg` texels, random rotation and position (wholly inside
// the map), each nearer than the one before (back to front, so every texel passes and writes).
std::vector<hw::ClipTriangle> fill_triangles(int map, double leg, int count, const hw::Warp& warp) {
  std::mt19937_64 rng(uint64_t(leg * 1000) + 17);
  const auto u = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  std::vector<hw::ClipTriangle> tris(static_cast<size_t>(count));
  const double reach = leg * std::numbers::sqrt2;
  for (int i = 0; i < count; ++i) {
    const double angle = 2 * std::numbers::pi * u();
    const double cx = reach + u() * (map - 2 * reach), cy = reach + u() * (map - 2 * reach);
    const double ax = std::cos(angle) * leg, ay = std::sin(angle) * leg;
    const double xs[3] = {cx, cx + ax, cx - ay}, ys[3] = {cy, cy + ay, cy + ax};
    const double z = 1.0 - 0.9 * (double(i) + 0.5) / double(count);
    for (int k = 0; k < 3; ++k) {
      const double t = ys[k] / map;
      tris[size_t(i)].v[k] = {xs[k] / map, warp.logarithmic ? hw::exact_inverse_warp(warp, t) : t,
                              z, 1.0};
    }
  }
  return tris;
}

Json fill_rate(const BenchOptions& o, const Loop& loop) {
  const std::vector<int> legs =
      o.legs.empty() ? std::vector<int>{10, 25, 50, 100, 250, 500} : o.legs;
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1, 2} : o.threads;
  std::vector<bool> modes;
  if (o.mode.empty() || o.mode == "linear") modes.push_back(false);
  if (o.mode.empty() || o.mode == "log") modes.push_back(true);
  if (modes.empty()) throw InputError("--mode: '" + o.mode + "' is not linear or log");
  constexpr int kMap = 2048;
  const double texel_target = o.quick ? 2e6 : 16e6;  // texels drawn per repetition
  Json rows = Json::array();
  for (const int leg : legs) {
    if (leg < 1 || leg > 1400)
      throw InputError("--leg: " + std::to_string(leg) + " is not in 1..1400");
    const double per_tri = 0.5 * leg * leg;
    const int count = int(std::clamp(texel_target / per_tri, 64.0, 200000.0));
    for (const bool log : modes) {
      const hw::MapTarget target{kMap, kMap, log ? log_warp_k999() : hw::Warp{}};
      const std::vector<hw::ClipTriangle> tris = fill_triangles(kMap, leg, count, target.warp);
      // One rasterizer per thread count, timed in blocks (time_blocks); the speed-up over the
      // first thread count is the ratio of the medians.
      std::vector<std::unique_ptr<hw::ShadowMapRasterizer>> rasters;
      hw::RasterConfig config;
      for (const int th : threads) {
        config = timed_config(o, th);
        config.depth_bits = 32;  // the workload's definition: exact per-texel 32-bit depth
        rasters.push_back(std::make_unique<hw::ShadowMapRasterizer>(config, target));
      }
      std::vector<std::vector<hw::RasterStageSeconds>> stages(threads.size());
      const std::vector<std::vector<double>> times = time_blocks(
          loop, threads.size(), [&](size_t k) { rasters[k]->clear(); },
          [&](size_t k) { rasters[k]->draw(tris); },
          [&](size_t k) { stages[k].push_back(rasters[k]->stage_seconds()); });
      // Covered texels do not depend on the thread count.
      const double covered = double(texels_covered(*rasters[0], config, target, tris));
      for (size_t k = 0; k < threads.size(); ++k) {
        const double med = median(times[k]);
        const auto share = [&](double hw::RasterStageSeconds::*stage) {
          std::vector<double> f;
          for (const hw::RasterStageSeconds& st : stages[k])
            f.push_back(st.total() > 0 ? st.*stage / st.total() : 0.0);
          return median(f);
        };
        rows.push_back({{"leg", leg},
                        {"mode", log ? "log" : "linear"},
                        {"threads", threads[k]},
                        {"triangles", count},
                        {"median_s", med},
                        {"reps", times[k].size()},
                        {"mtris_per_s", count / med / 1e6},
                        {"gtexels_per_s", count * per_tri / med / 1e9},
                        {"covered_texels_per_triangle", covered / count},
                        {"speedup_over_first_thread_count", median(times[0]) / med},
                        {"stage_share",
                         {{"setup", share(&hw::RasterStageSeconds::setup)},
                          {"binning", share(&hw::RasterStageSeconds::binning)},
                          {"traversal", share(&hw::RasterStageSeconds::traversal)}}}});
      }
    }
  }
  return rows;
}

// ---- scene maps ----

struct LoadedScene {
  ResolvedScene rs;
  std::string label;
};

LoadedScene load(const std::string& name) {
  SceneFlags flags;
  flags.scene = name;
  LoadedScene s{resolve_scene_checked(to_scene_options(flags)), name};
  s.label = s.rs.label;
  return s;
}

// A uniform orthographic depth map of the scene's bounding box seen along `dir`: the set-up any
// GPU would use, so the time compares with other renderers. Light frame: z along dir, x and y
// any orthonormal pair; s, p, z the box's extent in that frame mapped to [0,1].
std::vector<hw::ClipTriangle> orthographic_triangles(const Scene& scene, Vec3 dir) {
  dir = glm::normalize(dir);
  const Vec3 helper = std::fabs(dir.y) < 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  const Vec3 x = glm::normalize(glm::cross(helper, dir)), y = glm::cross(dir, x);
  Vec3 lo(INFINITY), hi(-INFINITY);
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? scene.bounds.hi.x : scene.bounds.lo.x,
                      (c & 2) ? scene.bounds.hi.y : scene.bounds.lo.y,
                      (c & 4) ? scene.bounds.hi.z : scene.bounds.lo.z);
    const Vec3 l(glm::dot(corner, x), glm::dot(corner, y), glm::dot(corner, dir));
    lo = glm::min(lo, l);
    hi = glm::max(hi, l);
  }
  const Vec3 span = glm::max(hi - lo, Vec3(1e-30));
  std::vector<hw::ClipTriangle> tris;
  tris.reserve(scene.triangles.size());
  for (const glm::uvec3& t : scene.triangles) {
    hw::ClipTriangle ct;
    for (int k = 0; k < 3; ++k) {
      const Vec3 p(scene.positions[t[k]]);
      ct.v[k] = {(glm::dot(p, x) - lo.x) / span.x, (glm::dot(p, y) - lo.y) / span.y,
                 (glm::dot(p, dir) - lo.z) / span.z, 1.0};
    }
    tris.push_back(ct);
  }
  return tris;
}

std::vector<std::string> bench_scenes(const BenchOptions& o) {
  if (!o.scene.empty()) return {o.scene};
  std::vector<std::string> s{"town"};
  if (std::filesystem::exists(kEngineModel)) s.push_back(kEngineModel);
  return s;
}

Json scene_map(const BenchOptions& o, const Loop& loop) {
  const std::vector<int> res = o.res.empty() ? std::vector<int>{2048, 4096} : o.res;
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1, 2} : o.threads;
  Json rows = Json::array();
  for (const std::string& name : bench_scenes(o)) {
    const LoadedScene s = load(name);
    const Vec3 dir =
        o.light_dir.empty() ? s.rs.light.direction : parse_vec3(o.light_dir, "--light-dir");
    if (glm::length(dir) == 0) throw InputError("--light-dir must not be the zero vector");
    const std::vector<hw::ClipTriangle> tris = orthographic_triangles(s.rs.scene, dir);
    for (const int r : res) {
      if (r < 16 || r > 16384)
        throw InputError("--res: " + std::to_string(r) + " is not in 16..16384");
      for (const int th : threads) {
        const hw::RasterConfig config = timed_config(o, th);
        const hw::MapTarget target{r, r, {}};
        hw::ShadowMapRasterizer raster(config, target);
        // Warmed up when the thread count changes from one measurement to the next.
        const Timing t = time_loop(
            loop, [&] { raster.clear(); }, [&] { raster.draw(tris); },
            threads.size() > 1 ? 0.3 * loop.min_time : 0.0);
        rows.push_back({{"scene", s.label},
                        {"res", r},
                        {"threads", th},
                        {"triangles", tris.size()},
                        {"median_s", t.median},
                        {"reps", t.reps},
                        {"mtris_per_s", double(tris.size()) / t.median / 1e6},
                        {"texels_covered", texels_covered(raster, config, target, tris)},
                        {"light_dir", {dir.x, dir.y, dir.z}}});
      }
    }
  }
  return rows;
}

// The counted path against the functional one on the same orthographic map (scene-map's set-up),
// measured side by side: functional (counters off), counted (the functional traversal plus the
// hierarchy's corner-test events, RasterConfig::CounterSource::events: what `render` and `sweep`
// run when they do not trace), the hierarchy's walk (CounterSource::walk) and the traced walk
// (the memory model's input). One thread unless --threads says otherwise, at --res (2048).
Json counted_path(const BenchOptions& o, const Loop& loop) {
  const std::vector<int> res = o.res.empty() ? std::vector<int>{2048} : o.res;
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1} : o.threads;
  Json rows = Json::array();
  for (const std::string& name : bench_scenes(o)) {
    const LoadedScene s = load(name);
    const std::vector<hw::ClipTriangle> tris =
        orthographic_triangles(s.rs.scene, s.rs.light.direction);
    for (const int r : res) {
      if (r < 16 || r > 16384)
        throw InputError("--res: " + std::to_string(r) + " is not in 16..16384");
      for (const int th : threads) {
        const hw::MapTarget target{r, r, {}};
        const auto time_draw = [&](bool counted, hw::RasterConfig::CounterSource source,
                                   bool traced) {
          hw::RasterConfig config = timed_config(o, th);
          config.count_events = counted;
          config.counter_source = source;
          hw::ShadowMapRasterizer raster(config, target);
          if (traced) raster.set_tracing(true, 8);
          return time_loop(
                     loop, [&] { raster.clear(); }, [&] { raster.draw(tris); }, 0.3 * loop.min_time)
              .median;
        };
        using Source = hw::RasterConfig::CounterSource;
        const double functional = time_draw(false, Source::events, false);
        const double counted = time_draw(true, Source::events, false);
        const double walk = time_draw(true, Source::walk, false);
        const double traced = time_draw(true, Source::walk, true);
        rows.push_back({{"scene", s.label},
                        {"res", r},
                        {"threads", th},
                        {"triangles", tris.size()},
                        {"functional_s", functional},
                        {"counted_s", counted},
                        {"walk_s", walk},
                        {"traced_s", traced},
                        {"counted_over_functional", counted / functional},
                        {"walk_over_functional", walk / functional},
                        {"traced_over_functional", traced / functional}});
      }
    }
  }
  return rows;
}

// Log rasterization against linear at equal work: the LogP plan of the scene's default frame
// rasterized logarithmically, and the same map on the linear rasterizer with only the vertices
// warped (t = W(p) per vertex after clipping at w = 1e-3; straight edges, the same texels up to
// the curvature). The ratio is the cost of curved edges and the row table. The two do not cover
// the same texels: a triangle large in p is bounded by curves in the log map and by chords in
// the warped one (town: the log map covers ~16% more), so the ratio per covered texel is
// reported next to the plain time ratio.
Json log_ratio(const BenchOptions& o, const Loop& loop) {
  const std::vector<int> res = o.res.empty() ? std::vector<int>{2048, 4096} : o.res;
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1} : o.threads;
  Json rows = Json::array();
  for (const std::string& name : bench_scenes(o)) {
    const LoadedScene s = load(name);
    PlanInputs in;
    in.view = s.rs.view;
    in.light = s.rs.light;
    in.scene_bounds = s.rs.scene.bounds;
    const ShadowPlan plan = build_plan(o.algorithm, in);
    const Partition& part = plan.partitions.front();
    if (!part.logarithmic()) continue;  // nothing to compare
    const std::vector<hw::ClipTriangle> tris = transform_to_light(s.rs.scene, part);
    const std::vector<hw::ClipTriangle> warped = vertex_warped(tris, part.warp);
    for (const int r : res)
      for (const int th : threads) {
        const hw::RasterConfig config = timed_config(o, th);
        hw::MapTarget log_target = map_target(part);
        log_target.width = log_target.height = r;
        hw::MapTarget lin_target{r, r, {}};
        hw::ShadowMapRasterizer log_raster(config, log_target), lin_raster(config, lin_target);
        // Interleaved: each repetition times the log map and then the linear one, so that a
        // change of machine load between them hits both; the ratio is the median of the
        // per-repetition ratios.
        std::vector<double> log_times, lin_times, ratios;
        double total = 0;
        while ((int(ratios.size()) < loop.min_reps || total < loop.min_time) &&
               int(ratios.size()) < loop.max_reps) {
          const auto timed = [](hw::ShadowMapRasterizer& raster,
                                const std::vector<hw::ClipTriangle>& input) {
            raster.clear();
            const auto start = Clock::now();
            raster.draw(input);
            return std::chrono::duration<double>(Clock::now() - start).count();
          };
          log_times.push_back(timed(log_raster, tris));
          lin_times.push_back(timed(lin_raster, warped));
          ratios.push_back(log_times.back() / lin_times.back());
          total += log_times.back() + lin_times.back();
        }
        const Timing tl{median(log_times), *std::min_element(log_times.begin(), log_times.end()),
                        int(log_times.size())};
        const Timing tn{median(lin_times), *std::min_element(lin_times.begin(), lin_times.end()),
                        int(lin_times.size())};
        const uint64_t log_texels = texels_covered(log_raster, config, log_target, tris);
        const uint64_t lin_texels = texels_covered(lin_raster, config, lin_target, warped);
        rows.push_back({{"scene", s.label},
                        {"algorithm", o.algorithm},
                        {"res", r},
                        {"threads", th},
                        {"log_s", tl.median},
                        {"linear_s", tn.median},
                        {"reps", tl.reps},
                        {"log_over_linear", median(ratios)},
                        {"log_texels_covered", log_texels},
                        {"linear_texels_covered", lin_texels},
                        {"log_over_linear_per_texel",
                         log_texels > 0 && lin_texels > 0
                             ? median(ratios) * double(lin_texels) / double(log_texels)
                             : 0.0}});
      }
  }
  return rows;
}

// ---- lookup pass and truth ----

Json lookup(const BenchOptions& o, const Loop& loop) {
  const LoadedScene s = load(o.scene.empty() ? "town" : o.scene);
  const RayCaster caster(s.rs.scene);
  const EyeFrame eye = trace_eye_frame(caster, s.rs.view, s.rs.light);
  ShadowSettings settings;
  std::vector<double> lookups, totals;
  AlgorithmFrame last;
  time_loop(
      loop, [] {},
      [&] {
        last = render_algorithm(o.algorithm, s.rs.scene, eye, settings);
        lookups.push_back(last.seconds.lookup);
      });
  std::sort(lookups.begin(), lookups.end());
  const double med = lookups[lookups.size() / 2];
  return {{"scene", s.label},
          {"algorithm", o.algorithm},
          {"image", {eye.view.width, eye.view.height}},
          {"visible_pixels", eye.visible_pixels},
          {"lookup_s", med},
          {"reps", lookups.size()},
          {"pixels_per_s", double(eye.visible_pixels) / med}};
}

Json truth(const BenchOptions& o, const Loop& loop) {
  const std::string name = !o.scene.empty()                        ? o.scene
                           : std::filesystem::exists(kEngineModel) ? kEngineModel
                                                                   : "town";
  const LoadedScene s = load(name);
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1, 2} : o.threads;
  Json rows = Json::array();
  for (const int th : threads) {
    const RayCaster caster(s.rs.scene, th);
    const EyeHits hits = caster.trace_primary(s.rs.view);
    // The same shadow rays lit_by casts (ray_caster.h), in 4x4-pixel tiles so that each packet of
    // 16 consecutive rays is coherent, as the truth pass orders them.
    std::vector<Vec3> origins, dirs;
    std::vector<double> tfar;
    for (int ty = 0; ty < hits.height; ty += 4)
      for (int tx = 0; tx < hits.width; tx += 4)
        for (int y = ty; y < std::min(ty + 4, hits.height); ++y)
          for (int x = tx; x < std::min(tx + 4, hits.width); ++x) {
            const size_t i = hits.index(x, y);
            if (!hits.hit[i]) continue;
            const Vec3 L = s.rs.light.to_light(hits.position[i]);
            if (glm::dot(hits.normal[i], L) <= 0) continue;
            origins.push_back(hits.position[i] +
                              caster.shadow_ray_offset(hits.position[i]) * hits.normal[i]);
            dirs.push_back(L);
            tfar.push_back(INFINITY);
          }
    const Timing t_truth = time_loop(
        loop, [] {}, [&] { (void)caster.lit_by(hits, s.rs.light); });
    const Timing t_raw = time_loop(
        loop, [] {}, [&] { (void)caster.occluded(origins, dirs, tfar); });
    const double rays = double(origins.size());
    rows.push_back({{"scene", s.label},
                    {"threads", th},
                    {"image", {hits.width, hits.height}},
                    {"rays", origins.size()},
                    {"truth_s", t_truth.median},
                    {"raw_s", t_raw.median},
                    {"truth_mrays_per_s", rays / t_truth.median / 1e6},
                    {"raw_mrays_per_s", rays / t_raw.median / 1e6},
                    {"truth_over_raw", t_raw.median / t_truth.median}});
  }
  return rows;
}

Json exp_unit(const BenchOptions& o, const Loop& loop) {
  const int n = o.quick ? 1 << 18 : 1 << 21;
  const hw::Warp warp = log_warp_k999();
  Json rows = Json::array();
  for (const hw::ExpMode mode : {hw::ExpMode::exact, hw::ExpMode::table, hw::ExpMode::table_lerp}) {
    hw::ExpUnitConfig config;
    config.mode = mode;
    const std::unique_ptr<hw::ExpUnit> unit = hw::make_exp_unit(config);
    double sink = 0;
    const Timing t = time_loop(
        loop, [] {},
        [&] {
          for (int i = 0; i < n; ++i) sink += unit->inverse_warp(warp, (i + 0.5) / n);
        });
    const Timing rows4096 = time_loop(
        loop, [] {}, [&] { (void)hw::build_log_row_positions(*unit, warp, 4096, 40); });
    rows.push_back({{"mode", mode == hw::ExpMode::exact   ? "exact"
                             : mode == hw::ExpMode::table ? "table"
                                                          : "table_lerp"},
                    {"evaluations", n},
                    {"ns_per_evaluation", t.median / n * 1e9},
                    {"row_table_4096_us", rows4096.median * 1e6},
                    {"checksum", sink}});
  }
  return rows;
}

// ---- the map's memory traffic ----

// The fill-rate workload's map (2048^2 32-bit depths, 16 MiB) read and written back without the
// rasterizer's arithmetic: one dword of every 64-byte line decremented, in address order (every
// line read and dirtied, as by a draw that covers the map), after an untimed clear as before
// every timed draw; with two threads each takes one half of the rows, as the traversal's bins
// are split. The speed-up is what the machine's memory path alone allows two threads: a draw's
// two-thread speed-up is its arithmetic's (about 2x on cores that share nothing else) diluted
// by this.
Json map_traffic(const BenchOptions& o, const Loop& loop) {
  constexpr size_t kMap = 2048, kLineTexels = 64 / sizeof(uint32_t);
  const std::vector<int> threads = o.threads.empty() ? std::vector<int>{1, 2} : o.threads;
  std::vector<uint32_t> map(kMap * kMap);
  const double bytes = 2.0 * double(map.size() * sizeof(uint32_t));  // read, then written back
  std::vector<std::unique_ptr<tbb::task_arena>> arenas;
  for (const int th : threads) arenas.push_back(std::make_unique<tbb::task_arena>(th));
  const std::vector<std::vector<double>> times = time_blocks(
      loop, threads.size(), [&](size_t) { std::fill(map.begin(), map.end(), UINT32_MAX); },
      [&](size_t k) {
        const int parts = threads[k];
        const size_t part =
            (map.size() / size_t(parts) + kLineTexels - 1) / kLineTexels * kLineTexels;
        arenas[k]->execute([&] {
          tbb::parallel_for(
              tbb::blocked_range<int>(0, parts, 1),
              [&](const tbb::blocked_range<int>& r) {
                for (int p = r.begin(); p != r.end(); ++p) {
                  const size_t end = std::min(map.size(), size_t(p + 1) * part);
                  for (size_t i = size_t(p) * part; i < end; i += kLineTexels) --map[i];
                }
              },
              tbb::simple_partitioner());
        });
      },
      [](size_t) {});
  Json rows = Json::array();
  for (size_t k = 0; k < threads.size(); ++k) {
    const double med = median(times[k]);
    rows.push_back({{"threads", threads[k]},
                    {"median_s", med},
                    {"reps", times[k].size()},
                    {"gbytes_per_s", bytes / med / 1e9},
                    {"speedup_over_first_thread_count", median(times[0]) / med}});
  }
  return rows;
}

// ---- the default render frame ----

// `logpsm render --out DIR` on the bundled default scene, as a user runs it: this executable
// started as a child process (scene generation, Embree, every algorithm, truth, metrics and the
// output files), timed from start to exit, into a temporary folder removed afterwards.
Json render_frame(const Loop& loop) {
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe");
  std::string dir_template = (std::filesystem::temp_directory_path() / "logpsm-bench-XXXXXX");
  if (mkdtemp(dir_template.data()) == nullptr)
    throw std::runtime_error("bench: cannot create a temporary folder for the render workload");
  const std::filesystem::path dir = dir_template;
  const auto run_once = [&] {
    const std::string out = (dir / "frame").string();
    std::vector<std::string> args = {exe.string(), "render", "--out", out, "--quiet"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
      throw std::runtime_error("bench: cannot start " + exe.string());
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw std::runtime_error("bench: the default `logpsm render` failed (status " +
                               std::to_string(status) + ")");
  };
  Loop render_loop = loop;
  render_loop.min_reps = std::min(loop.min_reps, 3);  // a frame is ~1-2 s
  Timing t;
  try {
    t = time_loop(
        render_loop, [] {}, run_once);
  } catch (...) {
    std::filesystem::remove_all(dir);
    throw;
  }
  std::filesystem::remove_all(dir);
  return {{"command", "logpsm render --out DIR"},
          {"median_s", t.median},
          {"min_s", t.min},
          {"reps", t.reps}};
}

// ---- targets ----

const Json* find_row(const Json& rows, const std::function<bool(const Json&)>& pred) {
  if (!rows.is_array()) return nullptr;
  for (const Json& r : rows)
    if (pred(r)) return &r;
  return nullptr;
}

struct Target {
  std::string what, target, measured;
  std::string verdict;  // "met", "missed", "n/a"
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::vector<Target> targets(const Json& w) {
  std::vector<Target> t;
  const Json none = Json::array();
  const auto rows_of = [&](const char* key) -> const Json& {
    return w.contains(key) ? w[key] : none;
  };
  const auto fr = [&](int leg, int th, const char* mode) {
    return find_row(rows_of("fill_rate"), [&](const Json& r) {
      return r["leg"] == leg && r["threads"] == th && r["mode"] == mode;
    });
  };
  const auto verdict = [](bool ok) { return std::string(ok ? "met" : "missed"); };
  if (w.contains("log_ratio"))
    for (const Json& r : w["log_ratio"]) {
      const double v = r["log_over_linear"];
      t.push_back({"log / linear raster time, " + r["scene"].get<std::string>() + " " +
                       std::to_string(r["res"].get<int>()) + "^2, " +
                       std::to_string(r["threads"].get<int>()) + " thread(s)",
                   "<= 1.10",
                   fmt("%.3f", v) + fmt(" (per covered texel %.3f)",
                                        r["log_over_linear_per_texel"].get<double>()),
                   verdict(v <= 1.10)});
    }
  for (const auto& [leg, need] : std::vector<std::pair<int, double>>{{10, 5.0}, {50, 1.5}})
    if (const Json* r = fr(leg, 1, "linear")) {
      const double v = (*r)["mtris_per_s"];
      t.push_back({"fill rate, " + std::to_string(leg) + "-texel legs, 1 thread, linear",
                   ">= " + fmt("%.1f", need) + " MTris/s", fmt("%.2f MTris/s", v),
                   verdict(v >= need)});
    }
  for (const int leg : {250, 500})
    if (const Json* r = fr(leg, 1, "linear")) {
      const double v = (*r)["gtexels_per_s"];
      t.push_back({"fill rate, " + std::to_string(leg) + "-texel legs, 1 thread, linear",
                   ">= 1 Gtexel/s", fmt("%.2f Gtexels/s", v), verdict(v >= 1.0)});
    }
  // The speed-up the memory path alone allows (map_traffic), next to each fill-rate one.
  std::string traffic_bound;
  const auto traffic = [&](int th) {
    return find_row(rows_of("map_traffic"), [&](const Json& r) { return r["threads"] == th; });
  };
  if (const Json* a = traffic(1))
    if (const Json* b = traffic(2))
      traffic_bound = fmt(" (the map's traffic alone: %.2fx)",
                          (*a)["median_s"].get<double>() / (*b)["median_s"].get<double>());
  for (const int leg : {50, 100, 250, 500})
    if (const Json* a = fr(leg, 1, "linear"))
      if (const Json* b = fr(leg, 2, "linear")) {
        // The workload's speed-up when 1 thread was the first count measured, else the ratio of
        // the medians (the same quantity, fill_rate).
        const double v = (*b).contains("speedup_over_first_thread_count") &&
                                 (*a)["speedup_over_first_thread_count"].get<double>() == 1.0
                             ? (*b)["speedup_over_first_thread_count"].get<double>()
                             : (*a)["median_s"].get<double>() / (*b)["median_s"].get<double>();
        t.push_back({"2 threads / 1 thread, " + std::to_string(leg) + "-texel legs, linear",
                     ">= 1.7x", fmt("%.2fx", v) + traffic_bound, verdict(v >= 1.7)});
      }
  if (const Json* r = fr(10, 1, "linear"))
    t.push_back({"llvmpipe: ~1.3 MTris/s at 10-texel legs (beat it at every leg)", "> 1.3 MTris/s",
                 fmt("%.2f MTris/s", (*r)["mtris_per_s"].get<double>()),
                 verdict((*r)["mtris_per_s"].get<double>() > 1.3)});
  if (const Json* r = fr(10, 1, "linear")) {
    const double v = (*r)["stage_share"]["binning"];
    t.push_back({"binning share of raster time, 10-texel legs, 1 thread, linear", "<= 25%",
                 fmt("%.1f%%", 100 * v), verdict(v <= 0.25)});
  }
  if (const Json* r = find_row(rows_of("scene_map"), [](const Json& x) {
        return x["res"] == 2048 && x["threads"] == 1 &&
               x["scene"].get<std::string>().find("2CylinderEngine") != std::string::npos;
      })) {
    const double ms = (*r)["median_s"].get<double>() * 1e3;
    t.push_back({"engine 2048^2 orthographic map, 1 thread (llvmpipe ~105 ms)", "<= 50 ms",
                 fmt("%.1f ms", ms), verdict(ms <= 50)});
  }
  if (w.contains("counted_path"))
    for (const Json& r : w["counted_path"]) {
      const double v = r["counted_over_functional"];
      t.push_back({"counted / functional raster time, " + r["scene"].get<std::string>() + " " +
                       std::to_string(r["res"].get<int>()) + "^2, " +
                       std::to_string(r["threads"].get<int>()) + " thread(s)",
                   "<= 1.30",
                   fmt("%.3f", v) + fmt(" (walk %.2f,", r["walk_over_functional"].get<double>()) +
                       fmt(" traced walk %.2f)", r["traced_over_functional"].get<double>()),
                   verdict(v <= 1.30)});
    }
  if (w.contains("truth"))
    for (const Json& r : w["truth"]) {
      const double v = r["truth_over_raw"];
      t.push_back({"Embree truth / raw occlusion, " + r["scene"].get<std::string>() + ", " +
                       std::to_string(r["threads"].get<int>()) + " thread(s)",
                   ">= 80%", fmt("%.0f%%", 100 * v), verdict(v >= 0.8)});
    }
  if (w.contains("render")) {
    const double v = w["render"]["median_s"];
    t.push_back({"default `logpsm render` frame (the whole command)", "< 10 s", fmt("%.2f s", v),
                 verdict(v < 10)});
  }
  return t;
}

void print_tables(const Json& doc) {
  const Json& w = doc["workloads"];
  std::printf("logpsm bench: %d hardware threads, %s traversal, %s kernel%s\n",
              doc["machine"]["hardware_threads"].get<int>(),
              doc["traversal"].get<std::string>().c_str(), doc["kernel"].get<std::string>().c_str(),
              doc["quick"].get<bool>() ? " (quick run: indicative only)" : "");
  if (w.contains("fill_rate")) {
    std::printf(
        "\nfill rate: right-isosceles triangles, random rotation, back to front, 2048^2 map\n");
    std::printf("%5s %-7s %7s %9s %10s %9s %10s %12s %17s\n", "leg", "mode", "threads", "tris",
                "median ms", "MTris/s", "Gtexels/s", "covered/tri", "setup/bin/trav %");
    for (const Json& r : w["fill_rate"])
      std::printf("%5d %-7s %7d %9d %10.3f %9.3f %10.3f %12.1f %7.0f/%3.0f/%3.0f\n",
                  r["leg"].get<int>(), r["mode"].get<std::string>().c_str(),
                  r["threads"].get<int>(), r["triangles"].get<int>(),
                  r["median_s"].get<double>() * 1e3, r["mtris_per_s"].get<double>(),
                  r["gtexels_per_s"].get<double>(), r["covered_texels_per_triangle"].get<double>(),
                  100 * r["stage_share"]["setup"].get<double>(),
                  100 * r["stage_share"]["binning"].get<double>(),
                  100 * r["stage_share"]["traversal"].get<double>());
  }
  if (w.contains("scene_map")) {
    std::printf("\nscene maps: uniform orthographic depth map of the bounding box\n");
    std::printf("%-22s %6s %7s %9s %10s %9s\n", "scene", "res", "threads", "tris", "median ms",
                "MTris/s");
    for (const Json& r : w["scene_map"])
      std::printf("%-22s %6d %7d %9zu %10.2f %9.3f\n", r["scene"].get<std::string>().c_str(),
                  r["res"].get<int>(), r["threads"].get<int>(), r["triangles"].get<size_t>(),
                  r["median_s"].get<double>() * 1e3, r["mtris_per_s"].get<double>());
  }
  if (w.contains("counted_path")) {
    std::printf("\ncounted path against functional (same orthographic map, side by side)\n");
    std::printf("%-22s %6s %7s %10s %10s %10s %10s %9s\n", "scene", "res", "threads", "funct ms",
                "counted ms", "walk ms", "traced ms", "cnt/fun");
    for (const Json& r : w["counted_path"])
      std::printf("%-22s %6d %7d %10.2f %10.2f %10.2f %10.2f %9.3f\n",
                  r["scene"].get<std::string>().c_str(), r["res"].get<int>(),
                  r["threads"].get<int>(), r["functional_s"].get<double>() * 1e3,
                  r["counted_s"].get<double>() * 1e3, r["walk_s"].get<double>() * 1e3,
                  r["traced_s"].get<double>() * 1e3, r["counted_over_functional"].get<double>());
  }
  if (w.contains("log_ratio")) {
    std::printf(
        "\nlog against linear at equal work (plan's map; linear = vertex-warped triangles)\n");
    std::printf("%-22s %6s %7s %10s %10s %8s %12s %10s\n", "scene", "res", "threads", "log ms",
                "linear ms", "ratio", "texels l/lin", "per texel");
    for (const Json& r : w["log_ratio"])
      std::printf("%-22s %6d %7d %10.2f %10.2f %8.3f %12.3f %10.3f\n",
                  r["scene"].get<std::string>().c_str(), r["res"].get<int>(),
                  r["threads"].get<int>(), r["log_s"].get<double>() * 1e3,
                  r["linear_s"].get<double>() * 1e3, r["log_over_linear"].get<double>(),
                  r["log_texels_covered"].get<double>() /
                      std::max(1.0, r["linear_texels_covered"].get<double>()),
                  r["log_over_linear_per_texel"].get<double>());
  }
  if (w.contains("map_traffic")) {
    std::printf(
        "\nmap traffic: the 2048^2 map's 16 MiB read and written back, no arithmetic (the "
        "fill rate's memory alone)\n%7s %10s %10s %8s\n",
        "threads", "ms", "GB/s", "speedup");
    for (const Json& r : w["map_traffic"])
      std::printf("%7d %10.3f %10.2f %7.2fx\n", r["threads"].get<int>(),
                  r["median_s"].get<double>() * 1e3, r["gbytes_per_s"].get<double>(),
                  r["speedup_over_first_thread_count"].get<double>());
  }
  if (w.contains("lookup")) {
    const Json& r = w["lookup"];
    std::printf("\nlookup pass: %s %s, %llu visible pixels: %.2f ms, %.2f Mpixels/s\n",
                r["scene"].get<std::string>().c_str(), r["algorithm"].get<std::string>().c_str(),
                (unsigned long long)r["visible_pixels"].get<uint64_t>(),
                r["lookup_s"].get<double>() * 1e3, r["pixels_per_s"].get<double>() / 1e6);
  }
  if (w.contains("truth")) {
    std::printf("\nEmbree truth (lit_by) against raw occlusion (RayCaster::occluded, same rays)\n");
    std::printf("%-22s %7s %9s %12s %12s %8s\n", "scene", "threads", "rays", "truth Mray/s",
                "raw Mray/s", "ratio");
    for (const Json& r : w["truth"])
      std::printf("%-22s %7d %9zu %12.2f %12.2f %7.0f%%\n", r["scene"].get<std::string>().c_str(),
                  r["threads"].get<int>(), r["rays"].get<size_t>(),
                  r["truth_mrays_per_s"].get<double>(), r["raw_mrays_per_s"].get<double>(),
                  100 * r["truth_over_raw"].get<double>());
  }
  if (w.contains("render")) {
    std::printf(
        "\ndefault frame: `logpsm render --out DIR`, whole command: median %.2f s (%d runs)\n",
        w["render"]["median_s"].get<double>(), w["render"]["reps"].get<int>());
  }
  if (w.contains("exp_unit")) {
    std::printf("\nexp unit: p = W^-1(t), k = 999\n%-11s %14s %18s\n", "mode", "ns/evaluation",
                "4096-row table us");
    for (const Json& r : w["exp_unit"])
      std::printf("%-11s %14.2f %18.1f\n", r["mode"].get<std::string>().c_str(),
                  r["ns_per_evaluation"].get<double>(), r["row_table_4096_us"].get<double>());
  }
  std::printf("\nperformance targets (reported, never asserted)\n");
  for (const Json& t : doc["targets"])
    std::printf("  %-7s %-62s target %-16s measured %s\n", t["verdict"].get<std::string>().c_str(),
                t["what"].get<std::string>().c_str(), t["target"].get<std::string>().c_str(),
                t["measured"].get<std::string>().c_str());
}

}  // namespace

int run_bench(const BenchOptions& o) {
  Loop loop;
  if (o.quick) {
    loop.min_reps = 2;
    loop.min_time = 0.02;
    loop.max_reps = 20;
  }
  if (o.min_reps > 0) loop.min_reps = o.min_reps;
  if (o.min_time_s >= 0) loop.min_time = o.min_time_s;
  for (const int t : o.threads)
    if (t < 1 || t > 256) throw InputError("--threads: " + std::to_string(t) + " is not in 1..256");
  const std::vector<std::string> all = {"fill-rate",    "map-traffic", "scene-map",
                                        "counted-path", "log-ratio",   "lookup",
                                        "truth",        "exp-unit",    "render"};
  if (!o.workload.empty() && std::find(all.begin(), all.end(), o.workload) == all.end())
    throw InputError(
        "--workload: '" + o.workload +
        "' is not one of fill-rate, map-traffic, scene-map, counted-path, log-ratio, lookup, "
        "truth, exp-unit, render");
  const auto want = [&](const char* w) { return o.workload.empty() || o.workload == w; };
  BenchOptions quick_o = o;
  if (o.quick && o.workload.empty()) {
    // A smoke run of everything: the small maps only.
    if (quick_o.res.empty()) quick_o.res = {2048};
  }
  Json doc;
  doc["format"] = format_json<Json>(kBenchSchema);
  doc["tool"] = "logpsm bench";
  doc["machine"] = {{"hardware_threads", int(std::thread::hardware_concurrency())}};
  doc["quick"] = o.quick;
  doc["timing"] = {
      {"statistic", "median"}, {"min_reps", loop.min_reps}, {"min_time_s", loop.min_time}};
  doc["traversal"] = o.counters ? "functional with the hierarchy's counters (counters on)"
                                : "functional (counters off)";
  doc["kernel"] = hw::kernel_instruction_set(requested_kernel(o.kernel));
  Json& w = doc["workloads"];
  w = Json::object();
  if (want("fill-rate")) w["fill_rate"] = fill_rate(quick_o, loop);
  if (want("map-traffic")) w["map_traffic"] = map_traffic(quick_o, loop);
  if (want("scene-map")) w["scene_map"] = scene_map(quick_o, loop);
  if (want("counted-path")) w["counted_path"] = counted_path(quick_o, loop);
  if (want("log-ratio")) w["log_ratio"] = log_ratio(quick_o, loop);
  if (want("lookup")) w["lookup"] = lookup(quick_o, loop);
  if (want("truth")) w["truth"] = truth(quick_o, loop);
  if (want("exp-unit")) w["exp_unit"] = exp_unit(quick_o, loop);
  if (want("render")) w["render"] = render_frame(loop);
  // The headlines are read before they are added: doc's keys live in a vector (ordered_json), so
  // adding one may move "workloads" and `w` with it.
  Json log_headline, counted_headline;
  // The headline ratio: the largest-map, single-thread log/linear of the first scene.
  if (w.contains("log_ratio") && !w["log_ratio"].empty()) {
    log_headline = w["log_ratio"][0]["log_over_linear"];
    for (const Json& r : w["log_ratio"])
      if (r["scene"] == w["log_ratio"][0]["scene"] && r["threads"] == 1)
        log_headline = r["log_over_linear"];
  }
  // The counted path's headline: the engine model's 2048^2 map on one thread when it was measured,
  // else the first row.
  if (w.contains("counted_path") && !w["counted_path"].empty()) {
    counted_headline = w["counted_path"][0]["counted_over_functional"];
    for (const Json& r : w["counted_path"])
      if (r["res"] == 2048 && r["threads"] == 1 &&
          r["scene"].get<std::string>().find("2CylinderEngine") != std::string::npos)
        counted_headline = r["counted_over_functional"];
  }
  if (!log_headline.is_null() || want("log-ratio")) doc["log_over_linear"] = log_headline;
  if (!counted_headline.is_null()) doc["counted_over_functional"] = counted_headline;
  Json tj = Json::array();
  for (const Target& t : targets(doc["workloads"]))
    tj.push_back(
        {{"what", t.what}, {"target", t.target}, {"measured", t.measured}, {"verdict", t.verdict}});
  doc["targets"] = tj;
  if (o.json)
    std::printf("%s\n", doc.dump(2).c_str());
  else
    print_tables(doc);
  return 0;
}

}  // namespace logpsm::app
