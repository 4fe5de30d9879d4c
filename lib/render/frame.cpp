#include "render/frame.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace logpsm {

static_assert(kVisLit == kLit && kVisShadowed == kShadowed && kVisNoHit == kNoHit,
              "render/mismatch.h and truth/ray_caster.h must agree on visibility values");

namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Statistics over the pixels `take` selects: no sentinel enters them.
template <class Take>
ErrorStats error_stats(const std::vector<float>& values, Take take) {
  std::vector<float> v;
  v.reserve(values.size());
  for (size_t i = 0; i < values.size(); ++i)
    if (take(i)) v.push_back(values[i]);
  ErrorStats s;
  if (v.empty()) return s;
  double sum = 0;
  for (float x : v) {
    sum += x;
    s.max = std::max(s.max, double(x));
  }
  s.mean = sum / double(v.size());
  const size_t k = std::min(v.size() - 1, size_t(std::ceil(0.95 * double(v.size()))) - 1);
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  s.p95 = v[k];
  return s;
}

// Refines the comparison with truth for mismatching pixels (see ShadowSettings):
//  1. image space: a pixel farther than edge_radius from a pixel-level edge gets primary rays on
//     a 1/4-pixel grid within edge_radius; its edge distance drops to the nearest sample whose
//     truth differs (shadows thinner than a pixel fall between pixel centres);
//  2. shadow-map space: shadow rays from points on the pixel's surface plane whose map position
//     is within one texel of the pixel's; if any differs from the pixel's truth, the mismatch is
//     within one texel of a true visibility change (aliasing), even where that change is hidden
//     from the eye (behind the occluder).
void refine_mismatches(const EyeFrame& eye, const ShadowSettings& settings, AlgorithmFrame& out) {
  constexpr size_t kProbes = 26;  // texel centre + 5x5 grid
  out.within_texel.assign(eye.truth.size(), 1);
  if (!eye.caster) return;
  const int w = eye.view.width;
  const double radius = settings.edge_radius;
  struct ImagePixel {
    size_t pixel, first, count;
  };
  std::vector<ImagePixel> image_pixels;
  std::vector<size_t> texel_pixels;
  std::vector<glm::dvec2> points;
  std::vector<double> offsets;
  // The texel probes are surface points for the truth's own lit_by, so that a probe's shadow ray
  // is built exactly as the pixel's truth was (offset origin, aimed at a point light from that
  // origin, the same tfar and facing test): any difference between probe and pixel is then a
  // change of visibility, not of how the ray was cast.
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
    // Probe points for the texel test: the receiver-plane point at the centre of the texel the
    // map was sampled at (its column centre and the row's p as the rasterizer tested it, so the
    // map's answer is the visibility of that point's light ray, up to vertex snapping and depth
    // rounding), then a 5x5 grid over -1..1 texel in s and t around the pixel's point. Each is
    // found exactly on the plane (plane_point_at_map_position), not by a linear step.
    const Vec3& x = eye.hits.position[i];
    const Vec3& nrm = eye.hits.normal[i];
    const size_t pi = size_t(out.partition[i]);
    const Partition& part = out.plan.partitions[pi];
    const std::vector<double>& row_p = out.row_p[pi];
    const MapPoint mp = part.map(x);
    // The texel the lookup read, clamped in double first: a pixel looked up outside every map
    // (counted as outside_map_pixels) can have a huge or NaN map position.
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
    add_probe((double(ti) + 0.5) / part.res_s, row_p[size_t(tj)]);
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

}  // namespace

EyeFrame trace_eye_frame(const RayCaster& caster, const View& view, const Light& light) {
  EyeFrame f;
  f.caster = &caster;
  f.view = view;
  f.light = light;
  Stopwatch clock;
  f.hits = caster.trace_primary(view);
  f.seconds.eye = clock.lap();
  f.truth = caster.lit_by(f.hits, light);
  f.edge_distance = shadow_edge_distance(f.truth, view.width, view.height);
  f.seconds.truth = clock.lap();
  f.visible_depth_min = std::numeric_limits<double>::infinity();
  f.visible_depth_max = 0;
  for (size_t i = 0; i < f.hits.pixel_count(); ++i) {
    if (!f.hits.hit[i]) continue;
    ++f.visible_pixels;
    f.visible_depth_min = std::min(f.visible_depth_min, f.hits.depth[i]);
    f.visible_depth_max = std::max(f.visible_depth_max, f.hits.depth[i]);
  }
  if (f.visible_pixels == 0) f.visible_depth_min = 0;
  return f;
}

