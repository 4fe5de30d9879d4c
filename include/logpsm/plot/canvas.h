#pragma once
// A plot as a list of drawing primitives in the SVG's user units (pixels of a width x height
// viewBox, y down), and its SVG text. The primitives are the few the report's plots need: lines,
// polylines, filled circles, rectangles, filled polygons (with an opacity: the bands of a plot)
// and text with an anchor, a size, a colour and an optional quarter turn. The same canvas goes to
// the SVG writer here and to the rasterizer (plot/raster.h), so the SVG and the PNG of a plot
// cannot disagree about what is drawn.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace logpsm::plot {

struct Colour {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Colour&, const Colour&) = default;
};
// From 0xRRGGBB, the way the palettes are written.
constexpr Colour rgb(uint32_t hex) {
  return {uint8_t(hex >> 16), uint8_t(hex >> 8), uint8_t(hex)};
}
inline constexpr Colour kBlack = rgb(0x000000), kWhite = rgb(0xffffff);

struct Point {
  double x = 0, y = 0;
};

// A straight stroke with butt ends (SVG's default line cap).
struct Line {
  Point a, b;
  Colour colour = kBlack;
  double width = 1;
};

// Connected strokes (a data series); joins and ends are drawn round in the PNG (SVG default:
// miter joins, butt ends; the difference is within half the stroke width).
struct Polyline {
  std::vector<Point> points;
  Colour colour = kBlack;
  double width = 1;
};

struct Circle {
  Point centre;
  double radius = 1;
  Colour fill = kBlack;
};

// Axis-aligned; filled, stroked (centred on the edges, like SVG), or both.
struct Rect {
  double x = 0, y = 0, width = 0, height = 0;
  std::optional<Colour> fill, stroke;
  double stroke_width = 1;
};

// A filled simple polygon (edges may touch but not cross), painted with `opacity` in [0, 1] (SVG
// fill-opacity): a translucent band between two curves of a plot.
struct Polygon {
  std::vector<Point> points;
  Colour fill = kBlack;
  double opacity = 1;
};

enum class Anchor { start, middle, end };  // SVG text-anchor

// `at` is the anchor point on the baseline. `vertical` turns the text a quarter turn
// counter-clockwise about `at` (SVG rotate(-90)), reading upwards: the y-axis label.
struct Text {
  Point at;
  std::string text;
  double size = 12;  // font size in user units
  Anchor anchor = Anchor::start;
  Colour colour = kBlack;
  bool vertical = false;
};

using Shape = std::variant<Line, Polyline, Circle, Rect, Text, Polygon>;

struct PlotCanvas {
  int width = 0, height = 0;  // the viewBox, in user units
  Colour background = kWhite;
  std::vector<Shape> shapes;  // painted in order, later ones on top

  void add(Shape s) { shapes.push_back(std::move(s)); }
};

// Throws std::invalid_argument naming the shape (its index and kind) if the canvas size is not
// in 1..16384 or a coordinate, size or width is not finite (or negative where it must not be): a
// plot builder that let a NaN through is a bug, and no writer should paint or print it.
void check_canvas(const PlotCanvas& canvas);

struct SvgOptions {
  bool xml_prolog = false;  // "<?xml ...?>" first: for a standalone file, not for inline HTML
};

// The SVG document: width/height and a viewBox of the canvas size, sans-serif 12 as the default
// font, the background as a full-size rect, then one element per shape. Numbers are printed with
// at most two decimals. Calls check_canvas.
std::string to_svg(const PlotCanvas& canvas, const SvgOptions& options = {});

// Escapes &, <, >, " for SVG/XML text and attributes.
std::string xml_escape(const std::string& s);

}  // namespace logpsm::plot
