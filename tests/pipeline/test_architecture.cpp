// The repository's own rules, checked on its files: the include layers of
// docs/architecture.md, every source folder described there, and no file that tells
// the project's history instead of saying what is true now.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
const fs::path kRoot = DRAPE_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// the folder a source file belongs to, relative to the root ("sim/core"), or its
// top folder for files directly in it ("sim")
std::string folder_of(const fs::path& file) {
  const fs::path rel = fs::relative(file, kRoot);
  auto it = rel.begin();
  std::string top = it->string();
  ++it;
  if (std::next(it) == rel.end()) return top;  // sim/simulator.h
  return top + "/" + it->string();
}

std::vector<fs::path> sources_under(const std::string& top) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(kRoot / top)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".h" || ext == ".cpp")) out.push_back(e.path());
  }
  return out;
}

// the project's includes of a file ("sim/core/types.h")
std::vector<std::string> includes_of(const fs::path& file) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<std::string> out;
  std::istringstream in(read(file));
  std::string line;
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, include)) out.push_back(m[1]);
  return out;
}

// the layer of a folder inside sim/ and render/ (docs/architecture.md): a file may include
// folders of its own layer or a lower one
int layer(const std::string& folder) {
  static const std::map<std::string, int> layers = {
      {"sim/core", 1},        {"sim/fabric", 2},      {"sim/linalg", 2},       {"sim/forces", 3},
      {"sim/constraints", 3}, {"sim/pattern", 3},     {"sim/builder", 4},      {"sim/collision", 5},
      {"sim/mesh", 5},        {"sim/integrators", 6}, {"sim", 7},     {"sim/assembly", 8},
      {"render/image", 1},    {"render/scene", 2},    {"render/video", 2},     {"render/gl", 3}};
  const auto it = layers.find(folder);
  return it == layers.end() ? -1 : it->second;
}

TEST(Architecture, EverySourceFolderIsDescribedInTheArchitectureDocument) {
  const std::string doc = read(kRoot / "docs/architecture.md");
  ASSERT_FALSE(doc.empty());
  int folders = 0;
  for (const char* top : {"sim", "render", "pipeline"})
    for (const auto& e : fs::directory_iterator(kRoot / top))
      if (e.is_directory()) {
        const std::string name = std::string("`") + top + "/" + e.path().filename().string() + "/`";
        EXPECT_NE(doc.find(name), std::string::npos) << name << " is not described in docs/architecture.md";
        ++folders;
      }
  EXPECT_GE(folders, 15);  // the walk saw the tree: 11 folders in sim/, 4 in render/, 6 in pipeline/
}

// why `from` (a folder of sim/ or render/) may not include `inc` ("" when it may)
std::string include_violation(const std::string& from, const std::string& inc) {
  const std::string top = from.substr(0, from.find('/'));
  const std::string inc_top = inc.substr(0, inc.find('/'));
  if (inc_top != "sim" && inc_top != "render" && inc_top != "pipeline") return "";  // a library's header
  if (inc_top != top) return top + "/ includes only " + top + "/";
  const std::string to = folder_of(kRoot / inc);
  if (layer(to) > layer(from))
    return from + " (layer " + std::to_string(layer(from)) + ") may not include " + to + " (layer " +
           std::to_string(layer(to)) + ")";
  return "";
}

TEST(Architecture, SimAndRenderIncludeOnlyTheirOwnLowerOrEqualLayers) {
  int checked = 0;
  for (const char* top : {"sim", "render"})
    for (const fs::path& file : sources_under(top)) {
      const std::string from = folder_of(file);
      ASSERT_GE(layer(from), 0) << from << " has no layer in this test (docs/architecture.md lists them)";
      for (const std::string& inc : includes_of(file)) {
        EXPECT_EQ(include_violation(from, inc), "") << fs::relative(file, kRoot) << " includes " << inc;
        ++checked;
      }
    }
  EXPECT_GT(checked, 100);  // the walk read the sources (about 180 project includes)
}

