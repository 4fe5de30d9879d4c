// lib/sweep: `logpsm explore` (explore.h) and the distributions over lights of the sweep's
// summary (plots.h, run_stats.h), on runs.csv files written by hand with chosen numbers.
#include "logpsm/sweep/explore.h"
#include "common/test_files.h"
#include "logpsm/core/error.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/html_report.h"
#include "logpsm/sweep/plots.h"
#include "logpsm/sweep/run_stats.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace logpsm::sweep {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  return test::fresh_dir("logpsm_explore_test", name);
}
using test::slurp;
using test::write_file;

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The message of the InputError `f` throws; "" when it throws none.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Nearest rank and distributions.

TEST(RunStats, NearestRankIsTheCeilOf95PercentOfN) {
  EXPECT_TRUE(std::isnan(nearest_rank({}, 95)));
  EXPECT_EQ(nearest_rank({7}, 95), 7);
  EXPECT_EQ(nearest_rank({3, 1, 2}, 95), 3);  // ceil(2.85) = 3rd smallest
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);  // 20, 19, ..., 1
  EXPECT_EQ(nearest_rank(twenty, 95), 19);            // ceil(19) = 19th smallest
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_EQ(nearest_rank(hundred, 95), 95);  // 0.95 * 100 in doubles is not quite 95
  std::vector<double> twentyone = twenty;
  twentyone.push_back(21);
  EXPECT_EQ(nearest_rank(twentyone, 95), 20);  // ceil(19.95) = 20th smallest
  EXPECT_EQ(nearest_rank(hundred, 50), 50);
}

TEST(RunStats, DistributionSkipsEmptyValues) {
  const Distribution d = distribution({4, NAN, 1, 2, 3});
  EXPECT_EQ(d.n, 4u);
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_EQ(d.p95, 4);  // ceil(3.8) = 4th of 4
  EXPECT_EQ(d.max, 4);
  EXPECT_EQ(distribution({}).n, 0u);
  EXPECT_TRUE(std::isnan(distribution({NAN}).mean));
}

// ---------------------------------------------------------------------------------------------
// A runs.csv for the summary's distributions: one scene and view, logp at 4096 texels, two
// configurations (exp.entries 16 and 64).
//
// exp.entries=16: lights 0..19 ok and light 20 failed. weighted_mismatch of light i is
// ((7 i) mod 20 + 1) / 1000, a permutation of 1..20 thousandths: mean 10.5/1000, p95 the 19th
// smallest = 0.019, max 0.020 at the i with 7 i = 19 (mod 20): i = 17. hw_error_fraction is
// ((3 i) mod 20 + 1) 1e-5: mean 1.05e-4, p95 1.9e-4, max 2e-4 at 3 i = 19 (mod 20): i = 13.
// gamma_deg = 2 i + 1 and azimuth_deg = 10 i, so the worst lights are (17, 35, 170) and
// (13, 27, 130). m_d_max = i + 1: mean 10.5, p95 19, max 20. mismatch_fraction = weighted / 2.
//
// exp.entries=64: lights 0..2 with weighted 0.001, 0.003, 0.002: mean 0.002, p95 = max = 0.003
// (ceil(2.85) = 3rd of 3) at light 1.
std::string distribution_csv(bool with_hw) {
  std::string csv = "scene,view,light,algorithm,texels,status,gamma_deg,elevation_deg";
  csv += with_hw ? ",azimuth_deg" : "";
  csv += ",weighted_mismatch,mismatch_fraction,m_d_max";
  csv += with_hw ? ",hw_error_fraction" : "";
  csv += ",atlas_bytes,exp.entries,exp.mode,message\n";
  const auto row = [&](int light, const std::string& status, double w, double h, double md,
                       const std::string& entries) {
    const bool ok = status == "ok";
    // Appended field by field (GCC 12 warns falsely about "," + std::string temporaries).
    const auto field = [&](const std::string& value) {
      csv += ',';
      csv += value;
    };
    csv += "town,default," + std::to_string(light) + ",logp,4096";
    field(status);
    field(ok ? num(2 * light + 1) : "");
    field("30");
    if (with_hw) field(ok ? num(10 * light) : "");
    field(ok ? num(w) : "");
    field(ok ? num(w / 2) : "");
    field(ok ? num(md) : "");
    if (with_hw) field(ok ? num(h) : "");
    field("16384");
    field(entries);
    field("table");
    field("");
    csv += '\n';
  };
  for (int i = 0; i < 20; ++i)
    row(i, "ok", ((7 * i) % 20 + 1) / 1000.0, ((3 * i) % 20 + 1) * 1e-5, i + 1, "16");
  row(20, "failed", 0, 0, 0, "16");
  const double w64[] = {0.001, 0.003, 0.002};
  for (int i = 0; i < 3; ++i) row(i, "ok", w64[i], 1e-6, 5, "64");
  return csv;
}

