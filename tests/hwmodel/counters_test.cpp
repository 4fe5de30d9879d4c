#include "logpsm/hw/counters.h"

#include <gtest/gtest.h>

namespace logpsm::hw {
namespace {

CounterGroup make_group(uint64_t tested, uint64_t lookups) {
  CounterGroup root{"raster", {}, {}};
  root.children.push_back({"traversal", {{"texels_tested", "texels", "tested", tested}}, {}});
  root.children.push_back({"exp_unit", {{"row_lookups", "lookups", "rows", lookups}}, {}});
  return root;
}

TEST(Counters, FindFollowsDottedPath) {
  const CounterGroup group = make_group(7, 3);
  ASSERT_NE(group.find("traversal.texels_tested"), nullptr);
  EXPECT_EQ(group.find("traversal.texels_tested")->value, 7u);
  EXPECT_EQ(group.find("exp_unit.row_lookups")->value, 3u);
  EXPECT_EQ(group.find("traversal.missing"), nullptr);
  EXPECT_EQ(group.find("missing.texels_tested"), nullptr);
  EXPECT_EQ(group.find("texels_tested"), nullptr);  // not a counter of the root itself
}

TEST(Counters, AccumulateAddsByNameAndFillsAnEmptyGroup) {
  CounterGroup total;
  total.accumulate(make_group(7, 3));
  total.accumulate(make_group(5, 1));
  EXPECT_EQ(total.name, "raster");
  EXPECT_EQ(total.find("traversal.texels_tested")->value, 12u);
  EXPECT_EQ(total.find("exp_unit.row_lookups")->value, 4u);
  EXPECT_EQ(total.children.size(), 2u);
  EXPECT_EQ(total.find("traversal.texels_tested")->unit, "texels");
}

}  // namespace
}  // namespace logpsm::hw
