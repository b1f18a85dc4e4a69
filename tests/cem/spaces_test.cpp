#include <codex/cem/spaces.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

namespace {

TEST(TangentGaussian, EuclideanSamplesMatchMeanAndCovariance) {
  Eigen::VectorXd mean(3);
  mean << 1.0, -2.0, 0.5;
  Eigen::MatrixXd A(3, 3);
  A << 1.0, 0.0, 0.0, 0.5, 0.3, 0.0, -0.2, 0.1, 0.2;
  const Eigen::MatrixXd cov = A * A.transpose();
  codex::TangentGaussian<codex::EuclideanSpace> g(mean, cov);
  std::mt19937_64 gen(201);
  const int n = 40000;
  std::vector<Eigen::VectorXd> samples;
  for (int i = 0; i < n; ++i) samples.push_back(g.sample(gen));
  const auto fit = codex::TangentGaussian<codex::EuclideanSpace>::fit(samples);
  EXPECT_LT((fit.mean() - mean).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LT((fit.covariance() - cov).cwiseAbs().maxCoeff(), 0.03);
}

TEST(TangentGaussian, Se3SamplesMatchMeanAndCovariance) {
  std::mt19937_64 gen(202);
  const codex::Pose mean =
      codex::make_pose<double>(codex::random_rotation(gen), codex::Vector3(0.1, 0.2, 0.3));
  Eigen::VectorXd stds(6);
  stds << 0.02, 0.01, 0.03, 0.1, 0.2, 0.05;
  Eigen::MatrixXd cov = stds.cwiseAbs2().asDiagonal();
  cov(3, 4) = cov(4, 3) = 0.5 * 0.1 * 0.2;  // correlated rotation coordinates
  codex::TangentGaussian<codex::Se3Space> g(mean, cov);
  std::vector<codex::Pose> samples;
  for (int i = 0; i < 40000; ++i) samples.push_back(g.sample(gen));
  const auto fit = codex::TangentGaussian<codex::Se3Space>::fit(samples);
  const auto d = codex::pose_distance(fit.mean(), mean);
  EXPECT_LT(d.translation, 1e-3);
  EXPECT_LT(d.angle, 5e-3);
  const Eigen::MatrixXd rel = (fit.covariance() - cov).cwiseQuotient(stds * stds.transpose());
  EXPECT_LT(rel.cwiseAbs().maxCoeff(), 0.04);
}

TEST(Se3Space, KarcherMeanOfClusteredRotationsIncludingNearHalfTurn) {
  std::mt19937_64 gen(203);
  for (double angle : {0.0, 1.0, M_PI - 0.05, M_PI - 1e-3, M_PI}) {
    const codex::Vector3 axis = codex::random_normal3(gen).normalized();
    const codex::Matrix3 center = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    // Symmetric perturbations about the centre: its Karcher mean is exactly the centre.
    std::vector<codex::Pose> points;
    for (int k = 0; k < 20; ++k) {
      const codex::Vector3 w = 0.2 * codex::random_normal3(gen);
      for (double s : {1.0, -1.0})
        points.push_back(
            codex::make_pose<double>(codex::Matrix3(center * codex::so3_exp(codex::Vector3(s * w))),
                                     codex::Vector3(s, 0, 0)));
    }
    const codex::Pose mean = codex::Se3Space::mean(points);
    EXPECT_LT(codex::rotation_angle(codex::Matrix3(mean.linear().transpose() * center)), 1e-9)
        << "angle " << angle;
    EXPECT_LT(mean.translation().norm(), 1e-12);
    // The naive average of rotation matrices shrinks and, across the half turn, points elsewhere.
  }
}

TEST(TangentGaussian, RejectsBadParameters) {
  using G = codex::TangentGaussian<codex::EuclideanSpace>;
  EXPECT_THROW(G(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Identity(3, 3)), codex::Error);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 2);
  bad(0, 1) = std::nan("");
  EXPECT_THROW(G(Eigen::VectorXd::Zero(2), bad), codex::Error);
  EXPECT_THROW(G::fit(std::vector<Eigen::VectorXd>{}), codex::Error);
  // A collapsed (singular) covariance is allowed: samples equal the mean.
  G collapsed(Eigen::VectorXd::Ones(2), Eigen::MatrixXd::Zero(2, 2));
  std::mt19937_64 gen(1);
  EXPECT_NEAR((collapsed.sample(gen) - Eigen::VectorXd::Ones(2)).norm(), 0.0, 1e-100);
}

}  // namespace