hw::MapTarget map_target(const Partition& part) {
  hw::MapTarget t;
  t.width = part.res_s;
  t.height = part.res_t;
  if (part.logarithmic()) {
    t.warp.logarithmic = true;
    t.warp.c0 = part.warp.c0();
    t.warp.c1 = part.warp.c1();
  }
  return t;
}

std::vector<hw::ClipTriangle> transform_to_light(const Scene& scene, const Partition& part,
                                                 uint64_t* culled) {
  std::vector<hw::ClipVertex> verts(scene.positions.size());
  // Outcodes per vertex: bit 0 s < 0, 1 s > 1, 2 p < 0, 3 p > 1 (for w > 0), 4 w <= 0.
  std::vector<uint8_t> outcode(scene.positions.size());
  const Mat4& m = part.light_matrix;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, verts.size(), 4096), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Vec4 h = m * Vec4(Vec3(scene.positions[i]), 1.0);
      verts[i] = {h.x, h.y, h.z, h.w};
      uint8_t code = 0;
      if (!(h.w > 0)) {
        code = 16;
      } else {
        code |= h.x < 0 ? 1 : 0;
        code |= h.x > h.w ? 2 : 0;
        code |= h.y < 0 ? 4 : 0;
        code |= h.y > h.w ? 8 : 0;
      }
      outcode[i] = code;
    }
  });
  std::vector<hw::ClipTriangle> tris;
  tris.reserve(scene.triangles.size());
  uint64_t n_culled = 0;
  for (const glm::uvec3& t : scene.triangles) {
    // Culled when one outcode bit is set at all three vertices. A triangle with vertices both
    // behind (w <= 0) and beyond an edge is kept: its w > 0 part may still cross the map.
    if (outcode[t.x] & outcode[t.y] & outcode[t.z]) {
      ++n_culled;
      continue;
    }
    tris.push_back({{verts[t.x], verts[t.y], verts[t.z]}});
  }
  if (culled) *culled = n_culled;
  return tris;
}

std::vector<hw::ClipTriangle> vertex_warped(std::span<const hw::ClipTriangle> triangles,
                                            const LogWarp& warp) {
  constexpr double kNear = 1e-3;
  std::vector<hw::ClipTriangle> out;
  out.reserve(triangles.size());
  for (const hw::ClipTriangle& t : triangles) {
    hw::ClipVertex poly[4];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const hw::ClipVertex& a = t.v[k];
      const hw::ClipVertex& b = t.v[(k + 1) % 3];
      if (a.w >= kNear) poly[n++] = a;
      if ((a.w >= kNear) != (b.w >= kNear)) {
        const double f = (kNear - a.w) / (b.w - a.w);
        poly[n++] = {a.sh + f * (b.sh - a.sh), a.ph + f * (b.ph - a.ph), a.zh + f * (b.zh - a.zh),
                     kNear};
      }
    }
    for (int k = 0; k < n; ++k) {
      hw::ClipVertex& v = poly[k];
      v = {v.sh / v.w, warp.t_of_p(v.ph / v.w), v.zh / v.w, 1.0};
    }
    for (int k = 1; k + 1 < n; ++k) out.push_back({{poly[0], poly[k], poly[k + 1]}});
  }
  return out;
}

