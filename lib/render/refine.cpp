#include "logpsm/render/refine.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace logpsm {

namespace {

constexpr size_t kProbes = 26;  // texel centre + 5x5 grid

long floor_div(long a, long b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// The image-space samples of one pixel: primary rays on a 1/4-pixel grid within `radius` of its
// centre, the centre itself left out. Every pixel's samples lie on one lattice, the image's
// 1/4-pixel grid through the pixel centres, so neighbouring pixels share most of theirs. The
// lattice is cut into cells of 4 x 4 points, one cell per pixel (cell (cx, cy) holds the points
// cx + bu / 4, cy + bv / 4, bit bu + 4 bv), and a pixel's samples are, in cells at fixed
// offsets from its own, fixed bit masks: its centre is bit 2 + 4 * 2 of its own cell.
struct SampleDisc {
  int lo = 0, cells = 0;  // cell offsets lo .. lo + cells - 1 on each axis
  size_t samples = 0;     // per pixel
  // Per cell offset (row-major over (oy, ox)): the pixel's samples in that cell, and each
  // sample's distance from the pixel centre in pixels.
  std::vector<uint16_t> mask;
  std::vector<std::array<double, 16>> offset;

  explicit SampleDisc(double radius) {
    const int n = int(std::floor(radius * 4));
    lo = int(floor_div(2 - n, 4));
    cells = int(floor_div(2 + n, 4)) - lo + 1;
    mask.assign(size_t(cells) * size_t(cells), 0);
    offset.assign(mask.size(), {});
    for (int dy = -n; dy <= n; ++dy)
      for (int dx = -n; dx <= n; ++dx) {
        const double r = std::hypot(dx * 0.25, dy * 0.25);
        if (r > radius || r == 0) continue;
        // Lattice coordinate 4 x + 2 + dx: cell x + floor((2 + dx) / 4), bit (2 + dx) mod 4.
        const long ox = floor_div(2 + dx, 4), oy = floor_div(2 + dy, 4);
        const int bit = int(2 + dx - 4 * ox) + 4 * int(2 + dy - 4 * oy);
        const size_t c = size_t(oy - lo) * size_t(cells) + size_t(ox - lo);
        mask[c] |= uint16_t(1u << bit);
        offset[c][size_t(bit)] = r;
        ++samples;
      }
  }
};

// Lays entries out 4 wide, so that lit_by's 4 x 4-pixel packets are 16 consecutive entries
// (laid out in one row, each packet would fill only 4 of its 16 lanes). Padding entries have no
// hit. Every shadow ray is the same whatever shares its packet.
void lay_out_four_wide(EyeHits& h) {
  const size_t n = h.pixel_count(), padded = (n + 3) / 4 * 4;
  const double inf = std::numeric_limits<double>::infinity();
  h.hit.resize(padded, 0);
  h.position.resize(padded, Vec3(0));
  h.normal.resize(padded, Vec3(0));
  h.distance.resize(padded, inf);
  h.depth.resize(padded, inf);
  h.primitive.resize(padded, kNoPrimitive);
  h.width = 4;
  h.height = int(padded / 4);
}

// Image space: the edge distance of each pixel in `pixels` drops to the nearest sample whose
// truth differs from the pixel's. Each lattice point any of them needs is traced once.
void refine_edge_distance(const EyeFrame& eye, const SampleDisc& disc,
                          const std::vector<size_t>& pixels, std::vector<float>& edge_distance) {
  if (pixels.empty() || disc.samples == 0) return;
  const size_t w = size_t(eye.view.width);
  // The cells the pixels' samples fall in: their bounding box, widened by the disc's reach.
  long x0 = long(w), x1 = -1, y0 = long(eye.view.height), y1 = -1;
  for (size_t i : pixels) {
    x0 = std::min(x0, long(i % w)), x1 = std::max(x1, long(i % w));
    y0 = std::min(y0, long(i / w)), y1 = std::max(y1, long(i / w));
  }
  const long cx0 = x0 + disc.lo, cy0 = y0 + disc.lo;
  const size_t cw = size_t(x1 - x0 + disc.cells), ch = size_t(y1 - y0 + disc.cells);
  auto cell = [&](size_t pixel, int ox, int oy) {
    return size_t(long(pixel / w) - y0 + oy) * cw + size_t(long(pixel % w) - x0 + ox);
  };
  std::vector<uint16_t> wanted(cw * ch, 0);
  for (size_t i : pixels)
    for (int oy = 0; oy < disc.cells; ++oy)
      for (int ox = 0; ox < disc.cells; ++ox)
        wanted[cell(i, ox, oy)] |= disc.mask[size_t(oy) * size_t(disc.cells) + size_t(ox)];

  // One primary ray per wanted lattice point, cell by cell: a packet of 16 is one cell when the
  // cell is full, so packets stay coherent. Its image point is exactly the one the pixel's own
  // offset gives, (x + 0.5) + dx / 4: both are multiples of 1/4 well inside double precision.
  std::vector<glm::dvec2> points;
  for (size_t c = 0; c < wanted.size(); ++c)
    for (uint32_t m = wanted[c]; m != 0; m &= m - 1) {
      const int bit = std::countr_zero(m);
      points.push_back({double(cx0 + long(c % cw)) + (bit % 4) * 0.25,
                        double(cy0 + long(c / cw)) + (bit / 4) * 0.25});
    }
  EyeHits hits = eye.caster->trace_image_points(eye.view, points);
  lay_out_four_wide(hits);
  const std::vector<uint8_t> truth = eye.caster->lit_by(hits, eye.light);

  // The wanted masks become the lit ones; `shadowed` holds the others (no hit: neither).
  std::vector<uint16_t> shadowed(wanted.size(), 0);
  size_t k = 0;
  for (size_t c = 0; c < wanted.size(); ++c) {
    uint16_t lit = 0;
    for (uint32_t m = wanted[c]; m != 0; m &= m - 1, ++k) {
      const uint16_t bit = uint16_t(1u << std::countr_zero(m));
      if (truth[k] == kLit) lit |= bit;
      if (truth[k] == kShadowed) shadowed[c] |= bit;
    }
    wanted[c] = lit;
  }
  const std::vector<uint16_t>& lit = wanted;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels.size(), 256), [&](const auto& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      const size_t i = pixels[n];
      const std::vector<uint16_t>& differs = eye.truth[i] == kLit ? shadowed : lit;
      double best = edge_distance[i];
      for (int oy = 0; oy < disc.cells; ++oy)
        for (int ox = 0; ox < disc.cells; ++ox) {
          const size_t d = size_t(oy) * size_t(disc.cells) + size_t(ox);
          for (uint32_t m = differs[cell(i, ox, oy)] & disc.mask[d]; m != 0; m &= m - 1)
            best = std::min(best, disc.offset[d][size_t(std::countr_zero(m))]);
        }
      edge_distance[i] = float(best);
    }
  });
}

