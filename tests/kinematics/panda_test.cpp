#include <codex/geometry/so3_sampling.hpp>
#include <codex/kinematics/panda.hpp>

#include <gtest/gtest.h>

namespace {

using codex::PandaArm;
using codex::Pose;
using codex::Vector3;

// Craig's modified DH chained directly as 4x4 matrices: an independent check of the tree.
Eigen::Matrix4d dh_chain(const Eigen::VectorXd& q) {
  const double h = M_PI / 2;
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double alpha[8] = {0, -h, h, h, -h, h, h, 0};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 8; ++i) {
    const double th = i < 7 ? q(i) : 0.0;
    const double ca = std::cos(alpha[i]), sa = std::sin(alpha[i]), ct = std::cos(th),
                 st = std::sin(th);
    Eigen::Matrix4d A;
    A << ct, -st, 0, a[i], st * ca, ct * ca, -sa, -sa * d[i], st * sa, ct * sa, ca, ca * d[i], 0, 0,
        0, 1;
    T = T * A;
  }
  return T;
}

Eigen::VectorXd random_q(const PandaArm& arm, std::mt19937_64& gen) {
  return arm.tree().random_configuration(gen);
}

TEST(Panda, FlangeAtZeroIsAtTheDatasheetPosition) {
  const PandaArm arm;
  EXPECT_NEAR(
      (arm.flange_pose(Eigen::VectorXd::Zero(7)).translation() - Vector3(0.088, 0, 0.926)).norm(),
      0.0, 1e-12);
}

TEST(Panda, ForwardKinematicsAgreesWithTheDhProduct) {
  const PandaArm arm;
  std::mt19937_64 gen(721);
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd q = random_q(arm, gen);
    EXPECT_NEAR((arm.flange_pose(q).matrix() - dh_chain(q)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  }
}

TEST(Panda, InverseKinematicsRoundTrips) {
  const Pose mount = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(M_PI / 4, Vector3::UnitZ())), Vector3(0, 0, 0.1));
  const PandaArm arm(mount);
  std::mt19937_64 gen(722);
  int solved = 0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::VectorXd q_true = random_q(arm, gen);
    const Pose target = arm.hand_pose(q_true);
    // Start from a nearby-but-different configuration, as a controller tracking a target would.
    const Eigen::VectorXd q0 =
        arm.tree().clamp_to_limits(q_true + 0.3 * Eigen::VectorXd::Random(7));
    const auto r = arm.inverse_kinematics(target, q0, gen);
    EXPECT_TRUE(arm.tree().within_limits(r.q));
    if (r.success) {
      ++solved;
      const auto d = codex::pose_distance(arm.hand_pose(r.q), target);
      EXPECT_LT(d.translation, 1e-4);
      EXPECT_LT(d.angle, 1e-3);
    }
  }
  EXPECT_GE(solved, 38);
}

TEST(Panda, UnreachableTargetsFailHonestly) {
  const PandaArm arm;
  std::mt19937_64 gen(723);
  codex::IkOptions o;
  o.restarts = 2;
  const Pose far = codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(2.0, 0, 0.5));
  const auto r = arm.inverse_kinematics(far, Eigen::VectorXd::Zero(7), gen, o);
  EXPECT_FALSE(r.success);
  EXPECT_GT(r.position_error_m, 0.5);
  EXPECT_TRUE(arm.tree().within_limits(r.q));
  EXPECT_THROW(arm.inverse_kinematics(far, Eigen::VectorXd::Zero(6), gen), codex::Error);
}

}  // namespace
