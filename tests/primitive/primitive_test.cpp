#include <codex/env/executor.hpp>

#include <gtest/gtest.h>

#include "../support/kinematic_sim.hpp"

namespace {

using codex::Pose;
using codex::PrimitiveStage;
using codex::Vector3;

struct Scene {
  codex::LeapHand hand;
  codex::PrimitiveCandidate candidate;
  codex::PrimitiveTask task;
  Pose T_world_object =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0.0, 0.1));
  Scene() {
    candidate.T_object_palm = codex::make_pose<double>(
        codex::Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY())), Vector3(-0.08, 0, 0.05));
    candidate.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
    candidate.q(0) = candidate.q(4) = candidate.q(8) = 0.0;
    candidate.actuation_finger = codex::LeapFinger::kIndex;
    task.T_world_object_goal = codex::make_pose<double>(
        codex::Matrix3(Eigen::AngleAxisd(0.4, Vector3::UnitZ())), Vector3(0.45, 0.1, 0.25));
    // The actuation point at the candidate's index contact (the kinematic double's mechanism
    // moves with that tip along d_act).
    auto st = hand.tree().make_state();
    hand.tree().forward_kinematics(candidate.q, candidate.T_object_palm, st);
    task.p_act_object = hand.fingertip_position(st, codex::LeapFinger::kIndex);
    task.d_act_object = Vector3(-1, 0, 0);
  }
};

TEST(Primitive, StageScheduleVisitsTheRightPosesAtTheRightTimes) {
  Scene s;
  const codex::PrimitiveTiming timing{1.0, 0.5, 0.5, 2.0, 0.05};
  const codex::GraspMoveActuatePrimitive prim(s.hand, timing);
  codex::PrimitiveParameters params;
  params.delta_T_hand =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.0, 0.01, 0.0));
  params.delta_j_grasp = Eigen::VectorXd::Constant(16, 0.05);
  const Pose palm0 = codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0, 0.5));
  const auto targets =
      prim.plan(s.candidate, params, s.T_world_object, palm0, Eigen::VectorXd::Zero(16));
  const Pose grasp = s.T_world_object * s.candidate.T_object_palm * params.delta_T_hand;
  // Times are increasing; each stage ends at its cumulative duration.
  for (std::size_t i = 1; i < targets.size(); ++i)
    EXPECT_GT(targets[i].time_s, targets[i - 1].time_s);
  const auto last_of = [&](PrimitiveStage st) {
    const codex::PrimitiveTarget* t = nullptr;
    for (const auto& x : targets)
      if (x.stage == st) t = &x;
    return t;
  };
  EXPECT_NEAR(last_of(PrimitiveStage::kPreContact)->time_s, 1.0, 1e-12);
  EXPECT_NEAR(last_of(PrimitiveStage::kApproach)->time_s, 1.5, 1e-12);
  EXPECT_NEAR(last_of(PrimitiveStage::kClose)->time_s, 2.0, 1e-12);
  // Stage 1 ends backed off along the approach direction; stage 2 ends at the grasp pose.
  const Vector3 approach = prim.approach_direction(grasp, s.candidate.q);
  const Pose pre = last_of(PrimitiveStage::kPreContact)->T_world_palm;
  EXPECT_NEAR((grasp.translation() - pre.translation() - 0.06 * approach).norm(), 0.0, 1e-12);
  EXPECT_TRUE(last_of(PrimitiveStage::kApproach)->T_world_palm.isApprox(grasp, 1e-12));
  // Fingers: pre-grasp at 50 % between open (0) and q_cand, then closed to q_cand + delta_j; the
  // acting finger (index: LEAP joints 0-3) takes no residual before its press.
  EXPECT_TRUE(last_of(PrimitiveStage::kPreContact)->q_target.isApprox(0.5 * s.candidate.q, 1e-12));
  Eigen::VectorXd residual = params.delta_j_grasp;
  residual.head<4>().setZero();
  EXPECT_TRUE(
      last_of(PrimitiveStage::kClose)
          ->q_target.isApprox(s.hand.tree().clamp_to_limits(s.candidate.q + residual), 1e-12));
  EXPECT_TRUE(last_of(PrimitiveStage::kClose)->T_world_palm.isApprox(grasp, 1e-12));
  // The first target starts from where the palm is (smoothly).
  EXPECT_LT(codex::pose_distance(targets.front().T_world_palm, palm0).translation, 0.01);
}

