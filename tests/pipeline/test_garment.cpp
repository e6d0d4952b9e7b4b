// Garments from cutting patterns through the pipeline: pattern-file errors, the
// two-stage assembly of the bundled straight skirt on the dress form, the assembly's
// failure naming the open seams, and the OBJ groups of the panels and the seams.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "pipeline/cache/manifest.h"
#include "pipeline/io/mesh_export.h"
#include "pipeline/io/mesh_import.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/build_simulation.h"
#include "sim/collision/mesh_collider.h"
#include "sim/mesh/dress_form.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

const fs::path kSkirt = fs::path(DRAPE_SOURCE_DIR) / "scenes" / "skirt_straight";

// the skirt scene and its pattern copied to dir/skirt (with the fabric presets beside),
// each edited by the given replacements
fs::path skirt_copy(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& scene_edits,
                    const std::vector<std::pair<std::string, std::string>>& pattern_edits = {}) {
  const fs::path d = dir / "skirt";
  fs::create_directories(d);
  if (!fs::exists(dir / "fabrics")) fs::copy(fs::path(DRAPE_SOURCE_DIR) / "scenes" / "fabrics", dir / "fabrics");
  std::string scene = test::read_text(kSkirt / "scene.toml"), pattern = test::read_text(kSkirt / "pattern.toml");
  for (const auto& [from, to] : scene_edits) scene = test::replace_once(scene, from, to);
  for (const auto& [from, to] : pattern_edits) pattern = test::replace_once(pattern, from, to);
  std::ofstream(d / "scene.toml") << scene;
  std::ofstream(d / "pattern.toml") << pattern;
  return d / "scene.toml";
}

