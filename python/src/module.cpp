// The `logpsm._logpsm` extension module (nanobind): the library's calls with Python types at
// the boundary. The pure-Python package (python/logpsm/__init__.py) builds the public API on
// these; docs/python.md describes it. Per-pixel channels, depth maps and scene arrays are NumPy
// views of the C++ buffers (no copy), kept alive by the object that owns them.
#include "logpsm/logpsm.h"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace logpsm::python {

namespace {

using Json = nlohmann::json;

// A loaded scene with the view and light it resolved to.
struct PyScene {
  ResolvedScene resolved;
};

// One algorithm's frame of a render, with the image size its channels have.
struct PyFrame {
  std::string algorithm;
  AlgorithmFrame frame;
  int width = 0, height = 0;
};

// A render against truth: the eye frame (truth), the frames, and report.json's text.
struct PyRender {
  EyeFrame eye;
  std::vector<std::shared_ptr<PyFrame>> frames;
  std::string report_json;
};

// A map from the hardware model and its report.
struct PyHwMap {
  hw::MapReport report;
  std::string report_json;
};

template <class T>
using Image = nb::ndarray<nb::numpy, const T, nb::ndim<2>>;

template <class T>
Image<T> image(const std::vector<T>& channel, int width, int height) {
  if (channel.size() != size_t(width) * size_t(height)) return Image<T>(nullptr, {0, 0});
  return Image<T>(channel.data(), {size_t(height), size_t(width)});
}

// An enum-valued channel as its underlying bytes (the values are documented in docs/python.md).
template <class E>
Image<uint8_t> byte_image(const std::vector<E>& channel, int width, int height) {
  static_assert(sizeof(E) == 1);
  if (channel.size() != size_t(width) * size_t(height)) return Image<uint8_t>(nullptr, {0, 0});
  return Image<uint8_t>(reinterpret_cast<const uint8_t*>(channel.data()),
                        {size_t(height), size_t(width)});
}

Json vec3(const Vec3& v) {
  return Json::array({v.x, v.y, v.z});
}

std::string view_json(const View& v) {
  return Json{{"eye", vec3(v.eye)}, {"forward", vec3(v.forward)},
              {"up", vec3(v.up)},   {"fov_y", v.fov_y},
              {"near", v.near},     {"far", v.far},
              {"width", v.width},   {"height", v.height}}
      .dump();
}

std::string light_json(const Light& l) {
  return Json{{"kind", l.kind == LightKind::directional ? "directional" : "point"},
              {"direction", vec3(l.direction)},
              {"position", vec3(l.position)}}
      .dump();
}

std::string plan_json(const ShadowPlan& plan) {
  Json parts = Json::array();
  for (const Partition& p : plan.partitions) {
    parts.push_back({{"label", p.label},
                     {"kind", to_string(p.kind)},
                     {"k", p.k},
                     {"eta", p.eta},
                     {"c0", p.warp.identity() ? 0.0 : p.warp.c0()},
                     {"c1", p.warp.c1()},
                     {"width", p.res_s},
                     {"height", p.res_t},
                     {"storage_factor", p.S},
                     {"eye_depth_near", p.eye_depth_near},
                     {"eye_depth_far", p.eye_depth_far}});
  }
  return Json{{"algorithm", plan.algorithm},
              {"partitions", parts},
              {"storage_factor", plan.storage_factor},
              {"texels_total", plan.texels_total},
              {"gamma", plan.gamma},
              {"fit", to_string(plan.fit)}}
      .dump();
}

// The configuration as `--config FILE` reads it: parsed, then validated as a whole.
config::ExperimentConfig parse_config(const std::string& config_json_text) {
  config::ExperimentConfig config = config::parse_config_json(config_json_text);
  config::validate_config(config);
  return config;
}

std::unique_ptr<PyScene> load_scene(const std::string& name, uint64_t seed,
                                    const std::optional<std::string>& view_file,
                                    std::optional<int> width, std::optional<int> height) {
  SceneOptions options;
  options.scene = name;
  options.seed = seed;
  if (view_file) options.view_file = *view_file;
  options.flags.origin = "logpsm.load_scene";
  options.flags.width = width;
  options.flags.height = height;
  auto scene = std::make_unique<PyScene>();
  nb::gil_scoped_release release;
  scene->resolved = resolve_scene(options);
  return scene;
}

std::unique_ptr<PyRender> render(const PyScene& scene, const std::string& config_json_text,
                                 bool memory_model) {
  const config::ExperimentConfig config = parse_config(config_json_text);
  auto out = std::make_unique<PyRender>();
  nb::gil_scoped_release release;
  const ResolvedScene& rs = scene.resolved;
  const RayCaster caster(rs.scene, config.shadow.raster.threads);
  out->eye = trace_eye_frame(caster, rs.view, rs.light);
  if (out->eye.visible_pixels == 0)
    throw InputError("the view sees no geometry of " + rs.label +
                     " (check the camera position and direction)");
  const MemoryModelConfig memory{config.compression, config.memory};
  std::vector<AlgorithmFrame> frames;
  for (const std::string& algorithm : config.algorithms) {
    frames.push_back(render_algorithm(algorithm, rs.scene, out->eye, config.shadow,
                                      memory_model ? &memory : nullptr));
    frames.back().maps = {};  // the lookup has read them; nothing after it does
  }
  out->eye.caster = nullptr;  // the BVH goes with this scope
  RunDescription run;
  run.scene = rs.label;
  run.seed = config.scene.seed;
  run.triangles = rs.scene.triangle_count();
  run.settings = config.shadow;
  for (const std::string& w : summarize_warnings(rs.scene.warnings))
    run.warnings.push_back("scene " + rs.label + ": " + w);
  for (size_t i = 0; i < frames.size(); ++i)
    for (std::string& w : plan_warnings(config.algorithms[i], frames[i].plan))
      run.warnings.push_back(std::move(w));
  run.configuration_json = config::config_json(config);
  run.timing = config.timing;
  out->report_json = report_json(run, out->eye, config.algorithms, frames);
  for (size_t i = 0; i < frames.size(); ++i) {
    auto f = std::make_shared<PyFrame>();
    f->algorithm = config.algorithms[i];
    f->frame = std::move(frames[i]);
    f->width = rs.view.width;
    f->height = rs.view.height;
    out->frames.push_back(std::move(f));
  }
  return out;
}

// The plans of `algorithms` for the scene's view and light: the eye pass (which fits plans to
// what the view sees), then plan_frame, without rasterizing.
std::vector<std::string> plans(const PyScene& scene, const std::string& config_json_text) {
  const config::ExperimentConfig config = parse_config(config_json_text);
  std::vector<std::string> out;
  nb::gil_scoped_release release;
  const ResolvedScene& rs = scene.resolved;
  const RayCaster caster(rs.scene, config.shadow.raster.threads);
  const EyeFrame eye = trace_eye_frame(caster, rs.view, rs.light);
  for (const std::string& algorithm : config.algorithms)
    out.push_back(plan_json(plan_frame(algorithm, rs.scene, eye, config.shadow)));
  return out;
}

using TriangleArray = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

std::vector<hw::ClipTriangle> clip_triangles(const TriangleArray& a) {
  // (N, 3, 4): (sh, ph, zh, w) per vertex; (N, 3, 3): (s, p, z) with w = 1.
  if (a.ndim() != 3 || a.shape(1) != 3 || (a.shape(2) != 3 && a.shape(2) != 4))
    throw InputError(
        "rasterize: triangles must be a float64 array of shape (N, 3, 4) "
        "(sh, ph, zh, w per vertex) or (N, 3, 3) (s, p, z)");
  const size_t n = a.shape(0), c = a.shape(2);
  const double* d = a.data();
  std::vector<hw::ClipTriangle> out(n);
  for (size_t t = 0; t < n; ++t)
    for (size_t v = 0; v < 3; ++v) {
      const double* x = d + (t * 3 + v) * c;
      out[t].v[v] = {x[0], x[1], x[2], c == 4 ? x[3] : 1.0};
    }
  return out;
}

using PageArray = nb::ndarray<const uint8_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

// A sparse map's page table from a (pages_y, pages_x) array of marks (nonzero = marked).
hw::PageTable page_table(int width, int height, int page_size,
                         const std::optional<PageArray>& marked) {
  hw::PageTable pages = hw::PageTable::for_map(width, height, page_size);
  if (!marked) {
    pages.mark_all();
    return pages;
  }
  if (marked->shape(0) != size_t(pages.pages_y) || marked->shape(1) != size_t(pages.pages_x))
    throw InputError("rasterize: pages must be a uint8 array of shape (" +
                     std::to_string(pages.pages_y) + ", " + std::to_string(pages.pages_x) +
                     "): the pages of this map");
  for (size_t k = 0; k < pages.marked.size(); ++k) pages.marked[k] = marked->data()[k] != 0;
  return pages;
}

std::unique_ptr<PyHwMap> rasterize(const TriangleArray& triangles, int width, int height,
                                   const std::string& warp, double warp_value,
                                   const std::string& config_json_text, bool memory_model,
                                   bool coverage_counts, int page_size,
                                   const std::optional<PageArray>& pages) {
  const config::ExperimentConfig config = parse_config(config_json_text);
  hw::MapTarget target;
  target.width = width;
  target.height = height;
  if (warp == "linear")
    target.warp = hw::Warp::linear();
  else if (warp == "k")
    target.warp = hw::Warp::from_k(warp_value);
  else if (warp == "c1")
    target.warp = hw::Warp::from_c1(warp_value);
  else
    throw InputError("rasterize: warp " + warp + " (linear, k or c1)");
  std::vector<hw::ClipTriangle> tris = clip_triangles(triangles);
  hw::MapReportOptions options;
  options.memory_model = memory_model;
  options.coverage_counts = coverage_counts;
  if (page_size > 0) options.pages = page_table(width, height, page_size, pages);
  auto out = std::make_unique<PyHwMap>();
  nb::gil_scoped_release release;
  out->report = hw::report_map(config.hw(), tris, target, options);
  out->report_json = hw::map_report_json(out->report, config.timing);
  return out;
}

// The request JSON of logpsm.sweep(): {"config": {...}, "scenes": [...], "views": [...],
// "texels": [...], "vary": {"key": ["v", ...]}, "jobs": 1, "dram": true, "images": true,
// "hw_error": true, "shard": "K/N" or null, "out": "DIR"}.
std::string run_sweep_request(const std::string& request_json) {
  Json j = Json::parse(request_json);
  sweep::SweepRequest r;
  r.config = parse_config(j.at("config").dump());
  r.scenes = j.value("scenes", std::vector<std::string>{});
  r.views = j.value("views", std::vector<std::string>{});
  r.texels = j.value("texels", std::vector<uint64_t>{});
  const Json vary = j.value("vary", Json::object());
  for (const auto& [key, values] : vary.items())
    r.vary.push_back({key, values.get<std::vector<std::string>>()});
  r.jobs = j.value("jobs", 1);
  r.dram = j.value("dram", true);
  r.images = j.value("images", true);
  r.hw_error = j.value("hw_error", true);
  if (j.contains("shard") && !j["shard"].is_null())
    r.shard = sweep::parse_shard(j["shard"].get<std::string>());
  r.out = j.at("out").get<std::string>();
  nb::gil_scoped_release release;
  sweep::PreparedSweep prepared = sweep::prepare_sweep(r);
  const sweep::SweepSummary s = sweep::run_sweep(prepared.config);
  return Json{{"rows", s.rows},
              {"run", s.run},
              {"skipped", s.skipped},
              {"failed", s.failed},
              {"failed_in_all", s.failed_in_all},
              {"seconds", s.seconds},
              {"notes", s.notes}}
      .dump();
}

std::string merge_sweep_shards(const std::vector<std::string>& shards, const std::string& out) {
  std::vector<std::filesystem::path> dirs(shards.begin(), shards.end());
  nb::gil_scoped_release release;
  const sweep::MergeSummary s = sweep::merge_shards(dirs, out);
  return Json{{"shards", s.shards}, {"rows", s.rows}, {"failed", s.failed}}.dump();
}

std::string config_keys_json() {
  Json keys = Json::array();
  for (const config::ConfigKey& k : config::config_keys())
    keys.push_back({{"key", k.key},
                    {"type", k.type},
                    {"unit", k.unit},
                    {"default", k.default_value},
                    {"range", k.range},
                    {"description", k.description}});
  return keys.dump();
}

}  // namespace

}  // namespace logpsm::python