// The index fingertip (palm frame) at q.
Vector3 index_tip(const codex::LeapHand& hand, const Eigen::VectorXd& q) {
  auto st = hand.tree().make_state();
  hand.tree().forward_kinematics(q, Pose::Identity(), st);
  return hand.fingertip_position(st, codex::LeapFinger::kIndex);
}

// The candidate's index contact (object frame): where these tests put the actuation point.
Vector3 contact_in_object(const Scene& s, const codex::PrimitiveCandidate& c) {
  return c.T_object_palm * index_tip(s.hand, c.q);
}

TEST(Primitive, StageFourCarriesToTheGoalThenPressesAlongDactWhileHolding) {
  Scene s;
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  const Pose palm = s.T_world_object * s.candidate.T_object_palm;
  const auto carry = prim.carry(s.candidate, codex::PrimitiveParameters{}, s.T_world_object, palm,
                                s.task.T_world_object_goal, contact_in_object(s, s.candidate),
                                s.task.d_act_object, 2.0);
  const Pose T_object_palm = codex::inverse(s.T_world_object) * palm;
  ASSERT_EQ(carry.size(), 50u);  // 2 s of move and 0.5 s of hold at 0.05 s
  EXPECT_NEAR(carry[39].time_s, 4.0, 1e-12);
  EXPECT_NEAR(carry.back().time_s, 4.5, 1e-12);
  // The move ends at T*, and the palm holds there through the press.
  for (std::size_t k = 39; k < carry.size(); ++k)
    EXPECT_TRUE((carry[k].T_world_palm * codex::inverse(T_object_palm))
                    .isApprox(s.task.T_world_object_goal, 1e-12))
        << k;
  // No finger moves during the move (the press waits for the object to be at T*).
  for (std::size_t k = 0; k < 40; ++k) EXPECT_EQ(carry[k].q_target, s.candidate.q) << k;
  // By the end the acting fingertip (palm frame) has moved along d_act (palm frame) by the press
  // depth; other fingers stay.
  const Vector3 tip0 = index_tip(s.hand, s.candidate.q),
                tip1 = index_tip(s.hand, carry.back().q_target);
  const Vector3 d_palm = T_object_palm.linear().transpose() * s.task.d_act_object;
  EXPECT_NEAR((tip1 - tip0).dot(d_palm), 0.012, 2e-4);
  EXPECT_LT(((tip1 - tip0) - (tip1 - tip0).dot(d_palm) * d_palm).norm(), 5e-4);
  for (int j = 4; j < 16; ++j) EXPECT_EQ(carry.back().q_target(j), s.candidate.q(j));
  EXPECT_DOUBLE_EQ(prim.press_start_s(), 2.0);
}

