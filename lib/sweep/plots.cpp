#include "logpsm/sweep/plots.h"

#include "logpsm/analysis/report.h"
#include "logpsm/core/error.h"
#include "logpsm/plot/raster.h"
#include "logpsm/plot/xy_plot.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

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
  return field_number(s);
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
  const size_t sc = runs.require("scene", o), vw = runs.require("view", o),
               al = runs.require("algorithm", o), tx = runs.require("texels", o),
               st = runs.require("status", o);
  const int mis = runs.column("mismatch_fraction"), wm = runs.column("weighted_mismatch"),
            hw = runs.column("hw_error_fraction"), mdx = runs.column("m_d_max"),
            mdm = runs.column("m_d_mean"), mam = runs.column("m_a_mean"),
            rl = runs.column("raster_lookup_s"), ab = runs.column("atlas_bytes"),
            db = runs.column("dram_bytes"), cy = runs.column("cycles"),
            bt = runs.column("beyond_one_texel"), vp = runs.column("visible_pixels"),
            li = runs.column("light"), ga = runs.column("gamma_deg"),
            az = runs.column("azimuth_deg");
  const std::vector<std::string> keys = config_columns(runs);
  std::vector<size_t> key_index;
  for (const std::string& k : keys) key_index.push_back(size_t(runs.column(k)));
  struct Acc {
    RunAggregate g;
    std::vector<double> mis, wm, hw, mdx, mdm, mam, rl, ab, db, cy, bt;
  };
  std::vector<Acc> accs;
  std::map<std::vector<std::string>, size_t> index;  // scene, view, algorithm, texels, keys
  const auto worse = [](WorstLight& w, double v, const std::vector<std::string>& r, int li_,
                        int ga_, int az_) {
    if (std::isfinite(v) && !(v <= w.value)) {
      w.value = v;
      w.light = field(r, li_);
      w.gamma_deg = field_number(field(r, ga_));
      w.azimuth_deg = field_number(field(r, az_));
    }
  };
  for (const auto& r : runs.rows) {
    std::vector<std::string> k{r[sc], r[vw], r[al], r[tx]};
    for (size_t i : key_index) k.push_back(r[i]);
    auto [it, fresh] = index.try_emplace(k, accs.size());
    if (fresh) {
      Acc a;
      a.g.scene = r[sc];
      a.g.view = r[vw];
      a.g.algorithm = r[al];
      a.g.texels = csv_u64(r[tx], o);
      for (size_t i = 0; i < keys.size(); ++i) a.g.config.emplace_back(keys[i], r[key_index[i]]);
      accs.push_back(std::move(a));
    }
    Acc& a = accs[it->second];
    if (r[st] != "ok") {
      ++a.g.failed;
      continue;
    }
    ++a.g.lights;
    const double w = field_number(field(r, wm)), h = field_number(field(r, hw));
    a.mis.push_back(field_number(field(r, mis)));
    a.wm.push_back(w);
    a.hw.push_back(h);
    a.mdx.push_back(field_number(field(r, mdx)));
    a.mdm.push_back(field_number(field(r, mdm)));
    a.mam.push_back(field_number(field(r, mam)));
    a.rl.push_back(field_number(field(r, rl)));
    a.ab.push_back(field_number(field(r, ab)));
    a.db.push_back(field_number(field(r, db)));
    a.cy.push_back(field_number(field(r, cy)));
    const double pixels = field_number(field(r, vp));
    a.bt.push_back(pixels > 0 ? 100 * field_number(field(r, bt)) / pixels : NAN);
    worse(a.g.worst_weighted, w, r, li, ga, az);
    worse(a.g.worst_hw_error, h, r, li, ga, az);
  }
  std::vector<RunAggregate> out;
  for (Acc& a : accs) {
    RunAggregate& g = a.g;
    g.mismatch_fraction = distribution(a.mis);
    g.weighted_mismatch = distribution(a.wm);
    g.hw_error_fraction = distribution(a.hw);
    g.m_d_max = distribution(a.mdx);
    g.mismatch_percent_mean = 100 * g.mismatch_fraction.mean;
    g.weighted_percent_mean = 100 * g.weighted_mismatch.mean;
    g.m_d_max_median = median(a.mdx);
    g.m_d_mean_mean = mean(a.mdm);
    g.m_a_mean_mean = mean(a.mam);
    g.raster_lookup_s_median = median(a.rl);
    g.cycles_median = median(a.cy);
    g.atlas_bytes_mean = mean(a.ab);
    g.dram_bytes_mean = mean(a.db);
    g.beyond_one_texel_mean = mean(a.bt);
    out.push_back(std::move(g));
  }
  std::stable_sort(out.begin(), out.end(), [](const RunAggregate& a, const RunAggregate& b) {
    return std::tie(a.scene, a.view, a.algorithm, a.texels) <
           std::tie(b.scene, b.view, b.algorithm, b.texels);
  });
  return out;
}

