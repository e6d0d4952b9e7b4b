// Weave normal maps: the generated tile's normals (unit, tilted both ways, averaging to the
// flat normal, repeating without a seam, twill's wale on the diagonal), and the renderer
// shading a flat quad with one: the picture varies with the weave's period in pixels and
// is flat without it.
#include <gtest/gtest.h>

#include <cmath>

#include "render/gl/renderer.h"
#include "render/image/weave.h"

namespace drape::render {
namespace {

Vec3f decode(const Image& m, int x, int y) {
  const std::uint8_t* p = m.pixel((x + m.width) % m.width, (y + m.height) % m.height);
  return Vec3f(p[0], p[1], p[2]) / 127.5f - Vec3f::Ones();
}

TEST(Weave, TheTilesNormalsAreUnitAverageFlatAndRepeatWithoutASeam) {
  for (Weave w : {Weave::plain, Weave::twill}) {
    const Image m = weave_normal_map(w, 64);
    ASSERT_EQ(m.width, 64);
    Vec3f mean = Vec3f::Zero();
    float tilt = 0, step_inside = 0, step_seam = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const Vec3f n = decode(m, x, y);
        EXPECT_NEAR(n.norm(), 1.0f, 0.02f);  // 8-bit quantisation
        EXPECT_GT(n.z(), 0.5f);
        mean += n / 4096.0f;
        tilt = std::max(tilt, std::hypot(n.x(), n.y()));
        const float step = (decode(m, x + 1, y) - n).norm();
        (x == 63 ? step_seam : step_inside) = std::max(x == 63 ? step_seam : step_inside, step);
      }
    // a periodic field's slopes average to nothing
    EXPECT_LT(std::abs(mean.x()), 0.02f);
    EXPECT_LT(std::abs(mean.y()), 0.02f);
    EXPECT_GT(tilt, 0.2f);  // the threads are there
    EXPECT_LE(step_seam, step_inside + 1e-6f);  // the wrap is no sharper than the inside
  }
  // twill: the pattern repeats one thread (16 px) across and one up (a diagonal wale)
  const Image t = weave_normal_map(Weave::twill, 64);
  float diagonal = 0, straight = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      diagonal = std::max(diagonal, (decode(t, x + 16, y + 16) - decode(t, x, y)).norm());
      straight = std::max(straight, (decode(t, x + 16, y) - decode(t, x, y)).norm());
    }
  EXPECT_LT(diagonal, 0.05f);
  EXPECT_GT(straight, 0.3f);
  EXPECT_THROW(weave_normal_map(Weave::plain, 4), std::invalid_argument);
  EXPECT_THROW(weave_normal_map(Weave::plain, 64, 0), std::invalid_argument);
}

TEST(Weave, AFlatQuadShadesWithTheWeavesPeriod) {
  RenderSettings s;
  s.width = s.height = 200;
  Renderer r(s);
  DrawList d;
  Material m;
  m.front_linear = Vec3f(0.5f, 0.5f, 0.5f);
  m.specular = 0;
  d.materials = {m};
  // a 1 m square facing +z, its uvs its x and y in metres, 200 px across
  Mesh q;
  for (const auto& [x, y] : {std::pair{-0.5f, -0.5f}, {0.5f, -0.5f}, {0.5f, 0.5f}, {-0.5f, 0.5f}}) {
    q.positions.insert(q.positions.end(), {x, y, 0});
    q.normals.insert(q.normals.end(), {0, 0, 1});
    q.uvs.insert(q.uvs.end(), {x + 0.5f, y + 0.5f});
  }
  q.indices = {0, 1, 2, 0, 2, 3};
  q.casts_shadow = false;
  d.meshes = {q};
  Light l;
  l.direction = Vec3f(-1, -0.3f, -1).normalized();  // from the right, grazing
  l.casts_shadow = false;
  d.lights = {l};
  d.ambient_linear = Vec3f::Zero();
  d.camera.orthographic = true;
  d.camera.ortho_half_height_m = 0.5f;
  d.camera.position = Vec3f(0, 0, 5);
  d.camera.target = Vec3f::Zero();
  const Image flat = r.render(d);
  d.normal_maps = {weave_normal_map(Weave::plain, 64)};
  d.materials[0].normal_map = 0;
  d.materials[0].normal_tile_m = 0.1f;  // 20 px a repeat
  const Image woven = r.render(d);
  int flat_lo = 255, flat_hi = 0, lo = 255, hi = 0, worst_period = 0;
  double flat_sum = 0, sum = 0;
  for (int x = 20; x < 180; ++x) {
    const int f = flat.pixel(x, 100)[1], w = woven.pixel(x, 100)[1];
    flat_lo = std::min(flat_lo, f);
    flat_hi = std::max(flat_hi, f);
    lo = std::min(lo, w);
    hi = std::max(hi, w);
    flat_sum += f;
    sum += w;
    if (x < 160) worst_period = std::max(worst_period, std::abs(w - woven.pixel(x + 20, 100)[1]));
  }
  EXPECT_LE(flat_hi - flat_lo, 1);  // without the map: one shade
  EXPECT_GE(hi - lo, 10);           // with it: the threads (18 LSB measured)
  EXPECT_LE(worst_period, 3);       // repeating every 20 px
  EXPECT_NEAR(sum / flat_sum, 1.0, 0.1);  // about as bright overall
  // a normal map index out of range is refused
  d.materials[0].normal_map = 1;
  EXPECT_THROW(r.render(d), std::invalid_argument);
}

}  // namespace
}  // namespace drape::render
