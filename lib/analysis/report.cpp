#include "logpsm/analysis/report.h"

#include "logpsm/core/schema.h"
#include "logpsm/plot/canvas.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace logpsm::analysis {

std::string fmt_number(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Fields joined by `sep` (appending piecewise; GCC 12 warns falsely on long operator+ chains).
std::string join(const std::vector<std::string>& fields, const char* sep) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) out += sep;
    out += fields[i];
  }
  return out;
}

std::string status_text(const Table4Row& r) {
  if (r.status == Table4Row::Status::not_implemented) return "not implemented";
  std::string m = "failed: " + r.message;
  for (char& c : m)
    if (c == ',' || c == '\n' || c == '|') c = ';';
  return m;
}

std::string dir_text(const Direction& d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g / %.4g", d.gamma / kDeg, d.azimuth / kDeg);
  return buf;
}

}  // namespace

std::string table4_notes(const Table4& t) {
  const double step = 180.0 / (t.n_gamma - 1);
  char buf[1024];
  std::string s;
  std::snprintf(buf, sizeof buf,
                "Storage factor S over light directions; directional light, the whole view "
                "frustum (no scene clipping), f/n = %g, field of view %g deg (theta = %g deg), "
                "square image.\n",
                t.fn, t.fov_deg, t.fov_deg / 2);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "Light directions: the whole sphere on a deterministic grid: gamma = 0, %g, ..., "
                "180 deg (%d values; gamma = angle between the view direction and the direction "
                "to the light) x azimuth = 0, %g, ..., %g deg (%d values) around the view "
                "direction (azimuth 0 = the camera's up); gamma = 0 and 180 once each; %d "
                "directions.\n",
                step, t.n_gamma, 360.0 / t.n_azimuth, 360.0 - 360.0 / t.n_azimuth, t.n_azimuth,
                t.directions);
  s += buf;
  s += "min_s and max_s are over all sampled directions; mean_s and mean_maps are averages over "
       "the sphere of directions weighted by solid angle (each grid point its cell; the poles a "
       "cap of half a gamma step). S(l) = S(-l) for a directional light, so the hemisphere "
       "gives the same numbers.\n";
  s += t.cos_theta ? "S includes the 1/cos^2(theta) factor (--cos-theta).\n"
                   : "S leaves out the 1/cos^2(theta) factor, as Table IV does (--cos-theta "
                     "includes it).\n";
  s += "bound: the error-bound parameterization F_b (Sec. 4): one map per face chosen by Eq. 46, "
       "S = sum over those faces of R_b,s R_b,t with R_b = rho_b = integral of 1/delta_b (Eqs. "
       "47, 51, 59-61), integrated numerically.\n";
  if (t.rel_reference.empty())
    s += "rel_mean: no reference row was computed (it is left empty).\n";
  else
    s += "rel_mean = mean_s / mean_s of " + t.rel_reference + ".\n";
  std::snprintf(buf, sizeof buf, "Computed in %.2f s.\n", t.seconds);
  s += buf;
  return s;
}

std::string table4_csv(const Table4& t) {
  std::string s = csv_schema_line(kTable4Schema) +
                  "\nalgorithm,min_s,max_s,max_over_min,mean_s,rel_mean,mean_maps\n";
  for (const Table4Row& r : t.rows) {
    s += r.algorithm;
    if (r.status != Table4Row::Status::ok) {
      s += ',';
      s += status_text(r);
      s += ",,,,,\n";
      continue;
    }
    const double ratio = r.min_s > 0 ? r.max_s / r.min_s : NAN;
    s += ',';
    s += join(
        {fmt_number(r.min_s), fmt_number(r.max_s), fmt_number(ratio), fmt_number(r.mean_s),
         t.rel_reference.empty() ? std::string() : fmt_number(r.rel_mean), fmt_number(r.mean_maps)},
        ",");
    s += '\n';
  }
  return s;
}

