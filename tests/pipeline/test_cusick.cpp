// The drape test: shadow areas, node counts and drape coefficients of shapes with known
// answers, and a run of the bundled drape tester ordering two fabrics by stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/cusick.h"
#include "pipeline/scene/build_simulation.h"
#include "render/image/image.h"
#include "pipeline/scene/scene_error.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

// a fan of triangles around the origin in the x-z plane at height y, its rim at radius
// r(phi); the rim's points, then the centre last
struct Fan {
  Matrix3X x;
  Eigen::Matrix<Index, 3, Eigen::Dynamic> tris;
};

template <class Radius>
Fan fan(Radius r, int n, Real y = 0) {
  Fan f;
  f.x.resize(3, n + 1);
  f.tris.resize(3, n);
  for (int k = 0; k < n; ++k) {
    const Real a = 2 * M_PI * k / n;
    f.x.col(k) = Vec3(r(a) * std::cos(a), y, r(a) * std::sin(a));
    f.tris.col(k) << n, k, (k + 1) % n;
  }
  f.x.col(n) = Vec3(0, y, 0);
  return f;
}

TEST(DrapeTest, ShadowOfADiscHasItsAreaAndNoNodes) {
  const Fan disc = fan([](Real) { return 0.15; }, 720);
  const Shadow s = shadow_of(disc.x, disc.tris, 0, 0, 0.2, 5e-4);
  EXPECT_NEAR(s.area_m2() / (M_PI * 0.15 * 0.15), 1, 0.005);
  for (Real phi : {0.0, 1.0, 2.5, 4.0}) EXPECT_NEAR(s.outer_radius_m(phi), 0.15, 1e-3) << phi;
  EXPECT_EQ(count_nodes(s, 0.005), 0);
  // a flat specimen: DC 1; one hanging straight down, its shadow the support's: DC 0
  const Real disc_area = M_PI * 0.09 * 0.09, specimen = M_PI * 0.15 * 0.15;
  EXPECT_NEAR(drape_coefficient(s.area_m2(), disc_area, specimen), 1, 0.01);
  EXPECT_EQ(drape_coefficient(disc_area, disc_area, specimen), 0);
  // either winding covers (a fold seen from above is turned over)
  Fan flipped = disc;
  flipped.tris.row(1).swap(flipped.tris.row(2));
  EXPECT_EQ(shadow_of(flipped.x, flipped.tris, 0, 0, 0.2, 5e-4).area_m2(), s.area_m2());
}

TEST(DrapeTest, CountsTheFoldsOfAStarShapedShadow) {
  // r = 0.12 + 0.02 cos(n phi): n nodes standing 4 cm above their valleys; a shallow
  // 2 mm ripple under the 5 mm threshold counts none
  for (int n : {4, 5, 6, 8, 11}) {
    const Fan star = fan([n](Real a) { return 0.12 + 0.02 * std::cos(n * a); }, 1440);
    const Shadow s = shadow_of(star.x, star.tris, 0, 0, 0.2, 5e-4);
    EXPECT_EQ(count_nodes(s, 0.005), n) << n;
    // area of the polar curve: pi (2 r0^2 + a^2) / 2 ... = pi (r0^2 + a^2 / 2)
    EXPECT_NEAR(s.area_m2() / (M_PI * (0.12 * 0.12 + 0.02 * 0.02 / 2)), 1, 0.01) << n;
  }
  const Fan ripple = fan([](Real a) { return 0.12 + 0.001 * std::cos(7 * a); }, 1440);
  EXPECT_EQ(count_nodes(shadow_of(ripple.x, ripple.tris, 0, 0, 0.2, 5e-4), 0.005), 0);
}