AlgorithmFrame render_algorithm(const std::string& algorithm, const Scene& scene,
                                const EyeFrame& eye, const ShadowSettings& settings) {
  AlgorithmFrame out;
  Stopwatch clock;

  PlanInputs in;
  in.view = eye.view;
  in.light = eye.light;
  in.scene_bounds = scene.bounds;
  in.texels_total = settings.texels;
  in.alpha = settings.alpha;
  in.clip_to_scene = settings.clip_to_scene;
  in.include_cos_theta = settings.include_cos_theta;
  if (eye.visible_pixels > 0) in.visible_depth_min = eye.visible_depth_min * (1 - 1e-6);
  if (settings.pseudo_near && eye.visible_pixels > 0) {
    // A small margin keeps the nearest visible surface inside the body despite rounding.
    in.pseudo_near = std::max(eye.view.near, eye.visible_depth_min * (1 - 1e-6));
    in.pseudo_far = std::min(eye.view.far, eye.visible_depth_max * (1 + 1e-6));
  }
  out.plan = build_plan(algorithm, in);
  out.seconds.plan = clock.lap();

  // Shadow-map generation, one map per partition.
  for (const Partition& part : out.plan.partitions) {
    uint64_t culled = 0;
    const std::vector<hw::ClipTriangle> tris = transform_to_light(scene, part, &culled);
    out.triangles_culled.push_back(culled);
    out.triangles_sent.push_back(tris.size());
    out.seconds.transform += clock.lap();
    hw::ShadowMapRasterizer raster(settings.raster, map_target(part));
    raster.clear();
    raster.draw(tris);
    out.maps.push_back(raster.depth());
    out.row_p.push_back(raster.row_p());
    out.partition_counters.push_back(raster.counters());
    out.raster_logarithmic.push_back(raster.rasterizes_logarithmically() ? 1 : 0);
    out.seconds.raster += clock.lap();
  }
  out.counters = out.partition_counters.front();
  for (size_t i = 1; i < out.partition_counters.size(); ++i)
    out.counters.accumulate(out.partition_counters[i]);

  // Lookup pass and per-pixel metrics.
  const size_t n = eye.hits.pixel_count();
  out.lit.assign(n, kNoHit);
  out.m_a.assign(n, 0.f);
  out.m_d.assign(n, 0.f);
  out.persp_s.assign(n, 0.f);
  out.persp_t.assign(n, 0.f);
  out.persp_d.assign(n, 0.f);
  out.projection.assign(n, 0.f);
  out.light_cosine.assign(n, 0.f);
  out.shading_weight.assign(n, 0.f);
  out.pixel_class.assign(n, PixelClass::no_hit);
  out.partition.assign(n, -1.f);
  std::vector<uint8_t> degenerate(n, 0), outside(n, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (!eye.hits.hit[i]) continue;
      const Vec3& x = eye.hits.position[i];
      const Vec3& nrm = eye.hits.normal[i];
      const int pi = out.plan.select_partition(x, eye.hits.depth[i]);
      const Partition& part = out.plan.partitions[size_t(pi)];
      const hw::DepthMap& map = out.maps[size_t(pi)];
      const Vec3 to_light = eye.light.to_light(x);
      const TexelMetrics tm = texel_metrics(part, eye.view, x, nrm, to_light);
      out.m_a[i] = float(tm.m_a);
      out.m_d[i] = float(tm.m_d);
      out.persp_s[i] = float(tm.persp_s);
      out.persp_t[i] = float(tm.persp_t);
      out.persp_d[i] = float(tm.persp_d);
      out.projection[i] = float(tm.projection);
      out.partition[i] = float(pi);
      degenerate[i] = tm.degenerate;
      const double cosine = glm::dot(nrm, to_light);
      out.light_cosine[i] = float(cosine);
      double falloff = 1.0;
      if (eye.light.kind == LightKind::point) {
        const Vec3 d = eye.light.position - x;
        // At least 1e-6 m away, so that the weight stays a finite float.
        falloff = 1.0 / std::max(glm::dot(d, d), 1e-12);
      }
      out.shading_weight[i] = float(std::max(0.0, cosine) * falloff);
      out.pixel_class[i] = tm.degenerate ? PixelClass::undefined : PixelClass::defined;
      if (!faces_light(nrm, to_light)) {
        out.pixel_class[i] =
            cosine < -kFacingTolerance ? PixelClass::facing_away : PixelClass::edge_on;
        out.lit[i] = kShadowed;  // faces away from the light: unlit whatever the map says
        continue;
      }
      const MapPoint mp = part.map(x);
      // Visible points lie inside the body, so s and t are in [0,1] up to rounding; clamp that.
      constexpr double kEdgeSlack = 1e-9;
      const double s = mp.s < 0 && mp.s > -kEdgeSlack ? 0.0 : std::min(mp.s, 1.0 - 1e-16);
      const double t = mp.t < 0 && mp.t > -kEdgeSlack ? 0.0 : std::min(mp.t, 1.0 - 1e-16);
      const long ti = mp.s > 1 + kEdgeSlack ? map.width : long(std::floor(s * map.width));
      const long tj = mp.t > 1 + kEdgeSlack ? map.height : long(std::floor(t * map.height));
      if (!mp.in_front || ti < 0 || tj < 0 || ti >= map.width || tj >= map.height) {
        outside[i] = 1;
        out.pixel_class[i] = PixelClass::outside_map;
        out.lit[i] = kLit;  // no map covers it: nothing can shadow it in this model
        continue;
      }
      const double stored = double(map.at(int(ti), int(tj))) / double(map.max_value());
      const double bias = settings.bias_constant / double(map.max_value()) +
                          std::min(settings.bias_slope * tm.depth_slope, settings.bias_slope_max);
      const ReceiverPlane rp = receiver_plane(part, x, nrm);
      const double s_c = (double(ti) + 0.5) / map.width;
      const double p_c = out.row_p[size_t(pi)][size_t(tj)];
      // Edge-on receivers have no usable plane: compare the point's own depth instead. So do
      // receivers whose plane the texel centre's light ray never meets in front of the light
      // (parallel to it, or only behind the centre of projection): the plane's depth there is
      // not a depth of any receiver point, and extrapolating it (past 1, say) would compare
      // an unrelated occluder with nothing. That happens only in texels far larger than the
      // surface's extent towards the light, e.g. a 1 x 1 far-face map of a point light.
      Vec3 on_plane;
      const bool reaches = plane_point_at_map_position(part, x, nrm, s_c, p_c, on_plane);
      const double z_receiver = rp.valid && reaches ? rp.at(s_c, p_c) : mp.z;
      out.lit[i] = (std::clamp(z_receiver, 0.0, 1.0) - bias <= stored) ? kLit : kShadowed;
    }
  });
  for (size_t i = 0; i < n; ++i) {
    out.degenerate_pixels += degenerate[i];
    out.outside_map_pixels += outside[i];
  }
  out.seconds.lookup = clock.lap();

  out.edge_distance = eye.edge_distance;
  refine_mismatches(eye, settings, out);
  out.mismatch = classify_mismatch(eye.truth, out.lit, out.edge_distance, settings.edge_radius,
                                   out.within_texel, &out.mismatch_class);
  out.weighted =
      shading_weighted_mismatch(eye.truth, out.lit, out.shading_weight, out.light_cosine);
  for (PixelClass c : out.pixel_class) {
    out.excluded.edge_on += c == PixelClass::edge_on;
    out.excluded.facing_away += c == PixelClass::facing_away;
    out.excluded.outside_map += c == PixelClass::outside_map;
    out.excluded.undefined += c == PixelClass::undefined;
  }
  const auto defined = [&](size_t i) { return out.pixel_class[i] == PixelClass::defined; };
  // The perspective part does not depend on the surface's orientation (it is measured on the
  // half-vector's plane), so it is defined at every visible pixel inside a map, edge-on and
  // facing away included: its statistics do not change population as a wall turns through the
  // light's plane.
  const auto in_map = [&](size_t i) {
    const PixelClass c = out.pixel_class[i];
    return c != PixelClass::no_hit && c != PixelClass::outside_map &&
           out.persp_d[i] < float(kMaxTexelMetric);
  };
  out.m_a_stats = error_stats(out.m_a, defined);
  out.m_d_stats = error_stats(out.m_d, defined);
  out.persp_d_stats = error_stats(out.persp_d, in_map);
  out.projection_stats = error_stats(out.projection, defined);
  out.seconds.metrics = clock.lap();
  return out;
}

}  // namespace logpsm
