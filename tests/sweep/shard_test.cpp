// lib/sweep shards and merge (shard.h), and the versioned formats the sweep's readers check
// (core/schema.h).
#include "logpsm/sweep/shard.h"
#include "common/test_files.h"
#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
#include "logpsm/core/version.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/sweep.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace logpsm::sweep {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  return test::fresh_dir("logpsm_shard_test", name);
}
using test::slurp;

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The InputError's message of `f`, or "(no error)".
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Shard, ParsesKOfNAndRefusesEverythingElse) {
  EXPECT_EQ(parse_shard("1/3"), (ShardSpec{1, 3}));
  EXPECT_EQ(parse_shard("3/3"), (ShardSpec{3, 3}));
  EXPECT_EQ(parse_shard("1/1"), (ShardSpec{1, 1}));
  for (const char* bad : {"0/2", "3/2", "1/0", "a/b", "1", "1/", "/2", "-1/2", "1/2/3", " 1/2",
                          "1/2x", "99999999999/1"})
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  const std::string m = input_error([] { parse_shard("3/2"); });
  EXPECT_NE(m.find("--shard 3/2"), std::string::npos) << m;
  EXPECT_NE(m.find("1 <= K <= N"), std::string::npos) << m;
}

TEST(Shard, EveryGroupIsInExactlyOneShard) {
  for (int n = 1; n <= 5; ++n)
    for (size_t g = 0; g < 23; ++g) {
      int holders = 0;
      for (int k = 1; k <= n; ++k) holders += shard_holds_group({k, n}, g);
      EXPECT_EQ(holders, 1) << g << " of " << n;
    }
}

TEST(Formats, CsvLineRoundTripsAndAFutureVersionIsRefused) {
  const std::string line = csv_schema_line(kRunsSchema);
  EXPECT_EQ(line, "# schema=logpsm.runs version=1 tool=logpsm " + std::string(version()));
  const auto found = parse_csv_schema_line(line, "runs.csv");
  ASSERT_TRUE(found);
  EXPECT_EQ(found->name, "logpsm.runs");
  EXPECT_EQ(found->version, 1);
  EXPECT_EQ(found->tool, tool_version());
  EXPECT_NO_THROW(check_schema("runs.csv", *found, kRunsSchema));
  EXPECT_FALSE(parse_csv_schema_line("scene,view", "runs.csv"));
  EXPECT_THROW(parse_csv_schema_line("# schema=logpsm.runs version=x", "runs.csv"), InputError);

  // A file of a later version: the message names the file, what it holds and what is read.
  const fs::path d = fresh_dir("formats");
  write(d / "runs.csv", "# schema=logpsm.runs version=2 tool=logpsm 9.0.0\nscene,view\na,b\n");
  const std::string m = input_error([&] { read_csv(d / "runs.csv", &kRunsSchema); });
  EXPECT_NE(m.find("runs.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("logpsm.runs version 2"), std::string::npos) << m;
  EXPECT_NE(m.find("written by logpsm 9.0.0"), std::string::npos) << m;
  EXPECT_NE(m.find("versions 1 to 1"), std::string::npos) << m;
  // Without an expected format, the reader checks against the one of that name it writes.
  EXPECT_THROW(read_csv(d / "runs.csv"), InputError);
  // The resume's appender refuses it too, and leaves the file as it was.
  CsvAppender a;
  EXPECT_THROW(a.open(d / "runs.csv", kRunsSchema, {"scene", "view"}), InputError);
  EXPECT_EQ(slurp(d / "runs.csv"),
            "# schema=logpsm.runs version=2 tool=logpsm 9.0.0\nscene,view\na,b\n");
  // Another format where runs.csv is expected, and a format logpsm never writes.
  write(d / "x.csv", csv_schema_line(kCdfSchema) + "\nscene\na\n");
  EXPECT_THROW(read_csv(d / "x.csv", &kRunsSchema), InputError);
  write(d / "y.csv", "# schema=other.thing version=1\nscene\na\n");
  EXPECT_THROW(read_csv(d / "y.csv"), InputError);
  // The current version, and a file from before formats were versioned, are read.
  write(d / "now.csv", csv_text(kRunsSchema, {"scene", "view"}, {{"a", "b"}}));
  const CsvTable t = read_csv(d / "now.csv", &kRunsSchema);
  ASSERT_TRUE(t.schema);
  EXPECT_EQ(t.schema->version, kRunsSchema.version);
  EXPECT_EQ(t.header, (std::vector<std::string>{"scene", "view"}));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][1], "b");
  write(d / "old.csv", "scene,view\na,b\n");
  EXPECT_EQ(read_csv(d / "old.csv", &kRunsSchema).rows.size(), 1u);
  fs::remove_all(d);
}

