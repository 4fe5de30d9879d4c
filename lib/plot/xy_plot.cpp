#include "logpsm/plot/xy_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace logpsm::plot {

namespace {

// matplotlib's "tab10" palette: distinct, and readable on white.
constexpr Colour kColours[] = {rgb(0x1f77b4), rgb(0xd62728), rgb(0x2ca02c), rgb(0xff7f0e),
                               rgb(0x9467bd), rgb(0x8c564b), rgb(0xe377c2), rgb(0x7f7f7f),
                               rgb(0xbcbd22), rgb(0x17becf)};
constexpr Colour kGrid = rgb(0xdddddd);
constexpr int kMaxTicks = 12;  // more would overlap their labels

std::string fmt(double v, const char* f) {
  char b[40];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// An axis maps data to pixels and proposes ticks: decades (with 2 and 5 when the range is
// short) on a log axis, 1-2-5 steps on a linear one, or what the plot fixes.
struct Axis {
  bool log = false;
  bool decades = false;  // log: whole decades, labelled 1eN
  double lo = 0, hi = 1;
  double a = 0, b = 1;  // pixel positions of lo and hi
  double fixed_step = 0;
  std::vector<std::string> categories{};  // categorical: a tick at 0, 1, ... with these labels

  double u(double v) const { return log ? std::log10(v) : v; }
  double px(double v) const { return a + (u(v) - u(lo)) / (u(hi) - u(lo)) * (b - a); }

  void fit(double mn, double mx) {
    if (log && decades) {
      lo = std::pow(10.0, std::floor(std::log10(mn)));
      hi = std::pow(10.0, std::ceil(std::log10(mx)));
      if (hi <= lo) hi = lo * 10;
    } else if (log) {
      // The nearest 1-2-5 values around the data, so a short range is not padded to decades.
      const auto below = [](double v) {
        const double d = std::pow(10.0, std::floor(std::log10(v)));
        for (double m : {5.0, 2.0, 1.0})
          if (m * d <= v * (1 + 1e-12)) return m * d;
        return d;
      };
      const auto above = [](double v) {
        const double d = std::pow(10.0, std::floor(std::log10(v)));
        for (double m : {1.0, 2.0, 5.0, 10.0})
          if (m * d >= v * (1 - 1e-12)) return m * d;
        return 10 * d;
      };
      lo = below(mn);
      hi = above(mx);
      if (hi <= lo) hi = lo * 2;
    } else {
      if (mx <= mn) mx = mn + (mn == 0 ? 1 : std::fabs(mn) * 0.1);
      const double step = nice_step(mx - mn);
      lo = std::floor(mn / step) * step;
      hi = std::ceil(mx / step) * step;
      if (mn >= 0 && lo < 0) lo = 0;
      if (hi <= lo) hi = lo + step;  // a range below the doubles' resolution at this magnitude
    }
  }
  void fix(const FixedRange& r) {
    lo = r.min;
    hi = r.max > r.min ? r.max : r.min + 1;
    fixed_step = r.tick;
  }
  static double nice_step(double range) {
    const double raw = range / 5.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * p >= raw) return m * p;
    return 10 * p;
  }
  void categorical(std::vector<std::string> labels) {
    categories = std::move(labels);
    lo = -0.5;
    hi = double(categories.size()) - 0.5;
  }
  std::vector<double> ticks() const {
    std::vector<double> t;
    if (!categories.empty()) {
      for (size_t i = 0; i < categories.size(); ++i) t.push_back(double(i));
    } else if (log) {
      const int d0 = int(std::floor(std::log10(lo) + 1e-9)),
                d1 = int(std::floor(std::log10(hi) + 1e-9));
      const bool fine = !decades && d1 - d0 <= 2;
      const int every = std::max(1, (d1 - d0 + kMaxTicks) / kMaxTicks);
      for (int d = d0; d <= d1; d += every)
        for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
          const double v = m * std::pow(10.0, d);
          if (v >= lo * 0.999 && v <= hi * 1.001) t.push_back(v);
        }
    } else {
      double step = fixed_step > 0 ? fixed_step : nice_step(hi - lo);
      if ((hi - lo) / step > 4 * kMaxTicks) step = nice_step(hi - lo);
      // By index, not by repeated addition: a step below the resolution of lo would not move.
      for (int i = 0; i <= 4 * kMaxTicks; ++i) {
        const double v = lo + i * step;
        if (v > hi + step * 1e-6) break;
        t.push_back(std::fabs(v) < step * 1e-9 ? 0 : v);
      }
    }
    return t;
  }
  std::string label(double v) const {
    if (!categories.empty()) {
      const long i = std::lround(v);
      return i >= 0 && size_t(i) < categories.size() ? categories[size_t(i)] : "";
    }
    return decades ? "1e" + std::to_string(int(std::lround(std::log10(v)))) : fmt(v, "%.3g");
  }
};

bool usable(double v, bool log) {
  return std::isfinite(v) && (!log || v > 0);
}

Text text(double x, double y, std::string s, Anchor anchor = Anchor::start, double size = 12,
          Colour colour = kBlack) {
  Text t;
  t.at = {x, y};
  t.text = std::move(s);
  t.anchor = anchor;
  t.size = size;
  t.colour = colour;
  return t;
}

}  // namespace

