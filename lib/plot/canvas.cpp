#include "logpsm/plot/canvas.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace logpsm::plot {

namespace {

// At most two decimals, trailing zeros dropped ("80", "80.5", "80.25"); never "-0".
std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.2f", v);
  std::string s = b;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string hex(Colour c) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", c.r, c.g, c.b);
  return b;
}

std::string attr(const char* name, double v) {
  return std::string(" ") + name + "=\"" + num(v) + "\"";
}

std::string attr(const char* name, const std::string& v) {
  return std::string(" ") + name + "=\"" + v + "\"";
}

const char* kind(const Shape& s) {
  static const char* names[] = {"line", "polyline", "circle", "rect", "text", "polygon"};
  return names[s.index()];
}

struct Element {
  std::string operator()(const Line& l) const {
    return "<line" + attr("x1", l.a.x) + attr("y1", l.a.y) + attr("x2", l.b.x) + attr("y2", l.b.y) +
           attr("stroke", hex(l.colour)) + (l.width != 1 ? attr("stroke-width", l.width) : "") +
           "/>\n";
  }
  std::string operator()(const Polyline& p) const {
    std::string pts;
    for (const Point& q : p.points) {
      if (!pts.empty()) pts += ' ';
      pts += num(q.x) + "," + num(q.y);
    }
    return "<polyline fill=\"none\"" + attr("stroke", hex(p.colour)) +
           attr("stroke-width", p.width) + attr("points", pts) + "/>\n";
  }
  std::string operator()(const Circle& c) const {
    return "<circle" + attr("cx", c.centre.x) + attr("cy", c.centre.y) + attr("r", c.radius) +
           attr("fill", hex(c.fill)) + "/>\n";
  }
  std::string operator()(const Rect& r) const {
    std::string s = "<rect" + attr("x", r.x) + attr("y", r.y) + attr("width", r.width) +
                    attr("height", r.height) + attr("fill", r.fill ? hex(*r.fill) : "none");
    if (r.stroke) {
      s += attr("stroke", hex(*r.stroke));
      if (r.stroke_width != 1) s += attr("stroke-width", r.stroke_width);
    }
    return s + "/>\n";
  }
  std::string operator()(const Text& t) const {
    std::string s = "<text";
    if (t.vertical)
      s += attr("transform", "translate(" + num(t.at.x) + "," + num(t.at.y) + ") rotate(-90)");
    else
      s += attr("x", t.at.x) + attr("y", t.at.y);
    if (t.anchor != Anchor::start)
      s += attr("text-anchor", t.anchor == Anchor::middle ? "middle" : "end");
    if (t.size != 12) s += attr("font-size", t.size);
    if (t.colour != kBlack) s += attr("fill", hex(t.colour));
    return s + ">" + xml_escape(t.text) + "</text>\n";
  }
  std::string operator()(const Polygon& p) const {
    std::string pts;
    for (const Point& q : p.points) {
      if (!pts.empty()) pts += ' ';
      pts += num(q.x) + "," + num(q.y);
    }
    return "<polygon" + attr("fill", hex(p.fill)) +
           (p.opacity != 1 ? attr("fill-opacity", p.opacity) : "") + attr("points", pts) + "/>\n";
  }
};

struct Finite {
  bool operator()(const Line& l) const {
    return ok(l.a) && ok(l.b) && std::isfinite(l.width) && l.width >= 0;
  }
  bool operator()(const Polyline& p) const {
    for (const Point& q : p.points)
      if (!ok(q)) return false;
    return std::isfinite(p.width) && p.width >= 0;
  }
  bool operator()(const Circle& c) const {
    return ok(c.centre) && std::isfinite(c.radius) && c.radius >= 0;
  }
  bool operator()(const Rect& r) const {
    return std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.width) &&
           std::isfinite(r.height) && r.width >= 0 && r.height >= 0 &&
           std::isfinite(r.stroke_width) && r.stroke_width >= 0;
  }
  bool operator()(const Text& t) const { return ok(t.at) && std::isfinite(t.size) && t.size > 0; }
  bool operator()(const Polygon& p) const {
    for (const Point& q : p.points)
      if (!ok(q)) return false;
    return std::isfinite(p.opacity) && p.opacity >= 0 && p.opacity <= 1;
  }
  static bool ok(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }
};

}  // namespace

void check_canvas(const PlotCanvas& c) {
  if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384)
    throw std::invalid_argument("plot canvas: size " + std::to_string(c.width) + "x" +
                                std::to_string(c.height) + " is not in 1..16384");
  for (size_t i = 0; i < c.shapes.size(); ++i)
    if (!std::visit(Finite{}, c.shapes[i]))
      throw std::invalid_argument("plot canvas: shape " + std::to_string(i) + " (" +
                                  kind(c.shapes[i]) +
                                  ") has a non-finite or negative coordinate, size or width (the "
                                  "plot builder must drop such points)");
}

std::string to_svg(const PlotCanvas& c, const SvgOptions& options) {
  check_canvas(c);
  std::string o;
  if (options.xml_prolog) o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  const std::string w = std::to_string(c.width), h = std::to_string(c.height);
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h +
       "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"" + hex(c.background) + "\"/>\n";
  for (const Shape& s : c.shapes) o += std::visit(Element{}, s);
  o += "</svg>\n";
  return o;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace logpsm::plot
