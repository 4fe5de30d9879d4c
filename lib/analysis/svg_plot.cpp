#include "analysis/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace logpsm::analysis {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

}  // namespace

std::string svg_log_plot(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PlotSeries& s : series)
    for (double y : s.y)
      if (std::isfinite(y) && y > 0) lo = std::min(lo, y), hi = std::max(hi, y);
  if (!(lo <= hi)) lo = 1, hi = 10;
  int d_lo = int(std::floor(std::log10(lo))), d_hi = int(std::ceil(std::log10(hi)));
  if (d_hi <= d_lo) d_hi = d_lo + 1;

  const double W = spec.width, H = spec.height;
  const double left = 80, right = 190, top = 40, bottom = 60;
  const double pw = W - left - right, ph = H - top - bottom;
  const double xr = spec.x_max > spec.x_min ? spec.x_max - spec.x_min : 1.0;
  auto px = [&](double x) { return left + (x - spec.x_min) / xr * pw; };
  auto py = [&](double y) { return top + ph - (std::log10(y) - d_lo) / (d_hi - d_lo) * ph; };

  std::string o;
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(spec.width) +
       "\" height=\"" + std::to_string(spec.height) + "\" viewBox=\"0 0 " +
       std::to_string(spec.width) + " " + std::to_string(spec.height) + "\">\n";
  o +=
      "<rect x=\"0\" y=\"0\" width=\"" + num(W) + "\" height=\"" + num(H) + "\" fill=\"white\"/>\n";
  o += "<g font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<text x=\"" + num(W / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" +
       xml_escape(spec.title) + "</text>\n";
  // Grid and ticks: decades (labelled) and 2..9 minor ticks on y; x every x_tick.
  for (int d = d_lo; d <= d_hi; ++d) {
    const double y = py(std::pow(10.0, d));
    o += "<line x1=\"" + num(left) + "\" y1=\"" + num(y) + "\" x2=\"" + num(left + pw) +
         "\" y2=\"" + num(y) + "\" stroke=\"#dddddd\"/>\n";
    o += "<text x=\"" + num(left - 8) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">1e" +
         std::to_string(d) + "</text>\n";
    if (d < d_hi)
      for (int m = 2; m <= 9; ++m) {
        const double ym = py(m * std::pow(10.0, d));
        o += "<line x1=\"" + num(left - 4) + "\" y1=\"" + num(ym) + "\" x2=\"" + num(left) +
             "\" y2=\"" + num(ym) + "\" stroke=\"black\"/>\n";
      }
  }
  if (spec.x_tick > 0)
    for (double x = spec.x_min; x <= spec.x_max + 1e-9 * xr; x += spec.x_tick) {
      const double X = px(x);
      o += "<line x1=\"" + num(X) + "\" y1=\"" + num(top) + "\" x2=\"" + num(X) + "\" y2=\"" +
           num(top + ph) + "\" stroke=\"#eeeeee\"/>\n";
      o += "<line x1=\"" + num(X) + "\" y1=\"" + num(top + ph) + "\" x2=\"" + num(X) + "\" y2=\"" +
           num(top + ph + 5) + "\" stroke=\"black\"/>\n";
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", x);
      o += "<text x=\"" + num(X) + "\" y=\"" + num(top + ph + 20) + "\" text-anchor=\"middle\">" +
           buf + "</text>\n";
    }
  o += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(pw) + "\" height=\"" +
       num(ph) + "\" fill=\"none\" stroke=\"black\"/>\n";
  o += "<text x=\"" + num(left + pw / 2) + "\" y=\"" + num(H - 15) + "\" text-anchor=\"middle\">" +
       xml_escape(spec.x_label) + "</text>\n";
  o += "<text x=\"20\" y=\"" + num(top + ph / 2) +
       "\" text-anchor=\"middle\" transform=\"rotate(-90 20 " + num(top + ph / 2) + ")\">" +
       xml_escape(spec.y_label) + "</text>\n";
  // Series and legend.
  for (size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    const char* colour = kColours[i % (sizeof kColours / sizeof kColours[0])];
    std::string pts;
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!(std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && s.y[k] > 0)) continue;
      if (!pts.empty()) pts += ' ';
      pts += num(px(s.x[k]));
      pts += ',';
      pts += num(py(s.y[k]));
    }
    if (!pts.empty())
      o += "<polyline fill=\"none\" stroke=\"" + std::string(colour) +
           "\" stroke-width=\"1.5\" points=\"" + pts + "\"/>\n";
    const double ly = top + 10 + 18 * double(i);
    o += "<line x1=\"" + num(left + pw + 15) + "\" y1=\"" + num(ly) + "\" x2=\"" +
         num(left + pw + 40) + "\" y2=\"" + num(ly) + "\" stroke=\"" + colour +
         "\" stroke-width=\"2\"/>\n";
    o += "<text x=\"" + num(left + pw + 46) + "\" y=\"" + num(ly + 4) + "\">" +
         xml_escape(s.label) + "</text>\n";
  }
  o += "</g>\n</svg>\n";
  return o;
}

}  // namespace logpsm::analysis
