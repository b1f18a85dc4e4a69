#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

namespace {

constexpr double kPiRadians = std::numbers::pi;

// Under the Haar measure the rotation angle has density (1 - cos t) / pi on [0, pi], so its CDF is
// (t - sin t) / pi. A Kolmogorov–Smirnov statistic over many samples must be small.
TEST(RandomRotation, AngleFollowsHaarDistribution) {
  std::mt19937_64 gen(11);
  const int n = 20000;
  std::vector<double> angles(n);
  for (auto& a : angles) a = codex::rotation_angle(codex::random_rotation(gen));
  std::sort(angles.begin(), angles.end());
  double ks = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = (angles[i] - std::sin(angles[i])) / kPiRadians;
    ks = std::max({ks, std::abs(cdf - double(i) / n), std::abs(cdf - double(i + 1) / n)});
  }
  // 99.9 % critical value of the KS statistic is 1.95 / sqrt(n).
  EXPECT_LT(ks, 1.95 / std::sqrt(double(n)));
}

// Uniform rotations send a fixed axis to a point uniform on the sphere: each coordinate has mean 0
// and variance 1/3, and the mean rotation matrix is zero.
TEST(RandomRotation, MomentsMatchUniformDistribution) {
  std::mt19937_64 gen(12);
  const int n = 20000;
  codex::Matrix3 mean = codex::Matrix3::Zero();
  codex::Vector3 second = codex::Vector3::Zero();
  for (int i = 0; i < n; ++i) {
    const codex::Matrix3 R = codex::random_rotation(gen);
    EXPECT_NEAR((R.transpose() * R - codex::Matrix3::Identity()).norm(), 0.0, 1e-13);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-13);
    mean += R / n;
    second += R.col(2).cwiseAbs2() / n;
  }
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.03);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(second(k), 1.0 / 3.0, 0.015);
}

TEST(RandomRotation, SameSeedSameRotations) {
  std::mt19937_64 a(99), b(99);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(codex::random_rotation(a), codex::random_rotation(b));
}

TEST(Perturbation, TangentSpaceSpreadMatchesSigma) {
  std::mt19937_64 gen(13);
  const codex::Matrix3 R0 = codex::random_rotation(gen);
  const double sigma = 0.01;
  const int n = 20000;
  codex::Vector3 var = codex::Vector3::Zero();
  codex::Vector3 mean = codex::Vector3::Zero();
  for (int i = 0; i < n; ++i) {
    const codex::Vector3 w =
        codex::so3_log(R0.transpose() * codex::perturb_rotation(R0, sigma, gen));
    mean += w / n;
    var += w.cwiseAbs2() / n;
  }
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 4.0 * sigma / std::sqrt(double(n)));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::sqrt(var(k)), sigma, 0.03 * sigma);
}

TEST(Perturbation, PosePerturbationAndBadSigma) {
  std::mt19937_64 gen(14);
  const codex::Pose T = codex::Pose::Identity();
  const codex::Pose P = codex::perturb_pose(T, 0.0, 0.0, gen);
  EXPECT_TRUE(P.matrix().isApprox(T.matrix()));
  EXPECT_THROW(codex::perturb_pose(T, -1.0, 0.1, gen), codex::Error);
  EXPECT_THROW(codex::perturb_rotation(T.linear(), std::nan(""), gen), codex::Error);
}

}  // namespace
