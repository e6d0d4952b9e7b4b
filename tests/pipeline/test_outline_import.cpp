// Panel outlines from DXF polylines and SVG paths, and a pattern panel read from one.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "pipeline/io/outline_import.h"
#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string error_of(const fs::path& p, Real unit = 0.001) {
  try {
    import_outline(p.string(), unit, 1e-4);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

// a 200 x 100 mm rectangle whose right side is a half circle (bulge 1) bulging outward
const char* kLwpolyline =
    "0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n8\nfront\n90\n4\n70\n1\n"
    "10\n0\n20\n0\n10\n200\n20\n0\n42\n1.0\n10\n200\n20\n100\n10\n0\n20\n100\n0\nENDSEC\n0\nEOF\n";

TEST(OutlineImport, ADxfPolylineWithABulgeIsFlattenedInMetres) {
  test::TempDir dir;
  write(dir.path() / "front.dxf", kLwpolyline);
  const ImportedOutline o = import_outline((dir.path() / "front.dxf").string(), 0.001, 1e-4);
  ASSERT_EQ(o.points.size(), 4u);
  EXPECT_LT((o.points[1] - Vec2(0.2, 0)).norm(), 1e-15);
  EXPECT_LT((o.points[3] - Vec2(0, 0.1)).norm(), 1e-15);
  EXPECT_TRUE(o.inner[0].empty());
  ASSERT_GT(o.inner[1].size(), 10u);  // the half circle about (0.2, 0.05), radius 0.05, to the right
  for (const Vec2& p : o.inner[1]) {
    EXPECT_NEAR((p - Vec2(0.2, 0.05)).norm(), 0.05, 1e-12);
    EXPECT_GT(p.x(), 0.2 - 1e-12);
  }
  // the old POLYLINE / VERTEX / SEQEND form of the same rectangle, without the bulge
  write(dir.path() / "old.dxf",
        "0\nSECTION\n2\nENTITIES\n0\nPOLYLINE\n8\n0\n66\n1\n70\n1\n0\nVERTEX\n10\n0\n20\n0\n0\nVERTEX\n10\n200\n20\n0\n"
        "0\nVERTEX\n10\n200\n20\n100\n0\nVERTEX\n10\n0\n20\n100\n0\nSEQEND\n0\nENDSEC\n0\nEOF\n");
  const ImportedOutline p = import_outline((dir.path() / "old.dxf").string(), 0.001, 1e-4);
  ASSERT_EQ(p.points.size(), 4u);
  EXPECT_LT((p.points[2] - Vec2(0.2, 0.1)).norm(), 1e-15);
  // bad files name themselves and say what is wrong
  write(dir.path() / "open.dxf", test::replace_once(kLwpolyline, "70\n1\n", "70\n0\n"));
  EXPECT_NE(error_of(dir.path() / "open.dxf").find("open.dxf: the polyline on layer 'front' is open"), std::string::npos);
  write(dir.path() / "empty.dxf", "0\nSECTION\n2\nENTITIES\n0\nENDSEC\n0\nEOF\n");
  EXPECT_NE(error_of(dir.path() / "empty.dxf").find("empty.dxf: no LWPOLYLINE or POLYLINE"), std::string::npos);
  write(dir.path() / "text.dxf", "hello\nworld\n");
  EXPECT_NE(error_of(dir.path() / "text.dxf").find("not a DXF file"), std::string::npos);
  EXPECT_NE(error_of(dir.path() / "missing.dxf").find("missing.dxf: no such file"), std::string::npos);
  write(dir.path() / "front.txt", kLwpolyline);
  EXPECT_NE(error_of(dir.path() / "front.txt").find("front.txt: outline files are .dxf or .svg"), std::string::npos);
}

TEST(OutlineImport, AnSvgPathReadsAsDrawnWithYUp) {
  test::TempDir dir;
  // absolute and relative commands: a 200 x 100 mm panel with a curved top (cubic), H and v
  write(dir.path() / "back.svg",
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><path id=\"other\" d=\"M 0 0 L 1 1 Z\"/>"
        "<path id=\"back\" d=\"M 0,100 H 200 v -100 C 150 -20 50 -20 0 0 Z\"/></svg>");
  const ImportedOutline o = import_outline((dir.path() / "back.svg").string(), 0.001, 1e-4, "back");
  ASSERT_EQ(o.points.size(), 4u);
  EXPECT_LT((o.points[0] - Vec2(0, -0.1)).norm(), 1e-15);  // y turned up
  EXPECT_LT((o.points[1] - Vec2(0.2, -0.1)).norm(), 1e-15);
  EXPECT_LT((o.points[2] - Vec2(0.2, 0)).norm(), 1e-15);
  EXPECT_LT((o.points[3] - Vec2(0, 0)).norm(), 1e-15);
  EXPECT_GT(o.inner[2].size(), 3u);  // the curve from (0.2, 0) up and back to (0, 0)
  for (const Vec2& p : o.inner[2]) EXPECT_GT(p.y(), 0);
  // the first path when no id is asked for (here a two-point one: refused); bad paths
  EXPECT_NE(error_of(dir.path() / "back.svg").find("at least 3 are needed"), std::string::npos);
  write(dir.path() / "arc.svg", "<svg><path d=\"M 0 0 L 10 0 A 5 5 0 0 1 0 0 Z\"/></svg>");
  EXPECT_NE(error_of(dir.path() / "arc.svg").find("path command 'A' is not supported"), std::string::npos);
  write(dir.path() / "open.svg", "<svg><path d=\"M 0 0 L 10 0 L 10 10\"/></svg>");
  EXPECT_NE(error_of(dir.path() / "open.svg").find("open.svg: the path is open"), std::string::npos);
  write(dir.path() / "two.svg", "<svg><path d=\"M 0 0 L 10 0 L 10 10 Z M 20 20 L 30 20 L 30 30 Z\"/></svg>");
  EXPECT_NE(error_of(dir.path() / "two.svg").find("the path goes on after Z"), std::string::npos);
  write(dir.path() / "none.svg", "<svg><rect/></svg>");
  EXPECT_NE(error_of(dir.path() / "none.svg").find("no <path>"), std::string::npos);
}

TEST(OutlineImport, APatternPanelFromADxfFileMeshesLikeItsPoints) {
  test::TempDir dir;
  // the front trapezoid as a DXF in millimetres
  const fs::path d = test::a_line_skirt_with_dxf_front(dir.path());
  const std::string with_file = test::replace_once(test::read_text(d / "pattern.toml"), test::kALineFrontPoints, test::kALineFrontFile);
  std::ofstream(d / "pattern_dxf.toml") << with_file;
  std::ofstream(d / "scene_dxf.toml") << test::replace_once(test::read_text(d / "scene.toml"), "pattern = \"pattern.toml\"", "pattern = \"pattern_dxf.toml\"");
  const SceneDesc a = parse_scene_file((d / "scene.toml").string()), b = parse_scene_file((d / "scene_dxf.toml").string());
  const std::vector<PanelGrid> ga = garment_grids(a), gb = garment_grids(b);
  ASSERT_EQ(ga[0].uv_m.cols(), gb[0].uv_m.cols());
  EXPECT_LT((ga[0].uv_m - gb[0].uv_m).cwiseAbs().maxCoeff(), 1e-12);
  // both ways at once is refused; so is a missing unit
  std::ofstream(d / "pattern_dxf.toml") << test::replace_once(with_file, "outline_units = \"mm\"",
                                                                "outline_units = \"mm\"\npoints_m = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]");
  EXPECT_THROW(parse_scene_file((d / "scene_dxf.toml").string()), SceneError);
  std::ofstream(d / "pattern_dxf.toml") << test::replace_once(with_file, "outline_units = \"mm\"\n", "");
  try {
    parse_scene_file((d / "scene_dxf.toml").string());
    ADD_FAILURE() << "an outline file without its unit was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("panels[0].outline_units"), std::string::npos) << e.what();
  }
}

// What the fuzz harnesses found (tests/fuzz): a DXF group code that is empty or out of the
// standard's range, and SVG path data that draws before its first moveto, are errors
// naming the file (they were read through a dangling pointer and an empty list).
TEST(OutlineImport, FuzzFindsAreErrorsNamingTheFile) {
  test::TempDir dir;
  const fs::path empty_code = dir.path() / "empty_code.dxf", huge_code = dir.path() / "huge_code.dxf";
  write(empty_code, std::string(kLwpolyline).replace(0, 1, ""));  // the first group code line is empty
  write(huge_code, std::string("99999\nX\n") + kLwpolyline);
  for (const fs::path& p : {empty_code, huge_code}) {
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("a group code is not a number from -5 to 1071"), std::string::npos) << e;
  }
  const fs::path svg = dir.path() / "draw_first.svg";
  write(svg, "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"t 0 0 L 0 620 Z\"/></svg>");
  const std::string e = error_of(svg);
  EXPECT_NE(e.find(svg.string()), std::string::npos) << e;
  EXPECT_NE(e.find("path data must start with a moveto (M or m), not 't'"), std::string::npos) << e;
}

}  // namespace
}  // namespace drape
