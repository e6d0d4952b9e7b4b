// A small line chart rasterised in software (no GL): axes, ticks with labels, one
// polyline with markers per series, a legend. For study results written next to the
// numbers as PNG.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "render/image/image.h"

namespace drape::render {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::array<std::uint8_t, 3> rgb{30, 90, 200};
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool log_x = false, log_y = false;
  int width = 800, height = 500;
};

/// The values where an axis over [lo, hi] gets a tick and a label: linear, steps of 1, 2
/// or 5 times a power of ten (about five); log, 1, 2 and 5 times each power of ten in
/// range (the powers alone over more than six decades), or the linear steps where fewer
/// than three of those fall in range.
std::vector<double> axis_ticks(double lo, double hi, bool log);

/// The labels of an axis's ticks, one format for the axis: with an exponent ("5e-05")
/// when any tick is below 1e-4 or from 1e4 up, else the shortest plain form ("0.2").
std::vector<std::string> tick_labels(const std::vector<double>& ticks);
/// Draws the chart: plot area from x = 90 to width - 240 and y = 60 to height - 70
/// pixels, axis ranges covering every point (a linear y axis starts at 0 and gets 5 %
/// headroom; log axes need positive values), the legend to the right of the plot area
/// (wider than 240 pixels where a label needs it, the plot keeping 200);
/// each series has its own marker shape (five, in turn), and one that coincides with an
/// earlier series is drawn dashed over it.
/// Throws std::invalid_argument on an empty chart or non-positive values on a log axis.
Image draw_chart(const Chart& chart);

/// The index of the first earlier series with the same points as series k (to 1e-9 of
/// their size), -1 when there is none.
int coincident_with(const Chart& chart, std::size_t k);
/// Each series' legend text: its label, and " (= <label>)" naming the earlier series it
/// coincides with, which draw_chart draws solid under its dashes.
std::vector<std::string> legend_labels(const Chart& chart);

/// Draws `text` (ASCII; lowercase drawn as capitals) with a 5 x 7 pixel font scaled by
/// `scale`, top-left corner at (x, y).
void draw_text(Image& img, int x, int y, const std::string& text, int scale,
               std::array<std::uint8_t, 3> rgb);

/// Width in pixels of draw_text's output.
int text_width(const std::string& text, int scale);

}  // namespace drape::render
