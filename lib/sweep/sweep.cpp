#include "sweep/sweep.h"

#include "analysis/report.h"
#include "analysis/storage.h"
#include "core/error.h"
// The memory model's headers may carry 128-bit integers (a GCC extension) from the rasterizer's
// setup; they are not ISO C++, so -Wpedantic is silenced for these includes only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "hwmodel/depth_compression.h"
#include "hwmodel/hw_config.h"
#include "hwmodel/memory_model.h"
#pragma GCC diagnostic pop
#include "io/atomic_file.h"
#include "render/report.h"
#include "sweep/csv.h"
#include "sweep/plots.h"
#include "sweep/sampling.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace logpsm::sweep {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string num(uint64_t v) {
  return std::to_string(v);
}

std::string row_key(const std::string& scene, const std::string& view, const std::string& light,
                    const std::string& algo, const std::string& texels) {
  return scene + '|' + view + '|' + light + '|' + algo + '|' + texels;
}

uint64_t counter(const hw::CounterGroup& g, const char* path) {
  const hw::Counter* c = g.find(path);
  return c ? c->value : 0;
}

struct DramBytes {
  uint64_t depth = 0, lookup = 0;
};

// The hardware model's memory traffic for a frame (docs/hardware-model.md, "Memory"): each
// partition's map rasterized again with tracing for the tile cache and the default depth
// compressor, and the lookup's nearest-texel fetches in pixel order through the texture cache.
// Kept out of the timed stages: the traced pass is the model's bookkeeping, not the raster cost.
DramBytes dram_bytes(const Scene& scene, const EyeFrame& eye, const AlgorithmFrame& frame,
                     const ShadowSettings& settings) {
  hw::HwConfig config;
  config.raster = settings.raster;
  DramBytes out;
  std::vector<int> widths;
  for (const Partition& part : frame.plan.partitions) {
    widths.push_back(part.res_s);
    const std::vector<hw::ClipTriangle> tris = transform_to_light(scene, part);
    hw::ShadowMapRasterizer raster(config.raster, map_target(part));
    raster.set_tracing(true, config.compression.tile_size);
    raster.clear();
    raster.draw(tris);
    std::vector<uint32_t> tile_bytes;
    hw::compress_depth_map(raster, config.compression.tile_size, config.compression.compressor,
                           config.memory.burst_bytes, &tile_bytes);
    out.depth +=
        hw::simulate_depth_traffic(*raster.trace(), tile_bytes, config.memory).total_bytes();
  }
  hw::TextureCacheModel cache(config.memory, widths);
  const EyeHits& hits = eye.hits;
  for (size_t i = 0; i < hits.pixel_count(); ++i) {
    if (!hits.hit[i] || frame.partition[i] < 0) continue;
    const size_t pi = size_t(frame.partition[i]);
    const Partition& part = frame.plan.partitions[pi];
    const MapPoint m = part.map(hits.position[i]);
    if (!m.in_front) continue;
    const auto texel = [](double u, int n) {
      return int32_t(std::clamp(std::floor(u * double(n)), 0.0, double(n - 1)));
    };
    cache.fetch(
        {uint32_t(pi), texel(m.s, part.res_s), texel(part.logarithmic() ? m.t : m.p, part.res_t)});
  }
  out.lookup = cache.report().dram_bytes;
  return out;
}

// Held while a sweep writes its folder. Two sweeps into one folder would each run the keys
// neither has finished yet and append them twice. flock is released by the kernel however the
// process ends (a kill included), so it never needs cleaning up; the file itself stays.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const fs::path file = dir / ".sweep.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError("--out: cannot create " + file.filename().string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError("another logpsm sweep is writing to " + dir.string() +
                       ": wait for it to finish, or use another --out");
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

struct LightRun {
  size_t algorithm = 0, texels = 0;  // indices into the config's lists
  // false: the row is already in runs.csv and the run is rendered again only for the images.
  bool write_row = true;
};

struct LightJob {
  size_t case_index = 0;
  int light = 0;
  Vec3 to_light{0, 1, 0};
  std::vector<LightRun> runs;
};

