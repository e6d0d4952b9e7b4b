// Cutting patterns from DXF-AAMA / ASTM D6673 files: each encoding of a piece's lines
// (closed, repeated vertex, chained open polylines, both windings), units, mirror lines,
// graded sizes and INSERT transforms against hand values; edge numbering between turn
// points; notches; the errors; and pattern files whose panels come from such a file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "pipeline/io/aama_import.h"
#include "pipeline/scene/scene.h"
#include "pipeline/scene/scene_error.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

// A DXF written group by group, as pattern CAD exports write them (handles counted up)
class Dxf {
 public:
  Dxf& raw(int code, const std::string& value) {
    s_ << code << "\n" << value << "\n";
    return *this;
  }
  Dxf& section(const std::string& name) { return raw(0, "SECTION").raw(2, name); }
  Dxf& endsec() { return raw(0, "ENDSEC"); }
  Dxf& block(const std::string& name, const Vec2& base = Vec2::Zero()) {
    raw(0, "BLOCK").raw(8, "1").raw(2, name).raw(70, "0");
    return raw(10, num(base.x())).raw(20, num(base.y())).raw(3, name);
  }
  Dxf& endblk() { return raw(0, "ENDBLK"); }
  Dxf& entity(const std::string& type, const std::string& layer) {
    std::ostringstream h;
    h << std::hex << std::uppercase << handle_++;
    return raw(0, type).raw(5, h.str()).raw(8, layer);
  }
  // POLYLINE with VERTEX entities and SEQEND (flag 70: 1 closed)
  Dxf& polyline(const std::string& layer, const std::vector<Vec2>& pts, bool closed) {
    entity("POLYLINE", layer).raw(66, "1").raw(70, closed ? "1" : "0");
    for (const Vec2& p : pts) entity("VERTEX", layer).raw(10, num(p.x())).raw(20, num(p.y()));
    return entity("SEQEND", layer);
  }
  Dxf& lwpolyline(const std::string& layer, const std::vector<Vec2>& pts, bool closed) {
    entity("LWPOLYLINE", layer).raw(90, std::to_string(pts.size())).raw(70, closed ? "1" : "0");
    for (const Vec2& p : pts) raw(10, num(p.x())).raw(20, num(p.y()));
    return *this;
  }
  Dxf& line(const std::string& layer, const Vec2& a, const Vec2& b) {
    return entity("LINE", layer).raw(10, num(a.x())).raw(20, num(a.y())).raw(11, num(b.x())).raw(21, num(b.y()));
  }
  Dxf& point(const std::string& layer, const Vec2& p, Real angle_deg = 0) {
    return entity("POINT", layer).raw(10, num(p.x())).raw(20, num(p.y())).raw(50, num(angle_deg));
  }
  Dxf& text(const std::string& layer, const std::string& t) {
    return entity("TEXT", layer).raw(10, "0").raw(20, "0").raw(40, "5").raw(1, t);
  }
  Dxf& insert(const std::string& block, const Vec2& at, Real rotation_deg = 0, Vec2 scale = Vec2(1, 1)) {
    entity("INSERT", "0").raw(2, block).raw(10, num(at.x())).raw(20, num(at.y()));
    return raw(41, num(scale.x())).raw(42, num(scale.y())).raw(50, num(rotation_deg));
  }
  std::string str() const { return s_.str() + "0\nEOF\n"; }
  void write(const fs::path& p) const { std::ofstream(p) << str(); }

 private:
  static std::string num(Real x) {
    std::ostringstream o;
    o.precision(17);
    o << x;
    return o.str();
  }
  std::ostringstream s_;
  int handle_ = 0x20;
};

// The test piece, mm: a trapezoid cut line (hem 500, waist 400, 600 high: area 0.27 m^2,
// perimeter 900 + 2 sqrt(50^2 + 600^2) mm) and inside it a trapezoid sew line (hem 480,
// waist 380, 580 high: area 0.2494 m^2), turn points at the cut line's corners, a notch
// at the middle of each side of the cut line and a vertical grain line
const std::vector<Vec2> kCut{{0, 0}, {500, 0}, {450, 600}, {50, 600}};
const std::vector<Vec2> kSew{{10, 10}, {490, 10}, {440, 590}, {60, 590}};
const Real kCutArea = 0.27, kCutPerimeter = 0.9 + 2 * std::hypot(0.05, 0.6);
const Real kSewArea = 0.2494, kSewSide = std::hypot(0.05, 0.58);

