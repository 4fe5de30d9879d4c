// Partition culling (Sec. 6.3) must not change any map: the culled triangles cannot touch it.
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"

#include <gtest/gtest.h>

#include <numbers>

namespace logpsm {
namespace {

TEST(PartitionCulling, CulledTrianglesNeverTouchTheMap) {
  const Scene scene = make_town(3);
  const View view = default_view("town");
  PlanInputs in;
  in.view = view;
  const double deg = std::numbers::pi / 180;
  const Vec3 up = glm::normalize(view.up - glm::dot(view.up, view.forward) * view.forward);
  in.light.direction = -(std::cos(70 * deg) * view.forward + std::sin(70 * deg) * up);
  in.scene_bounds = scene.bounds;
  in.texels_total = 512 * 512;
  uint64_t total_culled = 0;
  for (const char* algo : {"zp3+logp", "fp+logp"}) {
    const ShadowPlan plan = build_plan(algo, in);
    for (const Partition& part : plan.partitions) {
      uint64_t culled = 0;
      const auto kept = transform_to_light(scene, part, &culled);
      EXPECT_EQ(kept.size() + culled, scene.triangles.size());
      total_culled += culled;
      // Every triangle, uncull: the same map.
      std::vector<hw::ClipTriangle> all;
      for (const glm::uvec3& t : scene.triangles) {
        hw::ClipTriangle tri;
        for (int k = 0; k < 3; ++k) {
          const Vec4 h = part.light_matrix * Vec4(Vec3(scene.positions[t[k]]), 1.0);
          tri.v[k] = {h.x, h.y, h.z, h.w};
        }
        all.push_back(tri);
      }
      hw::RasterConfig config;
      hw::ShadowMapRasterizer a(config, map_target(part)), b(config, map_target(part));
      a.clear();
      b.clear();
      a.draw(kept);
      b.draw(all);
      EXPECT_EQ(a.depth().texels, b.depth().texels) << algo << " " << part.label;
    }
  }
  EXPECT_GT(total_culled, scene.triangles.size());  // culling does cull
}

}  // namespace
}  // namespace logpsm