// The folder of a case's images (light 0 at the largest budget).
fs::path images_dir(const SweepConfig& c, const SweepCase& sc) {
  return c.out / "images" / (sc.scene_label + "-" + sc.view_label);
}

// Algorithms a case's images/report.json holds at `texels` (empty when it is missing, does not
// parse, or is for another budget). It is written after every algorithm's images, so an
// algorithm listed there has all its image files.
std::set<std::string> algorithms_with_images(const fs::path& dir, uint64_t texels) {
  std::set<std::string> names;
  std::ifstream f(dir / "report.json");
  if (!f) return names;
  try {
    const Json j = Json::parse(f);
    // "texel_budget"; written as "texels_total" by earlier versions.
    const Json& in = j.at("inputs");
    const Json& budget =
        in.contains("texel_budget") ? in.at("texel_budget") : in.at("texels_total");
    if (budget.get<uint64_t>() != texels) return names;
    for (const Json& a : j.at("algorithms")) names.insert(a.at("algorithm").get<std::string>());
  } catch (const std::exception&) {
    names.clear();  // a foreign or damaged file: the images are made again
  }
  return names;
}

Json light_definition(const SweepConfig& c) {
  Json j;
  j["lights"] = c.lights;
  j["seed"] = c.seed;
  j["gammas_deg"] = c.gammas_deg;
  j["azimuth_deg"] = c.azimuth_deg;
  j["alpha"] = c.settings.alpha;
  j["bias_constant"] = c.settings.bias_constant;
  j["bias_slope"] = c.settings.bias_slope;
  j["pseudo_near"] = c.settings.pseudo_near;
  j["clip_to_scene"] = c.settings.clip_to_scene;
  j["depth_bits"] = c.settings.raster.depth_bits;
  j["tile_size"] = c.settings.raster.tile_size;
  j["exp_entries"] = c.settings.raster.exp.entries;
  j["exp_mode"] = hw::to_string(c.settings.raster.exp.mode);
  Json views = Json::object();
  for (const SweepCase& sc : c.cases)
    views[sc.scene_label + "|" + sc.view_label] = {sc.view.width, sc.view.height, sc.view.near,
                                                   sc.view.far};
  j["views"] = views;
  return j;
}

// A rerun must describe the same lights and settings, or its rows would be mixed with rows of a
// different experiment under the same keys. New scenes, views, algorithms and budgets may be
// added (their views are merged in).
void check_manifest(const SweepConfig& c) {
  const fs::path file = c.out / "sweep.json";
  Json now = light_definition(c);
  if (fs::exists(file)) {
    std::ifstream f(file);
    Json old;
    try {
      old = Json::parse(f);
    } catch (const std::exception& e) {
      throw InputError("sweep.json in --out: not valid JSON (" + std::string(e.what()) + ")");
    }
    for (auto it = now.begin(); it != now.end(); ++it) {
      if (it.key() == "views") continue;
      if (!old.contains(it.key()) || old[it.key()] != it.value())
        throw InputError("--out holds a sweep with " + it.key() + " = " +
                         (old.contains(it.key()) ? old[it.key()].dump() : "(none)") +
                         ", this run has " + it.value().dump() +
                         ": resume with the same light settings or use a new --out");
    }
    for (auto it = now["views"].begin(); it != now["views"].end(); ++it) {
      if (old["views"].contains(it.key()) && old["views"][it.key()] != it.value())
        throw InputError("--out holds " + it.key() + " with image/near/far " +
                         old["views"][it.key()].dump() + ", this run has " + it.value().dump() +
                         ": use a new --out");
      old["views"][it.key()] = it.value();
    }
    now["views"] = old["views"];
  }
  write_text_atomically(file, now.dump(2) + "\n");
}

}  // namespace