// the piece's block body beyond its cut line (turn points, notches, grain, text)
void piece_details(Dxf& d, const std::string& name, const std::string& size = "", Real scale = 1) {
  d.text("1", "Piece Name: " + name);
  if (!size.empty()) d.text("1", "Size: " + size);
  d.text("1", "Quantity: 2").text("1", "Category: Skirt").text("1", "Fabric: Denim");
  for (const Vec2& p : kCut) d.point("2", scale * p);
  d.point("4", scale * Vec2(475, 300), 175.2).point("4", scale * Vec2(25, 300), 4.8);
  d.line("7", scale * Vec2(250, 100), scale * Vec2(250, 500));
}

std::vector<Vec2> reversed(std::vector<Vec2> p) {
  std::reverse(p.begin(), p.end());
  return p;
}
std::vector<Vec2> scaled(const std::vector<Vec2>& p, Real s) {
  std::vector<Vec2> out;
  for (const Vec2& x : p) out.push_back(s * x);
  return out;
}

Real area(const std::vector<Vec2>& p) {
  Outline o;
  o.points = p;
  return o.signed_area_m2();
}
Real perimeter(const std::vector<Vec2>& p) {
  Outline o;
  o.points = p;
  return o.perimeter_m();
}

// A file of one piece whose cut line is written by `cut` (the lines on layer 1), its
// other lines at `scale` file units a millimetre
std::string piece_file(const std::function<void(Dxf&)>& cut, const std::string& units = "METRIC", bool sew = true,
                       Real scale = 1) {
  Dxf d;
  d.section("BLOCKS").block("FRONT");
  cut(d);
  if (sew) d.polyline("14", scaled(kSew, scale), true);
  piece_details(d, "Front", "", scale);
  d.endblk().endsec();
  d.section("ENTITIES").text("0", "Style Name: Test skirt").text("0", "Units: " + units).insert("FRONT", Vec2(0, 0)).endsec();
  return d.str();
}

