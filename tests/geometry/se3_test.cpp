#include <codex/geometry/se3.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace {

using codex::Matrix3;
using codex::Pose;
using codex::Vector3;
using codex::Vector6;
constexpr double kPi = std::numbers::pi;

Vector3 random_unit(std::mt19937_64& gen) { return codex::random_normal3(gen).normalized(); }

// Angles spanning the whole range with extra weight at the delicate ends.
std::vector<double> test_angles() {
  return {0.0, 1e-12, 1e-9, 1e-6, 1e-4,       0.5e-2,     0.99e-2,    1e-2,      1.01e-2,
          0.1, 1.0,   2.0,  3.0,  kPi - 1e-2, kPi - 1e-4, kPi - 1e-6, kPi - 1e-8};
}

TEST(So3, HatVeeRoundTripAndCrossProduct) {
  const Vector3 w(0.3, -1.2, 2.5), v(-0.7, 0.1, 0.4);
  EXPECT_TRUE(codex::vee(codex::hat(w)).isApprox(w));
  EXPECT_TRUE((codex::hat(w) * v).isApprox(w.cross(v)));
  EXPECT_TRUE((codex::hat(w) + codex::hat(w).transpose()).isZero(0.0));
}

TEST(So3, ExpOfLogIsIdentityOverWholeRange) {
  std::mt19937_64 gen(1);
  for (double angle : test_angles()) {
    for (int k = 0; k < 20; ++k) {
      const Vector3 w = angle * random_unit(gen);
      const Matrix3 R = codex::so3_exp(w);
      EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      const Vector3 back = codex::so3_log(R);
      EXPECT_NEAR((back - w).norm(), 0.0, 1e-12) << "angle " << angle;
      EXPECT_NEAR((codex::so3_exp(back) - R).norm(), 0.0, 1e-14);
    }
  }
}

TEST(So3, ExpMatchesAngleAxis) {
  std::mt19937_64 gen(2);
  for (double angle : test_angles()) {
    const Vector3 axis = random_unit(gen);
    const Matrix3 expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_NEAR((codex::so3_exp(angle * axis) - expected).norm(), 0.0, 1e-15);
  }
}

TEST(So3, LogAtExactlyPiIsAHalfTurn) {
  for (const Vector3& axis : std::vector<Vector3>{
           Vector3::UnitX(), Vector3::UnitY(), Vector3::UnitZ(), Vector3(1, 1, 1).normalized()}) {
    const Matrix3 R = 2.0 * axis * axis.transpose() - Matrix3::Identity();
    const Vector3 w = codex::so3_log(R);
    EXPECT_NEAR(w.norm(), kPi, 1e-12);
    EXPECT_NEAR(std::abs(w.normalized().dot(axis)), 1.0, 1e-12);
    EXPECT_NEAR((codex::so3_exp(w) - R).norm(), 0.0, 1e-12);
    EXPECT_NEAR(codex::rotation_angle(R), kPi, 1e-12);
  }
}

TEST(Se3, LogOfExpOverWholeRange) {
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (double angle : test_angles()) {
    for (int k = 0; k < 20; ++k) {
      Vector6 xi;
      xi << u(gen), u(gen), u(gen), angle * random_unit(gen);
      const Pose T = codex::se3_exp(xi);
      const Vector6 back = codex::se3_log(T);
      EXPECT_NEAR((back - xi).norm(), 0.0, 1e-9 * (1.0 + 1.0 / (kPi - angle + 1e-3)))
          << "angle " << angle;
      EXPECT_NEAR((codex::se3_exp(back).matrix() - T.matrix()).norm(), 0.0, 1e-12);
    }
  }
}

TEST(Se3, ExpOfLogForRandomPoses) {
  std::mt19937_64 gen(4);
  for (int k = 0; k < 500; ++k) {
    const Pose T =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    EXPECT_NEAR((codex::se3_exp(codex::se3_log(T)).matrix() - T.matrix()).norm(), 0.0, 1e-12);
  }
}