std::string table4_markdown(const Table4& t) {
  std::string s =
      "| algorithm | min S | max S | max/min | mean S | rel. mean | mean # maps | min at "
      "(gamma / azimuth, deg) | max at (gamma / azimuth, deg) |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const Table4Row& r : t.rows) {
    s += "| " + r.algorithm + " | ";
    if (r.status != Table4Row::Status::ok) {
      s += status_text(r) + " | | | | | | | |\n";
      continue;
    }
    const double ratio = r.min_s > 0 ? r.max_s / r.min_s : NAN;
    s += join({fmt_number(r.min_s, 3), fmt_number(r.max_s, 3), fmt_number(ratio, 3),
               fmt_number(r.mean_s, 3),
               t.rel_reference.empty() ? std::string() : fmt_number(r.rel_mean, 3),
               fmt_number(r.mean_maps, 3), dir_text(r.argmin), dir_text(r.argmax)},
              " | ");
    s += " |\n";
  }
  s += "\n";
  std::string notes = table4_notes(t);
  size_t start = 0;
  while (start < notes.size()) {
    const size_t nl = notes.find('\n', start);
    s += "- " + notes.substr(start, nl - start) + "\n";
    start = nl == std::string::npos ? notes.size() : nl + 1;
  }
  return s;
}

std::string curve_csv(const std::vector<CurvePoint>& points) {
  std::string s =
      csv_schema_line(kCurveSchema) + "\nalgorithm,gamma_deg,azimuth_deg,S,R_s,R_t,maps\n";
  for (const CurvePoint& c : points)
    s += join({c.algorithm, fmt_number(c.gamma_deg, 10), fmt_number(c.azimuth_deg, 10),
               fmt_number(c.sample.S, 8), fmt_number(c.sample.R_s, 8), fmt_number(c.sample.R_t, 8),
               std::to_string(c.sample.maps)},
              ",") +
         "\n";
  return s;
}

plot::XYPlot curve_plot_layout() {
  plot::XYPlot p;
  p.x_fixed = plot::FixedRange{0, 180, 30};
  p.log_y = true;
  p.y_decades = true;
  p.markers = false;
  p.line_width = 1.5;
  p.width = 800;
  p.height = 500;
  return p;
}

plot::PlotCanvas curve_plot(const std::vector<CurvePoint>& points, double fn, double fov_deg,
                            bool cos_theta) {
  std::vector<plot::XYSeries> series;
  std::map<std::string, size_t> index;
  for (const CurvePoint& c : points) {
    auto it = index.find(c.algorithm);
    if (it == index.end()) {
      it = index.emplace(c.algorithm, series.size()).first;
      series.push_back({c.algorithm, {}, {}, {}});
    }
    series[it->second].x.push_back(c.gamma_deg);
    series[it->second].y.push_back(c.sample.S);
  }
  plot::XYPlot p = curve_plot_layout();
  char title[160];
  std::snprintf(title, sizeof title, "Storage factor S against gamma (f/n = %g, fov %g deg%s)", fn,
                fov_deg, cos_theta ? ", with 1/cos^2(theta)" : "");
  p.title = title;
  p.x_label = "gamma (degrees between view direction and direction to the light)";
  p.y_label = "S (log scale)";
  return plot::xy_plot(p, series);
}

std::string curve_svg(const std::vector<CurvePoint>& points, double fn, double fov_deg,
                      bool cos_theta) {
  return plot::to_svg(curve_plot(points, fn, fov_deg, cos_theta), {.xml_prolog = true});
}

std::string face_csv(const FaceProfile& p) {
  const bool plan = !p.points.empty() && p.points.front().has_plan;
  std::string s = csv_schema_line(kFaceSchema) +
                  "\nface,v,x,y,z,d_e,cos_phi_lx,cos_phi_ly,delta_b_t,delta_b_s,rho_b_t,rho_b_s";
  if (plan) s += ",partition,delta_l_t,delta_l_s,M_t,M_s";
  s += "\n";
  for (const FacePoint& q : p.points) {
    std::vector<std::string> f = {to_string(p.face),
                                  fmt_number(q.v, 10),
                                  fmt_number(q.world.x, 10),
                                  fmt_number(q.world.y, 10),
                                  fmt_number(q.world.z, 10),
                                  fmt_number(q.d_e, 10),
                                  fmt_number(q.cos_phi_lx, 10),
                                  fmt_number(q.cos_phi_ly, 10),
                                  fmt_number(q.delta_b_t, 10),
                                  fmt_number(q.delta_b_s, 10),
                                  fmt_number(q.rho_b_t, 10),
                                  fmt_number(q.rho_b_s, 10)};
    if (plan)
      for (std::string x :
           {std::to_string(q.partition), fmt_number(q.delta_l_t, 10), fmt_number(q.delta_l_s, 10),
            fmt_number(q.M_t, 10), fmt_number(q.M_s, 10)})
        f.push_back(x);
    s += join(f, ",");
    s += "\n";
  }
  return s;
}

}  // namespace logpsm::analysis