std::string error_of(const fs::path& p, Real unit = 0) {
  try {
    read_aama(p.string(), unit);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AamaImport, EachEncodingOfTheCutLineGivesTheSamePieceAndEdges) {
  test::TempDir dir;
  const std::vector<std::pair<std::string, std::function<void(Dxf&)>>> encodings{
      {"closed POLYLINE, counter-clockwise", [](Dxf& d) { d.polyline("1", kCut, true); }},
      {"closed LWPOLYLINE, clockwise", [](Dxf& d) { d.lwpolyline("1", reversed(kCut), true); }},
      {"first vertex repeated, clockwise",
       [](Dxf& d) {
         std::vector<Vec2> p = reversed(kCut);
         p.push_back(p.front());
         d.polyline("1", p, false);
       }},
      {"a chain of open lines, one reversed, out of order", [](Dxf& d) {
         d.line("1", kCut[2], kCut[3]).line("1", kCut[0], kCut[1]).polyline("1", {kCut[0], kCut[3]}, false);
         d.lwpolyline("1", {kCut[1], kCut[2]}, false);
       }}};
  for (const auto& [what, cut] : encodings) {
    SCOPED_TRACE(what);
    std::ofstream(dir.path() / "p.dxf") << piece_file(cut);
    const AamaStyle s = read_aama((dir.path() / "p.dxf").string());
    EXPECT_EQ(s.style_name, "Test skirt");
    EXPECT_DOUBLE_EQ(s.unit_m, 0.001);
    ASSERT_EQ(s.pieces.size(), 1u);
    const AamaPiece& p = s.pieces[0];
    EXPECT_EQ(p.name, "Front");
    EXPECT_EQ(p.quantity, 2);
    EXPECT_EQ(p.category, "Skirt");
    EXPECT_EQ(p.fabric, "Denim");
    EXPECT_NEAR(area(p.cut_m), kCutArea, 1e-12);
    EXPECT_NEAR(perimeter(p.cut_m), kCutPerimeter, 1e-12);
    EXPECT_NEAR(area(p.sew_m), kSewArea, 1e-12);
    ASSERT_TRUE(p.grain_m);
    EXPECT_LT(((*p.grain_m)[1] - Vec2(0.25, 0.5)).norm(), 1e-12);
    // the sew line's edges, from its lowest-left corner: hem 480, right side, waist 380, left side
    const AamaOutline o = aama_outline(p, true);
    EXPECT_TRUE(o.sew);
    EXPECT_FALSE(o.corners_by_angle);
    ASSERT_EQ(o.corners.size(), 4u);
    EXPECT_LT((o.points[0] - Vec2(0.01, 0.01)).norm(), 1e-12);
    const std::vector<Real> len = aama_edge_lengths(o);
    ASSERT_EQ(len.size(), 4u);
    EXPECT_NEAR(len[0], 0.48, 1e-12);
    EXPECT_NEAR(len[1], kSewSide, 1e-12);
    EXPECT_NEAR(len[2], 0.38, 1e-12);
    EXPECT_NEAR(len[3], kSewSide, 1e-12);
    // the notches, projected onto the sew line's sides 2 and 4, numbered along the outline
    ASSERT_EQ(o.notches.size(), 2u);
    EXPECT_GT(o.notches[0], o.corners[1]);
    EXPECT_LT(o.notches[0], o.corners[2]);
    EXPECT_GT(o.notches[1], o.corners[3]);
    // the cut line: its own corners, the notches on it exactly, half way along sides 2 and 4
    const AamaOutline c = aama_outline(p, false);
    const std::vector<Real> cl = aama_edge_lengths(c);
    EXPECT_NEAR(cl[0] + cl[1] + cl[2] + cl[3], kCutPerimeter, 1e-12);
    EXPECT_NEAR(cl[1], std::hypot(0.05, 0.6), 1e-12);
    EXPECT_LT((c.points[size_t(c.notches[0])] - Vec2(0.475, 0.3)).norm(), 1e-12);
    EXPECT_LT((c.points[size_t(c.notches[1])] - Vec2(0.025, 0.3)).norm(), 1e-12);
    EXPECT_EQ(c.points.size(), 6u);  // 4 corners and 2 notches
  }
}

TEST(AamaImport, UnitsAreMillimetresInchesOrWhatTheSceneStates) {
  test::TempDir dir;
  const fs::path f = dir.path() / "p.dxf";
  // ENGLISH: the same piece in inches
  std::ofstream(f) << piece_file([](Dxf& d) { d.polyline("1", scaled(kCut, 1 / 25.4), true); }, "ENGLISH", false, 1 / 25.4);
  AamaStyle s = read_aama(f.string());
  EXPECT_DOUBLE_EQ(s.unit_m, 0.0254);
  EXPECT_NEAR(area(s.pieces[0].cut_m), kCutArea, 1e-12);
  EXPECT_NEAR(aama_edge_lengths(aama_outline(s.pieces[0], false))[0], 0.5, 1e-12);
  EXPECT_TRUE(s.warnings.empty());
  // centimetres written under METRIC: read as millimetres the piece is 6 cm tall, and
  // drape warns; stated as cm it is the piece
  std::ofstream(f) << piece_file([](Dxf& d) { d.polyline("1", scaled(kCut, 0.1), true); }, "METRIC", false, 0.1);
  s = read_aama(f.string());
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("the largest piece, 'Front', is 0.06 m across"), std::string::npos) << s.warnings[0];
  s = read_aama(f.string(), 0.01);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_NEAR(perimeter(s.pieces[0].cut_m), kCutPerimeter, 1e-12);
  // a unit it does not know, and none at all
  std::ofstream(f) << piece_file([](Dxf& d) { d.polyline("1", kCut, true); }, "IMPERIAL");
  EXPECT_NE(error_of(f).find("unknown unit 'Units: IMPERIAL'; expected METRIC (millimetres) or ENGLISH (inches)"), std::string::npos)
      << error_of(f);
  EXPECT_NE(error_of(f).find("TEXT (handle"), std::string::npos);
  EXPECT_EQ(error_of(f, 0.001), "(no error)");
  Dxf d;
  d.section("BLOCKS").block("FRONT").polyline("1", kCut, true);
  piece_details(d, "Front");
  d.endblk().endsec();
  d.write(f);
  EXPECT_NE(error_of(f).find("p.dxf: the file has no 'Units:' text"), std::string::npos) << error_of(f);
}

