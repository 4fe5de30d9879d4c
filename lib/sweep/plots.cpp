#include "sweep/plots.h"

#include "analysis/report.h"
#include "core/error.h"
#include "plot/raster.h"
#include "plot/xy_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace logpsm::sweep {

namespace fs = std::filesystem;
using plot::XYPlot;
using plot::XYSeries;

namespace {

std::string fmt(double v, const char* f) {
  char b[40];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  return n ? s / double(n) : NAN;
}

double to_double(const std::string& s) {
  if (s.empty()) return NAN;
  try {
    return std::stod(s);
  } catch (const std::exception&) {
    return NAN;
  }
}

std::string texel_label(uint64_t t) {
  const double side = std::sqrt(double(t));
  if (std::fabs(side - std::round(side)) < 1e-9) return fmt(side, "%.0f") + "^2";
  return std::to_string(t);
}

std::string safe_name(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

}  // namespace

std::vector<RunAggregate> aggregate_runs(const CsvTable& runs) {
  const std::string o = "runs.csv";
  const size_t st = runs.require("status", o), mis = runs.require("mismatch_fraction", o),
               wm = runs.require("weighted_mismatch", o), mdx = runs.require("m_d_max", o),
               mdm = runs.require("m_d_mean", o), mam = runs.require("m_a_mean", o),
               rl = runs.require("raster_lookup_s", o), ab = runs.require("atlas_bytes", o),
               db = runs.require("dram_bytes", o), bt = runs.require("beyond_one_texel", o),
               vp = runs.require("visible_pixels", o);
  struct Acc {
    size_t failed = 0;
    std::vector<double> mis, wm, mdx, mdm, mam, rl, ab, db, bt;
  };
  std::map<std::tuple<std::string, std::string, std::string, uint64_t>, Acc> groups;
  for (const auto& r : runs.rows) {
    Acc& a = groups[{r[0], r[1], r[3], csv_u64(r[4], o)}];
    if (r[st] != "ok") {
      ++a.failed;
      continue;
    }
    a.mis.push_back(100 * to_double(r[mis]));
    a.wm.push_back(100 * to_double(r[wm]));
    a.mdx.push_back(to_double(r[mdx]));
    a.mdm.push_back(to_double(r[mdm]));
    a.mam.push_back(to_double(r[mam]));
    a.rl.push_back(to_double(r[rl]));
    a.ab.push_back(to_double(r[ab]));
    a.db.push_back(to_double(r[db]));
    const double pixels = to_double(r[vp]);
    a.bt.push_back(pixels > 0 ? 100 * to_double(r[bt]) / pixels : NAN);
  }
  std::vector<RunAggregate> out;
  for (const auto& [k, a] : groups) {
    RunAggregate g;
    std::tie(g.scene, g.view, g.algorithm, g.texels) = k;
    g.lights = a.mis.size();
    g.failed = a.failed;
    g.mismatch_percent_mean = mean(a.mis);
    g.weighted_percent_mean = mean(a.wm);
    g.m_d_max_median = median(a.mdx);
    g.m_d_mean_mean = mean(a.mdm);
    g.m_a_mean_mean = mean(a.mam);
    g.raster_lookup_s_median = median(a.rl);
    g.atlas_bytes_mean = mean(a.ab);
    g.dram_bytes_mean = mean(a.db);
    g.beyond_one_texel_mean = mean(a.bt);
    out.push_back(g);
  }
  return out;
}

std::vector<PlotFile> write_sweep_plots(const fs::path& dir, const fs::path& plots_dir) {
  std::vector<PlotFile> plots;
  fs::create_directories(plots_dir);
  const auto emit = [&](const std::string& file, const std::string& title,
                        const std::string& caption, const plot::PlotCanvas& canvas) {
    const fs::path png = plot::write_plot(plots_dir / file, canvas);
    plots.push_back({file, png.filename().string(), title, caption});
  };
  // Algorithms in the order they first appear in runs.csv, so that colours follow the command
  // line and are the same in every plot.
  std::vector<std::string> order;
  if (fs::exists(dir / "runs.csv")) {
    const CsvTable runs = read_csv(dir / "runs.csv");
    const std::vector<RunAggregate> agg = aggregate_runs(runs);
    for (const auto& r : runs.rows)
      if (std::find(order.begin(), order.end(), r[3]) == order.end()) order.push_back(r[3]);
    std::set<std::pair<std::string, std::string>> scene_views;
    for (const RunAggregate& g : agg) scene_views.insert({g.scene, g.view});
    for (const auto& [scene, view] : scene_views) {
      const std::string sv = scene + " / " + view;
      const auto series = [&](auto x_of, auto y_of) {
        std::vector<XYSeries> out;
        for (const std::string& algo : order) {
          XYSeries s;
          s.label = algo;
          for (const RunAggregate& g : agg)
            if (g.scene == scene && g.view == view && g.algorithm == algo && g.lights > 0) {
              s.x.push_back(x_of(g));
              s.y.push_back(y_of(g));
              s.point_labels.push_back(texel_label(g.texels));
            }
          if (!s.x.empty()) out.push_back(std::move(s));
        }
        return out;
      };
      const auto secs = [](const RunAggregate& g) { return g.raster_lookup_s_median; };
      const auto mis = [](const RunAggregate& g) { return g.weighted_percent_mean; };
      const auto mdx = [](const RunAggregate& g) { return g.m_d_max_median; };
      const std::string base = safe_name(scene + "-" + view);
      XYPlot p;
      p.log_x = true;
      p.log_y = true;
      p.title = "Speed against error: " + sv;
      p.x_label = "raster + lookup seconds (median over lights)";
      p.y_label = "shading-weighted mismatch % (mean over lights)";
      emit("pareto_mismatch_" + base + ".svg", p.title + " (mismatch)",
           "Shading-weighted mismatch against ray-traced truth (each mismatching pixel weighted "
           "by its n.l), against the time of shadow-map generation and lookup; one line per "
           "algorithm, one point per texel budget (labels).",
           plot::xy_plot(p, series(secs, mis)));
      p.y_label = "max m_d, pixels (median over lights)";
      emit("pareto_md_" + base + ".svg", p.title + " (max m_d)",
           "The largest projected texel diagonal m_d (Eq. 85) in the frame, median over the "
           "lights, against raster + lookup seconds.",
           plot::xy_plot(p, series(secs, mdx)));
      p.title = "Error against storage: " + sv;
      p.x_label = "atlas bytes (4 per texel)";
      p.y_label = "shading-weighted mismatch % (mean over lights)";
      emit("storage_" + base + ".svg", p.title,
           "Shading-weighted mismatch against the bytes of the texel atlas holding every "
           "partition's map.",
           plot::xy_plot(p, series([](const RunAggregate& g) { return g.atlas_bytes_mean; }, mis)));
      p.title = "Error against DRAM traffic: " + sv;
      p.x_label = "DRAM bytes: depth generation + lookup fetches (hardware model)";
      emit("dram_" + base + ".svg", p.title,
           "Shading-weighted mismatch against the memory model's DRAM bytes (depth tile cache "
           "with compression, lookup texture cache), mean over the lights.",
           plot::xy_plot(p, series([](const RunAggregate& g) { return g.dram_bytes_mean; }, mis)));
    }
  }
  if (fs::exists(dir / "cdf.csv")) {
    const CsvTable cdf = read_csv(dir / "cdf.csv");
    // (scene, view, metric) -> per (algorithm, texels) series; one plot per texel budget.
    std::map<std::tuple<std::string, std::string, std::string, uint64_t>,
             std::map<std::string, XYSeries>>
        groups;
    for (const auto& r : cdf.rows) {
      XYSeries& s = groups[{r[0], r[1], r[4], csv_u64(r[3], "cdf.csv")}][r[2]];
      s.label = r[2];
      s.x.push_back(to_double(r[5]));
      s.y.push_back(to_double(r[6]));
      if (std::find(order.begin(), order.end(), r[2]) == order.end()) order.push_back(r[2]);
    }
    for (auto& [k, by_algo] : groups) {
      const auto& [scene, view, metric, texels] = k;
      std::vector<XYSeries> series;
      for (const std::string& a : order)
        if (by_algo.count(a)) {
          XYSeries s = by_algo[a];
          if (metric != "weighted_mismatch_percent") {
            // Drop the flat tails so the axis covers where the distribution changes.
            size_t first = 0, last = s.y.size();
            while (first + 1 < s.y.size() && s.y[first + 1] <= 0) ++first;
            while (last > first + 1 && s.y[last - 2] >= 1) --last;
            s.x = std::vector<double>(s.x.begin() + long(first), s.x.begin() + long(last));
            s.y = std::vector<double>(s.y.begin() + long(first), s.y.begin() + long(last));
          }
          series.push_back(std::move(s));
        }
      XYPlot p;
      p.markers = metric == "weighted_mismatch_percent";
      p.log_x = metric != "weighted_mismatch_percent";
      const std::string sv = scene + " / " + view + ", " + texel_label(texels) + " texels";
      p.title =
          (metric == "weighted_mismatch_percent" ? std::string("Weighted mismatch % over lights: ")
                                                 : "Per-pixel " + metric + " CDF: ") +
          sv;
      p.x_label = metric == "weighted_mismatch_percent"
                      ? "shading-weighted mismatch % of the frame"
                      : metric + " (pixels; Eq. " + (metric == "m_a" ? "83" : "85") + ")";
      p.y_label =
          metric == "weighted_mismatch_percent" ? "fraction of lights" : "fraction of pixels";
      emit("cdf_" + metric + "_" + safe_name(scene + "-" + view) + "_" + std::to_string(texels) +
               ".svg",
           p.title,
           metric == "weighted_mismatch_percent"
               ? "Distribution over the sweep's light directions of the frame's "
                 "shading-weighted mismatch percentage (Fig. 18 in spirit)."
               : "Cumulative distribution of per-pixel " + metric +
                     " pooled over every visible pixel of every light direction (Fig. 18 in "
                     "spirit).",
           plot::xy_plot(p, series));
    }
  }
  if (fs::exists(dir / "curve.csv")) {
    const CsvTable curve = read_csv(dir / "curve.csv");
    const size_t ca = curve.require("algorithm", "curve.csv"),
                 cg = curve.require("gamma_deg", "curve.csv"), cs = curve.require("S", "curve.csv");
    std::vector<XYSeries> series;
    for (const auto& r : curve.rows) {
      if (series.empty() || series.back().label != r[ca]) series.push_back({r[ca], {}, {}, {}});
      series.back().x.push_back(to_double(r[cg]));
      series.back().y.push_back(to_double(r[cs]));
    }
    XYPlot p = analysis::curve_plot_layout();
    p.title = "Storage factor S against gamma (analysis, the view's f/n and field of view)";
    p.x_label = "gamma (degrees)";
    p.y_label = "S (without 1/cos^2(theta))";
    emit("curve_S_gamma.svg", "S against gamma",
         "The analytic storage factor S of each algorithm as the light turns from the view "
         "direction (gamma 0) to behind the eye (180), azimuth 0 (logpsm analyze curve).",
         plot::xy_plot(p, series));
  }
  return plots;
}

}  // namespace logpsm::sweep
