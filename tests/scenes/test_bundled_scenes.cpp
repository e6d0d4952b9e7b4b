// The bundled scenes: valid, and their physics where it has a known answer.
#include <gtest/gtest.h>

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
