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
  EXPECT_NEAR(find("implicit_euler", 0).step_s, 1.0 / 72, 1e-12);  // the step taken: 1/60 s asked, 3 a frame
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

// The large-step sweep on the sheet swinging from two corners (no contact, so the error
// is the method's), made 200 x softer so that its modes are resolved at these steps
// (omega h about 0.1-0.6; at the stiff fabric's omega h of 2-8 implicit Euler damps every
// mode away and all steps end at the same rest shape): implicit Euler's final-shape error
// halves with the step (first order), BDF2's falls four times (second order), against
// BDF2 at half the smallest step with a 100 x tighter cg_tolerance (measured: implicit
// Euler 10.1 / 5.28 / 2.69 mm, BDF2 0.60 / 0.135 / 0.025 mm at 1/120 / 1/240 / 1/480 s).
TEST(Study, TheLargeStepSweepShowsEachImplicitMethodsOrder) {
  test::TempDir dir;
  std::string text = test::replace_once(test::small_scene_text(), "step_s = 2.0e-4", "step_s = 2.0e-4\ncg_tolerance = 1e-6");
  text = test::replace_once(text, "tensile_weft_N_per_m = 1000.0", "tensile_weft_N_per_m = 5.0");
  text = test::replace_once(text, "tensile_warp_N_per_m = 1200.0", "tensile_warp_N_per_m = 6.0");
  text = test::replace_once(text, "shear_N_per_m = 100.0", "shear_N_per_m = 0.5");
  const SceneDesc scene = parse_scene_file(test::write_scene(dir.path(), "steps", text).string());
  StudyOptions o;
  o.steps_s = {1.0 / 240, 1.0 / 480, 1.0 / 120};
  o.duration_s = 0.25;
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  const std::vector<StudyRun> rows = run_step_study(scene, o);
  ASSERT_EQ(rows.size(), 1u + 2 * 3);
  EXPECT_EQ(rows[0].sweep, "reference");
  EXPECT_EQ(rows[0].method, "bdf2");
  EXPECT_NEAR(rows[0].step_s, 1.0 / 960, 1e-12);
  auto find = [&](const std::string& m, Real h) -> const StudyRun& {
    for (const StudyRun& r : rows)
      if (r.sweep == "steps" && r.method == m && std::abs(r.step_s - h) < 1e-9) return r;
    throw std::runtime_error("no run " + m);
  };
  for (const char* m : {"implicit_euler", "bdf2"})
    for (Real h : {1.0 / 120, 1.0 / 240, 1.0 / 480}) {
      EXPECT_FALSE(find(m, h).diverged) << m << " " << h;
      EXPECT_EQ(find(m, h).steps, std::llround(0.25 / h)) << m << " " << h;
      EXPECT_GT(find(m, h).cg_iterations, 0);
    }
  const Real ie = find("implicit_euler", 1.0 / 240).max_mm / find("implicit_euler", 1.0 / 480).max_mm;
  const Real bdf = find("bdf2", 1.0 / 120).max_mm / find("bdf2", 1.0 / 240).max_mm;
  EXPECT_NEAR(ie, 2.0, 0.4);
  EXPECT_NEAR(bdf, 4.0, 1.5);
  EXPECT_LT(find("bdf2", 1.0 / 120).max_mm, find("implicit_euler", 1.0 / 120).max_mm);
  const fs::path out = dir.path() / "out" / "study";
  for (const char* f : {"steps.md", "steps.csv", "steps_error.png", "steps_time.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::string md = test::read_text(out / "steps.md");
  EXPECT_NE(md.find("| bdf2 (reference) | 0.001042 | 960 |"), std::string::npos) << md;
}

TEST(Study, TheLargeStepSweepRejectsBadSteps) {
  test::TempDir dir;
  const SceneDesc scene = parse_scene_file(test::write_scene(dir.path(), "steps", test::small_scene_text()).string());
  EXPECT_NEAR(parse_step_s("1/240", "--steps-s"), 1.0 / 240, 1e-15);
  EXPECT_NEAR(parse_step_s("0.004", "--steps-s"), 0.004, 1e-15);
  for (const char* bad : {"", "abc", "1/", "/4", "1/0", "-0.01", "0", "4ms", "1/2/3", "nan"})
    EXPECT_THROW(parse_step_s(bad, "--steps-s"), std::invalid_argument) << bad;
  StudyOptions o;
  o.quiet = true;
  o.output_dir = (dir.path() / "out").string();
  o.steps_s = {0.1};  // longer than a frame (1/24 s)
  EXPECT_THROW(run_step_study(scene, o), std::invalid_argument);
  o.steps_s = {0.01};
  o.methods = {"leapfrog"};  // has a stability limit
  EXPECT_THROW(run_step_study(scene, o), std::invalid_argument);
  o.methods = {};
  o.settle_speed_m_s = 0;
  EXPECT_THROW(run_step_study(scene, o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "study" / "steps.md"));
  // through the command: exit status 2, the option and what was expected
  test::CommandResult r = test::run_drape("study steps/scene.toml --steps-s 1/240,fast -q -o out", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--steps-s: expected a step in s, a positive number or a fraction such as 1/240, got 'fast'"),
            std::string::npos)
      << r.output;
  r = test::run_drape("study steps/scene.toml --steps-s 1/240 --methods rk4 -q -o out", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--methods: rk4 is stable only below its step bound"), std::string::npos) << r.output;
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
