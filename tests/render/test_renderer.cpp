// The renderer against analytic answers: colours, pixel positions, clipping, shadows.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "render/gl/renderer.h"
#include "render/scene/subdivision.h"

namespace drape::render {
namespace {

// IEC 61966-2-1 encoding, as an 8-bit value
int srgb8(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return int(std::lround(255.0f * s));
}

// a square of side `size` centred at c, in the plane with normal n, facing n
Mesh square(const Vec3f& c, const Vec3f& n, float size, int material) {
  const Vec3f t = (std::abs(n.y()) < 0.9f ? Vec3f::UnitY() : Vec3f::UnitX()).cross(n).normalized();
  const Vec3f b = n.cross(t);
  Mesh m;
  m.material = material;
  for (const auto& [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Vec3f p = c + 0.5f * size * (float(u) * t + float(v) * b);
    m.positions.insert(m.positions.end(), {p.x(), p.y(), p.z()});
    m.normals.insert(m.normals.end(), {n.x(), n.y(), n.z()});
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

Camera ortho_front(float half_height) {
  Camera c;
  c.orthographic = true;
  c.ortho_half_height_m = half_height;
  c.position = Vec3f(0, 0, 5);
  c.target = Vec3f(0, 0, 0);
  c.near_m = 0.1f;
  c.far_m = 20;
  return c;
}

// orthographic, looking straight down at `target` from 5 m above: the picture's x along +x,
// its rows down along +z
Camera ortho_top(float half_height, const Vec3f& target = Vec3f::Zero()) {
  Camera c;
  c.orthographic = true;
  c.ortho_half_height_m = half_height;
  c.position = target + Vec3f(0, 5, 0);
  c.target = target;
  c.up = Vec3f(0, 0, -1);
  return c;
}

// a draw list with one white matte material and no ambient light, ambient occlusion on or off
DrawList white_matte(bool occlusion) {
  DrawList d;
  d.occlusion.enabled = occlusion;
  Material m;
  m.front_linear = Vec3f(1, 1, 1);
  m.specular = 0;
  d.materials = {m};
  d.ambient_linear = Vec3f::Zero();
  return d;
}

RenderSettings small(int w, int h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  return s;
}

TEST(Renderer, FlatUnlitQuadGivesItsColourWithinOneLsb) {
  Renderer r(small(160, 120));
  DrawList d;
  Material m;
  m.unlit = true;
  m.front_linear = Vec3f(0.2f, 0.5f, 0.8f);
  d.materials = {m};
  d.meshes = {square(Vec3f::Zero(), Vec3f::UnitZ(), 1.0f, 0)};
  d.camera = ortho_front(1.0f);
  d.background_linear = Vec3f(0.05f, 0.1f, 0.0f);
  const Image img = r.render(d);
  // the square spans the middle 60 x 60 pixels; test well inside and well outside
  int checked = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const bool inside = std::abs(x + 0.5f - 80) < 28 && std::abs(y + 0.5f - 60) < 28;
      const bool outside = std::abs(x + 0.5f - 80) > 32 || std::abs(y + 0.5f - 60) > 32;
      const Vec3f want = inside ? m.front_linear : d.background_linear;
      if (!inside && !outside) continue;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.pixel(x, y)[c], srgb8(want[c]), 1) << x << "," << y;
      EXPECT_EQ(img.pixel(x, y)[3], 255);
      ++checked;
    }
  EXPECT_GT(checked, 15000);
}

TEST(Renderer, OrthographicVertexLandsOnTheComputedPixel) {
  // 200 x 100 pixels over 4 m x 2 m: 50 px per metre; a point at (x, y) m lands on
  // pixel (100 + 50 x, 50 - 50 y) measured from the top-left corner
  Renderer r(small(200, 100));
  DrawList d;
  Material m;
  m.unlit = true;
  m.front_linear = Vec3f(1, 1, 1);
  d.materials = {m};
  d.background_linear = Vec3f::Zero();
  d.camera = ortho_front(1.0f);
  for (const Vec3f& p : {Vec3f(0.5f, 0.25f, 0), Vec3f(-1.3f, -0.62f, 0), Vec3f(1.71f, 0.83f, 0)}) {
    d.meshes = {square(p, Vec3f::UnitZ(), 0.1f, 0)};  // 5 x 5 pixels around the point
    const Image img = r.render(d);
    double sx = 0, sy = 0, sw = 0;
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 200; ++x) {
        const double w = img.pixel(x, y)[0] / 255.0;
        sx += w * (x + 0.5);
        sy += w * (y + 0.5);
        sw += w;
      }
    ASSERT_GT(sw, 10);
    EXPECT_NEAR(sx / sw, 100 + 50 * p.x(), 0.1) << p.transpose();
    EXPECT_NEAR(sy / sw, 50 - 50 * p.y(), 0.1) << p.transpose();
  }
}

TEST(Renderer, QuadBehindTheCameraDrawsNothing) {
  Renderer r(small(64, 48));
  DrawList d;
  Material m;
  m.unlit = true;
  m.front_linear = Vec3f(1, 0, 0);
  d.materials = {m};
  d.background_linear = Vec3f(0, 0, 1);
  d.camera.position = Vec3f(0, 0, 3);
  d.camera.target = Vec3f(0, 0, 0);
  d.camera.near_m = 0.1f;
  d.camera.far_m = 10;
  // a big quad 2 m behind the camera, facing it
  d.meshes = {square(Vec3f(0, 0, 5), -Vec3f::UnitZ(), 4.0f, 0)};
  const Image img = r.render(d);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      EXPECT_EQ(img.pixel(x, y)[0], 0);
      EXPECT_EQ(img.pixel(x, y)[2], 255);
    }
}

TEST(Renderer, ShadowOfASquareOnTheGroundHasTheProjectedArea) {
  // a 0.2 m square 1 m above the ground, a light at 45 degrees: its shadow is the same
  // square moved 1 m along x, 0.04 m^2; seen from above at 400 px per metre, 6400 pixels
  RenderSettings s = small(400, 400);
  Renderer r(s);
  DrawList d;
  Material ground;
  ground.front_linear = Vec3f(1, 1, 1);
  ground.specular = 0;
  Material blocker = ground;
  d.materials = {ground, blocker};
  Mesh floor = square(Vec3f(1, 0, 0), Vec3f::UnitY(), 6.0f, 0);
  floor.casts_shadow = false;
  d.meshes = {floor, square(Vec3f(0, 1, 0), Vec3f::UnitY(), 0.2f, 1)};
  Light key;
  key.direction = Vec3f(1, -1, 0).normalized();
  key.color_linear = Vec3f(1, 1, 1);
  key.casts_shadow = true;
  d.lights = {key};
  d.ambient_linear = Vec3f::Zero();
  d.camera = ortho_top(0.5f, Vec3f(1, 0, 0));  // 1 m across: x from 0.5 to 1.5 m
  const Image img = r.render(d);
  // the lit ground is cos 45 = 0.707 in linear light; count pixels darker than half of it
  const int lit = srgb8(0.7071f), threshold = srgb8(0.5f * 0.7071f);
  int dark = 0, bright = 0;
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x) {
      const int v = img.pixel(x, y)[1];
      dark += v < threshold;
      bright += std::abs(v - lit) <= 1;
    }
  EXPECT_NEAR(dark, 6400, 0.03 * 6400);
  EXPECT_GT(bright, 400 * 400 - 6400 - 2000);  // the rest is fully lit ground
}

