#include <codex/primitive/reward.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

TEST(Reward, AnEarlyActuationEarnsNoActuationBonusButStillCountsAsActuated) {
  auto m = perfect();
  m.passed_threshold = true;
  m.press_start_time_s = 3.0;
  m.actuation_time_s = 3.5;  // during the press: the stage is completed
  const auto pressed = codex::primitive_reward(m);
  EXPECT_FALSE(pressed.early_actuation);
  EXPECT_NEAR(pressed.reward, codex::max_primitive_reward(), 1e-12);
  // Without the function (so no success bonus either way), an early crossing, while the fingers
  // closed, loses exactly the actuation bonus; the criterion still reports the mechanism moved.
  m.T_world_object_at_actuation = m.T_world_object_goal;
  codex::RewardParams p;
  p.function.enabled = true;
  p.function.p_tgt_world = Vector3(-10, 0, 0);  // behind the tool: never correct movement
  m.actuation_time_s = 3.5;
  const auto late = codex::primitive_reward(m, p);
  m.actuation_time_s = 1.0;
  const auto early = codex::primitive_reward(m, p);
  EXPECT_TRUE(early.early_actuation);
  EXPECT_TRUE(early.correct_actuation && early.actuated);
  EXPECT_FALSE(early.success || late.success);
  EXPECT_NEAR(late.reward - early.reward, p.bonus_actuated, 1e-12);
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

// The spray axis along the object's +x, the target 20 cm ahead of the goal pose.
codex::FunctionalSuccess spray_at_goal(const codex::EpisodeMeasurements& m) {
  codex::FunctionalSuccess f;
  f.enabled = true;
  f.p_fnc_object = Vector3(0.02, 0, 0.1);
  f.d_fnc_object = Vector3::UnitX();
  f.p_tgt_world = m.T_world_object_goal * Vector3(0.22, 0, 0.1);
  f.aim_tolerance_rad = 0.2;
  f.min_distance_m = 0.1;
  f.max_distance_m = 0.3;
  return f;
}

TEST(Reward, CorrectMovementIsTheFunctionAtTheMomentOfActuationNotTheGoalPose) {
  auto m = perfect();
  codex::RewardParams p;
  p.function = spray_at_goal(m);
  // Actuated at the goal: aimed, 20 cm away.
  m.passed_threshold = true;
  m.T_world_object_at_actuation = m.T_world_object_goal;
  auto r = codex::primitive_reward(m, p);
  EXPECT_TRUE(r.function.aimed && r.function.in_range && r.correct_movement && r.success);
  EXPECT_NEAR(r.function.distance_m, 0.2, 1e-12);
  EXPECT_NEAR(r.function.aim_rad, 0.0, 1e-9);
  // Actuated while still turned 30 degrees away: the spray missed, though the object then ended
  // at T* (reached_goal_pose stays true, and is only the secondary column).
  m.T_world_object_at_actuation.linear() =
      Eigen::AngleAxisd(30 * M_PI / 180, Vector3::UnitZ()).toRotationMatrix();
  r = codex::primitive_reward(m, p);
  EXPECT_FALSE(r.function.aimed);
  // p_fnc turned with the object: the target lies atan(0.01 / (0.22 - 0.02 cos 30)) the other way.
  EXPECT_NEAR(r.function.aim_rad,
              30 * M_PI / 180 + std::atan(0.01 / (0.22 - 0.02 * std::cos(30 * M_PI / 180))),
              1e-12);
  EXPECT_FALSE(r.correct_movement);
  EXPECT_TRUE(r.reached_goal_pose);
  EXPECT_FALSE(r.success);
  // Never actuated: judged at the end pose; a goal pose that is not aimed fails however exactly
  // it is reached.
  m.passed_threshold = false;
  m.mechanism_displacement = 0;
  r = codex::primitive_reward(m, p);
  EXPECT_TRUE(r.correct_movement && !r.correct_actuation);
  p.function.p_tgt_world = m.T_world_object_goal * Vector3(0.02, 0.2, 0.1);  // 90 degrees off
  r = codex::primitive_reward(m, p);
  EXPECT_FALSE(r.correct_movement);
  EXPECT_TRUE(r.reached_goal_pose);
  // Too far, and not upright where the task asks.
  p.function = spray_at_goal(m);
  p.function.max_distance_m = 0.15;
  EXPECT_FALSE(codex::primitive_reward(m, p).function.in_range);
  p.function = spray_at_goal(m);
  p.function.max_tilt_rad = 0.1;
  m.T_world_object_end.linear() =
      Eigen::AngleAxisd(0.2, Vector3::UnitX()).toRotationMatrix();  // rolled about the aim axis
  r = codex::primitive_reward(m, p);
  EXPECT_TRUE(r.function.aimed);
  EXPECT_FALSE(r.function.upright);
  EXPECT_FALSE(r.correct_movement);
  // Without a functional criterion, correct movement is reaching T*.
  EXPECT_TRUE(codex::primitive_reward(perfect()).correct_movement);
}

TEST(Reward, GraspStabilityAllowsOneCentimetreAndTenDegreesOfSlip) {
  const auto slipped = [](const Vector3& t, double angle) {
    auto m = perfect();
    m.T_palm_object_end =
        codex::make_pose<double>(codex::Matrix3(Eigen::AngleAxisd(angle, Vector3::UnitY())), t);
    return codex::primitive_reward(m);
  };
  EXPECT_TRUE(slipped(Vector3(0.009, 0, 0), 0).stable);
  EXPECT_FALSE(slipped(Vector3(0.011, 0, 0), 0).stable);
  EXPECT_TRUE(slipped(Vector3::Zero(), 9 * M_PI / 180).stable);
  EXPECT_FALSE(slipped(Vector3::Zero(), 11 * M_PI / 180).stable);
  const auto r = slipped(Vector3(0, 0.006, 0.008), 0.1);
  EXPECT_NEAR(r.slip_m, 0.01, 1e-12);
  EXPECT_NEAR(r.slip_rad, 0.1, 1e-12);
  // Slipping 2 cm is unstable but not yet a drop (3 cm of shift): the reward still pays.
  const auto r2 = slipped(Vector3(0.02, 0, 0), 0);
  EXPECT_FALSE(r2.stable);
  EXPECT_FALSE(r2.dropped);
  EXPECT_GT(r2.reward, 0.0);
}

TEST(Reward, SlipAtTheGraspCentreDoesNotDependOnWhereTheObjectFrameHasItsOrigin) {
  // The object turns 6 degrees about the grasp centre g (palm frame): no slip where it is held.
  const Vector3 g(0.02, -0.01, 0.09);
  const codex::Matrix3 R(Eigen::AngleAxisd(6 * M_PI / 180, Vector3(1, 2, 3).normalized()));
  const Pose turn_about_g = codex::make_pose<double>(R, g - R * g);  // palm frame
  // The same motion with two object frames: one whose origin is at the grasp, one 15 cm away and
  // turned (a bottle's base far below where it is held).
  for (const Pose& T_frame :
       {Pose::Identity(),
        codex::make_pose<double>(codex::Matrix3(Eigen::AngleAxisd(0.7, Vector3::UnitZ())),
                                 Vector3(0.01, 0.0, -0.15))}) {
    auto m = perfect();
    m.T_palm_object_after_grasp =
        codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.0, 0.0, 0.05)) * T_frame;
    m.T_palm_object_end = turn_about_g * m.T_palm_object_after_grasp;
    const auto origin = codex::primitive_reward(m);
    m.grasp_centre_palm = g;
    const auto at_grasp = codex::primitive_reward(m);
    EXPECT_NEAR(at_grasp.slip_m, 0.0, 1e-12);
    EXPECT_NEAR(at_grasp.slip_rad, 6 * M_PI / 180, 1e-12);
    EXPECT_TRUE(at_grasp.stable);
    // At the object's origin the same turn moves the origin by (R - I)(o - g), centimetres for the
    // far origin.
    const Vector3 o = m.T_palm_object_after_grasp.translation();
    EXPECT_NEAR(origin.slip_m, ((R - codex::Matrix3::Identity()) * (o - g)).norm(), 1e-12);
    EXPECT_EQ(origin.slip_rad, at_grasp.slip_rad);
  }
  // A pure translation is the same wherever it is measured.
  auto m = perfect();
  m.T_palm_object_end.translation() = Vector3(0.004, 0.0, -0.003);
  m.grasp_centre_palm = g;
  EXPECT_NEAR(codex::primitive_reward(m).slip_m, 0.005, 1e-12);
}