TEST(Architecture, TheLayeringCheckTellsAllowedIncludesFromWrongWayOnes) {
  EXPECT_EQ(include_violation("sim/collision", "sim/builder/cloth_builder.h"), "");
  EXPECT_EQ(include_violation("sim/mesh", "sim/collision/triangle_mesh.h"), "");  // the same layer
  EXPECT_EQ(include_violation("sim", "sim/integrators/implicit.h"), "");
  EXPECT_EQ(include_violation("render/gl", "render/scene/draw_list.h"), "");
  EXPECT_NE(include_violation("sim/core", "sim/integrators/implicit.h"), "");
  EXPECT_NE(include_violation("sim/linalg", "sim/forces/force.h"), "");
  EXPECT_NE(include_violation("sim/forces", "render/image/image.h"), "");
  EXPECT_NE(include_violation("render/image", "render/scene/draw_list.h"), "");
  EXPECT_NE(include_violation("render/scene", "pipeline/cache/obj_cache.h"), "");
}

// the project's own text files (not build trees, results, generated seeds or images)
std::vector<fs::path> text_files() {
  std::vector<fs::path> out;
  for (const char* top : {"README.md", "CMakeLists.txt", ".ci", "docs", "sim", "render", "pipeline", "scenes", "tests"}) {
    const fs::path p = kRoot / top;
    if (fs::is_regular_file(p)) {
      out.push_back(p);
      continue;
    }
    if (!fs::is_directory(p)) continue;
    for (auto it = fs::recursive_directory_iterator(p); it != fs::recursive_directory_iterator(); ++it) {
      if (it->is_directory() && (it->path().filename() == "seeds" || it->path().filename() == "golden")) {
        it.disable_recursion_pending();
        continue;
      }
      const std::string ext = it->path().extension().string();
      const std::string name = it->path().filename().string();
      if (it->is_regular_file() &&
          (ext == ".h" || ext == ".cpp" || ext == ".md" || ext == ".toml" || ext == ".sh" || ext == ".py" ||
           name == "CMakeLists.txt" || name == "run"))
        out.push_back(it->path());
    }
  }
  return out;
}

// words that date a statement by past work or tell its history
const std::regex& narration() {
  static const std::regex words(
      "\\bsess" "ions?\\b|\\biss" "ue [0-9]|\\bprevious" "ly\\b|\\bformer" "ly\\b|\\bused to (be|take|give|run|cost)\\b|"
      "\\bthe old (automatic|default|rule|code|choice|version|cells)\\b|\\b(came|went) in\\b|"
      "\\bbefore (the|this) (change|fix|rewrite|refactoring)\\b|\\b(fast|slow) hour\\b",
      std::regex::icase);
  return words;
}

TEST(Repository, NoFileTellsThePastInsteadOfWhatIsTrueNow) {
  const fs::path self = fs::path(__FILE__).filename();
  int files = 0;
  for (const fs::path& file : text_files()) {
    if (file.filename() == self) continue;
    ++files;
    std::istringstream in(read(file));
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      std::smatch m;
      if (std::regex_search(line, m, narration()))
        ADD_FAILURE() << fs::relative(file, kRoot).string() << ":" << n << ": '" << m[0]
                      << "' tells history (it belongs in git log): " << line;
    }
  }
  EXPECT_GT(files, 150);  // the walk read the tree (about 230 text files)
}

TEST(Repository, TheNarrationCheckFindsWhatItLooksFor) {
  for (const char* told : {"as measured in sess" "ion 12", "since iss" "ue 7 landed", "it was previous" "ly slower",
                           "in a slow hour", "(the old automatic cells)"})
    EXPECT_TRUE(std::regex_search(std::string(told), narration())) << told;
  for (const char* fine : {"stage 1 pulls the seams", "assimp issue #4686", "no longer coarsens", "before the step"})
    EXPECT_FALSE(std::regex_search(std::string(fine), narration())) << fine;
}

}  // namespace
