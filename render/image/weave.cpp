#include "render/image/weave.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace drape::render {

namespace {

// whether the weft thread j passes over the warp thread i at their crossing
bool weft_over(Weave w, int i, int j, int n) {
  const int a = ((i - j) % n + n) % n;  // twill: the weft one thread on shifts its floats by one warp
  return w == Weave::plain ? a % 2 == 0 : a < 2;
}

float smooth(float f) { return f * f * (3 - 2 * f); }

// a thread's half-round profile across its width: 1 on its axis, 0 at its edges
float ridge(float across) {  // across: -0.5..0.5 of the thread's width
  return 2 * std::sqrt(std::max(0.0f, 0.25f - across * across));
}

}  // namespace

Image weave_normal_map(Weave weave, int size, float depth) {
  if (size < 8 || size > 1024) throw std::invalid_argument("weave_normal_map: size must be 8..1024");
  if (!(depth > 0 && depth < 1)) throw std::invalid_argument("weave_normal_map: depth must be in (0, 1)");
  const int n = weave == Weave::plain ? 2 : 4;  // threads a tile, each way
  std::vector<float> h(static_cast<size_t>(size) * static_cast<size_t>(size));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float u = (x + 0.5f) / size * n, v = (y + 0.5f) / size * n;  // in threads
      const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
      // the weft j (along u) at this u: over or under the warps either side
      const float xu = u - 0.5f, xv = v - 0.5f;
      const int i0 = static_cast<int>(std::floor(xu)), j0 = static_cast<int>(std::floor(xv));
      const float su = smooth(xu - i0), sv = smooth(xv - j0);
      const float lift_weft = (1 - su) * (weft_over(weave, i0, j, n) ? 0.5f : -0.5f) + su * (weft_over(weave, i0 + 1, j, n) ? 0.5f : -0.5f);
      const float lift_warp = (1 - sv) * (weft_over(weave, i, j0, n) ? -0.5f : 0.5f) + sv * (weft_over(weave, i, j0 + 1, n) ? -0.5f : 0.5f);
      const float weft = ridge(v - j - 0.5f) + lift_weft, warp = ridge(u - i - 0.5f) + lift_warp;
      h[static_cast<size_t>(y) * size + x] = std::max(weft, warp) / n;  // in tile sides, a thread's width 1/n
    }
  Image img;
  img.width = img.height = size;
  img.rgba.assign(static_cast<size_t>(size) * static_cast<size_t>(size) * 4, 255);
  auto at = [&](int x, int y) { return h[static_cast<size_t>((y + size) % size) * size + static_cast<size_t>((x + size) % size)]; };
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      // slopes per tile side, times the depth
      const float dx = (at(x + 1, y) - at(x - 1, y)) * size / 2 * depth * n;
      const float dy = (at(x, y + 1) - at(x, y - 1)) * size / 2 * depth * n;
      const float len = std::sqrt(dx * dx + dy * dy + 1);
      const float c[3] = {-dx / len, -dy / len, 1 / len};
      for (int k = 0; k < 3; ++k)
        img.rgba[(static_cast<size_t>(y) * size + x) * 4 + k] =
            static_cast<std::uint8_t>(std::clamp(std::lround((c[k] * 0.5f + 0.5f) * 255), 0L, 255L));
    }
  return img;
}

}  // namespace drape::render