// A caster 2 cm above a receiver shadows it even when the receiver is a floor 200 m
// across: the map's depth range (of which its bias is a fraction) spans the casters and
// their surroundings, not the floor's far corners
TEST(Renderer, ACasterCentimetresAboveAHugeFloorShadowsIt) {
  DrawList d;
  Material m;
  m.specular = 0;
  d.materials = {m};
  d.meshes = {square(Vec3f(0, 0.02f, 0), Vec3f::UnitY(), 0.1f, 0), square(Vec3f::Zero(), Vec3f::UnitY(), 200.0f, 0)};
  d.meshes[1].casts_shadow = false;
  Light key;
  key.direction = Vec3f(std::sin(1.0f), -std::cos(1.0f), 0).normalized();  // 57 degrees from the vertical, towards +x
  key.casts_shadow = true;
  d.lights = {key};
  d.ambient_linear = Vec3f::Zero();
  d.camera = ortho_top(0.2f);
  Renderer r(small(200, 200));
  const Image img = r.render(d);
  // 2 mm a pixel, x to the right; the square covers x in [-0.05, 0.05], its shadow falls
  // 0.02 tan(1 rad) = 31 mm further along +x: at x = 0.065 m (pixel 132) in shadow, at
  // x = 0.19 m and x = -0.19 m lit
  const int lit = img.pixel(5, 100)[0];
  EXPECT_GT(lit, 100);
  EXPECT_LT(img.pixel(132, 100)[0], lit / 4) << "no shadow 2 cm under the square";
  EXPECT_EQ(img.pixel(195, 100)[0], lit);
}

TEST(Renderer, TwoSidedMeshShowsItsBackColourFromBehind) {
  Renderer r(small(32, 32));
  DrawList d;
  Material m;
  m.front_linear = Vec3f(1, 0, 0);
  m.back_linear = Vec3f(0, 1, 0);
  m.specular = 0;
  d.materials = {m};
  d.ambient_linear = Vec3f(1, 1, 1);  // ambient only: colour = albedo of the visible side
  d.camera = ortho_front(1.0f);
  Mesh facing_away = square(Vec3f::Zero(), -Vec3f::UnitZ(), 3.0f, 0);
  facing_away.two_sided = true;
  d.meshes = {facing_away};
  const Image img = r.render(d);
  EXPECT_EQ(img.pixel(16, 16)[0], 0);
  EXPECT_EQ(img.pixel(16, 16)[1], 255);
  // the same mesh facing the camera shows the front
  d.meshes[0] = square(Vec3f::Zero(), Vec3f::UnitZ(), 3.0f, 0);
  d.meshes[0].two_sided = true;
  const Image front = r.render(d);
  EXPECT_EQ(front.pixel(16, 16)[0], 255);
  EXPECT_EQ(front.pixel(16, 16)[1], 0);
}

TEST(Renderer, MissingNormalsAreRecomputedSmoothly) {
  Renderer r(small(96, 64));
  DrawList d;
  d.materials = {Material{}};
  d.lights = studio_lights();
  d.camera = ortho_front(1.0f);
  Mesh with = square(Vec3f::Zero(), Vec3f(0.3f, 0.2f, 1).normalized(), 1.5f, 0);
  Mesh without = with;
  without.normals.clear();
  d.meshes = {with};
  const Image a = r.render(d);
  d.meshes = {without};
  const Image b = r.render(d);
  int differing = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differing += std::abs(int(a.rgba[i]) - int(b.rgba[i])) > 1;
  EXPECT_EQ(differing, 0);
}

// A light of angular diameter a casts a penumbra 2 D tan(a / 2) wide from a blocker D away
// along the light (a disc source): a 0.4 m square 1 m above the ground under a light at
// 45 degrees (D = 1.41 m), seen from above at 400 px/m, across the shadow's edge along x
// (perpendicular to the light's plane, so unstretched); the hard default's edge is about a
// texel; a blocker four times closer to the ground casts a penumbra about four times
// narrower (contact hardening). The same with ambient occlusion on, where the occlusion
// pass draws the soft shadow at half the resolution (no ambient light: the occlusion
// itself changes nothing here; measured 0.085 m and 0.025 m against 0.100 m and 0.020 m
// from the lit pass)
TEST(Renderer, ASoftLightsPenumbraIsAsWideAsTheDiscSourceGives) {
  RenderSettings s = small(400, 400);
  Renderer r(s);
  // the 10-90 % width of the edge, in metres, along the row through the shadow's middle
  auto penumbra = [&](float diameter_deg, float height_m, bool occlusion) {
    DrawList d = white_matte(occlusion);
    Mesh floor = square(Vec3f(0, 0, 0), Vec3f::UnitY(), 8.0f, 0);
    floor.casts_shadow = false;
    d.meshes = {floor, square(Vec3f(-height_m, height_m, 0), Vec3f::UnitY(), 0.4f, 0)};
    Light key;
    key.direction = Vec3f(1, -1, 0).normalized();
    key.casts_shadow = true;
    key.angular_diameter_deg = diameter_deg;
    d.lights = {key};
    d.camera = ortho_top(0.5f);
    const Image img = r.render(d);
    if (diameter_deg > 0) {  // the same bytes from a fresh renderer (the taps' noise is the pixel's)
      Renderer again(s);
      EXPECT_TRUE(again.render(d).rgba == img.rgba);
    }
    // walk down the middle column (x = 0) from the shadow's centre across its edge at
    // z = 0.2 m (parallel to x) to the lit ground
    const float lit = 0.7071f;
    std::vector<float> lin;
    for (int y = 200; y < 400; ++y) {
      const float v = img.pixel(200, y)[1] / 255.0f;
      lin.push_back(v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f));
    }
    int at10 = -1, at90 = -1;
    for (int k = 0; k < int(lin.size()); ++k) {
      if (at10 < 0 && lin[size_t(k)] > 0.1f * lit) at10 = k;
      if (at90 < 0 && lin[size_t(k)] > 0.9f * lit) at90 = k;
    }
    EXPECT_GE(at10, 0);
    EXPECT_GE(at90, 0);
    // the 50 % point on the square's edge, 0.2 m from the middle (80 px), within 3 px and a
    // tenth of the penumbra (measured 84 px with the 6-degree light at 1 m: outside the
    // umbra the blocker search finds fewer, nearer blockers, so the penumbra leans out)
    int at50 = -1;
    for (int k = 0; k < int(lin.size()) && at50 < 0; ++k)
      if (lin[size_t(k)] > 0.5f * lit) at50 = k;
    EXPECT_NEAR(at50, 80, 3 + 0.1 * (at90 - at10)) << diameter_deg << " " << height_m << " " << occlusion;
    return float(at90 - at10) / 400.0f;
  };
  const float hard = penumbra(0, 1, false);
  EXPECT_LT(hard, 0.01f);
  // a uniform disc's edge goes from 10 % to 90 % over 1.374 of its radius R = D tan(a / 2)
  // (the disc's area beyond a chord at u R is 10 % at u = 0.687)
  const float deg = 6, d_m = std::sqrt(2.0f);
  const float radius = d_m * std::tan(0.5f * deg * float(M_PI) / 180);
  for (bool occlusion : {false, true}) {
    const float soft = penumbra(deg, 1, occlusion);
    std::printf("[ penumbra ] occlusion %s: hard %.4f m, soft %.4f m (disc: %.4f m), ", occlusion ? "on" : "off", hard,
                soft, 1.374f * radius);
    EXPECT_NEAR(soft, 1.374f * radius, 0.3f * 1.374f * radius) << occlusion;
    const float close = penumbra(deg, 0.25f, occlusion);
    std::printf("a blocker 4 x closer %.4f m\n", close);
    EXPECT_NEAR(close, soft / 4, 0.5f * soft / 4 + 2.0f / 400) << occlusion;
  }
}