TEST(DrapeTest, BadInputsAreErrors) {
  const Fan disc = fan([](Real) { return 0.1; }, 64);
  EXPECT_THROW(shadow_of(disc.x, disc.tris, 0, 0, 0.2, 0), std::invalid_argument);
  EXPECT_THROW(shadow_of(disc.x, disc.tris, 0, 0, 1e-4, 5e-4), std::invalid_argument);
  EXPECT_THROW(drape_coefficient(0.05, 0.0, 0.07), std::invalid_argument);
  EXPECT_THROW(drape_coefficient(0.05, 0.07, 0.07), std::invalid_argument);
  test::TempDir dir;
  fs::create_directories(dir.path() / "scenes");
  fs::copy(std::string(DRAPE_SOURCE_DIR) + "/scenes/drape_tester", dir.path() / "scenes/drape_tester",
           fs::copy_options::recursive);
  fs::copy(std::string(DRAPE_SOURCE_DIR) + "/scenes/fabrics", dir.path() / "scenes/fabrics");
  const SceneDesc scene = parse_scene_file((dir.path() / "scenes/drape_tester/scene.toml").string());
  CusickOptions o;
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  o.fabrics = {};
  EXPECT_THROW(run_cusick(scene, o), std::invalid_argument);
  o.fabrics = {"silk", "chiffon"};  // found missing before silk runs
  try {
    run_cusick(scene, o);
    FAIL() << "an unknown preset ran";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("fabrics/chiffon.toml"), std::string::npos) << e.what();
  }
  o.fabrics = {"silk"};
  o.support_radius_m = 0.2;  // wider than the 30 cm specimen
  EXPECT_THROW(run_cusick(scene, o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "out/drape_test/table.md"));
}

// the bundled drape tester and the presets copied under dir/scenes, at 1 cm, each edit
// (old text, new text) applied to its scene; returns the scene file
fs::path tester_copy(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  fs::create_directories(dir / "scenes");
  fs::copy(std::string(DRAPE_SOURCE_DIR) + "/scenes/drape_tester", dir / "scenes/drape_tester",
           fs::copy_options::recursive);
  fs::copy(std::string(DRAPE_SOURCE_DIR) + "/scenes/fabrics", dir / "scenes/fabrics");
  const fs::path file = dir / "scenes/drape_tester/scene.toml";
  std::string text = test::replace_once(test::read_text(file), "spacing_m = 0.005", "spacing_m = 0.01");
  for (const auto& [from, to] : edits) text = test::replace_once(text, from, to);
  write_file_atomic(file, text);
  return file;
}

TEST(DrapeTest, TheSoftKnitDrapesLowerThanTheStiffShirtingOnTheBundledTester) {
  // the bundled drape tester at 1 cm spacing for 2 s: the jersey knit (bending length
  // 1.25-1.5 cm, stretching a hundred times more) falls into deeper folds than cotton
  // shirting (2.0 cm); every DC lies between 0 and 1. (The specimen, a pattern without
  // seams, drapes from the start: gravity once stayed at the assembly stage's zero.)
  test::TempDir dir;
  const SceneDesc scene = parse_scene_file(tester_copy(dir.path(), {{"duration_s = 4.0", "duration_s = 2.0"}}).string());
  CusickOptions o;
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  o.fabrics = {"jersey_knit", "cotton_shirting"};
  const std::vector<CusickRow> rows = run_cusick(scene, o);
  ASSERT_EQ(rows.size(), 2u);
  for (const CusickRow& r : rows) {
    EXPECT_GT(r.drape_coefficient, 0) << r.fabric;
    EXPECT_LT(r.drape_coefficient, 1) << r.fabric;
    // the 6 cm overhang fell over the disc's edge: a third of it at least (measured 5-6 cm)
    EXPECT_GT(r.lowest_drop_m, 0.02) << r.fabric;
    EXPECT_GE(r.nodes, 3) << r.fabric;  // a fold pattern, not a cone (measured 3 and 8)
    std::printf("[ drape ] %s: DC %.3f, %d nodes, drop %.3f m, end speed %.4f m/s\n", r.fabric.c_str(), r.drape_coefficient, r.nodes, r.lowest_drop_m, r.max_speed_m_s);
  }
  // the knit's DC below shirting's by a margin far above the grid's 0.05-0.08 scatter
  // between uniform and 4-boundary grids (measured 0.35 and 0.80)
  EXPECT_LT(rows[0].drape_coefficient + 0.1, rows[1].drape_coefficient);
  // shirting's B = 0.10 gf.cm^2/cm at 0.125 kg/m^2: (B / w g)^(1/3) = 2 cm exactly
  EXPECT_NEAR(rows[1].bending_length_weft_cm, 2.0, 1e-9);
  for (const char* f : {"table.md", "table.csv", "shadows.png", "drapes.png"})
    EXPECT_TRUE(fs::exists(dir.path() / "out/drape_test" / f)) << f;
  const render::Image pictures = render::read_image_file((dir.path() / "out/drape_test/drapes.png").string());
  EXPECT_EQ(pictures.width, 2 * kCusickView);  // a column per preset
  EXPECT_EQ(pictures.height, 2 * kCusickView + 50);
  const std::string md = test::read_text(dir.path() / "out/drape_test/table.md");
  EXPECT_NE(md.find("| jersey_knit |"), std::string::npos) << md;
}

