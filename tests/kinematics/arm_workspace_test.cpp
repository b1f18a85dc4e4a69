// The arm's workspace: object poses on or above the table within reach and not tipped over, arm
// and hand configurations above the table top, the palm's speed; each refusal names what and why.
#include <codex/kinematics/arm_workspace.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <gtest/gtest.h>

#include <numbers>

namespace {

using namespace codex;

Vector7 ready_joint_configuration() {
  Vector7 q;
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

// A 10 cm cube resting on its base face: its corners in the object frame.
std::vector<Vector3> cube_corners() {
  std::vector<Vector3> c;
  for (double x : {-0.05, 0.05})
    for (double y : {-0.05, 0.05})
      for (double z : {0.0, 0.1}) c.emplace_back(x, y, z);
  return c;
}

Pose at(double x, double y, double z, const Matrix3& R = Matrix3::Identity()) {
  return make_pose<double>(R, Vector3(x, y, z));
}

TEST(ArmWorkspace, TheLowestPointOfACapsuleIsItsLowerEndMinusItsRadius) {
  KinematicTree tree("base");
  JointSpec j;
  j.name = "j";
  j.parent_link = 0;
  j.axis = Vector3::UnitX();
  tree.add_joint(j, "link");
  KinematicState s = tree.make_state();
  // Turned 90 degrees about x, the capsule along the link's y from 0 to 0.2 points along world z.
  Eigen::VectorXd q(1);
  q << std::numbers::pi / 2;
  tree.forward_kinematics(q, at(0, 0, 1.0), s);
  const std::vector<LinkCapsule> capsule = {{1, Vector3(0, 0, 0), Vector3(0, 0.2, 0), 0.03}};
  EXPECT_NEAR(lowest_capsule_point(capsule, s), 1.0 - 0.03, 1e-12);
  q << -std::numbers::pi / 2;
  tree.forward_kinematics(q, at(0, 0, 1.0), s);
  EXPECT_NEAR(lowest_capsule_point(capsule, s), 1.0 - 0.2 - 0.03, 1e-12);
}

TEST(ArmWorkspace, TheCapsulesBelongToThePandasLinks) {
  const PandaArm arm;
  for (const auto& c : panda_link_capsules()) {
    EXPECT_GE(c.link, 1);
    EXPECT_LE(c.link, 7);
    EXPECT_GT(c.radius, 0.0);
  }
  EXPECT_EQ(panda_flange_sphere().link, arm.flange_link());
}

TEST(ArmWorkspace, AnObjectOnTheTableWithinReachIsInside) {
  const ArmWorkspace w;
  const PalmIk ik;
  const auto corners = cube_corners();
  EXPECT_TRUE(check_object_pose(w, ik, "start", at(0, 0, 0), corners).ok());
  EXPECT_TRUE(check_object_pose(w, ik, "goal", at(0.05, 0.2, 0.15), corners).ok());
  // Tipped by 90 degrees (a tool aimed sideways) is still a goal the arm may hold.
  const Matrix3 side = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitX()).toRotationMatrix();
  EXPECT_TRUE(check_object_pose(w, ik, "goal", at(0, 0, 0.2, side), corners).ok());
}

TEST(ArmWorkspace, RefusesObjectsBelowTheTableOutOfReachOrUpsideDown) {
  const ArmWorkspace w;
  const PalmIk ik;
  const auto corners = cube_corners();
  const auto why = [&](const Pose& T) {
    const WorkspaceCheck c = check_object_pose(w, ik, "the goal pose (goal.json)", T, corners);
    EXPECT_FALSE(c.ok());
    return c.why;
  };
  EXPECT_NE(why(at(0, 0, -0.3)).find("lowest point 0.3 m below the table top"), std::string::npos);
  EXPECT_NE(why(at(0, 0, -1.0)).find("lowest point 1 m below the table top"), std::string::npos);
  EXPECT_NE(why(at(100, 0, 0)).find("from the arm's shoulder; the arm reaches"), std::string::npos);
  EXPECT_NE(why(at(0, 0, 5)).find("the workspace ends at"), std::string::npos);
  const Matrix3 flipped = Eigen::AngleAxisd(std::numbers::pi, Vector3::UnitX()).toRotationMatrix();
  EXPECT_NE(why(at(0, 0, 0.3, flipped)).find("degrees from the vertical"), std::string::npos);
  // The message names the pose it is about.
  EXPECT_NE(why(at(0, 0, -0.3)).find("the goal pose (goal.json)"), std::string::npos);
  // At the tolerance of a measured pose: 4 mm below passes, 6 mm does not.
  EXPECT_TRUE(check_object_pose(w, ik, "start", at(0, 0, -0.004), corners).ok());
  EXPECT_FALSE(check_object_pose(w, ik, "start", at(0, 0, -0.006), corners).ok());
}

TEST(ArmWorkspace, TheReadyPoseIsInsideAndTheTableTopIsAFloorForTheArm) {
  const PalmIk ik;
  ArmWorkspace w;
  const Eigen::VectorXd none;
  EXPECT_TRUE(check_arm_configuration<LeapHand>(w, ik, ready_joint_configuration(), nullptr, none).ok());
  // Raising the table top to just under the arm's lowest point less the clearance keeps it
  // inside; just over it, the arm is refused.
  const KinematicTree& tree = ik.arm().tree();
  KinematicState s = tree.make_state();
  tree.forward_kinematics(ready_joint_configuration(), ik.options().T_world_base, s);
  std::vector<LinkCapsule> all = panda_link_capsules();
  all.push_back(panda_flange_sphere());
  const double lowest = lowest_capsule_point(all, s);
  w.table_top_z_m = lowest - w.arm_clearance_m - 1e-4;
  EXPECT_TRUE(check_arm_configuration<LeapHand>(w, ik, ready_joint_configuration(), nullptr, none).ok());
  w.table_top_z_m = lowest - w.arm_clearance_m + 1e-4;
  const WorkspaceCheck c = check_arm_configuration<LeapHand>(w, ik, ready_joint_configuration(), nullptr, none);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.why.find("over the table top, below the arm's clearance"), std::string::npos);
}

