// Table IV (Lloyd et al. 2008) reproduced by computation through build_plan, the bound row, and
// the paper's qualitative claims. Fewer light directions than the CLI's default keep this fast.
#include "logpsm/analysis/report.h"
#include "logpsm/analysis/storage.h"
#include "logpsm/plot/canvas.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace logpsm::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kTestSamples = 13;  // 15-degree grid: 290 directions

const Table4Row& row(const Table4& t, const std::string& name) {
  for (const Table4Row& r : t.rows)
    if (r.algorithm == name) return r;
  throw std::runtime_error("no row " + name);
}

// Table IV's min_s column (f/n = 1000, theta = 30 deg, without 1/cos^2(theta)): the comparison
// targets, reproduced here by computation (the paper prints 3 significant digits).
TEST(Table4, MinEntriesWithinOnePercentOfThePaper) {
  const std::pair<const char*, double> paper[] = {
      {"standard", 8.65e5}, {"p", 865},    {"logp", 5.98},  {"zp5", 51.4},     {"zp5+p", 12.9},
      {"zp5+logp", 5.98},   {"zp7", 27.4}, {"zp7+p", 10.2}, {"zp7+logp", 5.98}};
  std::vector<std::string> names;
  for (const auto& [n, v] : paper) names.push_back(n);
  const Table4 t = compute_table4(1000, 60, kTestSamples, false, names);
  for (const auto& [n, v] : paper) {
    const Table4Row& r = row(t, n);
    ASSERT_EQ(r.status, Table4Row::Status::ok) << n << ": " << r.message;
    EXPECT_NEAR(r.min_s, v, 0.01 * v) << n;
    EXPECT_EQ(r.nonfinite, 0) << n;
  }
}

// Table IV: LogP's minimum (5.98, an overhead light) equals the bound's: with the light over the
// view (gamma = 90 deg) F_b on the bottom face is log(f/n) / (2 tan(theta)) (Eq. 88 without
// the cos(theta) factors, the face tilted by theta to the light).
TEST(Table4, BoundAtAnOverheadLightEqualsLogP) {
  const Frustum fr = Frustum::from(1000, 60);
  const Sample bound = evaluate(kBoundName, fr, 90 * kDeg, 0, false);
  const Sample logp = evaluate("logp", fr, 90 * kDeg, 0, false);
  const double closed = std::log(1000.0) / (2 * std::tan(30 * kDeg));
  EXPECT_NEAR(bound.S, closed, 1e-8 * closed);
  EXPECT_NEAR(logp.S, closed, 1e-8 * closed);
  EXPECT_NEAR(bound.S, 5.98, 0.01 * 5.98);  // Table IV, LogP min S
  EXPECT_EQ(bound.maps, 1);
  // With --cos-theta both gain the same 1/cos^2(theta).
  const double c2 = std::pow(std::cos(30 * kDeg), 2);
  EXPECT_NEAR(evaluate(kBoundName, fr, 90 * kDeg, 0, true).S, closed / c2, 1e-8 * closed);
  EXPECT_NEAR(evaluate("logp", fr, 90 * kDeg, 0, true).S, closed / c2, 1e-8 * closed);
}

TEST(Table4, LogPMinimumEqualsTheBoundsAndZPkLogPMinimumDoesNotDependOnK) {
  std::vector<std::string> names = {"logp", kBoundName};
  for (int k = 1; k <= 8; ++k) names.push_back("zp" + std::to_string(k) + "+logp");
  const Table4 t = compute_table4(1000, 60, kTestSamples, false, names);
  const double logp_min = row(t, "logp").min_s;
  EXPECT_NEAR(row(t, kBoundName).min_s, logp_min, 1e-6 * logp_min);
  for (int k = 1; k <= 8; ++k)
    EXPECT_NEAR(row(t, "zp" + std::to_string(k) + "+logp").min_s, logp_min, 1e-6 * logp_min)
        << "k = " << k;
  // ... which is not so for uniform z-partitions (Sec. 7): the minimum falls with k.
  const Table4 u = compute_table4(1000, 60, kTestSamples, false, {"zp3", "zp5"});
  EXPECT_LT(row(u, "zp5").min_s, 0.8 * row(u, "zp3").min_s);
}

