#pragma once
// Plots and summary tables of a sweep folder (runs.csv, cdf.csv, curve.csv). Each plot is written
// as SVG and PNG by the project's own plot writer (lib/plot): no plotting library to install, the
// same output on every machine, and the SVG embeds directly in the HTML report (docs/reports.md).
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/run_stats.h"

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace logpsm::sweep {

// The light at which a metric is largest among a configuration's lights.
struct WorstLight {
  std::string light;  // runs.csv's light index; empty when no light has a value
  double value = NAN;
  double gamma_deg = NAN, azimuth_deg = NAN;  // NaN when runs.csv has no such column
};

// One configuration over the sweep's lights: (scene, view, algorithm, texel budget, every
// configuration key: the dotted columns of runs.csv, run_stats.h). Columns are found by name; a
// column runs.csv lacks reads as empty. Status ok rows are the lights, the others `failed`.
struct RunAggregate {
  std::string scene, view, algorithm;
  uint64_t texels = 0;
  // The configuration keys in runs.csv's column order, with this configuration's values.
  std::vector<std::pair<std::string, std::string>> config;
  size_t lights = 0, failed = 0;
  // Mean over lights of the frame's shading-weighted mismatch percentage (the headline,
  // docs/outputs.md) and of the raw mismatch percentage.
  double weighted_percent_mean = 0;
  double mismatch_percent_mean = 0;
  double m_d_max_median = 0;  // median over lights of the frame's max m_d
  double m_d_mean_mean = 0, m_a_mean_mean = 0;
  double raster_lookup_s_median = 0;  // transform + raster + lookup seconds
  double cycles_median = 0;  // the timing model's cycles of the frame's maps; NaN without them
  double atlas_bytes_mean = 0;
  double dram_bytes_mean = 0;  // NaN when the sweep ran without the memory model
  double beyond_one_texel_mean = 0;
  // Distributions over the lights (mean, p95 by nearest rank, max) of the columns of the same
  // names: fractions as in runs.csv, m_d_max in pixels. hw_error_fraction has n = 0 when
  // runs.csv has no such column.
  Distribution weighted_mismatch, mismatch_fraction, hw_error_fraction, m_d_max;
  // The light with the largest weighted_mismatch and the one with the largest
  // hw_error_fraction (the first in runs.csv's order on a tie).
  WorstLight worst_weighted, worst_hw_error;
};
// Sorted by (scene, view, algorithm, texels), configurations of one such tuple in the order
// they first appear in runs.csv. InputError when scene, view, algorithm, texels or status is
// missing.
std::vector<RunAggregate> aggregate_runs(const CsvTable& runs);

// The configuration keys with more than one value among the aggregates, in runs.csv's order.
std::vector<std::string> varied_config_keys(const std::vector<RunAggregate>& aggregates);
// Per configuration key, its most common value over runs.csv's ok rows (the first to appear on a
// tie): the configuration the plots hold a key at while they show another one, or all others.
std::map<std::string, std::string> most_common_config(const CsvTable& runs);

// The sweep's summary, one line per configuration: lights and failures; mean, p95 and max over
// the lights of the weighted and raw mismatch and of hw_error_fraction (when runs.csv has it),
// in percent, and of the frame's max m_d; the worst light by weighted mismatch and by
// hw_error_fraction (index, gamma, azimuth); atlas and DRAM megabytes (means). Only the varied
// configuration keys get columns; the notes name the constant ones. `logpsm sweep` prints it
// (text_table), `logpsm report` shows it.
Table light_distribution_table(const std::vector<RunAggregate>& aggregates);

struct PlotFile {
  std::string file;  // the SVG's name inside the plots folder
  std::string png;   // the PNG's name, next to it
  std::string title, caption;
};

// Writes every plot that the folder's CSVs support into `plots_dir`, each as NAME.svg and
// NAME.png (plot::write_plot), and returns them in the
// order a report shows them: per scene and view the Pareto plots (mismatch % and max m_d
// against raster+lookup seconds; mismatch % against the timing model's hardware cycles when
// runs.csv has them), error against storage and against DRAM bytes (these four at
// the most common configuration when configuration keys vary), then per varied configuration
// key the weighted mismatch and the hw_error_fraction against the key's values (mean over the
// lights as the line, a band from p95 to max; docs/reports.md); the error CDFs; then S against
// gamma.
std::vector<PlotFile> write_sweep_plots(const std::filesystem::path& sweep_dir,
                                        const std::filesystem::path& plots_dir);

}  // namespace logpsm::sweep
