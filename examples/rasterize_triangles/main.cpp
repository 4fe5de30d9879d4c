// Rasterize your own triangles into a logarithmic shadow map with the simulated hardware, and
// read its counters, depth compression, DRAM traffic and cycles: one call, one rasterization.
//
//   rasterize_triangles [k]     k = (f - n) / n' of the warp (default 20)
#include <logpsm/hw.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

namespace hw = logpsm::hw;

int main(int argc, char** argv) try {
  const double k = argc > 1 ? std::strtod(argv[1], nullptr) : 20.0;
  // A receiver quad over the whole map at depth 0.8 and a caster triangle above it, in the
  // light's clip space after M_s: (s, p, z) = (sh, ph, zh) / w, the map is s, p in [0, 1].
  const auto vertex = [](double s, double p, double z) { return hw::ClipVertex{s, p, z, 1.0}; };
  std::vector<hw::ClipTriangle> triangles = {
      {{vertex(0, 0, 0.8), vertex(1, 0, 0.8), vertex(1, 1, 0.8)}},
      {{vertex(0, 0, 0.8), vertex(1, 1, 0.8), vertex(0, 1, 0.8)}},
      {{vertex(0.2, 0.05, 0.3), vertex(0.7, 0.1, 0.35), vertex(0.4, 0.6, 0.5)}},
  };
  hw::HwConfig config;  // the default design; every key: `logpsm config --list`
  config.raster.exp.entries = 64;
  const hw::MapTarget target{1024, 1024, hw::Warp::from_k(k)};

  const hw::MapReport report = hw::report_map(config, triangles, target);
  std::printf("rasterized %s, %d x %d texels\n", report.rasterized_log ? "log" : "linear",
              target.width, target.height);
  std::printf("texels covered      %llu\n",
              (unsigned long long)report.counters.value("traversal.texels_covered"));
  std::printf("exp-unit rows       %llu\n",
              (unsigned long long)report.counters.value("exp_unit.row_lookups"));
  for (const hw::CompressionReport& c : report.compression)
    std::printf("compression %2dx%-2d  %.2f:1 (warp-aware)\n", c.tile_size, c.tile_size,
                c.ratio(hw::DepthCompressorKind::warp_aware));
  std::printf("depth DRAM traffic  %llu bytes (%llu tile-cache misses)\n",
              (unsigned long long)report.traffic.total_bytes(),
              (unsigned long long)report.traffic.misses);
  std::printf("cycles              %llu (bottleneck: %s), %.0f maps/s\n",
              (unsigned long long)report.timing.total_cycles,
              hw::to_string(report.timing.bottleneck), report.timing.maps_per_second);
  return 0;
} catch (const std::exception& e) {  // logpsm::InputError for a bad configuration or warp
  std::fprintf(stderr, "rasterize_triangles: %s\n", e.what());
  return 2;
}
