// Fill-rate and scene-map workloads of the hardware model's rasterizer (the benchmark targets).
//
// Fillrate (after Intel's MaskedOcclusionCulling FillrateTest): random right-isosceles triangles
// with legs of L texels (10 .. 500), a random rotation and position inside a 2048 x 2048 map,
// submitted back to front (each one nearer than the last, so every covered texel passes LESS
// and is written), exact per-texel 32-bit depth. items/s = triangles/s; Gtexel/s counts L^2/2
// texels per triangle (the counters also report the texels actually covered). Linear and log
// (f/n = 1000: the triangle is placed in (s, t) and its vertices mapped to p by the exact
// inverse warp, so both modes cover about the same texels), 1 and 2 threads. Timed with the
// counters off (the functional traversal: the same map, raster.h RasterConfig::count_events).
//   logpsm_bench --benchmark_filter=Fillrate --benchmark_repetitions=5
//
// EngineMap: the scene-map workload, a uniform orthographic depth map of the bounding box of
// the glTF 2CylinderEngine model seen from a fixed light direction (what any GPU would render),
// 2048^2, linear (log = a LogP-style warp of the same map at f/n = 1000 for the ratio).
//   logpsm_bench --benchmark_filter=EngineMap
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"
#include "logpsm/scene/gltf_loader.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

namespace {

using namespace logpsm::hw;

constexpr int kMap = 2048;

Warp log_warp_1000() {
  return Warp::from_k(999.0);  // f/n = 1000 (Eq. 75)
}

// Enough triangles for ~2e7 nominal texels per frame, at least 2000 and at most 400000.
int triangle_count(int leg) {
  const double per = 0.5 * double(leg) * double(leg);
  return int(std::clamp(2e7 / per, 2000.0, 400000.0));
}

std::vector<ClipTriangle> fillrate_triangles(int leg, const Warp& warp) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = triangle_count(leg);
  std::vector<ClipTriangle> out(size_t(n), ClipTriangle{});
  const double L = double(leg);
  const double margin = L * 1.5;  // keeps every rotated triangle inside the map
  for (int k = 0; k < n; ++k) {
    const double angle = 2.0 * std::numbers::pi * unit(rng);
    const double c = std::cos(angle), s = std::sin(angle);
    const double x0 = margin + (kMap - 2 * margin) * unit(rng);
    const double y0 = margin + (kMap - 2 * margin) * unit(rng);
    const double legs[3][2] = {{0, 0}, {L, 0}, {0, L}};
    const double z = 1.0 - (double(k) + 1.0) / (double(n) + 2.0);  // back to front
    for (int v = 0; v < 3; ++v) {
      const double x = x0 + c * legs[v][0] - s * legs[v][1];
      const double y = y0 + s * legs[v][0] + c * legs[v][1];
      const double t = y / kMap;
      const double p = warp.logarithmic ? exact_inverse_warp(warp, t) : t;
      out[size_t(k)].v[v] = ClipVertex{x / kMap, p, z, 1.0};
    }
  }
  return out;
}

// Texels covered by one counted draw (the timed rasterizers run with their counters off: the
// functional traversal, raster.h RasterConfig::count_events; CounterOverhead times them on).
double texels_covered(RasterConfig config, const MapTarget& target,
                      const std::vector<ClipTriangle>& triangles) {
  config.count_events = true;
  ShadowMapRasterizer raster(config, target);
  raster.draw(triangles);
  return double(raster.counters().value("traversal.texels_covered"));
}