void validate_sweep_settings(const SweepConfig& c) {
  if (c.out.empty()) throw InputError("sweep: --out DIR is required");
  if (c.algorithms.empty()) throw InputError("sweep: --algo names no algorithm");
  for (const std::string& a : c.algorithms)
    if (!is_algorithm_name(a)) {
      std::string names;
      for (const auto& k : implemented_algorithms()) names += (names.empty() ? "" : ", ") + k;
      throw InputError("--algo: unknown algorithm '" + a + "' (implemented: " + names + ")");
    }
  if (c.texels.empty()) throw InputError("sweep: --texels names no budget");
  for (uint64_t t : c.texels)
    if (t < 64 || t > (uint64_t{1} << 28))
      throw InputError("--texels: a budget of " + std::to_string(t) +
                       " texels is outside 64..2^28 texels");
  const bool random = c.lights > 0, gammas = !c.gammas_deg.empty();
  if (c.lights < 0 || c.lights > 100000)
    throw InputError("--lights = " + std::to_string(c.lights) +
                     ": must be in [1, 100000] light directions");
  if (random == gammas)
    throw InputError(
        "sweep: give exactly one of --lights K (K in 1..100000 random directions) and --gamma "
        "list (degrees in [0, 180])");
  for (double g : c.gammas_deg)
    if (!(g >= 0 && g <= 180)) {
      char text[32];
      std::snprintf(text, sizeof text, "%.9g", g);
      throw InputError(std::string("--gamma = ") + text + ": must be in [0, 180] degrees");
    }
  if (!std::isfinite(c.azimuth_deg))
    throw InputError("--azimuth: must be a finite angle in degrees");
  if (c.jobs < 1 || c.jobs > 256)
    throw InputError("--jobs = " + std::to_string(c.jobs) + ": must be in [1, 256] lights at once");
  if (!(c.settings.alpha > 0 && c.settings.alpha < 1))
    throw InputError("--alpha: must be in (0, 1) (Eq. 81 resolution bias)");
  // A name or budget given twice would make two rows with the same key.
  for (size_t i = 0; i < c.algorithms.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.algorithms[i] == c.algorithms[j])
        throw InputError("--algo names " + c.algorithms[i] + " twice");
  for (size_t i = 0; i < c.texels.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.texels[i] == c.texels[j])
        throw InputError("--texels: the budget " + std::to_string(c.texels[i]) + " is given twice");
}

namespace {

void validate_config(const SweepConfig& c) {
  validate_sweep_settings(c);
  if (c.cases.empty()) throw InputError("sweep: --scene names no scene");
  std::set<std::string> names;
  for (const SweepCase& sc : c.cases) {
    if (!names.insert(sc.scene_label + "|" + sc.view_label).second)
      throw InputError("sweep: scene " + sc.scene_label + " with view " + sc.view_label +
                       " is given twice");
    if (sc.scene == nullptr) throw std::logic_error("SweepCase without a scene");
  }
}

// Over the pixels whose metrics are defined (PixelClass): no sentinel enters a histogram.
std::vector<std::string> histogram_line(const std::vector<std::string>& key, const char* metric,
                                        const std::vector<float>& values,
                                        const std::vector<PixelClass>& classes) {
  std::vector<uint64_t> counts(kHistogramBins, 0);
  for (size_t i = 0; i < values.size(); ++i)
    if (classes[i] == PixelClass::defined) ++counts[size_t(histogram_bin(values[i]))];
  std::string text;
  for (size_t b = 0; b < counts.size(); ++b) {
    if (b) text += ' ';
    text += std::to_string(counts[b]);
  }
  std::vector<std::string> row = key;
  row.push_back(metric);
  row.push_back(text);
  return row;
}

}  // namespace

