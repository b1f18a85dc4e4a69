#include <codex/rl/adam.hpp>

#include <gtest/gtest.h>

namespace {

TEST(Adam, DefaultEpsilonIsThePpoReferenceValue) {
  codex::Adam<double> adam(3, {});
  EXPECT_EQ(adam.options().epsilon, 1e-5);
}

TEST(Adam, StepMatchesTorchFormula) {
  // Two steps by hand: m, v moments with bias correction, eps added to sqrt(v_hat).
  codex::Adam<double> adam(2, {0.1, 0.9, 0.999, 1e-5});
  Eigen::VectorXd p(2), g(2);
  p << 1.0, -2.0;
  g << 0.5, 1e-7;  // the tiny gradient shows eps: its step is far below lr
  Eigen::VectorXd m = Eigen::VectorXd::Zero(2), v = Eigen::VectorXd::Zero(2), expected = p;
  for (int t = 1; t <= 2; ++t) {
    m = 0.9 * m + 0.1 * g;
    v = 0.999 * v + 0.001 * g.cwiseAbs2();
    const Eigen::VectorXd m_hat = m / (1 - std::pow(0.9, t)), v_hat = v / (1 - std::pow(0.999, t));
    expected.array() -= 0.1 * m_hat.array() / (v_hat.array().sqrt() + 1e-5);
    adam.step(p, g);
    EXPECT_NEAR((p - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  }
  // With eps = 1e-8 the tiny gradient would have moved almost a full lr: 1e-7 / (1e-7 + eps).
  EXPECT_LT(std::abs(p(1) + 2.0), 0.02);
}

TEST(ClipGradientNorm, ScalesToTheMaximumAndReportsTheNorm) {
  Eigen::VectorXd g(2);
  g << 3.0, 4.0;
  EXPECT_NEAR(codex::clip_gradient_norm(g, 0.5), 5.0, 1e-15);
  EXPECT_NEAR(g.norm(), 0.5 * 5.0 / (5.0 + 1e-6), 1e-15);
  Eigen::VectorXd small(2);
  small << 0.1, 0.1;
  codex::clip_gradient_norm(small, 0.5);
  EXPECT_EQ(small(0), 0.1);  // below the maximum: untouched
}

TEST(LearningRateAnnealing, IsLinearFromTheFirstUpdate) {
  EXPECT_EQ(codex::annealed_learning_rate(3e-4, 1, 10), 3e-4);
  EXPECT_NEAR(codex::annealed_learning_rate(3e-4, 10, 10), 3e-5, 1e-18);
}

TEST(Adam, RejectsBadOptions) {
  EXPECT_THROW(codex::Adam<double>(2, {0.0, 0.9, 0.999, 1e-5}), codex::Error);
  EXPECT_THROW(codex::Adam<double>(2, {1e-3, 1.0, 0.999, 1e-5}), codex::Error);
}

}  // namespace