// A wide soft light's penumbra: the shadow of a 0.8 m square 0.5 m over the floor under a
// 20-degree light at 45 degrees. Across the edge (down the column at x = 0.1 m) its 10-90 %
// width is a uniform disc's, 1.374 R with R = 0.707 m x tan 10 degrees (0.171 m, 42.8 px),
// within 12 %; along the edge it depends on the distance from the edge alone, so over x
// from -0.04 to 0.24 m (70 px, clear of the square itself and of the side edges'
// penumbrae) each row's 10-pixel means agree within 20 levels from the 10 % to the 90 % row.
// Measured: 47 and 43 px, within 13 and 9 levels, from the lit pass and from the occlusion
// pass; when four agreeing taps answered at once in wide penumbrae too, 39 and 36 px
// (the early answers bias it towards umbra and lit), within 36 and 11 levels
TEST(Renderer, AWideSoftLightsPenumbraIsADiscsAndEvenAlongAStraightEdge) {
  Renderer r(small(400, 400));
  for (bool occlusion : {false, true}) {
    DrawList d = white_matte(occlusion);
    Mesh floor = square(Vec3f(0, 0, 0), Vec3f::UnitY(), 8.0f, 0);
    floor.casts_shadow = false;
    d.meshes = {floor, square(Vec3f(-0.5f, 0.5f, 0), Vec3f::UnitY(), 0.8f, 0)};
    Light key;
    key.direction = Vec3f(1, -1, 0).normalized();
    key.casts_shadow = true;
    key.angular_diameter_deg = 20;
    d.lights = {key};
    d.camera = ortho_top(0.8f);  // 250 px a metre; the edge at z = 0.4 m is row 300
    const Image img = r.render(d);
    const float lit = 0.7071f;
    int row10 = -1, row90 = -1;
    for (int y = 200; y < 400; ++y) {
      const int v = img.pixel(225, y)[1];
      if (row10 < 0 && v > srgb8(0.1f * lit)) row10 = y;
      if (row90 < 0 && v > srgb8(0.9f * lit)) row90 = y;
    }
    ASSERT_GT(row10, 250) << occlusion;
    ASSERT_GT(row90, row10) << occlusion;
    const float disc_px = 1.374f * std::sqrt(0.5f) * std::tan(10 * float(M_PI) / 180) * 250;
    int worst = 0;
    for (int y = row10; y <= row90; ++y) {
      int lo = 255 * 10, hi = 0;
      for (int x0 = 190; x0 + 10 <= 260; x0 += 10) {
        int sum = 0;
        for (int x = x0; x < x0 + 10; ++x) sum += img.pixel(x, y)[1];
        lo = std::min(lo, sum), hi = std::max(hi, sum);
      }
      worst = std::max(worst, (hi - lo + 5) / 10);
    }
    std::printf("[ penumbra ] occlusion %s: 10-90 %% over %d px (disc %.1f), 10-px means along a row within %d levels\n",
                occlusion ? "on" : "off", row90 - row10, disc_px, worst);
    EXPECT_NEAR(float(row90 - row10), disc_px, 0.12f * disc_px) << occlusion;
    EXPECT_LE(worst, 20) << occlusion;
  }
}

// A soft light's taps compare against the receiver's own plane: a 1 m square tilted 70
// degrees from a 10-degree light overhead, the only caster, is lit evenly (n.l = cos 70 =
// 0.342, its own sRGB value within 1 LSB at every pixel of its middle 60 % across and
// down), from the lit pass and from the occlusion pass. Against the point's depth alone
// the taps over the wide disc find the square itself nearer the light and shadow it in a
// grain of dots (measured: 1,945 of the 3,535 pixels off, by up to 37 levels, from the
// lit pass; 2,746, by up to 24, from the occlusion pass)
TEST(Renderer, ASoftLightLeavesASlopedLoneSheetEvenlyLit) {
  Renderer r(small(200, 200));
  const float tilt = 70 * float(M_PI) / 180;
  for (bool occlusion : {false, true}) {
    DrawList d = white_matte(occlusion);
    d.meshes = {square(Vec3f::Zero(), Vec3f(std::sin(tilt), std::cos(tilt), 0), 1.0f, 0)};
    Light key;
    key.direction = Vec3f(0, -1, 0);
    key.casts_shadow = true;
    key.angular_diameter_deg = 10;
    d.lights = {key};
    d.camera = ortho_top(0.6f);
    const Image img = r.render(d);
    // the square spans x = +-0.171 m (57 px) and z = +-0.5 m (167 px) around the centre
    const int want = srgb8(std::cos(tilt));
    int off = 0, worst = 0;
    for (int y = 100 - 50; y <= 100 + 50; ++y)
      for (int x = 100 - 17; x <= 100 + 17; ++x) {
        const int dv = std::abs(int(img.pixel(x, y)[1]) - want);
        off += dv > 1;
        worst = std::max(worst, dv);
      }
    EXPECT_EQ(off, 0) << "occlusion " << occlusion << ": worst " << worst;
  }
}

// The cloth model on a flat patch: one light, no ambient or shadow, the camera looking at
// the patch's centre from a known direction (orthographic, so every pixel sees it from
// there): the centre pixel is the formula's value (cloth_brdf) in sRGB within 1 LSB, for a
// sheen-dominated, a shiny specular and a rough material, head-on, at 60 and at 80
// degrees; with exposure and the filmic curve, their value through tone_map()
TEST(Renderer, TheClothShadingGivesItsFormulasValueOnAFlatPatch) {
  Renderer r(small(64, 64));
  const Vec3f n = Vec3f::UnitZ(), albedo(0.30f, 0.12f, 0.08f);
  Material sheen, shiny, rough;
  for (Material* m : {&sheen, &shiny, &rough}) {
    m->shading = Material::Shading::cloth;
    m->front_linear = m->back_linear = albedo;
  }
  sheen.sheen = 1.0f, sheen.sheen_roughness = 0.3f, sheen.specular = 0.0f;
  shiny.roughness = 0.35f, shiny.specular = 0.06f;
  rough.roughness = 0.9f, rough.specular = 0.04f, rough.sheen = 0.3f;
  const Vec3f l = Vec3f(-0.3f, 0.4f, 0.8f).normalized();
  int checked = 0;
  for (const Material* m : {&sheen, &shiny, &rough})
    for (float view_deg : {0.0f, 60.0f, 80.0f})
      for (bool film : {false, true}) {
        DrawList d;
        d.materials = {*m};
        d.meshes = {square(Vec3f::Zero(), n, 40.0f, 0)};
        const float a = view_deg * float(M_PI) / 180;
        const Vec3f v(std::sin(a), 0, std::cos(a));
        d.camera.orthographic = true;
        d.camera.ortho_half_height_m = 0.5f;
        d.camera.position = 5.0f * v;
        d.camera.target = Vec3f::Zero();
        d.camera.near_m = 0.1f;
        d.camera.far_m = 50;
        Light light;
        light.direction = -l;
        light.color_linear = Vec3f(1.5f, 1.5f, 1.5f);
        d.lights = {light};
        d.ambient_linear = Vec3f::Zero();
        d.exposure_ev = film ? 1.0f : 0.0f;
        d.filmic = film;
        const Image img = r.render(d);
        Vec3f want = cloth_brdf(*m, albedo, n, l, v).cwiseProduct(light.color_linear);
        if (film) want = tone_map(2.0f * want);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(img.pixel(32, 32)[c], srgb8(want[c]), 1) << view_deg << " " << film << " " << c;
        ++checked;
      }
  EXPECT_EQ(checked, 18);
  // the lobes do what they are for: the sheen brightens the grazing view, the specular
  // lobe peaks at the mirror direction
  const Vec3f mirror = Vec3f(-l.x(), -l.y(), l.z());
  EXPECT_GT(cloth_brdf(sheen, albedo, n, l, Vec3f(std::sin(1.4f), 0, std::cos(1.4f))).x(),
            1.3f * cloth_brdf(sheen, albedo, n, l, n).x());  // measured 1.47 times
  EXPECT_GT(cloth_brdf(shiny, albedo, n, l, mirror).y(), 5 * cloth_brdf(shiny, albedo, n, l, n).y());
  // out-of-range looks are refused
  DrawList bad;
  bad.materials = {sheen};
  bad.materials[0].sheen = 1.5f;
  bad.meshes = {square(Vec3f::Zero(), n, 1.0f, 0)};
  EXPECT_THROW(r.render(bad), std::invalid_argument);
  bad.materials[0].sheen = 0.5f;
  bad.exposure_ev = 40;
  EXPECT_THROW(r.render(bad), std::invalid_argument);
}

