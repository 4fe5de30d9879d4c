#include "logpsm/render/frame.h"

#include "logpsm/render/refine.h"
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/memory_model.h"
#pragma GCC diagnostic pop

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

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

ShadowPlan plan_frame(const std::string& algorithm, const Scene& scene, const EyeFrame& eye,
                      const ShadowSettings& settings) {
  PlanInputs in;
  in.view = eye.view;
  in.light = eye.light;
  in.scene_bounds = scene.bounds;
  in.texels_total = settings.texels;
  in.alpha = settings.alpha;
  in.clip_to_scene = settings.clip_to_scene;
  in.include_cos_theta = settings.include_cos_theta;
  if (eye.visible_pixels > 0) in.visible_depth_min = eye.visible_depth_min * (1 - 1e-6);
  in.fit = settings.fit;
  if (settings.fit == PlanFit::visible) {
    in.visible_points.reserve(eye.visible_pixels);
    for (size_t i = 0; i < eye.hits.pixel_count(); ++i)
      if (eye.hits.hit[i]) in.visible_points.push_back(eye.hits.position[i]);
  }
  if (settings.pseudo_near && eye.visible_pixels > 0) {
    // A small margin keeps the nearest visible surface inside the body despite rounding.
    in.pseudo_near = std::max(eye.view.near, eye.visible_depth_min * (1 - 1e-6));
    in.pseudo_far = std::min(eye.view.far, eye.visible_depth_max * (1 + 1e-6));
  }
  return build_plan(algorithm, in);
}

ShadowMaps rasterize_maps(const Scene& scene, const ShadowPlan& plan,
                          const hw::RasterConfig& raster_config, const MemoryModelConfig* memory,
                          bool defer_depth_replay, const std::vector<hw::PageTable>* pages) {
  ShadowMaps out;
  Stopwatch clock;
  for (size_t pi = 0; pi < plan.partitions.size(); ++pi) {
    const Partition& part = plan.partitions[pi];
    uint64_t culled = 0;
    const std::vector<hw::ClipTriangle> tris = transform_to_light(scene, part, &culled);
    out.triangles_culled.push_back(culled);
    out.triangles_sent.push_back(tris.size());
    out.seconds_transform += clock.lap();
    // The memory model reads the one rasterization's trace: nothing is drawn twice.
    hw::RasterOptions options;
    if (memory) {
      options.tracing = true;
      options.access_tile_size = memory->compression.tile_size;
    }
    if (pages) options.pages = (*pages)[pi];
    hw::ShadowMapRasterizer raster(raster_config, map_target(part), options);
    raster.draw(tris);
    out.maps.push_back(raster.depth());
    out.row_p.push_back(raster.row_p());
    out.partition_counters.push_back(raster.counters());
    out.raster_logarithmic.push_back(raster.rasterizes_logarithmically() ? 1 : 0);
    out.row_p_bits.push_back(raster.rasterizes_logarithmically() ? raster.p_fraction_bits() + 1
                                                                 : 0);
    out.seconds_raster += clock.lap();
    if (memory) {
      out.depth_replays.push_back(
          {*raster.trace(), hw::depth_replay_inputs(raster, raster_config)});
      out.memory_modelled = true;
      out.seconds_memory += clock.lap();  // the model's bookkeeping is not raster time
    }
  }
  if (memory && !defer_depth_replay) replay_depth_traffic(out, *memory);
  return out;
}

void replay_depth_traffic(ShadowMaps& maps, const MemoryModelConfig& memory) {
  Stopwatch clock;
  for (const ShadowMaps::DepthReplay& replay : maps.depth_replays) {
    const hw::DepthTrafficReport traffic =
        hw::simulate_depth_traffic(replay.trace, replay.inputs, memory.compression, memory.memory);
    maps.depth_traffic.add(traffic);
    maps.depth_dram_bytes += traffic.total_bytes();
    maps.partition_tile_accesses.push_back(traffic.tile_accesses);
    maps.partition_depth_dram_bytes.push_back(traffic.total_bytes());
  }
  maps.depth_replays.clear();
  maps.seconds_memory += clock.lap();
}

