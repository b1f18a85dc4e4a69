#include <codex/primitive/reward.hpp>

#include <gtest/gtest.h>

namespace {

using codex::Pose;
using codex::Vector3;

codex::EpisodeMeasurements perfect() {
  codex::EpisodeMeasurements m;
  m.T_world_object_goal =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.4, 0.1, 0.3));
  m.T_world_object_end = m.T_world_object_goal;
  m.max_height_gain_m = 0.2;
  m.max_tilt_rad = 0.0;
  m.p_act_world = m.actuation_tip_world = Vector3(0.4, 0.1, 0.35);
  m.d_act_world = m.actuation_pad_normal_world = Vector3(-1, 0, 0);
  m.force_along_d_act_n = 5.0;
  m.mechanism_displacement = 0.01;
  return m;
}

TEST(Reward, PerfectEpisodeGetsTheMaximum) {
  const auto r = codex::primitive_reward(perfect());
  EXPECT_NEAR(r.reward, codex::max_primitive_reward(), 1e-12);
  EXPECT_TRUE(r.success && r.correct_movement && r.correct_actuation && !r.dropped);
}

TEST(Reward, ADropZeroesTheReward) {
  auto m = perfect();
  m.T_palm_object_end.translation() = Vector3(0.05, 0, 0);  // slid 5 cm in the hand
  const auto r = codex::primitive_reward(m);
  EXPECT_TRUE(r.dropped);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_FALSE(r.success);
}

TEST(Reward, EachTermMovesTheRightWay) {
  const auto base = codex::primitive_reward(perfect());
  auto m = perfect();
  m.T_palm_object_end.translation() = Vector3(0.005, 0, 0);
  EXPECT_LT(codex::primitive_reward(m).stability, base.stability);
  m = perfect();
  m.max_height_gain_m = 0.02;
  EXPECT_LT(codex::primitive_reward(m).lifting, base.lifting);
  m.max_tilt_rad = 1.0;  // not upright
  EXPECT_EQ(codex::primitive_reward(m).lifting, 0.0);
  m = perfect();
  m.actuation_tip_world += Vector3(0, 0.02, 0);
  EXPECT_LT(codex::primitive_reward(m).alignment, base.alignment);
  m = perfect();
  m.actuation_pad_normal_world = Vector3(0, 0, 1);
  EXPECT_LT(codex::primitive_reward(m).alignment, base.alignment);
  m = perfect();
  m.force_along_d_act_n = 0.5;
  EXPECT_LT(codex::primitive_reward(m).force, base.force);
  m = perfect();
  m.mechanism_displacement = 0.001;
  const auto no_act = codex::primitive_reward(m);
  EXPECT_FALSE(no_act.correct_actuation);
  EXPECT_FALSE(no_act.success);
  EXPECT_LT(no_act.reward, base.reward);
  m = perfect();
  m.T_world_object_end.translation() += Vector3(0.1, 0, 0);
  const auto off_goal = codex::primitive_reward(m);
  EXPECT_FALSE(off_goal.correct_movement);
  EXPECT_LT(off_goal.reward, base.reward);
}

}  // namespace