// Sec. 7: FP+LogP has the lowest maximum and mean S of the algorithms (the bound aside), and the
// bound is below every algorithm's mean.
TEST(Table4, FacePartitionedLogPHasTheLowestMaxAndMean) {
  if (!is_algorithm_name("fp+logp")) GTEST_SKIP() << "fp+logp is not implemented in this build";
  std::vector<std::string> names = table4_algorithms();
  const Table4 t = compute_table4(1000, 60, kTestSamples, false, names);
  const Table4Row& fp = row(t, "fp+logp");
  ASSERT_EQ(fp.status, Table4Row::Status::ok);
  EXPECT_EQ(t.rel_reference, "fp+logp");
  EXPECT_DOUBLE_EQ(fp.rel_mean, 1.0);
  for (const Table4Row& r : t.rows) {
    if (r.status != Table4Row::Status::ok || r.algorithm == "fp+logp") continue;
    if (r.algorithm == kBoundName) {
      // For a directional light FP+LogP is F_b (delta_b linear in y on side faces, constant on
      // end faces: docs/parameterizations.md), so the numerically integrated bound and the
      // plan builder's FP+LogP, two independent computations, agree to rounding.
      EXPECT_NEAR(r.mean_s, fp.mean_s, 1e-6 * fp.mean_s);
      EXPECT_NEAR(r.max_s, fp.max_s, 1e-6 * fp.max_s);
      EXPECT_NEAR(r.min_s, fp.min_s, 1e-6 * fp.min_s);
      continue;
    }
    EXPECT_GE(r.max_s, fp.max_s) << r.algorithm;
    EXPECT_GE(r.mean_s, fp.mean_s) << r.algorithm;
  }
}

// Names build_plan does not accept are reported, not fatal; unknown names are failures.
TEST(Table4, UnacceptedNamesAreReportedNotFatal) {
  const Table4 t = compute_table4(1000, 60, 3, false, {"fpcs+logp", "nonsense", "standard"});
  EXPECT_EQ(row(t, "fpcs+logp").status, is_algorithm_name("fpcs+logp")
                                            ? Table4Row::Status::ok
                                            : Table4Row::Status::not_implemented);
  EXPECT_EQ(row(t, "nonsense").status, Table4Row::Status::failed);
  EXPECT_EQ(row(t, "standard").status, Table4Row::Status::ok);
  EXPECT_TRUE(t.rel_reference.empty() || t.rel_reference == "fpcs+logp");
}

// Hard directions (gamma 0, the frustum's edge theta, 90 and 180 degrees, each approached) and a
// large f/n: every S finite and positive.
TEST(Table4, EverySampleIsFiniteIncludingTheDegenerateDirections) {
  const double theta = 30.0;
  const double gammas[] = {0, 1e-6, theta - 1e-3, theta + 1e-3, 90, 180 - 1e-6, 180};
  for (double fn : {1000.0, 1e5}) {
    const Frustum fr = Frustum::from(fn, 60);
    for (const std::string& name : table4_algorithms()) {
      if (name != kBoundName && !is_algorithm_name(name)) continue;
      for (double g : gammas)
        for (double az : {0.0, 45.0, 90.0, 200.0}) {
          const Sample s = evaluate(name, fr, g * kDeg, az * kDeg, false);
          EXPECT_TRUE(std::isfinite(s.S) && s.S > 0)
              << name << " f/n " << fn << " gamma " << g << " azimuth " << az << " S " << s.S;
          EXPECT_TRUE(std::isfinite(s.R_s) && std::isfinite(s.R_t)) << name;
          EXPECT_GE(s.maps, 1) << name;
        }
    }
  }
}