void pixel_metrics(const EyeFrame& eye, AlgorithmFrame& out, std::vector<PixelGeometry>* geometry) {
  const size_t n = eye.hits.pixel_count();
  out.m_a.assign(n, 0.f);
  out.m_d.assign(n, 0.f);
  out.persp_s.assign(n, 0.f);
  out.persp_t.assign(n, 0.f);
  out.persp_d.assign(n, 0.f);
  out.projection.assign(n, 0.f);
  out.light_cosine.assign(n, 0.f);
  out.shading_weight.assign(n, 0.f);
  out.depth_slope.assign(n, 0.0);
  out.pixel_class.assign(n, PixelClass::no_hit);
  out.partition.assign(n, -1.f);
  std::vector<uint8_t> degenerate(n, 0);
  if (geometry) geometry->assign(n, PixelGeometry{});
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& r) {
    const ImageProjection image(eye.view);
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (!eye.hits.hit[i]) continue;
      const Vec3& x = eye.hits.position[i];
      const Vec3& nrm = eye.hits.normal[i];
      const int pi = out.plan.select_partition(x, eye.hits.depth[i]);
      const Partition& part = out.plan.partitions[size_t(pi)];
      const Vec3 to_light = eye.light.to_light(x);
      // The map position, metrics and receiver plane share their products: one call.
      const LookupGeometry g = lookup_geometry(part, eye.view, image, x, nrm, to_light);
      const TexelMetrics& tm = g.metrics;
      if (geometry) (*geometry)[i] = {g.map, g.plane};
      out.m_a[i] = float(tm.m_a);
      out.m_d[i] = float(tm.m_d);
      out.persp_s[i] = float(tm.persp_s);
      out.persp_t[i] = float(tm.persp_t);
      out.persp_d[i] = float(tm.persp_d);
      out.projection[i] = float(tm.projection);
      out.partition[i] = float(pi);
      out.depth_slope[i] = tm.depth_slope;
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
      degenerate[i] = tm.degenerate;
      if (!faces_light(nrm, to_light))
        out.pixel_class[i] =
            cosine < -kFacingTolerance ? PixelClass::facing_away : PixelClass::edge_on;
    }
  });
  out.degenerate_pixels = 0;
  for (uint8_t d : degenerate) out.degenerate_pixels += d;
}

namespace {

// The texel a point falls in, or false outside the map. Visible points lie inside the body, so
// s and t are in [0,1] up to rounding; that is clamped.
bool lookup_texel(const MapPoint& mp, int width, int height, long& ti, long& tj) {
  constexpr double kEdgeSlack = 1e-9;
  const double s = mp.s < 0 && mp.s > -kEdgeSlack ? 0.0 : std::min(mp.s, 1.0 - 1e-16);
  const double t = mp.t < 0 && mp.t > -kEdgeSlack ? 0.0 : std::min(mp.t, 1.0 - 1e-16);
  ti = mp.s > 1 + kEdgeSlack ? width : long(std::floor(s * width));
  tj = mp.t > 1 + kEdgeSlack ? height : long(std::floor(t * height));
  return mp.in_front && ti >= 0 && tj >= 0 && ti < width && tj < height;
}
bool lookup_texel(const MapPoint& mp, const hw::DepthMap& map, long& ti, long& tj) {
  return lookup_texel(mp, map.width, map.height, ti, tj);
}

// The lookup's depth test of a point against texel (ti, tj): the receiver's plane evaluated at
// the texel's centre (its column centre and the row's p as the rasterizer placed it), minus the
// bias, against the stored depth (see ShadowSettings).
bool lit_at_texel(const Partition& part, const hw::DepthMap& map, const std::vector<double>& row_p,
                  const Vec3& x, const Vec3& nrm, const ReceiverPlane& rp, double point_z, long ti,
                  long tj, double depth_slope, const ShadowSettings& settings) {
  const double stored = double(map.at(int(ti), int(tj))) / double(map.max_value());
  const double bias = settings.bias_constant / double(map.max_value()) +
                      std::min(settings.bias_slope * depth_slope, settings.bias_slope_max);
  const double s_c = (double(ti) + 0.5) / map.width;
  const double p_c = row_p[size_t(tj)];
  // Edge-on receivers have no usable plane: compare the point's own depth instead. So do
  // receivers whose plane the texel centre's light ray never meets in front of the light
  // (parallel to it, or only behind the centre of projection): the plane's depth there is
  // not a depth of any receiver point, and extrapolating it (past 1, say) would compare
  // an unrelated occluder with nothing. That happens only in texels far larger than the
  // surface's extent towards the light, e.g. a 1 x 1 far-face map of a point light.
  Vec3 on_plane;
  const bool reaches = plane_point_at_map_position(part, x, nrm, s_c, p_c, on_plane);
  const double z_receiver = rp.valid && reaches ? rp.at(s_c, p_c) : point_z;
  return std::clamp(z_receiver, 0.0, 1.0) - bias <= stored;
}

}  // namespace

