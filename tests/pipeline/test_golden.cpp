// Golden frames of the bundled scenes (tests/golden/goldens.toml, one test per scene),
// the proofs that they catch a 10 % fabric change and a one-frame shift, and the
// compare / goldens / bless commands from the outside.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "pipeline/jobs/golden.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

const fs::path kSet = fs::path(DRAPE_SOURCE_DIR) / "tests/golden/goldens.toml";
const fs::path kDiffs = fs::path(DRAPE_SOURCE_DIR) / "output/test-diffs";
const std::string kSphere = "../../scenes/drape_sphere/scene.toml";

std::vector<std::string> set_scenes() {
  try {
    return load_golden_set(kSet).scenes();
  } catch (const std::exception&) {
    return {"unreadable_set"};  // fails below with the set's error
  }
}

int failures(const std::vector<GoldenOutcome>& outcomes) {
  int n = 0;
  for (const GoldenOutcome& o : outcomes) n += o.pass() ? 0 : 1;
  return n;
}

void print(const std::string& what, const std::vector<GoldenOutcome>& outcomes) {
  for (const GoldenOutcome& o : outcomes)
    std::printf("%s: %s %s: %s\n", what.c_str(), o.pass() ? "pass" : "FAIL", o.golden.file.c_str(),
                o.missing_golden ? "no golden" : o.result.summary().c_str());
}

class GoldenScene : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenScene, KeyFramesMatchTheirGoldens) {
  const GoldenSet set = load_golden_set(kSet);
  TempDir work;
  const std::vector<GoldenOutcome> outcomes = check_golden_scene(set, GetParam(), work.path(), kDiffs, true);
  print("golden", outcomes);
  for (const GoldenOutcome& o : outcomes)
    EXPECT_TRUE(o.pass()) << o.golden.file << ": "
                          << (o.missing_golden ? "no golden PNG (run drape bless)" : o.result.summary())
                          << "\nactual, expected, difference and strip PNGs in " << kDiffs.string();
}

INSTANTIATE_TEST_SUITE_P(Bundled, GoldenScene, ::testing::ValuesIn(set_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).parent_path().filename().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name.empty() ? std::string("scene") : name;
                         });

// The sphere drape's goldens with one fabric quantity 10 % off: some image must fail.
void expect_caught(const std::string& what, const std::function<void(SceneDesc&)>& tweak) {
  const GoldenSet set = load_golden_set(kSet);
  TempDir work;
  const std::vector<GoldenOutcome> outcomes = check_golden_scene(set, kSphere, work.path(), "", true, tweak);
  print(what, outcomes);
  EXPECT_GT(failures(outcomes), 0) << what << " passed every golden of the sphere drape";
}

TEST(GoldenProof, DensityTenPercentHigherIsCaught) {
  expect_caught("density +10 %", [](SceneDesc& s) { s.sheet.fabric.density_kg_m2 *= 1.1; });
}

TEST(GoldenProof, TensileStiffnessTenPercentLowerIsCaught) {
  expect_caught("tensile -10 %", [](SceneDesc& s) {
    s.sheet.fabric.tensile_weft_N_per_m *= 0.9;
    s.sheet.fabric.tensile_warp_N_per_m *= 0.9;
  });
}

TEST(GoldenProof, BendingRigidityTenPercentHigherIsCaught) {
  expect_caught("bending +10 %", [](SceneDesc& s) {
    s.sheet.fabric.bending_weft_N_m *= 1.1;
    s.sheet.fabric.bending_warp_N_m *= 1.1;
  });
}

TEST(GoldenProof, ShearRigidityTenPercentHigherIsCaught) {
  expect_caught("shear +10 %", [](SceneDesc& s) { s.sheet.fabric.shear_N_per_m *= 1.1; });
}

TEST(GoldenProof, AFrameOffByOneIsCaughtForEveryImage) {
  const GoldenSet set = load_golden_set(kSet);
  for (const std::int64_t shift : {-1, 1}) {
    TempDir work;
    const std::vector<GoldenOutcome> outcomes = check_golden_scene(set, kSphere, work.path(), "", true, {}, shift);
    print("frame " + std::to_string(shift), outcomes);
    for (const GoldenOutcome& o : outcomes) EXPECT_FALSE(o.pass()) << o.golden.file << " shifted by " << shift;
  }
}