TEST(Se3, ExpOfPureTranslationAndMatchesMatrixExponentialSeries) {
  Vector6 xi;
  xi << 1.0, 2.0, 3.0, 0.0, 0.0, 0.0;
  EXPECT_TRUE(codex::se3_exp(xi).translation().isApprox(Vector3(1, 2, 3)));
  // Against the truncated power series of the 4x4 twist matrix.
  xi << 0.3, -0.2, 0.5, 0.4, -0.8, 0.6;
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = codex::hat(xi.tail<3>());
  X.topRightCorner<3, 1>() = xi.head<3>();
  Eigen::Matrix4d sum = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  for (int n = 1; n < 40; ++n) {
    term = term * X / n;
    sum += term;
  }
  EXPECT_NEAR((codex::se3_exp(xi).matrix() - sum).norm(), 0.0, 1e-13);
}

TEST(Se3, CompositionAndInverseIdentities) {
  std::mt19937_64 gen(5);
  for (int k = 0; k < 100; ++k) {
    const Pose A =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const Pose B =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const Pose C =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    EXPECT_TRUE((A * codex::inverse(A)).matrix().isIdentity(1e-12));
    EXPECT_TRUE((codex::inverse(A) * A).matrix().isIdentity(1e-12));
    EXPECT_TRUE(codex::inverse(A * B).matrix().isApprox(
        (codex::inverse(B) * codex::inverse(A)).matrix(), 1e-12));
    EXPECT_TRUE(((A * B) * C).matrix().isApprox((A * (B * C)).matrix(), 1e-12));
    EXPECT_TRUE(codex::inverse(A).matrix().isApprox(A.matrix().inverse(), 1e-12));
  }
}

TEST(Se3, InterpolationEndpointsAndMidpoint) {
  std::mt19937_64 gen(6);
  for (int k = 0; k < 50; ++k) {
    const Pose A =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const Pose B =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    EXPECT_TRUE(codex::interpolate(A, B, 0.0).matrix().isApprox(A.matrix(), 1e-12));
    EXPECT_TRUE(codex::interpolate(A, B, 1.0).matrix().isApprox(B.matrix(), 1e-10));
    const Pose M = codex::interpolate(A, B, 0.5);
    const auto dA = codex::pose_distance(A, M), dB = codex::pose_distance(M, B);
    EXPECT_NEAR(dA.translation, dB.translation, 1e-12);
    EXPECT_NEAR(dA.angle, dB.angle, 1e-9);
    EXPECT_NEAR(dA.angle + dB.angle, codex::pose_distance(A, B).angle, 1e-9);
    EXPECT_TRUE(codex::interpolate_screw(A, B, 1.0).matrix().isApprox(B.matrix(), 1e-10));
    EXPECT_TRUE(codex::interpolate_screw(A, B, 0.0).matrix().isApprox(A.matrix(), 1e-12));
  }
}

TEST(Se3, PoseDistanceIsInvariantUnderLeftMultiplication) {
  std::mt19937_64 gen(7);
  for (int k = 0; k < 50; ++k) {
    const Pose A =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const Pose B =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const Pose G =
        codex::make_pose<double>(codex::random_rotation(gen), codex::random_normal3(gen));
    const auto d0 = codex::pose_distance(A, B), d1 = codex::pose_distance(G * A, G * B);
    EXPECT_NEAR(d0.translation, d1.translation, 1e-12);
    EXPECT_NEAR(d0.angle, d1.angle, 1e-9);
  }
}

TEST(Se3, RequireRigidRejectsBadPoses) {
  Pose T = Pose::Identity();
  EXPECT_NO_THROW(codex::require_rigid("T_world_object", T));
  T.matrix()(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(codex::require_rigid("T_world_object", T), codex::Error);
  T = Pose::Identity();
  T.linear() *= 2.0;
  try {
    codex::require_rigid("T_world_object", T);
    FAIL() << "a scaled rotation was accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("T_world_object"), std::string::npos);
  }
}

}  // namespace