// The top view is the shadow's square seen orthographically: the flat specimen at the
// start (a 29.7 cm circle) spans its diameter in pixels across the middle row, the
// corners show the floor; the three-quarter view has the cloth in its middle
TEST(DrapeTest, TheTopViewShowsTheSpecimenAtTheShadowsScale) {
  const SceneDesc scene = parse_scene_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/drape_tester/scene.toml");
  const auto sim = build_simulation(scene);
  const Matrix3X& x = sim->state().x_m;
  const Real cx = x.row(0).mean(), cz = x.row(2).mean(), half = 0.2;
  const Real radius = std::sqrt(sim->model().area_m2.sum() / M_PI);
  render::RenderSettings rs;
  rs.width = rs.height = kCusickView;
  render::Renderer renderer(rs);
  // the cloth's colours (red front, beige back) are warm; the floor and support are grey
  const auto warm = [](const render::Image& img, int px, int py) {
    const std::uint8_t* p = &img.rgba[(size_t(py) * size_t(img.width) + size_t(px)) * 4];
    return int(p[0]) - int(p[2]) > 20;
  };
  const render::Image top =
      render_cusick_view(renderer, scene, sim->model(), x, CusickView::top, cx, cz, half);
  ASSERT_EQ(top.width, kCusickView);
  int across = 0;
  for (int px = 0; px < kCusickView; ++px) across += warm(top, px, kCusickView / 2) ? 1 : 0;
  const Real expected = 2 * radius / (2 * half) * kCusickView;  // 238 pixels
  EXPECT_NEAR(across, expected, 3) << radius;
  int down = 0;
  for (int py = 0; py < kCusickView; ++py) down += warm(top, kCusickView / 2, py) ? 1 : 0;
  EXPECT_NEAR(down, expected, 3);
  EXPECT_FALSE(warm(top, 2, 2));
  EXPECT_FALSE(warm(top, kCusickView - 3, kCusickView - 3));
  const render::Image quarter =
      render_cusick_view(renderer, scene, sim->model(), x, CusickView::three_quarter, cx, cz, half);
  EXPECT_TRUE(warm(quarter, kCusickView / 2, kCusickView / 2));
}