TEST(Renderer, BadSettingsAndListsAreRejected) {
  EXPECT_THROW(Renderer(small(0, 10)), std::invalid_argument);
  RenderSettings s = small(8, 8);
  s.msaa = 3;
  EXPECT_THROW(Renderer{s}, std::invalid_argument);
  Renderer r(small(8, 8));
  DrawList d;
  d.materials = {Material{}};
  d.meshes = {square(Vec3f::Zero(), Vec3f::UnitZ(), 1, 1)};  // no material 1
  EXPECT_THROW(r.render(d), std::invalid_argument);
  d.meshes[0].material = 0;
  d.meshes[0].indices.push_back(7);  // index past the vertices
  EXPECT_THROW(r.render(d), std::invalid_argument);
}

TEST(CameraPreset, FramesTheBoxFromEachSide) {
  Box b;
  b.extend(Vec3f(-0.5f, 0, -0.5f));
  b.extend(Vec3f(0.5f, 1, 0.5f));
  for (const std::string& name : camera_preset_names()) {
    const Camera c = camera_preset(name, b, 16.0f / 9.0f, 35);
    // detail frames the box's top third
    const Vec3f want = name == "detail" ? Vec3f(0, 1 - 1.0f / 6, 0) : Vec3f(0, 0.5f, 0);
    EXPECT_NEAR((c.target - want).norm(), 0, 1e-6) << name;
    EXPECT_GT((c.position - c.target).norm(), name == "detail" ? 0.5f : 1.0f) << name;
  }
  EXPECT_LT((camera_preset("detail", b, 1, 35).position - Vec3f(0, 0.83f, 0)).norm(),
            (camera_preset("three_quarter", b, 1, 35).position - Vec3f(0, 0.5f, 0)).norm());
  EXPECT_EQ(camera_preset("side", b, 1, 35).position, camera_preset("right", b, 1, 35).position);
  EXPECT_GT(camera_preset("front", b, 1, 35).position.z(), 1.0f);
  EXPECT_LT(camera_preset("back", b, 1, 35).position.z(), -1.0f);
  EXPECT_LT(camera_preset("left", b, 1, 35).position.x(), -1.0f);
  EXPECT_THROW(camera_preset("top", b, 1, 35), std::invalid_argument);
}

// the renderer keeps a shadow map whose inputs did not change: pictures must be the same
// as a fresh renderer's, whether the map was kept (camera moved) or redrawn (caster moved)
TEST(Renderer, AKeptShadowMapGivesTheSamePicturesAsAFreshOne) {
  DrawList d;
  Material m;
  d.materials = {m, m};
  d.meshes = {square(Vec3f(0, 0.5f, 0), Vec3f::UnitY(), 0.4f, 0), square(Vec3f::Zero(), Vec3f::UnitY(), 4.0f, 1)};
  d.meshes[1].casts_shadow = false;
  Light key;
  key.direction = Vec3f(0.3f, -1, 0.2f).normalized();
  key.casts_shadow = true;
  d.lights = {key};
  d.camera.position = Vec3f(1.5f, 2, 2.5f);
  d.camera.target = Vec3f::Zero();
  Renderer kept(small(160, 120));
  const Image first = kept.render(d);
  DrawList moved_camera = d;
  moved_camera.camera.position = Vec3f(-2, 1.5f, 2);
  DrawList moved_caster = d;
  for (size_t i = 1; i < moved_caster.meshes[0].positions.size(); i += 3) moved_caster.meshes[0].positions[i] += 0.2f;
  for (const DrawList* next : {&moved_camera, &moved_caster, &d}) {
    const Image a = kept.render(*next);
    Renderer fresh(small(160, 120));
    const Image b = fresh.render(*next);
    EXPECT_EQ(a.rgba, b.rgba);
  }
  EXPECT_EQ(kept.render(d).rgba, first.rgba);
}

// The occlusion estimator of render/gl/shaders.h (kOcclusionFragment) integrated over its
// whole disc instead of 12 taps, for the point P (normal n) of a crease between the floor
// y = 0 (z >= 0) and the wall z = 0 (y >= 0) seen by an orthographic camera looking along f
// with right s and up u: each point of the disc of radius r around P in the view plane is
// carried along f onto the first of the two planes it meets
float crease_occlusion(const Vec3f& p, const Vec3f& n, const Vec3f& f, const Vec3f& s, const Vec3f& u, float r,
                       float strength) {
  double sum = 0;
  int count = 0;
  const int rings = 120, spokes = 240;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < spokes; ++j) {
      // equal-area cells: radius sqrt((i + 0.5) / rings)
      const float rho = r * std::sqrt((float(i) + 0.5f) / float(rings)), phi = 2 * float(M_PI) * (float(j) + 0.5f) / float(spokes);
      const Vec3f x0 = p + rho * (std::cos(phi) * s + std::sin(phi) * u) - 10.0f * f;
      float t = 1e30f;
      if (f.y() != 0) {
        const float tf = -x0.y() / f.y();
        if ((x0 + tf * f).z() >= 0) t = std::min(t, tf);
      }
      if (f.z() != 0) {
        const float tw = -x0.z() / f.z();
        if ((x0 + tw * f).y() >= 0) t = std::min(t, tw);
      }
      ++count;
      const Vec3f v = x0 + t * f - p;
      const float vv = v.squaredNorm();
      if (vv >= r * r || vv == 0) continue;
      sum += (1 - vv / (r * r)) * std::max(0.0f, n.dot(v) / std::sqrt(vv) - kOcclusionBias);
    }
  return std::max(0.0f, 1.0f - strength * 5.0f * float(sum / count));
}

