// Micro-benchmark of the hardware model's rasterizer (include/logpsm/hw/raster.h): random triangles
// of a few sizes into a 2048 x 2048 map, linear and logarithmic (k = 999, i.e. f/n = 1000, Eq. 75),
// one thread and the TBB default. items/s = triangles per second.
//   logpsm_bench --benchmark_filter=Raster
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using namespace logpsm::hw;

constexpr int kMapSize = 2048;
constexpr int kTriangles = 20000;

Warp warp_for(bool logarithmic) {
  return logarithmic ? Warp::from_k(999.0) : Warp::linear();  // f/n = 1000 (Eq. 75)
}

// Triangles of edge ~`size_texels` texels in (s, t), mapped to p through the inverse warp so the
// linear and log maps rasterize the same number of texels per triangle.
std::vector<ClipTriangle> make_triangles(const Warp& warp, double size_texels) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> centre(0.0, 1.0), offset(-0.5, 0.5), depth(0.0, 1.0);
  const double size = size_texels / kMapSize;
  std::vector<ClipTriangle> triangles(kTriangles);
  for (ClipTriangle& tri : triangles) {
    const double cs = centre(rng), ct = centre(rng);
    for (ClipVertex& v : tri.v) {
      const double s = cs + size * offset(rng);
      const double t = std::fmin(std::fmax(ct + size * offset(rng), 0.0), 1.0);
      const double p = warp.logarithmic ? exact_inverse_warp(warp, t) : t;
      v = {s, p, depth(rng), 1.0};
    }
  }
  return triangles;
}

// The tile hierarchies compared (hier arg): 0 = the default (64 bins, 16 and 4 blocks),
// 1 = flat 8 x 8 bins without blocks (the first version's traversal), 2 = 64 bins with 16
// blocks only, 3 = 32 bins, 8 and 4 blocks.
void apply_hierarchy(RasterConfig& config, int64_t hierarchy) {
  const int sizes[4][3] = {{64, 16, 4}, {8, 8, 8}, {64, 16, 16}, {32, 8, 4}};
  config.tile_size = sizes[hierarchy][0];
  config.block_size = sizes[hierarchy][1];
  config.sub_block_size = sizes[hierarchy][2];
}

// Args: triangle size in texels, logarithmic (0/1), threads (0 = TBB default), hierarchy.
void BM_RasterDraw(benchmark::State& state) {
  const double size = double(state.range(0));
  const bool logarithmic = state.range(1) != 0;
  RasterConfig config;
  config.threads = int(state.range(2));
  apply_hierarchy(config, state.range(3));
  const MapTarget target{kMapSize, kMapSize, warp_for(logarithmic)};
  const std::vector<ClipTriangle> triangles = make_triangles(target.warp, size);
  ShadowMapRasterizer raster(config, target);
  for (auto _ : state) {
    state.PauseTiming();
    raster.clear();
    state.ResumeTiming();
    raster.draw(triangles);
    benchmark::DoNotOptimize(raster.depth().texels.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kTriangles);
  const CounterGroup counters = raster.counters();
  state.counters["texels/tri"] =
      double(counters.find("traversal.texels_covered")->value) / double(kTriangles);
  for (const char* name : {"traversal.texels_tested", "traversal.sub_blocks_partial",
                           "traversal.blocks_partial", "binner.tile_entries", "depth.passed"}) {
    state.counters[name] = double(counters.find(name)->value) / double(kTriangles);
  }
  state.SetLabel(logarithmic ? "log k=999" : "linear");
}
BENCHMARK(BM_RasterDraw)
    ->ArgNames({"size", "log", "threads", "hier"})
    ->ArgsProduct({{2, 8, 10, 32}, {0, 1}, {1, 0}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

// apps/CMakeLists.txt links benchmark::benchmark (not benchmark_main), so the suite's single main
// lives here; other apps/bench/*.cpp files must not define another.
BENCHMARK_MAIN();