// Shadow-map space: the probe points of one pixel (see refine_mismatches), the texel centre
// first. The texel probes are surface points for the truth's own lit_by, so that a probe's
// shadow ray is built exactly as the pixel's truth was (offset origin, aimed at a point light
// from that origin, the same tfar and facing test): any difference between probe and pixel is
// then a change of visibility, not of how the ray was cast.
class TexelProbes {
 public:
  TexelProbes(const EyeFrame& eye, const AlgorithmFrame& out) : eye_(eye), out_(out) {}

  // Probe 0 is the receiver-plane point at the centre of the texel the map was sampled at (its
  // column centre and the row's p as the rasterizer tested it, so the map's answer is the
  // visibility of that point's light ray, up to vertex snapping and depth rounding); probes
  // 1..25 a 5x5 grid over -1..1 texel in s and t around the pixel's point. Each is found
  // exactly on the plane (plane_point_at_map_position), not by a linear step.
  void add(size_t i, size_t first, size_t count, EyeHits& probes, size_t at) const {
    const Vec3& x = eye_.hits.position[i];
    const Vec3& nrm = eye_.hits.normal[i];
    const size_t pi = size_t(out_.partition[i]);
    const Partition& part = out_.plan.partitions[pi];
    const MapPoint mp = part.map(x);
    auto put = [&](double s, double p) {
      Vec3 q = x;
      if (!plane_point_at_map_position(part, x, nrm, s, p, q)) q = x;
      probes.hit[at] = 1;
      probes.position[at] = q;
      probes.normal[at] = nrm;
      probes.primitive[at] = eye_.hits.primitive[i];
      ++at;
    };
    for (size_t k = first; k < first + count; ++k) {
      if (k == 0) {
        // The texel the lookup read, clamped in double first: a pixel looked up outside every
        // map (counted as outside_map_pixels) can have a huge or NaN map position.
        auto texel = [](double u, int n) {
          const double f = std::floor(u * n);
          return f >= 0 ? long(std::min(f, n - 1.0)) : 0L;
        };
        const long ti = texel(mp.s, part.res_s), tj = texel(mp.t, part.res_t);
        put((double(ti) + 0.5) / part.res_s, out_.row_p[pi][size_t(tj)]);
      } else {
        const int a = int(k - 1) / 5 - 2, b = int(k - 1) % 5 - 2;
        put(mp.s + 0.5 * a / part.res_s, part.warp.p_of_t(mp.t + 0.5 * b / part.res_t));
      }
    }
  }