NB_MODULE(_logpsm, m) {
  using namespace logpsm;
  using namespace logpsm::python;
  m.doc() = "logpsm's C++ library (use the logpsm package, not this module)";
  // Every user error of the library, with the CLI's message; a ValueError to Python.
  nb::exception<InputError>(m, "InputError", PyExc_ValueError);

  m.def("version", [] { return std::string(logpsm::version()); });
  m.def("config_keys_json", &config_keys_json);
  m.def("resolve_config_json",
        [](const std::string& text) { return config::config_json(parse_config(text)); });

  nb::class_<PyScene>(m, "Scene")
      .def_prop_ro("label", [](const PyScene& s) { return s.resolved.label; })
      .def_prop_ro("triangle_count",
                   [](const PyScene& s) { return s.resolved.scene.triangle_count(); })
      .def_prop_ro(
          "positions",
          [](const PyScene& s) {
            static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
            const auto& p = s.resolved.scene.positions;
            return nb::ndarray<nb::numpy, const float, nb::shape<-1, 3>>(
                reinterpret_cast<const float*>(p.data()), {p.size(), 3});
          },
          nb::rv_policy::reference_internal)
      .def_prop_ro(
          "triangles",
          [](const PyScene& s) {
            static_assert(sizeof(glm::uvec3) == 3 * sizeof(uint32_t));
            const auto& t = s.resolved.scene.triangles;
            return nb::ndarray<nb::numpy, const uint32_t, nb::shape<-1, 3>>(
                reinterpret_cast<const uint32_t*>(t.data()), {t.size(), 3});
          },
          nb::rv_policy::reference_internal)
      .def_prop_ro("view_json", [](const PyScene& s) { return view_json(s.resolved.view); })
      .def_prop_ro("light_json", [](const PyScene& s) { return light_json(s.resolved.light); });
  m.def("load_scene", &load_scene, "name"_a, "seed"_a, "view_file"_a.none(), "width"_a.none(),
        "height"_a.none());

#define LOGPSM_CHANNEL(name, type)                                                          \
  def_prop_ro(                                                                              \
      #name, [](const PyFrame& f) { return image<type>(f.frame.name, f.width, f.height); }, \
      nb::rv_policy::reference_internal)
  nb::class_<PyFrame>(m, "Frame")
      .def_ro("algorithm", &PyFrame::algorithm)
      .def_prop_ro("plan_json", [](const PyFrame& f) { return plan_json(f.frame.plan); })
      .def_prop_ro("counters_json",
                   [](const PyFrame& f) { return hw::counters_json(f.frame.counters); })
      .LOGPSM_CHANNEL(lit, uint8_t)
      .LOGPSM_CHANNEL(m_a, float)
      .LOGPSM_CHANNEL(m_d, float)
      .LOGPSM_CHANNEL(persp_s, float)
      .LOGPSM_CHANNEL(persp_t, float)
      .LOGPSM_CHANNEL(persp_d, float)
      .LOGPSM_CHANNEL(projection, float)
      .LOGPSM_CHANNEL(partition, float)
      .LOGPSM_CHANNEL(light_cosine, float)
      .LOGPSM_CHANNEL(shading_weight, float)
      .LOGPSM_CHANNEL(depth_slope, double)
      .LOGPSM_CHANNEL(edge_distance, float)
      .def_prop_ro(
          "pixel_class",
          [](const PyFrame& f) { return byte_image(f.frame.pixel_class, f.width, f.height); },
          nb::rv_policy::reference_internal)
      .def_prop_ro(
          "mismatch_class",
          [](const PyFrame& f) { return byte_image(f.frame.mismatch_class, f.width, f.height); },
          nb::rv_policy::reference_internal);
#undef LOGPSM_CHANNEL

  nb::class_<PyRender>(m, "Render")
      .def_ro("report_json", &PyRender::report_json)
      // Shared: a frame kept from a render outlives it.
      .def_prop_ro("frames", [](const PyRender& r) { return r.frames; })
      .def_prop_ro(
          "truth",
          [](const PyRender& r) {
            return image<uint8_t>(r.eye.truth, r.eye.view.width, r.eye.view.height);
          },
          nb::rv_policy::reference_internal)
      .def_prop_ro(
          "eye_distance",
          [](const PyRender& r) {
            return image<double>(r.eye.hits.distance, r.eye.view.width, r.eye.view.height);
          },
          nb::rv_policy::reference_internal);
  m.def("plans", &plans, "scene"_a, "config_json"_a);
  m.def("render", &render, "scene"_a, "config_json"_a, "memory_model"_a);

  nb::class_<PyHwMap>(m, "HwMap")
      .def_ro("report_json", &PyHwMap::report_json)
      .def_prop_ro(
          "depth",
          [](const PyHwMap& h) {
            return image<uint32_t>(h.report.depth.texels, h.report.depth.width,
                                   h.report.depth.height);
          },
          nb::rv_policy::reference_internal)
      .def_prop_ro(
          "coverage",
          [](const PyHwMap& h) {
            return image<uint32_t>(h.report.coverage, h.report.depth.width, h.report.depth.height);
          },
          nb::rv_policy::reference_internal)
      .def_prop_ro("row_p", [](const PyHwMap& h) { return h.report.row_p; })
      .def_prop_ro("max_depth", [](const PyHwMap& h) { return h.report.depth.max_value(); });
  m.def("rasterize", &rasterize, "triangles"_a, "width"_a, "height"_a, "warp"_a, "warp_value"_a,
        "config_json"_a, "memory_model"_a, "coverage_counts"_a, "page_size"_a,
        "pages"_a.none());

  m.def("run_sweep", &run_sweep_request, "request_json"_a);
  m.def("merge_shards", &merge_sweep_shards, "shards"_a, "out"_a);
}