// The acting finger's residual waits for the press and then decides where it ends; a finger held
// off the mechanism (q_squeeze) presses through the gap to the same end.
TEST(Primitive, TheActingFingersResidualAppliesToThePressOnly) {
  Scene s;
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  codex::PrimitiveParameters params;
  params.delta_j_grasp = Eigen::VectorXd::Constant(16, 0.04);
  codex::PrimitiveCandidate held = s.candidate;
  held.q_squeeze = s.candidate.q;
  held.q_squeeze.head<4>() -= Eigen::Vector4d(0.0, 0.15, 0.1, 0.1);  // the index finger opened
  const Eigen::VectorXd closed = prim.grasp_target(held, params);
  EXPECT_TRUE(
      closed.head<4>().isApprox(s.hand.tree().clamp_to_limits(held.q_squeeze).head<4>(), 1e-12));
  EXPECT_TRUE(closed.tail<12>().isApprox(
      s.hand.tree().clamp_to_limits(held.q_squeeze + params.delta_j_grasp).tail<12>(), 1e-12));
  const Pose palm = s.T_world_object * s.candidate.T_object_palm;
  const auto carry = prim.carry(held, params, s.T_world_object, palm, s.task.T_world_object_goal,
                                contact_in_object(s, s.candidate), s.task.d_act_object, 0.0);
  for (std::size_t k = 0; k < 40; ++k) EXPECT_EQ(carry[k].q_target, closed) << k;
  Eigen::VectorXd q_res = s.candidate.q;
  q_res.head<4>() += params.delta_j_grasp.head<4>();
  const Vector3 d_palm = s.candidate.T_object_palm.linear().transpose() * s.task.d_act_object;
  const Vector3 end = index_tip(s.hand, q_res) + 0.012 * d_palm;
  EXPECT_TRUE(prim.press_path(held, params, s.candidate.T_object_palm,
                              contact_in_object(s, s.candidate), s.task.d_act_object,
                              index_tip(s.hand, closed))
                  .end.isApprox(end, 1e-12));
  EXPECT_LT((index_tip(s.hand, carry.back().q_target) - end).norm(), 1e-3);
  // The other fingers keep their squeeze plus residual to the end.
  EXPECT_TRUE(carry.back().q_target.tail<12>().isApprox(closed.tail<12>(), 1e-12));
}

// A press with a force: the acting finger's targets are the press path's plus J^T d F / kp (the
// servo then holds F at the tip), grown with the press; the other fingers are untouched, and the
// offset's virtual work is F times the tip's motion along d (finite differences).
TEST(Primitive, APressForceOffsetsTheActingFingersTargetsByTheTorqueOverTheServoGain) {
  Scene s;
  codex::PrimitiveGeometry plain, forced;
  forced.press_force_n = 3.0;
  forced.servo_stiffness_nm_per_rad = 4.0;
  const codex::GraspMoveActuatePrimitive a(s.hand, {}, plain), b(s.hand, {}, forced);
  const Pose palm = s.T_world_object * s.candidate.T_object_palm;
  const auto run = [&](const codex::GraspMoveActuatePrimitive& p) {
    return p.carry(s.candidate, codex::PrimitiveParameters{}, s.T_world_object, palm,
                   s.task.T_world_object_goal, contact_in_object(s, s.candidate),
                   s.task.d_act_object, 2.0);
  };
  const auto ca = run(a), cb = run(b);
  ASSERT_EQ(ca.size(), cb.size());
  const Vector3 d_palm = s.candidate.T_object_palm.linear().transpose() * s.task.d_act_object;
  // Before the press nothing differs; at its end the difference is the full offset.
  EXPECT_EQ(ca[10].q_target, cb[10].q_target);
  const Eigen::VectorXd& q_end = ca.back().q_target;
  const Eigen::VectorXd offset =
      b.press_force_offset(q_end, codex::LeapFinger::kIndex, d_palm, 3.0);
  EXPECT_TRUE((cb.back().q_target - q_end).isApprox(offset, 1e-12));
  EXPECT_TRUE(offset.tail<12>().isZero(0.0));
  EXPECT_GT(offset.head<4>().norm(), 0.0);
  for (int j = 0; j < 4; ++j) {
    const double h = 1e-6;
    Eigen::VectorXd qp = q_end, qm = q_end;
    qp(j) += h;
    qm(j) -= h;
    const double arm = d_palm.dot(index_tip(s.hand, qp) - index_tip(s.hand, qm)) / (2 * h);
    EXPECT_NEAR(4.0 * offset(j), arm * 3.0, 1e-6) << j;
  }
  // Halfway through the press, the offset is half the force's (at that step's targets).
  const std::size_t mid = ca.size() - 5;  // inside the hold
  const double f = b.press_fraction((cb[mid].time_s - 2.0) / 2.5);
  ASSERT_GT(f, 0.0);
  ASSERT_LT(f, 1.0);
  EXPECT_TRUE((cb[mid].q_target - ca[mid].q_target)
                  .isApprox(b.press_force_offset(ca[mid].q_target, codex::LeapFinger::kIndex,
                                                 d_palm, f * 3.0),
                            1e-12));
  // A force needs the servos' gain.
  codex::PrimitiveGeometry no_gain;
  no_gain.press_force_n = 1.0;
  EXPECT_THROW(codex::GraspMoveActuatePrimitive(s.hand, {}, no_gain), codex::Error);
}