CsvTable table_of(const std::string& csv, const std::string& name) {
  const fs::path d = fresh_dir(name);
  write_file(d / "runs.csv", csv);
  CsvTable t = read_csv(d / "runs.csv");
  fs::remove_all(d);
  return t;
}

TEST(LightDistribution, MeanP95MaxAndTheWorstLightPerConfiguration) {
  const std::vector<RunAggregate> agg =
      aggregate_runs(table_of(distribution_csv(true), "distribution"));
  ASSERT_EQ(agg.size(), 2u);  // the dotted column exp.entries tells the configurations apart
  const RunAggregate& a = agg[0];
  ASSERT_EQ(a.config.size(), 2u);
  EXPECT_EQ(a.config[0], (std::pair<std::string, std::string>{"exp.entries", "16"}));
  EXPECT_EQ(a.config[1], (std::pair<std::string, std::string>{"exp.mode", "table"}));
  EXPECT_EQ(a.lights, 20u);
  EXPECT_EQ(a.failed, 1u);
  EXPECT_NEAR(a.weighted_mismatch.mean, 0.0105, 1e-12);
  EXPECT_DOUBLE_EQ(a.weighted_mismatch.p95, 0.019);
  EXPECT_DOUBLE_EQ(a.weighted_mismatch.max, 0.020);
  EXPECT_NEAR(a.mismatch_fraction.mean, 0.00525, 1e-12);
  EXPECT_DOUBLE_EQ(a.mismatch_fraction.p95, 0.0095);
  EXPECT_NEAR(a.hw_error_fraction.mean, 1.05e-4, 1e-15);
  EXPECT_DOUBLE_EQ(a.hw_error_fraction.p95, 19 * 1e-5);
  EXPECT_DOUBLE_EQ(a.hw_error_fraction.max, 20 * 1e-5);
  EXPECT_DOUBLE_EQ(a.m_d_max.mean, 10.5);
  EXPECT_EQ(a.m_d_max.p95, 19);
  EXPECT_EQ(a.m_d_max.max, 20);
  EXPECT_EQ(a.worst_weighted.light, "17");
  EXPECT_EQ(a.worst_weighted.gamma_deg, 35);
  EXPECT_EQ(a.worst_weighted.azimuth_deg, 170);
  EXPECT_DOUBLE_EQ(a.worst_weighted.value, 0.020);
  EXPECT_EQ(a.worst_hw_error.light, "13");
  EXPECT_EQ(a.worst_hw_error.gamma_deg, 27);
  EXPECT_EQ(a.worst_hw_error.azimuth_deg, 130);
  const RunAggregate& b = agg[1];
  EXPECT_EQ(b.config[0].second, "64");
  EXPECT_EQ(b.lights, 3u);
  EXPECT_DOUBLE_EQ(b.weighted_mismatch.mean, 0.002);
  EXPECT_DOUBLE_EQ(b.weighted_mismatch.p95, 0.003);
  EXPECT_EQ(b.worst_weighted.light, "1");
  EXPECT_EQ(varied_config_keys(agg), std::vector<std::string>{"exp.entries"});
  // The summary table: the varied key gets a column, the constant one a note; weighted% in
  // percent.
  const Table t = light_distribution_table(agg);
  EXPECT_NE(std::find(t.header.begin(), t.header.end(), "exp.entries"), t.header.end());
  EXPECT_EQ(std::find(t.header.begin(), t.header.end(), "exp.mode"), t.header.end());
  EXPECT_NE(std::find(t.header.begin(), t.header.end(), "hw err%"), t.header.end());
  ASSERT_EQ(t.rows.size(), 2u);
  const std::string text = text_table(t);
  EXPECT_NE(text.find("configuration keys with one value: exp.mode=table"), std::string::npos);
  const size_t wm =
      size_t(std::find(t.header.begin(), t.header.end(), "weighted%") - t.header.begin());
  EXPECT_EQ(t.rows[0][wm], "1.050");
  EXPECT_EQ(t.rows[0][wm + 1], "1.900");
  EXPECT_EQ(t.rows[0][wm + 2], "2.000");
}

