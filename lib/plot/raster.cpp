#include "logpsm/plot/raster.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/io/png.h"

// Header-only, every function static (stb_easy_font v1.1); Debian installs it under stb/.
#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace logpsm::plot {

namespace {

// The capital height of a sans-serif face as a fraction of the font size (DejaVu Sans 0.73,
// Helvetica 0.72: the fonts' OS/2 sCapHeight over unitsPerEm), so that the PNG's text is about
// as tall as a browser draws the SVG's.
constexpr double kCapHeightEm = 0.72;
// stb_easy_font's capital letters are 7 units tall, from the print origin (y = 0) down to the
// baseline (y = 7); descenders reach 9 (measured on its quads for "H" and "g").
constexpr int kFontCap = 7;

// The length of [s - 1/2, s + 1/2] (a one-pixel box at distance s >= 0) inside [-h, h].
double overlap_centered(double s, double h) {
  return std::max(0.0, std::min(s + 0.5, h) - std::max(s - 0.5, -h));
}

// The length of [p, p + 1] inside [a, b].
double overlap_span(double p, double a, double b) {
  return std::max(0.0, std::min(p + 1, b) - std::max(p, a));
}

// One shape's coverage over its (clipped) bounding box, merged with max.
struct Mask {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels [x0, x1) x [y0, y1)
  std::vector<float> c;

  Mask(double bx0, double by0, double bx1, double by1, int w, int h) {
    x0 = int(std::clamp(std::floor(bx0) - 1, 0.0, double(w)));
    y0 = int(std::clamp(std::floor(by0) - 1, 0.0, double(h)));
    x1 = int(std::clamp(std::ceil(bx1) + 1, 0.0, double(w)));
    y1 = int(std::clamp(std::ceil(by1) + 1, 0.0, double(h)));
    if (x1 < x0) x1 = x0;
    if (y1 < y0) y1 = y0;
    c.assign(size_t(x1 - x0) * size_t(y1 - y0), 0.f);
  }
  // Calls f(x, y) -> coverage for every pixel of the box (clipped to the mask).
  template <class F>
  void cover(double bx0, double by0, double bx1, double by1, F f) {
    const auto clip = [](double v, int lo, int hi) {
      return int(std::clamp(v, double(lo), double(hi)));
    };
    const int xa = clip(std::floor(bx0), x0, x1), xb = clip(std::ceil(bx1), x0, x1),
              ya = clip(std::floor(by0), y0, y1), yb = clip(std::ceil(by1), y0, y1);
    for (int y = ya; y < yb; ++y)
      for (int x = xa; x < xb; ++x) {
        float& m = c[size_t(y - y0) * size_t(x1 - x0) + size_t(x - x0)];
        m = std::max(m, float(std::min(1.0, f(x, y))));
      }
  }
};

class Raster {
 public:
  Raster(int w, int h, Colour background) : w_(w), h_(h), px_(size_t(w) * size_t(h) * 3) {
    for (size_t i = 0; i < px_.size(); i += 3) {
      px_[i] = background.r;
      px_[i + 1] = background.g;
      px_[i + 2] = background.b;
    }
  }
  int width() const { return w_; }
  int height() const { return h_; }
  Mask mask(double bx0, double by0, double bx1, double by1) const {
    return Mask(bx0, by0, bx1, by1, w_, h_);
  }
  void paint(const Mask& m, Colour colour) {
    const float rgb[3] = {float(colour.r), float(colour.g), float(colour.b)};
    for (int y = m.y0; y < m.y1; ++y)
      for (int x = m.x0; x < m.x1; ++x) {
        const float a = m.c[size_t(y - m.y0) * size_t(m.x1 - m.x0) + size_t(x - m.x0)];
        if (a <= 0) continue;
        float* p = &px_[(size_t(y) * size_t(w_) + size_t(x)) * 3];
        for (int k = 0; k < 3; ++k) p[k] += (rgb[k] - p[k]) * a;
      }
  }
  RgbImage image() const {
    RgbImage out{w_, h_, std::vector<uint8_t>(px_.size())};
    for (size_t i = 0; i < px_.size(); ++i)
      out.rgb[i] = uint8_t(std::clamp(std::lround(px_[i]), 0L, 255L));
    return out;
  }