// The jersey knit on the uniform grid clipped to the circle: its boundary cells squashed
// onto the outline are too narrow for the links to carry a knit (shear rigidity 0.9 of the
// weft's tensile stiffness), so they get membrane elements; the specimen drapes as it does
// on the 4-boundary grid, whose cells all fit the links (at 1 cm for 4 s: DC 0.310 with 12
// membrane cells against 0.345; at 7 mm 0.308 against 0.330)
TEST(DrapeTest, TheKnitDrapesAlikeOnTheClippedGridWithMembraneCellsAndOnTheFourBoundaryGrid) {
  test::TempDir dir;
  SceneDesc scene = parse_scene_file(tester_copy(dir.path(), {{"off_grain_cells = \"nearest\"", ""}}).string());
  EXPECT_EQ(scene.garment->off_grain_cells, PanelSpec::OffGrainCells::membrane);  // the default
  CusickOptions o;
  o.quiet = true;
  o.fabrics = {"jersey_knit"};
  Real dc[2] = {0, 0};
  for (int grid = 0; grid < 2; ++grid) {
    scene.garment->mesh = grid == 0 ? GarmentDesc::Mesh::uniform : GarmentDesc::Mesh::coons;
    o.output_dir = (dir.path() / (grid == 0 ? "uniform" : "coons")).string();
    const std::vector<CusickRow> rows = run_cusick(scene, o);
    ASSERT_EQ(rows.size(), 1u);
    dc[grid] = rows[0].drape_coefficient;
    EXPECT_LT(rows[0].max_speed_m_s, 0.01) << grid;  // settled (measured 0.4 and 0.2 mm/s)
    EXPECT_LT(rows[0].max_stretch_pct, 8) << grid;    // a knit stretches (measured 6.3 and 3.9 %)
    std::printf("[ drape ] jersey_knit, %s grid: DC %.3f, %d nodes, max stretch %.2f %%\n",
                grid == 0 ? "uniform" : "4-boundary", rows[0].drape_coefficient, rows[0].nodes, rows[0].max_stretch_pct);
  }
  // the same fabric on two grids, within the 0.05-0.08 scatter the links alone give
  EXPECT_NEAR(dc[0], dc[1], 0.06);
  EXPECT_GT(dc[0], 0.2);
  EXPECT_LT(dc[0], 0.45);
  // and the uniform grid does have membrane cells, which "error" refuses
  scene.garment->mesh = GarmentDesc::Mesh::uniform;
  scene.garment->off_grain_cells = PanelSpec::OffGrainCells::error;
  scene.sheet.fabric = load_fabric_file(fabric_preset_file(scene.path, "jersey_knit"), &scene.sheet.fabric);
  EXPECT_THROW(build_simulation(scene), std::invalid_argument);
}