// Today's runs.csv has no hw_error_fraction, azimuth_deg or dotted column: they read as absent.
TEST(LightDistribution, MissingColumnsReadAsAbsent) {
  std::string csv = distribution_csv(false);
  const std::vector<RunAggregate> agg = aggregate_runs(table_of(csv, "nohw"));
  ASSERT_EQ(agg.size(), 2u);
  EXPECT_EQ(agg[0].hw_error_fraction.n, 0u);
  EXPECT_TRUE(agg[0].worst_hw_error.light.empty());
  EXPECT_EQ(agg[0].worst_weighted.light, "17");
  EXPECT_TRUE(std::isnan(agg[0].worst_weighted.azimuth_deg));
  const Table t = light_distribution_table(agg);
  EXPECT_EQ(std::find(t.header.begin(), t.header.end(), "hw err%"), t.header.end());
  EXPECT_EQ(std::find(t.header.begin(), t.header.end(), "worst(hw)"), t.header.end());
}

// Per varied key a plot of the weighted mismatch and one of hw_error_fraction: numbers on a
// numeric axis, names on a categorical one, the band from p95 to max a polygon.
TEST(LightDistribution, PlotsPerVariedKey) {
  const fs::path d = fresh_dir("keyplots");
  std::string csv = distribution_csv(true);
  // A categorical key: exp.mode table_lerp for a copy of the 64-entry rows.
  std::istringstream lines(distribution_csv(true));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line))
    if (line.find(",64,table,") != std::string::npos) {
      line.replace(line.find(",64,table,"), 10, ",64,table_lerp,");
      csv += line + "\n";
    }
  write_file(d / "runs.csv", csv);
  const std::vector<PlotFile> plots = write_sweep_plots(d, d / "plots");
  std::vector<std::string> names;
  for (const PlotFile& p : plots) names.push_back(p.file);
  for (const char* f : {"key_exp_entries_weighted_mismatch_town-default.svg",
                        "key_exp_entries_hw_error_fraction_town-default.svg",
                        "key_exp_mode_weighted_mismatch_town-default.svg",
                        "key_exp_mode_hw_error_fraction_town-default.svg"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), f), names.end()) << f;
    EXPECT_TRUE(fs::exists(d / "plots" / f)) << f;
  }
  // exp.entries at exp.mode's most common value (table: 23 of the 26 ok rows): 16 and 64 entries.
  const std::string entries =
      slurp(d / "plots" / "key_exp_entries_weighted_mismatch_town-default.svg");
  EXPECT_NE(entries.find("<polygon"), std::string::npos);  // the 16-entry band: 1.9 % to 2 %
  EXPECT_NE(entries.find("exp.entries (exp.mode=table)"), std::string::npos);
  // exp.mode at exp.entries' most common value (16, 20 ok rows) has only `table`; the axis lists
  // every name of the key in the order they first appear.
  const std::string mode = slurp(d / "plots" / "key_exp_mode_weighted_mismatch_town-default.svg");
  EXPECT_NE(mode.find(">table<"), std::string::npos);
  EXPECT_NE(mode.find(">table_lerp<"), std::string::npos);
  fs::remove_all(d);
}

// ---------------------------------------------------------------------------------------------
// explore: six designs (algorithm, exp.entries, exp.mode) at 4096 texels, each over two scenes
// x 10 lights = 20 runs. Row i (0..9 town lights 0..9, 10..19 street lights 0..9) of a design
// with base b has hw_error_fraction = b (i + 1), so over the 20 runs mean = 10.5 b,
// p95 = 19th smallest = 19 b, max = 20 b. exp_table_bits = 24 x entries, the same in every row
// of a design (a constant column); dram_bytes = 1000 (design + 1) + i varies (mean 1000 (d+1) +
// 9.5).
//
//   design                         base   p95 (all)  cost  budget p95 <= 1e-4
//   A logp     16  table           1e-5   1.9e-4     384   no
//   B logp     64  table           5e-6   9.5e-5    1536   yes
//   C logp    256  table           1e-6   1.9e-5    6144   yes
//   D standard 16  table           4e-6   7.6e-5     384   yes
//   E standard 16  table_lerp      2e-6   3.8e-5     384   yes
//   F logp   1024  table           1e-7   1.9e-6   24576   no: its last street run failed
//
// Cheapest meeting the budget: D and E tie at 384 bits; the tie goes to the lower p95: E.
// Pareto front over (cost, p95), lower better in both, failed designs left out: A and D are
// dominated by E (same cost, lower p95), B by E (cheaper and lower), C is not (nothing has a
// lower p95 but F, which is left out): the front is E, C.
struct DesignSpec {
  const char* algorithm;
  int entries;
  const char* mode;
  double base;
};
const DesignSpec kDesigns[] = {
    {"logp", 16, "table", 1e-5},          {"logp", 64, "table", 5e-6},
    {"logp", 256, "table", 1e-6},         {"standard", 16, "table", 4e-6},
    {"standard", 16, "table_lerp", 2e-6}, {"logp", 1024, "table", 1e-7}};

