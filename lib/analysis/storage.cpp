#include "logpsm/analysis/storage.h"

#include "logpsm/core/error.h"
#include "logpsm/scene/view_spec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace logpsm::analysis {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
}  // namespace

std::vector<std::string> table4_algorithms() {
  return {"standard", "po",      "p",        "logp",      "fp+p",    "fpc+p",
          "fpcs+p",   "zp5",     "zp5+p",    "zp5+logp",  "zp7",     "zp7+p",
          "zp7+logp", "fp+logp", "fpc+logp", "fpcs+logp", kBoundName};
}

bool is_paper_algorithm(const std::string& name) {
  for (const char* fp : {"fp+p", "fpc+p", "fpcs+p", "fp+logp", "fpc+logp", "fpcs+logp"})
    if (name == fp) return true;
  return false;
}

int grid_gamma_count(int requested) {
  if (requested < 3)
    throw InputError("--samples must be at least 3, got " + std::to_string(requested));
  if (requested > 100001)
    throw InputError("--samples must be at most 100001, got " + std::to_string(requested));
  return requested % 2 == 1 ? requested : requested + 1;
}

std::vector<Direction> sphere_grid(int requested) {
  const int n = grid_gamma_count(requested);
  const int n_az = 2 * (n - 1);
  const double dg = kPi / (n - 1), da = 2 * kPi / n_az;
  std::vector<Direction> dirs;
  dirs.reserve(size_t(n - 2) * n_az + 2);
  // Caps of half a step at the poles: solid angle 2 pi (1 - cos(dg / 2)), over 4 pi.
  const double cap = 0.5 * (1 - std::cos(dg / 2));
  dirs.push_back({0.0, 0.0, cap});
  for (int i = 1; i + 1 < n; ++i) {
    const double g = i * dg;
    // Band [g - dg/2, g + dg/2] split into n_az cells: (cos(g - dg/2) - cos(g + dg/2)) / 2 / n_az
    // = sin(g) sin(dg / 2) / n_az of the sphere each.
    const double w = std::sin(g) * std::sin(dg / 2) / n_az;
    for (int j = 0; j < n_az; ++j) dirs.push_back({g, j * da, w});
  }
  dirs.push_back({kPi, 0.0, cap});
  return dirs;
}

PlanInputs analysis_inputs(const Frustum& fr, double gamma, double azimuth, bool cos_theta) {
  PlanInputs in;
  in.view = fr.view();
  in.light.kind = LightKind::directional;
  in.light.direction = -to_light_from_angles(in.view, gamma, azimuth);
  in.clip_to_scene = false;  // the whole view frustum: the paper's scene-independent analysis
  in.include_cos_theta = cos_theta;
  // The frustum as given, whatever its f/n: the analysis rasterizes nothing.
  in.max_far_over_near = std::numeric_limits<double>::infinity();
  return in;
}

Sample evaluate(const std::string& algorithm, const Frustum& fr, double gamma, double azimuth,
                bool cos_theta) {
  Sample s;
  if (algorithm == kBoundName) {
    const View view = fr.view();
    FaceLight light;
    light.to_light = to_light_from_angles(view, gamma, azimuth);
    const Bound b = error_bound(fr, light, cos_theta);
    s.S = b.S;
    s.maps = b.maps;
    for (const FaceBound& f : b.faces)
      s.R_s = std::max(s.R_s, f.R_s), s.R_t = std::max(s.R_t, f.R_t);
    return s;
  }
  const ShadowPlan plan = build_plan(algorithm, analysis_inputs(fr, gamma, azimuth, cos_theta));
  s.S = plan.storage_factor;
  s.maps = int(plan.partitions.size());
  for (const Partition& p : plan.partitions)
    s.R_s = std::max(s.R_s, p.R_s), s.R_t = std::max(s.R_t, p.R_t);
  return s;
}

namespace {

bool accepted(const std::string& name) {
  return name == kBoundName || is_algorithm_name(name);
}

std::string direction_text(const Direction& d) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "gamma %.6g deg, azimuth %.6g deg", d.gamma / kDeg,
                d.azimuth / kDeg);
  return buf;
}

}  // namespace