 private:
  int w_, h_;
  std::vector<float> px_;  // 0..255 per channel
};

// The area of each pixel inside [ax, bx] x [ay, by].
void cover_rect(Mask& m, double ax, double ay, double bx, double by) {
  if (bx <= ax || by <= ay) return;
  m.cover(ax, ay, bx, by,
          [&](int x, int y) { return overlap_span(x, ax, bx) * overlap_span(y, ay, by); });
}

// A stroke of width w from a to b. Butt ends: the box overlap across times the one along the
// segment; round ends: the overlap at the distance to the segment (a capsule).
void cover_segment(Mask& m, Point a, Point b, double w, bool round_ends) {
  const double h = w / 2, dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
  if (w <= 0 || (len < 1e-9 && !round_ends)) return;
  const double ux = len > 0 ? dx / len : 1, uy = len > 0 ? dy / len : 0;
  m.cover(std::min(a.x, b.x) - h - 1, std::min(a.y, b.y) - h - 1, std::max(a.x, b.x) + h + 1,
          std::max(a.y, b.y) + h + 1, [&](int x, int y) {
            const double px = x + 0.5 - a.x, py = y + 0.5 - a.y;
            const double t = px * ux + py * uy, s = std::fabs(px * uy - py * ux);
            if (!round_ends)
              return overlap_centered(s, h) *
                     std::max(0.0, std::min(t + 0.5, len) - std::max(t - 0.5, 0.0));
            const double tc = std::clamp(t, 0.0, len);
            return overlap_centered(std::hypot(px - tc * ux, py - tc * uy), h);
          });
}

// The part of a polygon between two parallel lines, a <= x <= b (along_x) or a <= y <= b
// (Sutherland-Hodgman, one line after the other). Its area is exact for any simple polygon,
// convex or not: where a concave polygon is cut into pieces, the output joins them by edges
// along the cutting line, which add nothing to the area (x dy vanishes along a horizontal line,
// y dx along a vertical one).
std::vector<Point> clip_slab(const std::vector<Point>& poly, bool along_x, double a, double b) {
  const auto clip = [along_x](const std::vector<Point>& in, double v, bool keep_above) {
    std::vector<Point> out;
    for (size_t i = 0; i < in.size(); ++i) {
      const Point& p = in[i];
      const Point& q = in[(i + 1) % in.size()];
      const double cp = along_x ? p.x : p.y, cq = along_x ? q.x : q.y;
      const bool ip = keep_above ? cp >= v : cp <= v, iq = keep_above ? cq >= v : cq <= v;
      if (ip) out.push_back(p);
      if (ip != iq) {
        const double t = (v - cp) / (cq - cp);
        out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      }
    }
    return out;
  };
  return clip(clip(poly, a, true), b, false);
}

double polygon_area(const std::vector<Point>& poly) {
  double twice = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Point& p = poly[i];
    const Point& q = poly[(i + 1) % poly.size()];
    twice += p.x * q.y - q.x * p.y;
  }
  return std::fabs(twice) / 2;
}

class Painter {
 public:
  Painter(Raster& r, double scale) : r_(r), s_(scale) {}