std::string scene_error(const fs::path& scene) {
  try {
    parse_scene_file(scene.string());
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Garment, PatternErrorsNameTheFileThePanelAndTheEdge) {
  test::TempDir dir;
  const std::string front_points = "[[0.0, 0.0], [0.50, 0.0], [0.50, 0.382], [0.435, 0.55], [0.065, 0.55], [0.0, 0.382]]";
  const std::string curves_line = "curves = [{ after = 2, controls_m = [[0.50, 0.46], [0.465, 0.53]] },\n"
                                  "          { after = 4, controls_m = [[0.035, 0.53], [0.0, 0.46]] }]\n";
  struct Case {
    std::vector<std::pair<std::string, std::string>> edits;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{{front_points, "[[0.0, 0.0], [0.5, 0.0]]"}, {curves_line, ""}}, "panel 'front': an outline needs at least 3 points"},
      {{{front_points, "[[0.0, 0.0], [0.50, 0.0], [0.0, 0.55], [0.435, 0.55], [0.065, 0.3], [0.0, 0.382]]"}, {curves_line, ""}},
       "panel 'front': the outline intersects itself"},
      {{{front_points, "[[0.0, 0.0], [0.25, 0.0], [0.50, 0.0], [0.75, 0.0], [1.0, 0.0], [1.25, 0.0]]"}, {curves_line, ""}},
       "panel 'front': the outline has zero area"},
      {{{"b = { panel = \"back\", edge = \"left_side\", reversed = true }", "b = { panel = \"back\", edge = \"armhole\" }"}},
       "seam 'left_side_seam': panel 'back': no edge named 'armhole'"},
      {{{"b = { panel = \"back\", edge = \"left_side\", reversed = true }", "b = { panel = \"sleeve\", edge = \"left_side\" }"}},
       "seam 'left_side_seam': no panel named 'sleeve'"},
      {{{"a = { panel = \"back\", edge = \"right_side\" }", "a = { panel = \"front\", edge = \"right_side\" }"}},
       "seam 'right_side_seam' and seam 'left_side_seam' both use panel 'front', edge 'right_side'"},
      {{{"corners = [0, 1, 3, 4]   #", "corners = [0, 1, 3]   #"}}, "expected 4 point indices"},
      {{{"{ name = \"hem\", from = 0, to = 1 }", "{ name = \"hem\", from = 0, to = 9 }"}}, "expected an integer from 0 to 5"},
      {{{"type = \"around\", part", "type = \"cone\", part"}}, "expected \"flat\", \"cylinder\" or \"around\""},
      // the cache's OBJ groups: one name, one panel or seam
      {{{"name = \"right_side_seam\"", "name = \"left_side_seam\""}}, "seam 'left_side_seam' is named twice"},
      {{{"name = \"right_side_seam\"", "name = \"back\""}}, "seam 'back' has a panel's name; expected a name of its own"},
      // curves that would flatten into unbounded pieces (these ran for ever or ran out of memory)
      {{{"{ after = 2, controls_m = [[0.50, 0.46], [0.465, 0.53]] }", "{ after = 2, bulge = 1e300 }"}},
       "curves[0].bulge: panel 'front': an arc of bulge"},
  };
  for (const Case& c : cases) {
    const fs::path scene = skirt_copy(dir.path(), {}, c.edits);
    const std::string m = scene_error(scene);
    EXPECT_NE(m.find("pattern.toml"), std::string::npos) << m;
    EXPECT_NE(m.find(c.expect), std::string::npos) << c.expect << "\n  got: " << m;
  }
  // the pattern is part of the scene's hash: a changed pattern invalidates the cache
  const std::string h0 = parse_scene_file(skirt_copy(dir.path(), {}).string()).hash;
  const std::string h1 = parse_scene_file(skirt_copy(dir.path(), {}, {{"grain_deg = 0.0", "grain_deg = 5.0"}}).string()).hash;
  EXPECT_NE(h0, h1);
  // scene-level mistakes
  // a spacing that would make tens of millions of particles is refused before any grid
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"spacing_m = 0.02", "spacing_m = 1e-7"}}))
                .find("garment.spacing_m: the panels would have about"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"spacing_m = 0.02", "spacing_m = 1e-4"}})).find("at most 2e+06"),
            std::string::npos);
  EXPECT_EQ(scene_error(skirt_copy(dir.path(), {{"spacing_m = 0.02", "spacing_m = 0.002"}})), "(no error)");
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"spacing_m = 0.02", "spacing_m = 0.02\nflatten_tolerance_m = 1e-300"}}))
                .find("garment.flatten_tolerance_m: expected a tolerance of at least 1e-06 m"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"mesh = \"coons\"", "mesh = \"delaunay\""}})).find("garment.mesh"), std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pattern = \"pattern.toml\"", "pattern = \"missing.toml\""}})).find("no such file"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"[garment]", "[cloth]\nwidth_m = 1.0\n\n[garment]"}})).find("either [cloth]"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = -2.0"}})).find("assembly.pull_N_per_m"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nseam_jacobian = \"exact\""}}))
                .find("assembly.seam_jacobian: expected \"full\" or \"diagonal\", got \"exact\""),
            std::string::npos);
  EXPECT_TRUE(parse_scene_file(skirt_copy(dir.path(), {}).string()).garment->seam_jacobian_full);
  EXPECT_FALSE(parse_scene_file(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nseam_jacobian = \"diagonal\""}}).string())
                   .garment->seam_jacobian_full);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nseam_join = \"glue\""}}))
                .find("assembly.seam_join: expected \"auto\", \"weld\" or \"stitch\", got \"glue\""),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nweld_gap_m = 0.003"}}))
                .find("assembly.weld_gap_m: expected at most gap_tolerance_m (0.002"),
            std::string::npos);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nweld_gap_m = 0.0"}})).find("assembly.weld_gap_m"),
            std::string::npos);
  // the bodies' friction in stage 1: off unless the scene says, never negative
  EXPECT_EQ(parse_scene_file(skirt_copy(dir.path(), {}).string()).garment->assembly_friction_scale, 0.0);
  EXPECT_EQ(parse_scene_file(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nfriction_scale = 0.5"}}).string())
                .garment->assembly_friction_scale,
            0.5);
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nfriction_scale = -1.0"}}))
                .find("assembly.friction_scale"),
            std::string::npos);
  // "auto": welded under the implicit methods, stitched under the explicit ones
  EXPECT_FALSE(welds_seams(parse_scene_file(skirt_copy(dir.path(), {}).string())));  // leapfrog
  EXPECT_TRUE(welds_seams(parse_scene_file(
      skirt_copy(dir.path(), {{"integrator = \"leapfrog\"", "integrator = \"bdf2\""}}).string())));
  EXPECT_TRUE(welds_seams(parse_scene_file(
      skirt_copy(dir.path(), {{"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nseam_join = \"weld\""}}).string())));
  EXPECT_FALSE(welds_seams(parse_scene_file(skirt_copy(dir.path(), {{"integrator = \"leapfrog\"", "integrator = \"implicit_euler\""},
                                                                   {"pull_N_per_m = 2.0", "pull_N_per_m = 2.0\nseam_join = \"stitch\""}})
                                                .string())));
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {{"mesh = \"coons\"", "mesh = \"coons\"\noff_grain_cells = \"maybe\""}}))
                .find("garment.off_grain_cells: expected \"membrane\", \"nearest\" or \"error\""),
            std::string::npos);
  // a grid on corners that skew its cells past what the links can carry: by default
  // those cells are membrane elements, and a warning says what share of the panel they
  // are; with off_grain_cells = "error" the build is refused, naming the panel
  const fs::path skewed = skirt_copy(dir.path(), {}, {{"corners = [0, 1, 3, 4]   #", "corners = [0, 1, 2, 5]   #"}});
  SceneDesc scene = parse_scene_file(skewed.string());
  {
    const auto sim = build_simulation(scene);
    const PanelRange& front = sim->model().panels[0];
    EXPECT_EQ(front.name, "front");
    EXPECT_GT(4 * front.cells_membrane, front.cells);  // over the warning's quarter (measured 200 of 703)
  }
  scene.garment->off_grain_cells = PanelSpec::OffGrainCells::error;
  try {
    build_simulation(scene);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pattern.toml: panel 'front'"), std::string::npos) << e.what();
    return;
  }
  ADD_FAILURE() << "a grid on the wrong corners was accepted with off_grain_cells = \"error\"";
}

