// The software line chart: points land on their computed pixels; text and bad input.
#include <gtest/gtest.h>

#include "render/image/annotate.h"
#include "render/image/plot.h"

#include <cmath>

namespace drape::render {
namespace {

bool is(const Image& img, int x, int y, std::array<std::uint8_t, 3> rgb) {
  const std::uint8_t* p = img.pixel(x, y);
  return p[0] == rgb[0] && p[1] == rgb[1] && p[2] == rgb[2];
}

TEST(Plot, PointsLandOnTheirComputedPixels) {
  Chart c;
  c.width = 640;
  c.height = 400;
  const std::array<std::uint8_t, 3> red{220, 10, 10};
  c.series = {Series{"s", {1, 2, 3}, {0, 5, 10}, red}};
  const Image img = draw_chart(c);
  // x spans 1..3 over pixels 90..400; y spans 0..10.5 (5 % headroom) over 330..60
  for (const auto& [x, y] : {std::pair{1.0, 0.0}, {2.0, 5.0}, {3.0, 10.0}}) {
    const int px = 90 + int(std::lround((x - 1) / 2 * 310));
    const int py = 330 - int(std::lround(y / 10.5 * 270));
    EXPECT_TRUE(is(img, px, py, red)) << x << "," << y;
  }
  EXPECT_TRUE(is(img, 20, 380, {255, 255, 255}));  // margin stays white
}

TEST(Plot, LogAxesAndErrors) {
  Chart c;
  c.log_x = c.log_y = true;
  c.series = {Series{"s", {1, 10, 100}, {1, 100, 10000}, {0, 0, 255}}};
  EXPECT_NO_THROW(draw_chart(c));
  c.series[0].y[0] = 0;
  EXPECT_THROW(draw_chart(c), std::invalid_argument);
  EXPECT_THROW(draw_chart(Chart{}), std::invalid_argument);
}

// Ticks: a linear axis in steps of 1, 2 or 5 times a power of ten; a log axis at 1, 2
// and 5 per decade (the study's steps, 1/960 to 1/24 s), the decades alone over more than
// six, and linear steps where the range is too narrow for three (errors of 98-157 mm)
TEST(Plot, AxisTicksLabelEveryAxisWithAtLeastThreeValues) {
  const auto near = [](const std::vector<double>& got, const std::vector<double>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-12 * want[k]) << k;
  };
  near(axis_ticks(0, 10.5, false), {0, 2, 4, 6, 8, 10});
  near(axis_ticks(1.0 / 960, 1.0 / 24, true), {0.002, 0.005, 0.01, 0.02});
  near(axis_ticks(1e-9, 1, true), {1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1});
  near(axis_ticks(98, 157, true), {100, 110, 120, 130, 140, 150});
  near(axis_ticks(1, 10000, true), {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000});
}

// A series with the same points as an earlier one is dashed over it, so both colours show
// along the line, and the legend says which it coincides with; every series has its own
// marker shape
TEST(Plot, CoincidentSeriesAreBothVisibleAndTheLegendSaysSo) {
  Chart c;
  const std::array<std::uint8_t, 3> red{220, 10, 10}, blue{10, 10, 220}, green{10, 160, 10};
  c.series = {Series{"leapfrog", {1, 2, 3}, {1, 2, 3}, red}, Series{"symplectic euler", {1, 2, 3}, {1, 2, 3}, blue},
              Series{"rk4", {1, 2, 3}, {1, 2.5, 3}, green}};
  EXPECT_EQ(coincident_with(c, 0), -1);
  EXPECT_EQ(coincident_with(c, 1), 0);
  EXPECT_EQ(coincident_with(c, 2), -1);
  const std::vector<std::string> labels = legend_labels(c);
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[0], "leapfrog");
  EXPECT_EQ(labels[1], "symplectic euler (= leapfrog)");
  EXPECT_EQ(labels[2], "rk4");
  const Image img = draw_chart(c);
  // along the shared line from (1, 1) to (2, 2), away from the markers: both colours
  int reds = 0, blues = 0;
  const int right = c.width - 240;
  for (int k = 8; k <= 92; ++k) {
    const double x = 1 + k / 100.0;
    const int px = 90 + int(std::lround((x - 1) / 2 * (right - 90)));
    const int py = (c.height - 70) - int(std::lround(x / 3.15 * (c.height - 70 - 60)));
    bool r = false, b = false;
    for (int d = -2; d <= 2; ++d) {
      r = r || is(img, px, py + d, red);
      b = b || is(img, px, py + d, blue);
    }
    reds += r ? 1 : 0;
    blues += b ? 1 : 0;
  }
  EXPECT_GT(reds, 20);
  EXPECT_GT(blues, 20);
  // series without a twin keep their plain labels
  c.series.pop_back();
  c.series[1].y[2] = 3.1;
  EXPECT_EQ(legend_labels(c)[1], "symplectic euler");
}