  void operator()(const Line& l) {
    const Point a = dev(l.a), b = dev(l.b);
    const double h = l.width * s_ / 2;
    Mask m = r_.mask(std::min(a.x, b.x) - h, std::min(a.y, b.y) - h, std::max(a.x, b.x) + h,
                     std::max(a.y, b.y) + h);
    cover_segment(m, a, b, l.width * s_, false);
    r_.paint(m, l.colour);
  }
  void operator()(const Polyline& p) {
    if (p.points.empty()) return;
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    for (const Point& q : p.points) {
      const Point d = dev(q);
      bx0 = std::min(bx0, d.x), by0 = std::min(by0, d.y);
      bx1 = std::max(bx1, d.x), by1 = std::max(by1, d.y);
    }
    const double h = p.width * s_ / 2;
    Mask m = r_.mask(bx0 - h, by0 - h, bx1 + h, by1 + h);
    if (p.points.size() == 1) cover_segment(m, dev(p.points[0]), dev(p.points[0]), 2 * h, true);
    for (size_t i = 1; i < p.points.size(); ++i)
      cover_segment(m, dev(p.points[i - 1]), dev(p.points[i]), 2 * h, true);
    r_.paint(m, p.colour);
  }
  void operator()(const Circle& c) {
    const Point o = dev(c.centre);
    const double r = c.radius * s_;
    Mask m = r_.mask(o.x - r, o.y - r, o.x + r, o.y + r);
    m.cover(o.x - r - 1, o.y - r - 1, o.x + r + 1, o.y + r + 1, [&](int x, int y) {
      return overlap_centered(std::hypot(x + 0.5 - o.x, y + 0.5 - o.y), r);
    });
    r_.paint(m, c.fill);
  }
  void operator()(const Rect& rc) {
    const Point a = dev({rc.x, rc.y}), b = dev({rc.x + rc.width, rc.y + rc.height});
    if (rc.fill) {
      Mask m = r_.mask(a.x, a.y, b.x, b.y);
      cover_rect(m, a.x, a.y, b.x, b.y);
      r_.paint(m, *rc.fill);
    }
    if (rc.stroke && rc.stroke_width > 0) {
      // The outer rectangle minus the inner one, per pixel (both areas are exact).
      const double h = rc.stroke_width * s_ / 2;
      Mask m = r_.mask(a.x - h, a.y - h, b.x + h, b.y + h);
      const double ix0 = a.x + h, iy0 = a.y + h, ix1 = b.x - h, iy1 = b.y - h;
      m.cover(a.x - h, a.y - h, b.x + h, b.y + h, [&](int x, int y) {
        const double outer = overlap_span(x, a.x - h, b.x + h) * overlap_span(y, a.y - h, b.y + h);
        const double inner =
            ix1 > ix0 && iy1 > iy0 ? overlap_span(x, ix0, ix1) * overlap_span(y, iy0, iy1) : 0.0;
        return outer - inner;
      });
      r_.paint(m, *rc.stroke);
    }
  }
  void operator()(const Polygon& pg) {
    if (pg.points.size() < 3 || pg.opacity <= 0) return;
    std::vector<Point> poly;
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    for (const Point& q : pg.points) {
      poly.push_back(dev(q));
      bx0 = std::min(bx0, poly.back().x), by0 = std::min(by0, poly.back().y);
      bx1 = std::max(bx1, poly.back().x), by1 = std::max(by1, poly.back().y);
    }
    // Each pixel's coverage is the area of the polygon inside it: the polygon is cut into
    // one-pixel rows, each row into one-pixel cells.
    Mask m = r_.mask(bx0, by0, bx1, by1);
    for (int y = m.y0; y < m.y1; ++y) {
      const std::vector<Point> row = clip_slab(poly, false, y, y + 1.0);
      if (row.size() < 3) continue;
      double rx0 = INFINITY, rx1 = -INFINITY;
      for (const Point& q : row) rx0 = std::min(rx0, q.x), rx1 = std::max(rx1, q.x);
      m.cover(rx0, y, rx1, y + 1.0, [&](int x, int) {
        return pg.opacity * polygon_area(clip_slab(row, true, x, x + 1.0));
      });
    }
    r_.paint(m, pg.fill);
  }
  void operator()(const Text& t) {
    // stb_easy_font draws ASCII 32..126 (it indexes a 96-entry table by c - 32).
    std::string text = t.text;
    for (char& ch : text)
      if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
    if (text.empty()) return;
    // About 270 bytes a character (the header's estimate); grow until nothing is truncated.
    std::vector<char> buffer(text.size() * 512 + 64);
    int quads = 0;
    for (;;) {
      quads = stb_easy_font_print(0, 0, text.data(), nullptr, buffer.data(), int(buffer.size()));
      if (size_t(quads) * 64 + 64 <= buffer.size()) break;
      buffer.resize(buffer.size() * 2);
    }
    // Each quad's four vertices (x, y, z floats + 4 colour bytes) span one glyph stroke.
    struct Box {
      float x0, y0, x1, y1;
    };
    std::vector<Box> boxes;
    float ink0 = INFINITY, ink1 = -INFINITY;
    for (int q = 0; q < quads; ++q) {
      Box b{INFINITY, INFINITY, -INFINITY, -INFINITY};
      for (int v = 0; v < 4; ++v) {
        float xy[2];
        std::copy_n(reinterpret_cast<const unsigned char*>(buffer.data()) + (q * 4 + v) * 16,
                    sizeof xy, reinterpret_cast<unsigned char*>(xy));
        b.x0 = std::min(b.x0, xy[0]), b.x1 = std::max(b.x1, xy[0]);
        b.y0 = std::min(b.y0, xy[1]), b.y1 = std::max(b.y1, xy[1]);
      }
      ink0 = std::min(ink0, b.x0), ink1 = std::max(ink1, b.x1);
      boxes.push_back(b);
    }
    if (boxes.empty()) return;  // only spaces
    const int u = text_unit_pixels(t.size, s_);
    // Along the text: where the anchor falls on the ink (start: the origin, as SVG's side bearing).
    const double shift = t.anchor == Anchor::start    ? 0.0
                         : t.anchor == Anchor::middle ? (ink0 + ink1) / 2.0
                                                      : double(ink1);
    // The anchor in whole device pixels, so that every stroke covers whole pixels.
    const Point at = dev(t.at);
    const double ax = std::round(at.x), ay = std::round(at.y);
    const double along0 = std::round(-shift * u);  // text-space x of the origin, device pixels
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    std::vector<Box> dev_boxes;
    for (const Box& b : boxes) {
      // Text space: x along the text from the anchor, y down from the baseline.
      const double lx0 = along0 + b.x0 * u, lx1 = along0 + b.x1 * u;
      const double ly0 = (b.y0 - kFontCap) * u, ly1 = (b.y1 - kFontCap) * u;
      // SVG rotate(-90): (x, y) -> (y, -x).
      const Box d = t.vertical
                        ? Box{float(ax + ly0), float(ay - lx1), float(ax + ly1), float(ay - lx0)}
                        : Box{float(ax + lx0), float(ay + ly0), float(ax + lx1), float(ay + ly1)};
      bx0 = std::min(bx0, double(d.x0)), by0 = std::min(by0, double(d.y0));
      bx1 = std::max(bx1, double(d.x1)), by1 = std::max(by1, double(d.y1));
      dev_boxes.push_back(d);
    }
    Mask m = r_.mask(bx0, by0, bx1, by1);
    for (const Box& d : dev_boxes) cover_rect(m, d.x0, d.y0, d.x1, d.y1);
    r_.paint(m, t.colour);
  }