std::string designs_csv() {
  std::string csv =
      "scene,view,light,algorithm,texels,status,light_x,light_y,light_z,gamma_deg,elevation_deg,"
      "azimuth_deg,weighted_mismatch,hw_error_fraction,exp_table_bits,dram_bytes,exp.entries,"
      "exp.mode,message\n";
  for (size_t d = 0; d < std::size(kDesigns); ++d) {
    const DesignSpec& s = kDesigns[d];
    for (int i = 0; i < 20; ++i) {
      const bool failed = d == 5 && i == 19;
      csv += std::string(i < 10 ? "town" : "street") + ",default," + std::to_string(i % 10) + "," +
             s.algorithm + ",4096," + (failed ? "failed" : "ok") + ",0.1,-0.9,0.2," +
             num(10 * (i % 10)) + ",40," + num(3 * i) + ",";
      if (failed)
        csv += ",,,,";
      else
        csv += num(0.01 * (i + 1)) + "," + num(s.base * (i + 1)) + "," +
               std::to_string(24 * s.entries) + "," + std::to_string(1000 * (d + 1) + size_t(i)) +
               ",";
      csv += std::to_string(s.entries) + "," + s.mode + "," + (failed ? "no plan" : "") + "\n";
    }
  }
  return csv;
}

ExploreSettings settings(const std::string& budget, const std::string& minimize,
                         std::vector<std::string> by = {}) {
  ExploreSettings s;
  s.budget = budget;
  s.minimize = minimize;
  s.by = std::move(by);
  return s;
}

// The design with these values of (algorithm, texels, exp.entries, exp.mode).
const Design& find_design(const ExploreResult& r, const std::string& algorithm, int entries,
                          const std::string& mode) {
  for (const Design& d : r.designs)
    if (d.values == std::vector<std::string>{algorithm, "4096", std::to_string(entries), mode})
      return d;
  throw std::logic_error("no such design");
}

double aggregate(const ExploreResult& r, const Design& d, const std::string& column) {
  const int i = r.aggregate(column);
  if (i < 0) throw std::logic_error("no aggregate " + column);
  return d.aggregates[size_t(i)];
}

TEST(Explore, TheCheapestDesignMeetingTheBudgetAndTheFront) {
  const CsvTable runs = table_of(designs_csv(), "designs");
  const ExploreResult r = explore(runs, settings("hw_error_fraction.p95<=1e-4", "exp_table_bits"));
  EXPECT_EQ(r.design_columns,
            (std::vector<std::string>{"algorithm", "texels", "exp.entries", "exp.mode"}));
  ASSERT_EQ(r.designs.size(), 6u);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.cost_column, "exp_table_bits");  // constant within every design: itself
  const ExploreGroup& g = r.groups[0];
  ASSERT_TRUE(g.cheapest.has_value());
  EXPECT_EQ(&r.designs[*g.cheapest], &find_design(r, "standard", 16, "table_lerp"));
  EXPECT_TRUE(r.every_group_met());
  // The front, by cost: E (384), C (6144).
  ASSERT_EQ(g.front.size(), 2u);
  EXPECT_EQ(&r.designs[g.front[0]], &find_design(r, "standard", 16, "table_lerp"));
  EXPECT_EQ(&r.designs[g.front[1]], &find_design(r, "logp", 256, "table"));
  for (const auto& [algo, entries, mode] :
       {std::tuple{"logp", 16, "table"}, std::tuple{"logp", 64, "table"},
        std::tuple{"standard", 16, "table"}, std::tuple{"logp", 1024, "table"}})
    EXPECT_FALSE(find_design(r, algo, entries, mode).pareto) << algo << " " << entries;
  // Who meets the budget: B, C, D, E; A is above it, F had a failed run.
  EXPECT_FALSE(find_design(r, "logp", 16, "table").meets_budget);
  EXPECT_TRUE(find_design(r, "logp", 64, "table").meets_budget);
  EXPECT_TRUE(find_design(r, "standard", 16, "table").meets_budget);
  const Design& f = find_design(r, "logp", 1024, "table");
  EXPECT_EQ(f.runs, 19u);
  EXPECT_EQ(f.failed, 1u);
  EXPECT_FALSE(f.meets_budget);
  // Aggregates of C (base 1e-6) over its 20 runs.
  const Design& c = find_design(r, "logp", 256, "table");
  EXPECT_EQ(c.runs, 20u);
  EXPECT_NEAR(aggregate(r, c, "hw_error_fraction.mean"), 1.05e-5, 1e-18);
  EXPECT_DOUBLE_EQ(aggregate(r, c, "hw_error_fraction.p95"), 19 * 1e-6);
  EXPECT_DOUBLE_EQ(aggregate(r, c, "hw_error_fraction.max"), 20 * 1e-6);
  EXPECT_EQ(aggregate(r, c, "exp_table_bits"), 6144);
  EXPECT_DOUBLE_EQ(aggregate(r, c, "weighted_mismatch.p95"), 0.19);
  EXPECT_LT(r.aggregate("hw_error_fraction"), 0);  // it varies: no constant column
  EXPECT_LT(r.aggregate("gamma_deg.mean"), 0);     // light columns are not metrics
  // A column that varies within a design is minimized by its mean: D's dram_bytes are
  // 4000 + i, i = 0..19.
  const ExploreResult by_dram =
      explore(runs, settings("hw_error_fraction.p95<=1e-4", "dram_bytes"));
  EXPECT_EQ(by_dram.cost_column, "dram_bytes.mean");
  EXPECT_DOUBLE_EQ(find_design(by_dram, "standard", 16, "table").cost, 4009.5);
  // The cheapest by DRAM bytes among B, C, D, E: B (2009.5).
  ASSERT_TRUE(by_dram.groups[0].cheapest.has_value());
  EXPECT_EQ(&by_dram.designs[*by_dram.groups[0].cheapest],
            &find_design(by_dram, "logp", 64, "table"));
}