TEST(ArmWorkspace, AnArmReachingDownIntoTheTableIsRefused) {
  const PalmIk ik;
  const ArmWorkspace w;
  // The shoulder pitched forward and the elbow bent: the forearm, the wrist and the flange go
  // down past the table top in front of the base (the flange 12 cm under it).
  Vector7 q = ready_joint_configuration();
  q(1) = 1.5;
  q(3) = -1.0;
  q(5) = 1.5;
  const WorkspaceCheck c = check_arm_configuration<LeapHand>(w, ik, q, nullptr, {});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.why.find("over the table top"), std::string::npos);
  EXPECT_NE(c.why.find("arm joints"), std::string::npos);
}

TEST(ArmWorkspace, TheHandMayTouchTheTableTopButNotGoInto) {
  const LeapHand hand;
  const PalmIk ik;
  ArmWorkspace w;
  w.hand_clearance_m = 0;
  const Eigen::VectorXd q_hand = hand.reference_posture();
  ASSERT_TRUE(check_arm_configuration(w, ik, ready_joint_configuration(), &hand, q_hand).ok());
  // The hand's lowest point at the ready pose, and the table top raised just past it.
  const Pose T_world_palm = ik.palm_pose(ready_joint_configuration());
  auto hs = hand.tree().make_state();
  hand.tree().forward_kinematics(q_hand, T_world_palm, hs);
  const double hand_low = lowest_capsule_point(hand.collision_capsules(), hs);
  w.table_top_z_m = hand_low - 1e-4;
  w.arm_clearance_m = -1.0;  // only the hand is asked here
  EXPECT_TRUE(check_arm_configuration(w, ik, ready_joint_configuration(), &hand, q_hand).ok());
  w.table_top_z_m = hand_low + 1e-3;
  const WorkspaceCheck c = check_arm_configuration(w, ik, ready_joint_configuration(), &hand, q_hand);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.why.find("the hand would reach 0.001 m into the table"), std::string::npos);
}

TEST(ArmWorkspace, ThePalmSpeedIsBounded) {
  ArmWorkspace w;
  w.max_palm_speed_m_s = 1.0;
  EXPECT_TRUE(check_palm_speed(w, at(0, 0, 0.3), at(0.04, 0, 0.3), 0.05).ok());
  const WorkspaceCheck fast = check_palm_speed(w, at(0, 0, 0.3), at(0.06, 0, 0.3), 0.05);
  ASSERT_FALSE(fast.ok());
  EXPECT_NE(fast.why.find("faster than the bound of 1 m/s"), std::string::npos);
  // No time to move: any jump is too fast, staying put is not.
  EXPECT_FALSE(check_palm_speed(w, at(0, 0, 0.3), at(0.001, 0, 0.3), 0.0).ok());
  EXPECT_TRUE(check_palm_speed(w, at(0, 0, 0.3), at(0, 0, 0.3), 0.0).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Pose bad = at(0, 0, 0.3);
  bad.translation().x() = nan;
  EXPECT_FALSE(check_palm_speed(w, at(0, 0, 0.3), bad, 0.05).ok());
}

TEST(ArmWorkspace, BadSettingsAreRefusedByName) {
  ArmWorkspace w;
  w.max_palm_speed_m_s = 0;
  EXPECT_THROW(validate(w), Error);
  try {
    validate(w);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_palm_speed_m_s"), std::string::npos);
  }
  w = {};
  w.max_object_tilt_rad = 4;
  EXPECT_THROW(validate(w), Error);
  w = {};
  w.table_top_z_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(w), Error);
  w = {};
  const PalmIk ik;
  EXPECT_THROW(check_object_pose(w, ik, "start", at(0, 0, 0), {}), Error);
}

}  // namespace