 private:
  Raster& r_;
  double s_;
  Point dev(Point p) const { return {p.x * s_, p.y * s_}; }
};

}  // namespace

int text_unit_pixels(double size, double scale) {
  return std::max(1, int(std::lround(kCapHeightEm * size * scale / kFontCap)));
}

RgbImage rasterize(const PlotCanvas& canvas, double scale) {
  check_canvas(canvas);
  if (!std::isfinite(scale) || scale <= 0)
    throw std::invalid_argument("rasterize: the scale must be finite and positive");
  const double w = std::round(canvas.width * scale), h = std::round(canvas.height * scale);
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw std::invalid_argument("rasterize: scale " + std::to_string(scale) + " makes the " +
                                std::to_string(canvas.width) + "x" + std::to_string(canvas.height) +
                                " canvas an image outside 1..16384 pixels a side");
  Raster raster(int(w), int(h), canvas.background);
  Painter painter(raster, scale);
  for (const Shape& s : canvas.shapes) std::visit(painter, s);
  return raster.image();
}

std::filesystem::path write_plot(const std::filesystem::path& svg_path, const PlotCanvas& canvas,
                                 const PlotFileOptions& options) {
  if (svg_path.extension() != ".svg")
    throw file_error(svg_path.string(),
                     "a plot is written as NAME.svg with NAME.png next to it: give a file name "
                     "ending in .svg");
  std::filesystem::path png_path = svg_path;
  png_path.replace_extension(".png");
  const std::string svg = to_svg(canvas, options.svg);
  const RgbImage image = rasterize(canvas, options.png_scale);
  write_text_atomically(svg_path, svg);
  write_png_rgb(png_path, image.width, image.height, image.rgb);
  return png_path;
}

}  // namespace logpsm::plot
