// lib/plot: the canvas's SVG text, the rasterizer (lines, circles, rectangles, stb_easy_font
// text with anchors and the quarter turn), the xy plot and the .svg + .png file pair.
#include "logpsm/plot/canvas.h"
#include "logpsm/plot/raster.h"
#include "logpsm/plot/xy_plot.h"

#include "logpsm/core/error.h"

#include <stb/stb_image.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace logpsm::plot {
namespace {

namespace fs = std::filesystem;

constexpr Colour kRed = rgb(0xd62728), kBlue = rgb(0x1f77b4);

PlotCanvas blank(int w, int h) {
  PlotCanvas c;
  c.width = w;
  c.height = h;
  return c;
}

// The bounding box of the pixels that are not the background (white), in device pixels.
struct Ink {
  int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;  // inclusive
  int count = 0;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};
Ink ink(const RgbImage& im) {
  Ink k;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.at(x, y) != kWhite) {
        k.x0 = std::min(k.x0, x), k.x1 = std::max(k.x1, x);
        k.y0 = std::min(k.y0, y), k.y1 = std::max(k.y1, y);
        ++k.count;
      }
  return k;
}

Text label(double x, double y, const std::string& s, Anchor anchor = Anchor::start) {
  Text t;
  t.at = {x, y};
  t.text = s;
  t.anchor = anchor;
  return t;
}

TEST(Raster, ImageIsTheCanvasAtTheScale) {
  const RgbImage im = rasterize(blank(100, 60), 2);
  EXPECT_EQ(im.width, 200);
  EXPECT_EQ(im.height, 120);
  ASSERT_EQ(im.rgb.size(), 200u * 120u * 3u);
  EXPECT_EQ(ink(im).count, 0);
  EXPECT_EQ(rasterize(blank(100, 60), 1.5).width, 150);
  EXPECT_THROW(rasterize(blank(100, 60), 0), std::invalid_argument);
  EXPECT_THROW(rasterize(blank(10000, 60), 2), std::invalid_argument);  // 20000 px > 16384
}

TEST(Raster, LineHasItsColourAndLeavesTheRestBackground) {
  PlotCanvas c = blank(100, 60);
  c.add(Line{{10, 30}, {90, 30}, kRed, 2});
  const RgbImage im = rasterize(c, 2);
  // Width 2 at scale 2 covers device rows 58..61 (y = 60 +- 2) in full, from x 20 to 180.
  for (int y = 58; y <= 61; ++y) EXPECT_EQ(im.at(100, y), kRed) << y;
  EXPECT_EQ(im.at(21, 59), kRed);
  EXPECT_EQ(im.at(179, 59), kRed);
  // Butt ends and edges: nothing beyond them.
  EXPECT_EQ(im.at(100, 57), kWhite);
  EXPECT_EQ(im.at(100, 62), kWhite);
  EXPECT_EQ(im.at(18, 59), kWhite);
  EXPECT_EQ(im.at(181, 59), kWhite);
  const Ink k = ink(im);
  EXPECT_EQ(k.x0, 20);
  EXPECT_EQ(k.x1, 179);
  EXPECT_EQ(k.y0, 58);
  EXPECT_EQ(k.y1, 61);
}

TEST(Raster, DiagonalStrokeIsAntiAliased) {
  PlotCanvas c = blank(50, 50);
  c.add(Polyline{{{5, 5}, {45, 30}, {10, 45}}, kBlue, 1.8});
  const RgbImage im = rasterize(c, 2);
  // On the first segment's centre line (device (50, 35) lies on it): the full colour.
  EXPECT_EQ(im.at(50, 35), kBlue);
  // Partly covered pixels along the edges: neither white nor the stroke's colour.
  int partial = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.at(x, y) != kWhite && im.at(x, y) != kBlue) ++partial;
  EXPECT_GT(partial, 50);
  EXPECT_EQ(im.at(80, 20), kWhite);  // far from both segments
  EXPECT_EQ(im.at(5, 95), kWhite);
}

