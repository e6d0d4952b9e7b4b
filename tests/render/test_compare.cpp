// Image comparison: what it must pass (the same picture, a re-render) and what it must
// catch at its default thresholds (one pixel, a 0.2 degree rotation, a 2 % colour shift).
#include <gtest/gtest.h>

#include <cmath>

#include "render/gl/renderer.h"
#include "render/image/compare.h"

namespace drape::render {
namespace {

// a wavy sheet (a cloth-like surface with shading gradients and a silhouette) over a
// ground square, lit with a shadow, seen in perspective; `roll_deg` turns the camera
// about its axis, `albedo_scale` scales the sheet's colour
DrawList wavy_scene(float roll_deg, float albedo_scale) {
  DrawList d;
  Material cloth;
  cloth.front_linear = Vec3f(0.55f, 0.12f, 0.09f) * albedo_scale;
  cloth.back_linear = Vec3f(0.6f, 0.5f, 0.4f) * albedo_scale;
  Material ground;
  ground.front_linear = Vec3f(0.3f, 0.3f, 0.28f);
  d.materials = {cloth, ground};
  Mesh sheet;
  const int n = 40;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = -0.5f + float(i) / n, z = -0.5f + float(j) / n;
      const float y = 0.6f + 0.08f * std::sin(9.0f * x) * std::cos(7.0f * z) - 0.3f * x * x;
      sheet.positions.insert(sheet.positions.end(), {x, y, z});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n + 1), e = c + 1;
      sheet.indices.insert(sheet.indices.end(), {a, c, b, b, c, e});
    }
  sheet.two_sided = true;
  Mesh floor;
  floor.material = 1;
  floor.positions = {-2, 0, -2, 2, 0, -2, 2, 0, 2, -2, 0, 2};
  floor.normals = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  floor.indices = {0, 2, 1, 0, 3, 2};
  d.meshes = {sheet, floor};
  Light key;
  key.direction = Vec3f(-0.4f, -1.0f, -0.3f).normalized();
  key.casts_shadow = true;
  d.lights = {key};
  d.camera.position = Vec3f(0.9f, 1.2f, 1.8f);
  d.camera.target = Vec3f(0, 0.45f, 0);
  const Vec3f axis = (d.camera.target - d.camera.position).normalized();
  d.camera.up = Eigen::AngleAxisf(roll_deg * float(M_PI) / 180.0f, axis) * Vec3f::UnitY();
  d.camera.fov_y_deg = 40;
  return d;
}

Image render_scene(const DrawList& d) {
  RenderSettings s;
  s.width = 320;
  s.height = 180;
  Renderer r(s);
  return r.render(d);
}

Image flat(int w, int h, std::uint8_t v) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(static_cast<size_t>(w * h * 4), v);
  return img;
}

TEST(Compare, IdenticalImagesPassWithInfinitePsnr) {
  const Image a = render_scene(wavy_scene(0, 1));
  const CompareResult r = compare_images(a, a, {});
  EXPECT_TRUE(r.pass()) << r.summary();
  EXPECT_TRUE(r.same_pixels);
  EXPECT_TRUE(std::isinf(r.psnr_db));
  EXPECT_EQ(r.max_channel_diff, 0);
  EXPECT_DOUBLE_EQ(r.min_window_ssim, 1.0);
}

TEST(Compare, AReRenderPasses) {
  // renderer noise: a second renderer (its own context) drawing the same list
  const Image a = render_scene(wavy_scene(0, 1));
  const Image b = render_scene(wavy_scene(0, 1));
  const CompareResult r = compare_images(b, a, {});
  EXPECT_TRUE(r.pass()) << r.summary();
}

TEST(Compare, OnePixelChangeIsCaught) {
  const Image a = render_scene(wavy_scene(0, 1));
  Image b = a;
  // one pixel of the backdrop turned red
  std::uint8_t* p = &b.rgba[(static_cast<size_t>(10) * 320 + 10) * 4];
  p[0] = 255;
  p[1] = 0;
  p[2] = 0;
  const CompareResult r = compare_images(b, a, {});
  EXPECT_FALSE(r.pass()) << r.summary();
  EXPECT_EQ(r.pixels_over, 1);
  EXPECT_NEAR(r.fraction_over, 1.0 / (320 * 180), 1e-12);
  // analytic PSNR: one pixel's squared error spread over every channel of every pixel
  const int d0 = 255 - a.pixel(10, 10)[0], d1 = a.pixel(10, 10)[1], d2 = a.pixel(10, 10)[2];
  const double mse = double(d0 * d0 + d1 * d1 + d2 * d2) / (3.0 * 320 * 180);
  EXPECT_NEAR(r.psnr_db, 10 * std::log10(255.0 * 255.0 / mse), 1e-9);
  // the worst window holds the changed pixel
  EXPECT_LE(r.min_ssim_x, 10);
  EXPECT_GT(r.min_ssim_x + 8, 10);
  EXPECT_LE(r.min_ssim_y, 10);
  EXPECT_GT(r.min_ssim_y + 8, 10);
}

