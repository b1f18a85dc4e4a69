#include <codex/cem/geometric_scorer.hpp>

#include <gtest/gtest.h>

namespace {

codex::GeometricTask spray_task() {
  codex::GeometricTask task;
  task.frame = {codex::Vector3(0.0, 0.0, 0.1),
                codex::Vector3::UnitX()};  // nozzle on top, spraying +x
  task.p_tgt_world = codex::Vector3(0.6, 0.0, 0.25);
  task.T_world_object_start =
      codex::make_pose<double>(codex::Matrix3::Identity(), codex::Vector3(0.3, 0.2, 0.0));
  task.table_height_m = 0.0;
  for (double x : {-0.03, 0.03})
    for (double y : {-0.03, 0.03})
      for (double z : {0.0, 0.12}) task.hull_points_object.push_back(codex::Vector3(x, y, z));
  codex::SceneBox plant;
  plant.T_frame_box.translation() = codex::Vector3(0.6, 0.0, 0.1);
  plant.half_extents_m = codex::Vector3(0.05, 0.05, 0.1);
  task.scene_boxes.push_back(plant);
  return task;
}

TEST(GeometricScorer, AimedPoseBeatsAPoseAimedAwayTermByTerm) {
  codex::GeometricTaskScorer scorer(spray_task());
  const codex::Pose aimed =
      codex::anchor_init(scorer.task().T_world_object_start, scorer.task().frame,
                         scorer.task().p_tgt_world, {0.15, 0.0});
  codex::Pose away = aimed;
  const codex::Vector3 aim = aimed.linear() * scorer.task().frame.d_fnc_object;
  away.linear() =
      Eigen::AngleAxisd(M_PI, codex::any_orthogonal(aim)).toRotationMatrix() * aimed.linear();
  away.translation() = aimed * scorer.task().frame.p_fnc_object;  // keep the nozzle where it was
  away.translation() -= away.linear() * scorer.task().frame.p_fnc_object;
  const auto good = scorer.terms(aimed), bad = scorer.terms(away);
  EXPECT_NEAR(good.aim_rad, 0.0, 1e-9);
  EXPECT_GT(bad.aim_rad, 3.0);
  EXPECT_EQ(good.standoff_m, 0.0);  // 0.15 m is inside the band
  EXPECT_EQ(bad.standoff_m, 0.0);   // same nozzle position
  EXPECT_GT(good.score, bad.score);
}

TEST(GeometricScorer, EachTermMovesTheRightWay) {
  codex::GeometricTaskScorer scorer(spray_task());
  const auto& task = scorer.task();
  const codex::Pose aimed =
      codex::anchor_init(task.T_world_object_start, task.frame, task.p_tgt_world, {0.15, 0.0});
  const auto base = scorer.terms(aimed);
  // Too close to the target: standoff cost, and clearance from the plant.
  const codex::Pose close =
      codex::anchor_init(task.T_world_object_start, task.frame, task.p_tgt_world, {0.03, 0.0});
  const auto c = scorer.terms(close);
  EXPECT_GT(c.standoff_m, 0.05);
  EXPECT_GT(c.clearance_m, 0.0);
  EXPECT_LT(c.score, base.score);
  // Sunk into the table.
  codex::Pose low = aimed;
  low.translation().z() -= 0.3;
  const auto l = scorer.terms(low);
  EXPECT_GT(l.height_m, 0.0);
  EXPECT_LT(l.score, base.score);
  // The start pose has no displacement; moving it adds some.
  EXPECT_EQ(scorer.terms(task.T_world_object_start).displacement_m, 0.0);
  EXPECT_GT(base.displacement_m, 0.0);
}

TEST(GeometricScorer, ScoresBatchesAndFailsNonFinitePoses) {
  codex::GeometricTaskScorer scorer(spray_task());
  std::vector<codex::Pose> batch(2, scorer.task().T_world_object_start);
  batch[1].translation().x() = std::nan("");
  const auto scores = scorer.score(batch);
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_TRUE(scores[0].ok());
  EXPECT_FALSE(scores[1].ok());
  EXPECT_TRUE(scorer.concurrent());
}

TEST(GeometricScorer, BoxSignedDistance) {
  codex::SceneBox box;
  box.half_extents_m = codex::Vector3(1, 2, 3);
  EXPECT_NEAR(codex::signed_distance_to_box(box, codex::Vector3(0, 0, 0)), -1.0, 1e-15);
  EXPECT_NEAR(codex::signed_distance_to_box(box, codex::Vector3(2, 0, 0)), 1.0, 1e-15);
  EXPECT_NEAR(codex::signed_distance_to_box(box, codex::Vector3(2, 3, 0)), std::sqrt(2.0), 1e-15);
}

TEST(GeometricScorer, BadTasksAreRejectedByName) {
  auto task = spray_task();
  task.hull_points_object.clear();
  EXPECT_THROW(codex::GeometricTaskScorer{task}, codex::Error);
  task = spray_task();
  task.frame.d_fnc_object = codex::Vector3(0, 0, 3);
  try {
    codex::GeometricTaskScorer s{task};
    FAIL();
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("d_fnc_object"), std::string::npos);
  }
}

}  // namespace