TEST(Primitive, APressStartedWithinTheMoveHoldsTheFingerUntilItsStartThenPressesTheFullDepth) {
  Scene s;
  codex::PrimitiveTiming timing;
  timing.press_start_fraction = 0.5;
  const codex::GraspMoveActuatePrimitive prim(s.hand, timing);
  const Pose palm = s.T_world_object * s.candidate.T_object_palm;
  const auto carry = prim.carry(s.candidate, codex::PrimitiveParameters{}, s.T_world_object, palm,
                                s.task.T_world_object_goal, contact_in_object(s, s.candidate),
                                s.task.d_act_object, 2.0);
  ASSERT_EQ(carry.size(), 50u);
  // Through the first half of the move the acting finger's targets stay at the grasp.
  for (std::size_t k = 0; k < 20; ++k) EXPECT_EQ(carry[k].q_target, s.candidate.q) << k;
  EXPECT_NE(carry[20].q_target, s.candidate.q);
  // By the end the tip has travelled the whole press depth along d_act, as without the delay.
  const Vector3 d_palm =
      (codex::inverse(s.T_world_object) * palm).linear().transpose() * s.task.d_act_object;
  EXPECT_NEAR(
      (index_tip(s.hand, carry.back().q_target) - index_tip(s.hand, s.candidate.q)).dot(d_palm),
      0.012, 2e-4);
  // The press fraction is the profile restarted at the press start (1 s of the 2.5 s stage).
  EXPECT_DOUBLE_EQ(prim.press_fraction(0.4), 0.0);
  EXPECT_DOUBLE_EQ(prim.press_fraction(0.7), 0.5);
  EXPECT_DOUBLE_EQ(prim.press_fraction(1.0), 1.0);
  EXPECT_DOUBLE_EQ(prim.press_start_s(), 1.0);
}