std::vector<std::string> varied_config_keys(const std::vector<RunAggregate>& agg) {
  // Over the configurations with an ok run: a failed run's row may leave its keys empty.
  std::vector<const RunAggregate*> ok;
  for (const RunAggregate& g : agg)
    if (g.lights > 0) ok.push_back(&g);
  std::vector<std::string> out;
  if (ok.empty()) return out;
  for (size_t i = 0; i < ok.front()->config.size(); ++i)
    for (const RunAggregate* g : ok)
      if (g->config[i].second != ok.front()->config[i].second) {
        out.push_back(ok.front()->config[i].first);
        break;
      }
  return out;
}

std::map<std::string, std::string> most_common_config(const CsvTable& runs) {
  std::map<std::string, std::string> out;
  const int st = runs.column("status");
  for (const std::string& k : config_columns(runs)) {
    const size_t c = size_t(runs.column(k));
    std::vector<std::pair<std::string, size_t>> counts;  // in order of appearance
    for (const auto& r : runs.rows) {
      if (field(r, st) != "ok") continue;
      auto it = std::find_if(counts.begin(), counts.end(),
                             [&](const auto& e) { return e.first == r[c]; });
      if (it == counts.end())
        counts.emplace_back(r[c], 1);
      else
        ++it->second;
    }
    size_t best = 0;
    for (size_t i = 1; i < counts.size(); ++i)
      if (counts[i].second > counts[best].second) best = i;
    if (!counts.empty()) out[k] = counts[best].first;
  }
  return out;
}

Table light_distribution_table(const std::vector<RunAggregate>& agg) {
  const std::vector<std::string> varied = varied_config_keys(agg);
  bool hw = false;
  for (const RunAggregate& g : agg) hw = hw || g.hw_error_fraction.n > 0;
  Table t;
  t.header = {"scene", "view", "algorithm", "texels"};
  t.left = {true, true, true, false};
  for (const std::string& k : varied) {
    t.header.push_back(k);
    t.left.push_back(true);
  }
  const auto add = [&](std::initializer_list<const char*> names) {
    for (const char* n : names) {
      t.header.push_back(n);
      t.left.push_back(false);
    }
  };
  add({"lights", "failed", "weighted%", "p95", "max", "mismatch%", "p95", "max"});
  if (hw) add({"hw err%", "p95", "max"});
  add({"max m_d", "p95", "max", "worst(wm)", "gamma", "az"});
  if (hw) add({"worst(hw)", "gamma", "az"});
  add({"atlas MB", "DRAM MB"});
  t.notes.push_back(
      "weighted%, mismatch%" + std::string(hw ? ", hw err%" : "") +
      " and max m_d: mean over the lights, then p95 (nearest rank) and max; worst(wm)" +
      (hw ? ", worst(hw): the light with the largest weighted mismatch, hw_error_fraction"
          : ": the light with the largest weighted mismatch") +
      " (its index, gamma and azimuth in degrees)");
  if (!agg.empty() && agg.front().config.size() > varied.size()) {
    std::string constant = "configuration keys with one value:";
    for (const auto& [k, v] : agg.front().config)
      if (std::find(varied.begin(), varied.end(), k) == varied.end()) constant += " " + k + "=" + v;
    t.notes.push_back(constant);
  }
  const auto pct = [](const Distribution& d, const char* f) {
    return std::vector<std::string>{format_number(100 * d.mean, f), format_number(100 * d.p95, f),
                                    format_number(100 * d.max, f)};
  };
  const auto worst = [](const WorstLight& w) {
    return std::vector<std::string>{w.light.empty() ? "-" : w.light,
                                    format_number(w.gamma_deg, "%.1f"),
                                    format_number(w.azimuth_deg, "%.1f")};
  };
  for (const RunAggregate& g : agg) {
    std::vector<std::string> r{g.scene, g.view, g.algorithm, std::to_string(g.texels)};
    for (const std::string& k : varied)
      for (const auto& [key, value] : g.config)
        if (key == k) r.push_back(value);
    const auto append = [&](const std::vector<std::string>& cells) {
      r.insert(r.end(), cells.begin(), cells.end());
    };
    append({std::to_string(g.lights), std::to_string(g.failed)});
    append(pct(g.weighted_mismatch, "%.3f"));
    append(pct(g.mismatch_fraction, "%.3f"));
    if (hw) append(pct(g.hw_error_fraction, "%.3g"));
    append({format_number(g.m_d_max.mean, "%.3g"), format_number(g.m_d_max.p95, "%.3g"),
            format_number(g.m_d_max.max, "%.3g")});
    append(worst(g.worst_weighted));
    if (hw) append(worst(g.worst_hw_error));
    append({format_number(g.atlas_bytes_mean / 1e6, "%.2f"),
            format_number(g.dram_bytes_mean / 1e6, "%.2f")});
    t.rows.push_back(std::move(r));
  }
  return t;
}

