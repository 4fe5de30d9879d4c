// refine_mismatches (render/refine.h) against the straightforward form of the same check: every
// refined pixel traces all of its image-space samples and all 26 texel probes on its own. The
// refinement shares samples between neighbouring pixels and stops a pixel's probes at the first
// that differs; its edge distances, texel flags and counts must be exactly the reference's.
#include "logpsm/render/refine.h"
#include "logpsm/render/frame.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace logpsm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The check as each pixel would run it alone (the form refine_mismatches had before it shared
// work between pixels).
void reference_refinement(const EyeFrame& eye, const ShadowSettings& settings,
                          AlgorithmFrame& out) {
  constexpr size_t kProbes = 26;
  out.within_texel.assign(eye.truth.size(), 1);
  const int w = eye.view.width;
  const double radius = settings.edge_radius;
  struct ImagePixel {
    size_t pixel, first, count;
  };
  std::vector<ImagePixel> image_pixels;
  std::vector<size_t> texel_pixels;
  std::vector<glm::dvec2> points;
  std::vector<double> offsets;
  EyeHits probes;
  probes.height = 1;
  for (size_t i = 0; i < eye.truth.size(); ++i) {
    if (eye.truth[i] == kNoHit || eye.truth[i] == out.lit[i]) continue;
    if (points.size() + probes.position.size() + 512 > settings.refine_ray_budget) {
      out.refinement_complete = false;
      break;
    }
    ++out.refined_pixels;
    if (out.edge_distance[i] > radius) {
      const size_t first = points.size();
      const double cx = double(i % size_t(w)) + 0.5, cy = double(i / size_t(w)) + 0.5;
      const int n = int(std::floor(radius * 4));
      for (int dy = -n; dy <= n; ++dy)
        for (int dx = -n; dx <= n; ++dx) {
          const double r = std::hypot(dx * 0.25, dy * 0.25);
          if (r > radius || r == 0) continue;
          points.push_back({cx + dx * 0.25, cy + dy * 0.25});
          offsets.push_back(r);
        }
      image_pixels.push_back({i, first, points.size() - first});
    }
    const Vec3& x = eye.hits.position[i];
    const Vec3& nrm = eye.hits.normal[i];
    const size_t pi = size_t(out.partition[i]);
    const Partition& part = out.plan.partitions[pi];
    const MapPoint mp = part.map(x);
    auto texel = [](double u, int n) {
      const double f = std::floor(u * n);
      return f >= 0 ? long(std::min(f, n - 1.0)) : 0L;
    };
    const long ti = texel(mp.s, part.res_s), tj = texel(mp.t, part.res_t);
    texel_pixels.push_back(i);
    auto add_probe = [&](double s, double p) {
      Vec3 q = x;
      if (!plane_point_at_map_position(part, x, nrm, s, p, q)) q = x;
      probes.hit.push_back(1);
      probes.position.push_back(q);
      probes.normal.push_back(nrm);
      probes.distance.push_back(glm::length(q - eye.view.eye));
      probes.depth.push_back(glm::dot(q - eye.view.eye, eye.view.forward));
      probes.primitive.push_back(eye.hits.primitive[i]);
    };
    add_probe((double(ti) + 0.5) / part.res_s, out.row_p[pi][size_t(tj)]);
    for (int a = -2; a <= 2; ++a)
      for (int b = -2; b <= 2; ++b)
        add_probe(mp.s + 0.5 * a / part.res_s, part.warp.p_of_t(mp.t + 0.5 * b / part.res_t));
  }
  if (!points.empty()) {
    const EyeHits hits = eye.caster->trace_image_points(eye.view, points);
    const std::vector<uint8_t> truth = eye.caster->lit_by(hits, eye.light);
    for (const ImagePixel& ip : image_pixels) {
      double best = out.edge_distance[ip.pixel];
      for (size_t k = ip.first; k < ip.first + ip.count; ++k)
        if (truth[k] != kNoHit && truth[k] != eye.truth[ip.pixel])
          best = std::min(best, offsets[k]);
      out.edge_distance[ip.pixel] = float(best);
    }
  }
  if (!probes.position.empty()) {
    probes.width = int(probes.position.size());
    probes.eye = eye.view.eye;
    const std::vector<uint8_t> lit = eye.caster->lit_by(probes, eye.light);
    for (size_t n = 0; n < texel_pixels.size(); ++n) {
      const size_t i = texel_pixels[n];
      bool change = false;
      for (size_t k = kProbes * n; k < kProbes * (n + 1) && !change; ++k)
        change = lit[k] != eye.truth[i];
      out.within_texel[i] = change ? 1 : 0;
    }
  }
  out.refinement_rays = points.size() + probes.position.size();
}

struct Counts {
  size_t image_refined = 0;  // pixels whose edge distance the samples lowered
  size_t beyond = 0;         // refined pixels with no change within one texel
};

