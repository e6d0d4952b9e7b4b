// The bundled scenes: valid, and their physics where it has a known answer.
#include <gtest/gtest.h>

#include <functional>

#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "sim/fabric/fabric.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

std::string scene_path(const std::string& name) {
  return std::string(DRAPE_SOURCE_DIR) + "/scenes/" + name + "/scene.toml";
}

// every bundled scene parses and builds its simulation (garments: meshed and seamed)
TEST(BundledScenes, EverySceneParsesAndBuilds) {
  int scenes = 0, garments = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(DRAPE_SOURCE_DIR) + "/scenes")) {
    const auto file = e.path() / "scene.toml";
    if (!std::filesystem::exists(file)) continue;
    SCOPED_TRACE(file.string());
    const SceneDesc s = parse_scene_file(file.string());
    const auto sim = build_simulation(s);
    EXPECT_GT(sim->model().num_particles, 0);
    EXPECT_GT(sim->stable_step_s(), 0);
    if (s.garment) {
      ++garments;
      EXPECT_EQ(sim->model().panels.size(), s.garment->panels.size());
    }
    ++scenes;
  }
  EXPECT_GE(scenes, 8);
  EXPECT_GE(garments, 3);
}

TEST(BundledScenes, HangingSheetMatchesTheIssue) {
  const SceneDesc s = parse_scene_file(scene_path("hanging_sheet"));
  EXPECT_EQ(s.sheet.count_u, 40);
  EXPECT_EQ(s.sheet.count_v, 40);
  EXPECT_EQ(s.sheet.width_m, 1.0);
  EXPECT_EQ(s.sheet.height_m, 1.0);
  EXPECT_EQ(s.frame_count(), 96);
  EXPECT_TRUE(s.colliders.empty());
  const auto sim = build_simulation(s);
  // pinned at its two top corners
  EXPECT_EQ(sim->model().pinned[40 * 39], 1);
  EXPECT_EQ(sim->model().pinned[40 * 40 - 1], 1);
  EXPECT_LE(sim->step_s(), sim->stable_step_s());
}

