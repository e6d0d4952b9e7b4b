// OBJ cache frames: exact round trip at the printed precision, atomic replacement.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <limits>
#include <random>
#include <thread>

#include "pipeline/cache/obj_cache.h"
#include "pipeline/io/atomic_file.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

// x printed with `digits` significant digits, as the cache writer prints it
std::string printed(Real x, int digits) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}

// exact to the printed precision: the value read back prints to the same digits, and lies
// within 4 ulp of the correctly rounded value of those digits (tinyobjloader's parser is
// not correctly rounded, so bit equality with strtod is not guaranteed)
void expect_same_digits(Real read, Real original, int digits) {
  EXPECT_EQ(printed(read, digits), printed(original, digits));
  const Real nearest = std::strtod(printed(original, digits).c_str(), nullptr);
  EXPECT_LE(std::abs(read - nearest), 4 * std::numeric_limits<Real>::epsilon() * std::abs(nearest));
}

MeshFrame random_frame(Index nu, Index nv, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-2, 2);
  MeshFrame f;
  const Index n = nu * nv;
  f.positions_m.resize(3, n);
  f.uv_m.resize(2, n);
  for (Index p = 0; p < n; ++p) {
    f.positions_m.col(p) = Vec3(u(rng), u(rng), u(rng)) * std::pow(10.0, (p % 7) - 3);
    f.uv_m.col(p) << (p % nu) * 0.0137, (p / nu) * 0.0291;
  }
  f.triangles.resize(3, 2 * (nu - 1) * (nv - 1));
  Index t = 0;
  for (Index b = 0; b + 1 < nv; ++b)
    for (Index a = 0; a + 1 < nu; ++a) {
      const Index p = a + nu * b;
      f.triangles.col(t++) << p, p + 1, p + 1 + nu;
      f.triangles.col(t++) << p, p + 1 + nu, p + nu;
    }
  f.normals = vertex_normals(f.positions_m, f.triangles);
  return f;
}

TEST(ObjCache, RoundTripIsExactToThePrintedPrecision) {
  test::TempDir dir;
  const MeshFrame f = random_frame(9, 7, 5);
  const fs::path path = dir.path() / "frame_0001.obj";
  write_obj_frame(path, f, "round trip");
  const MeshFrame g = read_obj_frame(path);
  ASSERT_EQ(g.positions_m.cols(), f.positions_m.cols());
  ASSERT_EQ(g.normals.cols(), f.normals.cols());
  ASSERT_EQ(g.uv_m.cols(), f.uv_m.cols());
  ASSERT_EQ(g.triangles.cols(), f.triangles.cols());
  EXPECT_EQ(g.triangles, f.triangles);
  for (Index p = 0; p < f.positions_m.cols(); ++p) {
    for (int c = 0; c < 3; ++c) {
      expect_same_digits(g.positions_m(c, p), f.positions_m(c, p), 9);
      EXPECT_LE(std::abs(g.positions_m(c, p) - f.positions_m(c, p)), 5e-9 * std::abs(f.positions_m(c, p)));
      expect_same_digits(g.normals(c, p), f.normals(c, p), 6);
    }
    for (int c = 0; c < 2; ++c) expect_same_digits(g.uv_m(c, p), f.uv_m(c, p), 9);
  }
}

// a garment's seams: named polylines after the faces, each name a `g` group of `l` lines,
// read back by name and vertex; two groups in a row stay two (tinyobjloader 2.0.0~rc10 merged
// them, checked); a one-vertex line is not written
TEST(ObjCache, NamedPolylinesRoundTripAsGroupsOfLines) {
  test::TempDir dir;
  MeshFrame f = random_frame(5, 4, 3);
  f.groups = {{"front", 0}, {"back", 12}};
  f.lines = {{"left_seam", {{0, 5, 10, 15}, {4, 9, 14, 19}}}, {"right_seam", {{1, 2}, {7}}}};
  const fs::path path = dir.path() / "frame_0001.obj";
  write_obj_frame(path, f, "lines");
  const std::string text = test::read_text(path);
  EXPECT_NE(text.find("\ng left_seam\nl 1 6 11 16\nl 5 10 15 20\ng right_seam\nl 2 3\n"), std::string::npos) << text;
  const MeshFrame g = read_obj_frame(path);
  EXPECT_EQ(g.triangles, f.triangles);
  ASSERT_EQ(g.groups.size(), 2u);
  EXPECT_EQ(g.groups[1], f.groups[1]);
  ASSERT_EQ(g.lines.size(), 2u);
  EXPECT_EQ(g.lines[0].name, "left_seam");
  EXPECT_EQ(g.lines[0].polylines, f.lines[0].polylines);
  EXPECT_EQ(g.lines[1].name, "right_seam");
  EXPECT_EQ(g.lines[1].polylines, (std::vector<std::vector<Index>>{{1, 2}}));
}