TEST(Raster, CircleAndRectangles) {
  PlotCanvas c = blank(100, 100);
  c.add(Circle{{30, 30}, 10, kRed});
  Rect frame;
  frame.x = 50, frame.y = 50, frame.width = 40, frame.height = 30;
  frame.fill = kBlue;
  frame.stroke = kBlack;
  c.add(frame);
  const RgbImage im = rasterize(c, 2);
  EXPECT_EQ(im.at(60, 60), kRed);     // the centre
  EXPECT_EQ(im.at(60, 78), kRed);     // inside the radius (20 device pixels)
  EXPECT_EQ(im.at(60, 81), kWhite);   // beyond it
  EXPECT_EQ(im.at(75, 75), kWhite);   // outside, along the diagonal (distance 21.2)
  const Colour edge = im.at(60, 79);  // the edge crosses this pixel (centre at distance 19.5)
  EXPECT_NE(edge, kWhite);
  EXPECT_NE(edge, kRed);
  // The 1-unit stroke is centred on the edge: device columns 99, 100 at x = 100.
  EXPECT_EQ(im.at(99, 130), kBlack);
  EXPECT_EQ(im.at(100, 130), kBlack);
  EXPECT_EQ(im.at(101, 130), kBlue);
  EXPECT_EQ(im.at(98, 130), kWhite);
  EXPECT_EQ(im.at(140, 130), kBlue);
  EXPECT_EQ(im.at(140, 159), kBlack);  // bottom edge at device y 160
  EXPECT_EQ(im.at(140, 162), kWhite);
}

// A polygon covers each pixel by the area of the polygon inside it, times its opacity: whole
// pixels inside, half a pixel along an edge through pixel centres, the blend of an opacity.
// The L below is concave: its notch stays background, and the coverage sums to its area.
TEST(Raster, PolygonCoverageIsItsAreaInEachPixel) {
  PlotCanvas c = blank(40, 40);
  // An L of area 10 x 20 + 10 x 10 = 300 units at scale 1: x in [2, 22], y in [2, 22] minus the
  // square x in [12, 22], y in [2, 12]; its left edge at x = 2, its bottom at y = 22.
  c.add(Polygon{{{2, 2}, {12, 2}, {12, 12}, {22, 12}, {22, 22}, {2, 22}}, kBlack, 1});
  // A translucent square, its left edge through the middle of device column 30.
  c.add(Polygon{{{30.5, 2}, {38, 2}, {38, 10}, {30.5, 10}}, kRed, 0.5});
  const RgbImage im = rasterize(c, 1);
  EXPECT_EQ(im.at(5, 5), kBlack);    // the L's upright
  EXPECT_EQ(im.at(20, 20), kBlack);  // its foot
  EXPECT_EQ(im.at(17, 7), kWhite);   // the notch
  EXPECT_EQ(im.at(1, 10), kWhite);   // left of it
  EXPECT_EQ(im.at(10, 22), kWhite);  // below it
  double covered = 0;                // 1 - brightness, summed over the L's box
  for (int y = 0; y < 25; ++y)
    for (int x = 0; x < 25; ++x) covered += 1 - im.at(x, y).r / 255.0;
  EXPECT_NEAR(covered, 300, 0.5);
  // Opacity 0.5 over white: halfway to red; the column its edge halves: a quarter.
  const Colour half = im.at(34, 5), quarter = im.at(30, 5);
  EXPECT_NEAR(half.r, (255 + 0xd6) / 2.0, 1);
  EXPECT_NEAR(half.g, (255 + 0x27) / 2.0, 1);
  EXPECT_NEAR(quarter.g, 255 - (255 - 0x27) / 4.0, 1);
  EXPECT_EQ(im.at(29, 5), kWhite);
}