Table4 compute_table4(double fn, double fov_deg, int samples, bool cos_theta,
                      const std::vector<std::string>& algorithms) {
  const auto t0 = std::chrono::steady_clock::now();
  const Frustum fr = Frustum::from(fn, fov_deg);
  Table4 table;
  table.fn = fn;
  table.fov_deg = fov_deg;
  table.cos_theta = cos_theta;
  table.n_gamma = grid_gamma_count(samples);
  table.n_azimuth = 2 * (table.n_gamma - 1);
  const std::vector<Direction> dirs = sphere_grid(samples);
  table.directions = int(dirs.size());

  for (const std::string& name : algorithms) {
    Table4Row row;
    row.algorithm = name;
    if (!accepted(name)) {
      row.status =
          is_paper_algorithm(name) ? Table4Row::Status::not_implemented : Table4Row::Status::failed;
      row.message = is_paper_algorithm(name) ? "not implemented" : "unknown algorithm";
      table.rows.push_back(row);
      continue;
    }
    double sum = 0, sum_maps = 0, wsum = 0;
    row.min_s = std::numeric_limits<double>::infinity();
    row.max_s = -row.min_s;
    // Directions are evaluated in parallel, then reduced in grid order, so the table does not
    // depend on the thread count.
    std::vector<Sample> samples_out(dirs.size());
    std::vector<std::string> errors(dirs.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, dirs.size(), 64), [&](const auto& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        try {
          samples_out[i] = evaluate(name, fr, dirs[i].gamma, dirs[i].azimuth, cos_theta);
        } catch (const InputError& e) {
          errors[i] = e.what();
        }
      }
    });
    for (size_t i = 0; i < dirs.size(); ++i) {
      const Direction& d = dirs[i];
      if (!errors[i].empty()) {
        row.status = Table4Row::Status::failed;
        row.message = errors[i] + " (at " + direction_text(d) + ")";
        break;
      }
      const Sample& smp = samples_out[i];
      if (!std::isfinite(smp.S)) {
        ++row.nonfinite;
        continue;
      }
      if (smp.S < row.min_s) row.min_s = smp.S, row.argmin = d;
      if (smp.S > row.max_s) row.max_s = smp.S, row.argmax = d;
      sum += d.weight * smp.S;
      sum_maps += d.weight * smp.maps;
      wsum += d.weight;
    }
    if (row.status == Table4Row::Status::ok && wsum > 0) {
      row.mean_s = sum / wsum;
      row.mean_maps = sum_maps / wsum;
    } else if (row.status == Table4Row::Status::ok) {
      row.status = Table4Row::Status::failed;
      row.message = "no finite sample";
    }
    if (row.nonfinite > 0 && row.status == Table4Row::Status::ok) {
      row.status = Table4Row::Status::failed;
      row.message = std::to_string(row.nonfinite) + " directions gave a non-finite S";
    }
    table.rows.push_back(row);
  }

  // rel_mean: relative to fp+logp (Table IV) when it was computed, else to the bound.
  for (const char* ref : {"fp+logp", kBoundName}) {
    const auto it = std::find_if(table.rows.begin(), table.rows.end(), [&](const Table4Row& r) {
      return r.algorithm == ref && r.status == Table4Row::Status::ok && r.mean_s > 0;
    });
    if (it == table.rows.end()) continue;
    table.rel_reference = ref;
    const double m = it->mean_s;
    for (Table4Row& r : table.rows)
      if (r.status == Table4Row::Status::ok) r.rel_mean = r.mean_s / m;
    break;
  }
  table.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return table;
}

std::vector<CurvePoint> compute_curve(const std::vector<std::string>& algorithms, double fn,
                                      double fov_deg, int steps, double azimuth_deg,
                                      bool cos_theta) {
  if (steps < 1 || steps > 100000)
    throw InputError("--steps must be in [1, 100000], got " + std::to_string(steps));
  if (!std::isfinite(azimuth_deg)) throw InputError("--azimuth must be finite");
  const Frustum fr = Frustum::from(fn, fov_deg);
  std::vector<CurvePoint> out;
  for (const std::string& name : algorithms) {
    if (!accepted(name)) continue;  // the caller reports these
    for (int i = 0; i <= steps; ++i) {
      CurvePoint c;
      c.algorithm = name;
      c.gamma_deg = 180.0 * i / steps;
      c.azimuth_deg = azimuth_deg;
      c.sample = evaluate(name, fr, c.gamma_deg * kDeg, azimuth_deg * kDeg, cos_theta);
      out.push_back(c);
    }
  }
  return out;
}