TEST(Compare, ATwoTenthsDegreeRotationIsCaught) {
  const Image a = render_scene(wavy_scene(0, 1));
  const Image b = render_scene(wavy_scene(0.2f, 1));
  const CompareResult r = compare_images(b, a, {});
  std::printf("0.2 degree roll: %s\n", r.summary().c_str());
  EXPECT_FALSE(r.pass()) << r.summary();
  // mean SSIM alone would have let it through (docs/rendering.md: 0.9993 for a visible rotation)
  EXPECT_GT(r.mean_ssim, 0.99) << r.summary();
}

TEST(Compare, ATwoPercentColourShiftIsCaught) {
  const Image a = render_scene(wavy_scene(0, 1));
  const Image b = render_scene(wavy_scene(0, 0.98f));
  const CompareResult r = compare_images(b, a, {});
  std::printf("2 %% darker albedo: %s\n", r.summary().c_str());
  EXPECT_FALSE(r.pass()) << r.summary();
}

TEST(Compare, ThresholdsDecideAndNameWhatFailed) {
  const Image a = flat(64, 64, 100);
  Image b = a;
  for (size_t i = 0; i < b.rgba.size(); i += 4) b.rgba[i] = 103;  // red +3 everywhere
  CompareThresholds t;
  CompareResult r = compare_images(b, a, t);
  EXPECT_FALSE(r.pass());
  EXPECT_EQ(r.max_channel_diff, 3);
  EXPECT_DOUBLE_EQ(r.fraction_over, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_abs_diff, 1.0);
  EXPECT_NEAR(r.psnr_db, 10 * std::log10(255.0 * 255.0 / 3.0), 1e-9);  // MSE = 9 / 3
  ASSERT_FALSE(r.failures.empty());
  EXPECT_NE(r.failures[0].find("over tolerance 2"), std::string::npos) << r.summary();
  // a looser tolerance and PSNR floor let the same pair through
  t.channel_tolerance = 3;
  t.min_psnr_db = 40;
  r = compare_images(b, a, t);
  EXPECT_TRUE(r.pass()) << r.summary();
}

TEST(Compare, BadInputsAreRejected) {
  EXPECT_THROW(compare_images(flat(8, 8, 0), flat(8, 9, 0), {}), std::invalid_argument);
  EXPECT_THROW(compare_images(Image{}, Image{}, {}), std::invalid_argument);
  CompareThresholds t;
  t.max_fraction_over = 2;
  EXPECT_THROW(validate(t), std::invalid_argument);
  t = {};
  t.channel_tolerance = 300;
  EXPECT_THROW(validate(t), std::invalid_argument);
  t = {};
  t.ssim_window_px = 1;
  EXPECT_THROW(validate(t), std::invalid_argument);
  EXPECT_THROW(read_png_file("/nonexistent/frame.png"), std::invalid_argument);
}

TEST(DifferenceImage, EqualPixelsAreDimGreyAndDifferencesColoured) {
  Image a = flat(4, 4, 200);
  Image b = a;
  b.rgba[(5 * 4) + 1] = 190;  // pixel (1, 1), green -10
  const Image d = difference_image(b, a, 16);
  const std::uint8_t* same = d.pixel(0, 0);
  EXPECT_EQ(same[0], same[1]);
  EXPECT_EQ(same[1], same[2]);
  EXPECT_EQ(same[0], 50);  // a quarter of the expected grey
  const std::uint8_t* diff = d.pixel(1, 1);
  EXPECT_EQ(diff[0], 255);  // 10 x 16 x 4 = 640: on the red -> yellow leg
  EXPECT_EQ(diff[1], 130);
  EXPECT_EQ(diff[2], 0);
  const Image strip = side_by_side(a, b, d);
  EXPECT_EQ(strip.width, 3 * 4 + 8);
  EXPECT_EQ(strip.height, 4);
  EXPECT_EQ(strip.pixel(4 + 4 + 1, 1)[1], 190);  // the actual image is the middle panel
}

}  // namespace
}  // namespace drape::render