// A map's legend stays at the middle of the right edge unless the cloth is there; then it
// goes to the first place that hides none of it, or hides least
TEST(Legend, GoesWhereItHidesNoCloth) {
  const int w = 640, h = 360;
  const std::array<int, 2> plain = legend_position(w, h, "STRETCH %", 0, 5, 0);
  EXPECT_GT(plain[0], w / 2);  // right edge
  EXPECT_NEAR(plain[1], h / 4, h / 4);
  std::vector<std::uint8_t> mask(size_t(w) * size_t(h), 0);
  EXPECT_EQ(legend_position(w, h, "STRETCH %", 0, 5, 0, mask), plain);  // nothing covered: the same
  // a garment over the right two thirds: the legend moves to the left edge
  for (int y = 0; y < h; ++y)
    for (int x = w / 3; x < w; ++x) mask[size_t(y) * size_t(w) + size_t(x)] = 1;
  const std::array<int, 2> moved = legend_position(w, h, "STRETCH %", 0, 5, 0, mask);
  EXPECT_LT(moved[0], w / 3);
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(size_t(w) * size_t(h) * 4, 255);
  draw_legend(img, "STRETCH %", 0, 5, 0, mask);
  for (int y = 0; y < h; ++y)  // nothing drawn over the garment
    for (int x = w / 3; x < w; ++x) ASSERT_TRUE(is(img, x, y, {255, 255, 255})) << x << "," << y;
  // everything covered: still placed (the first place, all hiding as much)
  std::fill(mask.begin(), mask.end(), 1);
  EXPECT_EQ(legend_position(w, h, "STRETCH %", 0, 5, 0, mask), plain);
}

TEST(Plot, AnAxisWritesAllItsTickLabelsInOneForm) {
  EXPECT_EQ(tick_labels({5e-5, 1e-4, 2e-4}), (std::vector<std::string>{"5e-05", "1e-04", "2e-04"}));
  EXPECT_EQ(tick_labels({0.1, 0.2, 0.5}), (std::vector<std::string>{"0.1", "0.2", "0.5"}));
  EXPECT_EQ(tick_labels({0, 5000, 10000}), (std::vector<std::string>{"0", "5e+03", "1e+04"}));
}

TEST(Plot, TextUsesTheFont) {
  Image img;
  img.width = 60;
  img.height = 20;
  img.rgba.assign(60 * 20 * 4, 255);
  draw_text(img, 0, 0, "1", 1, {0, 0, 0});
  // the glyph "1": its stem is column 2, rows 0..6, and its base row 6 spans columns 1..3
  for (int r = 0; r < 7; ++r) EXPECT_TRUE(is(img, 2, r, {0, 0, 0})) << r;
  EXPECT_TRUE(is(img, 1, 6, {0, 0, 0}));
  EXPECT_TRUE(is(img, 4, 3, {255, 255, 255}));
  EXPECT_EQ(text_width("abc", 2), 36);
}

}  // namespace
}  // namespace drape::render