// Renders the frame (refine_mismatches runs inside), runs the reference on the same lookup and
// expects the same refinement, value for value.
Counts expect_same_refinement(const Scene& scene, const RayCaster& caster, const View& view,
                              const Light& light, const std::string& algo,
                              const ShadowSettings& settings) {
  const EyeFrame eye = trace_eye_frame(caster, view, light);
  const AlgorithmFrame a = render_algorithm(algo, scene, eye, settings);
  AlgorithmFrame ref;
  ref.plan = a.plan;
  ref.row_p = a.row_p;
  ref.lit = a.lit;
  ref.partition = a.partition;
  ref.edge_distance = eye.edge_distance;
  reference_refinement(eye, settings, ref);
  EXPECT_EQ(a.refined_pixels, ref.refined_pixels);
  EXPECT_EQ(a.refinement_rays, ref.refinement_rays);
  EXPECT_EQ(a.refinement_complete, ref.refinement_complete);
  Counts c;
  size_t edge_differences = 0, texel_differences = 0;
  for (size_t i = 0; i < eye.truth.size(); ++i) {
    // Bit for bit: the same floats, not merely close ones.
    if (std::memcmp(&a.edge_distance[i], &ref.edge_distance[i], sizeof(float)) != 0)
      ++edge_differences;
    if (a.within_texel[i] != ref.within_texel[i]) ++texel_differences;
    if (ref.edge_distance[i] < eye.edge_distance[i]) ++c.image_refined;
    if (!ref.within_texel[i]) ++c.beyond;
  }
  EXPECT_EQ(edge_differences, 0u);
  EXPECT_EQ(texel_differences, 0u);
  EXPECT_GT(a.refined_pixels, 0u) << "nothing to refine: the case tests nothing";
  return c;
}

View town_view(int width, int height) {
  View v = default_view("town");
  v.width = width;
  v.height = height;
  return v;
}

Light sun(const View& view, double gamma_deg, double azimuth_deg) {
  Light light;
  light.direction = -to_light_from_angles(view, gamma_deg * kDeg, azimuth_deg * kDeg);
  return light;
}

TEST(Refinement, MatchesThePerPixelCheckOnTheTown) {
  const Scene scene = make_town(1);
  const RayCaster caster(scene);
  const View view = town_view(160, 120);
  struct Case {
    double gamma;
    const char* algo;
    bool acne;  // no depth bias: mismatches with no visibility change within a texel
  };
  std::vector<Case> cases;
  for (const double gamma : {35.0, 80.0, 120.0})
    for (const char* algo : {"standard", "logp", "fpcs+logp"})
      cases.push_back({gamma, algo, false});
  cases.push_back({80.0, "logp", true});
  size_t refined = 0, beyond = 0;
  for (const Case& k : cases) {
    SCOPED_TRACE(std::string(k.algo) + " at gamma " + std::to_string(k.gamma) +
                 (k.acne ? " without depth bias" : ""));
    ShadowSettings settings;
    settings.texels = 128 * 128;
    if (k.acne) settings.bias_constant = settings.bias_slope = 0;
    const Counts c =
        expect_same_refinement(scene, caster, view, sun(view, k.gamma, 20), k.algo, settings);
    refined += c.image_refined;
    beyond += c.beyond;
  }
  // The supersampling found sub-pixel edges, and some pixels' 26 probes found no change: every
  // path of the refinement ran.
  EXPECT_GT(refined, 0u);
  EXPECT_GT(beyond, 0u);
}

TEST(Refinement, MatchesThePerPixelCheckOnThinPoles) {
  const Scene scene = make_plane_poles(3);
  const RayCaster caster(scene);
  const View view = default_view("plane-poles");
  for (const char* algo : {"standard", "p"}) {
    SCOPED_TRACE(algo);
    ShadowSettings settings;
    settings.texels = 64 * 64;
    expect_same_refinement(scene, caster, view, sun(view, 60, 0), algo, settings);
  }
}

TEST(Refinement, MatchesThePerPixelCheckUnderAPointLight) {
  const Scene scene = make_town(2);
  const RayCaster caster(scene);
  const View view = town_view(96, 64);
  Light light;
  light.kind = LightKind::point;
  light.position = view.eye + Vec3(6, 12, -4);
  ShadowSettings settings;
  settings.texels = 96 * 96;
  expect_same_refinement(scene, caster, view, light, "fp+p", settings);
}

// A budget that runs out part-way: the same pixels are refined, the rest left as they were.
TEST(Refinement, MatchesThePerPixelCheckWhenTheBudgetRunsOut) {
  const Scene scene = make_town(1);
  const View view = town_view(160, 120);
  ShadowSettings settings;
  settings.texels = 64 * 64;
  settings.refine_ray_budget = 20000;
  const RayCaster caster(scene);
  const Light light = sun(view, 50, 10);
  const EyeFrame eye = trace_eye_frame(caster, view, light);
  const AlgorithmFrame a = render_algorithm("standard", scene, eye, settings);
  ASSERT_FALSE(a.refinement_complete) << "the budget did not run out: raise the texel count";
  expect_same_refinement(scene, caster, view, light, "standard", settings);
}

}  // namespace
}  // namespace logpsm
