// Strain and distance maps: known stretches and distances give the scale's colours.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/draw/data_map.h"
#include "pipeline/jobs/render.h"
#include "render/image/annotate.h"
#include "render/image/compare.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;
using test::run_drape;

// a flat rest layout of nu x nv nodes at spacing h (m), two triangles per cell
MeshFrame flat_sheet(int nu, int nv, Real h) {
  MeshFrame f;
  f.positions_m.resize(3, nu * nv);
  f.uv_m.resize(2, nu * nv);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      f.uv_m.col(j * nu + i) = Vec2(i * h, j * h);
      f.positions_m.col(j * nu + i) = Vec3(i * h, j * h, 0);
    }
  f.triangles.resize(3, 2 * (nu - 1) * (nv - 1));
  Index t = 0;
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const Index a = j * nu + i, b = a + 1, c = a + nu, d = c + 1;
      f.triangles.col(t++) = Eigen::Matrix<Index, 3, 1>(a, b, d);
      f.triangles.col(t++) = Eigen::Matrix<Index, 3, 1>(a, d, c);
    }
  return f;
}

// positions stretched by (1 + ex) along the layout's x and (1 + ey) along y, then turned
// and moved (a rigid motion changes no stretch)
void stretch(MeshFrame& f, Real ex, Real ey, const Vec3& at) {
  const Eigen::Matrix<Real, 3, 3> turn = rotation_from_degrees(Vec3(30, -20, 10));
  for (Index p = 0; p < f.positions_m.cols(); ++p)
    f.positions_m.col(p) = at + turn * Vec3((1 + ex) * f.uv_m(0, p), (1 + ey) * f.uv_m(1, p), 0);
}

TEST(DataMap, UniformStretchGivesItsPercentAtEveryVertexAlongTheGrain) {
  MeshFrame f = flat_sheet(9, 7, 0.05);
  stretch(f, 0.03, 0.01, Vec3(0.2, 1.0, -0.3));
  SceneDesc scene;
  for (const auto& [kind, want] : {std::pair{MapKind::stretch, 3.0}, {MapKind::stretch_weft, 3.0}, {MapKind::stretch_warp, 1.0}})
    for (const double v : map_values(scene, f, kind, 0)) EXPECT_NEAR(v, want, 1e-9) << map_title(kind);
  // cut at 90 degrees: the weft runs along the layout's y
  scene.sheet.grain_angle_deg = 90;
  for (const double v : map_values(scene, f, MapKind::stretch_weft, 0)) EXPECT_NEAR(v, 1.0, 1e-9);
  for (const double v : map_values(scene, f, MapKind::stretch_warp, 0)) EXPECT_NEAR(v, 3.0, 1e-9);
  // 45 degrees: |F d| - 1 = sqrt(1.03^2 + 1.01^2) / sqrt(2) - 1
  scene.sheet.grain_angle_deg = 45;
  const double bias = 100 * (std::sqrt((1.03 * 1.03 + 1.01 * 1.01) / 2) - 1);
  for (const double v : map_values(scene, f, MapKind::stretch_weft, 0)) EXPECT_NEAR(v, bias, 1e-9);
  // no rest layout: an error
  f.uv_m.resize(2, 0);
  EXPECT_THROW(map_values(scene, f, MapKind::stretch, 0), std::invalid_argument);
}

TEST(DataMap, DistanceIsToTheNearestSphereOrMeshSurfaceInMillimetres) {
  test::TempDir dir;
  // a 10 cm cube [0, 0.1]^3 as OBJ and a sphere of 0.1 m at x = 1
  std::ofstream(dir.path() / "cube.obj") << "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0 0.1 0.1\nv 0.1 0.1 0.1\n"
                                            "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\n"
                                            "f 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  const fs::path scene_file = test::write_scene(
      dir.path(), "near", test::small_scene_text() + "\n[[colliders]]\ntype = \"mesh\"\nfile = \"../cube.obj\"\nunits = \"m\"\n"
                                                     "\n[[colliders]]\ntype = \"sphere\"\ncenter_m = [1.0, 0.0, 0.0]\nradius_m = 0.1\n");
  const SceneDesc scene = parse_scene_file(scene_file.string());
  MeshFrame f;
  f.positions_m.resize(3, 4);
  f.positions_m.col(0) = Vec3(0.05, 0.13, 0.05);   // 30 mm above the cube's top face
  f.positions_m.col(1) = Vec3(0.12, 0.12, 0.05);   // beside an edge: sqrt(2) x 20 mm
  f.positions_m.col(2) = Vec3(1.0, 0.125, 0.0);    // 25 mm above the sphere
  f.positions_m.col(3) = Vec3(0.5, 0.05, 0.05);    // 400 mm from both: capped at 50
  const std::vector<double> d = map_values(scene, f, MapKind::distance, 0, 50);
  // assimp reads the cube in single precision: 0.1 m is off by 1.5e-9 m
  EXPECT_NEAR(d[0], 30, 1e-5);
  EXPECT_NEAR(d[1], std::sqrt(2.0) * 20, 1e-5);
  EXPECT_NEAR(d[2], 25, 1e-9);
  EXPECT_EQ(d[3], 50);
  SceneDesc bare = scene;
  bare.colliders.clear();
  EXPECT_THROW(map_values(bare, f, MapKind::distance, 0), std::invalid_argument);
}

