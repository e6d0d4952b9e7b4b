#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace drape::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  const std::string name = "drape_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd());
  path_ = fs::temp_directory_path() / name;
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

fs::path write_scene(const fs::path& dir, const std::string& scene, const std::string& text) {
  const fs::path folder = dir / scene;
  fs::create_directories(folder);
  const fs::path file = folder / "scene.toml";
  std::ofstream(file) << text;
  return file;
}

CommandResult run_drape(const std::string& args, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && '" DRAPE_EXE "' " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string small_scene_text() {
  return R"([cloth]
width_m = 0.5
height_m = 0.4
particles_weft = 6
particles_warp = 5
center_m = [0.0, 1.0, 0.0]

[fabric]
density_kg_m2 = 0.15
tensile_weft_N_per_m = 1000.0
tensile_warp_N_per_m = 1200.0
shear_N_per_m = 100.0
bending_N_m = 1.0e-5
damping_N_s_per_m = 0.01

[pins]
corners = ["top_left", "top_right"]

[forces]
gravity_m_s2 = [0.0, -9.81, 0.0]

[simulation]
integrator = "leapfrog"
step_s = 2.0e-4
duration_s = 0.25
frame_rate_hz = 24.0
)";
}

fs::path a_line_skirt_with_dxf_front(const fs::path& dir) {
  const fs::path d = dir / "skirt";
  fs::create_directories(d);
  if (!fs::exists(dir / "fabrics")) fs::copy(fs::path(DRAPE_SOURCE_DIR) / "scenes" / "fabrics", dir / "fabrics");
  const fs::path src = fs::path(DRAPE_SOURCE_DIR) / "scenes" / "skirt_a_line";
  std::ofstream(d / "scene.toml") << read_text(src / "scene.toml");
  std::ofstream(d / "pattern.toml") << read_text(src / "pattern.toml");
  // the front trapezoid of the pattern, 800 x 550 mm
  std::ofstream(d / "front.dxf")
      << "0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n8\n0\n90\n4\n70\n1\n10\n0\n20\n0\n10\n800\n20\n0\n10\n585\n20\n550\n"
         "10\n215\n20\n550\n0\nENDSEC\n0\nEOF\n";
  return d;
}

std::string replace_once(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the scene text";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

}  // namespace drape::test