TEST(Garment, PanelsPlacedAroundABodyPartWrapTheFormAtThatLevel) {
  test::TempDir dir;
  const SceneDesc s = parse_scene_file(skirt_copy(dir.path(), {}).string());
  const DressFormSpec& form = s.colliders.at(0).dress_form;
  const Real hip = dress_form_levels(form).hip;
  const Real r = section_radius(make_dress_form(form), hip, form.base_m) + 0.024;
  for (const PanelDesc& p : s.garment->panels) {
    ASSERT_TRUE(p.around.has_value());
    const PanelPlacement q = placement_around(s, p);
    EXPECT_NEAR(q.radius_m, r, 1e-12);
    EXPECT_NEAR(q.origin_m.y(), hip - 0.382, 1e-12);
    // the panel's middle (x = 0.25 m) at its centre angle, the hip line at the hip level
    const Vec3 mid = q.place(Vec2(0.25, 0.382));
    const Real centre = p.outline.panel == "front" ? 0.0 : M_PI;
    EXPECT_NEAR(mid.x(), r * std::sin(centre), 1e-12);
    EXPECT_NEAR(mid.z(), r * std::cos(centre), 1e-12);
    EXPECT_NEAR(mid.y(), hip, 1e-12);
  }
  EXPECT_GT(r, 0.16);  // the form's hips reach 16.6 cm from its axis
  // a bad part is a scene error; "around" without a dress form is refused when built
  EXPECT_NE(scene_error(skirt_copy(dir.path(), {}, {{"part = \"hip\"", "part = \"knee\""}})).find("expected a dress-form level"),
            std::string::npos);
  SceneDesc no_form = s;
  no_form.colliders.clear();
  try {
    build_simulation(no_form);
    ADD_FAILURE() << "built without a dress form";
  } catch (const SceneError& e) {  // named at the placement's line in the pattern file
    EXPECT_EQ(e.key, "panels[0].placement");
    EXPECT_GT(e.line, 0);
    EXPECT_NE(std::string(e.what()).find("needs a dress_form collider"), std::string::npos) << e.what();
  }
}

// The top's 4-boundary grid turns cells under the neckline and the armholes far from the
// grain: they take the nearest angle whose link constants fit, and the panel says how many
TEST(Garment, TheTopsFourBoundaryGridBuildsWithItsOffGrainCellsCounted) {
  SceneDesc scene = parse_scene_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/top_sleeveless/scene.toml");
  scene.garment->mesh = GarmentDesc::Mesh::coons;
  scene.garment->off_grain_cells = PanelSpec::OffGrainCells::error;
  EXPECT_THROW(build_simulation(scene), std::invalid_argument);  // when asked: an error naming the cell
  scene.garment->off_grain_cells = PanelSpec::OffGrainCells::nearest;
  const auto sim = build_simulation(scene);
  Index off = 0;
  for (const PanelRange& p : sim->model().panels) {
    off += p.cells_off_grain;
    // measured 36.2 degrees (front, 50 cells) and 18.7 (back, 8 cells), each fitted at the
    // nearest angle that keeps its axial links at a quarter of their on-grain stiffness; a
    // bound a little above
    EXPECT_LT(p.worst_grain_error_rad, 40 * M_PI / 180) << p.name;
  }
  EXPECT_GT(off, 0);
  // the uniform grid stays on the grain everywhere
  // (the simulator held by a name: a range-for over a temporary's member outlives it)
  scene.garment->mesh = GarmentDesc::Mesh::uniform;
  const auto uniform = build_simulation(scene);
  for (const PanelRange& p : uniform->model().panels) EXPECT_EQ(p.cells_off_grain, 0) << p.name;
}

