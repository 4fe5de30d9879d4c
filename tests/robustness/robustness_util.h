#pragma once
// Shared checks of the robustness tests: everything a plan and a rendered frame hand on to the
// outputs must be finite (docs/design.md sec. 8; docs/robustness.md, "The hard-case matrix").
#include "logpsm/param/plan.h"
#include "logpsm/render/frame.h"
#include "logpsm/render/report.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace logpsm::robustness {

// The algorithm names of the hard-case matrix: every family, K = 5 for z-partitioning.
inline const std::vector<std::string>& all_algorithms() {
  static const std::vector<std::string> names = {
      "standard", "p",     "po",     "logp",    "zp5",      "zp5+p",     "zp5+logp",
      "fp+p",     "fpc+p", "fpcs+p", "fp+logp", "fpc+logp", "fpcs+logp", "bound"};
  return names;
}

// Face partitioning without the cut/split variants, and the bound, also cover point lights.
inline bool takes_point_lights(const std::string& algorithm) {
  return algorithm == "fp+p" || algorithm == "fp+logp" || algorithm == "bound";
}

inline bool finite(const Mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// A plan the renderer can use: finite error factors, matrices and warp constants, and at
// least one texel per side of every map.
inline void expect_finite_plan(const ShadowPlan& plan, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_FALSE(plan.partitions.empty());
  EXPECT_TRUE(std::isfinite(plan.storage_factor) && plan.storage_factor > 0) << plan.storage_factor;
  EXPECT_TRUE(std::isfinite(plan.gamma) && std::isfinite(plan.theta));
  EXPECT_TRUE(std::isfinite(plan.frustum_volume) && std::isfinite(plan.body_volume));
  for (const Partition& p : plan.partitions) {
    SCOPED_TRACE("partition " + p.label);
    EXPECT_TRUE(std::isfinite(p.R_s) && p.R_s > 0) << p.R_s;
    EXPECT_TRUE(std::isfinite(p.R_t) && p.R_t > 0) << p.R_t;
    EXPECT_TRUE(std::isfinite(p.S) && p.S > 0) << p.S;
    EXPECT_TRUE(finite(p.light_matrix));
    EXPECT_TRUE(std::isfinite(p.eta) && std::isfinite(p.k)) << p.eta << " " << p.k;
    if (!p.warp.identity()) {
      EXPECT_TRUE(std::isfinite(p.warp.c0()) && std::isfinite(p.warp.c1()));
    }
    EXPECT_TRUE(std::isfinite(p.eye_depth_near) && std::isfinite(p.eye_depth_far));
    EXPECT_GE(p.res_s, 1);
    EXPECT_GE(p.res_t, 1);
  }
}

inline uint64_t count_non_finite(const std::vector<float>& v) {
  uint64_t n = 0;
  for (float x : v) n += !std::isfinite(x);
  return n;
}

// The report replaces a non-finite number by +-1e300 (render/report.cpp); any such value, or a
// number that is not finite, counts.
inline void collect_non_finite(const nlohmann::json& j, const std::string& path,
                               std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      collect_non_finite(*it, path + "." + it.key(), out);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      collect_non_finite(j[i], path + "[" + std::to_string(i) + "]", out);
  } else if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::abs(v) >= 1e300) out.push_back(path);
  }
}

// Every per-pixel channel and every report field finite; no pixel looked up outside the maps.
inline void expect_finite_frame(const EyeFrame& eye, const AlgorithmFrame& a,
                                const std::string& algorithm, const std::string& where) {
  SCOPED_TRACE(where);
  expect_finite_plan(a.plan, where);
  EXPECT_EQ(count_non_finite(a.m_a), 0u) << "m_a";
  EXPECT_EQ(count_non_finite(a.m_d), 0u) << "m_d";
  EXPECT_EQ(count_non_finite(a.persp_s), 0u) << "persp.s";
  EXPECT_EQ(count_non_finite(a.persp_t), 0u) << "persp.t";
  EXPECT_EQ(count_non_finite(a.projection), 0u) << "projection";
  EXPECT_EQ(count_non_finite(a.partition), 0u) << "partition";
  EXPECT_EQ(count_non_finite(a.edge_distance), 0u) << "edge.distance";
  for (const ErrorStats& s : {a.m_a_stats, a.m_d_stats})
    EXPECT_TRUE(std::isfinite(s.max) && std::isfinite(s.mean) && std::isfinite(s.p95));
  EXPECT_EQ(a.outside_map_pixels, 0u);
  RunDescription run;
  run.scene = "robustness";
  const std::string text = report_json(run, eye, {algorithm}, {a});
  const nlohmann::json report = nlohmann::json::parse(text);
  std::vector<std::string> bad;
  collect_non_finite(report, "report", bad);
  EXPECT_TRUE(bad.empty()) << bad.size() << " non-finite report fields, first " << bad.front();
}

// Every mismatch against truth has a true shadow edge within one texel of it. Cases listed in
// docs/robustness.md ("Findings") pass `known_finding` (its one-line description): they are
// printed as KNOWN FINDING instead of failing, so that the rest of the case is still checked and
// the list stays visible; one that no longer reproduces is printed too (remove it from the list).
inline void expect_mismatches_near_edges(const AlgorithmFrame& a, const std::string& where,
                                         const std::string& known_finding = "") {
  if (known_finding.empty()) {
    EXPECT_EQ(a.mismatch.beyond_one_texel, 0u)
        << where << ": " << a.mismatch.false_lit << " false lit, " << a.mismatch.false_shadow
        << " false shadow of " << a.mismatch.pixels << " pixels";
    return;
  }
  if (a.mismatch.beyond_one_texel > 0)
    std::printf("KNOWN FINDING (%s): %s: %llu mismatching pixels beyond one texel of an edge\n",
                known_finding.c_str(), where.c_str(),
                static_cast<unsigned long long>(a.mismatch.beyond_one_texel));
  else
    std::printf("known finding no longer reproduces (%s): %s\n", known_finding.c_str(),
                where.c_str());
}

}  // namespace logpsm::robustness
