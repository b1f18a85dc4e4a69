#include <codex/rl/normalizer.hpp>

#include <gtest/gtest.h>

namespace {

TEST(RunningMeanStd, MergeEqualsStatisticsOfConcatenatedData) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(3, 17) * 2.0,
                        b = Eigen::MatrixXd::Random(3, 40) + Eigen::MatrixXd::Constant(3, 40, 5.0);
  codex::RunningMeanStd rms(3, 0.0 + 1e-300);
  rms.update(a);
  rms.update(b);
  Eigen::MatrixXd all(3, 57);
  all << a, b;
  const Eigen::VectorXd mean = all.rowwise().mean();
  const Eigen::VectorXd var = (all.colwise() - mean).rowwise().squaredNorm() / 57.0;
  EXPECT_NEAR((rms.mean() - mean).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((rms.var() - var).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(rms.count(), 57.0, 1e-9);
}

TEST(RunningMeanStd, NormalisesAndClips) {
  codex::RunningMeanStd rms(1, 1e-300);
  Eigen::MatrixXd x(1, 4);
  x << 1, 2, 3, 4;
  rms.update(x);
  const Eigen::MatrixXd n = rms.normalize(x);
  EXPECT_NEAR(n.mean(), 0.0, 1e-12);
  Eigen::MatrixXd far(1, 1);
  far << 1e6;
  EXPECT_EQ(rms.normalize(far)(0, 0), 10.0);
  EXPECT_THROW(rms.update(Eigen::MatrixXd::Zero(2, 3)), codex::Error);
}

TEST(RewardScaler, DividesByTheStdOfTheDiscountedReturn) {
  codex::RewardScaler scaler(1, 0.5);
  Eigen::Array<bool, Eigen::Dynamic, 1> done(1);
  done << false;
  Eigen::VectorXd r(1);
  r << 2.0;
  scaler.scale(r, done);
  const Eigen::VectorXd out = scaler.scale(r, done);  // return now 0.5 * 2 + 2 = 3
  EXPECT_NEAR(scaler.returns()(0), 3.0, 1e-15);
  EXPECT_NEAR(out(0), 2.0 / std::sqrt(scaler.statistics().var()(0) + 1e-8), 1e-12);
  done << true;
  scaler.scale(r, done);
  EXPECT_EQ(scaler.returns()(0), 0.0);  // reset at the end of an episode
}

}  // namespace