std::vector<hw::PageTable> mark_pages(const EyeFrame& eye, const AlgorithmFrame& frame,
                                      const std::vector<PixelGeometry>& geometry, int page_size) {
  std::vector<hw::PageTable> pages;
  for (const Partition& part : frame.plan.partitions)
    pages.push_back(hw::PageTable::for_map(part.res_s, part.res_t, page_size));
  for (size_t i = 0; i < eye.hits.pixel_count(); ++i) {
    // The pixels shadow_lookup reads a texel for, and that texel.
    const PixelClass c = frame.pixel_class[i];
    if (c == PixelClass::no_hit || c == PixelClass::facing_away || c == PixelClass::edge_on)
      continue;
    const size_t pi = size_t(frame.partition[i]);
    const Partition& part = frame.plan.partitions[pi];
    long ti = 0, tj = 0;
    if (lookup_texel(geometry[i].map, part.res_s, part.res_t, ti, tj))
      pages[pi].mark_texel(int(ti), int(tj));
  }
  return pages;
}

std::vector<uint8_t> shadow_lookup(const EyeFrame& eye, const ShadowSettings& settings,
                                   const AlgorithmFrame& frame, const ShadowMaps& maps,
                                   std::vector<uint8_t>* outside,
                                   const std::vector<PixelGeometry>* geometry) {
  const size_t n = eye.hits.pixel_count();
  std::vector<uint8_t> lit(n, kNoHit);
  if (outside) outside->assign(n, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const PixelClass c = frame.pixel_class[i];
      if (c == PixelClass::no_hit) continue;
      if (c == PixelClass::facing_away || c == PixelClass::edge_on) {
        lit[i] = kShadowed;  // faces away from the light: unlit whatever the map says
        continue;
      }
      const Vec3& x = eye.hits.position[i];
      const Vec3& nrm = eye.hits.normal[i];
      const size_t pi = size_t(frame.partition[i]);
      const Partition& part = frame.plan.partitions[pi];
      const hw::DepthMap& map = maps.maps[pi];
      const MapPoint mp = geometry ? (*geometry)[i].map : part.map(x);
      long ti = 0, tj = 0;
      if (!lookup_texel(mp, map, ti, tj)) {
        lit[i] = kLit;  // no map covers it: nothing can shadow it in this model
        if (outside) (*outside)[i] = 1;
        continue;
      }
      const ReceiverPlane rp = geometry ? (*geometry)[i].plane : receiver_plane(part, x, nrm);
      lit[i] = lit_at_texel(part, map, maps.row_p[pi], x, nrm, rp, mp.z, ti, tj,
                            frame.depth_slope[i], settings)
                   ? kLit
                   : kShadowed;
    }
  });
  return lit;
}