// The learning signal: with a drop credit, a dropped episode earns a little, graded by how
// long the grasp held and how little the closing pushed, and never as much as a held episode.
TEST(Reward, WithADropCreditEveryHeldEpisodeStillOutranksEveryDroppedOne) {
  codex::RewardParams p;
  p.drop_credit = p.bonus_grasped;  // the largest allowed
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double lowest_held = 1e9, highest_dropped = -1e9;
  int held = 0, dropped = 0;
  for (int k = 0; k < 4000; ++k) {
    codex::EpisodeMeasurements m;  // an episode that did nothing else right
    m.grasp_shift_during_close_m = 0.06 * u(gen);
    m.T_palm_object_end.translation() = Vector3(0.06 * u(gen), 0, 0);
    m.T_palm_object_end.linear() =
        codex::Matrix3(Eigen::AngleAxisd(0.5 * u(gen), Vector3::UnitZ()));
    m.held_fraction = u(gen);
    m.max_tilt_rad = 3.0;  // fell over: no lifting term
    m.actuation_tip_world = Vector3(1, 1, 1);
    const auto r = codex::primitive_reward(m, p);
    EXPECT_GE(r.reward, 0.0);
    EXPECT_FALSE(r.success);
    if (r.dropped) {
      highest_dropped = std::max(highest_dropped, r.reward);
      ++dropped;
    } else {
      lowest_held = std::min(lowest_held, r.reward);
      ++held;
    }
  }
  ASSERT_GT(held, 100);
  ASSERT_GT(dropped, 100);
  EXPECT_LT(highest_dropped, lowest_held);
  EXPECT_LE(highest_dropped, p.drop_credit);
}

