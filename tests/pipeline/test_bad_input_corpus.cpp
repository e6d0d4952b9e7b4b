// The bad-input corpus (tests/corpus/bad_inputs.toml): scenes, patterns, outlines, body
// meshes, fabric presets, catalogue manifests, images and the command line, each case
// run through the drape executable, expecting its exit status (2: bad input) and a
// message that names the file and the key or flag. One test per case.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "tests/support/test_support.h"

namespace fs = std::filesystem;

namespace {

struct Edit {
  std::string file, from, to;
};

struct Case {
  std::string name, base, args, before;
  int exit = 2;
  std::vector<std::string> expect, folders;
  std::vector<Edit> replace;
  std::vector<std::pair<std::string, std::string>> append, write;
};

// (test names and failure messages show the case by its name)
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

const fs::path kCorpus = fs::path(DRAPE_SOURCE_DIR) / "tests" / "corpus" / "bad_inputs.toml";

std::vector<std::string> strings(const toml::node* n) {
  std::vector<std::string> out;
  if (const toml::array* a = n ? n->as_array() : nullptr)
    for (const toml::node& v : *a) out.push_back(v.value<std::string>().value_or(""));
  return out;
}

std::vector<Case> load_corpus() {
  std::vector<Case> cases;
  toml::table root;
  try {
    root = toml::parse_file(kCorpus.string());
  } catch (const toml::parse_error& e) {
    std::fprintf(stderr, "%s: %s\n", kCorpus.c_str(), std::string(e.description()).c_str());
    return cases;
  }
  const toml::array* all = root["case"].as_array();
  if (all == nullptr) return cases;
  for (const toml::node& n : *all) {
    const toml::table& t = *n.as_table();
    Case c;
    c.name = t["name"].value_or(std::string());
    c.base = t["base"].value_or(std::string());
    c.args = t["args"].value_or(std::string());
    c.before = t["before"].value_or(std::string());
    c.exit = static_cast<int>(t["exit"].value_or(std::int64_t(2)));
    c.expect = strings(t.get("expect"));
    c.folders = strings(t.get("folders"));
    if (const toml::array* r = t["replace"].as_array())
      for (const toml::node& e : *r) {
        const std::vector<std::string> v = strings(&e);
        if (v.size() == 3) c.replace.push_back({v[0], v[1], v[2]});
      }
    for (const auto& [key, out] : {std::pair{"append", &c.append}, {"write", &c.write}})
      if (const toml::array* r = t[key].as_array())
        for (const toml::node& e : *r) {
          const std::vector<std::string> v = strings(&e);
          if (v.size() == 2) out->emplace_back(v[0], v[1]);
        }
    cases.push_back(c);
  }
  return cases;
}

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// a closed tetrahedron under the small sheet, m
const char* kTetrahedron = "v 0 0.2 0\nv 0.3 0.2 0\nv 0 0.5 0\nv 0 0.2 0.3\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// the case's starting files: the small sheet (sheet/), the sheet on a mesh body (mesh/),
// the bundled A-line skirt with the fabric presets (skirt/, fabrics/), and a catalogue of
// that skirt in denim (cat/)
void write_base(const fs::path& dir, const std::string& base) {
  const fs::path src = fs::path(DRAPE_SOURCE_DIR) / "scenes";
  if (base == "sheet") write_file(dir / "sheet/scene.toml", drape::test::small_scene_text());
  if (base == "mesh") {
    write_file(dir / "mesh/scene.toml", drape::test::small_scene_text() +
                                            "\n[[colliders]]\ntype = \"mesh\"\nfile = \"body.obj\"\nunits = \"m\"\n");
    write_file(dir / "mesh/body.obj", kTetrahedron);
  }
  if (base == "skirt" || base == "catalogue") {
    fs::copy(src / "fabrics", dir / "fabrics");
    write_file(dir / "skirt/scene.toml", drape::test::read_text(src / "skirt_a_line/scene.toml"));
    write_file(dir / "skirt/pattern.toml", drape::test::read_text(src / "skirt_a_line/pattern.toml"));
  }
  if (base == "catalogue")
    write_file(dir / "cat/catalogue.toml",
               "width_px = 256\nheight_px = 256\n\n[[garments]]\nname = \"a-line\"\nscene = \"../skirt/scene.toml\"\n\n"
               "[[fabrics]]\nname = \"denim\"\nfile = \"../fabrics/denim.toml\"\ncolor_srgb = [0.20, 0.27, 0.45]\n\n"
               "[[views]]\nname = \"front\"\ncamera = \"front\"\n");
}

// drape `args` in `dir` (at most 60 s); its exit status and output
drape::test::CommandResult run_in(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && timeout -k 5 60 '" DRAPE_EXE "' " + args + " 2>&1";
  drape::test::CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitsWithItsStatusNamingTheFileAndKey) {
  const Case& c = GetParam();
  drape::test::TempDir dir;
  write_base(dir.path(), c.base);
  for (const Edit& e : c.replace) {
    const fs::path p = dir.path() / e.file;
    const std::string text = drape::test::read_text(p);
    const std::size_t at = text.find(e.from);
    ASSERT_NE(at, std::string::npos) << "the case edits '" << e.from << "', which is not in " << e.file;
    write_file(p, text.substr(0, at) + e.to + text.substr(at + e.from.size()));
  }
  for (const auto& [file, text] : c.append) write_file(dir.path() / file, drape::test::read_text(dir.path() / file) + text);
  for (const auto& [file, text] : c.write) write_file(dir.path() / file, text);
  for (const std::string& f : c.folders) fs::create_directories(dir.path() / f);
  if (!c.before.empty()) {
    ASSERT_EQ(run_in(dir.path(), c.before).exit_code, 0) << c.before;
  }
  const drape::test::CommandResult r = run_in(dir.path(), c.args);
  EXPECT_EQ(r.exit_code, c.exit) << "drape " << c.args << "\n" << r.output;
  for (const std::string& e : c.expect)
    EXPECT_NE(r.output.find(e), std::string::npos) << "'" << e << "' is not in the output of drape " << c.args << ":\n"
                                                   << r.output;
  // nothing half-written: no temporary survives
  for (const auto& f : fs::recursive_directory_iterator(dir.path()))
    EXPECT_NE(f.path().extension(), ".tmp") << f.path();
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(load_corpus()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

// The corpus is whole: at least 150 cases across every kind of input, names unique.
TEST(BadInputCorpus, CoversEveryKindOfInput) {
  const std::vector<Case> cases = load_corpus();
  EXPECT_GE(cases.size(), 150u);
  std::set<std::string> names, bases, commands;
  for (const Case& c : cases) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name << " twice";
    bases.insert(c.base);
    commands.insert(c.args.substr(0, c.args.find(' ')));
    EXPECT_FALSE(c.expect.empty()) << c.name << " expects nothing";
  }
  for (const char* b : {"sheet", "mesh", "skirt", "catalogue"}) EXPECT_TRUE(bases.count(b)) << b;
  for (const char* cmd : {"check", "simulate", "still", "catalogue", "compare", "render", "export", "study"})
    EXPECT_TRUE(commands.count(cmd)) << cmd;
}

}  // namespace