HwErrorStats hardware_error(const EyeFrame& eye, const ShadowSettings& settings,
                            const AlgorithmFrame& frame, const ShadowMaps& reference,
                            const std::vector<uint8_t>& reference_lit) {
  HwErrorStats out;
  for (size_t i = 0; i < frame.lit.size(); ++i) {
    if (frame.lit[i] == kNoHit) continue;
    ++out.pixels;
    if (frame.lit[i] == reference_lit[i]) continue;
    ++out.differing;
    if (frame.edge_distance.empty() || frame.edge_distance[i] <= settings.edge_radius)
      ++out.near_edge;
    else
      ++out.away_from_edge;
    // Beyond one texel: the reference map gives its answer at every texel within one of the
    // looked-up one, so no shift of the sampling position by up to a texel explains the
    // hardware's other answer.
    const Vec3& x = eye.hits.position[i];
    const size_t pi = size_t(frame.partition[i]);
    const Partition& part = frame.plan.partitions[pi];
    const hw::DepthMap& map = reference.maps[pi];
    const bool kept = !frame.geometry.empty();
    const MapPoint mp = kept ? frame.geometry[i].map : part.map(x);
    long ti = 0, tj = 0;
    if (!lookup_texel(mp, map, ti, tj)) continue;
    const ReceiverPlane rp =
        kept ? frame.geometry[i].plane : receiver_plane(part, x, eye.hits.normal[i]);
    bool same = true;
    for (long dj = -1; dj <= 1 && same; ++dj)
      for (long di = -1; di <= 1 && same; ++di) {
        const long a = ti + di, b = tj + dj;
        if (a < 0 || b < 0 || a >= map.width || b >= map.height) continue;
        const bool lit = lit_at_texel(part, map, reference.row_p[pi], x, eye.hits.normal[i], rp,
                                      mp.z, a, b, frame.depth_slope[i], settings);
        same = (lit ? kLit : kShadowed) == reference_lit[i];
      }
    if (same) ++out.beyond_one_texel;
  }
  return out;
}

hw::RasterConfig reference_raster_config(const hw::RasterConfig& run) {
  hw::RasterConfig r = run;
  r.exp.mode = hw::ExpMode::exact;
  r.depth_bits = 32;
  r.subtexel_bits = 16;
  r.p_fraction_bits = 0;  // derived from the 16 sub-texel bits and the row spacing
  // Only its maps are read: the functional traversal gives the same maps, bit for bit, faster.
  r.count_events = false;
  // Dense: the comparison reads only the run's looked-up texels, which a sparse map holds.
  r.page_size = 0;
  return r;
}

bool is_reference_raster_config(const hw::RasterConfig& r) {
  const hw::RasterConfig ref = reference_raster_config(r);
  return r.exp.mode == ref.exp.mode && r.depth_bits == ref.depth_bits &&
         r.subtexel_bits == ref.subtexel_bits && r.p_fraction_bits == ref.p_fraction_bits;
}

uint64_t lookup_dram_bytes(const EyeFrame& eye, const AlgorithmFrame& frame,
                           const hw::MemoryConfig& memory) {
  std::vector<int> widths;
  for (const Partition& part : frame.plan.partitions) widths.push_back(part.res_s);
  hw::TextureCacheModel cache(memory, widths);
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
  return cache.report().dram_bytes;
}

void compare_with_truth(const EyeFrame& eye, const ShadowSettings& settings, AlgorithmFrame& out) {
  out.edge_distance = eye.edge_distance;
  refine_mismatches(eye, settings, out);
  out.mismatch = classify_mismatch(eye.truth, out.lit, out.edge_distance, settings.edge_radius,
                                   out.within_texel, &out.mismatch_class);
  out.weighted =
      shading_weighted_mismatch(eye.truth, out.lit, out.shading_weight, out.light_cosine);
}

