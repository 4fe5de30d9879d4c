#include "analyze_command.h"

#include "cli_common.h"
#include "logpsm/analysis/report.h"
#include "logpsm/analysis/storage.h"
#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/plot/raster.h"
#include "logpsm/scene/view_spec.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace logpsm::app {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

void write_text(const std::string& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp(), std::ios::binary);
    f << text;
    if (!f) throw InputError(path + ": could not write");
  }
  out.commit();
}

std::vector<std::string> algorithms(const std::string& list, const char* flag) {
  std::vector<std::string> names = split_commas(list);
  for (const std::string& n : names)
    if (n != analysis::kBoundName && !is_algorithm_name(n) && !analysis::is_paper_algorithm(n))
      throw InputError(std::string(flag) + ": unknown algorithm '" + n +
                       "' (use bound, standard, po, p, logp, zpK, zpK+p, zpK+logp, fp+p, fpc+p, "
                       "fpcs+p, fp+logp, fpc+logp, fpcs+logp)");
  if (names.empty()) throw InputError(std::string(flag) + " names no algorithm");
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw InputError(std::string(flag) + " names " + names[i] + " twice (each algorithm once)");
  return names;
}

}  // namespace

int run_analyze_table4(const Table4Options& o) {
  if (o.format != "csv" && o.format != "md")
    throw InputError("--format must be csv or md, got '" + o.format + "'");
  const std::vector<std::string> names =
      o.algos.empty() ? analysis::table4_algorithms() : algorithms(o.algos, "--algo");
  const analysis::Table4 t =
      analysis::compute_table4(o.common.fn, o.common.fov, o.samples, o.common.cos_theta, names);
  const std::string text =
      o.format == "csv" ? analysis::table4_csv(t) : analysis::table4_markdown(t);
  if (o.out.empty())
    std::fputs(text.c_str(), stdout);
  else
    write_text(o.out, text);
  // CSV stays machine-readable; its notes (sampling, conventions) go to stderr.
  if (o.format == "csv") std::fputs(analysis::table4_notes(t).c_str(), stderr);
  for (const auto& r : t.rows)
    if (r.status == analysis::Table4Row::Status::failed)
      std::fprintf(stderr, "logpsm analyze table4: %s: %s\n", r.algorithm.c_str(),
                   r.message.c_str());
  return 0;
}

int run_analyze_curve(const CurveOptions& o) {
  const std::vector<std::string> names = algorithms(o.algos, "--algo");
  for (const std::string& n : names)
    if (n != analysis::kBoundName && !is_algorithm_name(n))
      std::fprintf(stderr, "logpsm analyze curve: %s: not implemented in this build, skipped\n",
                   n.c_str());
  // A bad plot name is refused before anything is written (no CSV without its plot).
  if (!o.plot.empty() && std::filesystem::path(o.plot).extension() != ".svg")
    throw InputError("--plot: '" + o.plot +
                     "' must end in .svg (the PNG is written next to it as NAME.png)");
  const auto points = analysis::compute_curve(names, o.common.fn, o.common.fov, o.steps, o.azimuth,
                                              o.common.cos_theta);
  write_text(o.out, analysis::curve_csv(points));
  if (!o.plot.empty())  // NAME.svg and NAME.png
    plot::write_plot(o.plot,
                     analysis::curve_plot(points, o.common.fn, o.common.fov, o.common.cos_theta),
                     {.svg = {.xml_prolog = true}});
  return 0;
}

int run_analyze_face(const FaceOptions& o) {
  const analysis::Frustum fr = analysis::Frustum::from(o.common.fn, o.common.fov);
  const int modes = int(!o.light.empty()) + int(!o.point.empty()) + int(o.has_gamma);
  if (modes != 1) throw InputError("give exactly one of --light, --point and --gamma");
  Light light;
  if (!o.light.empty()) {
    light.direction = parse_vec3(o.light, "--light");
    if (glm::length(light.direction) == 0) throw InputError("--light must not be the zero vector");
  } else if (!o.point.empty()) {
    light.kind = LightKind::point;
    light.position = parse_vec3(o.point, "--point");
  } else {
    if (!(o.gamma >= 0 && o.gamma <= 180)) throw InputError("--gamma must be in [0, 180] degrees");
    if (!std::isfinite(o.azimuth)) throw InputError("--azimuth must be finite");
    light.direction = -to_light_from_angles(fr.view(), o.gamma * kDeg, o.azimuth * kDeg);
  }
  const analysis::FaceId face = analysis::parse_face(o.face, "--face");
  const analysis::FaceProfile p =
      analysis::compute_face_profile(fr, face, light, o.algo, o.steps, o.common.cos_theta);
  write_text(o.out, analysis::face_csv(p));
  std::fprintf(stderr,
               "face %s: %s by Eq. 46 for this light; F_b: R_b,s = %s, R_b,t = %s, S = %s (%s "
               "1/cos^2(theta))\n",
               analysis::to_string(face), p.selected ? "selected" : "not selected",
               analysis::fmt_number(p.bound.R_s).c_str(), analysis::fmt_number(p.bound.R_t).c_str(),
               analysis::fmt_number(p.bound.S).c_str(), o.common.cos_theta ? "with" : "without");
  if (!p.plan_note.empty()) std::fprintf(stderr, "note: %s\n", p.plan_note.c_str());
  return 0;
}

}  // namespace logpsm::app
