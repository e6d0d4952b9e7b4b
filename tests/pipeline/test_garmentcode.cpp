// GarmentCode pattern files (pipeline/scene/garmentcode_file): the curvature conventions
// against hand-computed points, the winding and the outer side, the stitches' direction,
// gathers, every malformed input named, the bundled samples, and the TOML conversion
// building the same model as the JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "pipeline/cache/manifest.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/garmentcode_file.h"
#include "pipeline/scene/body_measurements.h"
#include "sim/forces/hold_force.h"
#include "sim/forces/seam_force.h"
#include "sim/pattern/panel_grid.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(DRAPE_SOURCE_DIR) / "scenes";

// A scene around a pattern file: the garment on the 4-boundary grid at 5 cm (or `mesh`),
// a fabric given in full, gravity, implicit Euler at 1/240 s for one frame
std::string garment_scene(const std::string& pattern, const std::string& mesh = "coons") {
  return "[garment]\npattern = \"" + pattern + "\"\nmesh = \"" + mesh +
         "\"\nspacing_m = 0.05\noff_grain_cells = \"nearest\"\n\n"
         "[fabric]\ndensity_kg_m2 = 0.15\ntensile_weft_N_per_m = 1000.0\ntensile_warp_N_per_m = 1200.0\n"
         "shear_N_per_m = 100.0\nbending_N_m = 1.0e-5\ndamping_N_s_per_m = 0.01\n\n"
         "[forces]\ngravity_m_s2 = [0.0, -9.81, 0.0]\n\n"
         "[simulation]\nintegrator = \"implicit_euler\"\nstep_s = 0.004166666666666667\nduration_s = 0.041666666666666664\n"
         "frame_rate_hz = 24.0\n";
}

// A square panel 100 cm a side, corners (0, 0), (100, 0), (100, 100), (0, 100) cm
// counter-clockwise, its first edge (the bottom, +x) curved as given; translation and
// rotation as given
std::string square_panel(const std::string& name, const std::string& curvature, const std::string& translation = "[0, 0, 0]",
                         const std::string& rotation = "[0, 0, 0]", bool clockwise = false) {
  const std::string vertices = clockwise ? "[[0, 0], [0, 100], [100, 100], [100, 0]]" : "[[0, 0], [100, 0], [100, 100], [0, 100]]";
  return "\"" + name + "\": {\"translation\": " + translation + ", \"rotation\": " + rotation + ", \"vertices\": " + vertices +
         ", \"edges\": [{\"endpoints\": [0, 1]" + (curvature.empty() ? "" : ", \"curvature\": " + curvature) +
         "}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3]}, {\"endpoints\": [3, 0]}]}";
}

std::string spec(const std::string& panels, const std::string& stitches = "[]", const std::string& properties = "") {
  return "{\"pattern\": {\"panels\": {" + panels + "}, \"stitches\": " + stitches + "},\n \"properties\": {" +
         (properties.empty() ? "\"curvature_coords\": \"relative\", \"units_in_meter\": 100" : properties) + "}}\n";
}

struct Written {
  test::TempDir dir;
  fs::path scene;
};

// the spec as dir/g/pattern.json with a scene beside it
std::unique_ptr<Written> write_spec(const std::string& json, const std::string& mesh = "coons") {
  auto w = std::make_unique<Written>();
  fs::create_directories(w->dir.path() / "g");
  std::ofstream(w->dir.path() / "g" / "pattern.json") << json;
  w->scene = test::write_scene(w->dir.path(), "g", garment_scene("pattern.json", mesh));
  return w;
}

GarmentDesc garment_of(const std::string& json) {
  const auto w = write_spec(json);
  return *parse_scene_file(w->scene.string()).garment;
}

// the largest distance from the chord (0, 0) -> (1, 0) m of panel 0's first edge,
// signed (+y: to the chord's left), and the x where it is
std::pair<Real, Real> farthest_from_bottom_chord(const GarmentDesc& g) {
  const Outline& o = g.panels.at(0).outline;
  const std::vector<Vec2> pts = o.edge_points(o.edge("e0"));
  Real best = 0, at = 0;
  for (const Vec2& p : pts)
    if (std::abs(p.y()) > std::abs(best)) best = p.y(), at = p.x();
  return {best, at};
}

// the curve's points within `tol` of the polyline of panel 0's edge e0
Real distance_to_edge(const GarmentDesc& g, const Vec2& q) {
  const Outline& o = g.panels.at(0).outline;
  const std::vector<Vec2> pts = o.edge_points(o.edge("e0"));
  Real best = 1e9;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const Vec2 d = pts[k + 1] - pts[k];
    const Real t = std::clamp((q - pts[k]).dot(d) / d.squaredNorm(), Real(0), Real(1));
    best = std::min(best, (pts[k] + t * d - q).norm());
  }
  return best;
}

