// The experiment configuration's registry: every key round-trips, JSON files and overrides set
// the same fields, and bad input names the key.
#include "logpsm/config/experiment.h"

#include "logpsm/core/error.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <set>

namespace logpsm::config {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentConfig, EveryKeyIsDescribedAndRoundTripsItsDefault) {
  std::set<std::string> names;
  for (const ConfigKey& k : config_keys()) {
    EXPECT_TRUE(names.insert(k.key).second) << "twice: " << k.key;
    EXPECT_NE(k.key.find('.'), std::string::npos) << k.key;
    EXPECT_FALSE(k.type.empty()) << k.key;
    EXPECT_FALSE(k.range.empty()) << k.key;
    EXPECT_FALSE(k.description.empty()) << k.key;
    ExperimentConfig c;
    set_config(c, k.key, k.default_value);
    EXPECT_EQ(get_config(c, k.key), k.default_value) << k.key;
  }
  // Every hardware key is in the registry, with the hardware model's default.
  for (const hw::HwConfigKey& hk : hw::hw_config_keys()) {
    const ConfigKey* k = find_config_key(hk.key);
    ASSERT_NE(k, nullptr) << hk.key;
    EXPECT_EQ(k->default_value, hk.default_value);
  }
}

TEST(ExperimentConfig, KeysSetTheFieldsTheyName) {
  ExperimentConfig c;
  apply_config_override(c, "exp.entries=64");
  apply_config_override(c, "shadow.alpha=0.25");
  apply_config_override(c, "shadow.texels=512x256");
  apply_config_override(c, "run.algorithms=p,logp");
  apply_config_override(c, "depth.compressor=raw");
  apply_config_override(c, "lights.gammas=10,20.5");
  EXPECT_EQ(c.shadow.raster.exp.entries, 64);
  EXPECT_EQ(c.hw().raster.exp.entries, 64);
  EXPECT_EQ(c.shadow.alpha, 0.25);
  EXPECT_EQ(c.shadow.texels, 512u * 256u);
  EXPECT_EQ(c.algorithms, (std::vector<std::string>{"p", "logp"}));
  EXPECT_EQ(c.compression.compressor, hw::DepthCompressorKind::raw);
  EXPECT_EQ(c.lights.gammas_deg, (std::vector<double>{10, 20.5}));
  // The resolved form parses back to the same configuration.
  const ExperimentConfig again = parse_config_json(config_json(c));
  for (const ConfigKey& k : config_keys())
    EXPECT_EQ(get_config(again, k.key), get_config(c, k.key)) << k.key;
  // Nested objects, dotted keys and lists in a file.
  const ExperimentConfig f = parse_config_json(
      R"({"exp": {"entries": 32, "mode": "table"}, "shadow.bias_slope": 0.1,
          "run": {"algorithms": ["standard", "fpcs+logp"]}})");
  EXPECT_EQ(f.shadow.raster.exp.entries, 32);
  EXPECT_EQ(f.shadow.raster.exp.mode, hw::ExpMode::table);
  EXPECT_EQ(f.shadow.bias_slope, 0.1);
  EXPECT_EQ(f.algorithms, (std::vector<std::string>{"standard", "fpcs+logp"}));
}

TEST(ExperimentConfig, BadInputNamesTheKey) {
  ExperimentConfig c;
  const std::string unknown = error_of([&] { set_config(c, "exp.entires", "3"); });
  EXPECT_NE(unknown.find("exp.entires"), std::string::npos);
  EXPECT_NE(unknown.find("exp.entries"), std::string::npos) << "suggests the section's keys";
  EXPECT_NE(error_of([&] { set_config(c, "shadow.alpha", "1"); }).find("shadow.alpha"),
            std::string::npos);
  EXPECT_NE(error_of([&] { set_config(c, "shadow.alpha", "x"); }).find("(0, 1)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { set_config(c, "exp.entries", "0"); }).find("exp.entries"),
            std::string::npos);
  EXPECT_NE(error_of([&] { set_config(c, "light.direction", "1,2"); }).find("X,Y,Z"),
            std::string::npos);
  EXPECT_NE(error_of([&] { apply_config_override(c, "exp.entries"); }).find("key=value"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_config_json(R"({"exp.entries": 8, "exp": {"entries": 16}})");
            }).find("twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config_json(R"({"depth": {"bits": 16}})"); }).find("depth.bits"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config_json(R"({"run.algorithms": "p,p"})"); }).find("twice"),
            std::string::npos);
}

TEST(ExperimentConfig, RunKeysAreThoseThatChangeAResult) {
  const std::vector<std::string> keys = run_config_keys();
  const std::set<std::string> set(keys.begin(), keys.end());
  EXPECT_TRUE(set.count("exp.entries"));
  EXPECT_TRUE(set.count("shadow.alpha"));
  EXPECT_TRUE(set.count("depth.compressor"));
  EXPECT_FALSE(set.count("raster.threads")) << "threads never change a result";
  EXPECT_FALSE(set.count("scene.name")) << "a sweep's own axis";
  EXPECT_FALSE(set.count("shadow.texels")) << "a sweep's own axis";
  EXPECT_TRUE(find_config_key("exp.bits")->log_maps_only);
  EXPECT_FALSE(find_config_key("raster.bin_size")->log_maps_only);
}

// docs/configuration.md's table lists every key of the registry with its default, and no other.
TEST(ExperimentConfig, TheDocumentedTableIsTheRegistry) {
  std::ifstream f(std::string(LOGPSM_SOURCE_DIR) + "/docs/configuration.md");
  ASSERT_TRUE(f) << "docs/configuration.md";
  std::map<std::string, std::string> documented;  // key -> default
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const size_t end = line.find('`', 3);
    const std::string key = line.substr(3, end - 3);
    // | `key` | type | default | ...: the third cell.
    size_t a = line.find('|', end);
    a = line.find('|', a + 1);
    const size_t b = line.find('|', a + 1);
    std::string value = line.substr(a + 1, b - a - 1);
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    while (!value.empty() && value.back() == ' ') value.pop_back();
    if (value.size() >= 2 && value.front() == '`') value = value.substr(1, value.size() - 2);
    documented[key] = value;
  }
  for (const ConfigKey& k : config_keys()) {
    ASSERT_TRUE(documented.count(k.key)) << k.key << " is not in docs/configuration.md";
    EXPECT_EQ(documented[k.key], k.default_value) << k.key;
    documented.erase(k.key);
  }
  for (const auto& [key, value] : documented) ADD_FAILURE() << "documented, not a key: " << key;
}

}  // namespace
}  // namespace logpsm::config
