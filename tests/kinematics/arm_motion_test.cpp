// The arm's motion path, shared by the real Panda (examples/franka_leap) and the simulated one
// (examples/mujoco, --robot panda): joint motion within the Panda's limits, IK continuity along a
// palm path, each refusal with its reason, and the joint impedance law.
#include <codex/kinematics/arm_motion.hpp>

#include <gtest/gtest.h>

namespace {

using namespace codex;

Vector7 ready_pose() {
  Vector7 q;
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

TEST(JointMotionShaper, StaysWithinVelocityAccelerationAndJerkLimits) {
  const MotionLimits limits = MotionLimits::panda(0.5);
  JointMotionShaper shaper(limits);
  shaper.reset(ready_pose());
  EXPECT_EQ(shaper.velocity(), Vector7::Zero());  // starts at rest, at the measured state
  Vector7 target = ready_pose() + Vector7::Constant(0.8);
  target(3) = ready_pose()(3) - 0.8;
  shaper.set_target(target);
  Vector7 v_prev = Vector7::Zero(), a_prev = Vector7::Zero();
  const double dt = 1e-3;
  for (int k = 0; k < 6000; ++k) {
    if (k == 1500) shaper.set_target(ready_pose());  // reverse mid-motion
    if (k == 3000) shaper.set_target(target);
    shaper.step(dt);
    const Vector7 v = shaper.velocity(), a = shaper.acceleration();
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(v(i)), limits.velocity(i) + 1e-9) << k;
      ASSERT_LE(std::abs(a(i)), limits.acceleration(i) + 1e-9) << k;
      ASSERT_LE(std::abs(a(i) - a_prev(i)) / dt, limits.jerk(i) + 1e-6) << k;
      // The commanded velocity is the finite difference of the positions it integrates.
      ASSERT_LE(std::abs(v(i) - v_prev(i)) / dt, limits.acceleration(i) + 1e-6) << k;
    }
    v_prev = v;
    a_prev = a;
  }
  EXPECT_LT((shaper.position() - target).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(shaper.velocity().cwiseAbs().maxCoeff(), 1e-2);
}

// A stream of targets along a straight joint-space line at constant speed (within the limits),
// one every 50 ms as the primitive sends them: followed as a stream, the shaper is on the line's
// schedule within a few milliradians once the start's transient is over; taken point-to-point it
// trails by speed / position_gain (the proportional loop's steady lag), about 0.1 rad here.
TEST(JointMotionShaper, AStreamedTargetIsReachedOnTimeAPointToPointOneLags) {
  const MotionLimits limits = MotionLimits::panda(0.5);
  const Vector7 speed = Vector7::Constant(0.6);  // rad/s, under every joint's limit
  JointMotionShaper streamed(limits), point_to_point(limits);
  streamed.reset(ready_pose());
  point_to_point.reset(ready_pose());
  const double dt = 1e-3, period = 0.05;
  double worst_streamed = 0, worst_point_to_point = 0;
  for (int k = 1; k <= 30; ++k) {  // 1.5 s
    const Vector7 target = ready_pose() + k * period * speed;
    streamed.follow(target, period);
    point_to_point.set_target(target);
    for (int i = 0; i < 50; ++i) {
      streamed.step(dt);
      point_to_point.step(dt);
      const Vector7 v = streamed.velocity();
      for (int j = 0; j < 7; ++j) ASSERT_LE(std::abs(v(j)), limits.velocity(j) + 1e-9);
    }
    // On schedule: at the end of each period the target is due.
    if (k * period >= 0.5) {
      const double streamed_error = (target - streamed.position()).cwiseAbs().maxCoeff();
      const double p2p_error = (target - point_to_point.position()).cwiseAbs().maxCoeff();
      worst_streamed = std::max(worst_streamed, streamed_error);
      worst_point_to_point = std::max(worst_point_to_point, p2p_error);
    }
  }
  EXPECT_LT(worst_streamed, 5e-3);
  EXPECT_GT(worst_point_to_point, 0.08);  // ~0.6 / 6 behind
  // The last target, then nothing more: the streamed shaper comes to rest on it.
  for (int i = 0; i < 2000; ++i) streamed.step(dt);
  EXPECT_TRUE(streamed.settled());
  EXPECT_EQ(streamed.reference_velocity(), Vector7::Zero());
}

// A stream faster than the limits is held to them (it then lags, as it must); a target due now is
// a point-to-point one; bad input is refused by name.
TEST(JointMotionShaper, AStreamKeepsToTheLimitsAndBadInputIsRefused) {
  const MotionLimits limits = MotionLimits::panda(0.5);
  JointMotionShaper shaper(limits);
  shaper.reset(ready_pose());
  Vector7 a_prev = Vector7::Zero();
  for (int k = 1; k <= 20; ++k) {
    shaper.follow(ready_pose() + Vector7::Constant(0.2 * k), 0.05);  // 4 rad/s asked
    for (int i = 0; i < 50; ++i) {
      shaper.step(1e-3);
      for (int j = 0; j < 7; ++j) {
        ASSERT_LE(std::abs(shaper.velocity()(j)), limits.velocity(j) + 1e-9);
        ASSERT_LE(std::abs(shaper.acceleration()(j)), limits.acceleration(j) + 1e-9);
        ASSERT_LE(std::abs(shaper.acceleration()(j) - a_prev(j)) / 1e-3, limits.jerk(j) + 1e-6);
      }
      a_prev = shaper.acceleration();
    }
  }
  shaper.follow(ready_pose(), 0.0);
  EXPECT_EQ(shaper.reference(), ready_pose());
  EXPECT_EQ(shaper.reference_velocity(), Vector7::Zero());
  try {
    shaper.follow(ready_pose(), -0.1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("arrive_in_s"), std::string::npos) << e.what();
  }
  Vector7 bad = ready_pose();
  bad(2) = std::nan("");
  EXPECT_THROW(shaper.follow(bad, 0.05), Error);
  EXPECT_THROW(shaper.set_target(bad), Error);
}

TEST(PalmIk, FollowsAPalmPathContinuously) {
  const PalmIk ik;
  const Vector7 q0 = ready_pose();
  const Pose start = ik.palm_pose(q0);
  Pose goal = start;
  goal.translation() += Vector3(0.1, 0.15, -0.1);
  goal.linear() = Eigen::AngleAxisd(0.4, Vector3::UnitZ()).toRotationMatrix() * start.linear();
  Vector7 q = q0;
  for (int k = 1; k <= 20; ++k) {
    const Pose target = interpolate(start, goal, k / 20.0);
    const PalmIkSolution next = ik.solve(target, q);
    ASSERT_TRUE(next.ok()) << k << ": " << next.message;
    EXPECT_LT((next.q - q).cwiseAbs().maxCoeff(), 0.3) << k;
    EXPECT_LT(pose_distance(ik.palm_pose(next.q), target).translation, 2e-4);
    for (int i = 0; i < 7; ++i) {
      EXPECT_GE(next.q(i), PandaLimits::kQMin[i]);
      EXPECT_LE(next.q(i), PandaLimits::kQMax[i]);
    }
    q = next.q;
  }
}

// Every refusal names its reason and leaves the seed as the target: nothing new is commanded.
TEST(PalmIk, RefusesWhatItCannotMeetWithTheReason) {
  const PalmIk ik;
  const Vector7 q0 = ready_pose();
  const Pose start = ik.palm_pose(q0);

  Pose far = start;
  far.translation() += Vector3(2.0, 0, 0);
  PalmIkSolution r = ik.solve(far, q0);
  EXPECT_EQ(r.failure, ArmTargetFailure::kUnreachable);
  EXPECT_EQ(r.q, q0);
  EXPECT_NE(r.message.find("reaches"), std::string::npos) << r.message;
  // Just inside the reach bound the classification is not "unreachable" (the bound is the arm
  // stretched out, so a target beyond it cannot be met by any configuration).
  EXPECT_GT(ik.reach_m(), 0.9);
  EXPECT_LT(ik.reach_m(), 1.0);

  // The palm turned half a turn about its own axis: the solution exists, but joint 7 would swing
  // by about pi in one 20 Hz step.
  Pose turned = start;
  turned.linear() = start.linear() * Eigen::AngleAxisd(3.0, Vector3::UnitZ()).toRotationMatrix();
  r = ik.solve(turned, q0);
  EXPECT_EQ(r.failure, ArmTargetFailure::kBranchSwitch) << r.message;
  EXPECT_EQ(r.q, q0);

  // Within reach of the shoulder but under the arm's own base, pointing up into it: no solution
  // within the joint limits.
  Pose under = make_pose<double>(Matrix3::Identity(), Vector3(-0.55, 0.0, -0.3));
  r = ik.solve(under, q0);
  EXPECT_EQ(r.failure, ArmTargetFailure::kNoIkSolution) << r.message;
  EXPECT_EQ(r.q, q0);
  EXPECT_STREQ(arm_target_failure_name(ArmTargetFailure::kNoIkSolution), "ik");

  Pose bad = start;
  bad.linear() *= 2.0;
  EXPECT_THROW(ik.solve(bad, q0), Error);
  Vector7 nan_seed = q0;
  nan_seed(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ik.solve(start, nan_seed), Error);
}

// tau = K (q_d - q) - D dq per joint, clipped to the Panda's torque limits.
TEST(JointImpedance, IsTheSpringDamperLawWithinTheTorqueLimits) {
  const JointImpedance g = JointImpedance::panda();
  EXPECT_EQ(g.stiffness(0), 600);
  EXPECT_EQ(g.damping(6), 15);
  const Vector7 q = ready_pose();
  Vector7 q_d = q, dq = Vector7::Zero();
  q_d(1) += 0.01;
  dq(5) = 0.2;
  const Vector7 tau = g.torque(q_d, q, dq);
  for (int i = 0; i < 7; ++i) {
    const double expected = g.stiffness(i) * (q_d(i) - q(i)) - g.damping(i) * dq(i);
    EXPECT_NEAR(tau(i), expected, 1e-12) << i;
  }
  q_d(4) += 1.0;  // 250 N·m asked of a 12 N·m wrist joint
  EXPECT_EQ(g.torque(q_d, q, dq)(4), PandaLimits::kTauMax[4]);
  EXPECT_EQ(g.torque(q, q_d, dq)(4), -PandaLimits::kTauMax[4]);
}

TEST(JointMotionShaper, SettlesAtItsTarget) {
  JointMotionShaper shaper;
  shaper.reset(ready_pose());
  EXPECT_TRUE(shaper.settled());
  shaper.set_target(ready_pose() + Vector7::Constant(0.2));
  EXPECT_FALSE(shaper.settled());
  for (int k = 0; k < 5000; ++k) shaper.step(1e-3);
  EXPECT_TRUE(shaper.settled());
  EXPECT_THROW(MotionLimits::panda(0.0), Error);
}

}  // namespace