TEST(AamaImport, AHalfPieceIsUnfoldedAboutItsMirrorLine) {
  test::TempDir dir;
  const fs::path f = dir.path() / "half.dxf";
  // the right half of the test piece, the fold at x = 250 mm (centre front)
  Dxf d;
  d.section("BLOCKS").block("FRONT").polyline("1", {{250, 0}, {500, 0}, {450, 600}, {250, 600}}, true);
  d.line("6", Vec2(250, 0), Vec2(250, 600));
  d.text("1", "Piece Name: Front");
  for (const Vec2& p : std::vector<Vec2>{{250, 0}, {500, 0}, {450, 600}, {250, 600}}) d.point("2", p);
  d.point("4", Vec2(475, 300), 175.2).point("4", Vec2(250, 600), 270);
  d.endblk().endsec().section("ENTITIES").text("0", "Units: METRIC").insert("FRONT", Vec2(0, 0)).endsec();
  d.write(f);
  const AamaPiece p = read_aama(f.string()).pieces.at(0);
  EXPECT_TRUE(p.unfolded);
  EXPECT_NEAR(area(p.cut_m), kCutArea, 1e-12);
  EXPECT_NEAR(perimeter(p.cut_m), kCutPerimeter, 1e-12);
  // the fold's turn points are no corners of the whole piece (it runs straight there)
  EXPECT_EQ(p.turn_points_m.size(), 4u);
  // a notch off the fold is mirrored, one on it kept once
  EXPECT_EQ(p.notches.size(), 3u);
  const AamaOutline o = aama_outline(p, false);
  const std::vector<Real> len = aama_edge_lengths(o);
  ASSERT_EQ(len.size(), 4u);
  EXPECT_NEAR(len[0], 0.5, 1e-12);  // the hem across the fold
  EXPECT_NEAR(len[2], 0.4, 1e-12);
  EXPECT_LT((o.points[0] - Vec2(0, 0)).norm(), 1e-12);
  ASSERT_EQ(o.notches.size(), 3u);
  EXPECT_LT((o.points[size_t(o.notches[1])] - Vec2(0.25, 0.6)).norm(), 1e-12);  // centre front, on the waist
  EXPECT_LT((o.points[size_t(o.notches[2])] - Vec2(0.025, 0.3)).norm(), 1e-12);  // the mirrored side notch
  // a mirror line that is not a side of the piece
  d = Dxf();
  d.section("BLOCKS").block("FRONT").polyline("1", kCut, true).line("6", Vec2(100, 0), Vec2(100, 600));
  d.text("1", "Piece Name: Front").endblk().endsec().section("ENTITIES").text("0", "Units: METRIC").endsec();
  d.write(f);
  EXPECT_NE(error_of(f).find("block 'FRONT' (line 5): the mirror line (layer 6) is not a side of the cut line"), std::string::npos)
      << error_of(f);
}

TEST(AamaImport, GradedSizesAndInsertTransformsArePlacedAsTheFileSays) {
  test::TempDir dir;
  const fs::path f = dir.path() / "graded.dxf";
  Dxf d;
  d.section("BLOCKS");
  d.block("$MODEL_SPACE").endblk().block("$PAPER_SPACE").endblk();
  // size S at 0.9 of M, M as drawn; size text in S, only the block name in M
  d.block("FRONT_S").polyline("1", scaled(kCut, 0.9), true).text("1", "Piece Name: Front").text("1", "Size: S").endblk();
  d.block("FRONT_M", Vec2(250, 0)).polyline("1", kCut, true).text("1", "Piece Name: Front").endblk();
  d.endsec().section("ENTITIES").text("0", "Units: METRIC").text("0", "Sample Size: M").text("0", "ASTM/D6673/10");
  d.insert("$MODEL_SPACE", Vec2(0, 0)).insert("FRONT_S", Vec2(0, 0));
  // M turned a quarter turn about its base point (250, 0) and put at (1000, 2000), mirrored in x
  d.insert("FRONT_M", Vec2(1000, 2000), 90, Vec2(-1, 1)).endsec();
  d.write(f);
  const AamaStyle s = read_aama(f.string());
  EXPECT_EQ(s.version, "ASTM/D6673/10");
  EXPECT_EQ(s.sample_size, "M");
  ASSERT_EQ(s.pieces.size(), 2u);
  EXPECT_EQ(s.pieces[0].size, "S");
  EXPECT_EQ(s.pieces[1].size, "M");  // from the block's name FRONT_M
  EXPECT_NEAR(area(s.pieces[0].cut_m), 0.81 * kCutArea, 1e-12);
  EXPECT_NEAR(area(s.pieces[1].cut_m), kCutArea, 1e-12);
  // (x, y) -> mirrored (-(x - 250), y) -> turned (-y, -(x - 250)) -> + (1000, 2000)
  for (const Vec2& q : kCut) {
    const Vec2 want = 0.001 * Vec2(1000 - q.y(), 2000 - (q.x() - 250));
    Real best = 1;
    for (const Vec2& p : s.pieces[1].cut_m) best = std::min(best, (p - want).norm());
    EXPECT_LT(best, 1e-12) << "corner (" << q.x() << ", " << q.y() << ")";
  }
  // an INSERT of a block the file does not define
  d = Dxf();
  d.section("BLOCKS").block("FRONT").polyline("1", kCut, true).endblk().endsec();
  d.section("ENTITIES").text("0", "Units: METRIC").insert("BACK", Vec2(0, 0)).endsec();
  d.write(f);
  EXPECT_NE(error_of(f).find("INSERT of block 'BACK', which the file does not define"), std::string::npos) << error_of(f);
}