std::vector<std::string> run_columns() {
  return {"scene",
          "view",
          "light",
          "algorithm",
          "texels",
          "status",
          "light_x",
          "light_y",
          "light_z",
          "gamma_deg",
          "elevation_deg",
          "image_w",
          "image_h",
          "visible_pixels",
          "partitions",
          "texels_allocated",
          "atlas_w",
          "atlas_h",
          "atlas_bytes",
          "storage_factor",
          "eye_s",
          "truth_s",
          "plan_s",
          "transform_s",
          "raster_s",
          "lookup_s",
          "metrics_s",
          "raster_lookup_s",
          "triangles_sent",
          "triangles_culled",
          "triangles_set_up",
          "tile_entries",
          "texels_tested",
          "texels_covered",
          "depth_dram_bytes",
          "lookup_dram_bytes",
          "dram_bytes",
          "mismatch_fraction",
          "mismatch_pixels",
          "false_lit",
          "false_shadow",
          "near_edge",
          "away_from_edge",
          "beyond_one_texel",
          "weighted_mismatch",
          "terminator_pixels",
          "terminator_mismatches",
          "m_a_max",
          "m_a_mean",
          "m_a_p95",
          "m_d_max",
          "m_d_mean",
          "m_d_p95",
          "m_d_persp_max",
          "m_d_persp_mean",
          "m_d_persp_p95",
          "projection_max",
          "projection_mean",
          "projection_p95",
          "degenerate_pixels",
          "outside_map_pixels",
          "excluded_edge_on",
          "excluded_facing_away",
          "excluded_undefined",
          "message"};
}

std::vector<std::string> histogram_columns() {
  return {"scene", "view", "light", "algorithm", "texels", "metric", "counts"};
}

double histogram_bin_upper(int bin) {
  if (bin >= kHistogramBins - 1) return INFINITY;
  return std::pow(10.0, -3.0 + 0.05 * double(bin));
}

int histogram_bin(double v) {
  if (!(v >= 1e-3)) return 0;  // also NaN
  const int b = 1 + int(std::floor((std::log10(v) + 3.0) / 0.05));
  return std::clamp(b, 1, kHistogramBins - 1);
}