// Args: leg (texels), log (0/1), threads.
void Fillrate(benchmark::State& state) {
  const int leg = int(state.range(0));
  const bool logarithmic = state.range(1) != 0;
  RasterConfig config;
  config.depth_bits = 32;
  config.threads = int(state.range(2));
  config.exp.mode = ExpMode::exact;
  config.count_events = false;
  const MapTarget target{kMap, kMap, logarithmic ? log_warp_1000() : Warp{}};
  const std::vector<ClipTriangle> triangles = fillrate_triangles(leg, target.warp);
  ShadowMapRasterizer raster(config, target);
  for (auto _ : state) {
    state.PauseTiming();
    raster.clear();
    state.ResumeTiming();
    raster.draw(triangles);
    benchmark::DoNotOptimize(raster.depth().texels.data());
  }
  const double n = double(triangles.size());
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(triangles.size()));
  state.counters["Gtexel/s"] = benchmark::Counter(
      double(state.iterations()) * n * 0.5 * leg * leg * 1e-9, benchmark::Counter::kIsRate);
  state.counters["covered/tri"] = texels_covered(config, target, triangles) / n;
  state.counters["tris"] = n;
  state.SetLabel(logarithmic ? "log f/n=1000" : "linear");
}
BENCHMARK(Fillrate)
    ->ArgNames({"leg", "log", "threads"})
    ->ArgsProduct({{10, 25, 50, 100, 250, 500}, {0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Counter overhead: the fill-rate workload (linear, 1 thread) with the traversal counters off
// (raster.counters = false: the functional traversal), on (the default: the classified
// hierarchy), and with per-texel coverage counting on as well (the overdraw heatmap's
// instrumentation). Args: leg, mode (0 off, 1 counters, 2 + coverage).
void CounterOverhead(benchmark::State& state) {
  const int leg = int(state.range(0));
  const int mode = int(state.range(1));
  RasterConfig config;
  config.depth_bits = 32;
  config.threads = 1;
  config.count_events = mode != 0;
  const MapTarget target{kMap, kMap, Warp{}};
  const std::vector<ClipTriangle> triangles = fillrate_triangles(leg, target.warp);
  ShadowMapRasterizer raster(config, target);
  raster.set_coverage_counting(mode == 2);
  for (auto _ : state) {
    state.PauseTiming();
    raster.clear();
    state.ResumeTiming();
    raster.draw(triangles);
    benchmark::DoNotOptimize(raster.depth().texels.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(triangles.size()));
  state.SetLabel(mode == 0 ? "counters off" : mode == 1 ? "counters on" : "counters + coverage");
}
BENCHMARK(CounterOverhead)
    ->ArgNames({"leg", "mode"})
    ->ArgsProduct({{10, 50, 250}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The engine model in light space: an orthographic light along a fixed direction whose map and
// depth range are the extent of the model's bounding box projected on the light's axes.
std::vector<ClipTriangle> engine_light_space(const logpsm::Scene& scene) {
  const glm::dvec3 lo(scene.bounds.lo), hi(scene.bounds.hi);
  const glm::dvec3 d = glm::normalize(glm::dvec3(-0.3, -1.0, -0.5));  // light travels along d
  const glm::dvec3 u = glm::normalize(glm::cross(d, glm::dvec3(0, 0, 1)));
  const glm::dvec3 v = glm::cross(u, d);
  glm::dvec3 box_lo(1e300), box_hi(-1e300);  // the box in (u, v, d)
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 x((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                       (corner & 4) ? hi.z : lo.z);
    const glm::dvec3 l(glm::dot(x, u), glm::dot(x, v), glm::dot(x, d));
    box_lo = glm::min(box_lo, l);
    box_hi = glm::max(box_hi, l);
  }
  const glm::dvec3 extent = box_hi - box_lo;
  std::vector<ClipTriangle> out(scene.triangles.size());
  for (size_t k = 0; k < scene.triangles.size(); ++k) {
    const glm::uvec3 t = scene.triangles[k];
    for (int i = 0; i < 3; ++i) {
      const glm::dvec3 x(scene.positions[t[i]]);
      out[k].v[i] =
          ClipVertex{(glm::dot(x, u) - box_lo.x) / extent.x, (glm::dot(x, v) - box_lo.y) / extent.y,
                     (glm::dot(x, d) - box_lo.z) / extent.z, 1.0};
    }
  }
  return out;
}

const std::vector<ClipTriangle>* engine_triangles() {
  static const std::vector<ClipTriangle> triangles = [] {
    const std::filesystem::path file =
        "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    if (!std::filesystem::exists(file)) return std::vector<ClipTriangle>{};
    return engine_light_space(logpsm::load_gltf(file));
  }();
  return triangles.empty() ? nullptr : &triangles;
}

// Args: log (0/1), threads. Log maps the same (s, p) map with a f/n = 1000 warp along t.
void EngineMap(benchmark::State& state) {
  const std::vector<ClipTriangle>* triangles = engine_triangles();
  if (triangles == nullptr) {
    state.SkipWithError("2CylinderEngine.glb not installed (assimp-testmodels)");
    return;
  }
  RasterConfig config;
  config.depth_bits = 32;
  config.threads = int(state.range(1));
  config.count_events = false;
  const bool logarithmic = state.range(0) != 0;
  const MapTarget target{kMap, kMap, logarithmic ? log_warp_1000() : Warp{}};
  ShadowMapRasterizer raster(config, target);
  for (auto _ : state) {
    state.PauseTiming();
    raster.clear();
    state.ResumeTiming();
    raster.draw(*triangles);
    benchmark::DoNotOptimize(raster.depth().texels.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(triangles->size()));
  state.counters["texels_covered"] = texels_covered(config, target, *triangles);
  state.counters["tris"] = double(triangles->size());
  state.SetLabel(logarithmic ? "log f/n=1000" : "linear");
}
BENCHMARK(EngineMap)
    ->ArgNames({"log", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
