#pragma once
// A small self-contained SVG line-plot writer: linear x axis, logarithmic y axis, ticks, labels
// and a legend. No external tools.
#include <string>
#include <vector>

namespace logpsm::analysis {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // y > 0 (points with y <= 0 or non-finite are skipped)
};

struct PlotSpec {
  std::string title, x_label, y_label;
  double x_min = 0, x_max = 180, x_tick = 30;
  int width = 800, height = 500;
};

// The SVG document as text. The y range spans whole decades around the data.
std::string svg_log_plot(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// Escapes &, <, >, " for SVG/XML text and attributes.
std::string xml_escape(const std::string& s);

}  // namespace logpsm::analysis