// --repeats: runs after the first lay the specimen 1 mm off the support's centre, each in a
// new direction (0, 120, 240 degrees, then 2 mm); the row's DC is the mean over the runs,
// the first run is the unshifted one (bit for bit a single run), and the table says so
TEST(DrapeTest, RepeatsLayTheSpecimenOffCentreAndReportTheMeanAndTheRange) {
  EXPECT_EQ(cusick_repeat_shift_m(1, 0.001), Vec2(0, 0));
  EXPECT_NEAR((cusick_repeat_shift_m(2, 0.001) - Vec2(0.001, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((cusick_repeat_shift_m(3, 0.001) - Vec2(-0.0005, 0.0005 * std::sqrt(3.0))).norm(), 0, 1e-15);
  EXPECT_NEAR((cusick_repeat_shift_m(4, 0.001) - Vec2(-0.0005, -0.0005 * std::sqrt(3.0))).norm(), 0, 1e-15);
  EXPECT_NEAR((cusick_repeat_shift_m(5, 0.001) - Vec2(0.002, 0)).norm(), 0, 1e-15);
  test::TempDir dir;
  const SceneDesc scene = parse_scene_file(tester_copy(dir.path(), {{"duration_s = 4.0", "duration_s = 1.0"}}).string());
  CusickOptions o;
  o.quiet = true;
  o.pictures = false;
  o.fabrics = {"silk"};
  o.output_dir = (dir.path() / "one").string();
  const std::vector<CusickRow> one = run_cusick(scene, o);
  o.repeats = 3;
  o.output_dir = (dir.path() / "three").string();
  const std::vector<CusickRow> three = run_cusick(scene, o);
  ASSERT_EQ(one.size(), 1u);
  ASSERT_EQ(three.size(), 1u);
  ASSERT_EQ(three[0].repeat_dc.size(), 3u);
  ASSERT_EQ(three[0].repeat_nodes.size(), 3u);
  EXPECT_EQ(three[0].repeat_dc[0], one[0].drape_coefficient);  // the first run is the unshifted one
  EXPECT_EQ(three[0].nodes, one[0].nodes);
  EXPECT_NEAR(three[0].drape_coefficient, (three[0].repeat_dc[0] + three[0].repeat_dc[1] + three[0].repeat_dc[2]) / 3,
              1e-15);
  // the same fabric: within the up to 6 points a millimetre of placement moved a run on this
  // tester (scenes/drape_tester/README.md, "Repeats"; measured here within 2.4)
  for (Real dc : three[0].repeat_dc) EXPECT_NEAR(dc, one[0].drape_coefficient, 0.06);
  // laid elsewhere, the specimen settles differently (measured 0.611, 0.635, 0.628)
  EXPECT_NE(three[0].repeat_dc[1], three[0].repeat_dc[0]);
  EXPECT_NE(three[0].repeat_dc[2], three[0].repeat_dc[0]);
  std::printf("[ drape ] silk at 1 cm, 1 s, 3 runs: DC %.3f, %.3f, %.3f\n", three[0].repeat_dc[0],
              three[0].repeat_dc[1], three[0].repeat_dc[2]);
  const std::string md = test::read_text(dir.path() / "three/drape_test/table.md");
  EXPECT_NE(md.find("3 runs per fabric"), std::string::npos) << md;
  EXPECT_NE(md.find("| DC min / max |"), std::string::npos) << md;
  const std::string csv = test::read_text(dir.path() / "three/drape_test/table.csv");
  EXPECT_NE(csv.find(",runs,dc_min,dc_max\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("silk,"), std::string::npos) << csv;
  // out of range: refused before any run, nothing written
  for (int bad : {0, 21}) {
    CusickOptions b = o;
    b.repeats = bad;
    b.output_dir = (dir.path() / "bad").string();
    EXPECT_THROW(run_cusick(scene, b), std::invalid_argument) << bad;
  }
  for (const auto& [runs, shift] : {std::pair{3, -0.001}, std::pair{20, 0.002}}) {
    // a negative shift; 20 runs of 2 mm would take the last 14 mm off the centre
    CusickOptions b = o;
    b.repeats = runs;
    b.repeat_shift_m = shift;
    b.output_dir = (dir.path() / "bad").string();
    EXPECT_THROW(run_cusick(scene, b), std::invalid_argument) << runs << " " << shift;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

// in_plane = "membrane": every cell's in-plane stiffness by its two triangles, which fold
// freely along their shared edge where the links' shear diagonals resist a diagonal fold
// (sim/fabric/README.md, "Diagonal folds"); silk then drapes lower on the bundled tester
// (at 1 cm for 2 s: measured DC 0.613 with the links, 0.544 with the triangles, 7 nodes each)
TEST(DrapeTest, SilkOnMembraneTrianglesDrapesLowerThanOnTheLinks) {
  test::TempDir dir;
  CusickOptions o;
  o.quiet = true;
  o.fabrics = {"silk"};
  Real dc[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const fs::path scene_dir = dir.path() / (k == 0 ? "links" : "membrane");
    const SceneDesc scene = parse_scene_file(
        tester_copy(scene_dir, {{"duration_s = 4.0", "duration_s = 2.0"},
                                {"off_grain_cells = \"nearest\"", k == 0 ? "in_plane = \"links\"" : "in_plane = \"membrane\""}})
            .string());
    EXPECT_EQ(scene.garment->in_plane, k == 0 ? PanelSpec::InPlane::links : PanelSpec::InPlane::membrane);
    o.output_dir = (scene_dir / "out").string();
    const std::vector<CusickRow> rows = run_cusick(scene, o);
    ASSERT_EQ(rows.size(), 1u);
    dc[k] = rows[0].drape_coefficient;
    std::printf("[ drape ] silk, in_plane %s: DC %.3f, %d nodes\n", k == 0 ? "links" : "membrane", dc[k], rows[0].nodes);
  }
  // at least 4 points lower (measured 6.9), far past what the solver's path moves silk's
  // DC on this tester (0.1 point, scenes/drape_tester/README.md, the AMG row), and not
  // under the 20 % that measured silks start at (the same README)
  EXPECT_LT(dc[1] + 0.04, dc[0]);
  EXPECT_GT(dc[1], 0.2);
}

}  // namespace
}  // namespace drape