PlotCanvas xy_plot(const XYPlot& p, const std::vector<XYSeries>& series) {
  const double left = 80, right = 190, top = 40, bottom = 60;
  const bool categorical = !p.x_categories.empty();
  const bool log_x = p.log_x && !p.x_fixed && !categorical;
  Axis ax{log_x}, ay{p.log_y, p.log_y && p.y_decades};
  ax.a = left;
  ax.b = p.width - right;
  ay.a = p.height - bottom;
  ay.b = top;
  double xmn = INFINITY, xmx = -INFINITY, ymn = INFINITY, ymx = -INFINITY;
  const auto include = [&](double x, double y) {
    if (!usable(x, log_x) || !usable(y, p.log_y)) return;
    xmn = std::min(xmn, x);
    xmx = std::max(xmx, x);
    ymn = std::min(ymn, y);
    ymx = std::max(ymx, y);
  };
  for (const XYSeries& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (i < s.y.size()) include(s.x[i], s.y[i]);
      if (i < s.band_lo.size()) include(s.x[i], s.band_lo[i]);
      if (i < s.band_hi.size()) include(s.x[i], s.band_hi[i]);
    }
  PlotCanvas c;
  c.width = p.width;
  c.height = p.height;
  c.add(text(p.width / 2.0, 22, p.title, Anchor::middle, 15));
  if (!std::isfinite(xmn)) {
    c.add(text(p.width / 2.0, p.height / 2.0, "no data", Anchor::middle));
    return c;
  }
  if (categorical)
    ax.categorical(p.x_categories);
  else if (p.x_fixed)
    ax.fix(*p.x_fixed);
  else
    ax.fit(xmn, xmx);
  ay.fit(ymn, ymx);
  // Grid, frame, ticks.
  const std::vector<double> xt = ax.ticks(), yt = ay.ticks();
  for (double t : xt) c.add(Line{{ax.px(t), ay.a}, {ax.px(t), ay.b}, kGrid});
  for (double t : yt) c.add(Line{{ax.a, ay.px(t)}, {ax.b, ay.px(t)}, kGrid});
  if (ay.decades)
    for (double d = ay.lo; d < ay.hi * 0.999; d *= 10)
      for (int m = 2; m <= 9; ++m) {
        const double y = ay.px(m * d);
        c.add(Line{{ax.a - 4, y}, {ax.a, y}});
      }
  Rect frame;
  frame.x = ax.a;
  frame.y = ay.b;
  frame.width = ax.b - ax.a;
  frame.height = ay.a - ay.b;
  frame.stroke = kBlack;
  c.add(frame);
  for (double t : xt) c.add(text(ax.px(t), ay.a + 16, ax.label(t), Anchor::middle));
  for (double t : yt) c.add(text(ax.a - 6, ay.px(t) + 4, ay.label(t), Anchor::end));
  c.add(text((ax.a + ax.b) / 2, p.height - 18.0, p.x_label, Anchor::middle));
  Text y_label = text(18, (ay.a + ay.b) / 2, p.y_label, Anchor::middle);
  y_label.vertical = true;
  c.add(y_label);
  // Colours: a series' own, or the palette's next.
  std::vector<Colour> colours;
  for (size_t k = 0, next = 0; k < series.size(); ++k)
    colours.push_back(series[k].colour ? *series[k].colour
                                       : kColours[next++ % std::size(kColours)]);
  // Bands under every line: one polygon per run of points with both band values, along band_hi
  // and back along band_lo.
  for (size_t k = 0; k < series.size(); ++k) {
    const XYSeries& s = series[k];
    std::vector<Point> upper, lower;
    // Its edges as thin lines of a paler tint, so that a band of no height still shows.
    const Colour tint{uint8_t((colours[k].r + 255) / 2), uint8_t((colours[k].g + 255) / 2),
                      uint8_t((colours[k].b + 255) / 2)};
    const auto flush = [&] {
      if (upper.size() >= 2) {
        Polygon band{upper, colours[k], 0.18};
        band.points.insert(band.points.end(), lower.rbegin(), lower.rend());
        c.add(std::move(band));
        c.add(Polyline{upper, tint, 1});
        c.add(Polyline{lower, tint, 1});
      }
      upper.clear();
      lower.clear();
    };
    for (size_t i = 0; i < s.x.size(); ++i) {
      const bool ok = i < s.band_lo.size() && i < s.band_hi.size() && usable(s.x[i], log_x) &&
                      usable(s.band_lo[i], p.log_y) && usable(s.band_hi[i], p.log_y);
      if (!ok) {
        flush();
        continue;
      }
      upper.push_back({ax.px(s.x[i]), ay.px(s.band_hi[i])});
      lower.push_back({ax.px(s.x[i]), ay.px(s.band_lo[i])});
    }
    flush();
  }
  // Series, then the legend entry of each.
  for (size_t k = 0; k < series.size(); ++k) {
    const XYSeries& s = series[k];
    const Colour colour = colours[k];
    const bool lines = s.lines.value_or(p.lines), markers = s.markers.value_or(p.markers);
    Polyline line{{}, colour, p.line_width};
    std::vector<Shape> marks;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!usable(s.x[i], log_x) || !usable(s.y[i], p.log_y)) continue;
      const Point q{ax.px(s.x[i]), ay.px(s.y[i])};
      line.points.push_back(q);
      if (markers) {
        marks.push_back(Circle{q, s.marker_radius, colour});
        if (i < s.point_labels.size() && !s.point_labels[i].empty())
          marks.push_back(text(q.x + 5, q.y - 5, s.point_labels[i], Anchor::start, 10, colour));
      }
    }
    if (lines && !line.points.empty()) c.add(std::move(line));
    for (Shape& m : marks) c.add(std::move(m));
    const double ly = top + 10 + 18.0 * double(k);
    if (lines || !markers)
      c.add(Line{{ax.b + 15, ly}, {ax.b + 40, ly}, colour, 2.5});
    else
      c.add(Circle{{ax.b + 27.5, ly}, s.marker_radius, colour});
    c.add(text(ax.b + 46, ly + 4, s.label));
  }
  return c;
}

}  // namespace logpsm::plot
