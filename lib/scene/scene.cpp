// Scene methods. View and Light methods live in view.cpp.
#include "scene/scene.h"

namespace logpsm {

void Scene::compute_bounds() {
  // Only referenced positions count: loaders may keep vertices no triangle uses.
  bounds = Bounds3{};
  for (const glm::uvec3& t : triangles) {
    for (int k = 0; k < 3; ++k) bounds.extend(Vec3(positions[t[k]]));
  }
}

}  // namespace logpsm
