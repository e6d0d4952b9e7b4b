#include "render/image/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace drape::render {

namespace {

// 5 x 7 glyphs, one string of 7 rows per character, '#' set
struct Glyph {
  char c;
  const char* rows[7];
};

const Glyph kFont[] = {
    {'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
    {'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
    {'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
    {'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
    {'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
    {'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
    {'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
    {'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
    {'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
    {'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
    {',', {"     ", "     ", "     ", "     ", " ##  ", "  #  ", " #   "}},
    {'-', {"     ", "     ", "     ", "#####", "     ", "     ", "     "}},
    {'+', {"     ", "  #  ", "  #  ", "#####", "  #  ", "  #  ", "     "}},
    {'%', {"##   ", "##  #", "   # ", "  #  ", " #   ", "#  ##", "   ##"}},
    {'(', {"   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # "}},
    {')', {" #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   "}},
    {'/', {"     ", "    #", "   # ", "  #  ", " #   ", "#    ", "     "}},
    {':', {"     ", " ##  ", " ##  ", "     ", " ##  ", " ##  ", "     "}},
    {'=', {"     ", "     ", "#####", "     ", "#####", "     ", "     "}},
    {'^', {"  #  ", " # # ", "#   #", "     ", "     ", "     ", "     "}},
    {'A', {" ### ", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
    {'B', {"#### ", "#   #", "#   #", "#### ", "#   #", "#   #", "#### "}},
    {'C', {" ### ", "#   #", "#    ", "#    ", "#    ", "#   #", " ### "}},
    {'D', {"#### ", "#   #", "#   #", "#   #", "#   #", "#   #", "#### "}},
    {'E', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#####"}},
    {'F', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#    "}},
    {'G', {" ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####"}},
    {'H', {"#   #", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
    {'I', {" ### ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'J', {"  ###", "   # ", "   # ", "   # ", "   # ", "#  # ", " ##  "}},
    {'K', {"#   #", "#  # ", "# #  ", "##   ", "# #  ", "#  # ", "#   #"}},
    {'L', {"#    ", "#    ", "#    ", "#    ", "#    ", "#    ", "#####"}},
    {'M', {"#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #"}},
    {'N', {"#   #", "#   #", "##  #", "# # #", "#  ##", "#   #", "#   #"}},
    {'O', {" ### ", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
    {'P', {"#### ", "#   #", "#   #", "#### ", "#    ", "#    ", "#    "}},
    {'Q', {" ### ", "#   #", "#   #", "#   #", "# # #", "#  # ", " ## #"}},
    {'R', {"#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #"}},
    {'S', {" ####", "#    ", "#    ", " ### ", "    #", "    #", "#### "}},
    {'T', {"#####", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  "}},
    {'U', {"#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
    {'V', {"#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  "}},
    {'W', {"#   #", "#   #", "#   #", "# # #", "# # #", "# # #", " # # "}},
    {'X', {"#   #", "#   #", " # # ", "  #  ", " # # ", "#   #", "#   #"}},
    {'Y', {"#   #", "#   #", " # # ", "  #  ", "  #  ", "  #  ", "  #  "}},
    {'Z', {"#####", "    #", "   # ", "  #  ", " #   ", "#    ", "#####"}},
};

const Glyph* glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;  // space and anything unknown: blank
}

void put(Image& img, int x, int y, std::array<std::uint8_t, 3> rgb) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  std::uint8_t* p = &img.rgba[(size_t(y) * size_t(img.width) + size_t(x)) * 4];
  p[0] = rgb[0];
  p[1] = rgb[1];
  p[2] = rgb[2];
  p[3] = 255;
}

// a line `thick` pixels wide (Bresenham, thickened); with dash > 0 only the first dash
// pixels of every 2 dash are drawn, counted from `phase` (which carries on along a polyline)
void line(Image& img, int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> rgb, int thick, int dash = 0,
          int* phase = nullptr) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  int step = phase ? *phase : 0;
  for (;;) {
    if (dash <= 0 || (step / dash) % 2 == 0)
      for (int a = 0; a < thick; ++a)
        for (int b = 0; b < thick; ++b) put(img, x0 + a, y0 + b, rgb);
    ++step;
    if (phase) *phase = step;
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

// one of five marker shapes (square, diamond, triangle, cross, ring) centred on (x, y)
void marker(Image& img, int x, int y, int shape, std::array<std::uint8_t, 3> rgb) {
  for (int a = -4; a <= 4; ++a)
    for (int b = -4; b <= 4; ++b) {
      bool on = false;
      switch (shape % 5) {
        case 0: on = std::abs(a) <= 3 && std::abs(b) <= 3; break;
        case 1: on = std::abs(a) + std::abs(b) <= 4; break;
        case 2: on = b >= -3 && b <= 3 && 2 * std::abs(a) <= b + 4; break;
        case 3: on = std::abs(std::abs(a) - std::abs(b)) <= 0 || (std::abs(a) <= 1 && std::abs(b) <= 1); break;
        default: on = a * a + b * b <= 16 && a * a + b * b >= 5; break;
      }
      if (on) put(img, x + a, y + b, rgb);
    }
}

// whether two series have the same points (to 1e-9 of their size): drawn one over the
// other, the later one would hide the earlier
bool coincide(const Series& a, const Series& b) {
  if (a.x.size() != b.x.size() || a.y.size() != b.y.size()) return false;
  const auto same = [](double p, double q) { return std::abs(p - q) <= 1e-9 * std::max({std::abs(p), std::abs(q), 1e-300}); };
  for (size_t i = 0; i < a.x.size(); ++i)
    if (!same(a.x[i], b.x[i])) return false;
  for (size_t i = 0; i < a.y.size(); ++i)
    if (!same(a.y[i], b.y[i])) return false;
  return true;
}

// whether an axis's labels are written with exponents: when any of its ticks needs one
bool scientific(const std::vector<double>& ticks) {
  for (double v : ticks)
    if (v != 0 && (std::abs(v) >= 1e4 || std::abs(v) < 1e-4)) return true;
  return false;
}

std::string tick_label(double v, bool sci) {
  char buf[32];
  if (sci && v != 0)
    std::snprintf(buf, sizeof buf, "%.0e", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "nice" linear tick values covering [lo, hi]: steps of 1, 2 or 5 times a power of ten,
// about five of them
std::vector<double> linear_ticks(double lo, double hi) {
  std::vector<double> out;
  const double span = hi - lo, raw = span / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2 * mag : raw / mag < 7.5 ? 5 * mag : 10 * mag;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step) out.push_back(std::abs(t) < 1e-12 * span ? 0 : t);
  return out;
}

}  // namespace

std::vector<double> axis_ticks(double lo, double hi, bool log) {
  if (!log) return linear_ticks(lo, hi);
  // 1, 2 and 5 times each power of ten (only the powers over more than six decades)
  const double multiples[] = {1, 2, 5};
  const int per_decade = std::log10(hi) - std::log10(lo) > 6 ? 1 : 3;
  std::vector<double> out;
  for (double p = std::floor(std::log10(lo)); p <= std::ceil(std::log10(hi)); ++p)
    for (int k = 0; k < per_decade; ++k) {
      const double t = multiples[k] * std::pow(10.0, p);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) out.push_back(t);
    }
  // under three of them in range (a span of less than about a factor of 5): linear steps
  if (out.size() < 3) {
    out.clear();
    for (double t : linear_ticks(lo, hi))
      if (t > 0) out.push_back(t);
  }
  return out;
}

std::vector<std::string> tick_labels(const std::vector<double>& ticks) {
  std::vector<std::string> out;
  for (double t : ticks) out.push_back(tick_label(t, scientific(ticks)));
  return out;
}

int text_width(const std::string& text, int scale) { return int(text.size()) * 6 * scale; }

int coincident_with(const Chart& chart, std::size_t k) {
  for (std::size_t e = 0; e < k && k < chart.series.size(); ++e)
    if (coincide(chart.series[e], chart.series[k])) return int(e);
  return -1;
}

std::vector<std::string> legend_labels(const Chart& chart) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const int twin = coincident_with(chart, k);
    out.push_back(twin < 0 ? chart.series[k].label
                           : chart.series[k].label + " (= " + chart.series[size_t(twin)].label + ")");
  }
  return out;
}

void draw_text(Image& img, int x, int y, const std::string& text, int scale, std::array<std::uint8_t, 3> rgb) {
  for (size_t i = 0; i < text.size(); ++i) {
    const Glyph* g = glyph(text[i]);
    if (g == nullptr) continue;
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 5; ++c)
        if (g->rows[r][c] == '#')
          for (int a = 0; a < scale; ++a)
            for (int b = 0; b < scale; ++b) put(img, x + (int(i) * 6 + c) * scale + a, y + r * scale + b, rgb);
  }
}

Image draw_chart(const Chart& ch) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Series& s : ch.series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if ((ch.log_x && s.x[i] <= 0) || (ch.log_y && s.y[i] <= 0))
        throw std::invalid_argument("draw_chart: a log axis needs positive values");
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (x0 > x1) throw std::invalid_argument("draw_chart: no points");
  if (!ch.log_y && y0 > 0) y0 = 0;  // linear value axes start at zero
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  if (!ch.log_y) y1 += 0.05 * (y1 - y0);
  Image img;
  img.width = ch.width;
  img.height = ch.height;
  img.rgba.assign(size_t(ch.width) * size_t(ch.height) * 4, 255);
  // plot area: the legend's width to its right (at least 240 pixels, more for long labels,
  // while the plot keeps 200); a coincident series' "(= ...)" goes on a second line
  const std::vector<std::string> labels = legend_labels(ch);
  std::vector<std::pair<std::string, std::string>> legend_lines;
  int legend_width = 240;
  for (const std::string& l : labels) {
    const size_t cut = l.find(" (= ");
    legend_lines.emplace_back(l.substr(0, cut), cut == std::string::npos ? "" : l.substr(cut + 1));
    legend_width = std::max({legend_width, 60 + text_width(legend_lines.back().first, 2),
                             60 + text_width(legend_lines.back().second, 2)});
  }
  const int left = 90, top = 60, bottom = ch.height - 70;
  const int right = std::max(left + 200, ch.width - legend_width);
  auto fx = [&](double v) {
    const double t = ch.log_x ? (std::log10(v) - std::log10(x0)) / (std::log10(x1) - std::log10(x0)) : (v - x0) / (x1 - x0);
    return left + int(std::lround(t * (right - left)));
  };
  auto fy = [&](double v) {
    const double t = ch.log_y ? (std::log10(v) - std::log10(y0)) / (std::log10(y1) - std::log10(y0)) : (v - y0) / (y1 - y0);
    return bottom - int(std::lround(t * (bottom - top)));
  };
  const std::array<std::uint8_t, 3> ink{20, 20, 20}, grid{220, 220, 220};
  // grid, ticks and labels
  const std::vector<double> x_ticks = axis_ticks(x0, x1, ch.log_x), y_ticks = axis_ticks(y0, y1, ch.log_y);
  for (double t : x_ticks) {
    if (t < x0 * (1 - 1e-9) || t > x1 * (1 + 1e-9)) continue;
    const int px = fx(t);
    line(img, px, top, px, bottom, grid, 1);
    const std::string s = tick_label(t, scientific(x_ticks));
    draw_text(img, px - text_width(s, 2) / 2, bottom + 8, s, 2, ink);
  }
  for (double t : y_ticks) {
    if (t < y0 - 1e-9 * std::abs(y1 - y0) || t > y1 + 1e-9 * std::abs(y1 - y0)) continue;
    const int py = fy(t);
    line(img, left, py, right, py, grid, 1);
    const std::string s = tick_label(t, scientific(y_ticks));
    draw_text(img, left - 8 - text_width(s, 2), py - 7, s, 2, ink);
  }
  line(img, left, bottom, right, bottom, ink, 2);
  line(img, left, top, left, bottom, ink, 2);
  draw_text(img, 8, 8, ch.title, 2, ink);
  draw_text(img, (left + right) / 2 - text_width(ch.x_label, 2) / 2, ch.height - 30, ch.x_label, 2, ink);
  draw_text(img, 8, top - 24, ch.y_label, 2, ink);
  // the series and the legend: a series with the same points as an earlier one is drawn
  // dashed over it (both colours show) and says so in the legend; each series has its
  // own marker shape
  int legend_y = top;
  for (size_t k = 0; k < ch.series.size(); ++k) {
    const Series& s = ch.series[k];
    const int dash = coincident_with(ch, k) < 0 ? 0 : 8;
    int phase = 0;
    for (size_t i = 0; i + 1 < s.x.size() && i + 1 < s.y.size(); ++i)
      line(img, fx(s.x[i]), fy(s.y[i]), fx(s.x[i + 1]), fy(s.y[i + 1]), s.rgb, 2, dash, &phase);
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) marker(img, fx(s.x[i]), fy(s.y[i]), int(k), s.rgb);
    int legend_phase = 0;
    line(img, right + 15, legend_y + 7, right + 40, legend_y + 7, s.rgb, 3, dash > 0 ? 5 : 0, &legend_phase);
    marker(img, right + 27, legend_y + 8, int(k), s.rgb);
    draw_text(img, right + 48, legend_y, legend_lines[k].first, 2, ink);
    if (!legend_lines[k].second.empty()) {
      legend_y += 20;
      draw_text(img, right + 48, legend_y, legend_lines[k].second, 2, ink);
    }
    legend_y += 24;
  }
  return img;
}

}  // namespace drape::render
