// The bundled scenes: valid, and their physics where it has a known answer.
#include <gtest/gtest.h>

#include <functional>

#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

std::string scene_path(const std::string& name) {
  return std::string(DRAPE_SOURCE_DIR) + "/scenes/" + name + "/scene.toml";
}

TEST(BundledScenes, HangingSheetMatchesTheIssue) {
  const SceneDesc s = parse_scene_file(scene_path("hanging_sheet"));
  EXPECT_EQ(s.sheet.count_u, 40);
  EXPECT_EQ(s.sheet.count_v, 40);
  EXPECT_EQ(s.sheet.width_m, 1.0);
  EXPECT_EQ(s.sheet.height_m, 1.0);
  EXPECT_EQ(s.frame_count(), 96);
  EXPECT_TRUE(s.colliders.empty());
  const auto sim = build_simulation(s);
  // pinned at its two top corners
  EXPECT_EQ(sim->model().pinned[40 * 39], 1);
  EXPECT_EQ(sim->model().pinned[40 * 40 - 1], 1);
  EXPECT_LE(sim->step_s(), sim->stable_step_s());
}

TEST(BundledScenes, DropOnSphereEndsRestingOnItWithNothingInside) {
  SceneDesc s = parse_scene_file(scene_path("drape_sphere"));
  EXPECT_EQ(s.frame_count(), 96);
  ASSERT_EQ(s.colliders.size(), 2u);
  EXPECT_EQ(s.colliders[0].radius_m, 0.3);
  auto sim = build_simulation(s);
  const Vec3 c = s.colliders[0].center_m;
  const Real r = s.colliders[0].radius_m;
  sim->advance(s.frame_count() * s.steps_per_frame());
  const FrameMetrics m = sim->measure_and_check();
  const Matrix3X& x = sim->state().x_m;
  const Real closest = (x.colwise() - c).colwise().norm().minCoeff();
  EXPECT_GE(closest, r);
  EXPECT_GE(x.row(1).minCoeff(), 0.0);
  // settled after 4 s, the sheet's middle on the sphere's top
  EXPECT_LT(m.max_speed_m_s, 0.05);
  EXPECT_NEAR(closest, r + s.colliders[0].offset_m, 1e-4);
  EXPECT_GT(x.row(1).maxCoeff(), c.y() + r);
  EXPECT_GT(m.contacts, 100);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// the scene at (n - 1) = 2^k intervals, simulated for `seconds`; returns final positions
Matrix3X run_at(const std::string& name, Index n, Real seconds,
                const std::function<void(SceneDesc&)>& edit) {
  SceneDesc s = parse_scene_file(scene_path(name));
  edit(s);
  const Index n0 = s.sheet.count_u;
  std::vector<std::pair<Index, Index>> pins;
  for (const auto& [u, v] : s.sheet.pins) pins.push_back({u == 0 ? 0 : n - 1, v == 0 ? 0 : n - 1});
  s.sheet.pins = pins;
  s.step_s *= Real(n0 - 1) / Real(n - 1);
  s.sheet.count_u = s.sheet.count_v = n;
  s.duration_s = seconds;
  auto sim = build_simulation(s);
  sim->advance(static_cast<std::int64_t>(std::llround(seconds * s.frame_rate_hz)) * s.steps_per_frame());
  return sim->state().x_m;
}

// The hanging sheet's cloth hung straight down in its own plane, at 17 x 17 and 33 x 33
// particles (spacings h and h/2): the stretch and shear constants are membrane
// stiffnesses (N/m), independent of the spacing, and the masses follow the represented
// area, so the in-plane hang agrees. Out of plane (the bundled scene's swing, the drape
// over the sphere) the two spacings do not agree yet: linear bend springs cannot be
// calibrated to a bending rigidity, which the fabric issue replaces.
TEST(Resolution, HangingSheetAgreesAtTwoSpacings) {
  const Index nc = 17, nf = 33;
  const auto in_plane = [](SceneDesc& s) {
    s.sheet.rotation.setIdentity();
    s.sheet.center_m = Vec3(0, 1.5, 0);
  };
  const Matrix3X xc = run_at("hanging_sheet", nc, 2.0, in_plane);
  const Matrix3X xf = run_at("hanging_sheet", nf, 2.0, in_plane);
  Real max_d = 0;
  for (Index v = 0; v < nc; ++v)
    for (Index u = 0; u < nc; ++u)
      max_d = std::max(max_d, (xc.col(u + nc * v) - xf.col(2 * u + nf * 2 * v)).norm());
  EXPECT_LT(max_d, 1e-3);
  // the bottom edge has dropped 2.2 mm under the weight; both spacings agree within 10 %
  const Real drop_c = 1.0 - xc.row(1).minCoeff(), drop_f = 1.0 - xf.row(1).minCoeff();
  EXPECT_GT(drop_c, 1e-3);
  EXPECT_NEAR(drop_f / drop_c, 1.0, 0.1);
}

}  // namespace
}  // namespace drape
