// A sweep from one configuration and its axes (sweep/request.h) and the scene resolution it
// shares with the CLI (scene/resolve.h).
#include "logpsm/sweep/request.h"
#include "common/test_files.h"
#include "logpsm/core/error.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/resolve.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::sweep {
namespace {

namespace fs = std::filesystem;

SweepRequest town_request(const fs::path& out) {
  SweepRequest r;
  config::set_config(r.config, "run.algorithms", "p,logp");
  config::set_config(r.config, "lights.count", "3");
  config::set_config(r.config, "view.image", "48x32");
  r.texels = {4096, 16384};
  r.out = out;
  return r;
}

TEST(PrepareSweep, TakesTheAxesAndTheConfigurationAndLoadsEachSceneOnce) {
  const fs::path dir = test::fresh_dir("logpsm_request_test", "axes");
  const fs::path view = dir / "view.json";
  test::write_file(view, R"({"camera": {"fov": 50}})");
  SweepRequest r = town_request(dir / "out");
  r.views = {view.string(), view.string()};
  r.vary = {parse_varied_key("exp.entries=16,256")};
  const PreparedSweep p = prepare_sweep(r);
  ASSERT_EQ(p.scenes.size(), 1u);  // one scene name: loaded once for both views
  ASSERT_EQ(p.config.cases.size(), 2u);
  for (const SweepCase& c : p.config.cases) {
    EXPECT_EQ(c.scene, p.scenes[0].get());
    EXPECT_EQ(c.scene_label, "town");
    EXPECT_EQ(c.view_label, "view");
    // view.image over the view file's size; the file's fov (50 degrees) kept.
    EXPECT_EQ(c.view.width, 48);
    EXPECT_EQ(c.view.height, 32);
    EXPECT_NEAR(c.view.fov_y, 50.0 * 3.14159265358979 / 180.0, 1e-9);
  }
  EXPECT_EQ(p.config.algorithms, (std::vector<std::string>{"p", "logp"}));
  EXPECT_EQ(p.config.texels, (std::vector<uint64_t>{4096, 16384}));
  EXPECT_EQ(p.config.lights, 3);
  ASSERT_EQ(p.config.vary.size(), 1u);
  EXPECT_EQ(p.config.vary[0].values, (std::vector<std::string>{"16", "256"}));
  EXPECT_EQ(p.config.out, dir / "out");
}

TEST(PrepareSweep, DefaultsComeFromTheConfiguration) {
  SweepRequest r;
  config::set_config(r.config, "lights.gammas", "30,60");
  config::set_config(r.config, "shadow.texels", "65536");
  r.out = "unused";
  const PreparedSweep p = prepare_sweep(r);
  ASSERT_EQ(p.config.cases.size(), 1u);
  EXPECT_EQ(p.config.cases[0].view_label, "default");
  EXPECT_EQ(p.config.texels, (std::vector<uint64_t>{65536}));
  EXPECT_EQ(p.config.gammas_deg, (std::vector<double>{30, 60}));
  // The default view of town (procedural.h) at its own size.
  EXPECT_EQ(p.config.cases[0].view.width, default_view("town").width);
}

TEST(PrepareSweep, BadSettingsAreRefusedBeforeAnySceneLoads) {
  int checks = 0;
  const SceneMemoryCheck count = [&](double, const std::string&) { ++checks; };
  SweepRequest r = town_request("unused");
  r.texels = {10};
  EXPECT_THROW(prepare_sweep(r, count), InputError);
  r = town_request("unused");
  r.views = {"no-such-view.json"};
  EXPECT_THROW(prepare_sweep(r, count), InputError);
  r = town_request("unused");
  r.config.scene.image = "0x10";  // past set_config's check: prepare_sweep checks it again
  EXPECT_THROW(prepare_sweep(r, count), InputError);
  EXPECT_EQ(checks, 0);
  EXPECT_THROW(parse_varied_key("exp.entries"), InputError);
  EXPECT_THROW(parse_varied_key("=1,2"), InputError);
}

TEST(ResolveScene, TheMemoryCheckSeesTheSceneBeforeItIsUsed) {
  double seen = 0;
  std::string what;
  SceneOptions options;
  options.scene = "plane-poles";
  const ResolvedScene rs = resolve_scene(options, [&](double bytes, const std::string& w) {
    seen = bytes;
    what = w;
  });
  EXPECT_EQ(rs.label, "plane-poles");
  // scene_bytes' estimate (400 bytes per triangle, 50 per vertex) of the scene it loaded.
  EXPECT_EQ(seen,
            scene_bytes(double(rs.scene.triangle_count()), double(rs.scene.positions.size())));
  EXPECT_NE(what.find("plane-poles"), std::string::npos);
  // A check that refuses stops the resolution with its error.
  EXPECT_THROW(resolve_scene(options, [](double, const std::string& w) { throw InputError(w); }),
               InputError);
  options.scene = "no-such-scene.glb";
  EXPECT_THROW(resolve_scene(options), InputError);
}

}  // namespace
}  // namespace logpsm::sweep
