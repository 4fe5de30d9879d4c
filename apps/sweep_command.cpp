#include "sweep_command.h"

#include "logpsm/sweep/request.h"

#include "cli_common.h"
#include "input_check.h"
#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/html_report.h"
#include "logpsm/sweep/plots.h"
#include "memory_limit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <unistd.h>

namespace logpsm::app {

namespace fs = std::filesystem;

namespace {

std::string clock_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = long(std::lround(s));
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

// A one-line bar redrawn in place; only on a terminal, so logs and pipes get no control codes.
void draw_progress(const sweep::SweepProgress& p) {
  constexpr int kWidth = 30;
  const double f = p.total ? double(p.done) / double(p.total) : 1.0;
  const int filled = int(f * kWidth);
  const double eta = p.done ? p.elapsed_s / double(p.done) * double(p.total - p.done) : NAN;
  std::printf("\r[%s%s] %zu/%zu runs (%zu already done)  elapsed %s  ETA %s ",
              std::string(size_t(filled), '#').c_str(),
              std::string(size_t(kWidth - filled), '.').c_str(), p.done, p.total, p.skipped,
              clock_text(p.elapsed_s).c_str(), p.done ? clock_text(eta).c_str() : "--:--");
  std::fflush(stdout);
}

// The summary over the lights of every configuration (sweep::light_distribution_table).
void print_table(const fs::path& dir) {
  const std::vector<sweep::RunAggregate> agg =
      sweep::aggregate_runs(sweep::read_csv(dir / "runs.csv"));
  std::fputs(sweep::text_table(sweep::light_distribution_table(agg)).c_str(), stdout);
}

}  // namespace

int run_sweep_command(const SweepOptions& o) {
  if (o.scenes.empty()) throw InputError("--scene names no scene");
  sweep::SweepConfig config = o.config;
  // Every setting, the view files and the output folder before a scene is loaded.
  sweep::validate_sweep_settings(config);
  check_shadow_settings(config.settings);
  for (const std::string& view : o.views) parse_view_light_json(view);
  check_output_folder(config.out, "--out");
  sweep::SweepRequest request;
  request.config = o.configuration;
  request.scenes = o.scenes;
  request.views = o.views;
  request.texels = config.texels;
  request.vary = config.vary;
  request.jobs = config.jobs;
  request.dram = config.dram;
  request.images = config.images;
  request.hw_error = config.hw_error;
  request.shard = config.shard;
  request.out = config.out;
  sweep::PreparedSweep prepared =
      sweep::prepare_sweep(request, [](double bytes, const std::string& what) {
        require_memory(bytes, what, "use a smaller scene, or raise the limit");
      });
  if (!o.quiet)
    for (size_t k = 0; k < prepared.scenes.size(); ++k)
      for (const std::string& w : prepared.scene_warnings[k])
        std::fprintf(stderr, "logpsm: warning: scene %s: %s\n", prepared.scene_labels[k].c_str(),
                     w.c_str());
  config = std::move(prepared.config);
  const std::vector<std::unique_ptr<Scene>>& scenes = prepared.scenes;
  // Each scene passed resolve_scene's check alone; together they stay in memory with their
  // BVHs, and --jobs lights (at most all of them) are rendered at once, each keeping the frames
  // of light 0's images.
  {
    double bytes = 0, pixels = 0;
    for (const auto& s : scenes)
      bytes += scene_bytes(double(s->triangle_count()), double(s->positions.size()));
    for (const sweep::SweepCase& c : config.cases)
      pixels = std::max(pixels, double(c.view.width) * double(c.view.height));
    double texels = 0;
    for (uint64_t t : config.texels) texels = std::max(texels, double(t));
    const size_t lights = config.lights > 0 ? size_t(config.lights) : config.gammas_deg.size();
    const size_t parallel = std::max<size_t>(
        1, std::min(size_t(std::max(config.jobs, 1)), lights * config.cases.size()));
    bytes += double(parallel) * frame_bytes(pixels, config.algorithms.size(), texels);
    require_memory(bytes, "this sweep",
                   "lower --image, --texels, --jobs or the number of algorithms or scenes, or "
                   "raise the limit");
  }
  const bool tty = !o.quiet && isatty(STDOUT_FILENO);
  const sweep::SweepSummary s =
      sweep::run_sweep(config, tty ? std::function<void(const sweep::SweepProgress&)>(draw_progress)
                                   : std::function<void(const sweep::SweepProgress&)>());
  if (tty) std::printf("\n");
  // The sweep finished: what killed runs left in its folder can go (the folder is the sweep's).
  remove_stale_temporaries_under(config.out);
  if (!o.quiet) {
    std::printf(
        "sweep: %zu runs in all, %zu of them failed; %zu run now (%zu failed), %zu already in "
        "runs.csv; %.1f s\n",
        s.rows, s.failed_in_all, s.run, s.failed, s.skipped, s.seconds);
    for (const std::string& n : s.notes) std::printf("note: %s\n", n.c_str());
    const sweep::StageSeconds& t = s.stages;
    std::printf(
        "time per stage (s, summed over runs; eye and truth once per light): eye %.2f, truth "
        "%.2f, plan %.2f, transform %.2f, raster %.2f, lookup %.2f, truth comparison %.2f, "
        "hw error %.2f, memory model %.2f, outputs %.2f; wall %.2f\n",
        t.eye, t.truth, t.plan, t.transform, t.raster, t.lookup, t.compare, t.hw_error, t.memory,
        t.output, t.total);
    print_table(config.out);
    std::printf(
        "wrote runs.csv, histograms.csv, cdf.csv, curve.csv, plots/*.svg and *.png in the --out "
        "folder; `logpsm report --from DIR --out DIR/report` makes the HTML page\n");
  }
  return 0;
}

int run_sweep_merge_command(const MergeOptions& o) {
  check_output_folder(o.out, "--out");
  const sweep::MergeSummary s = sweep::merge_shards(o.shards, o.out);
  remove_stale_temporaries_under(o.out);
  if (!o.quiet) {
    std::printf("sweep merge: %zu shards, %zu runs (%zu failed)\n", s.shards, s.rows, s.failed);
    print_table(o.out);
    std::printf(
        "wrote sweep.json, runs.csv, histograms.csv, cdf.csv, curve.csv, plots/*.svg and *.png "
        "and the images of light 0 in the --out folder\n");
  }
  return 0;
}

int run_report_command(const ReportOptions& o) {
  if (o.from.empty()) throw InputError("report: --from DIR is required");
  if (o.out.empty()) throw InputError("report: --out DIR is required");
  if (!fs::is_directory(o.from))
    throw InputError("--from " + o.from.string() + ": not a folder (a sweep's or render's --out)");
  check_output_folder(o.out, "--out");
  const sweep::ReportSummary s = sweep::write_html_report(o.from, o.out);
  std::printf("report: %zu sweep runs, %zu plots, %zu render outputs -> %s\n", s.sweep_rows,
              s.plots, s.render_outputs, (o.out.filename().string() + "/index.html").c_str());
  return 0;
}

}  // namespace logpsm::app