// The budget's direction: with >= a higher value is better, on the front and in the choice.
TEST(Explore, HigherIsBetterForAtLeastConditions) {
  const CsvTable runs = table_of(designs_csv(), "higher");
  // hw_error_fraction.max >= 1.5e-4 (a perverse budget, but a test of the direction): the
  // maxima over 20 runs are 20 b: A 2e-4 meets it, no other design does. On the front over
  // (cost, -max), A (the cheapest, 384 bits, and the highest max) dominates every other design.
  const ExploreResult r =
      explore(runs, settings("hw_error_fraction.max >= 1.5e-4", "exp_table_bits"));
  ASSERT_TRUE(r.groups[0].cheapest.has_value());
  EXPECT_EQ(&r.designs[*r.groups[0].cheapest], &find_design(r, "logp", 16, "table"));
  ASSERT_EQ(r.groups[0].front.size(), 1u);
  EXPECT_EQ(&r.designs[r.groups[0].front[0]], &find_design(r, "logp", 16, "table"));
}

// Per group of --by columns: each scene on its own (10 runs per design: p95 = max, the 10th of
// 10). Budget hw_error_fraction.max <= 1.5e-5.
// Town (rows i = 0..9, max 10 b): A 1e-4, B 5e-5, C 1e-5, D 4e-5, E 2e-5, F 1e-6: C and F meet
// it, C is cheaper (6144 < 24576 bits).
// Street (rows i = 10..19, max 20 b): A 2e-4, B 1e-4, C 2e-5, D 8e-5, E 4e-5, and F, whose last
// run failed, 1.9e-6 over its 9 ok runs: none meets the budget. The closest is the smallest sum
// of relative violations: F's is 0 (its numbers are within the bound, its failed run is what
// fails it), so F; without F, C's (2e-5 - 1.5e-5) / 1.5e-5 = 1/3 beats E's 5/3 and the others.
TEST(Explore, PerGroupAndTheClosestWhenNoneMeetsTheBudget) {
  const CsvTable runs = table_of(designs_csv(), "groups");
  const ExploreResult r =
      explore(runs, settings("hw_error_fraction.max<=1.5e-5", "exp_table_bits", {"scene"}));
  EXPECT_EQ(r.by, std::vector<std::string>{"scene"});
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].values, std::vector<std::string>{"town"});
  EXPECT_EQ(r.groups[0].designs.size(), 6u);
  ASSERT_TRUE(r.groups[0].cheapest.has_value());
  const Design& town_c = r.designs[*r.groups[0].cheapest];
  EXPECT_EQ(town_c.group, std::vector<std::string>{"town"});
  EXPECT_EQ(town_c.values[2], "256");
  EXPECT_EQ(town_c.runs, 10u);
  EXPECT_DOUBLE_EQ(town_c.budget_values[0], 10 * 1e-6);
  // Street: nothing meets it; F is the closest.
  EXPECT_FALSE(r.groups[1].cheapest.has_value());
  EXPECT_FALSE(r.every_group_met());
  ASSERT_TRUE(r.groups[1].closest.has_value());
  const Design& street_f = r.designs[*r.groups[1].closest];
  EXPECT_EQ(street_f.values[2], "1024");
  EXPECT_EQ(street_f.failed, 1u);
  EXPECT_FALSE(street_f.meets_budget);
  EXPECT_TRUE(street_f.closest);
  // Without F the closest is C: drop F's street rows.
  CsvTable without_f = runs;
  std::erase_if(without_f.rows, [](const std::vector<std::string>& row) {
    return row[0] == "street" && row[16] == "1024";
  });
  const ExploreResult r2 =
      explore(without_f, settings("hw_error_fraction.max<=1.5e-5", "exp_table_bits", {"scene"}));
  ASSERT_EQ(r2.groups.size(), 2u);
  ASSERT_TRUE(r2.groups[1].closest.has_value());
  EXPECT_EQ(r2.designs[*r2.groups[1].closest].values[2], "256");
  EXPECT_DOUBLE_EQ(r2.designs[*r2.groups[1].closest].budget_values[0], 20 * 1e-6);
  // The summary says so.
  const std::string text = explore_summary(r2);
  EXPECT_NE(text.find("group scene=street"), std::string::npos);
  EXPECT_NE(text.find("no design meets the budget"), std::string::npos) << text;
  EXPECT_NE(text.find("cheapest meeting the budget: algorithm=logp texels=4096 exp.entries=256"),
            std::string::npos)
      << text;
}

