// lib/sweep: light sampling, resumable CSV, sweeps and the HTML report.
#include "logpsm/sweep/sweep.h"
#include "common/test_files.h"
#include "logpsm/core/error.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/html_report.h"
#include "logpsm/sweep/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace logpsm::sweep {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  return test::fresh_dir("logpsm_sweep_test", name);
}
using test::slurp;

TEST(StratifiedLights, DeterministicOneLightPerBand) {
  const auto a = stratified_lights(42, 100), b = stratified_lights(42, 100);
  const auto c = stratified_lights(43, 100);
  ASSERT_EQ(a.size(), 100u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_NEAR(glm::length(a[i]), 1.0, 1e-12);
    EXPECT_GT(a[i].y, 0.0);
    // Light i lies in the i-th of 100 equal-solid-angle bands: y in (1 - (i+1)/100, 1 - i/100].
    EXPECT_LE(a[i].y, 1.0 - double(i) / 100 + 1e-12);
    EXPECT_GT(a[i].y, 1.0 - double(i + 1) / 100 - 1e-12);
  }
  EXPECT_NE(a[0], c[0]);
  // The whole sphere: band i of 2/100 in y, half of the lights below the horizon.
  const auto s = stratified_lights(42, 100, true);
  int below = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_LE(s[i].y, 1.0 - 2.0 * double(i) / 100 + 1e-12);
    EXPECT_GT(s[i].y, 1.0 - 2.0 * double(i + 1) / 100 - 1e-12);
    below += s[i].y < 0;
  }
  EXPECT_EQ(below, 50);
}

TEST(StratifiedLights, AzimuthInvertsTheViewConvention) {
  View v;
  v.eye = {0, 0, 0};
  v.forward = glm::normalize(Vec3(1, -0.3, 0.2));
  v.up = {0, 1, 0};
  for (double az : {-170.0, -90.0, -10.0, 0.0, 45.0, 90.0, 179.0})
    EXPECT_NEAR(azimuth_deg_of(v, light_from_gamma(v, 60, az)), az, 1e-9) << az;
  EXPECT_NEAR(gamma_deg_of(v, light_from_gamma(v, 60, 45)), 60, 1e-9);
}

// Uniform in solid angle on the upper hemisphere: y uniform on (0, 1], azimuth uniform, so the
// mean of y is 1/2 (sd 1/sqrt(12 n)), the means of x and z are 0 (sd 1/sqrt(3 n)), and each of
// 10 equal-solid-angle height bands and 8 azimuth sectors holds n/10 and n/8 directions.
// Tolerance: 5 standard deviations for the means; chi-square below the 0.999 quantile
// (27.9 for 9 degrees of freedom, 24.3 for 7). A fixed seed makes the test deterministic; the
// bounds are what a correct sampler passes with probability > 0.99 for any seed.
TEST(StratifiedLights, UniformOnTheHemisphere) {
  const int n = 40000;
  const auto v = stratified_lights(7, n);
  double mx = 0, my = 0, mz = 0;
  std::vector<double> bands(10, 0), sectors(8, 0);
  for (const Vec3& d : v) {
    mx += d.x;
    my += d.y;
    mz += d.z;
    bands[size_t(std::min(9, int(d.y * 10)))] += 1;
    const double phi = std::atan2(d.z, d.x) + M_PI;
    sectors[size_t(std::min(7, int(phi / (2 * M_PI) * 8)))] += 1;
  }
  mx /= n;
  my /= n;
  mz /= n;
  EXPECT_NEAR(my, 0.5, 5 / std::sqrt(12.0 * n));
  EXPECT_NEAR(mx, 0.0, 5 / std::sqrt(3.0 * n));
  EXPECT_NEAR(mz, 0.0, 5 / std::sqrt(3.0 * n));
  const auto chi2 = [](const std::vector<double>& counts, double expected) {
    double s = 0;
    for (double c : counts) s += (c - expected) * (c - expected) / expected;
    return s;
  };
  EXPECT_LT(chi2(bands, n / 10.0), 27.9);
  EXPECT_LT(chi2(sectors, n / 8.0), 24.3);
}

TEST(HemisphereLights, GammaConventionMatchesTheView) {
  const View view = default_view("plane-poles");
  EXPECT_NEAR(gamma_deg_of(view, light_from_gamma(view, 0, 0)), 0.0, 1e-9);
  EXPECT_NEAR(gamma_deg_of(view, light_from_gamma(view, 60, 30)), 60.0, 1e-9);
  EXPECT_NEAR(gamma_deg_of(view, light_from_gamma(view, 180, 0)), 180.0, 1e-6);
}

