#pragma once
// Plots and summary tables of a sweep folder (runs.csv, cdf.csv, curve.csv). Each plot is written
// as SVG and PNG by the project's own plot writer (lib/plot): no plotting library to install, the
// same output on every machine, and the SVG embeds directly in the HTML report (docs/reports.md).
#include "sweep/csv.h"

#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::sweep {

// One (scene, view, algorithm, texel budget) over the sweep's lights (status ok rows only).
struct RunAggregate {
  std::string scene, view, algorithm;
  uint64_t texels = 0;
  size_t lights = 0, failed = 0;
  // Mean over lights of the frame's shading-weighted mismatch percentage (the headline,
  // docs/outputs.md) and of the raw mismatch percentage.
  double weighted_percent_mean = 0;
  double mismatch_percent_mean = 0;
  double m_d_max_median = 0;  // median over lights of the frame's max m_d
  double m_d_mean_mean = 0, m_a_mean_mean = 0;
  double raster_lookup_s_median = 0;  // transform + raster + lookup seconds
  double atlas_bytes_mean = 0;
  double dram_bytes_mean = 0;  // NaN when the sweep ran without the memory model
  double beyond_one_texel_mean = 0;
};
std::vector<RunAggregate> aggregate_runs(const CsvTable& runs);

struct PlotFile {
  std::string file;  // the SVG's name inside the plots folder
  std::string png;   // the PNG's name, next to it
  std::string title, caption;
};

// Writes every plot that the folder's CSVs support into `plots_dir`, each as NAME.svg and
// NAME.png (plot::write_plot), and returns them in the
// order a report shows them: per scene and view the Pareto plots (mismatch % and max m_d
// against raster+lookup seconds), error against storage and against DRAM bytes, the error CDFs;
// then S against gamma.
std::vector<PlotFile> write_sweep_plots(const std::filesystem::path& sweep_dir,
                                        const std::filesystem::path& plots_dir);

}  // namespace logpsm::sweep