// glibc picks FMA / AVX2 builds of atan2, sin, cos, pow at load time; the simulation uses
// none of them (sim/core/det_math.h), so the frames must not change when they are off
TEST(GoldenProof, SameFramesWithGlibcsFmaAndAvx2PathsOff) {
  ::setenv("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-FMA4", 1);
  TempDir work;
  const test::CommandResult r = test::run_drape(
      "goldens \"" + kSet.string() + "\" -q --only drape_sphere,dress_form --work \"" + work.path().string() +
          "\" --diff-dir \"" + kDiffs.string() + "\"",
      work.path());
  ::unsetenv("GLIBC_TUNABLES");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pass: 0 of 4 golden images differ"), std::string::npos) << r.output;
}

// a set in a temporary folder around a small scene
struct SmallSet {
  TempDir dir;
  fs::path set_file;
  fs::path scene_file;
  explicit SmallSet(const std::string& images) {
    scene_file = test::write_scene(dir.path(), "small", test::small_scene_text());
    set_file = dir.path() / "goldens.toml";
    std::ofstream(set_file) << "renderer = \"unset\"\nwidth_px = 64\nheight_px = 48\n" << images;
  }
};

const char* kTwoImages = R"(
[[image]]
file = "small_0003.png"
scene = "small/scene.toml"
frame = 3

[[image]]
file = "small_0006_front.png"
scene = "small/scene.toml"
frame = 6
camera = "front"
min_psnr_db = 60.0
)";

