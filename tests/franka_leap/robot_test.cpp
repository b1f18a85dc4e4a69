// The Franka + LEAP Hardware type running the primitive in dry-run and against the simulated
// Dynamixel bus (the arm's motion path itself is tested with the library:
// tests/kinematics/arm_motion_test.cpp).
#include "../../examples/franka_leap/franka_leap_robot.hpp"
#include "../../examples/franka_leap/leap_hand_driver.hpp"
#include "virtual_dynamixel_bus.hpp"

#include <codex/env/executor.hpp>

#include <gtest/gtest.h>

#include <random>
#include <sstream>

namespace {

using namespace codex;
using namespace codex::franka_leap;

static_assert(Hardware<FrankaLeapRobot<DryRunArm, DryRunHand>>);
static_assert(Hardware<FrankaLeapRobot<DryRunArm, dynamixel::LeapHandDriver>>);

Vector7 ready_pose() {
  Vector7 q;
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

struct PrimitiveSetup {
  LeapHand hand;
  GraspMoveActuatePrimitive primitive{hand};
  PrimitiveCandidate candidate;
  PrimitiveTask task;
  Pose T_object = make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.05));
  PrimitiveSetup() {
    // Palm down above the object, as the arm at its ready pose holds the hand on codex's mount
    // (leap_palm_on_panda_flange): the approach needs no half turn of the wrist.
    candidate.T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.16));
    candidate.q = Eigen::VectorXd::Constant(16, 0.3);
    candidate.actuation_finger = LeapFinger::kIndex;
    task.T_world_object_goal = make_pose<double>(Matrix3::Identity(), Vector3(0.05, 0.1, 0.15));
    // The actuation point at the candidate's index contact (the press aims at p_act).
    auto st = hand.tree().make_state();
    hand.tree().forward_kinematics(candidate.q, candidate.T_object_palm, st);
    task.p_act_object = hand.fingertip_position(st, LeapFinger::kIndex);
    task.d_act_object = Vector3(-1, 0, 0);
  }
};

TEST(FrankaLeapRobot, DryRunLogsEveryCommandAndMovesNothingReal) {
  PrimitiveSetup s;
  std::ostringstream log;
  DryRunArm arm(ready_pose(), &log);
  DryRunHand hand(&log);
  hand.start();
  FrankaLeapRobot robot(arm, hand);
  robot.set_object_pose(s.T_object);
  const auto result =
      execute_primitive(robot, s.primitive, s.candidate, PrimitiveParameters{}, s.task);
  const std::string text = log.str();
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("arm target"), result.targets.size());  // one arm target per primitive target
  EXPECT_GE(count("hand target"), result.targets.size());
  // The arm reached the last palm target (its shaper had time to settle in the last stage).
  EXPECT_LT(pose_distance(robot.palm_pose(), result.targets.back().T_world_palm).translation, 0.01);
  EXPECT_TRUE(std::isnan(robot.mechanism_displacement()));  // not measured without a sensor
  EXPECT_FALSE(arm.stopped);
}

// A palm target the arm cannot meet is refused as a HardwareError naming the arm, and no arm
// target is sent.
TEST(FrankaLeapRobot, AnUnreachablePalmTargetIsRefusedAndNothingIsSent) {
  std::ostringstream log;
  DryRunArm arm(ready_pose(), &log);
  DryRunHand hand;
  hand.start();
  FrankaLeapRobot robot(arm, hand);
  Pose far = robot.palm_pose();
  far.translation() += Vector3(2.0, 0, 0);
  try {
    robot.command(far, Eigen::VectorXd::Zero(16));
    FAIL() << "accepted an unreachable palm target";
  } catch (const HardwareError& e) {
    EXPECT_EQ(e.device(), "franka");
    EXPECT_NE(std::string(e.what()).find("reaches"), std::string::npos) << e.what();
  }
  EXPECT_EQ(robot.arm_target(), ready_pose());
  EXPECT_EQ(log.str().find("arm target"), std::string::npos) << log.str();
}

