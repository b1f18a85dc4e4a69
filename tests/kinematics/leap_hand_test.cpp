#include <codex/kinematics/leap_hand.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::LeapFinger;
using codex::LeapHand;
using codex::Pose;
using codex::Vector3;

const std::array<LeapFinger, 4> kFingers = {LeapFinger::kIndex, LeapFinger::kMiddle,
                                            LeapFinger::kRing, LeapFinger::kThumb};

// An independent computation of a finger's tip from the reference table, chaining URDF origins.
Vector3 reference_tip(int f, const Eigen::VectorXd& q) {
  const double h = M_PI / 2;
  const auto origin = [](Vector3 xyz, Vector3 rpy) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) *
                               Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
                               Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
                                  .toRotationMatrix();
    T.topRightCorner<3, 1>() = xyz;
    return T;
  };
  const auto rot = [](double a) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, -Vector3::UnitZ()).toRotationMatrix();
    return T;
  };
  Eigen::Matrix4d T;
  Eigen::Vector4d tip;
  if (f < 3) {
    const double y[3] = {0.0230578, -0.0223922, -0.0678422};
    T = origin({-0.0070952, y[f], -0.0187224}, {h, h, 0}) * rot(q(4 * f + 1)) *
        origin({-0.0122, 0.0381, 0.0145}, {-h, 0, h}) * rot(q(4 * f + 0)) *
        origin({0.015, 0.0143, -0.013}, {h, -h, 0}) * rot(q(4 * f + 2)) *
        origin({0, -0.0361, 0.0002}, {0, 0, 0}) * rot(q(4 * f + 3));
    tip << 0, -0.048, 0.015, 1;
  } else {
    T = origin({-0.0693952, -0.0012422, -0.0216224}, {0, h, 0}) * rot(q(12)) *
        origin({0, 0.0143, -0.013}, {h, -h, 0}) * rot(q(13)) *
        origin({0, 0.0145, -0.017}, {-h, 0, 0}) * rot(q(14)) *
        origin({0, 0.0466, 0.0002}, {0, 0, M_PI}) * rot(q(15));
    tip << 0, -0.060, -0.015, 1;
  }
  return (T * tip).head<3>();
}

TEST(LeapHand, FingertipsAtZeroAndAtLimitsMatchTheReferenceChain) {
  const LeapHand hand;
  auto s = hand.tree().make_state();
  std::vector<Eigen::VectorXd> configs = {Eigen::VectorXd::Zero(16), hand.tree().lower_limits(),
                                          hand.tree().upper_limits()};
  std::mt19937_64 gen(711);
  for (int k = 0; k < 20; ++k) configs.push_back(hand.tree().random_configuration(gen));
  for (const auto& q : configs) {
    hand.tree().forward_kinematics(q, Pose::Identity(), s);
    for (int f = 0; f < 4; ++f)
      EXPECT_NEAR((hand.fingertip_position(s, kFingers[f]) - reference_tip(f, q)).norm(), 0.0,
                  1e-12)
          << "finger " << f;
  }
  // At q = 0 the three fingers are parallel copies offset along the palm's y axis by the MCP
  // offsets.
  hand.tree().forward_kinematics(Eigen::VectorXd::Zero(16), Pose::Identity(), s);
  const Vector3 i0 = hand.fingertip_position(s, LeapFinger::kIndex),
                m0 = hand.fingertip_position(s, LeapFinger::kMiddle);
  EXPECT_NEAR((i0 - m0 - Vector3(0, 0.0230578 + 0.0223922, 0)).norm(), 0.0, 1e-12);
}

TEST(LeapHand, JointLimitsAndOrderFollowMotorIds) {
  const LeapHand hand;
  EXPECT_EQ(hand.tree().num_dofs(), 16);
  EXPECT_NEAR(hand.tree().lower_limits()(1), -0.314, 1e-15);  // index MCP flexion
  EXPECT_NEAR(hand.tree().upper_limits()(0), 1.047, 1e-15);   // index abduction
  EXPECT_NEAR(hand.tree().upper_limits()(13), 2.443, 1e-15);
  EXPECT_NEAR(hand.tree().lower_limits()(15), -1.34, 1e-15);
  for (int m = 0; m < 16; ++m)
    EXPECT_EQ(hand.tree().joint(hand.tree().joint_of_dof(m)).name, std::to_string(m));
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(16, 0, 15);
  const Eigen::VectorXd menagerie = LeapHand::to_menagerie_order(q);
  EXPECT_EQ(menagerie(0), 1.0);  // Menagerie's first index joint is MCP flexion, motor 1
  EXPECT_EQ(menagerie(1), 0.0);
  EXPECT_EQ(LeapHand::from_menagerie_order(menagerie), q);
  EXPECT_THROW(LeapHand::to_menagerie_order(Eigen::VectorXd::Zero(15)), codex::Error);
}

TEST(LeapHand, PadNormalIsTheDirectionOfDistalFlexion) {
  const LeapHand hand;
  auto s = hand.tree().make_state();
  std::mt19937_64 gen(712);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = 0.5 * Eigen::VectorXd::Random(16);
    hand.tree().forward_kinematics(q, Pose::Identity(), s);
    for (int f = 0; f < 4; ++f) {
      const int distal = f < 3 ? 4 * f + 3 : 15;
      codex::KinematicTree::Jacobian J(6, 16);
      hand.tree().point_jacobian(s, hand.fingertip_link(kFingers[f]),
                                 LeapHand::fingertip_point(kFingers[f]), J);
      const Vector3 motion = J.col(distal).head<3>().normalized();
      EXPECT_NEAR(motion.dot(hand.pad_normal_world(s, kFingers[f])), 1.0, 1e-9);
    }
  }
}

TEST(LeapHand, CollisionGeometryCoversEveryLink) {
  const LeapHand hand;
  std::vector<int> count(hand.tree().num_links(), 0);
  for (const auto& c : hand.collision_capsules()) {
    ++count[c.link];
    EXPECT_GT(c.radius, 0.0);
  }
  for (int l = 0; l < hand.tree().num_links(); ++l)
    EXPECT_GE(count[l], 1) << hand.tree().link_name(l);
  EXPECT_EQ(hand.pad_spheres(LeapFinger::kThumb)[0].radius, 0.015);
}

}  // namespace
