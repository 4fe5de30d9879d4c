// HwConfig: defaults (docs/hardware-model.md, "Configuration"), dotted overrides, JSON files
// (nested and dotted), unknown keys and range errors naming the key and its unit, and boundaries at
// N-1 / N.
#include "logpsm/hw/hw_config.h"

#include "logpsm/core/error.h"

#include <gtest/gtest.h>

#include <string>

namespace logpsm::hw {
namespace {

// The message of the InputError thrown by f ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(HwConfig, DefaultsAreTheIssuesAndValid) {
  const HwConfig c;
  EXPECT_NO_THROW(validate(c));
  // 64x64 bins, 16x16 and 4x4 blocks, 8 sub-texel bits, depth 24, table_lerp N = 256 (the table
  // size the error-neutrality measurement needs: docs/hardware-model.md, "Exp unit").
  EXPECT_EQ(c.raster.tile_size, 64);
  EXPECT_EQ(c.raster.block_size, 16);
  EXPECT_EQ(c.raster.sub_block_size, 4);
  EXPECT_EQ(c.raster.subtexel_bits, 8);
  EXPECT_EQ(c.raster.depth_bits, 24);
  EXPECT_EQ(get_hw_config(c, "exp.mode"), "table_lerp");
  EXPECT_EQ(c.raster.exp.entries, 256);
  EXPECT_EQ(get_hw_config(c, "depth.compressor"), "warp_aware");
  // Every key round-trips its default through set/get.
  for (const HwConfigKey& key : hw_config_keys()) {
    HwConfig copy;
    set_hw_config(copy, key.key, key.default_value);
    EXPECT_EQ(get_hw_config(copy, key.key), key.default_value) << key.key;
    EXPECT_FALSE(key.description.empty()) << key.key;
  }
}

TEST(HwConfig, OverridesSetTypedFields) {
  HwConfig c;
  apply_hw_override(c, "exp.entries=32");
  apply_hw_override(c, "exp.bits=16");
  apply_hw_override(c, "exp.mode=table");
  apply_hw_override(c, "raster.bin_size=128");
  apply_hw_override(c, "memory.fast_clear=false");
  apply_hw_override(c, "clipper.w_epsilon=1e-4");
  EXPECT_EQ(c.raster.exp.entries, 32);
  EXPECT_EQ(c.raster.exp.output_bits, 16);
  EXPECT_EQ(c.raster.exp.mode, ExpMode::table);
  EXPECT_EQ(c.raster.tile_size, 128);
  EXPECT_FALSE(c.memory.fast_clear);
  EXPECT_EQ(c.raster.clip_w_epsilon, 1e-4);
  EXPECT_NO_THROW(validate(c));
}

TEST(HwConfig, UnknownKeysAndBadValuesAreErrors) {
  HwConfig c;
  std::string e = error_of([&] { apply_hw_override(c, "exp.entrys=32"); });
  EXPECT_NE(e.find("unknown key \"exp.entrys\""), std::string::npos) << e;
  EXPECT_NE(e.find("exp.entries"), std::string::npos) << "lists the valid keys: " << e;
  e = error_of([&] { apply_hw_override(c, "exp.entries"); });
  EXPECT_NE(e.find("key=value"), std::string::npos) << e;
  e = error_of([&] { apply_hw_override(c, "exp.entries=3x"); });
  EXPECT_NE(e.find("not an integer"), std::string::npos) << e;
  e = error_of([&] { apply_hw_override(c, "exp.mode=cubic"); });
  EXPECT_NE(e.find("exp.mode"), std::string::npos) << e;
  e = error_of([&] { apply_hw_override(c, "memory.fast_clear=yes"); });
  EXPECT_NE(e.find("true or false"), std::string::npos) << e;
  e = error_of([&] { apply_hw_override(c, "memory.tile_cache_bytes=-1"); });
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

// Boundaries at N-1 / N; the message names the key and the unit.
TEST(HwConfig, RangesNameKeyAndUnit) {
  struct Case {
    const char* assignment;
    bool valid;
    const char* unit;
  };
  const Case cases[] = {{"raster.bin_size=8", true, ""},
                        {"raster.bin_size=4", false, "texels"},
                        {"raster.bin_size=128", true, ""},
                        {"raster.bin_size=256", false, "texels"},
                        {"raster.bin_size=48", false, "texels"},
                        {"raster.block_size=256", false, "texels"},
                        {"raster.sub_block_size=1", false, "texels"},
                        {"setup.subtexel_bits=16", true, ""},
                        {"setup.subtexel_bits=17", false, "bits"},
                        {"depth.bits=24", true, ""},
                        {"depth.bits=32", true, ""},
                        {"depth.bits=16", false, "bits"},
                        {"depth.tile=16", true, ""},
                        {"depth.tile=32", false, "texels"},
                        {"exp.bits=52", true, ""},
                        {"exp.bits=53", false, "bits"},
                        {"memory.tile_cache_bytes=256", true, ""},
                        {"memory.tile_cache_bytes=255", false, "bytes"},
                        {"memory.texture_cache_bytes=1000", false, "bytes"},
                        {"memory.texture_cache_ways=0", false, "ways"}};
  for (const Case& k : cases) {
    HwConfig c;
    const std::string assignment = k.assignment;
    const std::string key = assignment.substr(0, assignment.find('='));
    const std::string e = error_of([&] {
      apply_hw_override(c, assignment);
      validate(c);
    });
    if (k.valid) {
      EXPECT_EQ(e, "") << assignment;
    } else {
      EXPECT_NE(e.find(key), std::string::npos) << assignment << ": " << e;
      EXPECT_NE(e.find(k.unit), std::string::npos) << assignment << ": " << e;
    }
  }
  // exp.entries is range-checked when set: 0 and 2^20 + 1 are refused, 1 accepted.
  HwConfig c;
  EXPECT_NE(error_of([&] { apply_hw_override(c, "exp.entries=0"); }).find("entries"),
            std::string::npos);
  EXPECT_NE(error_of([&] { apply_hw_override(c, "exp.entries=1048577"); }), "");
  EXPECT_EQ(error_of([&] { apply_hw_override(c, "exp.entries=1"); }), "");
}

TEST(HwConfig, JsonNestedAndDottedKeys) {
  const HwConfig c = parse_hw_config_json(
      R"({"exp": {"entries": 128, "mode": "exact"}, "raster.bin_size": 32,
          "memory": {"fast_clear": false, "tile_cache_bytes": 4096.0}})");
  EXPECT_EQ(c.raster.exp.entries, 128);
  EXPECT_EQ(c.raster.exp.mode, ExpMode::exact);
  EXPECT_EQ(c.raster.tile_size, 32);
  EXPECT_FALSE(c.memory.fast_clear);
  EXPECT_EQ(c.memory.tile_cache_bytes, 4096u);
  EXPECT_NE(
      error_of([] { parse_hw_config_json(R"({"exp": {"entires": 1}})"); }).find("exp.entires"),
      std::string::npos);
  EXPECT_NE(error_of([] { parse_hw_config_json(R"({"exp": [1, 2]})"); }), "");
  EXPECT_NE(error_of([] { parse_hw_config_json("{not json"); }).find("JSON"), std::string::npos);
  EXPECT_NE(error_of([] { parse_hw_config_json(R"({"depth": {"bits": 16}})"); }).find("depth.bits"),
            std::string::npos);
  // The dump parses back to the same configuration.
  const HwConfig again = parse_hw_config_json(hw_config_json(c));
  for (const HwConfigKey& key : hw_config_keys()) {
    EXPECT_EQ(get_hw_config(again, key.key), get_hw_config(c, key.key)) << key.key;
  }
}

}  // namespace
}  // namespace logpsm::hw