// A palm target the arm can reach but that would take the hand into the table, or the arm's
// flange below its clearance, is refused by the workspace check before anything is sent.
TEST(FrankaLeapRobot, ATargetIntoTheTableIsRefusedAndNothingIsSent) {
  std::ostringstream log;
  DryRunArm arm(ready_pose(), &log);
  DryRunHand hand;
  hand.start();
  FrankaLeapRobot robot(arm, hand);
  // Palm down (as at the ready pose), lowered 1 cm per 50 ms target: the hand's fingers, 10.7 cm
  // below the palm in the reference posture, reach the table top with the palm at 10.7 cm, and the
  // first target that takes them deeper than the workspace's 1.5 cm allowance is refused.
  const Eigen::VectorXd q_hand = LeapHand().reference_posture();
  Pose T = robot.palm_pose();
  Vector7 last_sent = robot.arm_target();
  double refused_at_z = -1;
  for (int k = 0; k < 60 && refused_at_z < 0; ++k) {
    T.translation().z() -= 0.01;
    try {
      robot.command(T, q_hand);
      robot.advance(0.05);
      last_sent = robot.arm_target();
    } catch (const HardwareError& e) {
      EXPECT_EQ(e.device(), "workspace") << e.what();
      EXPECT_NE(std::string(e.what()).find("into the table"), std::string::npos) << e.what();
      refused_at_z = T.translation().z();
    }
  }
  EXPECT_GT(refused_at_z, 0.107 - 0.015 - 0.011);
  EXPECT_LT(refused_at_z, 0.107 - 0.015 + 0.001);
  // Nothing of the refused target was sent: the arm holds the last accepted one.
  log.str("");
  robot.advance(0.05);
  EXPECT_EQ(robot.arm_target(), last_sent);
  EXPECT_EQ(log.str().find("arm target"), std::string::npos) << log.str();
}