TEST(Raster, ShapesOutsideTheImageAreClipped) {
  PlotCanvas c = blank(40, 40);
  c.add(Line{{-100, 20}, {1e6, 20}, kRed, 4});
  c.add(Circle{{-50, -50}, 10, kRed});
  c.add(label(-500, 20, "OFF THE LEFT"));
  const RgbImage im = rasterize(c, 2);
  const Ink k = ink(im);
  EXPECT_EQ(k.x0, 0);
  EXPECT_EQ(k.x1, 79);
  EXPECT_EQ(k.y0, 36);
  EXPECT_EQ(k.y1, 43);
}

TEST(Raster, TextInkLiesInItsBoxAboveTheBaseline) {
  PlotCanvas c = blank(200, 60);
  c.add(label(20, 40, "HELLO"));
  const RgbImage im = rasterize(c, 2);
  const Ink k = ink(im);
  // stb_easy_font capitals are 7 units tall, from the baseline up; at 12 px and scale 2 a unit
  // is round(0.72 * 12 * 2 / 7) = 2 device pixels (plot/raster.cpp, kCapHeightEm).
  ASSERT_EQ(text_unit_pixels(12, 2), 2);
  EXPECT_EQ(k.y1, 79);       // the baseline at device y 80
  EXPECT_EQ(k.y0, 80 - 14);  // 7 units up
  EXPECT_GE(k.x0, 40);       // anchor start: the ink begins at the anchor
  EXPECT_LE(k.x0, 42);
  // Five letters of 6 units advance (the last without its gap) and no ink outside.
  EXPECT_LE(k.x1, 40 + 5 * 6 * 2);
  EXPECT_GE(k.x1, 40 + 4 * 6 * 2);
  EXPECT_GT(k.count, 5 * 20);
  EXPECT_EQ(im.at(k.x0, k.y0 + 1), kBlack);  // the H's stem: the text colour, no blur
}

TEST(Raster, AnchorsPlaceTheInk) {
  const auto extent = [](Anchor a) {
    PlotCanvas c = blank(200, 40);
    c.add(label(100, 30, "1e-3 x", a));
    return ink(rasterize(c, 2));
  };
  const Ink end = extent(Anchor::end), mid = extent(Anchor::middle), start = extent(Anchor::start);
  EXPECT_LE(end.x1, 200);  // anchor at device x 200: the text left of it
  EXPECT_GE(end.x1, 196);
  EXPECT_GE(start.x0, 200);
  EXPECT_NEAR((mid.x0 + mid.x1) / 2.0, 200, 2);
  EXPECT_EQ(end.width(), start.width());
  EXPECT_EQ(mid.width(), start.width());
}

TEST(Raster, VerticalLabelReadsUpwardsLeftOfItsAnchor) {
  PlotCanvas c = blank(60, 300);
  Text t = label(30, 150, "fraction of pixels", Anchor::middle);
  t.vertical = true;
  c.add(t);
  const Ink k = ink(rasterize(c, 2));
  EXPECT_GT(k.height(), 5 * k.width());
  // rotate(-90) about the anchor (60, 300): the baseline is the column x = 60, capitals to its
  // left, descenders (p, f's foot) to its right; centred vertically on y = 300.
  EXPECT_LE(k.x0, 60 - 14);
  EXPECT_GE(k.x0, 60 - 14);
  EXPECT_LE(k.x1, 60 + 2 * 2);
  EXPECT_NEAR((k.y0 + k.y1) / 2.0, 300, 3);
}

TEST(Raster, TextOutsideAsciiIsDrawnAsQuestionMarks) {
  PlotCanvas a = blank(100, 30), b = blank(100, 30);
  a.add(label(10, 20, "\xc2\xb0\x7f"));  // UTF-8 degree sign, DEL
  b.add(label(10, 20, "???"));
  EXPECT_EQ(rasterize(a, 2).rgb, rasterize(b, 2).rgb);
}