// The press aims at p_act where the measured in-hand pose puts it, not at the synthesised contact
// (synthesis allows that contact within 1 cm of p_act, on any face): the path goes from the tip to
// press_approach_m behind p_act on the line along d_act, then press_depth_m past p_act.
TEST(Primitive, ThePressPathAimsAtTheActuationPointSeenFromTheMeasuredPalm) {
  Scene s;
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  const Vector3 contact = contact_in_object(s, s.candidate);
  const Vector3 p_act = contact + Vector3(0, 0.006, 0.004);  // 7 mm off the synthesised contact
  const Vector3 d_act(-1, 0, 0);
  // The object sits 3 mm further along the palm's y and turned 2 degrees in the hand than planned.
  const Pose T_object_palm_measured =
      s.candidate.T_object_palm *
      codex::make_pose<double>(codex::Matrix3(Eigen::AngleAxisd(0.035, Vector3::UnitZ())),
                               Vector3(0, 0.003, 0));
  const Pose T_palm_object = codex::inverse(T_object_palm_measured);
  const Vector3 a = T_palm_object * p_act, d = T_palm_object.linear() * d_act;
  const Vector3 tip_now = index_tip(s.hand, s.candidate.q);
  const auto path = prim.press_path(s.candidate, codex::PrimitiveParameters{},
                                    T_object_palm_measured, p_act, d_act, tip_now);
  const double behind = std::min((tip_now - a).dot(d), -0.005);
  EXPECT_TRUE(path.tip_now.isApprox(tip_now, 1e-12));
  EXPECT_TRUE(path.start.isApprox(a + behind * d, 1e-12));
  EXPECT_TRUE(path.end.isApprox(a + 0.012 * d, 1e-12));
  // Along the two segments by length: the start, the corner, the end.
  const double first = (path.start - tip_now).norm(), second = (path.end - path.start).norm();
  EXPECT_TRUE(path.at(0.0).isApprox(tip_now, 1e-12));
  EXPECT_TRUE(path.at(first / (first + second)).isApprox(path.start, 1e-12));
  EXPECT_TRUE(path.at(1.0).isApprox(path.end, 1e-12));
  EXPECT_TRUE(
      path.at(0.5 * first / (first + second)).isApprox(0.5 * (tip_now + path.start), 1e-12));
  // A tip already further back than press_approach_m starts from its own distance behind.
  const Vector3 far_back = a - 0.02 * d + 0.003 * d.unitOrthogonal();
  const auto from_back = prim.press_path(s.candidate, codex::PrimitiveParameters{},
                                         T_object_palm_measured, p_act, d_act, far_back);
  EXPECT_TRUE(from_back.start.isApprox(a - 0.02 * d, 1e-12));
  // The policy's residual on the acting finger moves the line by the tip's shift it causes.
  codex::PrimitiveParameters params;
  params.delta_j_grasp = Eigen::VectorXd::Zero(16);
  params.delta_j_grasp.head<4>() = Eigen::Vector4d(0.05, -0.05, 0.05, 0.0);
  Eigen::VectorXd q_res = s.candidate.q;
  q_res.head<4>() += params.delta_j_grasp.head<4>();
  const Vector3 shift = index_tip(s.hand, q_res) - tip_now;
  EXPECT_TRUE(prim.press_path(s.candidate, params, T_object_palm_measured, p_act, d_act, tip_now)
                  .end.isApprox(a + shift + 0.012 * d, 1e-12));
  // The carried targets follow it: by the end the tip's target is at the path's end.
  const Pose T_world_palm = s.T_world_object * T_object_palm_measured;
  const auto carry = prim.carry(s.candidate, codex::PrimitiveParameters{}, s.T_world_object,
                                T_world_palm, s.task.T_world_object_goal, p_act, d_act, 0.0);
  EXPECT_LT((index_tip(s.hand, carry.back().q_target) - path.end).norm(), 1e-3);
  // No actuation finger, or a zero pressing direction, is refused by name.
  codex::PrimitiveCandidate none = s.candidate;
  none.actuation_finger.reset();
  EXPECT_THROW(prim.press_path(none, params, T_object_palm_measured, p_act, d_act, tip_now),
               codex::Error);
  EXPECT_THROW(prim.carry(s.candidate, params, s.T_world_object, T_world_palm,
                          s.task.T_world_object_goal, p_act, Vector3::Zero(), 0.0),
               codex::Error);
}

TEST(Primitive, PressTimingOutsideItsRangeIsRefusedByName) {
  const codex::LeapHand hand;
  for (double f : {-0.1, 1.1, std::nan("")}) {
    codex::PrimitiveTiming timing;
    timing.press_start_fraction = f;
    try {
      const codex::GraspMoveActuatePrimitive prim(hand, timing);
      ADD_FAILURE() << "accepted press_start_fraction " << f;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("press_start_fraction"), std::string::npos) << e.what();
    }
  }
  codex::PrimitiveTiming no_time;
  no_time.press_hold_s = 0.0;  // and the press after the move: never
  try {
    const codex::GraspMoveActuatePrimitive prim(hand, no_time);
    ADD_FAILURE() << "accepted a press with no time";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no time to press"), std::string::npos) << e.what();
  }
  no_time.press_start_fraction = 0.5;  // within the move: fine without a hold
  EXPECT_NO_THROW(codex::GraspMoveActuatePrimitive(hand, no_time));
  codex::PrimitiveTiming negative;
  negative.press_hold_s = -1.0;
  EXPECT_THROW(codex::GraspMoveActuatePrimitive(hand, negative), codex::Error);
}

TEST(Primitive, ExecutorOnTheKinematicDoubleReachesTheGoalAndActuates) {
  Scene s;
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  codex::testing::KinematicSim sim(s.hand, s.candidate.q, s.candidate.actuation_finger,
                                   s.task.d_act_object);
  sim.reset(s.T_world_object, 1);
  const auto result =
      codex::execute_primitive(sim, prim, s.candidate, codex::PrimitiveParameters{}, s.task);
  EXPECT_EQ(sim.commands, static_cast<int>(result.targets.size()));
  EXPECT_TRUE(result.reward.at_goal);
  EXPECT_TRUE(result.reward.actuated);
  EXPECT_FALSE(result.reward.dropped);
  EXPECT_TRUE(result.reward.success);
  EXPECT_NEAR(codex::pose_distance(sim.object_pose(), s.task.T_world_object_goal).translation, 0.0,
              1e-9);
  EXPECT_NEAR(sim.time(), result.targets.back().time_s, 1e-9);
}