TEST(Renderer, AmbientOcclusionDarkensACreaseAsItsEstimatorSaysAndLeavesFlatGroundAlone) {
  // a floor meeting a wall, lit by the ambient light alone, from 45 degrees above
  DrawList d;
  Material grey;
  grey.front_linear = grey.back_linear = Vec3f(0.5f, 0.5f, 0.5f);
  d.materials = {grey};
  d.meshes = {square(Vec3f(0, 0, 1), Vec3f::UnitY(), 2.0f, 0), square(Vec3f(0, 1, 0), Vec3f::UnitZ(), 2.0f, 0)};
  d.ambient_linear = Vec3f(1, 1, 1);
  d.camera.orthographic = true;
  d.camera.ortho_half_height_m = 0.2f;
  d.camera.position = Vec3f(0, 3, 3);
  d.camera.target = Vec3f::Zero();
  d.camera.near_m = 0.1f;
  d.camera.far_m = 20;
  d.occlusion.enabled = true;
  d.occlusion.radius_m = 0.05f;
  const int size = 200;
  Renderer r(small(size, size));
  const Image img = r.render(d);
  const Vec3f f = (d.camera.target - d.camera.position).normalized(), s = f.cross(Vec3f::UnitY()).normalized(),
              u = s.cross(f);
  const float m_per_px = 2 * d.camera.ortho_half_height_m / float(size);
  // down the picture's middle column: the wall above the crease (row 100), the floor below;
  // a row k pixels from the crease is k m_per_px from it in the view plane, so sqrt(2) k
  // m_per_px along the wall or the floor
  double worst = 0;
  int darkened = 0;
  for (int row = 30; row < 170; row += 4) {
    const float offset = (float(row) + 0.5f - 0.5f * float(size)) * m_per_px * std::sqrt(2.0f);
    const bool floor = offset > 0;
    const Vec3f p = floor ? Vec3f(0, 0, offset) : Vec3f(0, -offset, 0);
    const float want = crease_occlusion(p, floor ? Vec3f::UnitY() : Vec3f::UnitZ(), f, s, u, d.occlusion.radius_m, 1);
    // the picture's level back to the occlusion (the ambient light times the albedo)
    float got = 0;
    for (int c = 0; c < 3; ++c) got += float(img.pixel(size / 2, row)[c]);
    got /= 3;
    float level = 0;
    while (srgb8(0.5f * level) < got - 0.5f && level < 1.2f) level += 1e-3f;
    worst = std::max(worst, double(std::abs(level - want)));
    if (want < 0.97f) ++darkened;
    // measured worst 0.022: 12 taps and the blur against the whole disc, read back through 8 bits
    EXPECT_NEAR(level, want, 0.06) << "row " << row << " offset " << offset;
    if (std::abs(offset) > 0.06f) {  // beyond the reach
      EXPECT_NEAR(img.pixel(size / 2, row)[0], srgb8(0.5f), 1) << row;
    }
  }
  std::printf("crease: %d rows darkened, worst |occlusion - estimator| %.3f\n", darkened, worst);
  EXPECT_GE(darkened, 6);  // measured 6: the rows sampled 4 px apart within the reach either side of the crease
  // at the crease's bottom half of the cosine-weighted hemisphere is wall: the visibility is
  // 0.5, and the estimator (normalised for this) gives 0.53
  const float bottom = crease_occlusion(Vec3f(0, 0, 1e-4f), Vec3f::UnitY(), f, s, u, 0.05f, 1);
  std::printf("the estimator at the crease's bottom: %.3f (cosine-weighted visibility 0.5)\n", bottom);
  EXPECT_NEAR(bottom, 0.5f, 0.05f);
  // a floor alone occludes nothing: every pixel as without occlusion
  DrawList flat = d;
  flat.meshes.pop_back();
  DrawList plain = flat;
  plain.occlusion.enabled = false;
  EXPECT_EQ(r.render(flat).rgba, r.render(plain).rgba);
  // out-of-range settings are refused
  DrawList bad = d;
  bad.occlusion.radius_m = 0;
  EXPECT_THROW(r.render(bad), std::invalid_argument);
  bad.occlusion.radius_m = 0.05f;
  bad.occlusion.strength = 5;
  EXPECT_THROW(r.render(bad), std::invalid_argument);
}

// an equirectangular environment of radiance f(direction)
Environment environment_of(int width, const std::function<Vec3f(const Vec3f&)>& f) {
  Environment env;
  env.width = width;
  env.height = width / 2;
  for (int j = 0; j < env.height; ++j)
    for (int i = 0; i < env.width; ++i) {
      const float t = float(M_PI) * (float(j) + 0.5f) / float(env.height);
      const float p = 2 * float(M_PI) * ((float(i) + 0.5f) / float(env.width) - 0.5f);
      const Vec3f c = f(Vec3f(std::sin(t) * std::sin(p), std::cos(t), std::sin(t) * std::cos(p)));
      env.rgb.insert(env.rgb.end(), {c.x(), c.y(), c.z()});
    }
  return env;
}

// Under a uniform sky over the horizon (radiance 1 above, 0 below) a plane tilted by b
// receives the irradiance pi (1 + cos b) / 2 (the isotropic sky's view factor), which the
// 9 harmonics hold exactly (the step's even bands above 0 vanish); a uniform environment
// of radiance L lights every normal with L
TEST(Environment, ASkyLightsATiltedPatchByItsViewFactorAndTheHarmonicsTurnWithIt) {
  const IrradianceSH sky = irradiance_sh(environment_of(256, [](const Vec3f& d) {
    return d.y() > 0 ? Vec3f(1, 1, 1) : Vec3f(0, 0, 0);
  }));
  const IrradianceSH grey = irradiance_sh(environment_of(128, [](const Vec3f&) { return Vec3f(0.3f, 0.2f, 0.1f); }));
  Renderer r(small(32, 32));
  for (float tilt_deg : {0.0f, 45.0f, 90.0f, 135.0f, 180.0f}) {
    const float b = tilt_deg * float(M_PI) / 180;
    const Vec3f n(std::sin(b), std::cos(b), 0);
    const float want = 0.5f * (1 + std::cos(b));
    // measured within 9e-5 for both: the images' pixel sums against the integrals
    EXPECT_NEAR(sky.at(n).x(), want, 5e-4f) << tilt_deg;
    EXPECT_NEAR((grey.at(n) - Vec3f(0.3f, 0.2f, 0.1f)).norm(), 0, 5e-4f) << tilt_deg;
    // a patch of albedo 0.5 facing n, lit by the sky alone, seen head-on
    DrawList d;
    Material m;
    m.front_linear = m.back_linear = Vec3f(0.5f, 0.5f, 0.5f);
    m.specular = 0;
    d.materials = {m};
    d.meshes = {square(Vec3f::Zero(), n, 10.0f, 0)};
    d.ambient_linear = Vec3f::Zero();
    d.environment = sky;
    d.camera.orthographic = true;
    d.camera.ortho_half_height_m = 0.5f;
    d.camera.position = 5.0f * n;
    d.camera.target = Vec3f::Zero();
    d.camera.up = std::abs(n.y()) > 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
    d.camera.near_m = 0.1f;
    d.camera.far_m = 20;
    EXPECT_NEAR(r.render(d).pixel(16, 16)[0], srgb8(0.5f * want), 1) << tilt_deg;
  }
  // turning the environment by 90 degrees about +y carries what lit +z to +x
  const Environment spot = environment_of(128, [](const Vec3f& d) {
    return d.dot(Vec3f(0.3f, 0.5f, 0.81f).normalized()) > 0.95f ? Vec3f(5, 4, 3) : Vec3f(0.1f, 0.1f, 0.1f);
  });
  const IrradianceSH still = irradiance_sh(spot), turned = irradiance_sh(spot, 90);
  for (const Vec3f& n : {Vec3f(0, 0, 1), Vec3f(0.6f, 0.0f, 0.8f), Vec3f(0, 1, 0)}) {
    const Vec3f moved(n.z(), n.y(), -n.x());
    // a quarter turn moves the 128 columns by exactly 32: the same sums in another order
    // (measured 2.6e-7)
    EXPECT_NEAR((turned.at(moved) - still.at(n)).norm(), 0, 1e-5f) << n.transpose();
  }
  EXPECT_GT(still.at(Vec3f(0.3f, 0.5f, 0.81f).normalized()).x(), 2 * still.at(Vec3f(-0.3f, -0.5f, -0.81f).normalized()).x());
}