TEST(Reward, WithADropCreditALaterDropAndAGentlerClosingEarnMore) {
  codex::RewardParams p;
  p.drop_credit = 0.2;
  auto m = perfect();
  m.T_palm_object_end.translation() = Vector3(0.05, 0, 0);  // slid 5 cm: dropped
  EXPECT_EQ(codex::primitive_reward(m).reward, 0.0);    // the paper's reward: nothing
  m.grasp_shift_during_close_m = 0.01;
  double previous = -1;
  for (double held : {0.0, 0.25, 0.5, 1.0}) {
    m.held_fraction = held;
    const auto r = codex::primitive_reward(m, p);
    ASSERT_TRUE(r.dropped);
    // C (exp(-s_close / drop_shift) + held) / 2
    EXPECT_NEAR(r.reward, 0.2 * 0.5 * (std::exp(-0.01 / p.drop_shift_m) + held), 1e-12);
    EXPECT_GT(r.reward, previous);
    previous = r.reward;
  }
  // A closing that already pushed the object past the drop threshold earns no held fraction, and
  // less the further it pushed.
  m.held_fraction = 1.0;
  m.grasp_shift_during_close_m = 0.04;
  const double pushed = codex::primitive_reward(m, p).reward;
  EXPECT_NEAR(pushed, 0.2 * 0.5 * std::exp(-0.04 / p.drop_shift_m), 1e-12);
  m.grasp_shift_during_close_m = 0.08;
  EXPECT_LT(codex::primitive_reward(m, p).reward, pushed);
}

TEST(Reward, RefusesADropCreditThatCouldOutrankAHeldEpisode) {
  codex::RewardParams p;
  p.drop_credit = p.bonus_grasped + 0.01;
  try {
    codex::validate(p);
    FAIL() << "accepted a drop credit above bonus_grasped";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("drop_credit"), std::string::npos) << e.what();
  }
  p.drop_credit = -0.1;
  EXPECT_THROW(codex::validate(p), codex::Error);
  p.drop_credit = 0.1;
  EXPECT_NO_THROW(codex::validate(p));
  p.drop_shift_m = 0;
  EXPECT_THROW(codex::validate(p), codex::Error);
}

}  // namespace
