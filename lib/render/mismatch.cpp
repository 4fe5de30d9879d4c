#include "logpsm/render/mismatch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace logpsm {

namespace {

std::vector<uint8_t> edge_pixels(std::span<const uint8_t> truth, int width, int height) {
  if (truth.size() != size_t(width) * size_t(height))
    throw std::invalid_argument("shadow edge: buffer size does not match the image");
  auto at = [&](int x, int y) { return truth[size_t(y) * width + x]; };
  std::vector<uint8_t> edge(truth.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const uint8_t v = at(x, y);
      if (v == kVisNoHit) continue;
      for (int dy = -1; dy <= 1 && !edge[size_t(y) * width + x]; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
          const uint8_t n = at(nx, ny);
          if (n != kVisNoHit && n != v) {
            edge[size_t(y) * width + x] = 1;
            break;
          }
        }
    }
  return edge;
}

// 1D squared distance transform of f (Felzenszwalb & Huttenlocher 2012, "Distance Transforms
// of Sampled Functions", Theory of Computing 8).
void distance_1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                 std::vector<double>& z) {
  const int n = int(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -1e300;
  z[1] = 1e300;
  for (int q = 1; q < n; ++q) {
    double s;
    while (true) {
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k]) {  // k == 0 and the new parabola dominates everywhere
      v[0] = q;
      z[0] = -1e300;
      z[1] = 1e300;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = 1e300;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = (q - v[k]) * double(q - v[k]) + f[v[k]];
  }
}

}  // namespace

std::vector<float> shadow_edge_distance(std::span<const uint8_t> truth, int width, int height) {
  const std::vector<uint8_t> edge = edge_pixels(truth, width, height);
  const double big = double(width + height) * double(width + height);
  std::vector<double> grid(edge.size());
  for (size_t i = 0; i < edge.size(); ++i) grid[i] = edge[i] ? 0.0 : big;
  const int n = std::max(width, height);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < width; ++x) {  // columns
    f.resize(height), d.resize(height);
    for (int y = 0; y < height; ++y) f[y] = grid[size_t(y) * width + x];
    distance_1d(f, d, v, z);
    for (int y = 0; y < height; ++y) grid[size_t(y) * width + x] = d[y];
  }
  for (int y = 0; y < height; ++y) {  // rows
    f.resize(width), d.resize(width);
    for (int x = 0; x < width; ++x) f[x] = grid[size_t(y) * width + x];
    distance_1d(f, d, v, z);
    for (int x = 0; x < width; ++x) grid[size_t(y) * width + x] = d[x];
  }
  std::vector<float> out(edge.size());
  const double cap = double(width + height);
  for (size_t i = 0; i < out.size(); ++i) out[i] = float(std::min(std::sqrt(grid[i]), cap));
  return out;
}

MismatchStats classify_mismatch(std::span<const uint8_t> truth, std::span<const uint8_t> shadow_map,
                                std::span<const float> edge_distance, double edge_radius,
                                std::span<const uint8_t> within_texel,
                                std::vector<MismatchClass>* per_pixel) {
  if (truth.size() != shadow_map.size() || truth.size() != edge_distance.size() ||
      (!within_texel.empty() && within_texel.size() != truth.size()))
    throw std::invalid_argument("classify_mismatch: buffer sizes differ");
  MismatchStats s;
  if (per_pixel) per_pixel->assign(truth.size(), MismatchClass::none);
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kVisNoHit) continue;
    ++s.pixels;
    if (truth[i] == shadow_map[i]) continue;
    const bool near = edge_distance[i] <= edge_radius;
    const bool false_lit = shadow_map[i] == kVisLit;
    (false_lit ? s.false_lit : s.false_shadow)++;
    (near ? s.near_edge : s.away_from_edge)++;
    if (!near) (false_lit ? s.false_lit_away : s.false_shadow_away)++;
    if (!within_texel.empty() && !within_texel[i]) ++s.beyond_one_texel;
    if (per_pixel)
      (*per_pixel)[i] =
          false_lit
              ? (near ? MismatchClass::false_lit_near_edge : MismatchClass::false_lit_away)
              : (near ? MismatchClass::false_shadow_near_edge : MismatchClass::false_shadow_away);
  }
  return s;
}

WeightedMismatch shading_weighted_mismatch(std::span<const uint8_t> truth,
                                           std::span<const uint8_t> shadow_map,
                                           std::span<const float> weight,
                                           std::span<const float> cosine) {
  WeightedMismatch out;
  double total = 0, mismatching = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kVisNoHit) continue;
    const bool mismatch = shadow_map[i] != kVisNoHit && shadow_map[i] != truth[i];
    const double w = std::max(0.0, double(weight[i]));
    total += w;
    if (mismatch) mismatching += w;
    if (cosine[i] > 0 && cosine[i] < kTerminatorBand) {
      ++out.terminator_pixels;
      out.terminator_mismatches += mismatch ? 1 : 0;
    }
  }
  out.fraction = total > 0 ? mismatching / total : 0.0;
  return out;
}

}  // namespace logpsm