TEST(FabricPresets, EveryPresetLoadsWithItsSourcedValuesInSi) {
  // a scene in scenes/ that names each preset, the density overridden by the scene
  test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "scenes");
  std::filesystem::copy(std::string(DRAPE_SOURCE_DIR) + "/scenes/fabrics", dir.path() / "scenes/fabrics");
  struct Expect { const char* name; Real density, weft, warp, shear, bending_weft, bending_warp; };
  const Real kGcmDeg = 0.980665 * 180 / M_PI;  // 1 gf/(cm.deg) in N/m per radian
  const Real kB = 9.80665e-5;                  // 1 gf.cm^2/cm in N.m
  // denim: EMT 5.2 % -> 490.33 / 0.052 N/m; G 2.45 -> x 56.19; B 0.186 -> x 9.80665e-5;
  // polyester and jersey_knit: the first rows and columns of Wang et al. 2011's files
  // (white-dots-on-blk, gray-interlock), converted as scenes/fabrics/README.md derives
  using units::bending_from_dde, units::shear_from_dde, units::tensile_from_dde;
  const Real poly[4] = {2002.08618, 0.345588, 2027.48559, 19.189022};
  const Real knit[4] = {16.593832, -14.695990, 34.477123, 36.860302};
  for (const Expect& e :
       {Expect{"denim", 0.324, 490.3325 / 0.052, 490.3325 / 0.052, 2.45 * kGcmDeg, 0.186 * kB, 0.186 * kB},
        Expect{"cotton_shirting", 0.125, 5500, 5500, 2.0 * kGcmDeg, 0.10 * kB, 0.10 * kB},
        Expect{"wool_suiting", 0.215, 2000, 2000, 0.75 * kGcmDeg, 0.115 * kB, 0.115 * kB},
        Expect{"silk", 0.06, 500, 500, 0.4 * kGcmDeg, 0.025 * kB, 0.025 * kB},
        Expect{"polyester", 0.128, tensile_from_dde(poly[0], poly[1], poly[2], true),
               tensile_from_dde(poly[0], poly[1], poly[2], false), shear_from_dde(poly[3]),
               bending_from_dde(31.282822e-6), bending_from_dde(51.713814e-6)},
        Expect{"jersey_knit", 0.187, tensile_from_dde(knit[0], knit[1], knit[2], true),
               tensile_from_dde(knit[0], knit[1], knit[2], false), shear_from_dde(knit[3]),
               bending_from_dde(14.267624e-6), bending_from_dde(23.191698e-6)},
        // leather, derived in its file: 0.8 mm at the trade's 1 oz/ft^2 per 1/64 inch
        // (768.9 kg/m^3); 20 MPa x 0.8 mm; shear 3/8 of that (isotropic, Cauchy); 15.6 uN.m
        Expect{"leather", 0.615, 16000, 16000, 6000, 15.6e-6, 15.6e-6}}) {
    std::string text = test::small_scene_text();
    const size_t a = text.find("[fabric]"), b = text.find("[pins]");
    text = text.substr(0, a) + "[fabric]\npreset = \"" + e.name + "\"\n\n" + text.substr(b);
    const auto file = test::write_scene(dir.path() / "scenes", "p", text);
    const SceneDesc s = parse_scene_file(file.string());
    const Fabric& f = s.sheet.fabric;
    // the files give four significant digits
    EXPECT_NEAR(f.density_kg_m2, e.density, 1e-12) << e.name;
    EXPECT_NEAR(f.tensile_weft_N_per_m / e.weft, 1, 1e-3) << e.name;
    EXPECT_NEAR(f.tensile_warp_N_per_m / e.warp, 1, 1e-3) << e.name;
    EXPECT_NEAR(f.shear_N_per_m / e.shear, 1, 1e-3) << e.name;
    EXPECT_NEAR(f.bending_weft_N_m / e.bending_weft, 1, 1e-3) << e.name;
    EXPECT_NEAR(f.bending_warp_N_m / e.bending_warp, 1, 1e-3) << e.name;
    if (std::string(e.name) == "leather") {
      EXPECT_NEAR(f.thickness_m, 0.0008, 1e-12);
    }
    // every preset fits the grid at 1 cm, on the grain and on the bias
    EXPECT_NO_THROW(map_to_grid(f, 0.01, 0.01)) << e.name;
    EXPECT_NO_THROW(map_to_grid(f, 0.01, 0.01, M_PI / 4)) << e.name;
  }
  // the scene's own keys replace the preset's; an unknown preset names the file it wanted
  std::string text = test::small_scene_text();
  const size_t a = text.find("[fabric]"), b = text.find("[pins]");
  const auto file = test::write_scene(dir.path() / "scenes", "p",
                                      text.substr(0, a) + "[fabric]\npreset = \"silk\"\ndensity_g_m2 = 45.0\n\n" + text.substr(b));
  EXPECT_NEAR(parse_scene_file(file.string()).sheet.fabric.density_kg_m2, 0.045, 1e-12);
  const auto bad = test::write_scene(dir.path() / "scenes", "q",
                                     text.substr(0, a) + "[fabric]\npreset = \"chiffon\"\n\n" + text.substr(b));
  try {
    parse_scene_file(bad.string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "fabric.preset");
    EXPECT_NE(std::string(e.what()).find("fabrics/chiffon.toml"), std::string::npos) << e.what();
  }
}