SweepSummary run_sweep(const SweepConfig& c,
                       const std::function<void(const SweepProgress&)>& progress) {
  validate_config(c);
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(c.out);
  const FolderLock folder_lock(c.out);
  check_manifest(c);

  CsvAppender runs, hists;
  const CsvTable done_rows = runs.open(c.out / "runs.csv", run_columns());
  hists.open(c.out / "histograms.csv", histogram_columns());
  std::map<std::string, std::string> finished;  // key -> status
  for (const auto& r : done_rows.rows) finished[row_key(r[0], r[1], r[2], r[3], r[4])] = r[5];
  const uint64_t max_texels = *std::max_element(c.texels.begin(), c.texels.end());
  const size_t max_texels_index = size_t(
      std::distance(c.texels.begin(), std::find(c.texels.begin(), c.texels.end(), max_texels)));

  const std::vector<Vec3> random_lights = hemisphere_lights(c.seed, c.lights);
  std::vector<LightJob> jobs;
  SweepSummary summary;
  for (size_t ci = 0; ci < c.cases.size(); ++ci) {
    const SweepCase& sc = c.cases[ci];
    const int count = c.lights > 0 ? c.lights : int(c.gammas_deg.size());
    const auto key = [&](int l, size_t a, size_t t) {
      return row_key(sc.scene_label, sc.view_label, std::to_string(l), c.algorithms[a],
                     std::to_string(c.texels[t]));
    };
    // The images of light 0 hold every algorithm at the largest budget in one report.json. A
    // sweep killed during light 0 has some of those rows but not their images, and one that
    // adds algorithms lacks theirs: then light 0's largest-budget runs are all rendered again
    // (the finished ones only for the images), or report.json would miss algorithms.
    bool redo_images = false;
    if (c.images && count > 0) {
      const std::set<std::string> have = algorithms_with_images(images_dir(c, sc), max_texels);
      for (size_t a = 0; a < c.algorithms.size(); ++a) {
        const auto it = finished.find(key(0, a, max_texels_index));
        // A failed run has no images; an unfinished one is rendered anyway.
        if (it == finished.end() || (it->second == "ok" && !have.count(c.algorithms[a])))
          redo_images = true;
      }
    }
    for (int l = 0; l < count; ++l) {
      LightJob job;
      job.case_index = ci;
      job.light = l;
      job.to_light = c.lights > 0
                         ? random_lights[size_t(l)]
                         : light_from_gamma(sc.view, c.gammas_deg[size_t(l)], c.azimuth_deg);
      for (size_t a = 0; a < c.algorithms.size(); ++a)
        for (size_t t = 0; t < c.texels.size(); ++t) {
          ++summary.rows;
          const auto it = finished.find(key(l, a, t));
          if (it == finished.end()) {
            job.runs.push_back({a, t, true});
            continue;
          }
          ++summary.skipped;
          if (it->second != "ok") ++summary.failed_in_all;
          if (l == 0 && redo_images && t == max_texels_index && it->second == "ok")
            job.runs.push_back({a, t, false});
        }
      if (!job.runs.empty()) jobs.push_back(std::move(job));
    }
  }

  // One ray caster per distinct scene: its BVH is the expensive part, and it is thread-safe.
  std::map<const Scene*, std::unique_ptr<RayCaster>> casters;
  for (const LightJob& job : jobs) {
    const Scene* s = c.cases[job.case_index].scene;
    if (!casters.count(s)) casters[s] = std::make_unique<RayCaster>(*s, c.settings.raster.threads);
  }

  std::mutex progress_mutex;
  SweepProgress prog;
  prog.skipped = summary.skipped;
  prog.total = summary.rows - summary.skipped;
  size_t failed = 0;
  const auto report_done = [&](bool ok) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++prog.done;
    if (!ok) ++failed;
    prog.elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress(prog);
  };
  if (progress) progress(prog);

  const auto run_job = [&](const LightJob& job) {
    const SweepCase& sc = c.cases[job.case_index];
    Light light;
    light.kind = LightKind::directional;
    light.direction = -glm::normalize(job.to_light);
    const EyeFrame eye = trace_eye_frame(*casters.at(sc.scene), sc.view, light);
    std::vector<std::string> algos_for_images;
    std::vector<AlgorithmFrame> frames_for_images;
    for (const LightRun& lr : job.runs) {
      const std::string& algo = c.algorithms[lr.algorithm];
      ShadowSettings settings = c.settings;
      settings.texels = c.texels[lr.texels];
      const std::vector<std::string> key = {sc.scene_label, sc.view_label,
                                            std::to_string(job.light), algo,
                                            std::to_string(settings.texels)};
      std::vector<std::string> row = key;
      const auto add = [&row](std::string s) { row.push_back(std::move(s)); };
      const Vec3 d = light.direction;
      const auto light_fields = [&] {
        add("ok");
        add(num(d.x));
        add(num(d.y));
        add(num(d.z));
        add(num(gamma_deg_of(sc.view, job.to_light)));
        add(num(std::asin(std::clamp(job.to_light.y, -1.0, 1.0)) * 180 / std::numbers::pi));
        add(num(uint64_t(sc.view.width)));
        add(num(uint64_t(sc.view.height)));
        add(num(eye.visible_pixels));
      };
      std::string message;
      std::optional<AlgorithmFrame> frame;
      if (eye.visible_pixels == 0) {
        message = "the view sees no geometry";
      } else {
        try {
          frame = render_algorithm(algo, *sc.scene, eye, settings);
          // Only the lookup inside render_algorithm reads the depth maps (dram_bytes draws its
          // own): the images frames would otherwise keep 4 bytes per texel per algorithm.
          frame->maps = {};
        } catch (const InputError& e) {
          message = e.what();
        }
      }
      light_fields();
      const bool images = c.images && job.light == 0 && settings.texels == max_texels;
      if (!lr.write_row) {
        // Rendered again for the images only; its row and histograms are in the folder.
        if (frame) {
          algos_for_images.push_back(algo);
          frames_for_images.push_back(std::move(*frame));
        }
        continue;
      }
      if (!frame) {
        row[5] = "failed";
        while (row.size() + 1 < run_columns().size()) add("");
        add(csv_field(message));
        runs.append(row);
        report_done(false);
        continue;
      }
      const AlgorithmFrame& f = *frame;
      uint64_t allocated = 0, sent = 0, culled = 0;
      for (const Partition& p : f.plan.partitions)
        allocated += uint64_t(p.res_s) * uint64_t(p.res_t);
      for (uint64_t v : f.triangles_sent) sent += v;
      for (uint64_t v : f.triangles_culled) culled += v;
      add(num(uint64_t(f.plan.partitions.size())));
      add(num(allocated));
      add(num(uint64_t(f.plan.atlas_width)));
      add(num(uint64_t(f.plan.atlas_height)));
      add(num(f.plan.atlas_texels() * 4));  // 32-bit depth per texel
      add(num(f.plan.storage_factor));
      const Timings& t = f.seconds;
      for (double v : {eye.seconds.eye, eye.seconds.truth, t.plan, t.transform, t.raster, t.lookup,
                       t.metrics, t.transform + t.raster + t.lookup})
        add(num(v));
      add(num(sent));
      add(num(culled));
      add(num(counter(f.counters, "setup.triangles_set_up")));
      add(num(counter(f.counters, "binner.tile_entries")));
      add(num(counter(f.counters, "traversal.texels_tested")));
      add(num(counter(f.counters, "traversal.texels_covered")));
      if (c.dram) {
        const DramBytes b = dram_bytes(*sc.scene, eye, f, settings);
        add(num(b.depth));
        add(num(b.lookup));
        add(num(b.depth + b.lookup));
      } else {
        add("");
        add("");
        add("");
      }
      const MismatchStats& m = f.mismatch;
      add(num(m.fraction()));
      add(num(m.false_lit + m.false_shadow));
      add(num(m.false_lit));
      add(num(m.false_shadow));
      add(num(m.near_edge));
      add(num(m.away_from_edge));
      add(num(m.beyond_one_texel));
      add(num(f.weighted.fraction));
      add(num(f.weighted.terminator_pixels));
      add(num(f.weighted.terminator_mismatches));
      for (const ErrorStats* s :
           {&f.m_a_stats, &f.m_d_stats, &f.persp_d_stats, &f.projection_stats}) {
        add(num(s->max));
        add(num(s->mean));
        add(num(s->p95));
      }
      add(num(f.degenerate_pixels));
      add(num(f.outside_map_pixels));
      add(num(f.excluded.edge_on));
      add(num(f.excluded.facing_away));
      add(num(f.excluded.undefined));
      add(f.refinement_complete ? "" : "edge refinement incomplete (ray budget)");
      // Histograms first: a row in runs.csv is what marks the run finished, so a histogram
      // without its row (a kill in between) is simply written again on resume.
      hists.append(histogram_line(key, "m_a", f.m_a, f.pixel_class));
      hists.append(histogram_line(key, "m_d", f.m_d, f.pixel_class));
      runs.append(row);
      if (images) {
        algos_for_images.push_back(algo);
        frames_for_images.push_back(std::move(*frame));
      }
      report_done(true);
    }
    if (!frames_for_images.empty()) {
      const fs::path dir = images_dir(c, sc);
      for (size_t i = 0; i < frames_for_images.size(); ++i)
        write_algorithm_images(dir / algos_for_images[i], eye, frames_for_images[i],
                               c.settings.edge_radius);
      RunDescription run;
      run.scene = sc.scene_label;
      run.triangles = sc.scene->triangle_count();
      run.settings = c.settings;
      run.settings.texels = max_texels;
      for (const std::string& w : summarize_warnings(sc.scene->warnings))
        run.warnings.push_back("scene " + sc.scene_label + ": " + w);
      for (size_t i = 0; i < frames_for_images.size(); ++i)
        for (std::string& w : plan_warnings(algos_for_images[i], frames_for_images[i].plan))
          run.warnings.push_back(std::move(w));
      fs::create_directories(dir);
      write_text_atomically(dir / "report.json",
                            report_json(run, eye, algos_for_images, frames_for_images));
    }
  };

  if (c.jobs == 1) {
    for (const LightJob& job : jobs) run_job(job);
  } else {
    tbb::task_arena arena(c.jobs);
    arena.execute(
        [&] { tbb::parallel_for(size_t(0), jobs.size(), [&](size_t i) { run_job(jobs[i]); }); });
  }
  summary.run = prog.done;
  summary.failed = failed;
  summary.failed_in_all += failed;

  // S against gamma for these algorithms and the first view's frustum (analysis, no scene).
  {
    const View& v = c.cases.front().view;
    std::vector<std::string> names = c.algorithms;
    names.insert(names.begin(), analysis::kBoundName);
    try {
      const auto points = analysis::compute_curve(names, v.far / v.near,
                                                  v.fov_y * 180 / std::numbers::pi, 90, 0, false);
      write_text_atomically(c.out / "curve.csv", analysis::curve_csv(points));
    } catch (const InputError& e) {
      std::fprintf(stderr, "logpsm sweep: curve.csv not written: %s\n", e.what());
    }
  }
  write_cdf_csv(c.out);
  write_sweep_plots(c.out, c.out / "plots");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