std::vector<PlotFile> write_sweep_plots(const fs::path& dir, const fs::path& plots_dir) {
  std::vector<PlotFile> plots;
  fs::create_directories(plots_dir);
  // The plots are drawn first and written (SVG, and the PNG rasterized) afterwards, in parallel:
  // each file is independent.
  std::vector<plot::PlotCanvas> canvases;
  const auto emit = [&](const std::string& file, const std::string& title,
                        const std::string& caption, const plot::PlotCanvas& canvas) {
    plots.push_back({file, "", title, caption});
    canvases.push_back(canvas);
  };
  // Algorithms in the order they first appear in runs.csv, so that colours follow the command
  // line and are the same in every plot.
  std::vector<std::string> order;
  if (fs::exists(dir / "runs.csv")) {
    const CsvTable runs = read_csv(dir / "runs.csv", &kRunsSchema);
    const std::vector<RunAggregate> agg = aggregate_runs(runs);
    const size_t al = runs.require("algorithm", "runs.csv");
    for (const auto& r : runs.rows)
      if (std::find(order.begin(), order.end(), r[al]) == order.end()) order.push_back(r[al]);
    // With configuration keys that vary, the plots against cost show one configuration: each
    // varied key at its most common value.
    const std::vector<std::string> varied = varied_config_keys(agg);
    const std::map<std::string, std::string> common = most_common_config(runs);
    const auto at_common = [&](const RunAggregate& g, const std::string& except) {
      for (const auto& [k, v] : g.config)
        if (k != except && std::find(varied.begin(), varied.end(), k) != varied.end() &&
            common.at(k) != v)
          return false;
      return true;
    };
    std::string common_text;
    for (const std::string& k : varied)
      common_text += (common_text.empty() ? "" : ", ") + k + "=" + common.at(k);
    const std::string config_note =
        varied.empty() ? ""
                       : " Configuration: " + common_text +
                             " (each varied configuration key at its most common value).";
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
            if (g.scene == scene && g.view == view && g.algorithm == algo && g.lights > 0 &&
                at_common(g, "")) {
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
           "algorithm, one point per texel budget (labels)." +
               config_note,
           plot::xy_plot(p, series(secs, mis)));
      p.y_label = "max m_d, pixels (median over lights)";
      emit("pareto_md_" + base + ".svg", p.title + " (max m_d)",
           "The largest projected texel diagonal m_d (Eq. 85) in the frame, median over the "
           "lights, against raster + lookup seconds." +
               config_note,
           plot::xy_plot(p, series(secs, mdx)));
      bool cycles = false;
      for (const RunAggregate& g : agg)
        cycles = cycles || (g.scene == scene && g.view == view && std::isfinite(g.cycles_median));
      if (cycles) {
        p.title = "Hardware cycles against error: " + sv;
        p.x_label = "hardware cycles of the frame's maps (median over lights)";
        p.y_label = "shading-weighted mismatch % (mean over lights)";
        emit("pareto_cycles_" + base + ".svg", p.title,
             "Shading-weighted mismatch against the timing model's cycles of shadow-map "
             "generation (every partition's map, one after the other; docs/hardware-model.md, "
             "\"Timing model\"), the simulated hardware's speed beside the host's seconds above." +
                 config_note,
             plot::xy_plot(p, series([](const RunAggregate& g) { return g.cycles_median; }, mis)));
      }
      p.title = "Error against storage: " + sv;
      p.x_label = "atlas bytes (4 per texel)";
      p.y_label = "shading-weighted mismatch % (mean over lights)";
      emit("storage_" + base + ".svg", p.title,
           "Shading-weighted mismatch against the bytes of the texel atlas holding every "
           "partition's map." +
               config_note,
           plot::xy_plot(p, series([](const RunAggregate& g) { return g.atlas_bytes_mean; }, mis)));
      p.title = "Error against DRAM traffic: " + sv;
      p.x_label = "DRAM bytes: depth generation + lookup fetches (hardware model)";
      emit("dram_" + base + ".svg", p.title,
           "Shading-weighted mismatch against the memory model's DRAM bytes (depth tile cache "
           "with compression, lookup texture cache), mean over the lights." +
               config_note,
           plot::xy_plot(p, series([](const RunAggregate& g) { return g.dram_bytes_mean; }, mis)));
      // Per varied key: the error against the key's values, the other keys at their most common
      // value, at the scene and view's largest texel budget.
      uint64_t largest = 0;
      for (const RunAggregate& g : agg)
        if (g.scene == scene && g.view == view) largest = std::max(largest, g.texels);
      for (const std::string& key : varied) {
        // The key's values in the order they first appear in runs.csv; numbers when all are.
        std::vector<std::string> values;
        const size_t kc = size_t(runs.column(key));
        const int st = runs.column("status");
        for (const auto& r : runs.rows)
          if (field(r, st) == "ok" &&
              std::find(values.begin(), values.end(), r[kc]) == values.end())
            values.push_back(r[kc]);
        bool numeric = true;
        double lo = INFINITY, hi = -INFINITY;
        for (const std::string& v : values) {
          const double x = field_number(v);
          numeric = numeric && std::isfinite(x);
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        std::string others;
        for (const std::string& k : varied)
          if (k != key) others += (others.empty() ? "" : ", ") + k + "=" + common.at(k);
        const auto key_series = [&](auto dist_of) {
          std::vector<XYSeries> out;
          for (const std::string& algo : order) {
            std::vector<std::pair<double, const RunAggregate*>> points;
            for (const RunAggregate& g : agg) {
              if (g.scene != scene || g.view != view || g.algorithm != algo ||
                  g.texels != largest || g.lights == 0 || !at_common(g, key))
                continue;
              const std::string& v =
                  std::find_if(g.config.begin(), g.config.end(), [&](const auto& e) {
                    return e.first == key;
                  })->second;
              const double x =
                  numeric ? field_number(v)
                          : double(std::find(values.begin(), values.end(), v) - values.begin());
              points.emplace_back(x, &g);
            }
            std::stable_sort(points.begin(), points.end(),
                             [](const auto& a, const auto& b) { return a.first < b.first; });
            XYSeries s;
            s.label = algo;
            for (const auto& [x, g] : points) {
              const Distribution& d = dist_of(*g);
              s.x.push_back(x);
              s.y.push_back(100 * d.mean);
              s.band_lo.push_back(100 * d.p95);
              s.band_hi.push_back(100 * d.max);
            }
            if (!s.x.empty()) out.push_back(std::move(s));
          }
          return out;
        };
        XYPlot kp;
        kp.log_x = numeric && lo > 0 && hi >= 10 * lo;
        if (!numeric) kp.x_categories = values;
        kp.x_label = key + (others.empty() ? "" : " (" + others + ")");
        const std::string where = sv + ", " + texel_label(largest) + " texels";
        const std::string band =
            " The line is the mean over the lights, the band spans their p95 (nearest rank) to "
            "their max; one line per algorithm at the largest texel budget" +
            (others.empty()
                 ? std::string(".")
                 : ", the other varied keys at their most common value (" + others + ").");
        const std::string file = "key_" + safe_name(key) + "_";
        kp.title = "Weighted mismatch against " + key + ": " + where;
        kp.y_label = "shading-weighted mismatch % (over lights)";
        emit(file + "weighted_mismatch_" + base + ".svg", kp.title,
             "Shading-weighted mismatch against ray-traced truth as " + key + " varies." + band,
             plot::xy_plot(kp, key_series([](const RunAggregate& g) -> const Distribution& {
                             return g.weighted_mismatch;
                           })));
        bool hw = false;
        for (const RunAggregate& g : agg) hw = hw || g.hw_error_fraction.n > 0;
        if (!hw) continue;
        kp.title = "Hardware error against " + key + ": " + where;
        kp.y_label = "hw_error_fraction, % of visible pixels";
        emit(file + "hw_error_fraction_" + base + ".svg", kp.title,
             "The share of visible pixels whose shadow answer under this hardware configuration "
             "differs from the exact reference configuration's, as " +
                 key + " varies." + band,
             plot::xy_plot(kp, key_series([](const RunAggregate& g) -> const Distribution& {
                             return g.hw_error_fraction;
                           })));
      }
    }
  }
  if (fs::exists(dir / "cdf.csv")) {
    const CsvTable cdf = read_csv(dir / "cdf.csv", &kCdfSchema);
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
    const CsvTable curve = read_csv(dir / "curve.csv", &kCurveSchema);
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
  tbb::parallel_for(size_t(0), plots.size(), [&](size_t k) {
    plots[k].png = plot::write_plot(plots_dir / plots[k].file, canvases[k]).filename().string();
  });
  return plots;
}

}  // namespace logpsm::sweep
