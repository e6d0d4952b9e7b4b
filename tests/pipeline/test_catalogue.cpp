// drape catalogue: garments x fabrics x views from a manifest, resumable, failure-isolated.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "pipeline/jobs/catalogue.h"
#include "render/image/compare.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;
using test::run_drape;

// two small garments (a hanging sheet, the same over a sphere), two fabrics, two views
struct SmallCatalogue {
  test::TempDir dir;
  fs::path manifest;
  fs::path out() const { return dir.path() / "out"; }
  explicit SmallCatalogue(const std::string& extra_garment = "") {
    test::write_scene(dir.path(), "sheet", test::small_scene_text());
    test::write_scene(dir.path(), "ball",
                      test::small_scene_text() + "\n[[colliders]]\ntype = \"sphere\"\ncenter_m = [0.0, 0.55, 0.0]\nradius_m = 0.15\n");
    std::ofstream(dir.path() / "light.toml") << "[fabric]\ndensity_kg_m2 = 0.1\ntensile_N_per_m = 800.0\n"
                                                "shear_N_per_m = 50.0\nbending_N_m = 5.0e-6\n";
    std::ofstream(dir.path() / "heavy.toml") << "[fabric]\ndensity_kg_m2 = 0.3\ntensile_N_per_m = 1500.0\n"
                                                "shear_N_per_m = 80.0\nbending_N_m = 2.0e-5\n";
    manifest = dir.path() / "catalogue.toml";
    std::ofstream(manifest) << "output = \"out\"\nwidth_px = 64\nheight_px = 48\n"
                               "[[garments]]\nname = \"sheet\"\nscene = \"sheet/scene.toml\"\n"
                               "[[garments]]\nname = \"ball\"\nscene = \"ball/scene.toml\"\n" << extra_garment <<
                               "[[fabrics]]\nname = \"light\"\nfile = \"light.toml\"\n"
                               "[[fabrics]]\nname = \"heavy\"\nfile = \"heavy.toml\"\ncolor_srgb = [0.2, 0.3, 0.6]\n"
                               "[[views]]\nname = \"front\"\ncamera = \"front\"\n"
                               "[[views]]\nname = \"back\"\ncamera = \"back\"\nwidth_px = 32\nheight_px = 32\n";
  }
  test::CommandResult run(const std::string& args = "") const {
    return run_drape("catalogue catalogue.toml -j 2 " + args, dir.path());
  }
  nlohmann::json index() const { return nlohmann::json::parse(test::read_text(out() / "index.json")); }
};

const std::vector<std::string> kJobs = {"sheet__light__base", "sheet__heavy__base", "ball__light__base", "ball__heavy__base"};

TEST(Catalogue, RunsEveryJobWritesTheImagesAndTheIndexAndASecondRunDoesNoWork) {
  SmallCatalogue c;
  test::CommandResult r = c.run();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 jobs run, 0 already done, 0 failed"), std::string::npos) << r.output;
  for (const std::string& job : kJobs)
    for (const std::string view : {"front", "back"}) {
      const fs::path img = c.out() / "images" / (job + "__" + view + ".png");
      ASSERT_TRUE(fs::exists(img)) << img;
      const render::Image i = render::read_png_file(img.string());
      EXPECT_EQ(i.width, view == std::string("front") ? 64 : 32) << img;
      EXPECT_TRUE(fs::exists(c.out() / "thumbs" / (job + "__" + view + ".png")));
    }
  const nlohmann::json index = c.index();
  ASSERT_EQ(index["images"].size(), 8u);
  ASSERT_EQ(index["jobs"].size(), 4u);
  for (const auto& j : index["jobs"]) EXPECT_EQ(j["status"], "done") << j;
  const auto& first = index["images"][0];
  EXPECT_EQ(first["garment"], "sheet");
  EXPECT_EQ(first["fabric"], "light");
  EXPECT_EQ(first["view"], "front");
  EXPECT_EQ(first["camera"], "front");
  EXPECT_EQ(first["width_px"], 64);
  const std::string html = test::read_text(c.out() / "index.html");
  size_t imgs = 0;
  for (size_t at = html.find("<img"); at != std::string::npos; at = html.find("<img", at + 1)) ++imgs;
  EXPECT_EQ(imgs, 8u);
  // the fabrics differ in the pictures: heavy is blue and sags more
  EXPECT_FALSE(render::compare_images(render::read_png_file((c.out() / "images/sheet__light__base__front.png").string()),
                                      render::read_png_file((c.out() / "images/sheet__heavy__base__front.png").string()), {})
                   .pass());
  // again: nothing to do, the images untouched
  const auto stamp = fs::last_write_time(c.out() / "images/ball__heavy__base__back.png");
  r = c.run();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 jobs run, 4 already done"), std::string::npos) << r.output;
  EXPECT_EQ(fs::last_write_time(c.out() / "images/ball__heavy__base__back.png"), stamp);
}