TEST(Environment, TheBundledStudioReadsAndBadFilesAreNamed) {
  const Environment studio = read_hdr_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/environments/studio.hdr");
  EXPECT_EQ(studio.width, 128);
  EXPECT_EQ(studio.height, 64);
  const IrradianceSH e = irradiance_sh(studio);
  // brighter from above than from below, and from the key's side (front left) than the other
  EXPECT_GT(e.at(Vec3f(0, 1, 0)).x(), e.at(Vec3f(0, -1, 0)).x());
  EXPECT_GT(e.at(Vec3f(-0.45f, 0.8f, 0.55f).normalized()).x(), e.at(Vec3f(0.45f, 0.8f, -0.55f).normalized()).x());
  std::printf("studio irradiance / pi: up %.3f, down %.3f, front %.3f, towards the key %.3f\n", e.at(Vec3f(0, 1, 0)).x(),
              e.at(Vec3f(0, -1, 0)).x(), e.at(Vec3f(0, 0, 1)).x(), e.at(Vec3f(-0.45f, 0.8f, 0.55f).normalized()).x());
  const std::string png = std::string(DRAPE_SOURCE_DIR) + "/scenes/fabrics/drapes.png";
  try {
    read_hdr_file(png);
    ADD_FAILURE() << "a PNG was read as an environment";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("drapes.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_hdr_file("/nonexistent/studio.hdr"), std::runtime_error);
}

TEST(Renderer, ASubdividedMeshIsDrawnAsItsRefinedMesh) {
  Mesh coarse;
  coarse.positions = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  coarse.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  coarse.colors = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 0, 1};
  DrawList d;
  d.materials = {Material{}};
  d.camera.position = Vec3f(1.5f, 1.2f, 2.5f);
  d.camera.target = Vec3f::Zero();
  d.camera.near_m = 1;  // the clip planes fixed: the coarse and the refined mesh have other boxes
  d.camera.far_m = 6;
  Light key;
  key.direction = Vec3f(0.3f, -1, -0.4f).normalized();
  d.lights = {key};
  Renderer r(small(96, 96));
  DrawList plain = d, smooth = d, refined = d;
  plain.meshes = {coarse};
  smooth.meshes = {coarse};
  smooth.meshes[0].subdivision_levels = 2;
  const LoopSubdivision s(coarse.indices, 6, 2);
  Mesh m;
  m.indices = s.indices();
  m.positions = s.refine(coarse.positions, 3);
  m.colors = s.refine(coarse.colors, 3);
  refined.meshes = {m};
  const Image a = r.render(smooth);
  EXPECT_EQ(a.rgba, r.render(refined).rgba);
  EXPECT_NE(a.rgba, r.render(plain).rgba);
  EXPECT_EQ(r.render(smooth).rgba, a.rgba);  // the kept stencils give the same picture
  // with a shadow: the subdivision is one of the shadow map's inputs (a kept map of the
  // coarse mesh is not reused for the smooth one)
  for (DrawList* l : {&plain, &smooth}) l->lights[0].casts_shadow = true;
  r.render(plain);
  const Image shadowed = r.render(smooth);
  Renderer fresh(small(96, 96));
  EXPECT_EQ(shadowed.rgba, fresh.render(smooth).rgba);
  smooth.meshes[0].subdivision_levels = 4;
  EXPECT_THROW(r.render(smooth), std::invalid_argument);
}

// The boundary of two triangles sharing an edge: their four other edges, each as its
// triangle winds, in triangle order; a lone triangle's three; a closed tetrahedron none
TEST(DrawList, BoundaryEdgesAreTheEdgesOfOneTriangleAsTheirTriangleWindsThem) {
  using Edges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  EXPECT_EQ(boundary_edges({0, 1, 2, 0, 2, 3}), (Edges{{0, 1}, {1, 2}, {2, 3}, {3, 0}}));
  EXPECT_EQ(boundary_edges({2, 0, 1}), (Edges{{2, 0}, {0, 1}, {1, 2}}));
  EXPECT_EQ(boundary_edges({0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3}), Edges{});
  EXPECT_EQ(boundary_edges({}), Edges{});
}

// A sheet drawn t thick is seen edge-on as a band t tall; its rim faces out; a sheet of no
// thickness edge-on is at most a pixel
TEST(Renderer, AThickSheetShowsItsThicknessEdgeOn) {
  // a 1 m square of 4 x 4 cells in y = 0, facing +y
  Mesh sheet;
  const int n = 5;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) sheet.positions.insert(sheet.positions.end(), {float(i) / 4 - 0.5f, 0, float(j) / 4 - 0.5f});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = std::uint32_t(j * n + i), b = a + 1, c = a + n, d = c + 1;
      sheet.indices.insert(sheet.indices.end(), {a, c, d, a, d, b});  // counter-clockwise seen from +y
    }
  sheet.two_sided = true;
  const Mesh thick = thickened_sheet(sheet, 0.1f);
  // 25 vertices twice, and the 16 boundary vertices twice more; 32 triangles twice and 2 per boundary edge
  EXPECT_EQ(thick.positions.size(), 3u * (50 + 32));
  EXPECT_EQ(thick.indices.size(), 3u * (64 + 32));
  for (size_t v = 50; v < 82; ++v) {  // the rim's normals point away from the square's centre
    const Vec3f p(thick.positions[3 * v], 0, thick.positions[3 * v + 2]), nrm(thick.normals[3 * v], thick.normals[3 * v + 1], thick.normals[3 * v + 2]);
    EXPECT_GT(nrm.dot(p), 0.4f * p.norm()) << v;
    EXPECT_NEAR(nrm.y(), 0, 1e-6f);
  }
  DrawList d;
  Material m;
  m.unlit = true;
  m.front_linear = m.back_linear = Vec3f(1, 1, 1);
  d.materials = {m};
  d.background_linear = Vec3f::Zero();
  d.camera = ortho_front(0.5f);
  Renderer r(small(200, 200));
  auto band_rows = [&](float thickness) {
    d.meshes = {sheet};
    d.meshes[0].thickness_m = thickness;
    const Image img = r.render(d);
    int rows = 0;
    for (int y = 0; y < 200; ++y) rows += img.pixel(100, y)[0] > 127 ? 1 : 0;
    return rows;
  };
  // 200 px a metre: 0.05 m is 10 rows, 0.02 m 4
  EXPECT_NEAR(band_rows(0.05f), 10, 1);
  EXPECT_NEAR(band_rows(0.02f), 4, 1);
  EXPECT_LE(band_rows(0), 1);
  d.meshes[0].thickness_m = 0.2f;
  EXPECT_THROW(r.render(d), std::invalid_argument);
}

