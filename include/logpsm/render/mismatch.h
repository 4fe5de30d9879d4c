#pragma once
// Shadow-map answer against ray-traced truth, per pixel (docs/design.md sec. 6).
#include <cstdint>
#include <span>
#include <vector>

namespace logpsm {

// Per-pixel visibility: kLit, kShadowed, or kNoHit (the pixel sees no geometry).
inline constexpr uint8_t kVisShadowed = 0;
inline constexpr uint8_t kVisLit = 1;
inline constexpr uint8_t kVisNoHit = 255;

enum class MismatchClass : uint8_t {
  none = 0,
  false_lit_near_edge = 1,
  false_lit_away = 2,
  false_shadow_near_edge = 3,
  false_shadow_away = 4,
};

struct MismatchStats {
  uint64_t pixels = 0;  // pixels that see geometry
  uint64_t false_lit = 0, false_shadow = 0;
  uint64_t near_edge = 0, away_from_edge = 0;  // of all mismatches (edge radius, e.g. 2 px)
  uint64_t false_lit_away = 0, false_shadow_away = 0;
  // Mismatches with no change of true visibility within one texel of the point in the shadow
  // map (probed on the receiver's plane, frame.cpp): aliasing cannot explain them, so they are
  // bias errors (acne, light leaks) or bugs. Only counted when the probe ran.
  uint64_t beyond_one_texel = 0;
  double fraction() const {
    return pixels ? double(false_lit + false_shadow) / double(pixels) : 0.0;
  }
};

// Euclidean distance in pixels from each pixel to the nearest true-shadow-edge pixel: a pixel
// with geometry whose truth differs from one of its 8 neighbours' (both with geometry). Capped at
// width + height when there is no edge. Exact (Felzenszwalb and Huttenlocher's two-pass squared
// distance transform). Shadows thinner than a pixel can fall between pixel centres, so this is an
// upper bound on the distance to the continuous edge; frame.cpp refines it by supersampling.
std::vector<float> shadow_edge_distance(std::span<const uint8_t> truth, int width, int height);

// Mismatches against truth: near an edge when edge_distance <= edge_radius; beyond one texel when
// within_texel[i] == 0 (within_texel may be empty: then nothing is beyond).
MismatchStats classify_mismatch(std::span<const uint8_t> truth, std::span<const uint8_t> shadow_map,
                                std::span<const float> edge_distance, double edge_radius,
                                std::span<const uint8_t> within_texel,
                                std::vector<MismatchClass>* per_pixel);

// The shadow error weighted by what a viewer sees (docs/outputs.md, "Shading-weighted
// mismatch"): each mismatching pixel counts with its weight (its n . l clamped at 0, times a
// point light's 1/d^2 falloff), normalised by the same weight summed over every pixel that sees
// geometry. A mismatch on a wall lit at grazing incidence, whose radiance is a tiny fraction of
// a lit floor's, counts as that fraction of a pixel. Pixels with 0 < n . l < kTerminatorBand
// (the light within 2.9 degrees of the surface's plane) are the terminator band, counted apart.
inline constexpr double kTerminatorBand = 0.05;
struct WeightedMismatch {
  double fraction = 0;                 // sum of mismatching weights / sum of all weights
  uint64_t terminator_pixels = 0;      // visible pixels in the terminator band
  uint64_t terminator_mismatches = 0;  // of them, mismatching
};
// weight[i] >= 0 per pixel; cosine[i] the pixel's n . l (for the terminator band). Pixels whose
// truth is kNoHit are left out.
WeightedMismatch shading_weighted_mismatch(std::span<const uint8_t> truth,
                                           std::span<const uint8_t> shadow_map,
                                           std::span<const float> weight,
                                           std::span<const float> cosine);

}  // namespace logpsm