TEST(BundledScenes, DropOnSphereEndsRestingOnItWithNothingInside) {
  SceneDesc s = parse_scene_file(scene_path("drape_sphere"));
  EXPECT_EQ(s.frame_count(), 96);
  ASSERT_EQ(s.colliders.size(), 2u);
  EXPECT_EQ(s.colliders[0].radius_m, 0.3);
  auto sim = build_simulation(s);
  const Vec3 c = s.colliders[0].center_m;
  const Real r = s.colliders[0].radius_m;
  sim->advance(s.frame_count() * s.steps_per_frame());
  const FrameMetrics m = sim->measure_and_check();
  const Matrix3X& x = sim->state().x_m;
  const Real closest = (x.colwise() - c).colwise().norm().minCoeff();
  EXPECT_GE(closest, r);
  EXPECT_GE(x.row(1).minCoeff(), 0.0);
  // settled after 4 s, the sheet's middle on the sphere's top
  EXPECT_LT(m.max_speed_m_s, 0.05);
  EXPECT_NEAR(closest, r + s.colliders[0].offset_m, 1e-4);
  EXPECT_GT(x.row(1).maxCoeff(), c.y() + r);
  EXPECT_GT(m.contacts, 100);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// The hanging sheet's cloth hung from its whole top edge, at 11 x 11, 21 x 21 and 41 x 41
// particles (spacings h, h/2, h/4): with the fabric mapped to the grid at each spacing,
// the largest warp stretch (at the top, about w g H / Y = 0.027 %) and the drop of the bottom
// edge agree within 5 %. (Pinned at two corners only, the stretch at the pins grows
// under refinement, as it must at a point load on a continuum.)
TEST(Resolution, SheetHungFromItsTopEdgeAgreesAtThreeSpacings) {
  std::vector<Real> stretch, drop, spacing;
  for (Index n : {11, 21, 41}) {
    spacing.push_back(1.0 / Real(n - 1));
    SceneDesc s = parse_scene_file(scene_path("hanging_sheet"));
    s.sheet.rotation.setIdentity();
    s.sheet.center_m = Vec3(0, 1.5, 0);
    s.sheet.count_u = s.sheet.count_v = n;
    s.sheet.pins.clear();
    for (Index u = 0; u < n; ++u) s.sheet.pins.push_back({u, n - 1});
    s.step_s = 8e-5 * 39.0 / Real(n - 1);
    s.duration_s = 1.0;
    s.air_drag_N_s_per_m3 = 30.0;  // settle the vertical bounce within the second
    auto sim = build_simulation(s);
    sim->advance(24 * s.steps_per_frame());
    const FrameMetrics m = sim->measure_and_check();
    stretch.push_back(m.stretch.max_warp_pct);
    drop.push_back(1.0 - sim->state().x_m.row(1).minCoeff());
    std::printf("[ resolution ] %d x %d: max warp stretch %.5f %%, bottom drop %.4f mm\n", int(n), int(n),
                stretch.back(), 1e3 * drop.back());
  }
  // known answers: the top links (midpoints h/2 down) carry w g (H - h/2); the bottom
  // edge drops by the integral of the strain, w g H^2 / (2 Y)
  const Real wg = 0.15 * 9.81, Y = 5500, H = 1.0;
  for (size_t k = 0; k < stretch.size(); ++k) {
    EXPECT_NEAR(stretch[k] / stretch.back(), 1.0, 0.05) << k;
    EXPECT_NEAR(drop[k] / drop.back(), 1.0, 0.05) << k;
    EXPECT_NEAR(stretch[k] / (100 * wg * (H - spacing[k] / 2) / Y), 1.0, 0.02) << k;
    EXPECT_NEAR(drop[k] / (wg * H * H / (2 * Y)), 1.0, 0.02) << k;
  }
}

}  // namespace
}  // namespace drape

#include "sim/collision/mesh_collider.h"

namespace drape {
namespace {

TEST(BundledScenes, DressFormDrapeKeepsTheClothOutsideTheForm) {
  SceneDesc s = parse_scene_file(scene_path("dress_form"));
  ASSERT_EQ(s.colliders.size(), 1u);
  EXPECT_EQ(s.colliders[0].type, ColliderType::dress_form);
  const DressFormSpec& d = s.colliders[0].dress_form;
  const TriangleMesh form = make_dress_form(d);
  EXPECT_NEAR(Real(form.num_faces()), 15000, 1500);
  EXPECT_NEAR(section_perimeter(form, dress_form_levels(d).bust + 1e-7), 0.88, 0.0088);
  auto sim = build_simulation(s);
  const auto* body = dynamic_cast<const MeshCollider*>(sim->colliders()[0].get());
  ASSERT_NE(body, nullptr);
  for (int frame = 1; frame <= 8; ++frame) {  // the first third of a second: the cloth lands
    sim->advance_to(frame / 24.0);
    EXPECT_EQ(body->count_inside(sim->state().x_m), 0) << "frame " << frame;
  }
  EXPECT_GT(sim->contacts_last_step(), 0);
}

}  // namespace
}  // namespace drape