TEST(CameraOrbit, AzimuthZeroIsTheFrontPresetAndNinetyTheRight) {
  Box b;
  b.extend(Vec3f(-0.5f, 0, -0.3f));
  b.extend(Vec3f(0.5f, 1.6f, 0.3f));
  const float front_elevation = std::atan(0.25f) * 180.0f / float(M_PI);
  const Camera o = camera_orbit(b, 0, front_elevation, 16.0f / 9.0f, 35);
  const Camera f = camera_preset("front", b, 16.0f / 9.0f, 35);
  EXPECT_LT((o.position - f.position).norm(), 1e-5f);
  const Camera r = camera_orbit(b, 90, front_elevation, 16.0f / 9.0f, 35);
  EXPECT_LT((r.position - camera_preset("right", b, 16.0f / 9.0f, 35).position).norm(), 1e-5f);
  // every view of a turn keeps the same height and sees the box's centre
  for (float a = 0; a < 360; a += 45) {
    const Camera c = camera_orbit(b, a, 20, 1, 35);
    EXPECT_NEAR((c.target - Vec3f(0, 0.8f, 0)).norm(), 0, 1e-6) << a;
    const Vec3f d = (c.position - c.target).normalized();
    EXPECT_NEAR(std::asin(d.y()) * 180 / M_PI, 20, 1e-3) << a;
  }
}


// a sphere of nu x nv quads, wound counter-clockwise seen from outside (or from inside)
Mesh uv_sphere(const Vec3f& c, float r, int material, bool inside_out = false) {
  const int nu = 48, nv = 24;
  Mesh m;
  m.material = material;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float theta = float(M_PI) * float(j) / float(nv), phi = 2 * float(M_PI) * float(i) / float(nu);
      const Vec3f n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      const Vec3f p = c + r * n;
      m.positions.insert(m.positions.end(), {p.x(), p.y(), p.z()});
      m.normals.insert(m.normals.end(), {n.x(), n.y(), n.z()});
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const auto a = std::uint32_t(j * (nu + 1) + i), b = a + 1, d = a + std::uint32_t(nu + 1), e = d + 1;
      if (inside_out)
        m.indices.insert(m.indices.end(), {a, b, d, b, e, d});
      else
        m.indices.insert(m.indices.end(), {a, d, b, b, d, e});
    }
  return m;
}

// a ball over a lit floor, seen from afar and above (the floor's far edge out of the
// picture): the ball reaches a small part of it, its soft shadow and its occlusion fall on
// the floor around it
DrawList ball_on_a_floor() {
  DrawList d;
  Material ball, floor;
  ball.front_linear = Vec3f(0.6f, 0.2f, 0.2f);
  floor.front_linear = floor.back_linear = Vec3f(0.2f, 0.2f, 0.18f);
  floor.specular = 0;
  d.materials = {ball, floor};
  d.meshes = {uv_sphere(Vec3f(0, 0.3f, 0), 0.25f, 0), square(Vec3f::Zero(), Vec3f::UnitY(), 40.0f, 1)};
  d.meshes[1].casts_shadow = false;
  d.lights = studio_lights();
  for (Light& l : d.lights)
    if (l.casts_shadow) l.angular_diameter_deg = 10;
  d.occlusion.enabled = true;
  d.occlusion.radius_m = 0.1f;
  d.background_linear = Vec3f(0, 0, 0.3f);
  d.camera.position = Vec3f(2, 3, 3.5f);
  d.camera.target = Vec3f(0, 0.3f, 0);
  return d;
}

// The floor marked a backdrop is drawn at one sample outside the ball's rectangle and the
// samples kept to that rectangle: the same picture to the bit, with the floor outside it
// drawn (not the background) and the shadow and the occlusion on it
TEST(Renderer, ABackdropDrawnAtOneSampleOutsideTheOtherMeshesGivesTheSamePicture) {
  Renderer r(small(192, 108));
  DrawList whole = ball_on_a_floor();
  DrawList split = whole;
  split.meshes[1].backdrop = true;
  const Image a = r.render(whole), b = r.render(split);
  EXPECT_EQ(a.rgba, b.rgba);
  // the picture's corner, outside the ball's rectangle, is floor: not the background's colour
  const std::array<int, 3> corner{b.rgba[0], b.rgba[1], b.rgba[2]};
  const Vec3f& bg = split.background_linear;
  EXPECT_NE(corner, (std::array<int, 3>{srgb8(bg.x()), srgb8(bg.y()), srgb8(bg.z())}));
  // the ball high over the floor under a low key light: its shadow falls far from it,
  // outside its rectangle and its occlusion's reach
  for (DrawList* l : {&whole, &split}) {
    for (size_t k = 1; k < l->meshes[0].positions.size(); k += 3) l->meshes[0].positions[k] += 0.5f;
    for (Light& key : l->lights)
      if (key.casts_shadow) key.direction = Vec3f(0.8f, -0.6f, 0.3f).normalized();
  }
  const Image high = r.render(split);
  EXPECT_EQ(r.render(whole).rgba, high.rgba);
  EXPECT_NE(high.rgba, b.rgba);
  // a flat square high over the floor: its box's footprint is its shadow's umbra, the
  // penumbra reaches past it
  for (DrawList* l : {&whole, &split}) {
    l->meshes[0] = square(Vec3f(0, 0.8f, 0), Vec3f::UnitY(), 0.4f, 0);
    for (Light& key : l->lights)
      if (key.casts_shadow) key.direction = Vec3f(0.8f, -0.6f, 0.3f).normalized(), key.angular_diameter_deg = 20;
  }
  EXPECT_EQ(r.render(whole).rgba, r.render(split).rgba);
  // a hard light and no occlusion; the ball out of the picture: the floor alone
  for (DrawList* l : {&whole, &split}) {
    l->occlusion.enabled = false;
    for (Light& k : l->lights) k.angular_diameter_deg = 0;
  }
  EXPECT_EQ(r.render(whole).rgba, r.render(split).rgba);
  // the ball in front of the camera but out of its picture (62 degrees off its axis)
  for (DrawList* l : {&whole, &split}) l->camera.position = Vec3f(-1, 2, 3), l->camera.target = Vec3f(1, 0, 3.2f);
  EXPECT_EQ(r.render(whole).rgba, r.render(split).rgba);
}

