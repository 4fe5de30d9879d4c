#pragma once
// A test view shared by the robustness geometry cases and the render probe tests (which
// reproduce one of those cases): the eye 2 m above a ground plane at y = 0, looking along -z,
// slightly down; 64 x 48 pixels, fov 60 degrees, near 0.1 m, far 100 m.
#include "logpsm/scene/view_spec.h"

namespace logpsm::test {

inline View ground_view() {
  ViewLightSpec spec;
  spec.camera_position = Vec3(0, 2, 10);
  spec.camera_direction = Vec3(0, -0.15, -1);
  spec.fov_deg = 60;
  spec.near = 0.1;
  spec.far = 100;
  spec.width = 64;
  spec.height = 48;
  return resolve_view(spec, View{});
}

}  // namespace logpsm::test
