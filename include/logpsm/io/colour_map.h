#pragma once
// Fixed colour maps for PNG previews (docs/design.md sec. 7). Every input, including NaN and
// values outside the documented domain, maps to a defined colour; "undefined input" is always
// magenta (255, 0, 255), a colour no map below uses otherwise.
#include <cstdint>

namespace logpsm {

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

inline constexpr Rgb8 kUndefinedColour{255, 0, 255};

// The paper's error scale (Figs. 1 and 13): green means no aliasing (m <= 1), dark red m >= 11.
// The axis is linear in m, as the integer ticks 1..11 of Fig. 13 are, with evenly spaced stops
//   m = 1 green (0,170,0), 3.5 yellow (235,220,0), 6 orange (255,140,0), 8.5 red (220,20,0),
//   m = 11 dark red (110,0,0),
// interpolated linearly in sRGB between stops. Hue falls monotonically from green to red and,
// past red, the value falls to dark red, so larger m never looks "better". m < 1 (oversampling)
// and -inf are green, +inf is dark red, NaN is kUndefinedColour.
Rgb8 error_colour(double m);

// Values of a per-pixel lit/shadow mask as truth::RayCaster::lit_by and the lookup pass produce.
inline constexpr uint8_t kMaskShadowed = 0;
inline constexpr uint8_t kMaskLit = 1;
inline constexpr uint8_t kMaskNoHit = 255;

// Shadow mask preview: lit white, shadowed dark grey (64,64,64), no hit (sky) sky blue
// (135,206,235), any other value kUndefinedColour.
Rgb8 mask_colour(uint8_t mask);

// Mismatch preview of a shadow-map result against truth, both mask values as above:
//   no surface in truth (and none in the shadow map): black;
//   match: the lit mask dimmed so that errors stand out: lit (150,150,150), shadowed (50,50,50);
//   false lit (map lit, truth shadowed, a light leak): red (220,0,0);
//   false shadow (map shadowed, truth lit, e.g. acne): blue (30,60,230);
//   a mismatch within k pixels of a true shadow edge (aliasing rather than bias) gets a lighter
//   tint of its colour: false lit (255,150,150), false shadow (150,180,255);
//   anything else (a value outside {0, 1, 255}, a surface in only one of the two): magenta.
Rgb8 mismatch_colour(uint8_t truth, uint8_t shadow_map, bool near_true_edge);

}  // namespace logpsm
