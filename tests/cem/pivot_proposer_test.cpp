#include <codex/cem/pivot_proposer.hpp>

#include <gtest/gtest.h>

#include "../support/objectives.hpp"

namespace {

using Vec = Eigen::VectorXd;

TEST(PivotProposer, OnePickGivesMeanAtThePickWithTheFloor) {
  codex::PivotOptions options;
  options.std_floor = 0.01;
  codex::PivotProposer<codex::EuclideanSpace> p(Vec::Zero(2), Eigen::MatrixXd::Identity(2, 2),
                                                codex::choose_top_scores<Vec>(1), options);
  codex::History<Vec> h;
  h.push_back({Vec::Zero(2), codex::Score::of(0.0), 0, 0});
  codex::Rng gen(301);
  const auto first = p.propose(h, 5, gen);
  for (int i = 0; i < 5; ++i) h.push_back({first[i], codex::Score::of(-first[i].norm()), 1, i});
  p.propose(h, 5, gen);
  int best = 1;
  for (int i = 2; i <= 5; ++i)
    if (h[i].score.value > h[best].score.value) best = i;
  EXPECT_NEAR((p.distribution().mean() - h[best].candidate).norm(), 0.0, 1e-15);
  EXPECT_NEAR(p.distribution().covariance()(0, 0), 1e-4, 1e-18);
}

TEST(PivotProposer, NoValidPickResetsToTheInitialDistribution) {
  codex::PivotProposer<codex::EuclideanSpace> p(Vec::Constant(2, 5.0),
                                                4.0 * Eigen::MatrixXd::Identity(2, 2),
                                                codex::choose_top_scores<Vec>(3));
  codex::History<Vec> h;
  h.push_back({Vec::Zero(2), codex::Score::of(0.0), 0, 0});
  codex::Rng gen(302);
  auto cand = p.propose(h, 4, gen);
  for (int i = 0; i < 4; ++i) h.push_back({cand[i], codex::Score::of(1.0 + i), 1, i});
  p.propose(h, 4, gen);
  EXPECT_GT((p.distribution().mean() - Vec::Constant(2, 5.0)).norm(), 1e-6);  // fitted to picks
  for (int i = 0; i < 4; ++i)
    h.push_back({cand[i], codex::Score::failed("VLM picked nothing"), 2, i});
  p.propose(h, 4, gen);
  EXPECT_EQ(p.resets(), 1);
  EXPECT_NEAR((p.distribution().mean() - Vec::Constant(2, 5.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.distribution().covariance() - 4.0 * Eigen::MatrixXd::Identity(2, 2)).norm(), 0.0,
              1e-15);
}

TEST(PivotProposer, ImprovesASphereWithinThePapersThreeRounds) {
  codex::testing::FunctionScorer scorer(codex::testing::sphere);
  codex::PivotProposer<codex::EuclideanSpace> p(
      Vec::Constant(3, 1.0), Eigen::MatrixXd::Identity(3, 3), codex::choose_top_scores<Vec>(3));
  codex::SearchOptions search;
  search.rounds = 3;
  search.proposals_per_round = 25;
  codex::Rng gen(303);
  const auto result =
      codex::cross_entropy_search<Vec>(Vec::Constant(3, 1.0), p, scorer, search, gen);
  EXPECT_LT(-result.best.score.value, 0.5 * codex::testing::sphere(Vec::Constant(3, 1.0)));
}

TEST(PivotProposer, ChooserIndicesOutOfRangeAreIgnored) {
  codex::PivotProposer<codex::EuclideanSpace> p(Vec::Zero(1), Eigen::MatrixXd::Identity(1, 1),
                                                [](const codex::History<Vec>&) {
                                                  return std::vector<int>{-3, 99};
                                                });
  codex::History<Vec> h{{Vec::Zero(1), codex::Score::of(0.0), 0, 0},
                        {Vec::Ones(1), codex::Score::of(1.0), 1, 0}};
  codex::Rng gen(304);
  p.propose(h, 2, gen);
  EXPECT_EQ(p.resets(), 1);
  EXPECT_THROW(codex::choose_top_scores<Vec>(0), codex::Error);
}

TEST(PivotProposer, IsotropicBlocksRefitOneVariancePerBlock) {
  using Space = codex::EuclideanSpace;
  codex::PivotOptions o;
  o.isotropic_blocks = {2, 2};
  o.std_floor = 0.0;
  codex::PivotProposer<Space> p(Vec::Zero(4), Eigen::MatrixXd::Identity(4, 4),
                                codex::choose_top_scores<Vec>(2), o);
  codex::History<Vec> h;
  // Two picks at +-(1, 0, 0, 2): maximum-likelihood variances (1, 0, 0, 4); blocks (0.5, 2).
  h.push_back({Vec{{1.0, 0.0, 0.0, 2.0}}, codex::Score::of(1.0), 1, 0});
  h.push_back({Vec{{-1.0, 0.0, 0.0, -2.0}}, codex::Score::of(1.0), 1, 1});
  codex::Rng gen(3);
  p.propose(h, 1, gen);
  const Eigen::MatrixXd& c = p.distribution().covariance();
  EXPECT_NEAR(c(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(c(1, 1), 0.5, 1e-12);
  EXPECT_NEAR(c(2, 2), 2.0, 1e-12);
  EXPECT_NEAR(c(3, 3), 2.0, 1e-12);
  EXPECT_NEAR(c(0, 3), 0.0, 1e-15);
  o.isotropic_blocks = {2, 1};
  EXPECT_THROW(codex::PivotProposer<Space>(Vec::Zero(4), Eigen::MatrixXd::Identity(4, 4),
                                           codex::choose_top_scores<Vec>(2), o),
               codex::Error);
}

}  // namespace
