#include <codex/cem/cem_proposer.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include "../support/objectives.hpp"

namespace {

using codex::testing::FunctionScorer;

TEST(GaussianCem, SolvesTenDimensionalSphere) {
  const int n = 10;
  FunctionScorer scorer(codex::testing::sphere);
  // Covariance momentum keeps CEM from collapsing before the mean arrives (seen at 0: stalls at f ~
  // 1).
  codex::CemOptions options;
  options.elite_fraction = 0.2;
  options.covariance_momentum = 0.7;
  codex::GaussianProposer proposer(Eigen::VectorXd::Constant(n, 3.0),
                                   4.0 * Eigen::MatrixXd::Identity(n, n), options);
  codex::SearchOptions search;
  search.rounds = 200;
  search.proposals_per_round = 50;  // budget: 10,001 evaluations (about 5,500 needed)
  codex::Rng gen(101);
  const auto result = codex::cross_entropy_search<Eigen::VectorXd>(
      Eigen::VectorXd::Constant(n, 3.0), proposer, scorer, search, gen);
  EXPECT_LT(-result.best.score.value, 1e-8) << "f = " << -result.best.score.value;
}

TEST(GaussianCem, SolvesFourDimensionalRosenbrock) {
  const int n = 4;
  FunctionScorer scorer(codex::testing::rosenbrock);
  codex::CemOptions options;
  options.elite_fraction = 0.2;
  options.covariance_momentum = 0.9;  // slow adaptation follows the curved valley
  codex::GaussianProposer proposer(Eigen::VectorXd::Zero(n), Eigen::MatrixXd::Identity(n, n),
                                   options);
  codex::SearchOptions search;
  search.rounds = 600;
  search.proposals_per_round = 50;  // budget: 30,001 evaluations (8,500-12,000 needed over 5 seeds)
  codex::Rng gen(102);
  const auto result = codex::cross_entropy_search<Eigen::VectorXd>(Eigen::VectorXd::Zero(n),
                                                                   proposer, scorer, search, gen);
  EXPECT_LT(-result.best.score.value, 1e-4) << "f = " << -result.best.score.value;
}

TEST(Se3Cem, RecoversAHiddenPose) {
  std::mt19937_64 hidden_gen(103);
  const codex::Pose target =
      codex::make_pose<double>(codex::random_rotation(hidden_gen), codex::Vector3(0.4, -0.2, 0.3));
  const codex::Pose start = codex::perturb_pose(target, 0.1, 0.6, hidden_gen);
  codex::testing::PoseDistanceScorer scorer(target);
  Eigen::VectorXd stds(6);
  stds << 0.1, 0.1, 0.1, 0.6, 0.6, 0.6;
  codex::CemOptions options;
  options.elite_fraction = 0.2;
  options.covariance_momentum = 0.7;
  codex::Se3GaussianProposer proposer(start, stds.cwiseAbs2().asDiagonal(), options);
  codex::SearchOptions search;
  search.rounds = 150;
  search.proposals_per_round = 50;
  codex::Rng gen(104);
  const auto result = codex::cross_entropy_search(start, proposer, scorer, search, gen);
  const auto d = codex::pose_distance(result.best.candidate, target);
  EXPECT_LT(d.translation, 1e-3);
  EXPECT_LT(d.angle, 0.5 * M_PI / 180.0);
}

TEST(GaussianCem, StdFloorBoundsAndMomentum) {
  FunctionScorer scorer(codex::testing::sphere);
  codex::CemOptions options;
  options.std_floor = 0.05;
  options.lower = Eigen::VectorXd::Constant(2, 0.5);
  options.upper = Eigen::VectorXd::Constant(2, 2.0);
  codex::GaussianProposer proposer(Eigen::VectorXd::Constant(2, 1.0),
                                   Eigen::MatrixXd::Identity(2, 2), options);
  codex::SearchOptions search;
  search.rounds = 30;
  search.proposals_per_round = 40;
  codex::Rng gen(105);
  const auto result = codex::cross_entropy_search<Eigen::VectorXd>(
      Eigen::VectorXd::Constant(2, 1.0), proposer, scorer, search, gen);
  for (const auto& e : result.history) {
    EXPECT_TRUE((e.candidate.array() >= 0.5).all() && (e.candidate.array() <= 2.0).all());
  }
  // The optimum within the bounds is the corner (0.5, 0.5); the floor keeps the std at 0.05.
  EXPECT_NEAR(result.best.candidate(0), 0.5, 0.02);
  const Eigen::VectorXd stds = proposer.distribution().covariance().diagonal().cwiseSqrt();
  EXPECT_GE(stds.minCoeff(), 0.05 - 1e-12);

  // Full momentum freezes the distribution.
  codex::CemOptions frozen;
  frozen.mean_momentum = 1.0;
  frozen.covariance_momentum = 1.0;
  codex::GaussianProposer still(Eigen::VectorXd::Constant(2, 1.0), Eigen::MatrixXd::Identity(2, 2),
                                frozen);
  codex::cross_entropy_search<Eigen::VectorXd>(Eigen::VectorXd::Constant(2, 1.0), still, scorer,
                                               search, gen);
  EXPECT_NEAR((still.distribution().mean() - Eigen::VectorXd::Constant(2, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((still.distribution().covariance() - Eigen::MatrixXd::Identity(2, 2)).norm(), 0.0,
              1e-12);
}

TEST(GaussianCem, BadOptionsAreRejected) {
  const auto make = [](codex::CemOptions o) {
    return codex::GaussianProposer(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Identity(2, 2), o);
  };
  codex::CemOptions o;
  o.elite_fraction = 0.0;
  EXPECT_THROW(make(o), codex::Error);
  o = {};
  o.mean_momentum = 1.5;
  EXPECT_THROW(make(o), codex::Error);
  o = {};
  o.lower = Eigen::VectorXd::Ones(2);
  EXPECT_THROW(make(o), codex::Error);  // upper missing
  EXPECT_THROW(codex::GaussianProposer(Eigen::VectorXd::Constant(2, std::nan("")),
                                       Eigen::MatrixXd::Identity(2, 2)),
               codex::Error);
  EXPECT_THROW(codex::GaussianProposer(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Identity(3, 3)),
               codex::Error);
}

}  // namespace