TEST(DataMap, ColourScaleRunsThroughItsStopsAndClamps) {
  EXPECT_EQ(render::map_color_srgb(-1), render::map_color_srgb(0));
  EXPECT_EQ(render::map_color_srgb(2), render::map_color_srgb(1));
  EXPECT_TRUE(render::map_color_srgb(0.6f).isApprox(render::Vec3f(0.1f, 0.85f, 0.15f)));  // the green stop
  const render::Vec3f mid = render::map_color_srgb(0.7f);  // halfway green -> yellow
  EXPECT_TRUE(mid.isApprox(render::Vec3f(0.55f, 0.875f, 0.075f))) << mid.transpose();
}

// the end-to-end check: a cached sheet stretched 3 % everywhere, drawn with the 0..5 %
// scale, shows the scale's colour for 3 % (t = 0.6) over its whole area
TEST(DataMap, AStillOfAUniformlyStretchedSheetShowsTheScalesColourForItsStrain) {
  test::TempDir dir;
  test::write_scene(dir.path(), "flat",
                    test::replace_once(test::small_scene_text(), "corners = [\"top_left\", \"top_right\"]",
                                       "corners = [\"top_left\", \"top_right\", \"bottom_left\", \"bottom_right\"]") +
                        "\n[render]\nwidth_px = 400\nheight_px = 180\n");
  ASSERT_EQ(run_drape("simulate flat/scene.toml -q", dir.path()).exit_code, 0);
  const fs::path frame_file = dir.path() / "output/flat/cache/frame_0003.obj";
  MeshFrame f = read_obj_frame(frame_file);
  // the same sheet, in place, stretched 3 % along its width
  const Vec3 centre = f.positions_m.rowwise().mean();
  const Vec2 uv_centre = f.uv_m.rowwise().mean();
  for (Index p = 0; p < f.positions_m.cols(); ++p)
    f.positions_m.col(p) = centre + Vec3(1.03 * (f.uv_m(0, p) - uv_centre.x()), f.uv_m(1, p) - uv_centre.y(), 0);
  write_obj_frame(frame_file, f, "stretched 3 %");
  test::CommandResult r = run_drape(
      "still flat/scene.toml --frame 3 --camera front --map stretch --map-max 5 --no-legend -o m.png", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const render::Image img = render::read_png_file((dir.path() / "m.png").string());
  const render::Vec3f want = render::map_color_srgb(0.6f) * 255.0f;
  long exact = 0, other_map = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      const float d = std::max({std::abs(p[0] - want[0]), std::abs(p[1] - want[1]), std::abs(p[2] - want[2])});
      exact += d <= 1.0f ? 1 : 0;
      // any other strong map colour (the scale's ends) would mean a wrong value somewhere
      const render::Vec3f lo = render::map_color_srgb(0) * 255.0f, hi = render::map_color_srgb(1) * 255.0f;
      for (const render::Vec3f& c : {lo, hi})
        other_map += std::max({std::abs(p[0] - c[0]), std::abs(p[1] - c[1]), std::abs(p[2] - c[2])}) <= 1.0f ? 1 : 0;
    }
  // the sheet (0.5 m x 0.4 m) covers thousands of pixels at this framing
  EXPECT_GT(exact, 2000) << "pixels of the 3 % colour";
  EXPECT_EQ(other_map, 0);
  // with the legend: the picture gains it
  r = run_drape("still flat/scene.toml --frame 3 --camera front --map stretch --map-max 5 -o legend.png", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const render::Image with = render::read_png_file((dir.path() / "legend.png").string());
  const render::CompareResult diff = render::compare_images(with, img, {});
  EXPECT_FALSE(diff.same_pixels);  // the legend was drawn
  // where it hides none of the cloth (the frame leaves room beside the sheet): every
  // pixel of the 3 % colour is still there
  long kept = 0;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const std::uint8_t* p = with.pixel(x, y);
      kept += std::max({std::abs(p[0] - want[0]), std::abs(p[1] - want[1]), std::abs(p[2] - want[2])}) <= 1.0f ? 1 : 0;
    }
  EXPECT_EQ(kept, exact);
  // bad input: an unknown map, a scale upside down, a distance map without a body
  EXPECT_EQ(run_drape("still flat/scene.toml --map heat -o x.png", dir.path()).exit_code, 2);
  r = run_drape("still flat/scene.toml --map stretch --map-min 5 --map-max 2 -o x.png", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_drape("still flat/scene.toml --map distance -o x.png", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no body"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "x.png"));
}

}  // namespace
}  // namespace drape
