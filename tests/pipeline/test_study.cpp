// `drape study`: the step and resolution sweeps, their files, and the known answers
// they must show (leapfrog's error falls 4x per halving; RK4 beats it; explicit Euler
// is caught diverging).
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/jobs/study.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

TEST(Study, SweepsWriteTheirFilesAndShowEachMethodsOrder) {
  test::TempDir dir;
  const fs::path scene_file = test::write_scene(dir.path(), "study", test::small_scene_text());
  const SceneDesc scene = parse_scene_file(scene_file.string());
  StudyOptions o;
  o.methods = {"leapfrog", "rk4", "implicit_euler", "explicit_euler"};
  o.duration_s = 0.125;
  o.levels = 2;
  o.resolutions = {6, 11, 21};
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  const std::vector<StudyRun> rows = run_study(scene, o);
  ASSERT_EQ(rows.size(), 4u * 2 + 3);
  auto find = [&](const std::string& m, int level) -> const StudyRun& {
    int seen = 0;
    for (const StudyRun& r : rows)
      if (r.sweep == "step" && r.method == m && seen++ == level) return r;
    throw std::runtime_error("no run " + m);
  };
  // second order: a quarter of the error per halving (the reference is RK4 at half the
  // smallest step, far more accurate)
  const Real ratio = find("leapfrog", 0).rms_mm / find("leapfrog", 1).rms_mm;
  EXPECT_NEAR(ratio, 4.0, 1.0);
  EXPECT_LT(find("rk4", 0).rms_mm, find("leapfrog", 0).rms_mm);
  // implicit Euler at 1/60 s: stable, and far less accurate than either
  EXPECT_FALSE(find("implicit_euler", 0).diverged);
  EXPECT_GT(find("implicit_euler", 0).rms_mm, 10 * find("leapfrog", 0).rms_mm);
  EXPECT_GT(find("implicit_euler", 0).cg_iterations, 0);
  EXPECT_TRUE(find("explicit_euler", 0).diverged);
  EXPECT_NE(find("explicit_euler", 0).error.find("diverged"), std::string::npos);
  // the resolution sweep: the error against the finest grid falls as the grid refines
  std::vector<const StudyRun*> res;
  for (const StudyRun& r : rows)
    if (r.sweep == "resolution") res.push_back(&r);
  ASSERT_EQ(res.size(), 3u);
  EXPECT_EQ(res[0]->particles_u, 6);
  EXPECT_GT(res[0]->rms_mm, res[1]->rms_mm);
  EXPECT_LT(res[2]->rms_mm, 0.1 * res[1]->rms_mm);  // the finest against itself at half the step
  // the files
  const fs::path out = dir.path() / "out" / "study";
  for (const char* f : {"study.md", "study.csv", "error_vs_time.png", "stable_step.png", "resolution_error.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream csv(out / "study.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 1 + int(rows.size()));
  const std::string md = test::read_text(out / "study.md");
  EXPECT_NE(md.find("| step | explicit_euler |"), std::string::npos);
  EXPECT_NE(md.find("diverged"), std::string::npos);
}

TEST(Study, BadOptionsNameTheOption) {
  test::TempDir dir;
  const SceneDesc scene = parse_scene_file(test::write_scene(dir.path(), "study", test::small_scene_text()).string());
  StudyOptions o;
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  o.methods = {"verlet"};
  EXPECT_THROW(run_study(scene, o), std::invalid_argument);
  o.methods = {"leapfrog"};
  o.levels = 0;
  try {
    run_study(scene, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--levels"), std::string::npos);
  }
  o.levels = 1;
  o.resolutions = {2};
  EXPECT_THROW(run_study(scene, o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "study" / "study.md"));  // nothing half-written
  // through the command: exit status 2 and the option's name
  const test::CommandResult r = test::run_drape("study study/scene.toml --methods verlet -q -o out", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--methods: unknown integrator 'verlet'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace drape
