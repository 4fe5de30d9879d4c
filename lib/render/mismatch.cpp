#include "render/mismatch.h"

#include <algorithm>
#include <stdexcept>

namespace logpsm {

std::vector<uint8_t> near_shadow_edge(std::span<const uint8_t> truth, int width, int height,
                                      int radius) {
  if (truth.size() != size_t(width) * size_t(height))
    throw std::invalid_argument("near_shadow_edge: buffer size does not match the image");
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
  // Dilate by `radius` (separable max filter: a square of side 2 radius + 1).
  std::vector<uint8_t> tmp(edge.size(), 0), out(edge.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t m = 0;
      for (int d = std::max(0, x - radius); d <= std::min(width - 1, x + radius) && !m; ++d)
        m = edge[size_t(y) * width + d];
      tmp[size_t(y) * width + x] = m;
    }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t m = 0;
      for (int d = std::max(0, y - radius); d <= std::min(height - 1, y + radius) && !m; ++d)
        m = tmp[size_t(d) * width + x];
      out[size_t(y) * width + x] = m;
    }
  return out;
}

MismatchStats classify_mismatch(std::span<const uint8_t> truth, std::span<const uint8_t> shadow_map,
                                std::span<const uint8_t> near_edge,
                                std::vector<MismatchClass>* per_pixel) {
  if (truth.size() != shadow_map.size() || truth.size() != near_edge.size())
    throw std::invalid_argument("classify_mismatch: buffer sizes differ");
  MismatchStats s;
  if (per_pixel) per_pixel->assign(truth.size(), MismatchClass::none);
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kVisNoHit) continue;
    ++s.pixels;
    if (truth[i] == shadow_map[i]) continue;
    const bool near = near_edge[i] != 0;
    const bool false_lit = shadow_map[i] == kVisLit;
    (false_lit ? s.false_lit : s.false_shadow)++;
    (near ? s.near_edge : s.away_from_edge)++;
    if (!near) (false_lit ? s.false_lit_away : s.false_shadow_away)++;
    if (per_pixel)
      (*per_pixel)[i] = false_lit ? (near ? MismatchClass::false_lit_near_edge
                                          : MismatchClass::false_lit_away)
                                  : (near ? MismatchClass::false_shadow_near_edge
                                          : MismatchClass::false_shadow_away);
  }
  return s;
}

}  // namespace logpsm
