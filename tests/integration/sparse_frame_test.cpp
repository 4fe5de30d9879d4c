// Whole frames with sparse maps (raster.page_size; docs/hardware-model.md, "Sparse maps"): the
// marking pass marks the pages the lookups read, so every pixel's answer is the dense frame's,
// bit for bit, while the rasterizer covers fewer texels; a partition no pixel reads has no page
// marked and nothing rasterized; a view of one pixel marks one page.
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"
#include "logpsm/truth/ray_caster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace logpsm {
namespace {

// The town at its default view, a 96 x 96 image, the sun at gamma 70 degrees.
struct Town {
  Scene scene = make_procedural("town", 1);
  View view;
  Light light;
  Town() {
    view = default_view("town");
    view.width = view.height = 96;
    light.direction = -to_light_from_angles(view, 70 * std::numbers::pi / 180, 0.4);
  }
};

TEST(SparseFrame, LookupsEqualTheDenseFrameWithFewerTexelsRasterized) {
  const Town town;
  const RayCaster caster(town.scene);
  const EyeFrame eye = trace_eye_frame(caster, town.view, town.light);
  ASSERT_GT(eye.visible_pixels, 1000u);
  int unselected = 0;  // partitions no pixel reads, over the algorithms
  for (const std::string algorithm : {"logp", "zp8+logp", "fpcs+logp"}) {
    ShadowSettings dense;
    dense.texels = 1u << 18;
    ShadowSettings sparse = dense;
    sparse.raster.page_size = 64;
    const MemoryModelConfig memory;
    const AlgorithmFrame d = render_algorithm(algorithm, town.scene, eye, dense, &memory);
    const AlgorithmFrame s = render_algorithm(algorithm, town.scene, eye, sparse, &memory);
    ASSERT_EQ(s.lit, d.lit) << algorithm;  // every pixel's answer, bit for bit
    EXPECT_EQ(s.mismatch.false_lit, d.mismatch.false_lit) << algorithm;
    EXPECT_EQ(s.mismatch.false_shadow, d.mismatch.false_shadow) << algorithm;
    ASSERT_EQ(s.partition_pages.size(), s.plan.partitions.size()) << algorithm;
    EXPECT_TRUE(d.partition_pages.empty());
    uint64_t marked = 0, total = 0;
    for (size_t i = 0; i < s.plan.partitions.size(); ++i) {
      const Partition& part = s.plan.partitions[i];
      // ceil(res / 64) pages a side (page_table.h).
      EXPECT_EQ(s.partition_pages[i],
                uint64_t((part.res_s + 63) / 64) * uint64_t((part.res_t + 63) / 64));
      EXPECT_LE(s.partition_pages_marked[i], s.partition_pages[i]);
      marked += s.partition_pages_marked[i];
      total += s.partition_pages[i];
      // Marked pages are rasterized as in the dense map, the others not at all.
      EXPECT_LE(s.partition_counters[i].value("traversal.texels_covered"),
                d.partition_counters[i].value("traversal.texels_covered"));
      bool selected = false;
      for (const float p : s.partition)
        if (p == float(i)) selected = true;
      if (!selected) {
        ++unselected;
        EXPECT_EQ(s.partition_pages_marked[i], 0u) << algorithm << " partition " << i;
        EXPECT_EQ(s.partition_counters[i].value("traversal.texels_covered"), 0u);
      }
    }
    EXPECT_GT(marked, 0u) << algorithm;
    EXPECT_LT(marked, total) << algorithm;  // the view reads part of the maps
    EXPECT_LT(s.counters.value("traversal.texels_covered"),
              d.counters.value("traversal.texels_covered"))
        << algorithm;
    EXPECT_LE(s.depth_dram_bytes, d.depth_dram_bytes) << algorithm;
  }
  EXPECT_GT(unselected, 0);  // the case of a partition the view does not read is reached
}

// A view of one pixel: one page of the partition it selects is marked, nothing else, and the
// pixel's answer is the dense frame's.
TEST(SparseFrame, AOnePixelViewMarksOnePage) {
  Town town;
  town.view.width = town.view.height = 1;
  const RayCaster caster(town.scene);
  const EyeFrame eye = trace_eye_frame(caster, town.view, town.light);
  ASSERT_EQ(eye.visible_pixels, 1u);
  ShadowSettings dense;
  dense.texels = 1u << 16;
  ShadowSettings sparse = dense;
  sparse.raster.page_size = 64;  // the least: the bin size
  for (const std::string algorithm : {"logp", "zp8+logp"}) {
    const AlgorithmFrame d = render_algorithm(algorithm, town.scene, eye, dense);
    const AlgorithmFrame s = render_algorithm(algorithm, town.scene, eye, sparse);
    EXPECT_EQ(s.lit, d.lit) << algorithm;
    uint64_t marked = 0;
    for (const uint64_t m : s.partition_pages_marked) marked += m;
    EXPECT_EQ(marked, 1u) << algorithm;
    // Only the marked page is written: at most its 64 x 64 texels hold a depth (texels_covered
    // counts each triangle's coverage, overdraw included, so it may exceed that).
    uint64_t written = 0;
    for (const hw::DepthMap& map : s.maps)
      for (const uint32_t z : map.texels) written += z != map.max_value();
    EXPECT_GT(written, 0u) << algorithm;
    EXPECT_LE(written, uint64_t(64 * 64)) << algorithm;
  }
}

}  // namespace
}  // namespace logpsm
