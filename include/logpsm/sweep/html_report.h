#pragma once
// `logpsm report`: one self-contained HTML page (docs/reports.md) from a folder of sweep and
// render outputs: inline CSS, inline SVG plots, PNG error images embedded as data URIs, and
// links only to files written next to it (the SVG plots, for download).
#include <filesystem>
#include <string>
#include <vector>

namespace logpsm::sweep {

struct ReportSummary {
  std::filesystem::path html;
  size_t render_outputs = 0;  // folders with report.json and per-algorithm images
  size_t plots = 0;
  size_t sweep_rows = 0;
};

// Reads `from`: runs.csv/cdf.csv/curve.csv of a sweep (if present) and every render output
// folder (report.json plus <algorithm>/*.png) found under it up to three levels deep. Writes
// out/index.html and out/plots/*.svg. InputError when `from` does not exist or holds nothing
// a report can show.
ReportSummary write_html_report(const std::filesystem::path& from,
                                const std::filesystem::path& out);

}  // namespace logpsm::sweep