// A tie on the cost and on every budget value goes to the key text that sorts first.
TEST(Explore, TiesGoToTheKeyTextLast) {
  std::string csv =
      "scene,view,light,algorithm,texels,status,hw_error_fraction,exp_table_bits,exp.mode,"
      "message\n";
  for (const char* mode : {"table_lerp", "table", "exact"})
    for (int l = 0; l < 2; ++l)
      csv += "town,default," + std::to_string(l) + ",logp,4096,ok,1e-5,384," + mode + ",\n";
  const ExploreResult r =
      explore(table_of(csv, "ties"), settings("hw_error_fraction.p95<1e-4", "exp_table_bits"));
  ASSERT_TRUE(r.groups[0].cheapest.has_value());
  // "exp.mode=exact" < "exp.mode=table" < "exp.mode=table_lerp".
  EXPECT_EQ(r.designs[*r.groups[0].cheapest].values.back(), "exact");
  EXPECT_EQ(r.groups[0].front.size(), 3u);  // equal designs do not dominate each other
}

// The timing model's columns (docs/sweeps.md): `cycles` is a cost like any numeric column,
// `bottleneck` (unit names) is no metric. Two engines' counts: with timing.raster_engines = 1
// the frames take 400 and 500 cycles (mean 450), with 4 engines 150 and 250 (mean 200); both
// meet the budget, so the 4-engine design is the cheapest.
TEST(Explore, CyclesIsACostColumnAndTheBottleneckNoMetric) {
  const std::string csv =
      "scene,view,light,algorithm,texels,status,hw_error_fraction,cycles,bottleneck,"
      "timing.raster_engines,message\n"
      "town,default,0,logp,4096,ok,1e-5,400,traversal,1,\n"
      "town,default,1,logp,4096,ok,2e-5,500,traversal,1,\n"
      "town,default,0,logp,4096,ok,1e-5,150,depth,4,\n"
      "town,default,1,logp,4096,ok,2e-5,250,traversal,4,\n";
  const ExploreResult r =
      explore(table_of(csv, "cycles"), settings("hw_error_fraction.max<=1e-4", "cycles"));
  EXPECT_EQ(r.cost_column, "cycles.mean");  // varies within a design: its mean
  EXPECT_EQ(std::count(r.metrics.begin(), r.metrics.end(), "bottleneck"), 0);
  ASSERT_TRUE(r.groups[0].cheapest.has_value());
  const Design& best = r.designs[*r.groups[0].cheapest];
  EXPECT_EQ(best.values.back(), "4");
  EXPECT_DOUBLE_EQ(best.cost, 200.0);
}