// The kinematic double with an arm that plans (PlansArmMotion): it records each free motion it is
// given and the number of commands issued before it.
struct PlanningKinematicSim : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  std::vector<codex::ArmFreeMotion> motions;
  std::vector<int> commands_before;
  void plan_free_motion(const codex::ArmFreeMotion& m) {
    motions.push_back(m);
    commands_before.push_back(commands);
  }
};
static_assert(codex::backend_requirements::PlansArmMotion<PlanningKinematicSim>);
static_assert(!codex::backend_requirements::PlansArmMotion<codex::testing::KinematicSim>);

TEST(Primitive, APlanningBackendGetsStageOneAndTheCarrysMoveAsFreeMotionsBeforeTheirTargets) {
  Scene s;
  s.task.object_boxes.push_back(
      {codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0, 0, 0.05)),
       Vector3(0.03, 0.03, 0.05)});
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  PlanningKinematicSim sim(s.hand, s.candidate.q, s.candidate.actuation_finger,
                           s.task.d_act_object);
  sim.reset(s.T_world_object, 1);
  const auto result =
      codex::execute_primitive(sim, prim, s.candidate, codex::PrimitiveParameters{}, s.task);
  ASSERT_EQ(sim.motions.size(), 2u);
  const auto& t = result.targets;
  std::vector<std::size_t> stage_count(5, 0);
  for (const auto& target : t) ++stage_count[static_cast<std::size_t>(target.stage)];
  // Stage 1: before any command; its targets' times, its end pose, then stages 2-3's poses; the
  // hand's joints at the pre-grasp posture; no lift, nothing carried.
  const codex::ArmFreeMotion& approach = sim.motions[0];
  EXPECT_EQ(sim.commands_before[0], 0);
  ASSERT_EQ(approach.times_s.size(), stage_count[1]);
  for (std::size_t k = 0; k < stage_count[1]; ++k)
    EXPECT_DOUBLE_EQ(approach.times_s[k], t[k].time_s);
  EXPECT_TRUE(approach.T_world_palm_end.isApprox(t[stage_count[1] - 1].T_world_palm));
  ASSERT_EQ(approach.then_palm.size(), stage_count[2] + stage_count[3]);
  EXPECT_TRUE(approach.then_palm.back().isApprox(
      t[stage_count[1] + stage_count[2] + stage_count[3] - 1].T_world_palm));
  EXPECT_TRUE(approach.q_hand.isApprox(t[stage_count[1] - 1].q_target));
  EXPECT_EQ(approach.lift_m, 0.0);
  EXPECT_TRUE(approach.carried_palm.empty());
  // The carry: after stages 1-3, the move's targets (times from the carry's start) and then the
  // hold's; the lift; the tool's box where the grasp holds it in the palm.
  const codex::ArmFreeMotion& carry = sim.motions[1];
  const std::size_t before_carry = stage_count[1] + stage_count[2] + stage_count[3];
  EXPECT_EQ(sim.commands_before[1], static_cast<int>(before_carry));
  const double carry_start = t[before_carry - 1].time_s;
  const std::size_t n_move =
      static_cast<std::size_t>(std::ceil(prim.timing().move_s / prim.timing().period_s));
  ASSERT_EQ(carry.times_s.size(), n_move);
  EXPECT_NEAR(carry.times_s.back(), prim.timing().move_s, 1e-9);
  EXPECT_NEAR(t[before_carry].time_s - carry_start, carry.times_s.front(), 1e-9);
  EXPECT_EQ(carry.then_palm.size(), stage_count[4] - n_move);
  EXPECT_TRUE(carry.T_world_palm_end.isApprox(t[before_carry + n_move - 1].T_world_palm));
  EXPECT_EQ(carry.lift_m, codex::kCarryLiftM);
  ASSERT_EQ(carry.carried_palm.size(), 1u);
  const Pose T_palm_object = result.measurements.T_palm_object_after_grasp;
  EXPECT_TRUE(carry.carried_palm[0].T_frame_box.isApprox(T_palm_object *
                                                         s.task.object_boxes[0].T_frame_box));
  EXPECT_EQ(carry.carried_palm[0].half_extents_m, s.task.object_boxes[0].half_extents_m);
  EXPECT_TRUE(result.reward.success);
}

