#include "logpsm/sweep/html_report.h"

#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/plot/canvas.h"
#include "logpsm/sweep/explore.h"
#include "logpsm/sweep/plots.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace logpsm::sweep {

namespace fs = std::filesystem;
using nlohmann::json;
using plot::xml_escape;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 |
                       uint32_t(uint8_t(in[i + 2]));
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i < in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "&ndash;";
  char b[40];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

// Render output folders: report.json with an "algorithms" array whose entries have images.
std::vector<fs::path> find_render_outputs(const fs::path& from) {
  std::vector<fs::path> out;
  const auto consider = [&](const fs::path& dir) {
    if (fs::exists(dir / "report.json")) out.push_back(dir);
  };
  consider(from);
  for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator();
       ++it) {
    if (it.depth() >= 3) it.disable_recursion_pending();
    if (it->is_directory()) consider(it->path());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

const char* kCss = R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1500px}
h1{font-size:22px}h2{font-size:18px;margin-top:32px;border-bottom:1px solid #ccc}
h3{font-size:15px}table{border-collapse:collapse;font-size:12px;margin:8px 0}
td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}th{background:#f3f3f3}
td.l,th.l{text-align:left}.imgs{display:flex;flex-wrap:wrap;gap:12px}
.imgs figure{margin:0}.imgs img{width:256px;image-rendering:pixelated;border:1px solid #ccc}
figcaption{font-size:12px;color:#555;max-width:760px}.plot{margin:12px 0}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(260px,1fr));gap:8px}
)";

std::string render_section(const fs::path& dir, const fs::path& from, size_t& images) {
  json report;
  try {
    std::ifstream f(dir / "report.json");
    report = json::parse(f);
  } catch (const std::exception&) {
    return "";  // not a render report: skip it
  }
  if (!report.contains("algorithms") || !report["algorithms"].is_array()) return "";
  // A render report of a format this logpsm does not read is refused, not skipped.
  check_json_schema(fs::relative(dir / "report.json", from).generic_string(), report,
                    kReportSchema);
  std::string rel = fs::relative(dir, from).generic_string();
  if (rel == ".") rel = "(top folder)";
  std::string h = "<h2>Render output: " + xml_escape(rel) + "</h2>\n";
  if (report.contains("inputs")) {
    const json& in = report["inputs"];
    h += "<p>scene " + xml_escape(in.value("scene", std::string("?")));
    if (in.contains("texel_budget")) h += ", texel budget " + in["texel_budget"].dump();
    if (report.contains("eye") && report["eye"].contains("visible_pixels"))
      h += ", " + report["eye"]["visible_pixels"].dump() + " visible pixels";
    h += "</p>\n";
  }
  h += "<table><tr><th class=l>algorithm</th><th>texels</th><th>S</th><th>partitions</th>"
       "<th>weighted mismatch %</th><th>mismatch %</th><th>near edge</th><th>away</th>"
       "<th>beyond 1 texel</th>"
       "<th>max m_d</th><th>mean m_d</th><th>p95 m_d</th><th>max m_a</th>"
       "<th>raster s</th><th>lookup s</th></tr>\n";
  for (const json& a : report["algorithms"]) {
    const json mis = a.value("mismatch", json::object());
    const json wmis = a.value("weighted_mismatch", json::object());
    const json err = a.value("error", json::object());
    const json md = err.value("m_d", json::object()), ma = err.value("m_a", json::object());
    const json t = a.value("timings_s", json::object());
    h += "<tr><td class=l>" + xml_escape(a.value("algorithm", std::string("?"))) + "</td><td>" +
         fmt(num(a, "texels_total"), "%.0f") + "</td><td>" + fmt(num(a, "storage_factor")) +
         "</td><td>" + std::to_string(a.value("partitions", json::array()).size()) + "</td><td>" +
         fmt(100 * num(wmis, "fraction"), "%.3f") + "</td><td>" +
         fmt(100 * num(mis, "fraction"), "%.3f") + "</td><td>" +
         fmt(num(mis, "near_edge"), "%.0f") + "</td><td>" +
         fmt(num(mis, "away_from_edge"), "%.0f") + "</td><td>" +
         fmt(num(mis, "beyond_one_texel"), "%.0f") + "</td><td>" + fmt(num(md, "max")) +
         "</td><td>" + fmt(num(md, "mean")) + "</td><td>" + fmt(num(md, "p95")) + "</td><td>" +
         fmt(num(ma, "max")) + "</td><td>" + fmt(num(t, "transform") + num(t, "raster"), "%.3f") +
         "</td><td>" + fmt(num(t, "lookup"), "%.3f") + "</td></tr>\n";
  }
  h += "</table>\n";
  const char* kinds[][2] = {{"md.png", "m_d (green 1 px ... dark red 11 px)"},
                            {"mismatch.png", "mismatch (red false lit, blue false shadow)"},
                            {"shadow.png", "shadow map"},
                            {"truth.png", "ray-traced truth"}};
  for (const auto& kind : kinds) {
    std::string row;
    for (const json& a : report["algorithms"]) {
      const std::string algo = a.value("algorithm", std::string());
      const fs::path png = dir / algo / kind[0];
      if (algo.empty() || !fs::exists(png)) continue;
      row += "<figure><img alt=\"" + xml_escape(algo + " " + kind[0]) +
             "\" src=\"data:image/png;base64," + base64(read_file(png)) + "\"><figcaption>" +
             xml_escape(algo) + "</figcaption></figure>\n";
      ++images;
    }
    if (!row.empty())
      h += "<h3>" + xml_escape(kind[1]) + "</h3>\n<div class=imgs>\n" + row + "</div>\n";
  }
  return h;
}

// A Table (run_stats.h) as HTML: its notes as a paragraph, then the table.
std::string html_table(const Table& t) {
  std::string h;
  if (!t.notes.empty()) {
    h += "<p>";
    for (size_t i = 0; i < t.notes.size(); ++i) h += (i ? "<br>" : "") + xml_escape(t.notes[i]);
    h += "</p>\n";
  }
  const auto cls = [&](size_t i) {
    return i < t.left.size() && t.left[i] ? std::string(" class=l") : std::string();
  };
  h += "<table><tr>";
  for (size_t i = 0; i < t.header.size(); ++i)
    h += "<th" + cls(i) + ">" + xml_escape(t.header[i]) + "</th>";
  h += "</tr>\n";
  for (const auto& r : t.rows) {
    h += "<tr>";
    for (size_t i = 0; i < r.size(); ++i) h += "<td" + cls(i) + ">" + xml_escape(r[i]) + "</td>";
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

// explore.csv and explore.svg of `logpsm explore` (explore.h): the Pareto front of each group
// and the plot (copied next to the page, as the sweep's plots are).
std::string explore_section(const fs::path& from, const fs::path& out, size_t& plots) {
  const CsvTable t = read_csv(from / "explore.csv", &kExploreSchema);
  const std::string o = "explore.csv";
  const size_t runs_at = t.require("runs", o), pareto = t.require("pareto", o),
               meets = t.require("meets_budget", o), cheapest = t.require("cheapest", o),
               minimize = t.require("minimize", o), budget_at = t.require("budget", o),
               cost = t.require("cost", o), failed = t.require("failed", o);
  std::string h = "<h2>Designs against the budget (logpsm explore)</h2>\n";
  if (t.rows.empty()) return h + "<p>explore.csv holds no design.</p>\n";
  const std::string cost_name = t.rows.front()[minimize];
  const std::vector<BudgetCondition> budget = parse_budget(t.rows.front()[budget_at]);
  h += "<p>" + std::to_string(t.rows.size()) + " designs; budget <code>" +
       xml_escape(budget_text(budget)) + "</code>; cost <code>" + xml_escape(cost_name) +
       "</code>. The Pareto front (no design is as cheap and as good in every budget column "
       "and better in one); * marks the cheapest design meeting the budget (docs/sweeps.md, "
       "\"Exploring designs: logpsm explore\").</p>\n";
  Table front;
  front.header.push_back("");
  front.left.push_back(true);
  // The columns before `runs` name the design (and its group).
  for (size_t c = 0; c < runs_at; ++c) {
    front.header.push_back(t.header[c]);
    front.left.push_back(true);
  }
  std::vector<size_t> shown{cost};
  front.header.push_back(cost_name);
  for (const BudgetCondition& b : budget) {
    const int c = t.column(b.column);
    if (c < 0 || std::find(shown.begin(), shown.end(), size_t(c)) != shown.end()) continue;
    shown.push_back(size_t(c));
    front.header.push_back(b.column);
  }
  front.left.resize(front.header.size(), false);
  for (const char* c : {"runs", "failed", "meets budget"}) {
    front.header.push_back(c);
    front.left.push_back(false);
  }
  for (const auto& r : t.rows) {
    if (r[pareto] != "1") continue;
    std::vector<std::string> row{r[cheapest] == "1" ? "*" : ""};
    for (size_t c = 0; c < runs_at; ++c) row.push_back(r[c]);
    for (size_t c : shown) row.push_back(format_number(field_number(r[c]), "%.4g"));
    row.push_back(r[runs_at]);
    row.push_back(r[failed]);
    row.push_back(r[meets] == "1" ? "yes" : "no");
    front.rows.push_back(std::move(row));
  }
  h += html_table(front);
  if (fs::exists(from / "explore.svg")) {
    fs::create_directories(out / "plots");
    std::string links;
    for (const char* f : {"explore.svg", "explore.png"})
      if (fs::exists(from / f)) {
        write_text_atomically(out / "plots" / f, read_file(from / f));
        links +=
            std::string(" <a href=\"plots/") + f + "\">" + (f[8] == 's' ? "SVG" : "PNG") + "</a>";
      }
    ++plots;
    h += "<div class=plot>" + read_file(from / "explore.svg") +
         "<figcaption>The cost against the first budget column: every design (grey), the "
         "Pareto front (line), the cheapest design meeting the budget (black) or, when none "
         "does, the closest (red), and the bound." +
         links + "</figcaption></div>\n";
  }
  return h;
}

}  // namespace

ReportSummary write_html_report(const fs::path& from, const fs::path& out) {
  if (!fs::is_directory(from))
    throw InputError("--from: " + from.filename().string() + " is not a folder");
  fs::create_directories(out);
  ReportSummary summary;
  summary.html = out / "index.html";
  std::string body;
  // Sweep tables and plots.
  const std::vector<PlotFile> plots = write_sweep_plots(from, out / "plots");
  summary.plots = plots.size();
  if (fs::exists(from / "runs.csv")) {
    const CsvTable runs = read_csv(from / "runs.csv", &kRunsSchema);
    summary.sweep_rows = runs.rows.size();
    body += "<h2>Sweep: " + std::to_string(runs.rows.size()) +
            " runs</h2>\n<p>Each line is one configuration (scene, view, algorithm, texel budget "
            "and every configuration key) over the sweep's light directions (runs.csv has every "
            "run; docs/sweeps.md its columns; docs/reports.md this table).</p>\n" +
            html_table(light_distribution_table(aggregate_runs(runs)));
  }
  if (fs::exists(from / "explore.csv")) body += explore_section(from, out, summary.plots);
  if (!plots.empty()) {
    body += "<h2>Plots</h2>\n";
    for (const PlotFile& p : plots) {
      std::string svg = read_file(out / "plots" / p.file);
      body += "<div class=plot><h3>" + xml_escape(p.title) + "</h3>\n" + svg + "<figcaption>" +
              xml_escape(p.caption) + " <a href=\"plots/" + xml_escape(p.file) +
              "\">SVG</a> <a href=\"plots/" + xml_escape(p.png) + "\">PNG</a></figcaption></div>\n";
    }
  }
  for (const fs::path& dir : find_render_outputs(from)) {
    size_t images = 0;
    const std::string section = render_section(dir, from, images);
    if (section.empty()) continue;
    body += section;
    ++summary.render_outputs;
  }
  if (body.empty())
    throw InputError("--from: " + from.filename().string() +
                     " holds no sweep (runs.csv), explore.csv, curve.csv or render output "
                     "(report.json)");
  const std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<title>logpsm report</title>\n<style>" +
      std::string(kCss) +
      "</style></head><body>\n<h1>logpsm: speed against error</h1>\n"
      "<p>Mismatch is against an Embree ray-cast of the same pixels; m_a and m_d (Eqs. 83, 85) "
      "are projected texel area and diagonal in pixels; times are wall-clock seconds of the "
      "simulated pipeline on this machine.</p>\n" +
      body + "</body></html>\n";
  write_text_atomically(summary.html, html);
  return summary;
}

}  // namespace logpsm::sweep