TEST(Explore, BudgetGrammar) {
  const std::vector<BudgetCondition> b = parse_budget(
      " hw_error_fraction.p95 <= 1e-4 && weighted_mismatch.mean<0.01, m_d_max.max>=+2,"
      "exp_table_bits==384 && texels_allocated.mean > 10");
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(b[0].column, "hw_error_fraction.p95");
  EXPECT_EQ(b[0].op, BudgetOp::le);
  EXPECT_EQ(b[0].bound, 1e-4);
  EXPECT_EQ(b[1].op, BudgetOp::lt);
  EXPECT_EQ(b[2].op, BudgetOp::ge);
  EXPECT_EQ(b[2].bound, 2);
  EXPECT_EQ(b[3].op, BudgetOp::eq);
  EXPECT_EQ(b[4].op, BudgetOp::gt);
  EXPECT_TRUE(b[0].met_by(1e-4));
  EXPECT_FALSE(b[1].met_by(0.01));
  EXPECT_FALSE(b[0].met_by(NAN));
  EXPECT_DOUBLE_EQ(b[0].violation(3e-4), 2.0);  // (3e-4 - 1e-4) / 1e-4
  EXPECT_EQ(b[2].violation(5), 0);
  EXPECT_EQ(budget_text({b[0], b[2]}), "hw_error_fraction.p95<=0.0001 && m_d_max.max>=2");
  for (const char* bad :
       {"", "hw_error_fraction.p95", "hw_error_fraction.p95<=abc", "hw_error_fraction.p95<=", "<=1",
        "a.p95<=1,,b.p95<=2", "a.p95=1", "a.p95!=1", "a.p95<=1 &&", "a-b.p95<=1", "a.p95<=nan",
        "a.p95<=inf", "a.p95<=1e400"}) {
    const std::string m = input_error([&] { parse_budget(bad); });
    EXPECT_NE(m.find("--budget"), std::string::npos) << "'" << bad << "': " << m;
  }
}

TEST(Explore, BadInputIsAnInputErrorWithOneClearMessage) {
  const CsvTable runs = table_of(designs_csv(), "bad");
  const auto run = [&](const std::string& budget, const std::string& minimize,
                       std::vector<std::string> by = {}) {
    return input_error([&] { explore(runs, settings(budget, minimize, std::move(by))); });
  };
  // A budget naming no aggregate column: the message lists them.
  std::string m = run("hw_error.p95<=1e-4", "exp_table_bits");
  EXPECT_NE(m.find("no aggregate column 'hw_error.p95'"), std::string::npos) << m;
  EXPECT_NE(m.find("M.mean, M.p95 and M.max for M in"), std::string::npos) << m;
  EXPECT_NE(m.find("hw_error_fraction"), std::string::npos) << m;
  EXPECT_NE(m.find("the constant columns exp_table_bits"), std::string::npos) << m;
  // A bare metric that varies within a design.
  m = run("hw_error_fraction<=1e-4", "exp_table_bits");
  EXPECT_NE(m.find("use hw_error_fraction.mean, hw_error_fraction.p95 or hw_error_fraction.max"),
            std::string::npos)
      << m;
  // A budget that does not parse.
  EXPECT_NE(run("hw_error_fraction.p95 <= lots", "exp_table_bits").find("not a finite number"),
            std::string::npos);
  // An unknown --minimize column, a configuration key, no column at all.
  m = run("hw_error_fraction.p95<=1e-4", "gates");
  EXPECT_NE(m.find("--minimize 'gates': not a numeric column"), std::string::npos) << m;
  EXPECT_NE(m.find("exp_table_bits"), std::string::npos) << m;
  EXPECT_NE(run("hw_error_fraction.p95<=1e-4", "exp.entries").find("configuration key"),
            std::string::npos);
  EXPECT_NE(run("hw_error_fraction.p95<=1e-4", "").find("--minimize"), std::string::npos);
  // --by a column that is no key.
  EXPECT_NE(run("hw_error_fraction.p95<=1e-4", "exp_table_bits", {"gamma_deg"}).find("--by"),
            std::string::npos);
  EXPECT_NE(run("hw_error_fraction.p95<=1e-4", "exp_table_bits", {"scene", "scene"}).find("twice"),
            std::string::npos);
  // No ok rows.
  CsvTable failed = runs;
  for (auto& row : failed.rows) row[5] = "failed";
  m = input_error(
      [&] { explore(failed, settings("hw_error_fraction.p95<=1e-4", "exp_table_bits")); });
  EXPECT_NE(m.find("no run with status ok"), std::string::npos) << m;
  // A missing, an empty, a header-only runs.csv.
  const fs::path d = fresh_dir("bad_files");
  const ExploreSettings s = settings("hw_error_fraction.p95<=1e-4", "exp_table_bits");
  EXPECT_NE(input_error([&] { explore_folder(d, s); }).find("no runs.csv"), std::string::npos);
  write_file(d / "runs.csv", "");
  EXPECT_NE(input_error([&] { explore_folder(d, s); }).find("runs.csv is empty"),
            std::string::npos);
  write_file(d / "runs.csv", "scene,view,light,algorithm,texels,status,message\n");
  EXPECT_NE(input_error([&] { explore_folder(d, s); }).find("no runs"), std::string::npos);
  fs::remove_all(d);
}