std::string spec_error(const std::string& json) {
  const auto w = write_spec(json);
  try {
    parse_scene_file(w->scene.string());
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

// Quadratic, relative: control point S + a d + b perp(d), perp(d) = (-d_y, d_x) (to the
// chord's left). For [0.5, 0.2] on the 1 m bottom edge the control point is (0.5, 0.2) m
// and the curve's middle B(1/2) = S/4 + q/2 + E/4 = (0.5, 0.1) m; the flattened edge
// passes within the flattening tolerance (1 mm) of it
TEST(GarmentCode, QuadraticCurvesPassThroughTheirHandComputedMiddle) {
  for (const std::string& c : {std::string("{\"type\": \"quadratic\", \"params\": [[0.5, 0.2]]}"), std::string("[0.5, 0.2]")}) {
    const GarmentDesc g = garment_of(spec(square_panel("p", c)));
    EXPECT_LT(distance_to_edge(g, Vec2(0.5, 0.1)), 1e-3) << c;
    const auto [y, x] = farthest_from_bottom_chord(g);
    EXPECT_NEAR(y, 0.1, 1e-3) << c;
    EXPECT_NEAR(x, 0.5, 0.05) << c;
  }
  // absolute control points, in the pattern's unit (cm): the same curve
  const GarmentDesc a = garment_of(spec(square_panel("p", "{\"type\": \"quadratic\", \"params\": [[50, 20]]}"), "[]",
                                        "\"curvature_coords\": \"absolute\", \"units_in_meter\": 100"));
  EXPECT_LT(distance_to_edge(a, Vec2(0.5, 0.1)), 1e-3);
}

// Cubic, relative [[0.25, 0.3], [0.75, 0.3]]: controls (0.25, 0.3) and (0.75, 0.3) m;
// B(1/2) = (S + 3 c1 + 3 c2 + E) / 8 = (0.5, 0.225) m, B(1/4) = (27 S + 27 c1 + 9 c2 + E) / 64
TEST(GarmentCode, CubicCurvesPassThroughTheirHandComputedPoints) {
  const GarmentDesc g = garment_of(spec(square_panel("p", "{\"type\": \"cubic\", \"params\": [[0.25, 0.3], [0.75, 0.3]]}")));
  EXPECT_LT(distance_to_edge(g, Vec2(0.5, 0.225)), 1e-3);
  const Vec2 quarter = (27 * Vec2(0.25, 0.3) + 9 * Vec2(0.75, 0.3) + Vec2(1, 0)) / 64;
  EXPECT_LT(distance_to_edge(g, quarter), 1e-3);
}

// Circle [radius 100 cm, large_arc, right] on the 1 m chord: the small arc's sagitta is
// r - sqrt(r^2 - (c/2)^2) = 1 - sqrt(0.75) = 0.1340 m, the large arc's r + sqrt(..) =
// 1.8660 m, on the chord's right (-y for the bottom edge running +x) when right = 1
TEST(GarmentCode, CircleArcsLieOnTheSideAndAtTheSagittaTheirFlagsSay) {
  const Real small = 1 - std::sqrt(0.75), large = 1 + std::sqrt(0.75);
  struct Case {
    const char* params;
    Real sagitta;  // signed: + to the chord's left
  };
  for (const Case& c : {Case{"[100, 0, 1]", -small}, Case{"[100, 0, 0]", small}, Case{"[100, 1, 1]", -large}}) {
    const GarmentDesc g = garment_of(spec(square_panel("p", std::string("{\"type\": \"circle\", \"params\": ") + c.params + "}")));
    const auto [y, x] = farthest_from_bottom_chord(g);
    EXPECT_NEAR(y, c.sagitta, 1e-3) << c.params;
    EXPECT_NEAR(x, 0.5, 0.1) << c.params;  // (the flattened arc's farthest corner, within 1 mm of the top)
    EXPECT_LT(distance_to_edge(g, Vec2(0.5, c.sagitta)), 1e-3) << c.params;
  }
  // a large arc of radius 55 cm bulging to the left of the bottom edge (into the panel)
  // crosses its right side at (1, 0.458) m: a self-intersecting outline, named
  const std::string e = spec_error(spec(square_panel("p", "{\"type\": \"circle\", \"params\": [55, 1, 0]}")));
  EXPECT_NE(e.find("pattern.panels.p"), std::string::npos) << e;
  EXPECT_NE(e.find("intersect"), std::string::npos) << e;
}

// The winding tells the outer side: a counter-clockwise panel faces +z, a clockwise one
// (GarmentCode's back panels) is mirrored and turned over, so that its corners land where
// the file puts them (world = R (u, v, 0) + t) and its outer side faces -z
TEST(GarmentCode, AClockwisePanelLandsWhereGivenWithItsOuterSideOnMinusZ) {
  const GarmentDesc g = garment_of(spec(square_panel("front", "", "[10, 100, 20]") + ", " +
                                        square_panel("back", "", "[10, 100, -20]", "[0, 30, 0]", true)));
  ASSERT_EQ(g.panels.size(), 2u);
  const PanelDesc& front = g.panels[0].outline.panel == "front" ? g.panels[0] : g.panels[1];
  const PanelDesc& back = g.panels[0].outline.panel == "back" ? g.panels[0] : g.panels[1];
  EXPECT_FALSE(front.mirrored);
  EXPECT_TRUE(back.mirrored);
  // the outer normals: R (0, 0, 1) for the front, R (0, 0, -1) for the back
  EXPECT_TRUE(front.placement.rotation.col(2).isApprox(Vec3::UnitZ()));
  const Mat3 r30 = Eigen::AngleAxis<Real>(30 * M_PI / 180, Vec3::UnitY()).toRotationMatrix();
  EXPECT_TRUE(back.placement.rotation.col(2).isApprox(-(r30 * Vec3::UnitZ()), 1e-12));
  // each written corner of the back, (0, 0), (0, 1), (1, 1), (1, 0) m in loop order, lands
  // at R (u, v, 0) + t
  const std::vector<Vec2> written = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  for (std::size_t k = 0; k < written.size(); ++k) {
    const Index i = back.outline.edges[k].from;
    const Vec3 expect = Vec3(0.1, 1.0, -0.2) + r30 * Vec3(written[k].x(), written[k].y(), 0);
    EXPECT_LT((back.placement.place(back.outline.points[size_t(i)]) - expect).norm(), 1e-12) << "corner " << k;
  }
  // the mirrored outline runs counter-clockwise with its edges walking as written: edge
  // e0 from the written corner 0 to corner 1
  EXPECT_GT(back.outline.signed_area_m2(), 0);
  EXPECT_EQ(back.outline.edges[0].from, 0);
}

// GarmentCode's rotation is XYZ Euler, extrinsic (scipy's from_euler("xyz")): R = Rz Ry
// Rx. Both samples use zero rotations; sleeves and collars do not. Hand-computed for
// rotation [90, 90, 0]: Rx(90) takes (1, 0, 0) to itself and Ry(90) then to (0, 0, -1);
// Rx(90) takes (0, 1, 0) to (0, 0, 1) and Ry(90) then to (1, 0, 0). (The other order,
// Rx Ry, would put them at (0, 1, 0) and (0, 0, 1).) And [0, 0, 90]: (1, 0, 0) -> (0, 1, 0)
TEST(GarmentCode, RotationsAreXyzEulerAppliedXFirstAsGarmentCodeWritesThem) {
  const GarmentDesc g = garment_of(spec(square_panel("sleeve", "", "[10, 100, 20]", "[90, 90, 0]") + ", " +
                                        square_panel("collar", "", "[0, 0, 0]", "[0, 0, 90]")));
  for (const PanelDesc& p : g.panels) {
    const bool sleeve = p.outline.panel == "sleeve";
    const Vec3 t = sleeve ? Vec3(0.1, 1.0, 0.2) : Vec3::Zero();
    const Vec3 at_u = sleeve ? Vec3(0, 0, -1) : Vec3(0, 1, 0), at_v = sleeve ? Vec3(1, 0, 0) : Vec3(-1, 0, 0);
    // the corners (1, 0) and (0, 1) m: edges e0 and e1 end there
    const Vec3 u = p.placement.place(p.outline.points[size_t(p.outline.edges[0].to)]);
    const Vec3 v = p.placement.place(p.outline.points[size_t(p.outline.edges[2].to)]);
    EXPECT_LT((u - (t + at_u)).norm(), 1e-12) << p.outline.panel << " " << u.transpose();
    EXPECT_LT((v - (t + at_v)).norm(), 1e-12) << p.outline.panel << " " << v.transpose();
  }
}

// A stitch pairs the start of its first edge with the end of its second (the second side
// walked backwards); "right_wrong" pairs start with start. Every stitch may gather.
TEST(GarmentCode, StitchesPairStartWithEndUnlessRightWrong) {
  const std::string panels = square_panel("a", "", "[0, 100, 10]") + ", " + square_panel("b", "", "[0, 100, -10]", "[0, 0, 0]", true);
  const GarmentDesc g = garment_of(spec(panels, "[[{\"panel\": \"a\", \"edge\": 1}, {\"panel\": \"b\", \"edge\": 3}], "
                                                "[{\"panel\": \"a\", \"edge\": 3}, {\"panel\": \"b\", \"edge\": 1}, \"right_wrong\"]]"));
  ASSERT_EQ(g.seams.size(), 2u);
  EXPECT_EQ(g.seams[0].name, "a.e1-b.e3");
  EXPECT_EQ(g.seams[0].a.edge, "e1");
  EXPECT_FALSE(g.seams[0].a.reversed);
  EXPECT_TRUE(g.seams[0].b.reversed);
  EXPECT_FALSE(g.seams[1].a.reversed);
  EXPECT_FALSE(g.seams[1].b.reversed);
  EXPECT_TRUE(g.seams[0].gathered && g.seams[1].gathered);
}

// Sides of different lengths (a gather of 1.5 : 1) pair by arc-length fraction: each node
// of the shorter side gets one pair, and the seam is not warned about
TEST(GarmentCode, AGatherPairsEveryNodeOfTheShorterSide) {
  // panel "long": 150 cm bottom edge; panel "short": 100 cm top edge; sewn bottom to top
  const std::string longer =
      "\"long\": {\"translation\": [0, 100, 0], \"rotation\": [0, 0, 0], \"vertices\": [[0, 0], [150, 0], [150, 50], [0, 50]], "
      "\"edges\": [{\"endpoints\": [0, 1]}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3]}, {\"endpoints\": [3, 0]}]}";
  const std::string shorter =
      "\"short\": {\"translation\": [25, 0, 0], \"rotation\": [0, 0, 0], \"vertices\": [[0, 0], [100, 0], [100, 90], [0, 90]], "
      "\"edges\": [{\"endpoints\": [0, 1]}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3]}, {\"endpoints\": [3, 0]}]}";
  const auto w = write_spec(spec(longer + ", " + shorter, "[[{\"panel\": \"long\", \"edge\": 0}, {\"panel\": \"short\", \"edge\": 2}]]"));
  const SceneDesc scene = parse_scene_file(w->scene.string());
  const auto sim = build_simulation(scene);
  const SeamForce* seams = sim->forces().find<SeamForce>();
  ASSERT_NE(seams, nullptr);
  // the short side has 100 / 5 + 1 = 21 nodes, the long one 31
  EXPECT_EQ(seams->pairs().size(), 21);
}

// Every malformed input is an error naming the file, the line, the key and what is wrong
TEST(GarmentCode, MalformedSpecificationsAreNamedErrors) {
  const std::string good = square_panel("a", "") + ", " + square_panel("b", "", "[0, 0, -10]", "[0, 0, 0]", true);
  struct Case {
    std::string json, expect;
  };
  const std::vector<Case> cases = {
      {"{\"pattern\": {\"panels\": {", "not valid JSON"},
      {"{\"patterns\": {}}", "expected a GarmentCode specification"},
      // a number beyond a double's range (found by fuzz_garmentcode)
      {test::replace_once(spec(good), "\"translation\": [0, 0, 0]", "\"translation\": [17.896E707, 0, 0]"),
       "not valid JSON: [json.exception.out_of_range.406] number overflow"},
      {spec(good, "[[{\"panel\": \"c\", \"edge\": 0}, {\"panel\": \"b\", \"edge\": 1}]]"),
       "pattern.stitches[0]: no panel named 'c'"},
      {spec(good, "[[{\"panel\": \"a\", \"edge\": 4}, {\"panel\": \"b\", \"edge\": 1}]]"),
       "pattern.stitches[0]: panel 'a' has edges 0 to 3, not 4"},
      {spec(good, "[[{\"panel\": \"a\", \"edge\": 1}, {\"panel\": \"b\", \"edge\": 3}], [{\"panel\": \"b\", \"edge\": 3}, "
                  "{\"panel\": \"a\", \"edge\": 2}]]"),
       "pattern.stitches[1]: panel 'b', edge 3 is in stitch 0 already"},
      {spec(good, "[[{\"panel\": \"a\", \"edge\": 1}, {\"panel\": \"b\", \"edge\": 3}, \"inside_out\"]]"),
       "expected the third entry to be \"right_wrong\""},
      {spec(test::replace_once(good, "{\"endpoints\": [2, 3]}", "{\"endpoints\": [3, 2]}")),
       "pattern.panels.a.edges[1]: the edges do not form a closed loop: edge 1 ends at vertex 2, edge 2 starts at vertex 3"},
      {spec(test::replace_once(good, "{\"endpoints\": [2, 3]}", "{\"endpoints\": [2, 7]}")),
       "pattern.panels.a.edges[2].endpoints: expected vertex indices from 0 to 3, got 7"},
      {spec(square_panel("a", "{\"type\": \"spline\", \"params\": [[0.5, 0.1]]}")),
       "pattern.panels.a.edges[0].curvature.type: unknown curvature type \"spline\""},
      {spec(square_panel("a", "{\"type\": \"circle\", \"params\": [40, 0, 1]}")), "the arc's radius 40 is below half its chord (50"},
      {spec(test::replace_once(square_panel("a", ""), "[100, 100]", "[-50, 50]")), "pattern.panels.a"},
      {spec(good, "[]", "\"units_in_meter\": 0"), "properties.units_in_meter: expected a positive number"},
  };
  for (const Case& c : cases) {
    const std::string e = spec_error(c.json);
    EXPECT_NE(e.find("pattern.json:"), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected \"" << c.expect << "\" in: " << e;
  }
  // the self-intersecting outline says so, and the line is the panel's
  const std::string bowtie = spec(test::replace_once(square_panel("a", ""), "[[0, 0], [100, 0], [100, 100], [0, 100]]",
                                                     "[[0, 0], [100, 0], [0, 100], [60, 120]]"));
  EXPECT_NE(spec_error(bowtie).find("intersect"), std::string::npos) << spec_error(bowtie);
  // an unknown panel in panel_order
  EXPECT_NE(spec_error(test::replace_once(spec(good), "\"stitches\"", "\"panel_order\": [\"a\", \"z\"], \"stitches\""))
                .find("pattern.panel_order: no panel named 'z'"),
            std::string::npos);
}

// The bundled flared skirt: four panels, six stitches; its hem is an arc of radius
// 58.438 cm on a 107.98 cm chord (vertices 1 and 2 of skirt_front), r theta = 137.69 cm long
TEST(GarmentCode, TheBundledSkirtReadsWithItsArcLengths) {
  const SourcePattern p = read_garmentcode_file((kScenes / "garmentcode_skirt" / "flare_skirt_specification.json").string());
  ASSERT_EQ(p.panels.size(), 4u);
  EXPECT_EQ(p.seams.size(), 6u);
  EXPECT_EQ(p.panels[0].name, "wb_back");  // the file's panel_order
  const SceneDesc scene = parse_scene_file((kScenes / "garmentcode_skirt" / "scene.toml").string());
  const PanelDesc* front = nullptr;
  for (const PanelDesc& d : scene.garment->panels)
    if (d.outline.panel == "skirt_front") front = &d;
  ASSERT_NE(front, nullptr);
  const Real chord = 1.0797869418, r = 0.5843764818629771;
  const Real arc = r * 2 * std::asin(chord / 2 / r);
  EXPECT_NEAR(arc, 1.3769, 1e-4);
  EXPECT_NEAR(polyline_length(front->outline.edge_points(front->outline.edge("e1"))), arc, 1e-3);
}

// the bundled tee's scene copied into dir/tee (with the fabrics and the body beside it,
// where its relative paths look), the edits applied to its text
fs::path tee_copy(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  const fs::path d = dir / "tee";
  fs::create_directories(d);
  fs::copy(kScenes / "fabrics", dir / "fabrics");
  fs::create_directories(dir / "bodies");
  fs::copy(kScenes / "bodies" / "mean_all", dir / "bodies" / "mean_all");
  fs::copy_file(kScenes / "garmentcode_tee" / "tee_specification.json", d / "tee_specification.json");
  std::string text = test::read_text(kScenes / "garmentcode_tee" / "scene.toml");
  for (const auto& [from, to] : edits) text = test::replace_once(text, from, to);
  std::ofstream(d / "scene.toml") << text;
  return d / "scene.toml";
}

fs::path tee_scene_with(const fs::path& dir, const std::string& pattern);

// The bundled tee's scene sewing the tee with wider sleeves (tests/pipeline/data: six
// panels, twelve stitches, sleeves of two 19 cm panels turned 50 degrees about z). On the
// 4-boundary grid the outline points nearest the corners of the back sleeve's box fall on
// its cap's curve and fold the grid; the corners are then its four vertices, the ends of
// its edges
TEST(GarmentCode, TheTeesSleevesFallBackToTheirVerticesAsCorners) {
  test::TempDir wide;
  const fs::path wide_scene = tee_scene_with(wide.path(), "tee_wide_sleeves_specification.json");
  const SourcePattern p = read_garmentcode_file((wide_scene.parent_path() / "tee_wide_sleeves_specification.json").string());
  ASSERT_EQ(p.panels.size(), 6u);
  EXPECT_EQ(p.seams.size(), 12u);
  const SceneDesc scene = parse_scene_file(wide_scene.string());
  const PanelDesc* sleeve = nullptr;
  for (const PanelDesc& d : scene.garment->panels)
    if (d.outline.panel == "left_sleeve_b") sleeve = &d;
  ASSERT_NE(sleeve, nullptr);
  const Outline& o = sleeve->outline;
  const GridResolution res{0.02, 0, 0};
  EXPECT_THROW(coons_grid(o, automatic_corners(o, 0), res), PatternError);
  const ChosenCorners c = choose_corners(o, 0, res);
  EXPECT_TRUE(c.at_edge_ends);
  std::vector<Index> starts;
  for (const OutlineEdge& e : o.edges) starts.push_back(e.from);
  for (Index k : c.corners) EXPECT_NE(std::find(starts.begin(), starts.end(), k), starts.end()) << k;
  // the grid returned is the one on those corners, and no cell folds
  EXPECT_EQ(c.grid.uv_m, coons_grid(o, c.corners, res).uv_m);
  EXPECT_GT(smallest_cell_triangle_area(c.grid), 0);
  // a panel the box rule meshes keeps the box rule's corners
  const PanelDesc& torso = scene.garment->panels.front();
  const ChosenCorners t = choose_corners(torso.outline, 0, res);
  EXPECT_FALSE(t.at_edge_ends);
  EXPECT_EQ(t.corners, automatic_corners(torso.outline, 0));
  // the pencil dress's back skirt, its four darts in the top chain, meshes on the box
  // rule's corners: the grid is laid over the darts' chords and the darts cut out, each
  // leg with nodes of its own (8 or 9 pairs a dart at 2 cm, drape check)
  const GarmentDesc dg = garment_of(test::read_text(kScenes / "garmentcode_dress" / "dress_pencil_specification.json"));
  const PanelDesc* skirt_back = nullptr;
  for (const PanelDesc& d : dg.panels)
    if (d.outline.panel == "skirt_back") skirt_back = &d;
  ASSERT_NE(skirt_back, nullptr);
  const ChosenCorners sb = choose_corners(skirt_back->outline, 0, res);
  EXPECT_FALSE(sb.at_edge_ends);
  for (const char* leg : {"e4", "e5", "e7", "e8", "e11", "e12", "e14", "e15"})
    EXPECT_GE(sb.grid.edge("skirt_back", leg).nodes.size(), 7u) << leg;
  // where both rules fold, the error says so once: an L-shaped panel, whose box's
  // corners are its vertices and whose top chain then runs down its inner corner
  Outline l;
  l.panel = "L";
  l.points = {{0, 0}, {1, 0}, {1, 0.2}, {0.2, 0.2}, {0.2, 1}, {0, 1}};
  l.edges = {{"a", 0, 1}, {"b", 1, 2}, {"c", 2, 3}, {"d", 3, 4}, {"e", 4, 5}, {"f", 5, 0}};
  validate_outline(l);
  try {
    choose_corners(l, 0, {0.1, 0, 0});
    ADD_FAILURE() << "the L-shaped panel meshed on the 4-boundary grid";
  } catch (const PatternError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the edge ends nearest the box's corners fold it at the same cell"), std::string::npos) << m;
    EXPECT_EQ(m.find("folds over"), m.rfind("folds over")) << m;
  }
  // drape check says which rule chose them
  test::TempDir dir;
  const fs::path copy = tee_copy(dir.path(), {{"mesh = \"uniform\"", "mesh = \"coons\""},
                                              {"pattern = \"tee_specification.json\"",
                                               "pattern = \"tee_wide_sleeves_specification.json\""}});
  fs::copy_file(fs::path(DRAPE_SOURCE_DIR) / "tests" / "pipeline" / "data" / "tee_wide_sleeves_specification.json",
                copy.parent_path() / "tee_wide_sleeves_specification.json");
  const test::CommandResult r = test::run_drape("check " + copy.string(), DRAPE_SOURCE_DIR);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::size_t at = r.output.find("panel left_sleeve_b:");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("corners chosen (the edge ends nearest the corners of its box", at),
            r.output.find("corners", at))
      << r.output;
}

// The 4-boundary grid keeps the ends of edges inside its chains as nodes unless that folds
// the grid: the pencil dress's front skirt keeps them, so its 1.1 cm edge between its top
// corners (e4) is a step of its own at 2 cm, both ends nodes; its front bodice's chains,
// kept at their edge ends, fold at 1 cm, and it is meshed at equal steps over each chain
// instead, which drape check says
TEST(GarmentCode, AGridThatFoldsWithItsEdgeEndsKeptFallsBackToEqualSteps) {
  const GarmentDesc dg = garment_of(test::read_text(kScenes / "garmentcode_dress" / "dress_pencil_specification.json"));
  auto panel = [&](const std::string& name) -> const PanelDesc& {
    for (const PanelDesc& d : dg.panels)
      if (d.outline.panel == name) return d;
    throw std::runtime_error("no panel " + name);
  };
  const ChosenCorners front = choose_corners(panel("skirt_front").outline, 0, {0.02, 0, 0});
  EXPECT_FALSE(front.grid.edge_ends_dropped);
  const GridEdge& e4 = front.grid.edge("skirt_front", "e4");
  ASSERT_EQ(e4.nodes.size(), 2u);
  EXPECT_NEAR(e4.s.front(), 0, 1e-12);
  EXPECT_NEAR(e4.s.back(), e4.length_m, 1e-12);
  EXPECT_NEAR(e4.length_m, 0.011, 0.001);
  const ChosenCorners bodice = choose_corners(panel("right_ftorso").outline, 0, {0.01, 0, 0});
  EXPECT_TRUE(bodice.grid.edge_ends_dropped);
  EXPECT_GT(smallest_cell_triangle_area(bodice.grid), 0);
  // at equal steps over each chain an edge end inside a chain is in general no node
  Index between = 0;
  for (const GridEdge& e : bodice.grid.edges) between += e.s.front() > 1e-9 || e.s.back() < e.length_m - 1e-9 ? 1 : 0;
  EXPECT_GT(between, 0);
  test::TempDir dir;
  const fs::path g = dir.path() / "dress";
  fs::create_directories(g);
  fs::copy_file(kScenes / "garmentcode_dress" / "dress_pencil_specification.json", g / "dress.json");
  std::string scene = test::read_text(kScenes / "garmentcode_dress" / "scene.toml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = scene.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    scene.replace(at, from.size(), to);
  };
  replace("mesh = \"uniform\"", "mesh = \"coons\"");
  replace("spacing_m = 0.0125", "spacing_m = 0.01");
  replace("\"dress_pencil_specification.json\"", "\"dress.json\"");
  const fs::path bodies = fs::path(DRAPE_SOURCE_DIR) / "scenes" / "bodies";
  for (std::size_t at = scene.find("../bodies"); at != std::string::npos; at = scene.find("../bodies"))
    scene.replace(at, 9, bodies.string());
  std::ofstream(g / "scene.toml") << scene;
  fs::create_directory_symlink(fs::path(DRAPE_SOURCE_DIR) / "scenes" / "fabrics", dir.path() / "fabrics");
  const test::CommandResult r = test::run_drape("check " + (g / "scene.toml").string(), DRAPE_SOURCE_DIR);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::size_t at = r.output.find("panel right_ftorso:");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_LT(r.output.find("the ends of edges inside its sides are not nodes (keeping them folds the grid)", at),
            r.output.find("panel ", at + 6))
      << r.output;
}

// a garment scene simulated: its manifest, after checking that it sewed: the seams
// counted, closed by the time given, nothing inside the body at any frame, every seam
// within 2 mm at the end
nlohmann::json simulated_and_sewn(const fs::path& scene, std::size_t seams, double closed_by_s) {
  const fs::path out = scene.parent_path() / "out";
  EXPECT_EQ(run_simulate(parse_scene_file(scene.string()), {true, out.string()}), kExitOk);
  const nlohmann::json m = read_manifest(out / "cache" / "manifest.json");
  EXPECT_EQ(m["assembly"]["seams"].size(), seams);
  EXPECT_LT(m["assembly"]["closed_at_s"].get<double>(), closed_by_s);
  for (const auto& f : m["frames"]) EXPECT_EQ(f.at("inside_body"), 0) << "frame " << f.at("index");
  for (const auto& [seam, gap] : m["frames"].back().at("seam_gaps_m").items()) EXPECT_LT(gap.get<double>(), 0.002) << seam;
  return m;
}

// The tee sewn on the mean body at 3 cm on the uniform grid (stage 1 and 0.25 s of
// drape): every seam closes (measured at 0.42 s), no particle is inside the body at any
// frame, and the sleeves hang on the arms (the cloth spans 0.77 m across, the torso
// panels 0.54 m). The pushes out of the body that do not shrink with the step (the
// armpits) are retried once, not down to a sixteenth of the step (measured: 61 of 237
// steps retried)
TEST(GarmentCode, TheTeeSewsItsSleevesOnTheMeanBody) {
  test::TempDir dir;
  const fs::path scene = tee_copy(dir.path(), {{"spacing_m = 0.02 ", "spacing_m = 0.03 "}, {"duration_s = 3.0", "duration_s = 0.25"}});
  const nlohmann::json m = simulated_and_sewn(scene, 12, 2.0);
  const auto& last = m["frames"].back();
  EXPECT_EQ(last.at("stitched_pairs"), m["assembly"]["pairs"]);
  const double across = last.at("bounds_m")[1][0].get<double>() - last.at("bounds_m")[0][0].get<double>();
  EXPECT_GT(across, 0.65);
  EXPECT_LT(last.at("rejected_steps").get<double>(), 0.6 * last.at("steps").get<double>());
}

// the bundled tee's scene (0.25 s of drape) sewing a pattern of tests/pipeline/data in
// place of the tee
fs::path tee_scene_with(const fs::path& dir, const std::string& pattern) {
  const fs::path scene = tee_copy(dir, {{"pattern = \"tee_specification.json\"", "pattern = \"" + pattern + "\""},
                                        {"duration_s = 3.0", "duration_s = 0.25"}});
  fs::copy_file(fs::path(DRAPE_SOURCE_DIR) / "tests" / "pipeline" / "data" / pattern, scene.parent_path() / pattern);
  return scene;
}

// A hoodie written for the tests in GarmentCode's format (tests/pipeline/data: the
// bundled tee with its neckline split at the shoulders, and two hood sides turned 90
// degrees about y either side of the head at x = +-12 cm, joined at the back and over
// the top, their lower edges sewn to the front and back necklines; 8 panels, 18
// stitches), read as it is on the mean body at 2 cm. Every seam closes in stage 1
// (measured 0.54 s) and no particle is inside the body at any frame
TEST(GarmentCode, AHoodieWrittenInTheFormatSewsOnTheMeanBody) {
  test::TempDir dir;
  const fs::path scene = tee_scene_with(dir.path(), "hoodie_specification.json");
  const nlohmann::json m = simulated_and_sewn(scene, 18, 1.5);
  const auto& last = m["frames"].back();
  // the hood stands over the head: the garment reaches above the crown (the body is
  // 1.72 m tall; measured 1.81 m at the end of 3 s of drape)
  EXPECT_GT(last.at("bounds_m")[1][1].get<double>(), 1.72);
}

// A stand collar, the same way (tests/pipeline/data/collar_specification.json: the
// hoodie's tee with two collar halves in place of the hood, 23 cm long and 4 cm tall at
// the centre back, open at the front, sewn to each other at the back and to the front
// and back necklines; 8 panels, 17 stitches). Every seam closes in stage 1 (measured
// 0.50 s), nothing is inside the body at any frame, and the collar stands: its top is
// above the back neckline (the back panel's highest particle, measured 1.481 m) by most
// of its 4 cm (measured 1.521 m after 1 s of drape); folded down over the shoulders it
// would be below it
TEST(GarmentCode, AStandCollarWrittenInTheFormatSewsAndStands) {
  test::TempDir dir;
  const fs::path scene = tee_scene_with(dir.path(), "collar_specification.json");
  const nlohmann::json m = simulated_and_sewn(scene, 17, 1.0);
  EXPECT_GT(m["frames"].back().at("bounds_m")[1][1].get<double>(), 1.481 + 0.025);
}

// The bundled skirt on the mean body: GarmentCode lays the back panel 2.25 cm into the
// buttocks, so `drape check` says it is moved out (that panel only), and the body's
// repair is only its near-duplicate vertices and non-manifold edges (its faces' shared
// vertices are not reported)
TEST(GarmentCode, CheckSaysWhichPanelStartsInsideTheBodyAndMovesItOut) {
  const test::CommandResult r = test::run_drape("check scenes/garmentcode_skirt/scene.toml", DRAPE_SOURCE_DIR);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("panel 'skirt_back': 53 of its 882 particles were laid out inside a body; the panel starts "),
            std::string::npos)
      << r.output;
  const std::size_t first = r.output.find("laid out inside");
  EXPECT_EQ(r.output.find("laid out inside", first + 1), std::string::npos) << "only the back panel: " << r.output;
  EXPECT_EQ(r.output.find("start inside"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mean_all.obj: 72 near-duplicate vertices merged"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("seam wb_front.e0-wb_back.e3: 3 pairs"), std::string::npos) << r.output;
  // the 4-boundary corners, chosen for every panel (GarmentCode gives none), and where they
  // fell: the back skirt's bottom two inside its hem arc e2 (the outline points nearest its
  // box's lower corners), its top two at the ends of its side edges
  EXPECT_NE(r.output.find("corners chosen (the outline points nearest the corners of its box along the grain): "
                          "bottom-left point 17 (-0.549, -0.367) m, inside e2; bottom-right point 30 (0.229, -0.367) m, "
                          "inside e2; top-right point 34 (0.380, -0.155) m, where e3 starts; top-left point 13 "
                          "(-0.700, -0.155) m, where e2 starts"),
            std::string::npos)
      << r.output;
}

// A 1 m square panel at z = 0 through a 40 cm cube whose top face is at z = 5 cm, contact
// offset 2.5 mm: a particle is inside (deeper than the offset) below z = 4.75 cm, so the
// least whole millimetres that clear it are 48, and the panel moves 48 + 2.5 mm along its
// outer side, rigidly: counter-clockwise (outer side +z) up; clockwise (outer side -z,
// the cube then from z = -5 cm up) down. clear_bodies = false keeps it in place, with a
// warning; clear_bodies of the wrong type is a named error
TEST(GarmentCode, APanelLaidIntoABodyMovesOutAlongItsOuterSideByTheLeastThatClearsIt) {
  // the cube [0.3, 0.7] x [0.3, 0.7] x [z0, z0 + 0.4] m, faces outward
  const auto cube = [](Real z0) {
    std::string obj;
    for (int k = 0; k < 8; ++k)
      obj += "v " + std::to_string(k & 1 ? 0.7 : 0.3) + " " + std::to_string(k & 2 ? 0.7 : 0.3) + " " +
             std::to_string(k & 4 ? z0 + 0.4 : z0) + "\n";
    return obj + "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
  };
  const std::string body = "\n[[colliders]]\ntype = \"mesh\"\nfile = \"cube.obj\"\nunits = \"m\"\noffset_m = 0.0025\n";
  for (bool clockwise : {false, true}) {
    const auto w = write_spec(spec(square_panel("p", "", "[0, 0, 0]", "[0, 0, 0]", clockwise)));
    const fs::path folder = w->scene.parent_path();
    std::ofstream(folder / "cube.obj") << cube(clockwise ? -0.05 : -0.35);
    std::string text = test::read_text(w->scene) + body;
    std::ofstream(folder / "moved.toml") << text;
    std::ofstream(folder / "kept.toml")
        << test::replace_once(text, "off_grain_cells = \"nearest\"", "off_grain_cells = \"nearest\"\nclear_bodies = false");
    const auto moved = build_simulation(parse_scene_file((folder / "moved.toml").string()));
    const auto kept = build_simulation(parse_scene_file((folder / "kept.toml").string()));
    const PanelRange& p = moved->model().panels.at(0);
    EXPECT_NEAR(p.moved_clear_m, 0.0505, 1e-12) << clockwise;
    EXPECT_EQ(kept->model().panels.at(0).moved_clear_m, 0);
    EXPECT_GT(kept->colliders()[0]->count_inside(kept->state().x_m), 0);
    EXPECT_EQ(moved->colliders()[0]->count_inside(moved->state().x_m), 0);
    const Matrix3X shift = moved->state().x_m - kept->state().x_m;
    for (Index i = 0; i < shift.cols(); ++i)
      EXPECT_LT((shift.col(i) - Vec3(0, 0, clockwise ? -0.0505 : 0.0505)).norm(), 1e-12) << clockwise << " " << i;
  }
  const auto w = write_spec(spec(square_panel("p", "")));
  std::ofstream(w->scene.parent_path() / "cube.obj") << cube(-0.35);
  std::ofstream(w->scene.parent_path() / "bad.toml")
      << test::replace_once(test::read_text(w->scene) + body, "off_grain_cells = \"nearest\"", "off_grain_cells = \"nearest\"\nclear_bodies = \"yes\"");
  try {
    parse_scene_file((w->scene.parent_path() / "bad.toml").string());
    ADD_FAILURE() << "clear_bodies = \"yes\" was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "garment.clear_bodies") << e.what();
    EXPECT_EQ(e.line, 6) << e.what();
  }
}

// The pencil dress on the uniform grid at 1 cm: boundary cells squashed onto the outline
// so far that no angle fits are an error by default; with off_grain_cells = "nearest"
// they are fitted as the square of their area and counted
TEST(GarmentCode, TheDressesSquashedBoundaryCellsAreFittedAsSquaresWhenAsked) {
  test::TempDir dir;
  const fs::path g = dir.path() / "g";
  fs::create_directories(g);
  fs::copy_file(kScenes / "garmentcode_dress" / "dress_pencil_specification.json", g / "dress.json");
  std::string text = test::replace_once(garment_scene("dress.json", "uniform"), "spacing_m = 0.05", "spacing_m = 0.01");
  std::ofstream(g / "nearest.toml") << text;
  std::ofstream(g / "error.toml") << test::replace_once(text, "off_grain_cells = \"nearest\"", "off_grain_cells = \"error\"");
  EXPECT_THROW(build_simulation(parse_scene_file((g / "error.toml").string())), std::invalid_argument);
  const auto sim = build_simulation(parse_scene_file((g / "nearest.toml").string()));
  Index squashed = 0;
  for (const PanelRange& p : sim->model().panels) {
    squashed += p.cells_squashed;
    EXPECT_LE(p.cells_squashed, p.cells_off_grain) << p.name;
  }
  EXPECT_GT(squashed, 0);
  EXPECT_EQ(sim->model().panels.size(), 6u);
}

// `drape pattern convert` writes drape's pattern TOML; a scene on it builds the same model
// as the scene on the JSON (the same particles, bit for bit) and its first frame is the
// same bytes, on both grids. Bad input: a missing file, exit status 2
TEST(GarmentCode, TheConvertedPatternBuildsTheSameModelAndFirstFrame) {
  test::TempDir dir;
  const fs::path g = dir.path() / "g";
  fs::create_directories(g);
  fs::copy_file(kScenes / "garmentcode_skirt" / "flare_skirt_specification.json", g / "skirt.json");
  const test::CommandResult r = test::run_drape("pattern convert g/skirt.json -o g/skirt.toml", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(test::read_text(g / "skirt.toml").find("outer_side = \"winding\""), std::string::npos);
  {
    std::ofstream(g / "json.toml") << garment_scene("skirt.json");
    std::ofstream(g / "toml.toml") << garment_scene("skirt.toml");
    const auto a = build_simulation(parse_scene_file((g / "json.toml").string()));
    const auto b = build_simulation(parse_scene_file((g / "toml.toml").string()));
    ASSERT_EQ(a->model().num_particles, b->model().num_particles);
    EXPECT_GT(a->model().num_particles, 100);
    EXPECT_EQ(std::memcmp(a->state().x_m.data(), b->state().x_m.data(), sizeof(Real) * 3 * a->model().num_particles), 0);
    EXPECT_EQ(a->model().triangles, b->model().triangles);
    a->advance_to(1.0 / 24);
    b->advance_to(1.0 / 24);
    EXPECT_EQ(std::memcmp(a->state().x_m.data(), b->state().x_m.data(), sizeof(Real) * 3 * a->model().num_particles), 0);
  }
  const test::CommandResult bad = test::run_drape("pattern convert g/none.json -o g/none.toml", dir.path());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("g/none.json"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(g / "none.toml"));
}

// Names that TOML must escape (quotes, a backslash, a tab) survive the conversion: the
// TOML reads back with the same panels and seams
TEST(GarmentCode, ConvertedNamesAreEscapedForToml) {
  const std::string odd = "fr\\\"ont\\\\\\t";  // JSON for: fr"ont\<tab>
  const std::string json = spec(square_panel(odd, "") + ", " + square_panel("back", "", "[0, 0, -10]", "[0, 0, 0]", true),
                                "[[{\"panel\": \"" + odd + "\", \"edge\": 1}, {\"panel\": \"back\", \"edge\": 3}]]");
  const SourcePattern p = parse_garmentcode(json, "odd.json");
  ASSERT_EQ(p.panels.size(), 2u);
  const std::string name = p.panels[0].name == "back" ? p.panels[1].name : p.panels[0].name;
  EXPECT_EQ(name, "fr\"ont\\\t");
  test::TempDir dir;
  fs::create_directories(dir.path() / "g");
  std::ofstream(dir.path() / "g" / "p.toml") << pattern_toml(p);
  const fs::path scene = test::write_scene(dir.path(), "g", garment_scene("p.toml"));
  const SceneDesc s = parse_scene_file(scene.string());
  ASSERT_EQ(s.garment->panels.size(), 2u);
  EXPECT_TRUE(s.garment->panels[0].outline.panel == name || s.garment->panels[1].outline.panel == name);
  ASSERT_EQ(s.garment->seams.size(), 1u);
  EXPECT_EQ(s.garment->seams[0].a.panel, name);
  EXPECT_EQ(s.garment->seams[0].name, p.seams[0].name);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// GarmentCode's mean body: its waist height by GarmentCode's definition, height - head_l
// - waist_line = 171.99 - 26.3262 - 36.8913 = 108.7725 cm, which is exactly where the
// flared skirt's pattern puts its waistband's top (translation y 108.77250000000001 cm)
TEST(BodyMeasurements, TheMeanBodysWaistIsWhereGarmentCodePutsTheWaistband) {
  const BodyMeasurements m = read_body_measurements((kScenes / "bodies" / "mean_all" / "mean_all.yaml").string());
  EXPECT_EQ(m.cm.size(), 26u);
  EXPECT_EQ(m.at_cm("height"), 171.99);
  EXPECT_EQ(m.cm.at("height").second, 12);  // its line in the file
  EXPECT_NEAR(waist_height_cm(m), 108.7725, 1e-9);
  const nlohmann::json skirt =
      nlohmann::json::parse(test::read_text(kScenes / "garmentcode_skirt" / "flare_skirt_specification.json"));
  EXPECT_NEAR(waist_height_cm(m), skirt["pattern"]["panels"]["wb_front"]["translation"][1].get<Real>(), 1e-9);
}

// bad measurement files: each a SceneError naming the file, the line and the key
TEST(BodyMeasurements, BadFilesAreNamedErrors) {
  test::TempDir dir;
  const auto error_of = [&](const std::string& text) {
    const fs::path f = dir.path() / "m.yaml";
    std::ofstream(f) << text;
    try {
      read_body_measurements(f.string());
    } catch (const SceneError& e) {
      EXPECT_EQ(e.file, f.string());
      return e;
    }
    ADD_FAILURE() << "accepted: " << text;
    return SceneError("", 0, "", "");
  };
  SceneError e = error_of("body:\n  height: 170\n  waist: abc\n");
  EXPECT_EQ(e.key, "waist");
  EXPECT_EQ(e.line, 3);
  e = error_of("body:\n  height: [1, 2\n");
  EXPECT_GT(e.line, 1);
  EXPECT_NE(std::string(e.what()).find("not YAML"), std::string::npos) << e.what();
  e = error_of("body:\n  height: 170\n  height: 171\n");
  EXPECT_EQ(e.key, "height");
  e = error_of("body:\n  hips: {a: 1}\n");
  EXPECT_EQ(e.key, "hips");
  e = error_of("- 1\n- 2\n");
  EXPECT_EQ(e.line, 1);
  e = error_of("body:\n  height: 1e999\n");
  EXPECT_EQ(e.key, "height");
  // a file without the waist's measurements: the missing key named
  const fs::path f = dir.path() / "short.yaml";
  std::ofstream(f) << "body:\n  height: 170\n  head_l: 25\n";
  try {
    waist_height_cm(read_body_measurements(f.string()));
    ADD_FAILURE() << "no waist_line accepted";
  } catch (const SceneError& err) {
    EXPECT_EQ(err.key, "waist_line");
  }
  EXPECT_THROW(read_body_measurements((dir.path() / "none.yaml").string()), SceneError);
}

// HoldForce: f_y = -k (y - y0) - c v_y on its particles only, the energy's gradient, its
// Jacobian on the diagonal's (y, y) entry; nothing once released
TEST(HoldForce, PullsItsParticlesToTheHeightAlongYAlone) {
  ClothModel m;
  m.num_particles = 3;
  HoldForce hold({0, 2}, 1.0, 500, 0.2);
  Matrix3X x(3, 3), v(3, 3), f = Matrix3X::Zero(3, 3);
  x << 0.1, 0.2, 0.3, 1.01, 0.5, 0.98, -0.1, 0.0, 0.1;
  v << 1, 1, 1, 0.5, 0.5, -0.5, 1, 1, 1;
  hold.add_force(m, x, v, f);
  EXPECT_NEAR(f(1, 0), -500 * 0.01 - 0.2 * 0.5, 1e-12);
  EXPECT_NEAR(f(1, 2), 500 * 0.02 + 0.2 * 0.5, 1e-12);
  EXPECT_EQ(f(0, 0), 0);
  EXPECT_EQ(f(2, 2), 0);
  EXPECT_EQ(f.col(1), Vec3::Zero());
  EXPECT_NEAR(hold.potential_energy(m, x), 0.5 * 500 * (1e-4 + 4e-4), 1e-12);
  hold.release();
  f.setZero();
  hold.add_force(m, x, v, f);
  EXPECT_EQ(f.norm(), 0);
  EXPECT_EQ(hold.potential_energy(m, x), 0);
}

// [garment.hold] in a scene: at = "waist" from the body's measurements, placed as the body
// is (its translation and scale); the bad inputs named
TEST(GarmentHold, TheWaistHeightComesFromTheBodysMeasurementsAndBadHoldsAreNamed) {
  const auto w = write_spec(spec(square_panel("p", "")));
  const fs::path g = w->scene.parent_path();
  fs::copy_file(kScenes / "bodies" / "mean_all" / "mean_all.yaml", g / "body.yaml");
  std::ofstream(g / "cube.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const std::string base = test::read_text(w->scene);
  const std::string body = "\n[[colliders]]\ntype = \"mesh\"\nfile = \"cube.obj\"\nunits = \"m\"\nmeasurements = \"body.yaml\"\n"
                           "translation_m = [0.0, 0.1, 0.0]\nscale = 0.5\n";
  const auto with = [&](const std::string& hold, const std::string& colliders) {
    std::ofstream(g / "h.toml") << test::replace_once(base, "off_grain_cells = \"nearest\"\n",
                                                      "off_grain_cells = \"nearest\"\n" + hold) + colliders;
    return (g / "h.toml").string();
  };
  const SceneDesc s = parse_scene_file(with("hold = { label = \"top\", at = \"waist\", until_s = 0.5 }\n", body));
  ASSERT_TRUE(s.garment->hold);
  EXPECT_NEAR(s.garment->hold->height_m, 0.1 + 0.5 * 1.087725, 1e-12);
  EXPECT_EQ(s.garment->hold->until_s, 0.5);
  bool hashed = false;
  for (const auto& in : s.inputs) hashed |= in.path == (g / "body.yaml").string();
  EXPECT_TRUE(hashed) << "a change of the measurements must make the results stale";
  const auto key_of = [&](const std::string& hold, const std::string& colliders) {
    try {
      parse_scene_file(with(hold, colliders));
    } catch (const SceneError& e) {
      EXPECT_GT(e.line, 0) << e.what();
      return e.key;
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of("hold = { label = \"top\", at = \"waist\", until_s = 0.5 }\n", ""), "garment.hold.at");
  EXPECT_EQ(key_of("hold = { label = \"top\", at = \"knee\", until_s = 0.5 }\n", body), "garment.hold.at");
  EXPECT_EQ(key_of("hold = { label = \"top\", at = \"waist\", height_m = 1.0, until_s = 0.5 }\n", body), "garment.hold.height_m");
  EXPECT_EQ(key_of("hold = { label = \"top\", at = \"waist\" }\n", body), "garment.hold.until_s");
  EXPECT_EQ(key_of("hold = { at = \"waist\", until_s = 0.5 }\n", body), "garment.hold.label");
  EXPECT_EQ(key_of("hold = { label = \"top\", height_m = 1.0, until_s = 0.5, stiff = 1 }\n", body), "garment.hold.stiff");
  EXPECT_EQ(key_of("hold = { label = \"top\", at = \"waist\", until_s = 0.5 }\n",
                   test::replace_once(body, "measurements = \"body.yaml\"", "measurements = \"none.yaml\"")),
            "colliders[0].measurements");
  // a label no edge has: named when the simulation is built
  const SceneDesc none = parse_scene_file(with("hold = { label = \"top\", height_m = 1.0, until_s = 0.5 }\n", ""));
  try {
    build_simulation(none);
    ADD_FAILURE() << "a label no edge has was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "garment.hold.label");
  }
}

// A 1 m square panel hanging under gravity, its top edge labelled "lower_interface" and
// held at its starting height 1 m until 0.25 s: through 0.25 s its top stays there
// (within 0.1 mm: the hold's spring carries a few grams) while the rest hangs below;
// released, the panel falls freely (by 0.5 s its top is g (0.25 s)^2 / 2 = 0.31 m lower,
// checked at 0.2 m). The manifest says what was held
TEST(GarmentHold, ALabelledEdgeStaysAtItsHeightUntilReleased) {
  const std::string panel =
      "\"p\": {\"translation\": [0, 0, 0], \"rotation\": [0, 0, 0], \"vertices\": [[0, 0], [100, 0], [100, 100], [0, 100]], "
      "\"edges\": [{\"endpoints\": [0, 1]}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3], \"label\": "
      "\"lower_interface\"}, {\"endpoints\": [3, 0]}]}";
  const auto w = write_spec(spec(panel));
  std::string text = test::replace_once(test::read_text(w->scene), "off_grain_cells = \"nearest\"\n",
                                        "off_grain_cells = \"nearest\"\nhold = { label = \"lower_interface\", height_m = 1.0, until_s = 0.25 }\n");
  text = test::replace_once(text, "duration_s = 0.041666666666666664", "duration_s = 0.5");
  std::ofstream(w->scene) << text;
  const test::CommandResult r = test::run_drape("simulate g/scene.toml -o out -q", w->dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json m = nlohmann::json::parse(test::read_text(w->dir.path() / "out" / "cache" / "manifest.json"));
  EXPECT_EQ(m["components"]["hold"]["label"], "lower_interface");
  EXPECT_EQ(m["components"]["hold"]["particles"], 21);  // 1 m at 5 cm
  for (const nlohmann::json& f : m["frames"]) {
    const Real t = f["t_s"].get<Real>(), top = f["bounds_m"][1][1].get<Real>(), bottom = f["bounds_m"][0][1].get<Real>();
    if (t <= 0.25 + 1e-9) {
      EXPECT_NEAR(top, 1.0, 1e-4) << t;
      EXPECT_LT(bottom, 0.01) << t;
    }
  }
  EXPECT_LT(m["frames"].back()["bounds_m"][1][1].get<Real>(), 0.8);
}

// [garment.hold] place = true: a panel with labelled edges starts with their mean height
// (by length) at the hold's height. Panel p's labelled top edge runs from (1, 1.2) to
// (0, 1) m, mean height 1.1 m, so a hold at 1.3 m lifts p by 0.2 m (its particles then
// span 0.2 to 1.4 m); panel q has no such edge and stays. Without place nothing moves;
// a place that is not a boolean is named
TEST(GarmentHold, PlacedPanelsStartWithTheirHeldEdgesAtTheHoldsHeight) {
  const std::string p =
      "\"p\": {\"translation\": [0, 0, 0], \"rotation\": [0, 0, 0], \"vertices\": [[0, 0], [100, 0], [100, 120], [0, 100]], "
      "\"edges\": [{\"endpoints\": [0, 1]}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3], \"label\": "
      "\"lower_interface\"}, {\"endpoints\": [3, 0]}]}";
  const auto w = write_spec(spec(p + ", " + square_panel("q", "", "[200, 0, 0]")));
  const std::string base = test::read_text(w->scene);
  const auto scene_with = [&](const std::string& hold) {
    std::ofstream(w->scene) << test::replace_once(base, "off_grain_cells = \"nearest\"\n",
                                                  "off_grain_cells = \"nearest\"\n" + hold);
    return parse_scene_file(w->scene.string());
  };
  const auto spans = [](const Simulator& sim, std::size_t k) {
    const ClothModel& m = sim.model();
    const Index end = k + 1 < m.panels.size() ? m.panels[k + 1].first : m.num_particles;
    const auto y = m.rest_position_m.row(1).segment(m.panels[k].first, end - m.panels[k].first);
    return std::pair<Real, Real>(y.minCoeff(), y.maxCoeff());
  };
  const auto placed =
      build_simulation(scene_with("hold = { label = \"lower_interface\", height_m = 1.3, until_s = 0.5, place = true }\n"));
  ASSERT_EQ(placed->model().panels.size(), 2u);
  EXPECT_NEAR(placed->model().panels[0].lifted_m, 0.2, 1e-12);
  EXPECT_EQ(placed->model().panels[1].lifted_m, 0);
  EXPECT_NEAR(spans(*placed, 0).first, 0.2, 1e-12);
  EXPECT_NEAR(spans(*placed, 0).second, 1.4, 1e-12);
  EXPECT_NEAR(spans(*placed, 1).first, 0.0, 1e-12);
  const auto held = build_simulation(scene_with("hold = { label = \"lower_interface\", height_m = 1.3, until_s = 0.5 }\n"));
  EXPECT_EQ(held->model().panels[0].lifted_m, 0);
  EXPECT_NEAR(spans(*held, 0).second, 1.2, 1e-12);
  try {
    scene_with("hold = { label = \"lower_interface\", height_m = 1.3, until_s = 0.5, place = \"yes\" }\n");
    ADD_FAILURE() << "place = \"yes\" was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "garment.hold.place");
    EXPECT_NE(std::string(e.what()).find("expected true or false"), std::string::npos) << e.what();
  }
}

// A dart sewn on the uniform grid: the 40 x 30 cm panel of
// UniformGrid.ADartNarrowerThanTheGridIsCutNotBridged (a V 3 cm wide and 15 cm deep from
// its top edge) with its two legs stitched to each other, at 1.25 cm (the pencil dress's
// spacing), without gravity. The legs close within the assembly time and the panel
// stays nearly unstrained (the closed dart makes it a shallow cone; measured: closed at
// 0.54 s, max stretch 3.0 % after the last pairs zip shut at the apex). With the V's
// cells bridged by links the legs could not meet (the dress's darts stayed 26 mm open).
TEST(GarmentCode, ADartOnTheUniformGridClosesWithoutStretchingThePanel) {
  const std::string panel =
      "\"d\": {\"translation\": [0, 100, 0], \"rotation\": [0, 0, 0], \"vertices\": [[0, 0], [40, 0], [40, 30], [22.2, 30], "
      "[20.7, 15], [19.2, 30], [0, 30]], \"edges\": [{\"endpoints\": [0, 1]}, {\"endpoints\": [1, 2]}, {\"endpoints\": [2, 3]}, "
      "{\"endpoints\": [3, 4]}, {\"endpoints\": [4, 5]}, {\"endpoints\": [5, 6]}, {\"endpoints\": [6, 0]}]}";
  const auto w = write_spec(spec(panel, "[[{\"panel\": \"d\", \"edge\": 3}, {\"panel\": \"d\", \"edge\": 4}]]"), "uniform");
  std::string text = test::read_text(w->scene);
  text = test::replace_once(text, "spacing_m = 0.05", "spacing_m = 0.0125");
  text = test::replace_once(text, "[forces]\n", "[assembly]\nmax_time_s = 2.0\npull_doubling_s = 0.25\n\n[forces]\n");
  std::ofstream(w->scene) << text;
  const test::CommandResult r = test::run_drape("simulate g/scene.toml -o out -q", w->dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json m = nlohmann::json::parse(test::read_text(w->dir.path() / "out" / "cache" / "manifest.json"));
  const nlohmann::json& last = m["frames"].back();
  for (const auto& [seam, gap] : last.at("seam_gaps_m").items()) EXPECT_LT(gap.get<double>(), 0.002) << seam;
  EXPECT_LT(last["max_stretch_pct"].get<double>(), 5.0);
}

}  // namespace
}  // namespace drape