TEST(Catalogue, AnInterruptedJobIsRedoneAndOnlyIt) {
  SmallCatalogue c;
  ASSERT_EQ(c.run().exit_code, 0);
  // as if killed after its simulation and one picture: no stamp, an image missing
  fs::remove(c.out() / "jobs/ball__light__base/done.json");
  fs::remove(c.out() / "images/ball__light__base__back.png");
  // and a finished job whose image went missing later is redone too
  fs::remove(c.out() / "thumbs/sheet__heavy__base__front.png");
  const test::CommandResult r = c.run();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 jobs run, 2 already done"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(c.out() / "images/ball__light__base__back.png"));
  EXPECT_TRUE(fs::exists(c.out() / "thumbs/sheet__heavy__base__front.png"));
  // a changed fabric file changes those jobs' hash: they run again
  std::ofstream(c.dir.path() / "light.toml", std::ios::app) << "damping_N_s_per_m = 0.01\n";
  const test::CommandResult again = c.run();
  EXPECT_NE(again.output.find("2 jobs run, 2 already done"), std::string::npos) << again.output;
}

TEST(Catalogue, AFailingJobDoesNotStopTheOthersAndIsReportedWithItsError) {
  // a garment that diverges in either fabric: a step of 40 ms, 40 times its stable step
  SmallCatalogue c("[[garments]]\nname = \"stiff\"\nscene = \"stiff/scene.toml\"\n");
  test::write_scene(c.dir.path(), "stiff", test::replace_once(test::small_scene_text(), "step_s = 2.0e-4", "step_s = 0.04"));
  const test::CommandResult r = c.run();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("4 jobs run, 0 already done, 2 failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("job stiff__light__base failed: the simulation of"), std::string::npos) << r.output;
  const nlohmann::json index = c.index();
  int failed = 0;
  for (const auto& j : index["jobs"]) {
    if (j["garment"] == "stiff") {
      EXPECT_EQ(j["status"], "failed") << j;
      EXPECT_NE(j["error"].get<std::string>().find("exit status 3"), std::string::npos) << j;
      ++failed;
    } else {
      EXPECT_EQ(j["status"], "done") << j;
    }
  }
  EXPECT_EQ(failed, 2);
  EXPECT_EQ(index["images"].size(), 8u);
  EXPECT_NE(test::read_text(c.out() / "index.html").find("Failed jobs"), std::string::npos);
}

TEST(Catalogue, JobsCanBeListedAndRunOneAtATimeForAClusterScheduler) {
  SmallCatalogue c;
  test::CommandResult r = c.run("--list-jobs");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string& job : kJobs) EXPECT_NE(r.output.find(job + "\n"), std::string::npos) << r.output;
  r = c.run("--job ball__heavy__base -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(c.out() / "images/ball__heavy__base__front.png"));
  EXPECT_FALSE(fs::exists(c.out() / "images/sheet__light__base__front.png"));
  EXPECT_FALSE(fs::exists(c.out() / "index.json"));
  r = c.run("--index-only");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(c.index()["images"].size(), 2u);
  EXPECT_EQ(c.run("--job nobody").exit_code, 2);
}

TEST(Catalogue, ManifestErrorsNameTheFileAndTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[[garments]]\nname = \"a\"\nscene = \"none/scene.toml\"\n", "garments[0].scene: no such file"},
      {"colour = 1\n", "colour: unknown key"},
      {"[[garments]]\nname = \"a b\"\nscene = \"sheet/scene.toml\"\n", "garments[0].name"},
      {"[[garments]]\nname = \"a\"\nscene = \"sheet/scene.toml\"\n[[garments]]\nname = \"a\"\nscene = \"sheet/scene.toml\"\n",
       "listed twice"},
      {"[[garments]]\nname = \"a\"\nscene = \"sheet/scene.toml\"\n[[fabrics]]\nname = \"f\"\n[[views]]\nname = \"v\"\n"
       "camera = \"top\"\n",
       "views[0].camera"},
      {"[[garments]]\nname = \"a\"\nscene = \"sheet/scene.toml\"\n[[fabrics]]\nname = \"f\"\n", "lists no [[views]]"},
      // a view's size within the documented 16..4096 (1 was accepted)
      {"[[garments]]\nname = \"a\"\nscene = \"sheet/scene.toml\"\n[[fabrics]]\nname = \"f\"\n[[views]]\nname = \"v\"\n"
       "width_px = 1\n",
       "views[0].width_px: expected an integer from 16 to 4096, got 1"},
  };
  for (const auto& [text, want] : cases) {
    test::TempDir dir;
    test::write_scene(dir.path(), "sheet", test::small_scene_text());
    std::ofstream(dir.path() / "m.toml") << text;
    const test::CommandResult r = run_drape("catalogue m.toml", dir.path());
    EXPECT_EQ(r.exit_code, 2) << text << r.output;
    EXPECT_NE(r.output.find("m.toml"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
  }
}

}  // namespace
}  // namespace drape