// A double whose tool slides 5 cm away in the middle of the close (its object pose read from the
// 35th command on, of stages 1-3's 40): a grasp the close lost.
template <class Sim>
struct LosingTheToolInTheClose : Sim {
  using Sim::Sim;
  Pose object_pose() const {
    Pose T = Sim::object_pose();
    if (this->commands >= 35) T.translation().x() += 0.05;
    return T;
  }
};

TEST(Primitive, APlanningBackendDoesNotCarryAToolTheCloseLost) {
  Scene s;
  const codex::GraspMoveActuatePrimitive prim(s.hand);
  LosingTheToolInTheClose<PlanningKinematicSim> sim(
      s.hand, s.candidate.q, s.candidate.actuation_finger, s.task.d_act_object);
  sim.reset(s.T_world_object, 1);
  const auto result =
      codex::execute_primitive(sim, prim, s.candidate, codex::PrimitiveParameters{}, s.task);
  ASSERT_GT(result.measurements.grasp_shift_during_close_m, codex::RewardParams{}.drop_shift_m);
  EXPECT_EQ(sim.motions.size(), 1u);  // stage 1's only
  for (const auto& t : result.targets) EXPECT_NE(t.stage, PrimitiveStage::kMoveAndActuate);
  EXPECT_TRUE(result.reward.dropped);
  EXPECT_FALSE(result.reward.success);
  EXPECT_EQ(result.measurements.held_fraction, 0.0);
  // The same lost grasp on a backend that does not plan is carried, as before planning.
  LosingTheToolInTheClose<codex::testing::KinematicSim> plain(
      s.hand, s.candidate.q, s.candidate.actuation_finger, s.task.d_act_object);
  plain.reset(s.T_world_object, 1);
  const auto carried =
      codex::execute_primitive(plain, prim, s.candidate, codex::PrimitiveParameters{}, s.task);
  EXPECT_EQ(carried.targets.back().stage, PrimitiveStage::kMoveAndActuate);
  EXPECT_TRUE(carried.reward.dropped);
}

TEST(Primitive, LinearProfileMovesAtConstantSpeed) {
  Scene s;
  codex::PrimitiveTiming timing;
  timing.profile = codex::InterpolationProfile::kLinear;
  const codex::GraspMoveActuatePrimitive prim(s.hand, timing);
  const Pose palm = s.T_world_object * s.candidate.T_object_palm;
  codex::PrimitiveCandidate no_press = s.candidate;
  no_press.actuation_finger.reset();
  const auto carry =
      prim.carry(no_press, codex::PrimitiveParameters{}, s.T_world_object, palm,
                 s.task.T_world_object_goal, s.task.p_act_object, s.task.d_act_object, 0.0);
  ASSERT_GE(carry.size(), 3u);
  // The carried object's position advances by equal steps (the palm also turns with the object).
  const Pose T_palm_object = codex::inverse(palm) * s.T_world_object;
  const auto object_at = [&](int k) {
    return Vector3((carry[k].T_world_palm * T_palm_object).translation());
  };
  const double d01 = (object_at(1) - object_at(0)).norm(),
               d12 = (object_at(2) - object_at(1)).norm();
  EXPECT_NEAR(d01, d12, 1e-9);
  EXPECT_NEAR(codex::interpolation_fraction(codex::InterpolationProfile::kMinimumJerk, 0.5), 0.5,
              1e-15);
  EXPECT_NEAR(codex::interpolation_fraction(codex::InterpolationProfile::kMinimumJerk, 0.1),
              0.00856, 1e-12);
}

}  // namespace