void write_cdf_csv(const fs::path& dir) {
  const CsvTable runs = read_csv(dir / "runs.csv");
  const CsvTable hists = read_csv(dir / "histograms.csv");
  const std::string origin = "runs.csv";
  const size_t c_status = runs.require("status", origin);
  // The distribution over lights of the headline error (docs/outputs.md).
  const size_t c_mis = runs.require("weighted_mismatch", origin);
  using Group =
      std::tuple<std::string, std::string, std::string, uint64_t>;  // scene view algo texels
  std::set<std::string> ok_keys;
  std::map<Group, std::vector<double>> mismatch;
  for (const auto& r : runs.rows) {
    if (r[c_status] != "ok") continue;
    ok_keys.insert(row_key(r[0], r[1], r[2], r[3], r[4]));
    mismatch[{r[0], r[1], r[3], csv_u64(r[4], origin)}].push_back(100.0 *
                                                                  csv_double(r[c_mis], origin));
  }
  // The last histogram line of a finished run wins (a rerun after a kill may repeat one).
  std::map<std::pair<std::string, std::string>, const std::vector<std::string>*> last;
  for (const auto& h : hists.rows) {
    const std::string key = row_key(h[0], h[1], h[2], h[3], h[4]);
    if (ok_keys.count(key)) last[{key, h[5]}] = &h;
  }
  std::map<std::pair<Group, std::string>, std::vector<uint64_t>> pooled;
  for (const auto& [k, h] : last) {
    std::vector<uint64_t>& acc =
        pooled[{Group{(*h)[0], (*h)[1], (*h)[3], csv_u64((*h)[4], "histograms.csv")}, (*h)[5]}];
    acc.resize(kHistogramBins, 0);
    std::istringstream ss((*h)[6]);
    for (int b = 0; b < kHistogramBins; ++b) {
      uint64_t v = 0;
      if (!(ss >> v))
        throw InputError("histograms.csv: a counts field has fewer than " +
                         std::to_string(kHistogramBins) + " bins");
      acc[size_t(b)] += v;
    }
  }
  std::string out = "scene,view,algorithm,texels,metric,x,cdf\n";
  const auto prefix = [](const Group& g) {
    return std::get<0>(g) + "," + std::get<1>(g) + "," + std::get<2>(g) + "," +
           std::to_string(std::get<3>(g)) + ",";
  };
  for (const auto& [gm, counts] : pooled) {
    uint64_t total = 0;
    for (uint64_t v : counts) total += v;
    if (total == 0) continue;
    uint64_t acc = 0;
    for (int b = 0; b < kHistogramBins; ++b) {
      acc += counts[size_t(b)];
      const double x = b == kHistogramBins - 1 ? 1e9 : histogram_bin_upper(b);
      out += prefix(gm.first) + gm.second + "," + num(x) + "," + num(double(acc) / double(total)) +
             "\n";
    }
  }
  for (auto& [g, values] : mismatch) {
    std::sort(values.begin(), values.end());
    for (size_t i = 0; i < values.size(); ++i)
      out += prefix(g) + "weighted_mismatch_percent," + num(values[i]) + "," +
             num(double(i + 1) / double(values.size())) + "\n";
  }
  write_text_atomically(dir / "cdf.csv", out);
}

}  // namespace logpsm::sweep