// Every fabric preset on both grids at 10, 7 and 5 mm, on the drape tester's circle, the
// A-line skirt's panels and the top's scooped neckline and armholes: a cell whose links
// cannot carry the fabric (a uniform grid's boundary cell squashed onto the outline, a
// 4-boundary cell turned far from the grain) gets membrane elements, counted, never an
// error; a cell the links carry keeps them
TEST(Garment, EveryPresetBuildsOnBothGridsOnACircleASkirtAndANeckline) {
  const std::string scenes = std::string(DRAPE_SOURCE_DIR) + "/scenes/";
  const std::vector<std::string> presets = {"silk", "cotton_shirting", "wool_suiting", "denim",
                                            "polyester", "jersey_knit", "leather"};
  std::printf("[ membrane cells ] preset, shape, grid, spacing: cells of the panels / of them membranes\n");
  Index total_membranes = 0;
  for (const std::string shape : {"drape_tester", "skirt_a_line", "top_sleeveless"}) {
    const SceneDesc base = parse_scene_file(scenes + shape + "/scene.toml");
    for (const std::string& preset : presets) {
      const Fabric fabric = load_fabric_file(fabric_preset_file(base.path, preset), &base.sheet.fabric);
      for (const auto mesh : {GarmentDesc::Mesh::uniform, GarmentDesc::Mesh::coons})
        for (const Real spacing : {0.01, 0.007, 0.005}) {
          SceneDesc scene = base;
          scene.sheet.fabric = fabric;
          scene.garment->mesh = mesh;
          scene.garment->spacing_m = spacing;
          scene.garment->off_grain_cells = PanelSpec::OffGrainCells::membrane;
          const std::string what = preset + " " + shape + (mesh == GarmentDesc::Mesh::uniform ? " uniform " : " coons ") +
                                   std::to_string(spacing);
          std::unique_ptr<Simulator> sim;
          try {
            sim = build_simulation(scene);
          } catch (const std::exception& e) {
            ADD_FAILURE() << what << ": " << e.what();
            continue;
          }
          const ClothModel& m = sim->model();
          Index membranes = 0;
          for (const PanelRange& p : m.panels) membranes += p.cells_membrane;
          EXPECT_LE(m.membranes.size(), 2 * membranes) << what;  // two each, less any of no area
          EXPECT_EQ(membranes > 0, m.membranes.size() > 0) << what;
          // under the build warning's quarter of the cells (measured at most 16.6 %: leather
          // on the 4-boundary A-line skirt at 5 mm, its cells turned far from the grain)
          const Index cells = m.triangles.cols() / 2;
          EXPECT_LT(4 * membranes, cells) << what;
          std::printf("[ membrane cells ] %s: %lld / %lld\n", what.c_str(), static_cast<long long>(cells),
                      static_cast<long long>(membranes));
          total_membranes += membranes;
        }
    }
  }
  EXPECT_GT(total_membranes, 0);  // jersey_knit and leather on the clipped circle need them
}