TEST(Histogram, BinsCoverEveryValue) {
  EXPECT_EQ(histogram_bin(0.0), 0);
  EXPECT_EQ(histogram_bin(NAN), 0);
  EXPECT_EQ(histogram_bin(1e9), kHistogramBins - 1);
  for (double v : {1e-3, 0.5, 1.0, 3.0, 999.0, 9.9e5}) {
    const int b = histogram_bin(v);
    EXPECT_GE(b, 1);
    EXPECT_LE(v, histogram_bin_upper(b) * (1 + 1e-12));
    EXPECT_GT(v, histogram_bin_upper(b - 1) * (1 - 1e-12));
  }
}

TEST(CsvAppender, TruncatesAPartialLastLineAndChecksTheHeader) {
  const fs::path d = fresh_dir("csv");
  const fs::path f = d / "x.csv";
  {
    CsvAppender a;
    EXPECT_TRUE(a.open(f, kRunsSchema, {"a", "b"}).rows.empty());
    a.append({"1", "2"});
    a.append({"3", "4"});
  }
  { std::ofstream(f, std::ios::app) << "5,"; }  // a kill in the middle of a write
  {
    CsvAppender a;
    const CsvTable t = a.open(f, kRunsSchema, {"a", "b"});
    ASSERT_EQ(t.rows.size(), 2u);
    a.append({"5", "6"});
  }
  EXPECT_EQ(slurp(f), csv_schema_line(kRunsSchema) + "\na,b\n1,2\n3,4\n5,6\n");
  CsvAppender other;
  EXPECT_THROW(other.open(f, kRunsSchema, {"a", "c"}), InputError);
  fs::remove_all(d);
}

TEST(CsvNumbers, MalformedFieldsAreInputErrors) {
  EXPECT_EQ(csv_u64("4096", "x"), 4096u);
  EXPECT_DOUBLE_EQ(csv_double("1e-05", "x"), 1e-5);
  EXPECT_THROW(csv_u64("12a", "runs.csv"), InputError);
  EXPECT_THROW(csv_u64("", "runs.csv"), InputError);
  EXPECT_THROW(csv_double("nan?", "runs.csv"), InputError);
}

SweepConfig small_config(const Scene& scene, const fs::path& out) {
  SweepConfig c;
  SweepCase sc;
  sc.scene_label = "plane-poles";
  sc.view_label = "default";
  sc.scene = &scene;
  sc.view = default_view("plane-poles");
  sc.view.width = sc.view.height = 48;
  c.cases = {sc};
  c.algorithms = {"standard", "logp"};
  c.texels = {4096, 16384};
  c.lights = 3;
  c.seed = 11;
  c.settings.raster.threads = 2;
  c.out = out;
  return c;
}