TEST(Canvas, SvgHasOneElementPerShape) {
  PlotCanvas c = blank(100, 50);
  c.add(Line{{0, 0}, {10, 10}, kRed, 2.5});
  c.add(Polyline{{{1, 2}, {3.127, 4}}, kBlue, 1.5});
  c.add(Circle{{5, 5}, 3.5, kRed});
  Text t = label(50, 20, "a<b & \"c\"", Anchor::end);
  t.vertical = true;
  t.size = 10;
  c.add(t);
  const std::string svg = to_svg(c);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"50\"", 0),
            0u);
  EXPECT_NE(svg.find("<line x1=\"0\" y1=\"0\" x2=\"10\" y2=\"10\" stroke=\"#d62728\" "
                     "stroke-width=\"2.5\"/>"),
            std::string::npos);
  EXPECT_NE(svg.find("points=\"1,2 3.13,4\""), std::string::npos);
  EXPECT_NE(svg.find("<circle cx=\"5\" cy=\"5\" r=\"3.5\" fill=\"#d62728\"/>"), std::string::npos);
  EXPECT_NE(svg.find("transform=\"translate(50,20) rotate(-90)\" text-anchor=\"end\" "
                     "font-size=\"10\">a&lt;b &amp; &quot;c&quot;</text>"),
            std::string::npos);
  EXPECT_EQ(to_svg(c, {.xml_prolog = true}).rfind("<?xml", 0), 0u);
}

TEST(Canvas, PolygonIsOneElementWithItsOpacity) {
  PlotCanvas c = blank(100, 50);
  c.add(Polygon{{{1, 2}, {10, 2}, {10, 20.25}}, kRed, 0.25});
  const std::string svg = to_svg(c);
  EXPECT_NE(svg.find("<polygon fill=\"#d62728\" fill-opacity=\"0.25\" points=\"1,2 10,2 "
                     "10,20.25\"/>"),
            std::string::npos)
      << svg;
  c.shapes[0] = Polygon{{{1, 2}, {10, 2}, {10, 20}}, kRed, 1.5};
  EXPECT_THROW(to_svg(c), std::invalid_argument);  // an opacity above 1
}

TEST(Canvas, NonFiniteCoordinatesAreRejected) {
  PlotCanvas c = blank(100, 50);
  c.add(Line{{0, 0}, {10, 10}});
  c.add(Circle{{5, NAN}, 3, kRed});
  try {
    to_svg(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shape 1 (circle)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rasterize(c), std::invalid_argument);
  EXPECT_THROW(to_svg(blank(0, 10)), std::invalid_argument);
}

TEST(XYPlot, DegenerateRangeStillHasAxesAndThePoint) {
  XYPlot p;
  p.title = "one point";
  p.log_x = p.log_y = true;
  XYSeries s{"only", {3, 3, 3}, {7, 7, 7}, {}};
  const PlotCanvas c = xy_plot(p, {s});
  const std::string svg = to_svg(c);
  EXPECT_EQ(svg.find("no data"), std::string::npos);
  EXPECT_NE(svg.find("<circle"), std::string::npos);
  const RgbImage im = rasterize(c);
  EXPECT_EQ(im.width, 2 * p.width);
  int blue = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) blue += im.at(x, y) == kBlue;
  EXPECT_GT(blue, 30);  // the marker (radius 7 device pixels) and the legend line
  // Linear axes on one value, and on a range below the doubles' resolution.
  p.log_x = p.log_y = false;
  EXPECT_NO_THROW(rasterize(xy_plot(p, {s})));
  const XYSeries tiny{"tiny", {1e16, 1e16 + 2}, {0, 0}, {}};
  EXPECT_NO_THROW(rasterize(xy_plot(p, {tiny})));
  // Nothing usable: says so.
  const XYSeries none{"none", {NAN, -1}, {1, 1}, {}};
  p.log_x = true;
  EXPECT_NE(to_svg(xy_plot(p, {none})).find(">no data<"), std::string::npos);
}