TEST(Garment, SeamSidesOfDifferentLengthsAreReported) {
  test::TempDir dir;
  // the back 4 cm longer at the hem: its side seams run 4 cm longer than the front's
  const std::string back_points = "name = \"back\"\npoints_m = [[0.0, 0.0], [0.50, 0.0]";
  const fs::path scene = skirt_copy(dir.path(), {}, {{back_points, "name = \"back\"\npoints_m = [[0.0, -0.04], [0.50, -0.04]"}});
  const test::CommandResult r = test::run_drape("check " + scene.string(), dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("seam 'left_side_seam': sides of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("differ by 40.0 mm"), std::string::npos) << r.output;
  // matched sides say nothing; check lists the panels and the seams' pairs: at 2 cm the
  // 50 cm hem gives round(0.50 / 0.02) + 1 = 26 columns and the 56.7 cm sides
  // round(0.567 / 0.02) + 1 = 29 rows, every lattice node a particle (a Coons grid)
  const test::CommandResult ok = test::run_drape("check " + skirt_copy(dir.path(), {}).string(), dir.path());
  EXPECT_EQ(ok.output.find("differ by"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("panel front: 754 particles on a 26 x 29 lattice"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("seam left_side_seam: 29 pairs"), std::string::npos) << ok.output;
  // the corners as the pattern gives them, each at the start of its edge
  EXPECT_NE(ok.output.find("corners given: bottom-left point 0 (0.000, 0.000) m, where hem starts; bottom-right point "
                           "1 (0.500, 0.000) m, where right_side starts; top-right point 10 (0.435, 0.550) m, where "
                           "waist starts; top-left point 11 (0.065, 0.550) m, where left_side starts"),
            std::string::npos)
      << ok.output;
}

// the skirt at 3 cm, for the test suite's time
struct SkirtRun {
  int exit_code = -1;
  nlohmann::json manifest;
  fs::path out;
};

SkirtRun run_skirt(const fs::path& dir, const std::string& mesh, const std::string& duration, const std::string& max_time = "2.0") {
  // the uniform grid's clipped cells need a smaller step than the scene's 4e-5 s (which is
  // 94 % of their Gershgorin bound, seams not counted): "auto", as the bundled uniform
  // scenes use
  const fs::path scene = skirt_copy(dir / mesh, {{"mesh = \"coons\"", "mesh = \"" + mesh + "\""},
                                                 {"spacing_m = 0.02", "spacing_m = 0.03"},
                                                 {"step_s = 4.0e-5", mesh == "uniform" ? "step_s = \"auto\"" : "step_s = 4.0e-5"},
                                                 {"duration_s = 4.0", "duration_s = " + duration},
                                                 {"max_time_s = 2.0", "max_time_s = " + max_time}});
  SkirtRun r;
  r.out = dir / mesh / "out";
  r.exit_code = run_simulate(parse_scene_file(scene.string()), {true, r.out.string()});
  r.manifest = read_manifest(r.out / "cache" / "manifest.json");
  return r;
}

// the frame exported as each format reads back (through the body importer) as the same
// box: OBJ and GLB in metres, FBX in centimetres (UnitScaleFactor 1: its unit is the
// centimetre), DXF in millimetres with z up
void check_exports(const fs::path& frame_file, const fs::path& dir) {
  const MeshFrame frame = read_obj_frame(frame_file);
  const Vec3 lo = frame.positions_m.rowwise().minCoeff(), hi = frame.positions_m.rowwise().maxCoeff();
  for (const std::string& format : export_formats()) {
    const fs::path out = dir / ("skirt." + format);
    export_mesh(frame, format, out);
    BodyPlacement place;
    if (format == "dxf") place.unit_m = 0.001;
    if (format == "fbx") place.unit_m = 0.01;
    const ImportedBody b = import_body(out.string(), place);
    EXPECT_EQ(b.mesh.num_faces(), frame.triangles.cols()) << format;
    Eigen::AlignedBox<Real, 3> box;
    for (Index f = 0; f < b.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) box.extend(b.mesh.vertices_m.col(b.mesh.faces(k, f)));
    const Vec3 want_lo = format == "dxf" ? Vec3(lo.x(), -hi.z(), lo.y()) : lo;
    const Vec3 want_hi = format == "dxf" ? Vec3(hi.x(), -lo.z(), hi.y()) : hi;
    EXPECT_LT((box.min() - want_lo).norm(), 1e-5) << format;  // float storage in GLB and FBX
    EXPECT_LT((box.max() - want_hi).norm(), 1e-5) << format;
  }
  // FBX: it says its unit is the centimetre (UnitScaleFactor 1), which its coordinates are in
  const std::string fbx = test::read_text(dir / "skirt.fbx");
  EXPECT_NE(fbx.find("\"UnitScaleFactor\", \"double\", \"Number\", \"\", 1\n"), std::string::npos);
  // DXF: each panel on its own layer
  const std::string dxf = test::read_text(dir / "skirt.dxf");
  EXPECT_NE(dxf.find("3DFACE\n8\nfront\n"), std::string::npos);
  EXPECT_NE(dxf.find("3DFACE\n8\nback\n"), std::string::npos);
  EXPECT_NE(dxf.find("LINE\n8\nleft_side_seam\n"), std::string::npos);  // the seams' sides
  EXPECT_THROW(export_mesh(frame, "stl", dir / "skirt.stl"), std::invalid_argument);
}

TEST(Garment, TheStraightSkirtClosesItsSeamsAndDrapesStill) {
  test::TempDir dir;
  for (const std::string mesh : {"coons", "uniform"}) {
    // the uniform grid's clipped boundary cells ring longer: it gets 4 s to settle
    const SkirtRun r = run_skirt(dir.path(), mesh, mesh == "coons" ? "3.0" : "4.0");
    ASSERT_EQ(r.exit_code, kExitOk) << mesh << ": " << r.manifest.value("error", std::string());
    const auto& frames = r.manifest["frames"];
    const int closed_at = r.manifest["assembly"]["assembly_frames"];
    EXPECT_LT(closed_at, 24) << mesh;  // within 1 s of the 2 s allowed
    EXPECT_EQ(static_cast<int>(frames.size()), closed_at + (mesh == "coons" ? 72 : 96));
    EXPECT_EQ(r.manifest["frame_count"].get<int>(), static_cast<int>(frames.size()));  // the assembly's frames too
    for (const auto& f : frames) {
      EXPECT_EQ(f.at("inside_body"), 0) << mesh << " frame " << f.at("index");
      EXPECT_EQ(f.at("stage"), f.at("index").get<int>() <= closed_at ? 1 : 2);
      EXPECT_LT(f.at("max_stretch_pct").get<double>(), 3.0) << mesh << " frame " << f.at("index");
    }
    const auto& last = frames.back();
    // leapfrog: the pairs stay stitches ("auto")
    EXPECT_EQ(r.manifest["components"]["seams"]["join"], "stitch");
    EXPECT_FALSE(last.contains("welded_pairs"));
    for (const auto& [seam, gap] : last.at("seam_gaps_m").items()) EXPECT_LT(gap.get<double>(), 0.002) << mesh << " " << seam;
    EXPECT_EQ(last.at("stitched_pairs"), r.manifest["assembly"]["pairs"]);
    // at rest at the end, as the issue asks (under 1 cm/s), and settling, not slipping:
    // measured 0.31 / 0.13 cm/s at the end, at most 1.35 / 0.41 cm/s in the last second
    // (Coons / uniform; 0.55 / 0.09 and 2.3 / 0.41 with the body's friction in stage 1). Before the friction shortened the step's travel (collider.h) the
    // skirts crept down the body at about 0.5 mm/s and slipped now and then, at up to
    // 10.8 / 36.6 cm/s in their last 2 s; the last frame's speed was round-off luck
    double fastest = 0;
    for (std::size_t k = frames.size() - 24; k < frames.size(); ++k)
      fastest = std::max(fastest, frames[k].at("max_speed_m_s").get<double>());
    EXPECT_LT(fastest, 0.03) << mesh;
    EXPECT_LT(last.at("max_speed_m_s").get<double>(), 0.01) << mesh;
    EXPECT_EQ(r.manifest["components"]["friction"], "after_step");
    EXPECT_EQ(r.manifest["assembly"]["friction_scale"], 0.0);  // stage 1 slid over the form
    // held at the waist: the skirt's top stays within 2 cm of the waist (1.042 m)
    EXPECT_NEAR(last.at("bounds_m")[1][1].get<double>(), 1.042, 0.02) << mesh;
    // the cache's OBJ names each panel as a group
    const std::string obj = test::read_text(r.out / "cache" / last.at("file").get<std::string>());
    EXPECT_NE(obj.find("\ng front\n"), std::string::npos) << mesh;
    EXPECT_NE(obj.find("\ng back\n"), std::string::npos) << mesh;
    // and each seam as a group of two polylines, its sides: closed, each node of the side
    // with fewer nodes (the side whose nodes are paired: pair_seam) lies within the gap
    // tolerance (2 mm) of the other side's line (the other side's extra nodes, eased in,
    // may stand off it: up to 9 mm measured)
    EXPECT_NE(obj.find("\ng left_side_seam\nl "), std::string::npos) << mesh;
    const MeshFrame read = read_obj_frame(r.out / "cache" / last.at("file").get<std::string>());
    ASSERT_EQ(read.lines.size(), 2u) << mesh;
    EXPECT_EQ(read.lines[0].name, "left_side_seam");
    EXPECT_EQ(read.lines[1].name, "right_side_seam");
    Index nodes = 0;
    for (const MeshFrame::Lines& seam : read.lines) {
      ASSERT_EQ(seam.polylines.size(), 2u) << mesh << " " << seam.name;
      // two panels' edges: no particle on both
      for (const Index p : seam.polylines[0])
        EXPECT_EQ(std::count(seam.polylines[1].begin(), seam.polylines[1].end(), p), 0) << mesh << " " << seam.name;
      for (int side = 0; side < 2; ++side) {
        const std::vector<Index>& from = seam.polylines[static_cast<std::size_t>(side)];
        const std::vector<Index>& to = seam.polylines[static_cast<std::size_t>(1 - side)];
        EXPECT_GE(from.size(), 15u) << mesh;  // a 55 cm side seam at 3 cm: 19-20 nodes
        nodes += static_cast<Index>(from.size());
        if (from.size() > to.size()) continue;
        for (const Index p : from) {
          Real nearest = 1e9;
          for (std::size_t k = 0; k + 1 < to.size(); ++k) {
            const Vec3 a = read.positions_m.col(to[k]), b = read.positions_m.col(to[k + 1]), x = read.positions_m.col(p);
            const Real s = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), Real(0), Real(1));
            nearest = std::min(nearest, (a + s * (b - a) - x).norm());
          }
          EXPECT_LT(nearest, 0.002) << mesh << " " << seam.name << " particle " << p;
        }
      }
    }
    // every pair's particle lies on a side: at least as many nodes as pairs
    EXPECT_GE(nodes, r.manifest["assembly"]["pairs"].get<Index>()) << mesh;
    if (mesh == "coons") check_exports(r.out / "cache" / last.at("file").get<std::string>(), dir.path());
  }
}

// Under implicit Euler at 2 ms the seams' coupling must be in the matrix: with their
// diagonal blocks only, the 3 cm uniform skirt (light clipped boundary nodes on the
// seams) diverged within 0.21 s, and the 3 cm Coons skirt reached 18 % stretch. With
// them (measured, 3 s of drape, stitched, particle contact alone): peak / end stretch
// 4.3 / 1.3 % and 0.2 cm/s at the end (uniform), 1.7 / 0.8 % and 0.2 cm/s (Coons); welded
// (the default under the implicit methods) the same within 0.05 %, and still 70 %
// (diverged) and 16.7 % with the diagonal blocks (checked). With the form's surface
// contact (the default), welded: 6.4 % for one frame of stage 1 (frame 4, the seams
// drawing the panels over the form; 0.4 % the frame after) and 1.06 % and 0.18 cm/s at
// the end (uniform), 1.48 / 1.07 % and 0.12 cm/s (Coons); the bounds leave room for
// round-off
TEST(Garment, TheCoarseSkirtsCloseAndDrapeUnderImplicitEulerWithTheSeamsInTheMatrix) {
  test::TempDir dir;
  for (const std::string mesh : {"uniform", "coons"}) {
    const fs::path scene = skirt_copy(dir.path() / mesh, {{"mesh = \"coons\"", "mesh = \"" + mesh + "\""},
                                                          {"spacing_m = 0.02", "spacing_m = 0.03"},
                                                          {"integrator = \"leapfrog\"", "integrator = \"implicit_euler\""},
                                                          {"step_s = 4.0e-5", "step_s = 0.002"},
                                                          {"duration_s = 4.0", "duration_s = 3.0"}});
    const fs::path out = dir.path() / mesh / "out";
    const int code = run_simulate(parse_scene_file(scene.string()), {true, out.string()});
    const nlohmann::json manifest = read_manifest(out / "cache" / "manifest.json");
    ASSERT_EQ(code, kExitOk) << mesh << ": " << manifest.value("error", std::string());
    EXPECT_EQ(manifest["components"]["solver"]["seam_jacobian"], "full");
    EXPECT_EQ(manifest["components"]["seams"]["join"], "weld");
    EXPECT_EQ(manifest["components"]["seams"]["weld_gap_m"], 2e-4);
    EXPECT_EQ(manifest["components"]["friction"], "in_solve");
    const auto& frames = manifest["frames"];
    for (const auto& f : frames) {
      EXPECT_EQ(f.at("inside_body"), 0) << mesh << " frame " << f.at("index");
      EXPECT_LT(f.at("max_stretch_pct").get<double>(), 7.5) << mesh << " frame " << f.at("index");
    }
    const auto& last = frames.back();
    EXPECT_LT(last.at("max_stretch_pct").get<double>(), 2.0) << mesh;
    EXPECT_EQ(last.at("stitched_pairs"), manifest["assembly"]["pairs"]) << mesh;
    // implicit Euler: welded ("auto"). The Coons grid's two sides meet node for node:
    // every pair welded, its two particles one (no gap beyond round-off); the uniform
    // grid's clipped sides meet at 28 of their 38 pairs (measured), the other 10 pairs stay
    // stitches within the weld gap
    EXPECT_EQ(last.at("welded_pairs").get<int>(), manifest["assembly"]["pairs"].get<int>() - (mesh == "coons" ? 0 : 10)) << mesh;
    const double gap_bound = mesh == "coons" ? 1e-12 : 2e-4;
    for (const auto& [seam, gap] : last.at("seam_gaps_m").items()) EXPECT_LT(gap.get<double>(), gap_bound) << mesh << " " << seam;
    EXPECT_LT(last.at("max_stretch_pct").get<double>(), 2.0) << mesh;
    EXPECT_LT(last.at("max_speed_m_s").get<double>(), 0.05) << mesh;
  }
}

// A scene at two resolutions should look alike: the straight skirt (Coons grid, implicit
// Euler at 2 ms, 3 s of drape) at 3 cm and 2 cm spacing. Measured, 3 / 2 / 1 cm: mean
// distance from the body's axis over the hip band (0.80-0.86 m) 158.0 / 158.1 / 157.3 mm,
// over the waist band (1.00-1.04 m) 122.5 / 119.5 / 117.7 mm, over the lowest 3 cm
// (the hem) 124.6 / 133.6 / 136.4 mm; hem height 0.500 / 0.495 / 0.489 m, top 1.053 /
// 1.050 / 1.046 m (the 1 cm run takes 14 s: left out; the differences shrink with the
// spacing). The bounds are the 3-2 cm differences with room for round-off
TEST(Garment, TheSkirtLooksAlikeAtTwoSpacings) {
  test::TempDir dir;
  struct Shape {
    Real hip, waist, hem, hem_y, top_y;
  };
  std::vector<Shape> shapes;
  for (const std::string spacing : {"0.03", "0.02"}) {
    const fs::path scene = skirt_copy(dir.path() / spacing, {{"spacing_m = 0.02", "spacing_m = " + spacing},
                                                             {"integrator = \"leapfrog\"", "integrator = \"implicit_euler\""},
                                                             {"step_s = 4.0e-5", "step_s = 0.002"},
                                                             {"duration_s = 4.0", "duration_s = 3.0"}});
    const fs::path out = dir.path() / spacing / "out";
    ASSERT_EQ(run_simulate(parse_scene_file(scene.string()), {true, out.string()}), kExitOk) << spacing;
    const nlohmann::json manifest = read_manifest(out / "cache" / "manifest.json");
    const MeshFrame last = read_obj_frame(out / "cache" / manifest["frames"].back().at("file").get<std::string>());
    const Eigen::Matrix<Real, 1, Eigen::Dynamic> y = last.positions_m.row(1);
    const Real lowest = y.minCoeff();
    // the mean distance from the form's axis (x = z = 0) of the particles between two heights
    auto band = [&](Real y0, Real y1) {
      Real sum = 0;
      int count = 0;
      for (Index p = 0; p < last.positions_m.cols(); ++p)
        if (y(p) > y0 && y(p) < y1) {
          sum += std::hypot(last.positions_m(0, p), last.positions_m(2, p));
          ++count;
        }
      EXPECT_GT(count, 10) << spacing << " " << y0;
      return sum / std::max(count, 1);
    };
    shapes.push_back({band(0.80, 0.86), band(1.00, 1.04), band(lowest, lowest + 0.03), lowest, y.maxCoeff()});
  }
  const Shape &a = shapes[0], &b = shapes[1];
  EXPECT_NEAR(a.hip, b.hip, 0.002);      // 0.1 mm measured: the body holds it
  EXPECT_NEAR(a.waist, b.waist, 0.006);  // 3.0 mm
  EXPECT_NEAR(a.hem, b.hem, 0.015);      // 9.0 mm: the free hem, which 3 cm resolves least
  EXPECT_NEAR(a.hem_y, b.hem_y, 0.01);   // 5 mm
  EXPECT_NEAR(a.top_y, b.top_y, 0.01);   // 3 mm
  // and both where a straight skirt hangs: hip band on the 96 cm hips (15.3 cm radius
  // plus the 3 mm offset and the ease: 158.1 mm measured), the pattern's 55 cm from waist
  // to hem hanging nearly straight down (measured 0.555 m)
  EXPECT_NEAR(b.hip, 0.158, 0.005);
  EXPECT_NEAR(b.top_y - b.hem_y, 0.55, 0.01);
}

// CG's rows ordered by height (the default where seams couple the panels and the solve
// runs in chunks) solve the same systems as the model's own order, with the pairs as
// stitches and welded: the 2 cm skirt's first 0.2 s under implicit Euler, solved to
// 1e-10, is the same within 5 um (measured 0.28 um stitched, 0.41 um welded; a row
// permuted wrongly moves it by millimetres; at the default 1e-3 the two orders' solves
// differ within the tolerance, and stage 1 amplifies that to 12 mm in 0.25 s)
TEST(Garment, RowsOrderedByHeightSolveTheSameStepsAsTheModelsOrder) {
  test::TempDir dir;
  for (const std::string join : {"stitch", "weld"}) {
    std::vector<MeshFrame> last;
    for (const std::string order : {"auto", "model"}) {
      const fs::path scene =
          skirt_copy(dir.path() / join / order,
                     {{"integrator = \"leapfrog\"", "integrator = \"implicit_euler\""},
                      {"step_s = 4.0e-5", "step_s = 0.002\ncg_tolerance = 1e-10\ncg_max_iterations = 5000\ncg_row_order = \"" + order + "\""},
                      {"duration_s = 4.0", "duration_s = 0.125"},
                      {"gap_tolerance_m = 0.002", "gap_tolerance_m = 0.05\nseam_join = \"" + join + "\""}});
      const fs::path out = dir.path() / join / order / "out";
      const int code = run_simulate(parse_scene_file(scene.string()), {true, out.string()});
      const nlohmann::json manifest = read_manifest(out / "cache" / "manifest.json");
      ASSERT_EQ(code, kExitOk) << manifest.value("error", std::string());
      // pairs that start within the 5 cm tolerance are stitched (and welded) at once (46
      // of them): the stitches' stiff blocks, or the welded rows, are in the solve from
      // the first steps
      const auto& first = manifest["frames"][0];
      EXPECT_GT(first.at("stitched_pairs").get<int>(), 20) << join;
      EXPECT_EQ(first.contains("welded_pairs"), join == "weld");
      EXPECT_EQ(manifest["components"]["seams"]["join"], join);
      // welded from the second frame on (48 pairs, all 58 from the third: measured)
      if (join == "weld") {
        EXPECT_GT(manifest["frames"][1].at("welded_pairs").get<int>(), 40);
      }
      EXPECT_EQ(manifest["components"]["solver"]["row_order"], order == "auto" ? "height" : "model");
      EXPECT_EQ(manifest["components"]["solver"]["chunks"], 2);
      ASSERT_GE(manifest["frames"].size(), 5u) << manifest.value("error", std::string());
      last.push_back(read_obj_frame(out / "cache" / manifest["frames"].back().at("file").get<std::string>()));
    }
    const Matrix3X moved = last[1].positions_m - last[0].positions_m;
    EXPECT_LT(moved.colwise().norm().maxCoeff(), 5e-6) << join;
  }
}

TEST(Garment, AnAssemblyThatCannotCloseNamesTheOpenSeams) {
  test::TempDir dir;
  const SkirtRun r = run_skirt(dir.path(), "coons", "1.0", "0.05");
  EXPECT_EQ(r.exit_code, kExitAssemblyFailed);
  EXPECT_EQ(r.manifest["status"], "assembly_failed");
  const std::string error = r.manifest["error"];
  EXPECT_NE(error.find("left_side_seam (gap"), std::string::npos) << error;
  EXPECT_NE(error.find("right_side_seam (gap"), std::string::npos) << error;
  EXPECT_EQ(r.manifest["frames"].size(), 2u);  // ceil(0.05 s x 24 Hz) frames, kept
  for (const auto& f : r.manifest["frames"]) EXPECT_TRUE(fs::exists(r.out / "cache" / f.at("file").get<std::string>()));
}

}  // namespace
}  // namespace drape
