// `logpsm hw` end to end: exit statuses and the JSON report's shape (the counters tree by unit,
// linear and log side by side). The CLI binary is the build's apps/logpsm next to tests/; when
// it is not built the tests are skipped.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

std::filesystem::path cli_binary() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const std::filesystem::path cli = self.parent_path().parent_path() / "apps" / "logpsm";
  return std::filesystem::exists(cli) ? cli : std::filesystem::path{};
}

// Runs the CLI with `args`, stdout to `out` (or discarded); returns the exit status.
int run(const std::string& args, const std::filesystem::path& out = {}) {
  const std::string command = cli_binary().string() + " " + args + " > " +
                              (out.empty() ? std::string("/dev/null") : out.string()) +
                              " 2> /dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class HwCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (cli_binary().empty()) GTEST_SKIP() << "apps/logpsm not built";
    dir_ = std::filesystem::temp_directory_path() / ("logpsm_hw_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
};

TEST_F(HwCli, BadInputExitsWithStatusTwo) {
  EXPECT_EQ(run("hw --scene plane-poles --texels 64x64 --set raster.bogus=1"), 2);
  EXPECT_EQ(run("hw --scene plane-poles --texels 64x64 --set raster.bin_size=7"), 2);
  EXPECT_EQ(run("hw --scene plane-poles --texels 64x64 --algo no-such-algorithm"), 2);
  EXPECT_EQ(run("hw sweep --scene plane-poles --texels 64x64 --param exp.nope=1,2"), 2);
}

TEST_F(HwCli, SmallPlanePolesRunPrintsTheReportAndHeatmaps) {
  const auto json_path = dir_ / "report.json";
  const auto overdraw = dir_ / "overdraw.exr", visits = dir_ / "visits.exr";
  ASSERT_EQ(run("hw --scene plane-poles --texels 128x128 --image 32x32 --json --dump-overdraw " +
                    overdraw.string() + " --dump-tile-visits " + visits.string(),
                json_path),
            0);
  std::ifstream in(json_path);
  const nlohmann::json doc = nlohmann::json::parse(in);
  for (const char* key : {"scene", "algorithm", "config", "partitions", "total"}) {
    EXPECT_TRUE(doc.contains(key)) << key;
  }
  ASSERT_FALSE(doc["partitions"].empty());
  const nlohmann::json& part = doc["partitions"][0];
  for (const char* side : {"linear", "log"}) {
    ASSERT_TRUE(part.contains(side)) << side;
    const nlohmann::json& counters = part[side]["counters"];
    // The counters tree: one object per unit, 64-bit counts inside.
    for (const char* unit : {"clipper", "setup", "binner", "traversal", "exp_unit", "depth"}) {
      ASSERT_TRUE(counters.contains(unit) && counters[unit].is_object()) << side << " " << unit;
    }
    for (const char* path : {"/traversal/texels_covered", "/traversal/bins_partial",
                             "/traversal/direct_block", "/depth/passed", "/binner/tile_entries",
                             "/exp_unit/row_lookups", "/clipper/triangles_in"}) {
      EXPECT_TRUE(counters.contains(nlohmann::json::json_pointer(path)) &&
                  counters[nlohmann::json::json_pointer(path)].is_number_unsigned())
          << side << path;
    }
    EXPECT_GT(counters["traversal"]["texels_covered"].get<uint64_t>(), 0u) << side;
    EXPECT_TRUE(part[side].contains("compression")) << side;
  }
  EXPECT_GT(std::filesystem::file_size(overdraw), 0u);
  EXPECT_GT(std::filesystem::file_size(visits), 0u);
}

}  // namespace
