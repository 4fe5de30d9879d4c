#include "commands.h"
#include "input_check.h"
#include "memory_limit.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/render/report.h"
#include "logpsm/scene/gltf_loader.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/truth/ray_caster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace logpsm::app {

namespace fs = std::filesystem;

ResolvedScene resolve_scene_checked(const SceneOptions& o) {
  return resolve_scene(o, [](double bytes, const std::string& what) {
    require_memory(bytes, what, "use a smaller scene, or raise the limit");
  });
}

namespace {

// Before the BVH is built: the scene alone passed resolve_scene's check, the frames are added
// here (every algorithm's frame is kept until the outputs are written, its maps are not).
void check_memory(const ResolvedScene& rs, const RenderOptions& o) {
  const double pixels = double(rs.view.width) * double(rs.view.height);
  require_memory(scene_bytes(double(rs.scene.triangle_count()), double(rs.scene.positions.size())) +
                     frame_bytes(pixels, o.algorithms.size(), double(o.settings.texels)),
                 "this run",
                 "lower --image, --texels or the number of algorithms, or raise the limit");
}

// The headline is the shading-weighted mismatch (docs/outputs.md), the raw count beside it;
// m_d's p95 over pixels where it is defined, and its perspective part.
void print_summary(const std::vector<std::string>& algorithms,
                   const std::vector<AlgorithmFrame>& frames, const EyeFrame& eye) {
  std::printf("%-10s %11s %10s %10s %10s %9s %9s %9s %8s %8s %8s\n", "algorithm", "texels", "S",
              "weighted%", "mismatch%", "max m_d", "p95 m_d", "p95 persp", "plan s", "raster s",
              "lookup s");
  for (size_t i = 0; i < frames.size(); ++i) {
    const AlgorithmFrame& f = frames[i];
    uint64_t texels = 0;
    for (const Partition& p : f.plan.partitions) texels += uint64_t(p.res_s) * uint64_t(p.res_t);
    std::printf("%-10s %11llu %10.4g %10.3f %10.3f %9.3g %9.3g %9.3g %8.3f %8.3f %8.3f\n",
                algorithms[i].c_str(), static_cast<unsigned long long>(texels),
                f.plan.storage_factor, 100.0 * f.weighted.fraction, 100.0 * f.mismatch.fraction(),
                f.m_d_stats.max, f.m_d_stats.p95, f.persp_d_stats.p95, f.seconds.plan,
                f.seconds.transform + f.seconds.raster, f.seconds.lookup + f.seconds.metrics);
  }
  std::printf("eye pass %.3f s, truth %.3f s, %llu visible pixels\n", eye.seconds.eye,
              eye.seconds.truth, static_cast<unsigned long long>(eye.visible_pixels));
}

}  // namespace

int run_render(const RenderOptions& o) {
  if (o.out.empty()) throw InputError("render: --out DIR is required");
  // Every value before any work is done: names, settings, the output folder.
  check_algorithm_names(o.algorithms, "--algo");
  check_shadow_settings(o.settings);
  check_output_folder(o.out, "--out");
  const ResolvedScene rs = resolve_scene_checked(o.scene);
  check_memory(rs, o);
  {
    // The plan's precision limits, before the BVH and the eye pass.
    PlanInputs limits;
    limits.view = rs.view;
    limits.scene_bounds = rs.scene.bounds;
    limits.clip_to_scene = o.settings.clip_to_scene;
    check_plan_precision(limits);
  }
  std::vector<std::string> warnings;
  for (const std::string& w : summarize_warnings(rs.scene.warnings))
    warnings.push_back("scene " + rs.label + ": " + w);

  const RayCaster caster(rs.scene, o.settings.raster.threads);
  const EyeFrame eye = trace_eye_frame(caster, rs.view, rs.light);
  if (eye.visible_pixels == 0)
    throw InputError("the view sees no geometry of " + rs.label +
                     " (check the camera position and direction)");
  // Every algorithm is rendered before anything is written, so a bad input found late (a view
  // that contains none of the scene, say) leaves no partial output behind.
  std::vector<AlgorithmFrame> frames;
  const MemoryModelConfig memory{o.configuration.compression, o.configuration.memory};
  for (const std::string& algo : o.algorithms) {
    frames.push_back(
        render_algorithm(algo, rs.scene, eye, o.settings, o.memory_model ? &memory : nullptr));
    // The depth maps served the lookup inside render_algorithm and nothing after it reads them:
    // kept until every algorithm is written they would cost 4 bytes per texel per algorithm.
    frames.back().maps = {};
  }
  for (size_t i = 0; i < frames.size(); ++i)
    for (std::string& w : plan_warnings(o.algorithms[i], frames[i].plan))
      warnings.push_back(std::move(w));
  create_output_folder(o.out, "--out");
  for (size_t i = 0; i < frames.size(); ++i)
    write_algorithm_images(o.out / o.algorithms[i], eye, frames[i], o.settings.edge_radius);
  RunDescription run;
  run.scene = rs.label;
  run.seed = o.scene.seed;
  run.triangles = rs.scene.triangle_count();
  run.settings = o.settings;
  run.warnings = warnings;
  run.configuration_json = config::config_json(o.configuration);
  run.timing = o.configuration.timing;
  write_text_atomically(o.out / "report.json", report_json(run, eye, o.algorithms, frames));
  // Every file is in place: a killed run's leftovers of these same files can go.
  std::vector<fs::path> written{o.out / "report.json"};
  for (const std::string& algo : o.algorithms)
    for (const char* name : {"frame.exr", "md.png", "shadow.png", "truth.png", "mismatch.png"})
      written.push_back(o.out / algo / name);
  remove_stale_temporaries(written);
  if (!o.quiet) {
    print_summary(o.algorithms, frames, eye);
    for (const std::string& w : warnings) std::fprintf(stderr, "logpsm: warning: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace logpsm::app
