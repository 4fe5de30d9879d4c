#pragma once
// The PNG side of a plot: a small anti-aliased rasterizer for the canvas primitives (plot/canvas.h)
// and the writer of a plot's file pair NAME.svg + NAME.png. docs/reports.md says why a raster
// backend in C++ rather than matplotlib or librsvg.
//
// Coverage, not supersampling: each shape is turned into a per-pixel coverage in [0, 1] (the area
// of the pixel inside an axis-aligned rectangle exactly; for strokes and discs the overlap of a
// one-pixel box with the stroke's cross-section at the pixel centre's distance), the coverages of
// one shape are merged with max (so a polyline's segments do not darken their joins), and the
// shape's colour is blended over the pixels by that coverage, in order. Text is stb_easy_font's
// bitmap glyphs (Debian libstb-dev), each glyph stroke a rectangle, scaled to the font size in
// whole device pixels so that the strokes stay sharp.
#include "logpsm/plot/canvas.h"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace logpsm::plot {

// The PNG is twice the SVG's viewBox size: crisp on a high-density screen and in print.
inline constexpr double kPngScale = 2;

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, row 0 at the top, 3 bytes a pixel

  Colour at(int x, int y) const {
    const size_t i = (size_t(y) * size_t(width) + size_t(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// The canvas at `scale` device pixels per user unit: round(width * scale) x round(height * scale)
// pixels. Shapes outside the image are clipped. Throws std::invalid_argument if check_canvas does,
// or if the scale is not finite and positive or makes a side larger than 16384 pixels.
RgbImage rasterize(const PlotCanvas& canvas, double scale = kPngScale);

// How text is drawn in the PNG, in device pixels: the size of one stb_easy_font unit (a glyph's
// capital is 7 units tall) for a font of `size` user units at `scale`, at least 1.
int text_unit_pixels(double size, double scale);

struct PlotFileOptions {
  SvgOptions svg;
  double png_scale = kPngScale;
};

// Writes the plot as `svg_path` (SVG text) and as the same name with .png (the rasterized
// canvas), each through an AtomicOutput (a temporary name, then a rename); both are rendered in
// memory before either file is written. Returns the PNG's path. Throws InputError naming the path
// if it does not end in .svg, or if a file cannot be written (the folder does not exist, is not
// writable, the disk is full).
std::filesystem::path write_plot(const std::filesystem::path& svg_path, const PlotCanvas& canvas,
                                 const PlotFileOptions& options = {});

}  // namespace logpsm::plot
