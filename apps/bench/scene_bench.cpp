// Scene workload: the town's shadow map at 2048 x 2048 and 4096 x 4096 with the LogP plan of the
// default frame (light gamma 90, azimuth 60). Three ways to rasterize the same map:
//   mode 0 "log":         logarithmic rasterization (curved edges, row table), the LogPSM way;
//   mode 1 "linear-warp": the same map layout on a linear rasterizer with only the vertices
//                         warped (t = W(p) per vertex, straight edges): the same texels covered
//                         up to the curvature, so log / linear-warp is the cost of log
//                         rasterization at equal work (triangles are cut at w = 1e-3 first);
//   mode 2 "linear-persp": the perspective part alone (the P-like map, t = p), for reference.
// Counters: covered texels per frame and nanoseconds per covered texel.
//   logpsm_bench --benchmark_filter=TownMap --benchmark_repetitions=5
#include "logpsm/param/plan.h"
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <benchmark/benchmark.h>

#include <numbers>

namespace {

using namespace logpsm;

struct TownWorkload {
  Scene scene = make_town(1);
  Partition partition;
  std::vector<hw::ClipTriangle> triangles;
  std::vector<hw::ClipTriangle> vertex_warped;  // equal-work linear layout (render/frame.h)

  TownWorkload() {
    PlanInputs in;
    in.view = default_view("town");
    const double deg = std::numbers::pi / 180;
    in.light.direction = -to_light_from_angles(in.view, 90 * deg, 60 * deg);
    in.scene_bounds = scene.bounds;
    partition = build_plan("logp", in).partitions[0];
    triangles = transform_to_light(scene, partition);
    vertex_warped = logpsm::vertex_warped(triangles, partition.warp);
  }
};

const TownWorkload& town() {
  static const TownWorkload w;
  return w;
}

void TownMap(benchmark::State& state) {
  const TownWorkload& w = town();
  const int mode = int(state.range(0));
  hw::MapTarget target = map_target(w.partition);
  target.width = target.height = int(state.range(1));
  if (mode != 0) target.warp = hw::Warp{};
  const std::vector<hw::ClipTriangle>& tris = mode == 1 ? w.vertex_warped : w.triangles;
  hw::RasterConfig config;
  config.threads = int(state.range(2));
  hw::ShadowMapRasterizer raster(config, target);
  for (auto _ : state) {
    raster.clear();
    raster.draw(tris);
    benchmark::DoNotOptimize(raster.depth().texels.data());
  }
  const hw::CounterGroup counters = raster.counters();
  const hw::Counter* covered = counters.find("traversal.texels_covered");
  const double texels = covered ? double(covered->value) : 0.0;
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(tris.size()));
  state.counters["texels_covered"] = texels;
  state.counters["ns_per_texel"] =
      benchmark::Counter(texels * 1e-9 * double(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(mode == 0 ? "log" : mode == 1 ? "linear-warp" : "linear-persp");
}

BENCHMARK(TownMap)
    ->ArgNames({"mode", "res", "threads"})
    ->ArgsProduct({{0, 1, 2}, {2048, 4096}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
