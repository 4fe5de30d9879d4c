// `logpsm bench`: flags and the runner.
#include "bench_command.h"
#include "cli_common.h"

#include "input_check.h"
#include "logpsm/core/error.h"
#include "logpsm/scene/view_spec.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace logpsm::app {

CommandHandle add_bench_command(CLI::App& cli) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = cli.add_subcommand(
      "bench",
      "benchmarks: fill rate, map traffic, scene maps, lookup, Embree truth, exp unit, with the "
      "performance targets next to the measured numbers");
  cmd->add_flag("--json", o->json, "print JSON instead of tables");
  cmd->add_flag("--quick", o->quick, "a short run (fewer repetitions, smaller workloads)");
  cmd->add_option(
      "--workload", o->workload,
      "run one workload: fill-rate, map-traffic, scene-map, counted-path, log-ratio, lookup, "
      "truth, exp-unit, render");
  cmd->add_option("--scene", o->scene,
                  "scene-map, counted-path, log-ratio, lookup, truth: town, plane-poles, "
                  "street or FILE.glb");
  cmd->add_option("--light-dir", o->light_dir, "scene-map: the direction the light travels X,Y,Z");
  cmd->add_option("--res", o->res,
                  "scene-map, counted-path, log-ratio: map sizes (e.g. 2048 4096)");
  cmd->add_option("--threads", o->threads, "thread counts (e.g. 1 2)");
  cmd->add_option("--leg", o->legs, "fill-rate: triangle legs in texels");
  cmd->add_option("--mode", o->mode, "fill-rate: linear or log (default both)");
  cmd->add_option("--algo", o->algorithm, "lookup, log-ratio: the plan")->capture_default_str();
  cmd->add_flag("--counters", o->counters,
                "rasterizer workloads: time the hardware model with its event counters (the "
                "classified bin/block/sub-block hierarchy) instead of the functional traversal");
  cmd->add_option("--kernel", o->kernel,
                  "rasterizer workloads: the traversal kernel's widest instruction set: auto (the "
                  "widest this machine runs), avx2 or baseline; the map does not depend on it")
      ->capture_default_str();
  auto* reps = cmd->add_option("--min-reps", o->min_reps,
                               "minimum repetitions, 1..100000 (default 5, quick 2)");
  auto* time = cmd->add_option("--min-time", o->min_time_s,
                               "minimum seconds per measurement, [0, 3600] (default 0.5)");
  auto config = std::make_shared<ConfigFlags>();
  add_config_flags(cmd, *config);
  return {cmd, [o, reps, time, config]() {
            o->raster = resolve_experiment(*config, {}).shadow.raster;
            // Every value before any workload runs.
            if (reps->count() > 0)
              check_integer("--min-reps", o->min_reps, 1, 100000, "repetitions");
            if (time->count() > 0)
              check_number("--min-time", o->min_time_s, NumberRange{0, 3600, false, false, "s"});
            for (const int r : o->res) check_integer("--res", r, 16, 16384, "texels per side");
            for (const int t : o->threads) check_integer("--threads", t, 1, 256, "threads");
            for (const int l : o->legs) check_integer("--leg", l, 1, 1400, "texels");
            if (!o->light_dir.empty()) {
              const Vec3 d = parse_vec3(o->light_dir, "--light-dir");
              if (!(glm::length(d) > 0))
                throw InputError("--light-dir " + o->light_dir +
                                 ": a zero vector has no direction (three finite numbers, not "
                                 "all 0)");
            }
            return run_bench(*o);
          }};
}

}  // namespace logpsm::app
