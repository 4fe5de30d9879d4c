#pragma once
// Plots and summary tables of a sweep folder (runs.csv, cdf.csv, curve.csv), as SVG written by
// a small C++ writer: no plotting library to install, the same output on every machine, and
// SVG embeds directly in the HTML report (docs/reports.md says why not PNG).
#include "sweep/csv.h"

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::sweep {

struct XYSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<std::string> point_labels;  // optional, one per point (e.g. the texel budget)
};

struct XYPlot {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  bool lines = true;  // connect the points of a series (in the order given)
  bool markers = true;
  int width = 760, height = 480;
};

// The SVG document. Points with non-finite coordinates, or <= 0 on a log axis, are skipped;
// a plot without any point says so in its body.
std::string svg_xy_plot(const XYPlot& plot, const std::vector<XYSeries>& series);

// One (scene, view, algorithm, texel budget) over the sweep's lights (status ok rows only).
struct RunAggregate {
  std::string scene, view, algorithm;
  uint64_t texels = 0;
  size_t lights = 0, failed = 0;
  double mismatch_percent_mean = 0;  // mean over lights of the frame's mismatch percentage
  double m_d_max_median = 0;         // median over lights of the frame's max m_d
  double m_d_mean_mean = 0, m_a_mean_mean = 0;
  double raster_lookup_s_median = 0;  // transform + raster + lookup seconds
  double atlas_bytes_mean = 0;
  double dram_bytes_mean = 0;  // NaN when the sweep ran without the memory model
  double beyond_one_texel_mean = 0;
};
std::vector<RunAggregate> aggregate_runs(const CsvTable& runs);

struct PlotFile {
  std::string file;  // name inside the plots folder
  std::string title, caption;
};

// Writes every plot that the folder's CSVs support into `plots_dir` and returns them in the
// order a report shows them: per scene and view the Pareto plots (mismatch % and max m_d
// against raster+lookup seconds), error against storage and against DRAM bytes, the error CDFs;
// then S against gamma.
std::vector<PlotFile> write_sweep_plots(const std::filesystem::path& sweep_dir,
                                        const std::filesystem::path& plots_dir);

}  // namespace logpsm::sweep
