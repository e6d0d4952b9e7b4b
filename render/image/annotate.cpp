#include "render/image/annotate.h"

#include "render/image/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace drape::render {

namespace {

void put(Image& img, int x, int y, const Vec3f& srgb, float alpha = 1) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  std::uint8_t* p = &img.rgba[(static_cast<size_t>(y) * static_cast<size_t>(img.width) + static_cast<size_t>(x)) * 4];
  for (int c = 0; c < 3; ++c)
    p[c] = static_cast<std::uint8_t>(std::lround((1 - alpha) * p[c] + alpha * 255 * std::clamp(srgb[c], 0.0f, 1.0f)));
}

void fill(Image& img, int x0, int y0, int w, int h, const Vec3f& srgb, float alpha = 1) {
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) put(img, x, y, srgb, alpha);
}

}  // namespace

Vec3f map_color_srgb(float t) {
  static const Vec3f stops[] = {Vec3f(0.05f, 0.05f, 0.45f), Vec3f(0.0f, 0.25f, 1.0f), Vec3f(0.0f, 0.9f, 1.0f),
                                Vec3f(0.1f, 0.85f, 0.15f), Vec3f(1.0f, 0.9f, 0.0f), Vec3f(0.9f, 0.05f, 0.0f)};
  if (!(t > 0)) return stops[0];
  if (t >= 1) return stops[5];
  const float s = t * 5;
  const int k = std::min(4, static_cast<int>(s));
  const float f = s - float(k);
  return (1 - f) * stops[k] + f * stops[k + 1];
}

namespace {

// the legend's layout for an image: its lettering scale, bar and panel sizes
struct LegendLayout {
  int scale, bar_h, bar_w, pad, panel_w, panel_h;
};

std::string legend_label(float v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), double(v));
  return buf;
}

LegendLayout legend_layout(int height, const std::string& title, float min_value, float max_value, int decimals) {
  LegendLayout l;
  l.scale = std::max(1, height / 360);
  l.bar_h = std::max(40, height * 2 / 5);
  l.bar_w = 12 * l.scale;
  int label_w = 0;
  for (int k = 0; k <= 4; ++k)
    label_w = std::max(label_w, text_width(legend_label(min_value + (max_value - min_value) * k / 4.0f, decimals), l.scale));
  l.pad = 6 * l.scale;
  l.panel_w = std::max(l.bar_w + 5 * l.scale + label_w, text_width(title, l.scale)) + 2 * l.pad;
  l.panel_h = l.bar_h + 7 * l.scale + 3 * l.pad + 7 * l.scale;
  return l;
}

}  // namespace

std::array<int, 2> legend_position(int width, int height, const std::string& title, float min_value,
                                   float max_value, int decimals, const std::vector<std::uint8_t>& covered) {
  const LegendLayout l = legend_layout(height, title, min_value, max_value, decimals);
  const int right = width - l.panel_w - l.pad, left = l.pad;
  const int middle = std::max(0, (height - l.panel_h) / 2), high = l.pad,
            low = std::max(0, height - l.panel_h - l.pad);
  // right middle first (where it always was), then the other places by how much they cover
  const std::array<std::array<int, 2>, 6> places{{{right, middle}, {right, high}, {right, low},
                                                  {left, middle}, {left, high}, {left, low}}};
  if (covered.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) return places[0];
  std::array<int, 2> best = places[0];
  long best_count = -1;
  for (const std::array<int, 2>& p : places) {
    long count = 0;
    for (int y = std::max(0, p[1]); y < std::min(height, p[1] + l.panel_h); ++y)
      for (int x = std::max(0, p[0]); x < std::min(width, p[0] + l.panel_w); ++x)
        count += covered[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] ? 1 : 0;
    if (best_count < 0 || count < best_count) best = p, best_count = count;
    if (count == 0) break;
  }
  return best;
}

void draw_legend(Image& image, const std::string& title, float min_value, float max_value, int decimals,
                 const std::vector<std::uint8_t>& covered) {
  const LegendLayout l = legend_layout(image.height, title, min_value, max_value, decimals);
  const int scale = l.scale, bar_h = l.bar_h, bar_w = l.bar_w, pad = l.pad;
  auto label = [&](float v) { return legend_label(v, decimals); };
  const std::array<int, 2> at =
      legend_position(image.width, image.height, title, min_value, max_value, decimals, covered);
  const int px = at[0], py = at[1];
  fill(image, px, py, l.panel_w, l.panel_h, Vec3f(0.08f, 0.08f, 0.09f), 0.72f);
  const std::array<std::uint8_t, 3> white{242, 242, 242};
  draw_text(image, px + pad, py + pad, title, scale, white);
  const int bx = px + pad, by = py + 2 * pad + 7 * scale;
  // the bar: max at the top
  for (int y = 0; y < bar_h; ++y) fill(image, bx, by + y, bar_w, 1, map_color_srgb(1.0f - float(y) / float(bar_h - 1)));
  for (int k = 0; k <= 4; ++k) {
    const int ty = by + (bar_h - 1) * (4 - k) / 4;
    fill(image, bx + bar_w, ty, 2 * scale, scale, Vec3f(0.95f, 0.95f, 0.95f));
    draw_text(image, bx + bar_w + 5 * scale, ty - 3 * scale, label(min_value + (max_value - min_value) * k / 4.0f), scale, white);
  }
}

}  // namespace drape::render
