#include "logpsm/scene/resolve.h"

#include "logpsm/core/error.h"
#include "logpsm/scene/gltf_loader.h"
#include "logpsm/scene/procedural.h"

#include <cstdio>
#include <numbers>

namespace logpsm {

namespace fs = std::filesystem;

double scene_bytes(double triangles, double vertices, double file_bytes) {
  // A scene in memory with its BVH, and the light-space copy of its triangles that one map's
  // rasterization needs: about 400 bytes per triangle and 50 per vertex. A glTF file is also
  // held twice while it is parsed (its bytes and tinygltf's buffers).
  return 400.0 * triangles + 50.0 * vertices + 2.0 * file_bytes;
}

ResolvedScene resolve_scene(const SceneOptions& o, const SceneMemoryCheck& check) {
  // The view file before the scene: its values are checked before any heavy work.
  ViewLightSpec spec;
  if (o.view_file) spec = parse_view_light_json(*o.view_file);
  ResolvedScene r;
  View fallback_view;
  const auto require = [&](double bytes, const std::string& what) {
    if (check) check(bytes, what);
  };
  if (is_procedural_name(o.scene)) {
    r.scene = make_procedural(o.scene, o.seed);
    r.label = o.scene;
    fallback_view = default_view(o.scene);
    // Generating is cheap next to what the scene costs later (the BVH, the maps' triangles).
    require(scene_bytes(double(r.scene.triangle_count()), double(r.scene.positions.size())),
            "scene " + o.scene + " (" + std::to_string(r.scene.triangle_count()) + " triangles)");
  } else {
    const fs::path file(o.scene);
    if (!fs::exists(file)) {
      std::string names;
      for (const std::string& name : procedural_names())
        names += (names.empty() ? "" : ", ") + name;
      throw InputError(o.scene + ": no such scene file (procedural scenes: " + names + ")");
    }
    // Refused from the file's size before it is read, and from its accessor counts before any
    // triangle is decoded.
    const std::string name = file.filename().string();
    r.scene = load_gltf(file, [&](const GltfSceneSize& size) {
      char what[160];
      if (size.counted)
        std::snprintf(what, sizeof what, "scene %s (up to %.0f triangles)", name.c_str(),
                      size.triangles);
      else
        std::snprintf(what, sizeof what, "scene file %s (%.0f MB)", name.c_str(),
                      double(size.file_bytes) / 1e6);
      require(scene_bytes(size.triangles, size.vertices, double(size.file_bytes)), what);
    });
    r.label = file.filename().string();
    fallback_view = r.scene.camera ? *r.scene.camera : fit_view_to_bounds(r.scene.bounds);
  }
  spec = merge(spec, o.flags);
  validate(spec);
  r.view = resolve_view(spec, fallback_view);
  Light fallback_light;
  if (r.scene.light) {
    fallback_light = *r.scene.light;
  } else {
    constexpr double deg = std::numbers::pi / 180.0;
    fallback_light.kind = LightKind::directional;
    fallback_light.direction =
        -to_light_from_angles(r.view, kDefaultGammaDeg * deg, kDefaultAzimuthDeg * deg);
  }
  r.light = resolve_light(spec, r.view, fallback_light);
  r.view.validate();
  r.light.validate();
  return r;
}

}  // namespace logpsm