// A target accepted by command() is sent by advance(dt) only if the palm gets there within the
// workspace's speed bound.
TEST(FrankaLeapRobot, ATargetTooFastForItsTimeIsRefusedAndNothingIsSent) {
  std::ostringstream log;
  DryRunArm arm(ready_pose(), &log);
  DryRunHand hand;
  hand.start();
  RobotOptions options;
  options.workspace.max_palm_speed_m_s = 1.0;
  FrankaLeapRobot robot(arm, hand, options);
  Pose next = robot.palm_pose();
  next.translation() += Vector3(0, 0.03, 0);
  robot.command(next, Eigen::VectorXd::Zero(16));
  try {
    robot.advance(0.02);  // 3 cm in 20 ms: 1.5 m/s
    FAIL() << "sent a palm target faster than the bound";
  } catch (const HardwareError& e) {
    EXPECT_EQ(e.device(), "workspace");
    EXPECT_NE(std::string(e.what()).find("faster than the bound of 1 m/s"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(robot.arm_target(), ready_pose());
  EXPECT_EQ(log.str().find("arm target"), std::string::npos) << log.str();
  // The same target with the time it needs is sent.
  robot.command(next, Eigen::VectorXd::Zero(16));
  robot.advance(0.05);
  EXPECT_NE(robot.arm_target(), ready_pose());
  EXPECT_NE(log.str().find("arm target"), std::string::npos);
}

TEST(FrankaLeapRobot, RunsThePrimitiveOnTheSimulatedBusAndStopsWhenTheBusIsLost) {
  PrimitiveSetup s;
  codex::testing::VirtualDynamixelBus bus_sim;
  dynamixel::SerialPort port(bus_sim.device(), 1000000);
  dynamixel::DynamixelBus bus(port);
  dynamixel::LeapHandDriver hand(bus);
  DryRunArm arm(ready_pose());
  FrankaLeapRobot robot(arm, hand);
  robot.set_object_pose(s.T_object);
  // Not started: the executor refuses before moving.
  EXPECT_THROW(
      execute_primitive(robot, s.primitive, s.candidate, PrimitiveParameters{}, s.task),
      HardwareError);
  hand.start();
  const auto result =
      execute_primitive(robot, s.primitive, s.candidate, PrimitiveParameters{}, s.task);
  // The servos hold the last (clipped, rate-limited) hand target.
  const Eigen::VectorXd q_last = hand.last_target();
  for (int id = 0; id < 16; ++id)
    EXPECT_EQ(bus_sim.value(id, dynamixel::Xc330::kGoalPosition, 4),
              static_cast<std::uint32_t>(dynamixel::sim_angle_to_ticks(q_last(id))));
  EXPECT_LT((robot.joint_positions() - q_last).cwiseAbs().maxCoeff(), 2e-3);
  (void)result;

  // Unplug servo 9 mid-run: the run fails naming it, the arm is stopped, torque is off.
  hand.start();
  arm.stopped = false;
  bus_sim.remove_servo(9);
  try {
    execute_primitive(robot, s.primitive, s.candidate, PrimitiveParameters{}, s.task);
    FAIL();
  } catch (const dynamixel::DynamixelError& e) {
    EXPECT_EQ(e.servo_id(), 9);
  }
  EXPECT_TRUE(arm.stopped);
  EXPECT_EQ(bus_sim.value(3, dynamixel::Xc330::kTorqueEnable, 1), 0u);
}

// Whatever the candidate and the action ask (joint angles far outside the limits, random
// offsets), no hand or arm target the robot sends leaves the joint limits.
TEST(FrankaLeapRobot, NoTargetLeavesTheJointLimitsWhateverTheInput) {
  PrimitiveSetup s;
  const LeapHand& hand_model = s.hand;
  const Eigen::VectorXd lo = hand_model.tree().lower_limits(), hi = hand_model.tree().upper_limits();
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  int runs_completed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::ostringstream log;
    DryRunArm arm(ready_pose(), &log);
    DryRunHand hand(&log);
    hand.start();
    FrankaLeapRobot robot(arm, hand);
    robot.set_object_pose(s.T_object);
    PrimitiveCandidate c = s.candidate;
    for (int j = 0; j < 16; ++j) c.q(j) = u(gen);  // mostly outside [lower, upper]
    PrimitiveParameters p;
    for (int j = 0; j < 16; ++j) p.delta_j_grasp(j) = u(gen);
    try {
      execute_primitive(robot, s.primitive, c, p, s.task);
      ++runs_completed;
    } catch (const HardwareError&) {
      // an unreachable palm target stops the run; what was sent before must still be in limits
    }
    std::istringstream lines(log.str());
    std::string line;
    int hand_targets = 0, arm_targets = 0;
    while (std::getline(lines, line)) {
      std::istringstream in(line);
      std::string kind, word;
      in >> kind >> word;
      std::vector<double> v;
      for (double x; in >> x;) v.push_back(x);
      if (kind == "hand") {
        ASSERT_EQ(v.size(), 16u) << line;
        for (int j = 0; j < 16; ++j) {
          ASSERT_GE(v[j], lo(j) - 1e-5) << "joint " << j << ": " << line;
          ASSERT_LE(v[j], hi(j) + 1e-5) << "joint " << j << ": " << line;
        }
        ++hand_targets;
      } else if (kind == "arm") {
        ASSERT_EQ(v.size(), 7u) << line;
        for (int i = 0; i < 7; ++i) {
          ASSERT_GE(v[i], PandaLimits::kQMin[i] - 1e-5) << line;
          ASSERT_LE(v[i], PandaLimits::kQMax[i] + 1e-5) << line;
        }
        ++arm_targets;
      }
    }
    EXPECT_GT(hand_targets, 0);
    EXPECT_GT(arm_targets, 0);
  }
  EXPECT_GT(runs_completed, 0);  // the check above covered whole runs, not only early failures
}

}  // namespace