TEST(AamaImport, BadPiecesAreNamedByFileBlockAndEntity) {
  test::TempDir dir;
  const fs::path f = dir.path() / "bad.dxf";
  // a chain with a side missing
  std::ofstream(f) << piece_file([](Dxf& d) { d.line("1", kCut[0], kCut[1]).line("1", kCut[1], kCut[2]).line("1", kCut[2], kCut[3]); });
  EXPECT_NE(error_of(f).find("bad.dxf: block 'FRONT' (line 5): the cut line (layer 1) does not close: the chain from LINE "
                             "(handle 20, line 19) (3 polylines and lines) ends at (50.0, 600.0) mm"),
            std::string::npos)
      << error_of(f);
  // no boundary: a piece's text but nothing on layer 1
  std::ofstream(f) << piece_file([](Dxf&) {});
  EXPECT_NE(error_of(f).find("block 'FRONT' (line 5): the piece has no boundary"), std::string::npos) << error_of(f);
  // two boundaries
  std::ofstream(f) << piece_file([](Dxf& d) { d.polyline("1", kCut, true).polyline("1", scaled(kCut, 0.5), true); });
  EXPECT_NE(error_of(f).find("the piece has two boundaries on layer 1: POLYLINE (handle 20, line 19) and POLYLINE (handle 26, line 75)"),
            std::string::npos)
      << error_of(f);
  // a line of one point (a LINE from a point to itself: found by the fuzzer)
  std::ofstream(f) << piece_file([](Dxf& d) { d.line("1", Vec2(0, 0), Vec2(0, 0)); });
  EXPECT_NE(error_of(f).find("the cut line (layer 1) from LINE (handle 20, line 19) has 1 distinct points; a closed line needs at least 3"),
            std::string::npos)
      << error_of(f);
  // a sew line that does not close
  {
    Dxf d;
    d.section("BLOCKS").block("FRONT").polyline("1", kCut, true).polyline("14", {kSew[0], kSew[1], kSew[2]}, false);
    d.text("1", "Piece Name: Front").endblk().endsec().section("ENTITIES").text("0", "Units: METRIC").endsec();
    d.write(f);
    EXPECT_NE(error_of(f).find("the sew line (layer 14) does not close"), std::string::npos) << error_of(f);
  }
  // a turn point off the cut line, and a sew line asked of a piece without one
  {
    Dxf d;
    d.section("BLOCKS").block("FRONT").polyline("1", kCut, true).point("2", Vec2(250, 300));
    d.text("1", "Piece Name: Front").endblk().endsec().section("ENTITIES").text("0", "Units: METRIC").endsec();
    d.write(f);
    const AamaPiece p = read_aama(f.string()).pieces.at(0);
    try {
      aama_outline(p, false);
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("piece 'Front' (block 'FRONT'): the turn point (layer 2) at (250.0, 300.0) mm is 361 mm"),
                std::string::npos)
          << e.what();
    }
    EXPECT_THROW(aama_outline(p, true), std::runtime_error);
  }
  // no pieces, and a file that is not DXF
  std::ofstream(f) << Dxf().section("ENTITIES").text("0", "Units: METRIC").endsec().str();
  EXPECT_NE(error_of(f).find("bad.dxf: no pieces"), std::string::npos) << error_of(f);
  std::ofstream(f) << "Piece Name\nFront\n";
  EXPECT_NE(error_of(f).find("not a DXF file"), std::string::npos) << error_of(f);
  EXPECT_NE(error_of(dir.path() / "missing.dxf").find("missing.dxf: cannot open"), std::string::npos);
}