TEST(SphereGrid, WeightsCoverTheSphereAndTheGridHasTheKeyDirections) {
  for (int n : {3, 13, 14, 91}) {
    const std::vector<Direction> g = sphere_grid(n);
    double w = 0;
    bool overhead = false, pole0 = false, pole180 = false, side = false;
    for (const Direction& d : g) {
      w += d.weight;
      EXPECT_GT(d.weight, 0);
      overhead |= std::abs(d.gamma - 90 * kDeg) < 1e-12 && d.azimuth == 0;
      side |= std::abs(d.gamma - 90 * kDeg) < 1e-12 && std::abs(d.azimuth - 90 * kDeg) < 1e-12;
      pole0 |= d.gamma == 0;
      pole180 |= std::abs(d.gamma - 180 * kDeg) < 1e-12;
    }
    EXPECT_NEAR(w, 1.0, 1e-12) << n;
    EXPECT_TRUE(overhead && side && pole0 && pole180) << n;
    const int m = grid_gamma_count(n);
    EXPECT_EQ(g.size(), size_t(m - 2) * size_t(2 * (m - 1)) + 2) << n;
  }
  EXPECT_THROW(sphere_grid(2), InputError);
}

// --- output well-formedness ---------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
size_t fields(const std::string& line) {
  return size_t(std::count(line.begin(), line.end(), ',')) + 1;
}

// The first line is the format record "# schema=NAME version=V tool=..." (core/schema.h), then
// the header; every line has the header's field count and every non-empty numeric field parses
// as a finite number; no "nan"/"inf" anywhere.
void expect_wellformed_csv(const std::string& csv, size_t first_text_fields, const Schema& schema) {
  const auto lines = lines_of(csv);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], csv_schema_line(schema));
  const size_t n = fields(lines[1]);
  for (size_t i = 2; i < lines.size(); ++i) {
    ASSERT_EQ(fields(lines[i]), n) << lines[i];
    std::istringstream in(lines[i]);
    std::string f;
    for (size_t k = 0; std::getline(in, f, ','); ++k) {
      if (k < first_text_fields || f.empty() || f.rfind("not implemented", 0) == 0 ||
          f.rfind("failed", 0) == 0)
        continue;
      size_t used = 0;
      const double v = std::stod(f, &used);
      EXPECT_EQ(used, f.size()) << f;
      EXPECT_TRUE(std::isfinite(v)) << f;
    }
  }
  for (const char* bad : {"nan", "inf", "NaN", "Inf"}) EXPECT_EQ(csv.find(bad), std::string::npos);
}

TEST(Output, CsvIsWellFormed) {
  const Table4 t =
      compute_table4(1000, 60, 5, false, {"standard", "zp5+logp", kBoundName, "fp+logp"});
  const std::string csv = table4_csv(t);
  EXPECT_EQ(lines_of(csv)[1], "algorithm,min_s,max_s,max_over_min,mean_s,rel_mean,mean_maps");
  expect_wellformed_csv(csv, 1, kTable4Schema);
  EXPECT_EQ(lines_of(csv).size(), 6u);  // the format line, the header, 4 algorithms
  const std::string md = table4_markdown(t);
  EXPECT_NE(md.find("1/cos^2(theta)"), std::string::npos);
  EXPECT_NE(md.find("whole sphere"), std::string::npos);

  const auto curve = compute_curve({"standard", "logp", kBoundName}, 1000, 60, 12, 30, false);
  EXPECT_EQ(curve.size(), 3u * 13u);
  expect_wellformed_csv(curve_csv(curve), 1, kCurveSchema);

  const Frustum fr = Frustum::from(1000, 60);
  Light l;
  l.direction = glm::normalize(Vec3(0, -1, 0.2));
  for (FaceId f : kAllFaces) {
    const FaceProfile p = compute_face_profile(fr, f, l, "logp", 20, false);
    const std::string csv_f = face_csv(p);
    expect_wellformed_csv(csv_f, 1, kFaceSchema);
    EXPECT_NE(lines_of(csv_f)[1].find("M_t"), std::string::npos);
  }
  // A directional light parallel to the near face (delta_b infinite there): still finite output.
  Light edge;
  edge.direction = {0, -1, 0};
  expect_wellformed_csv(
      face_csv(compute_face_profile(fr, FaceId::near, edge, "standard", 4, false)), 1, kFaceSchema);
}