// explore.csv has every design with its aggregates and the two flags; explore.svg the plot;
// the report shows the front.
TEST(Explore, OutputsAndTheReport) {
  const fs::path d = fresh_dir("outputs");
  write_file(d / "runs.csv", designs_csv());
  const ExploreResult r =
      explore_folder(d, settings("hw_error_fraction.p95<=1e-4", "exp_table_bits"));
  const ExploreFiles files = write_explore(r, d);
  const CsvTable e = read_csv(files.csv);
  ASSERT_EQ(e.rows.size(), 6u);
  const size_t meets = e.require("meets_budget", "t"), pareto = e.require("pareto", "t"),
               cheapest = e.require("cheapest", "t"), p95 = e.require("hw_error_fraction.p95", "t"),
               entries = e.require("exp.entries", "t"), mode = e.require("exp.mode", "t");
  EXPECT_EQ(e.rows.front()[e.require("budget", "t")], "hw_error_fraction.p95<=0.0001");
  EXPECT_EQ(e.rows.front()[e.require("minimize", "t")], "exp_table_bits");
  size_t on_front = 0, met = 0;
  for (const auto& row : e.rows) {
    on_front += row[pareto] == "1";
    met += row[meets] == "1";
    if (row[cheapest] == "1") {
      EXPECT_EQ(row[entries], "16");
      EXPECT_EQ(row[mode], "table_lerp");
      EXPECT_DOUBLE_EQ(csv_double(row[p95], "t"), 19 * 2e-6);
    }
  }
  EXPECT_EQ(on_front, 2u);
  EXPECT_EQ(met, 4u);
  const std::string svg = slurp(files.svg);
  EXPECT_NE(svg.find("Pareto front"), std::string::npos);
  EXPECT_NE(svg.find("cheapest"), std::string::npos);
  EXPECT_TRUE(fs::exists(files.png));
  const ReportSummary report = write_html_report(d, d / "html");
  const std::string html = slurp(report.html);
  EXPECT_NE(html.find("Designs against the budget"), std::string::npos);
  EXPECT_NE(html.find("<td class=l>*</td><td class=l>standard</td>"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "html" / "plots" / "explore.svg"));
  EXPECT_TRUE(fs::exists(d / "html" / "plots" / "explore.png"));
  fs::remove_all(d);
}

// The command's exit statuses: 0 when a design meets the budget, 1 when none does (the files
// are written all the same), 2 for bad input (and no file written).
TEST(Explore, CommandExitStatuses) {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path cli = self.parent_path().parent_path() / "apps" / "logpsm";
  if (!fs::exists(cli)) GTEST_SKIP() << "logpsm CLI not built";
  const fs::path d = fresh_dir("cli");
  write_file(d / "runs.csv", designs_csv());
  const auto status = [&](const std::string& args) {
    const std::string cmd = "\"" + cli.string() + "\" explore --from \"" + d.string() + "\" " +
                            args + " >\"" + (d / "stdout").string() + "\" 2>\"" +
                            (d / "stderr").string() + "\"";
    const int s = std::system(cmd.c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  EXPECT_EQ(status("--budget 'hw_error_fraction.p95<=1e-4' --minimize nothing"), 2);
  EXPECT_NE(slurp(d / "stderr").find("--minimize 'nothing'"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "explore.csv"));
  EXPECT_EQ(status("--budget 'hw_error_fraction.p95<=1e-4' --minimize exp_table_bits --out \"" +
                   (d / "out").string() + "\""),
            0);
  EXPECT_NE(slurp(d / "stdout").find("cheapest meeting the budget: algorithm=standard"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(d / "out" / "explore.csv"));
  EXPECT_EQ(status("--budget 'hw_error_fraction.p95<=1e-9' --minimize exp_table_bits"), 1);
  EXPECT_NE(slurp(d / "stdout").find("no design meets the budget"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "explore.csv"));
  fs::remove_all(d);
}

}  // namespace
}  // namespace logpsm::sweep