TEST(AamaImport, APieceWithoutTurnPointsHasCornersWhereItTurns) {
  test::TempDir dir;
  const fs::path f = dir.path() / "p.dxf";
  // a cut line with a point in the middle of its hem (no turn there) and no layer 2
  Dxf d;
  d.section("BLOCKS").block("FRONT").polyline("1", {{0, 0}, {250, 0}, {500, 0}, {450, 600}, {50, 600}}, true);
  d.text("1", "Piece Name: Front").endblk().endsec().section("ENTITIES").text("0", "Units: METRIC").endsec();
  d.write(f);
  const AamaOutline o = aama_outline(read_aama(f.string()).pieces.at(0), false);
  EXPECT_TRUE(o.corners_by_angle);
  ASSERT_EQ(o.corners.size(), 4u);
  EXPECT_NEAR(aama_edge_lengths(o)[0], 0.5, 1e-12);
}

// a pattern file whose two panels come from one AAMA file, sewn by edge numbers and by notches
TEST(AamaImport, APatternFileSewsPanelsByEdgeNumbersAndNotches) {
  test::TempDir dir;
  std::ofstream(dir.path() / "skirt.dxf") << piece_file([](Dxf& d) { d.polyline("1", kCut, true); });
  const std::string pattern =
      "[[panels]]\nname = \"front\"\nfrom_aama = { file = \"skirt.dxf\", piece = \"front\" }\n"
      "corners = [1, 2, 3, 4]\nplacement = { type = \"flat\", position_m = [0.0, 0.0, 0.1] }\n"
      "[[panels]]\nname = \"back\"\nfrom_aama = { file = \"skirt.dxf\", piece = \"Front\", line = \"cut\", origin = \"file\" }\n"
      "placement = { type = \"flat\", position_m = [0.0, 0.0, -0.1] }\n"
      "[[seams]]\nname = \"left\"\na = { panel = \"front\", edge = 2 }\nb = { panel = \"back\", edge = 3, reversed = true }\n"
      "[[seams]]\nname = \"right\"\na = { panel = \"back\", from_notch = 2, to_notch = 1 }\n"
      "b = { panel = \"front\", edge = \"4\" }\n";
  std::ofstream(dir.path() / "pattern.toml") << pattern;
  const fs::path scene_path = dir.path() / "scene.toml";
  std::ofstream(scene_path) << "[garment]\npattern = \"pattern.toml\"\nspacing_m = 0.02\n\n"
                               "[fabric]\ndensity_kg_m2 = 0.15\ntensile_weft_N_per_m = 1000.0\ntensile_warp_N_per_m = 1200.0\n"
                               "shear_N_per_m = 100.0\nbending_N_m = 1.0e-5\ndamping_N_s_per_m = 0.01\n\n"
                               "[simulation]\nintegrator = \"leapfrog\"\nstep_s = 2.0e-4\nduration_s = 0.25\nframe_rate_hz = 24.0\n";
  const SceneDesc s = parse_scene_file(scene_path.string());
  ASSERT_TRUE(s.garment);
  const GarmentDesc& g = *s.garment;
  ASSERT_EQ(g.panels.size(), 2u);
  const PanelDesc& front = g.panels[0];
  // the sew line, centred on its box: edge 1 (the hem) from (-0.24, -0.29)
  EXPECT_LT((front.outline.points[0] - Vec2(-0.24, -0.29)).norm(), 1e-12);
  ASSERT_EQ(front.outline.edges.size(), 4u);
  EXPECT_NEAR(polyline_length(front.outline.edge_points(front.outline.edge("3"))), 0.38, 1e-12);
  EXPECT_NEAR(front.grain_deg, 0, 1e-12);
  ASSERT_TRUE(front.corners);
  EXPECT_EQ((*front.corners)[2], front.turn_points[2]);
  const PanelDesc& back = g.panels[1];
  EXPECT_LT((back.outline.points[0] - Vec2(0, 0)).norm(), 1e-12);  // the cut line where the file has it
  EXPECT_EQ(back.outline.edges.back().name, "notch 2-1");
  // notch 2 (left side, 0.3 m up) walked forward to notch 1 (right side): half the left
  // side, the hem, half the right side
  EXPECT_NEAR(polyline_length(back.outline.edge_points(back.outline.edge("notch 2-1"))),
              0.5 + std::hypot(0.05, 0.6), 1e-12);
  ASSERT_EQ(g.seams.size(), 2u);
  EXPECT_EQ(g.seams[0].a.edge, "2");
  EXPECT_EQ(g.seams[1].a.edge, "notch 2-1");
  // the DXF is one of the scene's inputs (once)
  int dxf_inputs = 0;
  for (const SceneInput& i : s.inputs) dxf_inputs += i.path.find("skirt.dxf") != std::string::npos;
  EXPECT_EQ(dxf_inputs, 1);
  // bad seams and panels name the pattern file, the line and the key
  auto error = [&](const std::string& from, const std::string& to) {
    std::ofstream(dir.path() / "pattern.toml") << test::replace_once(pattern, from, to);
    try {
      parse_scene_file(scene_path.string());
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::string e = error("edge = 2 }", "edge = 7 }");
  EXPECT_NE(e.find("pattern.toml:12"), std::string::npos) << e;
  EXPECT_NE(e.find("panel 'front' has edges 1 to 4, not 7"), std::string::npos) << e;
  e = error("to_notch = 1", "to_notch = 3");
  EXPECT_NE(e.find("to_notch"), std::string::npos) << e;
  e = error("piece = \"front\"", "piece = \"sleeve\"");
  EXPECT_NE(e.find("has no piece 'sleeve'; its pieces: 'Front'"), std::string::npos) << e;
  e = error("piece = \"front\" }", "piece = \"front\", size = \"XL\" }");
  EXPECT_NE(e.find("has no size 'XL'"), std::string::npos) << e;
  e = error("piece = \"front\" }", "piece = \"front\", units = \"furlong\" }");
  EXPECT_NE(e.find("expected the file's unit: \"mm\", \"cm\", \"m\" or \"in\", got \"furlong\""), std::string::npos) << e;
  e = error("corners = [1, 2, 3, 4]", "corners = [1, 2, 3, 5]");
  EXPECT_NE(e.find("expected turn point numbers (edge k starts at turn point k) from 1 to 4"), std::string::npos) << e;
  e = error("corners = [1, 2, 3, 4]", "points_m = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]");
  EXPECT_NE(e.find("from_aama gives the outline and its numbered edges; expected no points_m with it"), std::string::npos) << e;
  // an AAMA file named as a single outline
  e = error("from_aama = { file = \"skirt.dxf\", piece = \"front\" }\ncorners = [1, 2, 3, 4]",
            "outline_file = \"skirt.dxf\"\noutline_units = \"mm\"");
  EXPECT_NE(e.find("is a DXF-AAMA / ASTM pattern file (its pieces in blocks); take a piece with from_aama"), std::string::npos) << e;
  // a size warning is printed once for the file, not once for each of its panels
  std::ofstream(dir.path() / "pattern.toml") << pattern;
  std::ofstream(dir.path() / "skirt.dxf") << piece_file([](Dxf& d) { d.polyline("1", scaled(kCut, 0.1), true); }, "METRIC",
                                                        true, 0.1);
  const test::CommandResult checked = test::run_drape("check scene.toml", dir.path());
  std::size_t warnings = 0;
  for (std::size_t at = checked.output.find("is 0.06 m across"); at != std::string::npos;
       at = checked.output.find("is 0.06 m across", at + 1))
    ++warnings;
  EXPECT_EQ(warnings, 1u) << checked.output;
  std::ofstream(dir.path() / "skirt.dxf") << piece_file([](Dxf& d) { d.line("1", kCut[0], kCut[1]); });
  e = error("x", "x");
  EXPECT_NE(e.find("skirt.dxf: block 'FRONT' (line 5): the cut line (layer 1) does not close"), std::string::npos) << e;
  EXPECT_NE(e.find("from_aama.file"), std::string::npos) << e;
}

// the bundled scene's two files (DXF-AAMA in mm, the ASTM flavour in inches, each piece
// in other encodings) give the same panels
TEST(AamaImport, TheBundledSkirtIsTheSameGarmentFromEitherFile) {
  const fs::path dir = fs::path(DRAPE_SOURCE_DIR) / "scenes" / "skirt_aama";
  const SceneDesc aama = parse_scene_file((dir / "scene.toml").string());
  const SceneDesc astm = parse_scene_file((dir / "astm.toml").string());
  ASSERT_TRUE(aama.garment && astm.garment);
  ASSERT_EQ(aama.garment->panels.size(), 2u);
  ASSERT_EQ(astm.garment->panels.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const Outline& a = aama.garment->panels[k].outline;
    const Outline& b = astm.garment->panels[k].outline;
    SCOPED_TRACE(a.panel);
    // size M's sew line: 500 mm at the hem and the hip, 370 mm at the waist, 550 mm long
    // (the inch file's 6 decimals are 25 nm)
    EXPECT_NEAR(a.signed_area_m2(), b.signed_area_m2(), 1e-8);
    EXPECT_NEAR(a.perimeter_m(), b.perimeter_m(), 1e-7);
    ASSERT_EQ(a.edges.size(), 4u);
    const Real want[] = {0.5, -1, 0.37, -1};
    for (int e = 0; e < 4; ++e) {
      const std::string n = std::to_string(e + 1);
      const Real la = polyline_length(a.edge_points(a.edge(n))), lb = polyline_length(b.edge_points(b.edge(n)));
      EXPECT_NEAR(la, lb, 1e-7) << "edge " << n;
      if (want[e] > 0) {
        EXPECT_NEAR(la, want[e], 1e-6) << "edge " << n;
      }
    }
    EXPECT_NEAR(aama.garment->panels[k].grain_deg, 0, 1e-9);
    EXPECT_NEAR(astm.garment->panels[k].grain_deg, 0, 1e-9);
    // upright and centred: the hem at y = -0.275 m
    Eigen::AlignedBox<Real, 2> box;
    for (const Vec2& p : a.points) box.extend(p);
    EXPECT_NEAR(box.min().y(), -0.275, 1e-9);
    EXPECT_NEAR(box.max().x(), 0.25, 1e-9);
  }
  // the two side seams are as long on both sides
  for (const SeamSpec& s : aama.garment->seams) {
    auto side_length = [&](const SeamSide& side) {
      for (const PanelDesc& p : aama.garment->panels)
        if (p.outline.panel == side.panel) return polyline_length(p.outline.edge_points(p.outline.edge(side.edge)));
      return Real(0);
    };
    EXPECT_NEAR(side_length(s.a), side_length(s.b), 1e-6) << s.name;
  }
}

TEST(AamaImport, PatternListAndSvgPrintThePiecesAndRefuseBadFiles) {
  test::TempDir dir;
  const fs::path file = fs::path(DRAPE_SOURCE_DIR) / "scenes" / "skirt_aama" / "skirt_aama.dxf";
  test::CommandResult r = test::run_drape("pattern list " + file.string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("style 'Straight skirt EU 38', sample size 'M', units METRIC (0.001 m a unit), 6 pieces"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("piece 'Front' size 'M' (block 'FRONT_M'"), std::string::npos);
  EXPECT_NE(r.output.find("a half unfolded about its mirror line"), std::string::npos);
  EXPECT_NE(r.output.find("edge 3: 0.3700 m"), std::string::npos);
  EXPECT_NE(r.output.find("notch 1: on edge 2, 0.3820 m from its start"), std::string::npos);
  r = test::run_drape("pattern svg " + file.string() + " --piece back --size m -o back.svg", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string svg = test::read_text(dir.path() / "back.svg");
  EXPECT_NE(svg.find("<title>Back size M (block BACK_M): edges of the sew line numbered</title>"), std::string::npos);
  for (const char* n : {">1</text>", ">4</text>", ">n2</text>", ">grain</text>"}) EXPECT_NE(svg.find(n), std::string::npos) << n;
  // a graded piece without --size, a piece the file lacks, a bad file: exit 2, nothing written
  r = test::run_drape("pattern svg " + file.string() + " --piece back -o graded.svg", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("piece 'back' is graded; give --size"), std::string::npos) << r.output;
  r = test::run_drape("pattern svg " + file.string() + " --piece sleeve -o sleeve.svg", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no piece 'sleeve'; its pieces: 'Front size S'"), std::string::npos) << r.output;
  std::ofstream(dir.path() / "open.dxf") << piece_file([](Dxf& d) { d.line("1", kCut[0], kCut[1]); });
  r = test::run_drape("pattern list open.dxf", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: open.dxf: block 'FRONT' (line 5): the cut line (layer 1) does not close"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "graded.svg"));
  EXPECT_FALSE(fs::exists(dir.path() / "sleeve.svg"));
  // cm under METRIC: a warning, and --units cm reads it
  std::ofstream(dir.path() / "cm.dxf") << piece_file([](Dxf& d) { d.polyline("1", scaled(kCut, 0.1), true); }, "METRIC", false, 0.1);
  r = test::run_drape("pattern list cm.dxf", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: cm.dxf: the largest piece, 'Front', is 0.06 m across"), std::string::npos) << r.output;
  r = test::run_drape("pattern list cm.dxf --units cm", dir.path());
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("edge 1: 0.5000 m"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace drape