// LogP with an overhead light (gamma = 90): the map covers exactly the bottom face's shadow and
// M-tilde_t is constant along it, log(f/n) / (2 tan(theta)) (Eq. 88 / 102 without cos(theta)
// factors, the face tilted by theta to the light), which is also the bound's R_b,t there.
// FP+LogP with the light along the bottom face's normal (gamma = 90 - theta) does the same with
// Eq. 88's cos(phi_l) = 1 value, log(f/n) / (2 tan(theta) cos(theta)).
TEST(Output, FaceProfileOfLogPMatchesTheBound) {
  const Frustum fr = Frustum::from(1000, 60);
  const View view = fr.view();
  Light overhead;
  overhead.direction = -to_light_from_angles(view, 90 * kDeg, 0);
  const FaceProfile p = compute_face_profile(fr, FaceId::bottom, overhead, "logp", 50, false);
  EXPECT_TRUE(p.selected);
  const double r = std::log(1000.0) / (2 * std::tan(fr.theta));
  EXPECT_NEAR(p.bound.R_t, r, 1e-8 * r);
  EXPECT_NEAR(p.bound.R_s, 1.0, 1e-9);
  for (size_t i = 1; i < p.points.size();
       ++i) {  // v = 0 is the near edge, shared with the near face
    EXPECT_NEAR(p.points[i].M_t, r, 1e-6 * r) << p.points[i].v;
    EXPECT_NEAR(p.points[i].rho_b_t, r, 1e-8 * r);
  }
  if (!is_algorithm_name("fp+logp")) return;
  Light normal;
  normal.direction = -face_frame(fr, FaceId::bottom).z;
  const FaceProfile q = compute_face_profile(fr, FaceId::bottom, normal, "fp+logp", 50, false);
  const double r88 = r / std::cos(fr.theta);
  EXPECT_NEAR(q.bound.R_t, r88, 1e-8 * r88);
  for (size_t i = 1; i < q.points.size(); ++i) EXPECT_NEAR(q.points[i].M_t, r88, 1e-6 * r88);
}

// A minimal XML check: the prolog, one <svg> root, every element closed in order.
void expect_wellformed_svg(const std::string& svg) {
  ASSERT_EQ(svg.rfind("<?xml", 0), 0u);
  std::vector<std::string> stack;
  size_t pos = svg.find("?>") + 2;
  int roots = 0;
  while ((pos = svg.find('<', pos)) != std::string::npos) {
    const size_t end = svg.find('>', pos);
    ASSERT_NE(end, std::string::npos);
    const std::string tag = svg.substr(pos + 1, end - pos - 1);
    EXPECT_EQ(tag.find('<'), std::string::npos) << tag;
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty()) << tag;
      EXPECT_EQ(stack.back(), tag.substr(1));
      stack.pop_back();
    } else if (tag.back() != '/') {
      const std::string name = tag.substr(0, tag.find(' '));
      if (stack.empty()) {
        ++roots;
        EXPECT_EQ(name, "svg");
      }
      stack.push_back(name);
    }
    pos = end + 1;
  }
  EXPECT_TRUE(stack.empty());
  EXPECT_EQ(roots, 1);
  for (const char* bad : {"nan", "inf"}) EXPECT_EQ(svg.find(bad), std::string::npos) << bad;
}

TEST(Output, SvgIsWellFormedWithAxesAndLegend) {
  const auto curve = compute_curve({"standard", "p", "logp", kBoundName}, 1000, 60, 36, 0, false);
  const std::string svg = curve_svg(curve, 1000, 60, false);
  expect_wellformed_svg(svg);
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 10, true);
  size_t polylines = 0;
  for (size_t p = 0; (p = svg.find("<polyline", p)) != std::string::npos; ++p) ++polylines;
  EXPECT_EQ(polylines, 4u);
  for (const char* label : {">standard<", ">logp<", ">bound<", ">1e0<", ">1e6<", ">180<", "gamma"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(plot::xml_escape("a<b&\"c\">"), "a&lt;b&amp;&quot;c&quot;&gt;");
}

}  // namespace
}  // namespace logpsm::analysis