TEST(Formats, JsonRecordRoundTripsAndAFutureVersionIsRefused) {
  using Json = nlohmann::ordered_json;
  Json doc;
  doc["format"] = format_json<Json>(kSweepSchema);
  EXPECT_EQ(doc["format"]["schema"], "logpsm.sweep");
  EXPECT_EQ(doc["format"]["tool"], tool_version());
  EXPECT_NO_THROW(check_json_schema("sweep.json", Json::parse(doc.dump()), kSweepSchema));
  EXPECT_NO_THROW(check_json_schema("sweep.json", Json::object(), kSweepSchema));
  doc["format"]["version"] = kSweepSchema.version + 1;
  const std::string m = input_error([&] { check_json_schema("sweep.json", doc, kSweepSchema); });
  EXPECT_NE(m.find("sweep.json: holds logpsm.sweep version 2"), std::string::npos) << m;
  EXPECT_THROW(check_json_schema("sweep.json", doc, kReportSchema), InputError);
}

SweepConfig small_config(const Scene& scene, const fs::path& out) {
  SweepConfig c;
  SweepCase sc;
  sc.scene_label = "plane-poles";
  sc.view_label = "default";
  sc.scene = &scene;
  sc.view = default_view("plane-poles");
  sc.view.width = sc.view.height = 40;
  c.cases = {sc};
  c.algorithms = {"standard", "logp"};
  c.texels = {4096, 16384};
  c.lights = 4;  // with 3 shards, shard 1/3 holds lights 0 and 3
  c.seed = 5;
  c.settings.raster.threads = 2;
  c.out = out;
  return c;
}

// Every file under `dir` (relative paths), the sweep's lock aside.
std::set<std::string> files_under(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != ".sweep.lock")
      out.insert(fs::relative(e.path(), dir).generic_string());
  return out;
}

// runs.csv's lines with the timing columns (names ending in _s) blanked.
std::vector<std::string> rows_without_timings(const fs::path& csv) {
  const CsvTable t = read_csv(csv, &kRunsSchema);
  std::vector<std::string> out{join_csv(t.header)};
  for (std::vector<std::string> r : t.rows) {
    for (size_t i = 0; i < t.header.size(); ++i)
      if (t.header[i].ends_with("_s")) r[i] = "";
    out.push_back(join_csv(r));
  }
  return out;
}

// The JSON without its "timings_s" objects (they differ between runs).
nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("timings_s");
    for (auto& [k, v] : j.items()) v = without_timings(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = without_timings(v);
  }
  return j;
}