// Outside the pixels where a planar backdrop can take occlusion or shadow from the other
// meshes (their own pixels, the occlusion radius around them, their shadow and its soft
// penumbra), the occlusion is not estimated and the one-sample backdrop pass fills in the
// backdrop's one lit colour: the same picture to the bit as with every pass over the whole
// picture (RenderSettings::open_view_shortcut off), in views where that is taken (the
// stats say on how much of the picture) and in those where it cannot be
TEST(Renderer, ABackdropInOpenViewTakesItsOneLitColourAndThePictureIsTheSame) {
  const auto renderers = [](int w, int h, int shadow_map_px) {
    RenderSettings on = small(w, h), off = on;
    on.shadow_map_px = off.shadow_map_px = shadow_map_px;
    off.open_view_shortcut = false;
    return std::pair{std::make_unique<Renderer>(on), std::make_unique<Renderer>(off)};
  };
  const auto [r, all] = renderers(192, 108, 2048);
  const long long picture = 192 * 108, occlusion = 96 * 54;
  // the picture with the floor (mesh 1) a backdrop, against it with every pass everywhere;
  // the backdrop pass's lit pixels and the occlusion's pixels
  const auto check = [&](const DrawList& d) {
    DrawList split = d;
    split.meshes[1].backdrop = true;
    EXPECT_EQ(r->render(split).rgba, all->render(split).rgba);
    EXPECT_EQ(all->last_stats().backdrop_lit_px, picture);
    EXPECT_EQ(r->last_stats().picture_px, picture);
    return std::pair{r->last_stats().backdrop_lit_px, r->last_stats().occlusion_px};
  };
  const DrawList ball = ball_on_a_floor();
  const auto [lit, occluded] = check(ball);
  EXPECT_GT(lit, 0);
  EXPECT_LT(4 * lit, picture);  // measured 3705 of 20736
  EXPECT_GT(occluded, 0);
  EXPECT_LT(2 * occluded, occlusion);  // measured 2205 of 5184 (the margins are wide next to this picture)
  // the widest light and occlusion radius the renderer takes: more of the floor, the same picture
  DrawList wide = ball;
  wide.occlusion.radius_m = 1;
  wide.occlusion.strength = 4;
  for (Light& l : wide.lights)
    if (l.casts_shadow) l.angular_diameter_deg = 60;
  EXPECT_GT(check(wide).first, lit);
  // the ball high over the floor under a low light: the shadow far from the ball
  DrawList high = ball;
  for (size_t k = 1; k < high.meshes[0].positions.size(); k += 3) high.meshes[0].positions[k] += 0.6f;
  for (Light& l : high.lights)
    if (l.casts_shadow) l.direction = Vec3f(0.8f, -0.5f, 0.3f).normalized(), l.angular_diameter_deg = 20;
  EXPECT_LT(check(high).first, picture);
  // a light grazing the floor (its shadow as long as the floor): all of it lit and estimated
  DrawList grazing = ball;
  for (Light& l : grazing.lights)
    if (l.casts_shadow) l.direction = Vec3f(0.9f, -0.08f, 0.3f).normalized();
  EXPECT_EQ(check(grazing), std::pair(picture, occlusion));
  // a shiny floor has no one colour (its highlight follows the eye): lit everywhere, the
  // occlusion still kept to its part
  DrawList shiny = ball;
  shiny.materials[1].specular = 0.3f;
  EXPECT_EQ(check(shiny), std::pair(picture, occluded));
  // a two-sided floor seen from its back: one colour too (its back's); with one triangle
  // turned over, two: lit everywhere
  DrawList turned = ball;
  turned.meshes[1].two_sided = true;
  std::swap(turned.meshes[1].indices[1], turned.meshes[1].indices[2]);
  std::swap(turned.meshes[1].indices[4], turned.meshes[1].indices[5]);
  EXPECT_EQ(check(turned).first, lit);
  std::swap(turned.meshes[1].indices[4], turned.meshes[1].indices[5]);
  EXPECT_EQ(check(turned).first, picture);
  // a hard light and no occlusion; an orthographic camera
  DrawList hard = ball;
  hard.occlusion.enabled = false;
  for (Light& l : hard.lights) l.angular_diameter_deg = 0;
  EXPECT_EQ(check(hard).second, 0);
  DrawList ortho = ball;
  ortho.camera.orthographic = true;
  ortho.camera.ortho_half_height_m = 1.2f;
  EXPECT_LT(2 * check(ortho).first, picture);
  // the camera looking down at the floor beside the ball: the shadow's edge in the picture
  DrawList beside = ball;
  beside.camera.position = Vec3f(0.9f, 1.5f, 0.6f), beside.camera.target = Vec3f(0.6f, 0, 0.2f);
  EXPECT_LT(check(beside).first, picture);
  // in a larger picture (the pixels' margins small next to what is measured): no
  // shadow from the ball and a wide occlusion radius, the floor darkened around it alone;
  // a very coarse shadow map (its texels 7 cm wide) under a square high over the floor and
  // a hard light, the map's filter widening the shadow past the square's own
  const auto [rc, all_c] = renderers(768, 432, 8);
  const auto check_close = [&](DrawList d) {
    d.camera.position = Vec3f(1.8f, 2.2f, 2.6f);
    d.camera.target = Vec3f(0, 0.15f, 0);
    d.meshes[1].backdrop = true;
    EXPECT_EQ(rc->render(d).rgba, all_c->render(d).rgba);
    EXPECT_LT(rc->last_stats().backdrop_lit_px, rc->last_stats().picture_px);
  };
  DrawList unshadowed = ball;
  unshadowed.meshes[0].casts_shadow = false;
  unshadowed.occlusion.radius_m = 0.4f;
  unshadowed.occlusion.strength = 2;
  check_close(unshadowed);
  DrawList square_over = hard;
  square_over.meshes[0] = square(Vec3f(0, 0.6f, 0), Vec3f::UnitY(), 0.4f, 0);
  check_close(square_over);
}

// Culling a closed mesh's back faces leaves its picture as it was; a sphere wound inside
// out and marked closed shows its far half's inside instead, so the culling is on
TEST(Renderer, AClosedMeshsBackFacesAreCulledAndThePictureIsTheSame) {
  Renderer r(small(128, 96));
  DrawList open = ball_on_a_floor();
  DrawList closed = open;
  closed.meshes[0].closed = true;
  EXPECT_EQ(r.render(open).rgba, r.render(closed).rgba);
  DrawList inverted = open;
  inverted.meshes[0] = uv_sphere(Vec3f(0, 0.3f, 0), 0.25f, 0, true);
  DrawList inverted_closed = inverted;
  inverted_closed.meshes[0].closed = true;
  EXPECT_NE(r.render(inverted).rgba, r.render(inverted_closed).rgba);
}


// A body whose cap pokes through a cloth square by less than its depth offset is drawn
// behind the cloth; one that pokes through by more still shows; alone, a mesh drawn with
// a depth offset keeps its pixels and its shading
TEST(Renderer, ABodySunkIntoTheClothByLessThanItsDepthOffsetIsDrawnBehindIt) {
  DrawList d;
  Material cloth, body;
  cloth.front_linear = cloth.back_linear = Vec3f(0.8f, 0.1f, 0.1f);
  body.front_linear = Vec3f(0.1f, 0.1f, 0.8f);
  d.materials = {cloth, body};
  d.lights = studio_lights();
  d.background_linear = Vec3f::Zero();
  d.camera.position = Vec3f(0, 0, 2);
  d.camera.target = Vec3f::Zero();
  d.camera.near_m = 0.5f;  // the clip planes fixed: the cases' boxes differ
  d.camera.far_m = 4;
  Renderer r(small(64, 64));
  const auto centre = [](const Image& im) {
    const size_t k = (32 * 64 + 32) * 4;
    return Vec3f(im.rgba[k], im.rgba[k + 1], im.rgba[k + 2]);
  };
  for (const auto& [poke_m, cloth_wins] : {std::pair{0.002f, true}, {0.01f, false}}) {
    DrawList c = d;
    Mesh sheet = square(Vec3f::Zero(), Vec3f::UnitZ(), 0.6f, 0);
    sheet.two_sided = true;
    c.meshes = {sheet, uv_sphere(Vec3f(0, 0, poke_m - 0.2f), 0.2f, 1)};
    const Vec3f plain = centre(r.render(c));
    EXPECT_GT(plain.z(), plain.x()) << poke_m;  // the body's blue pokes through
    c.meshes[1].depth_offset_m = 0.005f;
    const Vec3f offset = centre(r.render(c));
    EXPECT_EQ(offset.x() > offset.z(), cloth_wins) << poke_m;
  }
  DrawList alone = d;
  alone.meshes = {uv_sphere(Vec3f::Zero(), 0.3f, 1)};
  const Image a = r.render(alone);
  alone.meshes[0].depth_offset_m = 0.005f;
  const Image b = r.render(alone);
  EXPECT_EQ(a.rgba, b.rgba);  // moved along its rays from the eye, it covers the same samples
}

}  // namespace
}  // namespace drape::render