TEST(ObjCache, VertexNormalsOfAFlatSheetPointAlongItsNormal) {
  MeshFrame f = random_frame(4, 3, 1);
  for (Index p = 0; p < f.positions_m.cols(); ++p)
    f.positions_m.col(p) = Vec3(0.1 * (p % 4), 0, -0.1 * (p / 4));  // in the x-z plane
  const Matrix3X n = vertex_normals(f.positions_m, f.triangles);
  for (Index p = 0; p < n.cols(); ++p) EXPECT_NEAR((n.col(p) - Vec3::UnitY()).norm(), 0, 1e-12);
}

TEST(ObjCache, ReaderNamesTheFileOnBadInput) {
  test::TempDir dir;
  const fs::path missing = dir.path() / "nope.obj";
  try {
    read_obj_frame(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.obj"), std::string::npos);
  }
  const fs::path quad = dir.path() / "quad.obj";
  write_file_atomic(quad, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_THROW(read_obj_frame(quad), std::runtime_error);
  const fs::path mixed = dir.path() / "mixed.obj";
  write_file_atomic(mixed, "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/2 2/3 3/1\n");
  EXPECT_THROW(read_obj_frame(mixed), std::runtime_error);
  // the reader's message names the file and the line
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& message) {
    const fs::path path = dir.path() / name;
    write_file_atomic(path, text);
    try {
      read_obj_frame(path);
      ADD_FAILURE() << name << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(name + message), std::string::npos) << e.what();
    }
  };
  // a line naming a vertex the file does not have, and a line of one vertex
  expect_error("far.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\ng seam\nl 1 4\n", ":6: line names vertex 4 of 3");
  expect_error("dot.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\ng seam\nl 2\n", ":6: a line needs 2 vertices");
  // tinyobjloader alone would read "nan" as 0
  expect_error("nan.obj", "# banana\nv 0 0 0\nv 1 nan 0\nv 1 1 0\nf 1 2 3\n", ":3: cache frame has NaN");
}

TEST(AtomicFile, FailedWriteLeavesNothing) {
  test::TempDir dir;
  const fs::path target = dir.path() / "no_such_dir" / "frame.obj";
  EXPECT_THROW(write_file_atomic(target, "v 0 0 0\n"), std::runtime_error);
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(AtomicFile, ReadersAndKilledWritersNeverSeeAPartialFile) {
  // a child rewrites one file in a loop, alternating two contents of different sizes;
  // the parent watches the file's size meanwhile and then kills the child at a random
  // moment: only the two complete sizes may ever be seen (a plain open-and-write shows
  // a truncated file for most of every write)
  test::TempDir dir;
  const std::string a(6 << 20, 'a'), b((9 << 20) + 17, 'b');
  const fs::path path = dir.path() / "frame_0001.obj";
  write_file_atomic(path, a);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 3; ++trial) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (;;) {
        write_file_atomic(path, b);
        write_file_atomic(path, a);
      }
    }
    const auto stop = std::chrono::steady_clock::now() + std::chrono::milliseconds(150 + rng() % 150);
    long polls = 0, bad = 0;
    while (std::chrono::steady_clock::now() < stop) {
      std::error_code ec;
      const auto size = fs::file_size(path, ec);
      ++polls;
      bad += ec || (size != a.size() && size != b.size());
    }
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    EXPECT_EQ(bad, 0) << "trial " << trial << ": " << bad << " of " << polls << " looks saw a partial file";
    const std::string on_disk = test::read_text(path);
    EXPECT_TRUE(on_disk == a || on_disk == b) << "trial " << trial << ": size " << on_disk.size();
  }
  // a killed writer leaves only its temporary, which the next run sweeps up
  remove_stale_temporaries(dir.path());
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path(), path);
}

}  // namespace
}  // namespace drape
