// The stretch study: one run per stiffness, the table, and stretch falling as 1 / stiffness.
#include <gtest/gtest.h>

#include "pipeline/jobs/stretch_study.h"
#include "render/image/image.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

TEST(StretchStudy, WritesTableCsvAndPlotAndStretchFallsAsOneOverStiffness) {
  test::TempDir dir;
  // the small scene hanging from its top edge, settled by drag: strain w g (H - s) / Y
  std::string text = test::replace_once(test::small_scene_text(), "corners = [\"top_left\", \"top_right\"]", "edges = [\"top\"]");
  text = test::replace_once(text, "gravity_m_s2 = [0.0, -9.81, 0.0]", "gravity_m_s2 = [0.0, -9.81, 0.0]\nair_drag_N_s_per_m3 = 20.0");
  text = test::replace_once(text, "duration_s = 0.25", "duration_s = 1.0");
  text = test::replace_once(text, "shear_N_per_m = 100.0", "shear_N_per_m = 0.2");  // Poisson coupling G / Y = 1 %
  const fs::path scene_file = test::write_scene(dir.path(), "study", text);
  const SceneDesc scene = parse_scene_file(scene_file.string());
  StretchStudyOptions o;
  o.tensile_N_per_m = {20, 40};
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  const std::vector<StretchRow> rows = run_stretch_study(scene, o);
  ASSERT_EQ(rows.size(), 2u);
  // linear regime: twice the stiffness, half the stretch; the top link carries w g (H - h/2)
  EXPECT_NEAR(rows[0].max_pct / rows[1].max_pct, 2.0, 0.1);
  const Real expected = 100 * 0.15 * 9.81 * (0.4 - 0.05) / 20;
  EXPECT_NEAR(rows[0].max_vertical_pct / expected, 1.0, 0.05);
  for (const char* f : {"table.md", "table.csv", "stretch.png"}) EXPECT_TRUE(fs::exists(dir.path() / "out/stretch_study" / f)) << f;
  const std::string md = test::read_text(dir.path() / "out/stretch_study/table.md");
  EXPECT_NE(md.find("| 20 |"), std::string::npos) << md;
  EXPECT_THROW(run_stretch_study(scene, StretchStudyOptions{{-1.0}, true, o.output_dir}), std::invalid_argument);
}

}  // namespace
}  // namespace drape