void frame_statistics(AlgorithmFrame& out) {
  std::vector<uint8_t> selected(out.plan.partitions.size(), 0);
  for (size_t i = 0; i < out.partition.size(); ++i)
    if (out.pixel_class[i] != PixelClass::no_hit && out.partition[i] >= 0)
      selected[size_t(out.partition[i])] = 1;
  out.texels_selected = 0;
  for (size_t p = 0; p < selected.size(); ++p)
    if (selected[p])
      out.texels_selected +=
          uint64_t(out.plan.partitions[p].res_s) * uint64_t(out.plan.partitions[p].res_t);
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
}

AlgorithmFrame render_algorithm(const std::string& algorithm, const Scene& scene,
                                const EyeFrame& eye, const ShadowSettings& settings,
                                const MemoryModelConfig* memory, bool keep_geometry) {
  AlgorithmFrame out;
  Stopwatch clock;
  out.plan = plan_frame(algorithm, scene, eye, settings);
  out.seconds.plan = clock.lap();

  // A sparse map is marked first: the per-pixel metrics come from the plan alone, and they give
  // each visible pixel the texel its lookup will read.
  const bool sparse = settings.raster.page_size > 0;
  std::vector<PixelGeometry> geometry;
  std::vector<hw::PageTable> pages;
  if (sparse) {
    pixel_metrics(eye, out, &geometry);
    pages = mark_pages(eye, out, geometry, settings.raster.page_size);
    for (const hw::PageTable& p : pages) {
      out.partition_pages.push_back(p.pages());
      out.partition_pages_marked.push_back(p.marked_pages());
    }
    clock.lap();
  }
  ShadowMaps maps =
      rasterize_maps(scene, out.plan, settings.raster, memory, true, sparse ? &pages : nullptr);
  clock.lap();
  // The depth-traffic replay is serial and reads only the traces: it runs beside the lookup,
  // the texture-cache model and the comparison with truth, and its results go in at the end.
  ShadowMaps traffic;
  traffic.depth_replays = std::move(maps.depth_replays);
  tbb::task_group replaying;
  if (memory) replaying.run([&] { replay_depth_traffic(traffic, *memory); });
  out.seconds.transform = maps.seconds_transform;
  out.seconds.raster = maps.seconds_raster;
  out.triangles_culled = maps.triangles_culled;
  out.triangles_sent = maps.triangles_sent;
  out.partition_counters = maps.partition_counters;
  out.raster_logarithmic = maps.raster_logarithmic;
  out.row_p_bits = maps.row_p_bits;
  out.seconds.memory = maps.seconds_memory;
  out.counters = out.partition_counters.front();
  for (size_t i = 1; i < out.partition_counters.size(); ++i)
    out.counters.accumulate(out.partition_counters[i]);
  out.memory_modelled = maps.memory_modelled;

  if (!sparse) pixel_metrics(eye, out, &geometry);
  std::vector<uint8_t> outside;
  out.lit = shadow_lookup(eye, settings, out, maps, &outside, &geometry);
  for (size_t i = 0; i < outside.size(); ++i)
    if (outside[i]) {
      out.pixel_class[i] = PixelClass::outside_map;
      ++out.outside_map_pixels;
    }
  out.maps = std::move(maps.maps);
  out.row_p = std::move(maps.row_p);
  if (keep_geometry) out.geometry = std::move(geometry);
  out.seconds.lookup = clock.lap();
  if (memory) {
    // The texture cache's bookkeeping is not lookup time.
    out.lookup_dram_bytes = lookup_dram_bytes(eye, out, memory->memory);
    out.seconds.memory += clock.lap();
  }

  compare_with_truth(eye, settings, out);
  frame_statistics(out);
  out.seconds.metrics = clock.lap();
  replaying.wait();
  out.depth_dram_bytes = traffic.depth_dram_bytes;
  out.depth_traffic = traffic.depth_traffic;
  out.partition_tile_accesses = std::move(traffic.partition_tile_accesses);
  out.partition_depth_dram_bytes = std::move(traffic.partition_depth_dram_bytes);
  // The replay's own seconds (it overlapped the stages above; the wait is not counted).
  out.seconds.memory += traffic.seconds_memory;
  clock.lap();
  return out;
}

}  // namespace logpsm