  // Whether any of probes first .. first + count - 1 of each pixel in `pixels` differs from
  // the pixel's truth.
  std::vector<uint8_t> any_differs(const std::vector<size_t>& pixels, size_t first,
                                   size_t count) const {
    if (pixels.empty()) return {};
    EyeHits probes;
    probes.width = int(pixels.size() * count);
    probes.height = 1;
    probes.eye = eye_.view.eye;
    const size_t n = pixels.size() * count;
    probes.hit.assign(n, 0);
    probes.position.resize(n);
    probes.normal.resize(n);
    probes.primitive.resize(n);
    probes.distance.assign(n, 0.0);  // lit_by reads neither distance nor depth
    probes.depth.assign(n, 0.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels.size(), 64), [&](const auto& r) {
      for (size_t p = r.begin(); p != r.end(); ++p) add(pixels[p], first, count, probes, p * count);
    });
    lay_out_four_wide(probes);
    const std::vector<uint8_t> lit = eye_.caster->lit_by(probes, eye_.light);
    std::vector<uint8_t> differs(pixels.size(), 0);
    for (size_t p = 0; p < pixels.size(); ++p)
      for (size_t k = p * count; k < (p + 1) * count && !differs[p]; ++k)
        differs[p] = lit[k] != eye_.truth[pixels[p]];
    return differs;
  }

 private:
  const EyeFrame& eye_;
  const AlgorithmFrame& out_;
};

}  // namespace

void refine_mismatches(const EyeFrame& eye, const ShadowSettings& settings, AlgorithmFrame& out) {
  out.within_texel.assign(eye.truth.size(), 1);
  if (!eye.caster) return;
  const double radius = settings.edge_radius;
  const SampleDisc disc(radius);
  // Which pixels are refined: the mismatching ones in pixel order while every refined pixel's
  // samples and probes fit in the budget.
  std::vector<size_t> image_pixels, texel_pixels;
  uint64_t samples = 0;
  for (size_t i = 0; i < eye.truth.size(); ++i) {
    if (eye.truth[i] == kNoHit || eye.truth[i] == out.lit[i]) continue;
    if (samples + 512 > settings.refine_ray_budget) {
      out.refinement_complete = false;
      break;
    }
    ++out.refined_pixels;
    if (out.edge_distance[i] > radius) {
      image_pixels.push_back(i);
      samples += disc.samples;
    }
    texel_pixels.push_back(i);
    samples += kProbes;
  }
  out.refinement_rays = samples;

  refine_edge_distance(eye, disc, image_pixels, out.edge_distance);

  // A pixel's probes stop at the first that differs from its truth: almost always the texel
  // centre, so the other 25 are cast only for the pixels it leaves undecided.
  const TexelProbes probes(eye, out);
  const std::vector<uint8_t> centre = probes.any_differs(texel_pixels, 0, 1);
  std::vector<size_t> undecided;
  for (size_t n = 0; n < texel_pixels.size(); ++n)
    if (!centre[n]) undecided.push_back(texel_pixels[n]);
  const std::vector<uint8_t> grid = probes.any_differs(undecided, 1, kProbes - 1);
  for (size_t n = 0; n < undecided.size(); ++n) out.within_texel[undecided[n]] = grid[n];
}

}  // namespace logpsm