FaceProfile compute_face_profile(const Frustum& fr, FaceId face, const Light& light_in,
                                 const std::string& algorithm, int steps, bool cos_theta) {
  if (steps < 1 || steps > 100000)
    throw InputError("--steps must be in [1, 100000], got " + std::to_string(steps));
  const FaceLight light = FaceLight::from(light_in);
  const FaceFrame f = face_frame(fr, face);
  FaceProfile prof;
  prof.face = face;
  const std::vector<FaceId> sel = bound_faces(fr, light);
  prof.selected = std::find(sel.begin(), sel.end(), face) != sel.end();
  prof.bound = face_bound(fr, face, light, cos_theta);

  std::optional<ShadowPlan> plan;
  if (!algorithm.empty()) {
    if (!is_algorithm_name(algorithm)) {
      if (!is_paper_algorithm(algorithm))
        throw InputError("--algo '" + algorithm + "' is not an algorithm name");
      prof.plan_note = "algorithm '" + algorithm + "' is not implemented in this build";
    } else {
      PlanInputs in;
      in.view = fr.view();
      in.light = light_in;
      in.clip_to_scene = false;
      in.include_cos_theta = cos_theta;
      in.max_far_over_near = std::numeric_limits<double>::infinity();  // the frustum as given
      plan = build_plan(algorithm, in);
    }
  }
  constexpr double kMinCos = 1e-12;  // delta_b is infinite on an edge-on face; floor for output
  for (int i = 0; i <= steps; ++i) {
    FacePoint p;
    p.v = double(i) / steps;
    const double y = f.y0 + (f.y1 - f.y0) * p.v;
    p.world = f.point(0, y);
    p.d_e = fr.eye_depth(p.world);
    const CosPhi c = cos_phi(f, light, 0, y);
    p.cos_phi_lx = c.x;
    p.cos_phi_ly = c.y;
    const double de_factor =
        (std::max(p.d_e, fr.near) / fr.near) * (cos_theta ? std::cos(fr.theta) : 1.0);
    // Eq. 47 on the face plane, normalised by the face's widths (Eqs. 54, 57, 58).
    p.delta_b_t = fr.W_e() / f.W_ly * de_factor / std::max(c.y, kMinCos);
    p.delta_b_s = fr.W_e() / f.W_lx * de_factor / std::max(c.x, kMinCos);
    p.rho_b_t = prof.bound.R_t;
    p.rho_b_s = rho_b_s(fr, f, light, p.v, cos_theta);
    if (plan) {
      p.has_plan = true;
      p.partition = plan->select_partition(p.world, p.d_e);
      const Partition& part = plan->partitions[size_t(p.partition)];
      const LightProjection& pr = part.projection;
      const MapJacobian j = part.jacobian(p.world);
      // The plan's spacing on its own image plane, per direction (as build_plan's R_s, R_t): the
      // plane's length per unit s along e_x and per unit t along e_y ...
      const double ds_dx = std::abs(glm::dot(j.ds, pr.e_x));
      const double dt_dy = std::abs(glm::dot(j.dt, pr.e_y));
      const double len_s = ds_dx > 0 ? 1 / ds_dx : 0, len_t = dt_dy > 0 ? 1 / dt_dy : 0;
      // ... times cos(phi_l) of that plane is the length perpendicular to the light ray, and
      // divided by the face's cos(phi_l) the length on the face plane, where delta_b is measured
      // (so M-tilde = delta_l / delta_b is the ratio build_plan maximises for R_s, R_t).
      const Vec3 ray = light.directional ? -light.to_light : p.world - light.position;
      auto cos_img = [&](const Vec3& axis) {
        const double a = glm::dot(ray, axis), n = glm::dot(ray, pr.z_l);
        const double h = std::hypot(a, n);
        return h > 0 ? std::abs(n) / h : 1.0;
      };
      p.delta_l_t = len_t * cos_img(pr.e_y) / std::max(c.y, kMinCos) / f.W_ly;
      p.delta_l_s = len_s * cos_img(pr.e_x) / std::max(c.x, kMinCos) / f.W_lx;
      p.M_t = p.delta_l_t / p.delta_b_t;
      p.M_s = p.delta_l_s / p.delta_b_s;
    }
    prof.points.push_back(p);
  }
  return prof;
}

}  // namespace logpsm::analysis
