#pragma once
// The report's one kind of plot: series of (x, y) points on linear or logarithmic axes, with a
// title, axis labels, grid, tick labels and a legend on the right, as a PlotCanvas (write it with
// plot::write_plot for the .svg and .png pair, or plot::to_svg). Used by the sweep's plots
// (lib/sweep/plots.cpp) and the S(gamma) curve of `logpsm analyze curve` (lib/analysis/report.cpp).
#include "logpsm/plot/canvas.h"

#include <optional>
#include <string>
#include <vector>

namespace logpsm::plot {

struct XYSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<std::string> point_labels;  // optional, one per point (e.g. the texel budget)
  // Optional, one per point: a translucent band in the series' colour from band_lo to band_hi
  // (a spread around the line, e.g. p95 to max), drawn under every line; the axis covers it. A
  // point without both values interrupts the band.
  std::vector<double> band_lo{}, band_hi{};
  // Per-series overrides of the plot's `lines` and `markers`, the marker radius and the colour
  // (default: the palette's next colour).
  std::optional<bool> lines{}, markers{};
  double marker_radius = 3.5;
  std::optional<Colour> colour{};
};

struct FixedRange {
  double min = 0, max = 1, tick = 0;  // a tick (grid line and label) every `tick` from min
};

struct XYPlot {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  bool lines = true;  // connect the points of a series (in the order given)
  bool markers = true;
  double line_width = 1.8;
  int width = 760, height = 480;
  // A linear x axis over a given range instead of one fitted to the data.
  std::optional<FixedRange> x_fixed;
  // A log y axis over whole decades around the data, labelled 1eN, with minor ticks at 2..9.
  bool y_decades = false;
  // A categorical x axis: x = 0, 1, ... stands for these labels, one tick each (log_x and
  // x_fixed are then ignored).
  std::vector<std::string> x_categories{};
};

// Points with non-finite coordinates, or <= 0 on a log axis, are skipped; a plot without any
// point says "no data" in its body. A degenerate range (one value) is widened so that the axis
// still has ticks.
PlotCanvas xy_plot(const XYPlot& plot, const std::vector<XYSeries>& series);

}  // namespace logpsm::plot