TEST(Merge, ThreeShardsGiveTheUnshardedSweep) {
  const Scene scene = make_plane_poles(1);
  const fs::path root = fresh_dir("merge");
  const fs::path whole = root / "whole", merged = root / "merged";
  const SweepSummary all = run_sweep(small_config(scene, whole));
  EXPECT_EQ(all.rows, 16u);  // 4 lights x 2 algorithms x 2 budgets
  std::vector<fs::path> shards;
  size_t shard_rows = 0;
  for (int k : {3, 1, 2}) {  // any order
    SweepConfig c = small_config(scene, root / ("shard" + std::to_string(k)));
    c.shard = ShardSpec{k, 3};
    const SweepSummary s = run_sweep(c);
    // Light groups g with g mod 3 = k - 1: shard 1 holds lights 0 and 3, the others one light.
    EXPECT_EQ(s.rows, k == 1 ? 8u : 4u) << k;
    shard_rows += s.rows;
    shards.push_back(c.out);
    const auto j = nlohmann::json::parse(slurp(c.out / "sweep.json"));
    EXPECT_EQ(j["shard"]["index"], k);
    EXPECT_EQ(j["shard"]["count"], 3);
  }
  EXPECT_EQ(shard_rows, all.rows);
  const MergeSummary m = merge_shards(shards, merged);
  EXPECT_EQ(m.shards, 3u);
  EXPECT_EQ(m.rows, 16u);
  EXPECT_EQ(m.failed, 0u);

  // The same files; runs.csv row for row in the same order, timings aside.
  EXPECT_EQ(files_under(merged), files_under(whole));
  EXPECT_EQ(rows_without_timings(merged / "runs.csv"), rows_without_timings(whole / "runs.csv"));
  for (const char* f : {"histograms.csv", "cdf.csv", "curve.csv", "sweep.json"})
    EXPECT_EQ(slurp(merged / f), slurp(whole / f)) << f;
  const std::string report = "images/plane-poles-default/report.json";
  EXPECT_EQ(without_timings(nlohmann::json::parse(slurp(merged / report))),
            without_timings(nlohmann::json::parse(slurp(whole / report))));
  // Images and the plots not drawn against time are the same bytes.
  for (const std::string& f : files_under(whole)) {
    const bool timed = f.starts_with("plots/pareto_");
    if (timed || f.ends_with(".csv") || f.ends_with(".json")) continue;
    EXPECT_EQ(slurp(merged / f), slurp(whole / f)) << f;
  }

  // The merged folder resumes as the unsharded sweep: every run is found, none is run again, and
  // runs.csv is left as it was.
  const std::string merged_runs = slurp(merged / "runs.csv");
  const SweepSummary resumed = run_sweep(small_config(scene, merged));
  EXPECT_EQ(resumed.run, 0u);
  EXPECT_EQ(resumed.skipped, 16u);
  EXPECT_EQ(slurp(merged / "runs.csv"), merged_runs);

  // Merging again into the merged folder, a shard missing or given twice, an unsharded folder.
  EXPECT_NE(input_error([&] { merge_shards(shards, merged); }).find("already holds a sweep"),
            std::string::npos);
  const std::string missing = input_error([&] {
    merge_shards({shards[0], shards[1]}, root / "m2");
  });
  EXPECT_NE(missing.find("shard 2/3 is missing"), std::string::npos) << missing;
  const std::string twice = input_error([&] {
    merge_shards({shards[0], shards[1], shards[2], shards[1]}, root / "m3");
  });
  EXPECT_NE(twice.find("shard 1/3 is given twice"), std::string::npos) << twice;
  EXPECT_NE(input_error([&] { merge_shards({whole}, root / "m4"); }).find("not a shard"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(root / "m2"));
  EXPECT_FALSE(fs::exists(root / "m3"));

  // A shard folder resumes only as that shard.
  SweepConfig again = small_config(scene, shards[0]);
  again.shard = ShardSpec{1, 3};
  const std::string resume = input_error([&] { run_sweep(again); });
  EXPECT_NE(resume.find("holds shard 3/3, this run is shard 1/3"), std::string::npos) << resume;
  again.shard.reset();
  EXPECT_THROW(run_sweep(again), InputError);
  fs::remove_all(root);
}

TEST(Merge, ShardsOfDifferentSweepsAreRefusedNamingTheDifference) {
  const Scene scene = make_plane_poles(1);
  const fs::path root = fresh_dir("different");
  const auto shard = [&](const std::string& name, int k, auto&& change) {
    SweepConfig c = small_config(scene, root / name);
    c.lights = 2;
    c.texels = {4096};
    c.images = false;
    c.shard = ShardSpec{k, 2};
    change(c);
    run_sweep(c);
    return c.out;
  };
  const auto same = [](SweepConfig&) {};
  const fs::path a1 = shard("a1", 1, same);
  const fs::path a2 = shard("a2", 2, same);
  const fs::path algos = shard("algos", 2, [](SweepConfig& c) { c.algorithms = {"standard"}; });
  const fs::path seed = shard("seed", 2, [](SweepConfig& c) { c.seed = 6; });
  const fs::path key = shard("key", 2, [](SweepConfig& c) { c.settings.alpha = 0.25; });
  const std::string m1 = input_error([&] { merge_shards({a1, algos}, root / "m"); });
  EXPECT_NE(m1.find("shards of different sweeps: algorithms is"), std::string::npos) << m1;
  const std::string m2 = input_error([&] { merge_shards({a1, seed}, root / "m"); });
  EXPECT_NE(m2.find("shards of different sweeps: seed is 5"), std::string::npos) << m2;
  const std::string m3 = input_error([&] { merge_shards({a1, key}, root / "m"); });
  EXPECT_NE(m3.find("the configuration key shadow.alpha"), std::string::npos) << m3;
  EXPECT_FALSE(fs::exists(root / "m"));
  // An unfinished shard: its last row lost.
  {
    const std::string text = slurp(a2 / "runs.csv");
    write(a2 / "runs.csv", text.substr(0, text.rfind('\n', text.size() - 2) + 1));
  }
  const std::string m4 = input_error([&] { merge_shards({a1, a2}, root / "m"); });
  EXPECT_NE(m4.find("shard 2/2 (" + a2.string() + ") has not finished: 1 of its 2 runs"),
            std::string::npos)
      << m4;
  // More shards than light groups.
  SweepConfig c = small_config(scene, root / "many");
  c.lights = 2;
  c.shard = ShardSpec{3, 3};
  const std::string m5 = input_error([&] { run_sweep(c); });
  EXPECT_NE(m5.find("at most 2 shards"), std::string::npos) << m5;
  fs::remove_all(root);
}

}  // namespace
}  // namespace logpsm::sweep