TEST(GoldenCommands, BlessWritesThePngsAndTheRendererThenChecksPassUntilTheSceneChanges) {
  SmallSet s(kTwoImages);
  const std::string args = "\"" + s.set_file.string() + "\" --work \"" + (s.dir.path() / "work").string() + "\" -q";
  const test::CommandResult bless = test::run_drape("bless " + args, s.dir.path());
  ASSERT_EQ(bless.exit_code, 0) << bless.output;
  EXPECT_TRUE(fs::exists(s.dir.path() / "small_0003.png"));
  EXPECT_TRUE(fs::exists(s.dir.path() / "small_0006_front.png"));
  const GoldenSet set = load_golden_set(s.set_file);
  EXPECT_NE(set.renderer.find("llvmpipe"), std::string::npos) << set.renderer;
  EXPECT_EQ(set.images[1].thresholds.min_psnr_db, 60.0);
  EXPECT_EQ(set.images[0].thresholds.min_psnr_db, 70.0);

  const fs::path diffs = s.dir.path() / "diffs";
  const std::string check = "goldens " + args + " --diff-dir \"" + diffs.string() + "\"";
  test::CommandResult r = test::run_drape(check, s.dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pass: 0 of 2 golden images differ"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(diffs));

  // a heavier fabric: the check fails and leaves the pictures for a person
  std::ofstream(s.scene_file) << test::replace_once(test::small_scene_text(), "density_kg_m2 = 0.15",
                                                    "density_kg_m2 = 0.30");
  r = test::run_drape(check, s.dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL small_0006_front.png"), std::string::npos) << r.output;
  for (const char* suffix : {"_actual.png", "_expected.png", "_diff.png", "_strip.png"})
    EXPECT_TRUE(fs::exists(diffs / (std::string("small_0006_front") + suffix))) << suffix;
  // the goldens themselves are untouched by a check
  EXPECT_EQ(load_golden_set(s.set_file).renderer, set.renderer);
}

TEST(GoldenCommands, SetFileErrorsNameTheFileAndTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[[image]]\nfile = \"a.png\"\nscene = \"small/scene.toml\"\nframe = 0\n", "image[0].frame"},
      {"[[image]]\nfile = \"a.png\"\nscene = \"nowhere/scene.toml\"\nframe = 1\n", "image[0].scene"},
      {"[[image]]\nfile = \"a.jpg\"\nscene = \"small/scene.toml\"\nframe = 1\n", "image[0].file"},
      {"[[image]]\nfile = \"a.png\"\nscene = \"small/scene.toml\"\nframe = 1\ncamera = \"top\"\n", "image[0].camera"},
      {"[[image]]\nfile = \"a.png\"\nscene = \"small/scene.toml\"\nframe = 1\nmax_fraction_over = 2.0\n",
       "image[0].max_fraction_over"},
      {"[[image]]\nfile = \"a.png\"\nscene = \"small/scene.toml\"\nframe = 1\n[[image]]\nfile = \"a.png\"\n"
       "scene = \"small/scene.toml\"\nframe = 2\n",
       "image[1].file"},
      {"[thresholds]\npsnr = 3.0\n[[image]]\nfile = \"a.png\"\nscene = \"small/scene.toml\"\nframe = 1\n",
       "thresholds.psnr"},
      {"", "the set lists no [[image]]"},
  };
  for (const auto& [text, expected] : cases) {
    SmallSet s(text);
    try {
      load_golden_set(s.set_file);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(s.set_file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  // from the command line: exit status 2 and the message
  SmallSet s(std::get<0>(cases[0]));
  const test::CommandResult r = test::run_drape("goldens \"" + s.set_file.string() + "\" -q", s.dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("image[0].frame"), std::string::npos) << r.output;
}

TEST(CompareCommand, ExitStatusSaysAlikeDifferentOrBadInput) {
  // two small renders of the small scene: frames 3 and 6 differ
  SmallSet s(kTwoImages);
  ASSERT_EQ(test::run_drape("bless \"" + s.set_file.string() + "\" -q --work work", s.dir.path()).exit_code, 0);
  const std::string a = (s.dir.path() / "small_0003.png").string(), b = (s.dir.path() / "small_0006_front.png").string();
  test::CommandResult r = test::run_drape("compare \"" + a + "\" \"" + a + "\"", s.dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("identical bytes"), std::string::npos) << r.output;
  r = test::run_drape("compare \"" + a + "\" \"" + b + "\" --diff d.png --strip s.png", s.dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(fs::exists(s.dir.path() / "d.png"));
  EXPECT_TRUE(fs::exists(s.dir.path() / "s.png"));
  // bad input: a missing file, a file that is not a PNG, different sizes, a threshold out of range
  r = test::run_drape("compare \"" + a + "\" missing.png", s.dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.png: no such file"), std::string::npos) << r.output;
  std::ofstream(s.dir.path() / "text.png") << "not a picture";
  r = test::run_drape("compare text.png \"" + a + "\"", s.dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("text.png: not a PNG"), std::string::npos) << r.output;
  r = test::run_drape("compare \"" + a + "\" s.png", s.dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("different sizes"), std::string::npos) << r.output;
  r = test::run_drape("compare \"" + a + "\" \"" + b + "\" --max-fraction 3", s.dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--max-fraction: Value 3 not in range"), std::string::npos) << r.output;
}

TEST(CompareCommand, FoldersAreComparedByNameWorstFirst) {
  TempDir dir;
  // three frames: one the same, one slightly off, one missing on the expected side
  render::Image img;
  img.width = 16;
  img.height = 16;
  img.rgba.assign(16 * 16 * 4, 120);
  fs::create_directories(dir.path() / "a");
  fs::create_directories(dir.path() / "b");
  write_png_file(dir.path() / "a/0001.png", img);
  write_png_file(dir.path() / "b/0001.png", img);
  render::Image off = img;
  off.rgba[0] = 200;
  write_png_file(dir.path() / "a/0002.png", off);
  write_png_file(dir.path() / "b/0002.png", img);
  write_png_file(dir.path() / "a/0003.png", img);
  const std::vector<FileComparison> all = compare_png_folders(dir.path() / "a", dir.path() / "b", {});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].name, "0003.png");
  EXPECT_TRUE(all[0].missing);
  EXPECT_EQ(all[0].missing_side, "expected");
  EXPECT_EQ(all[1].name, "0002.png");
  EXPECT_FALSE(all[1].pass());
  EXPECT_EQ(all[2].name, "0001.png");
  EXPECT_TRUE(all[2].identical_bytes);
  const test::CommandResult r = test::run_drape("compare a b --diff-dir diffs", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("2 of 3 frames differ"), std::string::npos) << r.output;
  EXPECT_LT(r.output.find("0003.png"), r.output.find("0001.png")) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() / "diffs/0002_diff.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "diffs/0002_strip.png"));
  // a file against a folder is bad input
  EXPECT_EQ(test::run_drape("compare a/0001.png b", dir.path()).exit_code, 2);
}

}  // namespace
}  // namespace drape
