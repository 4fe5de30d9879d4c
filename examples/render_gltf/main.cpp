// Render a glTF scene's shadows with a shadow-map algorithm and check them against Embree's
// ray-cast truth: the mismatch, its n . l-weighted form and the storage error m_d.
//
//   render_gltf SCENE.glb [ALGORITHM [TEXELS]]     (default: logp, 1048576 texels)
#include <logpsm/logpsm.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: render_gltf SCENE.glb [ALGORITHM [TEXELS]]\n");
    return 2;
  }
  logpsm::SceneOptions options;
  options.scene = argv[1];  // a .gltf/.glb file, or a procedural name such as "town"
  const std::string algorithm = argc > 2 ? argv[2] : "logp";
  // The scene, its camera (or a view fitted to its bounds) and its light (or the default one).
  const logpsm::ResolvedScene resolved = logpsm::resolve_scene(options);

  logpsm::ShadowSettings settings;
  if (argc > 3) settings.texels = std::strtoull(argv[3], nullptr, 10);
  // The eye pass and the truth once; any number of algorithms can be rendered against them.
  const logpsm::RayCaster caster(resolved.scene);
  const logpsm::EyeFrame eye = logpsm::trace_eye_frame(caster, resolved.view, resolved.light);
  const logpsm::AlgorithmFrame frame =
      logpsm::render_algorithm(algorithm, resolved.scene, eye, settings);

  std::printf("%s: %zu triangles, %d x %d pixels, %llu visible\n", resolved.label.c_str(),
              resolved.scene.triangle_count(), eye.view.width, eye.view.height,
              (unsigned long long)eye.visible_pixels);
  std::printf("%s with %zu partition(s): mismatch %.4f%% of visible pixels, weighted %.4f%%\n",
              algorithm.c_str(), frame.plan.partitions.size(), 100.0 * frame.mismatch.fraction(),
              100.0 * frame.weighted.fraction);
  std::printf("m_d: mean %.3g, p95 %.3g, max %.3g\n", frame.m_d_stats.mean, frame.m_d_stats.p95,
              frame.m_d_stats.max);
  return 0;
} catch (const logpsm::InputError& e) {  // a bad scene file, name or setting
  std::fprintf(stderr, "render_gltf: %s\n", e.what());
  return 2;
} catch (const std::exception& e) {
  std::fprintf(stderr, "render_gltf: %s\n", e.what());
  return 1;
}
