#include "logpsm/io/colour_map.h"

#include <array>
#include <cmath>

namespace logpsm {

namespace {

struct Stop {
  double m;
  double r, g, b;
};

// See error_colour in the header for why these stops.
constexpr std::array<Stop, 5> kErrorStops{{
    {1.0, 0, 170, 0},
    {3.5, 235, 220, 0},
    {6.0, 255, 140, 0},
    {8.5, 220, 20, 0},
    {11.0, 110, 0, 0},
}};

uint8_t to_byte(double v) {
  return uint8_t(std::lround(std::fmin(255.0, std::fmax(0.0, v))));
}

Rgb8 to_rgb8(double r, double g, double b) {
  return {to_byte(r), to_byte(g), to_byte(b)};
}

}  // namespace

Rgb8 error_colour(double m) {
  if (std::isnan(m)) return kUndefinedColour;
  const Stop& first = kErrorStops.front();
  const Stop& last = kErrorStops.back();
  if (m <= first.m) return to_rgb8(first.r, first.g, first.b);
  if (m >= last.m) return to_rgb8(last.r, last.g, last.b);
  for (size_t i = 1; i < kErrorStops.size(); ++i) {
    const Stop& a = kErrorStops[i - 1];
    const Stop& b = kErrorStops[i];
    if (m <= b.m) {
      const double f = (m - a.m) / (b.m - a.m);
      return to_rgb8(a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b));
    }
  }
  return to_rgb8(last.r, last.g, last.b);  // unreachable: m < last.m was handled above
}

Rgb8 mask_colour(uint8_t mask) {
  switch (mask) {
    case kMaskLit:
      return {255, 255, 255};
    case kMaskShadowed:
      return {64, 64, 64};
    case kMaskNoHit:
      return {135, 206, 235};
    default:
      return kUndefinedColour;
  }
}

Rgb8 mismatch_colour(uint8_t truth, uint8_t shadow_map, bool near_true_edge) {
  const auto is_surface = [](uint8_t v) { return v == kMaskLit || v == kMaskShadowed; };
  if (truth == kMaskNoHit && shadow_map == kMaskNoHit) return {0, 0, 0};
  if (!is_surface(truth) || !is_surface(shadow_map)) return kUndefinedColour;
  if (truth == shadow_map) {
    return truth == kMaskLit ? Rgb8{150, 150, 150} : Rgb8{50, 50, 50};
  }
  if (shadow_map == kMaskLit) {  // false lit
    return near_true_edge ? Rgb8{255, 150, 150} : Rgb8{220, 0, 0};
  }
  return near_true_edge ? Rgb8{150, 180, 255} : Rgb8{30, 60, 230};  // false shadow
}

}  // namespace logpsm