TEST(XYPlot, DecadeAxisAndFixedRange) {
  XYPlot p;
  p.log_y = p.y_decades = true;
  p.x_fixed = FixedRange{0, 180, 30};
  const std::string svg = to_svg(xy_plot(p, {{"s", {0, 90, 180}, {2, 30, 4000}, {}}}));
  for (const char* tick : {">1e0<", ">1e4<", ">0<", ">90<", ">180<"})
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  EXPECT_EQ(svg.find(">1e5<"), std::string::npos);
  EXPECT_EQ(svg.find(">210<"), std::string::npos);
}

// A categorical x axis labels one tick per name; a band is a polygon under the line, and the
// y axis covers it; per-series styles.
TEST(XYPlot, CategoriesBandsAndSeriesStyles) {
  XYPlot p;
  p.x_categories = {"exact", "table", "table_lerp"};
  XYSeries s{"logp", {0, 1, 2}, {1, 2, 3}, {}};
  s.band_lo = {1.5, 2.5, 3.5};
  s.band_hi = {2, 3, 40};  // above every y: the axis must reach it
  XYSeries dots{"designs", {0, 2}, {1, 1}, {}};
  dots.lines = false;
  dots.colour = rgb(0x00ff00);
  dots.marker_radius = 6;
  const std::string svg = to_svg(xy_plot(p, {s, dots}));
  for (const char* label : {">exact<", ">table<", ">table_lerp<", ">40<"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_NE(svg.find("<polygon fill=\"#1f77b4\" fill-opacity=\"0.18\""), std::string::npos);
  EXPECT_LT(svg.find("<polygon"), svg.find("<polyline fill=\"none\" stroke=\"#1f77b4\" "
                                           "stroke-width=\"1.8\""));
  EXPECT_NE(svg.find("r=\"6\" fill=\"#00ff00\""), std::string::npos);
  EXPECT_EQ(svg.find("stroke=\"#00ff00\" stroke-width=\"1.8\""), std::string::npos);  // no line
  // A point without band values interrupts the band: two points either side give no polygon.
  XYSeries gap{"gap", {0, 1, 2}, {1, 2, 3}, {}};
  gap.band_lo = {1, NAN, 3};
  gap.band_hi = {2, NAN, 4};
  EXPECT_EQ(to_svg(xy_plot(p, {gap})).find("<polygon"), std::string::npos);
}

class PlotFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("logpsm_plot_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST_F(PlotFileTest, WritesSvgAndPngThatDecodes) {
  XYPlot p;
  p.title = "Speed against error";
  p.x_label = "seconds";
  p.y_label = "mismatch %";
  const PlotCanvas c = xy_plot(p, {{"standard", {1, 2, 3}, {5, 3, 2}, {"a", "b", "c"}},
                                   {"logp", {1, 2, 3}, {2, 1, 0.5}, {}}});
  const fs::path png = write_plot(dir_ / "pareto.svg", c);
  EXPECT_EQ(png, dir_ / "pareto.png");
  EXPECT_EQ(files(), (std::vector<std::string>{"pareto.png", "pareto.svg"}));  // no temporaries
  std::ifstream f(dir_ / "pareto.svg");
  std::stringstream svg;
  svg << f.rdbuf();
  EXPECT_EQ(svg.str(), to_svg(c));
  int w = 0, h = 0, n = 0;
  uint8_t* pixels = stbi_load(png.c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  const std::vector<uint8_t> read(pixels, pixels + size_t(w) * size_t(h) * 3);
  stbi_image_free(pixels);
  EXPECT_EQ(w, 2 * p.width);
  EXPECT_EQ(h, 2 * p.height);
  EXPECT_EQ(read, rasterize(c).rgb);
  EXPECT_EQ(RgbImage({w, h, read}).at(5, 5), kWhite);  // the margin
}

TEST_F(PlotFileTest, BadNamesAreInputErrorsAndLeaveNothing) {
  const PlotCanvas c = blank(10, 10);
  try {
    write_plot(dir_ / "plot.png", c);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ending in .svg"), std::string::npos) << e.what();
  }
  try {
    write_plot(dir_ / "missing" / "plot.svg", c);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plot.svg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(files().empty());
}

}  // namespace
}  // namespace logpsm::plot
