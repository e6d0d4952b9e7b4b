// The render, encode, still and run stages through the drape command.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include <sys/wait.h>
#include <unistd.h>

#include "pipeline/cache/manifest.h"
#include "render/image/image.h"
#include "pipeline/jobs/compare.h"
#include "render/image/compare.h"
#include "render/scene/draw_list.h"
#include "tests/support/mp4_probe.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;
using test::replace_once;
using test::run_drape;

// the small scene, rendered small, with a sphere below it
std::string scene_text() {
  return test::small_scene_text() +
         "\n[[colliders]]\ntype = \"sphere\"\ncenter_m = [0.0, 0.55, 0.0]\nradius_m = 0.15\n"
         "\n[render]\nwidth_px = 160\nheight_px = 90\n";
}

std::vector<std::uint8_t> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class RenderStage : public ::testing::Test {
 protected:
  void SetUp() override {
    test::write_scene(dir.path(), "look", scene_text());
    const test::CommandResult r = run_drape("simulate look/scene.toml -q", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  fs::path out() const { return dir.path() / "output/look"; }
  test::TempDir dir;
};

TEST_F(RenderStage, WritesOnePngPerCacheFrameAtTheSceneSize) {
  const test::CommandResult r = run_drape("render look/scene.toml -q", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int k = 1; k <= 6; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", k);
    const render::Image img = render::decode_png(bytes(out() / "frames" / name), name);
    EXPECT_EQ(img.width, 160);
    EXPECT_EQ(img.height, 90);
  }
  EXPECT_FALSE(fs::exists(out() / "frames/0007.png"));
  const nlohmann::json stamp = read_manifest(out() / "frames/render.json");
  EXPECT_EQ(stamp["frames"], 6);
}

TEST_F(RenderStage, SameCacheGivesByteIdenticalPngsAcrossProcessesAndThreadCounts) {
  // one process with two raster threads, two processes with one each, one process with one
  ::setenv("LP_NUM_THREADS", "2", 1);
  ASSERT_EQ(run_drape("render look/scene.toml -q -j 1", dir.path()).exit_code, 0);
  ::unsetenv("LP_NUM_THREADS");
  fs::copy(out() / "frames", dir.path() / "first");
  ASSERT_EQ(run_drape("render look/scene.toml -q -j 2", dir.path()).exit_code, 0);
  fs::copy(out() / "frames", dir.path() / "second");
  ::setenv("LP_NUM_THREADS", "1", 1);
  ASSERT_EQ(run_drape("render look/scene.toml -q -j 1", dir.path()).exit_code, 0);
  ::unsetenv("LP_NUM_THREADS");
  for (int k = 1; k <= 6; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", k);
    const auto a = bytes(dir.path() / "first" / name);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, bytes(dir.path() / "second" / name)) << name;
    EXPECT_EQ(a, bytes(out() / "frames" / name)) << name;
  }
}

TEST_F(RenderStage, EncodeWritesOneVideoFramePerPng) {
  ASSERT_EQ(run_drape("render look/scene.toml -q", dir.path()).exit_code, 0);
  const test::CommandResult r = run_drape("encode look/scene.toml -q", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path mp4 = out() / "look.mp4";
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_GT(fs::file_size(mp4), 1000u);
  for (const auto& e : fs::directory_iterator(out())) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  // ffprobe-free check of the count: the test of Mp4Writer reads the streams; here the
  // stage must have fed it exactly the six frames
  const test::CommandResult again = run_drape("encode look/scene.toml", dir.path());
  EXPECT_NE(again.output.find("6 frames"), std::string::npos) << again.output;
}

TEST_F(RenderStage, MissingTruncatedOrNanFramesAreNamedAndLeaveNoPartialPng) {
  const fs::path cache = out() / "cache";
  const std::string good = test::read_text(cache / "frame_0003.obj");
  // truncated: cut in the middle of the vertex list
  std::ofstream(cache / "frame_0003.obj") << good.substr(0, good.size() / 3);
  test::CommandResult r = run_drape("render look/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("frame_0003.obj: truncated or damaged"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out() / "frames/render.json"));
  EXPECT_FALSE(fs::exists(out() / "frames/0003.png"));
  for (const auto& e : fs::directory_iterator(out() / "frames"))
    EXPECT_NO_THROW(render::decode_png(bytes(e.path()), e.path().string())) << e.path();
  // NaN coordinates
  std::string nan = good;
  nan.replace(nan.find("\nv ") + 3, 1, "nan ");
  std::ofstream(cache / "frame_0003.obj") << nan;
  r = run_drape("render look/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("frame_0003.obj:2: cache frame has NaN"), std::string::npos) << r.output;
  // missing
  fs::remove(cache / "frame_0003.obj");
  r = run_drape("render look/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("frame_0003.obj: cache frame is missing"), std::string::npos) << r.output;
  // and encode refuses an incomplete render
  r = run_drape("encode look/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no complete render"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out() / "look.mp4"));
}

TEST_F(RenderStage, UnwritableFramesFolderIsAnError) {
  std::ofstream(out() / "frames") << "a file where the folder should be";
  const test::CommandResult r = run_drape("render look/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("frames"), std::string::npos) << r.output;
}

TEST_F(RenderStage, OddOrZeroVideoSizeIsASceneError) {
  for (const char* bad : {"width_px = 161", "width_px = 0", "height_px = 91"}) {
    const std::string key = std::string(bad).substr(0, std::string(bad).find(' '));
    std::string text = replace_once(scene_text(), key + " = " + (key == "width_px" ? "160" : "90"), bad);
    test::write_scene(dir.path(), "odd", text);
    const test::CommandResult r = run_drape("render odd/scene.toml -q", dir.path());
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.output.find("render." + key), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "output/odd"));
}

TEST_F(RenderStage, StillRendersAnyFrameAtAnySizeAndCamera) {
  const test::CommandResult r =
      run_drape("still look/scene.toml --frame 2 --camera front --size 333x177 -o still.png", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const render::Image img = render::decode_png(bytes(dir.path() / "still.png"), "still.png");
  EXPECT_EQ(img.width, 333);
  EXPECT_EQ(img.height, 177);
  EXPECT_EQ(run_drape("still look/scene.toml --size 5000x10 -o big.png", dir.path()).exit_code, 2);
  EXPECT_EQ(run_drape("still look/scene.toml --size huge -o big.png", dir.path()).exit_code, 2);
  EXPECT_EQ(run_drape("still look/scene.toml --camera top -o top.png", dir.path()).exit_code, 2);
  EXPECT_EQ(run_drape("still look/scene.toml --frame 7 -o late.png", dir.path()).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.path() / "big.png"));
  EXPECT_FALSE(fs::exists(dir.path() / "late.png"));
}

TEST_F(RenderStage, RunSkipsCurrentStagesAndRedoesChangedOnes) {
  test::CommandResult r = run_drape("run look/scene.toml", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("simulate look: up to date"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("render look: up to date"), std::string::npos) << r.output;
  r = run_drape("run look/scene.toml", dir.path());
  for (const char* stage : {"simulate", "render", "encode"})
    EXPECT_NE(r.output.find(std::string(stage) + " look: up to date"), std::string::npos) << r.output;
  // a comment or another layout of the same keys changes nothing
  test::write_scene(dir.path(), "look", "# a comment\n" + replace_once(scene_text(), "width_px = 160", "width_px   =   160"));
  r = run_drape("run look/scene.toml", dir.path());
  for (const char* stage : {"simulate", "render", "encode"})
    EXPECT_NE(r.output.find(std::string(stage) + " look: up to date"), std::string::npos) << r.output;
  // a change of look ([render] only) draws the frames again from the same cache
  test::write_scene(dir.path(), "look", scene_text() + "ambient_occlusion = true\n");
  r = run_drape("run look/scene.toml", dir.path());
  EXPECT_NE(r.output.find("simulate look: up to date"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("render look: up to date"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("encode look: up to date"), std::string::npos) << r.output;
  r = run_drape("run look/scene.toml", dir.path());
  EXPECT_NE(r.output.find("render look: up to date"), std::string::npos) << r.output;
  // a changed simulation key redoes everything
  test::write_scene(dir.path(), "look", replace_once(scene_text(), "damping_N_s_per_m = 0.01", "damping_N_s_per_m = 0.02"));
  r = run_drape("run look/scene.toml", dir.path());
  EXPECT_EQ(r.output.find("up to date"), std::string::npos) << r.output;
  r = run_drape("run look/scene.toml --force", dir.path());
  EXPECT_EQ(r.output.find("up to date"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out() / "look.mp4"));
}

// The cache key: every input a result depends on. Each kind of input changed in turn
// makes `drape run` simulate again and say why; the same inputs again skip it.
TEST(CacheKey, RunRedoesTheSimulationWhenAnyInputChangesAndSaysWhich) {
  test::TempDir dir;
  const std::string cube =
      "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0 0.1 0.1\nv 0.1 0.1 0.1\n"
      "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  std::ofstream(dir.path() / "cube.obj") << cube;
  fs::create_directories(dir.path() / "fabrics");
  const std::string fabric = "[fabric]\ndensity_kg_m2 = 0.15\ntensile_N_per_m = 1000.0\nshear_N_per_m = 100.0\n"
                             "bending_N_m = 1.0e-5\n";
  std::ofstream(dir.path() / "fabrics" / "plain.toml") << fabric;
  std::string text = test::replace_once(test::small_scene_text(),
                                        "density_kg_m2 = 0.15\ntensile_weft_N_per_m = 1000.0\ntensile_warp_N_per_m = "
                                        "1200.0\nshear_N_per_m = 100.0\nbending_N_m = 1.0e-5\n",
                                        "preset = \"plain\"\n");
  text = test::replace_once(text, "duration_s = 0.25", "duration_s = 0.125");
  text += "\n[[colliders]]\ntype = \"mesh\"\nfile = \"../cube.obj\"\nunits = \"m\"\n"
          "\n[render]\nwidth_px = 64\nheight_px = 48\n";
  test::write_scene(dir.path(), "key", text);
  auto run = [&](const std::string& extra = "") {
    const test::CommandResult r = run_drape("run key/scene.toml -j 1" + extra, dir.path());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.output;
  };
  auto redone = [](const std::string& out) { return out.find("simulate key: up to date") == std::string::npos; };
  std::string out = run();
  ASSERT_TRUE(redone(out)) << out;
  out = run();
  EXPECT_FALSE(redone(out)) << out;
  // the manifest lists every input with its hash, and the build
  const nlohmann::json m = read_manifest(dir.path() / "output/key/cache/manifest.json");
  const nlohmann::json& key = m["scene"]["key"];
  std::vector<std::string> roles;
  for (const auto& i : key["inputs"]) roles.push_back(i["role"]);
  EXPECT_EQ(roles, (std::vector<std::string>{"scene", "fabric preset", "body mesh"}));
  EXPECT_EQ(key["build"].get<std::string>().rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(key["hash"], m["scene"]["hash"]);
  // the body mesh
  std::ofstream(dir.path() / "cube.obj") << cube << "# moved nothing, but the bytes differ\n";
  out = run();
  EXPECT_TRUE(redone(out)) << out;
  EXPECT_NE(out.find("simulate key: again: body mesh key/../cube.obj changed"), std::string::npos) << out;
  EXPECT_FALSE(redone(run()));
  // the fabric preset
  std::ofstream(dir.path() / "fabrics" / "plain.toml") << test::replace_once(fabric, "1000.0", "1100.0");
  out = run();
  EXPECT_NE(out.find("again: fabric preset"), std::string::npos) << out;
  EXPECT_NE(out.find("plain.toml changed"), std::string::npos) << out;
  EXPECT_FALSE(redone(run()));
  // the step given on the command line, in both directions
  out = run(" --dt 1e-4");
  EXPECT_NE(out.find("again: --dt 1e-4 (was not given)"), std::string::npos) << out;
  EXPECT_FALSE(redone(run(" --dt 1e-4")));
  out = run();
  EXPECT_NE(out.find("again: --dt no longer given (was 1e-4)"), std::string::npos) << out;
  // the scene file itself (its simulation's keys: a [render] key or a comment is not in
  // the cache's key)
  test::write_scene(dir.path(), "key", text + "tone_map = \"filmic\"\n# a comment\n");
  EXPECT_FALSE(redone(run()));
  test::write_scene(dir.path(), "key", test::replace_once(text, "duration_s = 0.125", "duration_s = 0.25"));
  out = run();
  EXPECT_NE(out.find("again: scene key/scene.toml changed"), std::string::npos) << out;
}

// A garment's pattern file and a panel's outline file are inputs too.
TEST(CacheKey, ThePatternAndItsOutlineFilesAreInTheKey) {
  test::TempDir dir;
  const fs::path d = test::a_line_skirt_with_dxf_front(dir.path());
  const std::string pattern = test::read_text(d / "pattern.toml");
  std::ofstream(d / "pattern.toml") << test::replace_once(pattern, test::kALineFrontPoints, test::kALineFrontFile);
  const std::string dxf = test::read_text(d / "front.dxf");
  const SceneDesc a = parse_scene_file((d / "scene.toml").string());
  std::vector<std::string> roles;
  for (const SceneInput& i : a.inputs) roles.push_back(i.role);
  EXPECT_NE(std::find(roles.begin(), roles.end(), "pattern"), roles.end());
  EXPECT_NE(std::find(roles.begin(), roles.end(), "outline"), roles.end());
  EXPECT_NE(std::find(roles.begin(), roles.end(), "fabric preset"), roles.end());
  EXPECT_EQ(parse_scene_file((d / "scene.toml").string()).hash, a.hash);  // the same bytes, the same key
  std::ofstream(d / "front.dxf") << test::replace_once(dxf, "10\n215\n", "10\n216\n");
  const SceneDesc b = parse_scene_file((d / "scene.toml").string());
  EXPECT_NE(b.hash, a.hash);
  const std::vector<std::string> changes = key_changes(b, key_json(a));
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_NE(changes[0].find("outline"), std::string::npos) << changes[0];
  EXPECT_NE(changes[0].find("front.dxf changed"), std::string::npos) << changes[0];
  // an override is in the key; the files' hash, which a picture of the cache must match, is not
  SceneDesc c = b;
  c.add_override("--dt", "0.001");
  EXPECT_NE(c.hash, b.hash);
  EXPECT_EQ(c.files_hash, b.files_hash);
}

// A cache whose simulation did not complete is not rendered or encoded without --partial.
TEST(CacheKey, AnIncompleteCacheIsRenderedOnlyWhenAskedFor) {
  test::TempDir dir;
  // explicit Euler diverges and keeps the frames written so far
  test::write_scene(dir.path(), "bad",
                    replace_once(replace_once(scene_text(), "\"leapfrog\"", "\"explicit_euler\""), "duration_s = 0.25",
                                 "duration_s = 2.0"));
  test::CommandResult r = run_drape("simulate bad/scene.toml -q", dir.path());
  ASSERT_EQ(r.exit_code, 3) << r.output;
  const nlohmann::json m = read_manifest(dir.path() / "output/bad/cache/manifest.json");
  ASSERT_EQ(m["status"], "diverged");
  ASSERT_FALSE(m["frames"].empty());
  r = run_drape("render bad/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the simulation did not complete (status \"diverged\")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--partial"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "output/bad/frames/0001.png"));
  r = run_drape("render bad/scene.toml -q --partial", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() / "output/bad/frames/0001.png"));
  r = run_drape("encode bad/scene.toml -q", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("did not complete; encode them with --partial"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "output/bad/bad.mp4"));
  EXPECT_EQ(run_drape("encode bad/scene.toml -q --partial", dir.path()).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "output/bad/bad.mp4"));
}

// files in `dir` whose name starts with `prefix`
int count_files(const fs::path& dir, const std::string& prefix, const std::string& suffix = "") {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      ++n;
  }
  return n;
}

// SIGTERM in the middle of writing an MP4 (a turntable writes its temporary file for the
// whole clip, so the signal is sure to find one) leaves neither the clip nor its
// temporary file.
TEST_F(RenderStage, SigtermLeavesNoTemporaryFile) {
  const std::string cmd = "cd '" + dir.path().string() + "' && timeout -s TERM 1 '" DRAPE_EXE
                          "' turntable look/scene.toml --frames 2000 --size 320x240 -q -o spin.mp4 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 124);  // timeout's: the command was killed by the signal
  EXPECT_EQ(count_files(dir.path(), "spin.mp4"), 0);
}

// kill -9 of the render parent: its worker processes die with it (PR_SET_PDEATHSIG), so
// no PNG appears after it is gone (without it each worker finished the frame it had,
// 0.1-0.2 s later, and died of SIGPIPE reporting it).
TEST_F(RenderStage, RenderWorkersDieWithTheirParent) {
  test::write_scene(dir.path(), "long",
                    replace_once(replace_once(scene_text(), "duration_s = 0.25", "duration_s = 4.0"),
                                 "width_px = 160\nheight_px = 90", "width_px = 640\nheight_px = 360"));
  ASSERT_EQ(run_drape("simulate long/scene.toml -q", dir.path()).exit_code, 0);
  // the parent alone is killed (timeout would signal the whole process group)
  const std::string cmd = "cd '" + dir.path().string() + "' && { '" DRAPE_EXE
                          "' render long/scene.toml -q -j 2 > /dev/null 2>&1 & p=$!; sleep 1.5; kill -9 $p; wait $p; }";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 137) << "the render finished within 1.5 s: make it longer";
  const fs::path frames = dir.path() / "output/long/frames";
  ::usleep(20000);  // the signal reaches the workers
  const int after = count_files(frames, "", ".png");
  ::usleep(1500000);
  EXPECT_EQ(count_files(frames, "", ".png"), after);
  EXPECT_LT(after, 96);
  EXPECT_FALSE(fs::exists(frames / "render.json"));
}

// runs of red-dominant and blue-dominant pixels along row y (other pixels ignored)
int colour_runs(const render::Image& img, int y) {
  int runs = 0, last = 0;
  for (int x = 0; x < img.width; ++x) {
    const std::uint8_t* p = img.pixel(x, y);
    const int kind = p[0] > p[2] + 40 ? 1 : p[2] > p[0] + 40 ? 2 : 0;
    if (kind != 0 && kind != last) ++runs;
    if (kind != 0) last = kind;
  }
  return runs;
}

TEST_F(RenderStage, TextureRepeatsAtThePatternsRealScale) {
  // an image red on its left half, blue on its right: one repeat shows two bands
  render::Image stripes;
  stripes.width = 16;
  stripes.height = 4;
  stripes.rgba.resize(16 * 4 * 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 16; ++x) {
      std::uint8_t* p = &stripes.rgba[static_cast<size_t>((y * 16 + x) * 4)];
      p[0] = x < 8 ? 220 : 20;
      p[1] = 20;
      p[2] = x < 8 ? 20 : 220;
      p[3] = 255;
    }
  write_png_file(dir.path() / "stripes.png", stripes);
  // the sheet is 0.5 m wide: tiles of 0.25 m repeat twice across it, of 0.125 m four times
  for (const auto& [tile, runs] : {std::pair{"0.25", 4}, {"0.125", 8}}) {
    const test::CommandResult r =
        run_drape(std::string("still look/scene.toml --frame 1 --camera front --fit-garment --size 320x180 --texture stripes.png "
                              "--texture-tile-m ") + tile + " -o tex.png",
                  dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const render::Image img = render::read_png_file((dir.path() / "tex.png").string());
    EXPECT_EQ(colour_runs(img, 90), runs) << "tile " << tile;
  }
  const test::CommandResult r = run_drape("still look/scene.toml --texture nowhere.jpg -o t.png", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nowhere.jpg: cannot read the image"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "t.png"));
}

TEST_F(RenderStage, StudioBackdropIsSeamlessAndTheBodyCanBeHidden) {
  ASSERT_EQ(run_drape("still look/scene.toml --studio --size 320x180 -o studio.png", dir.path()).exit_code, 0);
  ASSERT_EQ(run_drape("still look/scene.toml --studio --hide-body --size 320x180 -o bare.png", dir.path()).exit_code, 0);
  const render::Image studio = render::read_png_file((dir.path() / "studio.png").string());
  const render::Image bare = render::read_png_file((dir.path() / "bare.png").string());
  // the backdrop (top corners) and the floor (bottom corners, away from the shadow) are
  // one grey: sRGB 0.86 = 219
  for (const auto& [x, y] : {std::pair{2, 2}, {317, 2}, {2, 177}})
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(int(studio.pixel(x, y)[c]), 219, 2) << x << "," << y;
  // hiding the sphere changes the picture, and only where the sphere was (its pixels are grey-blue)
  EXPECT_FALSE(render::compare_images(bare, studio, {}).pass());
  // the scene's [render] backdrop = "studio" is the same backdrop, also under an exposure
  // and the filmic curve (the floor's albedo through the curve's inverse)
  test::write_scene(dir.path(), "look", scene_text() + "backdrop = \"studio\"\nexposure_ev = 0.7\ntone_map = \"filmic\"\n");
  ASSERT_EQ(run_drape("simulate look/scene.toml -q", dir.path()).exit_code, 0);
  ASSERT_EQ(run_drape("still look/scene.toml --size 320x180 -o scene_studio.png", dir.path()).exit_code, 0);
  const render::Image own = render::read_png_file((dir.path() / "scene_studio.png").string());
  for (const auto& [x, y] : {std::pair{2, 2}, {317, 2}, {2, 177}})
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(int(own.pixel(x, y)[c]), 219, 2) << x << "," << y;
}

TEST(ToneMap, TheInverseUndoesTheCurve) {
  for (float y = 0; y < 0.995f; y += 0.01f) {
    const render::Vec3f x = render::inverse_tone_map(render::Vec3f::Constant(y));
    EXPECT_NEAR(render::tone_map(x).x(), y, 1e-5f) << y;
  }
}

// [render] frame_over = "last" (or --frame-over last) frames the settled cloth and the
// spheres: the last frame's cloth fills more of the picture than when the camera frames
// every frame's; the pictures' key records it, the cache's does not
TEST_F(RenderStage, FramingTheLastFrameShowsTheSettledClothLarger) {
  // the sheet unpinned: it falls 0.3 m onto the sphere, so the clip spans more than its end
  const std::string falling = replace_once(scene_text(), "[pins]\ncorners = [\"top_left\", \"top_right\"]\n", "");
  test::write_scene(dir.path(), "look", falling);
  ASSERT_EQ(run_drape("simulate look/scene.toml -q", dir.path()).exit_code, 0);
  auto cloth_pixels = [&](const std::string& extra) {
    const test::CommandResult r = run_drape("still look/scene.toml --size 320x180 --hide-body -o f.png" + extra, dir.path());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const render::Image img = render::read_png_file((dir.path() / "f.png").string());
    // the cloth is red-dominated (front) or the warm back colour; the floor and sky are grey
    int n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const auto* p = img.pixel(x, y);
        n += int(p[0]) > int(p[2]) + 30 ? 1 : 0;
      }
    return n;
  };
  const int clip = cloth_pixels(" --frame-over clip"), last = cloth_pixels(" --frame-over last");
  std::printf("cloth pixels: framed over the clip %d, on the last frame %d\n", clip, last);
  EXPECT_GT(last, clip + clip / 20);  // measured 9 % more: the three-quarter view is as wide as the sheet either way
  EXPECT_EQ(cloth_pixels(""), last);  // the default
  // the same from the scene file; the cache stays current, the frames are drawn again
  ASSERT_EQ(run_drape("run look/scene.toml -q", dir.path()).exit_code, 0);
  test::write_scene(dir.path(), "look", falling + "frame_over = \"clip\"\n");
  EXPECT_EQ(cloth_pixels(""), clip);
  test::CommandResult r = run_drape("run look/scene.toml", dir.path());
  EXPECT_NE(r.output.find("simulate look: up to date"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("render look: up to date"), std::string::npos) << r.output;
  r = run_drape("run look/scene.toml --frame-over last", dir.path());
  EXPECT_EQ(r.output.find("render look: up to date"), std::string::npos) << r.output;
  // a bad value is bad input
  EXPECT_EQ(run_drape("still look/scene.toml --frame-over whole -o f.png", dir.path()).exit_code, 2);
  test::write_scene(dir.path(), "look", falling + "frame_over = \"settled\"\n");
  r = run_drape("render look/scene.toml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("render.frame_over"), std::string::npos) << r.output;
}

TEST_F(RenderStage, TurntableIsOneTurnOfTheCameraAsAnMp4) {
  test::CommandResult r =
      run_drape("turntable look/scene.toml --frames 12 --fps 24 --size 160x90 -q -o turn.mp4", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const test::Probe p = test::probe(dir.path() / "turn.mp4");
  EXPECT_EQ(p.packets, 12);
  EXPECT_EQ(p.width, 160);
  EXPECT_NEAR(p.duration_s, 0.5, 1e-9);
  EXPECT_EQ(run_drape("turntable look/scene.toml --frames 12 --size 161x90 -o odd.mp4", dir.path()).exit_code, 2);
  EXPECT_EQ(run_drape("turntable look/scene.toml --frames 1 -o one.mp4", dir.path()).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.path() / "odd.mp4"));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().extension() == ".tmp", false) << e.path();
}

}  // namespace
}  // namespace drape