// (key, results) per row, sorted: timings excluded (they differ between runs).
std::vector<std::string> results(const fs::path& csv) {
  const CsvTable t = read_csv(csv);
  std::vector<std::string> rows;
  const std::vector<std::string> keep = {
      "scene",   "view",     "light",          "algorithm",  "texels",
      "status",  "light_x",  "texels_covered", "dram_bytes", "mismatch_fraction",
      "m_a_max", "m_d_mean", "m_d_p95"};
  for (const auto& r : t.rows) {
    std::string s;
    for (const std::string& k : keep) s += r[t.require(k, "runs.csv")] + ",";
    rows.push_back(s);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

TEST(Sweep, WellFormedCsvAndResumeAfterAPartialLineGivesTheSameTotals) {
  const Scene scene = make_plane_poles(1);
  const fs::path whole = fresh_dir("whole"), cut = fresh_dir("cut");
  const SweepSummary s1 = run_sweep(small_config(scene, whole));
  EXPECT_EQ(s1.rows, 12u);
  EXPECT_EQ(s1.run, 12u);
  EXPECT_EQ(s1.failed, 0u);
  // Well-formed: a header, one row per run, every row as wide as the header, unique keys.
  const CsvTable t = read_csv(whole / "runs.csv");
  EXPECT_EQ(t.header, run_columns());
  ASSERT_EQ(t.rows.size(), 12u);
  std::set<std::string> keys;
  for (const auto& r : t.rows) {
    ASSERT_EQ(r.size(), t.header.size());
    EXPECT_EQ(r[5], "ok");
    keys.insert(r[0] + r[1] + r[2] + r[3] + r[4]);
    const double mis = std::stod(r[t.require("mismatch_fraction", "")]);
    EXPECT_GE(mis, 0.0);
    EXPECT_LE(mis, 1.0);
    EXPECT_GT(std::stod(r[t.require("atlas_bytes", "")]), 0.0);
    // The timing model's columns (include/logpsm/hw/timing.h): every map has triangles, so its
    // frame takes cycles, and the bottleneck names one of the model's units.
    const double cycles = std::stod(r[t.require("cycles", "")]);
    EXPECT_GT(cycles, 0.0);
    EXPECT_GT(std::stod(r[t.require("maps_per_second", "")]), 0.0);
    const std::string bottleneck = r[t.require("bottleneck", "")];
    bool known = false;
    for (int u = 0; u < hw::kTimingUnits; ++u)
      known = known || bottleneck == hw::to_string(hw::TimingUnit(u));
    EXPECT_TRUE(known) << bottleneck;
  }
  EXPECT_EQ(keys.size(), 12u);
  const std::string text = slurp(whole / "runs.csv");
  EXPECT_EQ(text.back(), '\n');

  // An interrupted run: the first 5 rows whole, the 6th cut mid-line, its histograms partly
  // written. The rerun must drop the partial line, skip 5 rows and run 7.
  const SweepConfig cc = small_config(scene, cut);
  run_sweep(cc);
  {
    std::vector<std::string> lines;
    std::istringstream ss(slurp(cut / "runs.csv"));
    for (std::string l; std::getline(ss, l);) lines.push_back(l);
    std::ofstream f(cut / "runs.csv", std::ios::binary | std::ios::trunc);
    // The format line, the header and 5 rows whole.
    for (int i = 0; i < 7; ++i) f << lines[size_t(i)] << '\n';
    f << lines[7].substr(0, lines[7].size() / 2);
  }
  const SweepSummary s2 = run_sweep(cc);
  EXPECT_EQ(s2.skipped, 5u);
  EXPECT_EQ(s2.run, 7u);
  EXPECT_EQ(results(whole / "runs.csv"), results(cut / "runs.csv"));
  // The CDFs pool the same pixels, whatever histogram lines the interruption left behind.
  EXPECT_EQ(slurp(whole / "cdf.csv"), slurp(cut / "cdf.csv"));
  // A third run has nothing left to do.
  const SweepSummary s3 = run_sweep(cc);
  EXPECT_EQ(s3.run, 0u);
  EXPECT_EQ(s3.skipped, 12u);
  // Other light settings in the same folder are refused.
  SweepConfig other = cc;
  other.seed = 12;
  EXPECT_THROW(run_sweep(other), InputError);
  fs::remove_all(whole);
  fs::remove_all(cut);
}

TEST(Sweep, LightsInParallelGiveTheSameResults) {
  const Scene scene = make_plane_poles(1);
  const fs::path a = fresh_dir("serial"), b = fresh_dir("parallel");
  SweepConfig ca = small_config(scene, a), cb = small_config(scene, b);
  ca.texels = cb.texels = {4096};
  ca.images = cb.images = false;
  cb.jobs = 2;
  run_sweep(ca);
  run_sweep(cb);
  EXPECT_EQ(results(a / "runs.csv"), results(b / "runs.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Sweep, BadConfigurationsAreInputErrors) {
  const Scene scene = make_plane_poles(1);
  const fs::path d = fresh_dir("bad");
  SweepConfig c = small_config(scene, d);
  c.algorithms = {"nonsense"};
  EXPECT_THROW(run_sweep(c), InputError);
  c = small_config(scene, d);
  c.gammas_deg = {30};  // both --lights and --gamma
  EXPECT_THROW(run_sweep(c), InputError);
  c = small_config(scene, d);
  c.lights = 0;
  EXPECT_THROW(run_sweep(c), InputError);
  c = small_config(scene, d);
  c.lights = 0;
  c.gammas_deg = {200};
  EXPECT_THROW(run_sweep(c), InputError);
  // A name or budget given twice would give two rows with one key.
  c = small_config(scene, d);
  c.algorithms = {"logp", "standard", "logp"};
  EXPECT_THROW(run_sweep(c), InputError);
  c = small_config(scene, d);
  c.texels = {4096, 16384, 4096};
  EXPECT_THROW(run_sweep(c), InputError);
  fs::remove_all(d);
}

// A varied key is a column, changes the results where it can and only there: the exp unit's
// table size changes logarithmic maps, never the standard (linear) ones. The hardware-induced
// error is exactly 0 in the reference configuration and positive for a coarse exp unit.
TEST(Sweep, VariedKeysAreColumnsAndHwErrorSeparatesTheHardware) {
  const Scene scene = make_town(1);
  const fs::path d = fresh_dir("vary");
  SweepConfig c = small_config(scene, d);
  c.cases.front().scene_label = "town";
  c.cases.front().view = default_view("town");
  c.cases.front().view.width = c.cases.front().view.height = 96;
  c.texels = {65536};
  c.lights = 0;
  c.gammas_deg = {60, 120};
  c.images = false;
  c.dram = false;
  // The reference precision everywhere but the exp unit, whose mode and table size vary:
  // exact is the reference itself; table with 2 entries of 6 bits is coarse.
  c.settings.raster.depth_bits = 32;
  c.settings.raster.subtexel_bits = 16;
  c.vary = {{"exp.mode", {"exact", "table"}}, {"exp.entries", {"2", "256"}}};
  c.settings.raster.exp.output_bits = 6;
  const SweepSummary s = run_sweep(c);
  EXPECT_EQ(s.rows, 2u * 2u * 2u * 2u);  // lights x algorithms x modes x entries
  // exp.mode and exp.entries cannot affect standard: each said once.
  ASSERT_EQ(s.notes.size(), 2u);
  const CsvTable t = read_csv(d / "runs.csv");
  const size_t mode = t.require("exp.mode", "runs.csv"), entries = t.require("exp.entries", "r");
  const size_t algo = t.require("algorithm", "r"), light = t.require("light", "r");
  const size_t hw = t.require("hw_error_fraction", "r"), covered = t.require("texels_covered", "r");
  const size_t mismatch = t.require("mismatch_pixels", "r");
  std::map<std::string, std::string> answer;  // (light, algorithm, mode, entries) -> results
  bool coarse_positive = false;
  for (const auto& r : t.rows) {
    ASSERT_EQ(r[t.require("status", "r")], "ok");
    if (r[mode] == "exact") {
      EXPECT_EQ(r[hw], "0") << "the reference has no hardware error";
    }
    if (r[algo] == "logp" && r[mode] == "table" && r[entries] == "2")
      coarse_positive |= std::stod(r[hw]) > 0;
    if (r[algo] == "standard") {
      EXPECT_EQ(r[hw], "0") << "linear maps use no exp unit";
    }
    answer[r[light] + r[algo] + r[mode] + r[entries]] = r[covered] + "," + r[mismatch];
  }
  EXPECT_TRUE(coarse_positive);
  for (const std::string l : {"0", "1"}) {
    // exp.entries changes nothing for the standard maps and nothing in exact mode.
    EXPECT_EQ(answer[l + "standardtable2"], answer[l + "standardtable256"]);
    EXPECT_EQ(answer[l + "logpexact2"], answer[l + "logpexact256"]);
  }
  // ... and changes the coarse logarithmic maps of some light.
  EXPECT_TRUE(answer["0logptable2"] != answer["0logptable256"] ||
              answer["1logptable2"] != answer["1logptable256"]);
  // Bad --vary: a key twice, an unknown key, a sweep axis, a value out of range.
  SweepConfig bad = c;
  bad.vary = {{"exp.entries", {"2"}}, {"exp.entries", {"4"}}};
  EXPECT_THROW(validate_sweep_settings(bad), InputError);
  bad.vary = {{"exp.entires", {"2"}}};
  EXPECT_THROW(validate_sweep_settings(bad), InputError);
  bad.vary = {{"shadow.texels", {"4096"}}};
  EXPECT_THROW(validate_sweep_settings(bad), InputError);
  bad.vary = {{"exp.bits", {"99"}}};
  EXPECT_THROW(validate_sweep_settings(bad), InputError);
  fs::remove_all(d);
}

// The images of light 0 (one report.json for all algorithms at the largest budget) stay whole
// when a rerun adds an algorithm: the finished algorithm is rendered again for them.
TEST(Sweep, ImagesHoldEveryAlgorithmAfterAResumeThatAddsOne) {
  const Scene scene = make_plane_poles(1);
  const fs::path d = fresh_dir("images");
  SweepConfig c = small_config(scene, d);
  c.algorithms = {"standard"};
  run_sweep(c);
  c.algorithms = {"standard", "logp"};
  const SweepSummary s = run_sweep(c);
  EXPECT_EQ(s.skipped, 6u);
  EXPECT_EQ(s.run, 6u);
  EXPECT_EQ(read_csv(d / "runs.csv").rows.size(), 12u);  // no row written twice
  const fs::path images = d / "images" / "plane-poles-default";
  const std::string report = slurp(images / "report.json");
  EXPECT_NE(report.find("\"algorithm\": \"standard\""), std::string::npos);
  EXPECT_NE(report.find("\"algorithm\": \"logp\""), std::string::npos);
  EXPECT_TRUE(fs::exists(images / "standard" / "frame.exr"));
  EXPECT_TRUE(fs::exists(images / "logp" / "frame.exr"));
  fs::remove_all(d);
}

TEST(Report, ReferencesOnlyFilesThatExist) {
  const Scene scene = make_plane_poles(1);
  const fs::path d = fresh_dir("report");
  SweepConfig c = small_config(scene, d / "sweep");
  c.lights = 0;
  c.gammas_deg = {30, 60};
  run_sweep(c);
  const ReportSummary r = write_html_report(d / "sweep", d / "html");
  EXPECT_GE(r.plots, 5u);
  EXPECT_EQ(r.render_outputs, 1u);
  EXPECT_EQ(r.sweep_rows, 8u);
  const std::string html = slurp(r.html);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  // runs.csv has the timing model's cycles, so the error against hardware cycles is plotted
  // beside the error against host seconds (plots.cpp).
  EXPECT_NE(html.find("Speed against error"), std::string::npos);
  EXPECT_NE(html.find("Hardware cycles against error"), std::string::npos);
  bool cycles_plot = false;
  for (const auto& e : fs::directory_iterator(d / "html" / "plots"))
    cycles_plot = cycles_plot || e.path().filename().string().rfind("pareto_cycles_", 0) == 0;
  EXPECT_TRUE(cycles_plot);
  // Every src/href is a data URI, an in-page anchor, or a file next to the page; no network.
  // (A scan for src=" and href=" rather than std::regex, whose GCC 12 headers warn under ASan.)
  std::vector<std::string> targets;
  for (const std::string attribute : {"src=\"", "href=\""}) {
    for (size_t at = html.find(attribute); at != std::string::npos;
         at = html.find(attribute, at + 1)) {
      const size_t begin = at + attribute.size(), end = html.find('"', begin);
      ASSERT_NE(end, std::string::npos) << "unterminated " << attribute;
      targets.push_back(html.substr(begin, end - begin));
    }
  }
  size_t files = 0;
  for (const std::string& target : targets) {
    if (target.rfind("data:", 0) == 0 || target.rfind("#", 0) == 0) continue;
    EXPECT_EQ(target.find("://"), std::string::npos) << target;
    EXPECT_TRUE(fs::exists(d / "html" / target)) << target;
    ++files;
  }
  EXPECT_GE(files, 5u);
  // Every plot as SVG and PNG, the page linking both; no temporary file left in the folder.
  size_t svgs = 0;
  for (const auto& e : fs::directory_iterator(d / "html" / "plots")) {
    const fs::path f = e.path();
    EXPECT_NE(f.filename().string().front(), '.') << f;
    if (f.extension() != ".svg") continue;
    ++svgs;
    fs::path png = f;
    png.replace_extension(".png");
    EXPECT_TRUE(fs::exists(png)) << png;
    EXPECT_NE(html.find("href=\"plots/" + png.filename().string() + "\""), std::string::npos)
        << png.filename();
  }
  EXPECT_EQ(svgs, r.plots);
  EXPECT_THROW(write_html_report(d / "missing", d / "html2"), InputError);
  fs::remove_all(d);
}

// `logpsm bench --quick --json` produces the documented keys. The CLI is a separate target: the
// test finds it next to this executable's folder (build/apps/logpsm) and skips when not built.
TEST(Bench, QuickJsonHasTheKeys) {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path cli = self.parent_path().parent_path() / "apps" / "logpsm";
  if (!fs::exists(cli)) GTEST_SKIP() << "logpsm CLI not built";
  const fs::path d = fresh_dir("bench");
  const fs::path out = d / "bench.json";
  // The smallest workloads: the JSON's shape is under test, not the speed.
  const std::string cmd =
      "\"" + cli.string() +
      "\" bench --quick --json --workload exp-unit --min-reps 1 --min-time 0 > \"" + out.string() +
      "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string text = slurp(out);
  for (const char* key : {"\"machine\"", "\"hardware_threads\"", "\"workloads\"", "\"exp_unit\"",
                          "\"ns_per_evaluation\"", "\"targets\"", "\"quick\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  const std::string cmd2 = "\"" + cli.string() +
                           "\" bench --quick --json --workload log-ratio --scene plane-poles "
                           "--res 256 --min-reps 1 --min-time 0 > \"" +
                           out.string() + "\"";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  const std::string text2 = slurp(out);
  for (const char* key : {"\"log_over_linear\"", "\"log_ratio\"", "\"linear_s\"", "\"log_s\""})
    EXPECT_NE(text2.find(key), std::string::npos) << key;
  const std::string bad = "\"" + cli.string() + "\" bench --workload nonsense > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
  fs::remove_all(d);
}

}  // namespace
}  // namespace logpsm::sweep
