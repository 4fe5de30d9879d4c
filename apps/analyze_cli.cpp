// `logpsm analyze table4 | curve | face`: flags; the runners are in analyze_command.cpp.
#include "analyze_command.h"
#include "cli_common.h"
#include "input_check.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace logpsm::app {

namespace {

struct AnalyzeFlags {
  Table4Options table4;
  CurveOptions curve;
  FaceOptions face;
  double face_gamma = 90;
};

void add_common(CLI::App* cmd, AnalyzeCommon& c) {
  cmd->add_option("--fn", c.fn, "far/near ratio f/n of the view frustum (n = 1)")
      ->capture_default_str();
  cmd->add_option("--fov", c.fov, "field of view in degrees (square image: theta = fov/2)")
      ->capture_default_str();
  cmd->add_flag("--cos-theta", c.cos_theta,
                "include the 1/cos^2(theta) factor in S (Table IV leaves it out)");
}

}  // namespace

CommandHandle add_analyze_command(CLI::App& cli) {
  auto f = std::make_shared<AnalyzeFlags>();
  CLI::App* sub = cli.add_subcommand(
      "analyze", "analytic, scene-independent error: Table IV, S(gamma) curves, face spacing");
  sub->require_subcommand(1);

  CLI::App* t4 = sub->add_subcommand(
      "table4", "storage factor S over light directions for every algorithm (Table IV)");
  add_common(t4, f->table4.common);
  t4->add_option("--samples", f->table4.samples,
                 "gamma values over [0, 180] (odd; the grid has 2 (N-1) azimuths)")
      ->capture_default_str();
  t4->add_option("--format", f->table4.format, "csv | md")->capture_default_str();
  t4->add_option("--algo", f->table4.algos,
                 "algorithms, comma separated (default: Table IV's rows and bound)");
  t4->add_option("--out", f->table4.out, "output file (default: stdout)");

  CLI::App* cv = sub->add_subcommand("curve", "S, R_s, R_t against gamma (Figs. 17, 30, 31)");
  add_common(cv, f->curve.common);
  cv->add_option("--algo", f->curve.algos, "algorithms, comma separated (bound allowed)")
      ->required();
  cv->add_option("--steps", f->curve.steps, "gamma steps over [0, 180]")->capture_default_str();
  cv->add_option("--azimuth", f->curve.azimuth, "light azimuth around the view direction, deg")
      ->capture_default_str();
  cv->add_option("--out", f->curve.out, "CSV file")->required();
  cv->add_option("--plot", f->curve.plot,
                 "plot of S against gamma (log axis) as FILE.svg, and FILE.png next to it");

  CLI::App* fc = sub->add_subcommand(
      "face", "delta_b, delta_l and M-tilde along a frustum face (Figs. 19-27)");
  add_common(fc, f->face.common);
  fc->add_option("--light", f->face.light,
                 "X,Y,Z: direction a directional light travels, in eye space (eye at the origin "
                 "looking down -z, up +y)");
  fc->add_option("--point", f->face.point, "X,Y,Z: a point light's position in eye space");
  auto* g = fc->add_option("--gamma", f->face_gamma, "directional light at this gamma, degrees");
  fc->add_option("--azimuth", f->face.azimuth, "azimuth with --gamma, degrees")
      ->capture_default_str();
  fc->add_option("--face", f->face.face, "near | far | left | right | bottom | top")
      ->capture_default_str();
  fc->add_option("--algo", f->face.algo, "algorithm whose plan gives delta_l (optional)");
  fc->add_option("--steps", f->face.steps, "points along the face")->capture_default_str();
  fc->add_option("--out", f->face.out, "CSV file")->required();

  // Every value before any computation; the library checks them again.
  const auto common = [](const AnalyzeCommon& c) {
    check_number("--fn", c.fn, NumberRange{1, 1e12, true, false, "(the far/near ratio)"});
    check_number("--fov", c.fov, NumberRange{0, 180, true, true, "degrees"});
  };
  return {sub, [f, t4, cv, fc, g, common]() {
            if (t4->parsed()) {
              common(f->table4.common);
              check_integer("--samples", f->table4.samples, 3, 100001, "gamma values");
              if (!f->table4.out.empty()) check_output_file(f->table4.out, "--out");
              return run_analyze_table4(f->table4);
            }
            if (cv->parsed()) {
              common(f->curve.common);
              check_integer("--steps", f->curve.steps, 1, 100000, "gamma steps");
              check_number("--azimuth", f->curve.azimuth, NumberRange{.unit = "degrees"});
              check_output_file(f->curve.out, "--out");
              if (!f->curve.plot.empty()) check_output_file(f->curve.plot, "--plot");
              return run_analyze_curve(f->curve);
            }
            common(f->face.common);
            check_integer("--steps", f->face.steps, 1, 100000, "points");
            check_number("--azimuth", f->face.azimuth, NumberRange{.unit = "degrees"});
            if (g->count() > 0)
              check_number("--gamma", f->face_gamma, NumberRange{0, 180, false, false, "degrees"});
            check_output_file(f->face.out, "--out");
            FaceOptions o = f->face;
            o.has_gamma = g->count() > 0;
            o.gamma = f->face_gamma;
            (void)fc;
            return run_analyze_face(o);
          }};
}

}  // namespace logpsm::app
