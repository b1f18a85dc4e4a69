#include <codex/rl/gaussian_policy.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::ActorCritic;
using codex::PpoLossOptions;
using codex::PpoMinibatch;

struct Fixture {
  ActorCritic<double> agent{codex::ActorCriticShape{5, 3, {8, 6}, {7}, codex::Activation::kTanh}};
  PpoMinibatch<double> mb;
  explicit Fixture(std::uint64_t seed, double log_ratio_spread = 0.4) {
    std::mt19937_64 gen(seed);
    agent.initialize(gen, -0.3);
    std::normal_distribution<double> n(0, 1);
    // Bigger heads than the 0.01 init so every term has a visible gradient.
    for (Eigen::Index i = 0; i < agent.params().size(); ++i) agent.params()(i) += 0.2 * n(gen);
    const int B = 12;
    mb.observations = Eigen::MatrixXd::NullaryExpr(5, B, [&]() { return n(gen); });
    mb.actions = Eigen::MatrixXd::NullaryExpr(3, B, [&]() { return n(gen); });
    mb.advantages = Eigen::VectorXd::NullaryExpr(B, [&]() { return n(gen); });
    mb.returns = Eigen::VectorXd::NullaryExpr(B, [&]() { return n(gen); });
    const Eigen::VectorXd values = agent.value(mb.observations);
    mb.old_values = values + Eigen::VectorXd::NullaryExpr(B, [&]() { return 0.3 * n(gen); });
    const Eigen::VectorXd logp = agent.log_prob(mb.actions, agent.mean_action(mb.observations));
    mb.old_log_probs =
        logp + Eigen::VectorXd::NullaryExpr(B, [&]() { return log_ratio_spread * n(gen); });
  }
};

double loss_at(const Fixture& f, const Eigen::VectorXd& params, const PpoLossOptions& o) {
  ActorCritic<double> a = f.agent;
  a.params() = params;
  Eigen::VectorXd g;
  return a.loss_and_gradient(f.mb, o, g).total;
}

void expect_gradient(const PpoLossOptions& o, std::uint64_t seed) {
  Fixture f(seed);
  Eigen::VectorXd grad;
  f.agent.loss_and_gradient(f.mb, o, grad);
  const double h = 1e-6;
  int checked = 0;
  for (Eigen::Index i = 0; i < grad.size(); ++i) {
    Eigen::VectorXd p = f.agent.params(), m = p;
    p(i) += h;
    m(i) -= h;
    const double lp = loss_at(f, p, o), lm = loss_at(f, m, o), l0 = loss_at(f, f.agent.params(), o);
    // Skip the rare parameters whose probe crosses a clip/max kink (one-sided slopes disagree).
    if (std::abs((lp - l0) - (l0 - lm)) > 1e-3 * std::max(std::abs(lp - l0), 1e-9)) continue;
    EXPECT_NEAR(grad(i), (lp - lm) / (2 * h), 1e-6 * std::max(1.0, std::abs(grad(i))))
        << "param " << i;
    ++checked;
  }
  EXPECT_GT(checked, grad.size() * 9 / 10);
}

TEST(PpoLoss, PolicyGradientMatchesFiniteDifferences) {
  PpoLossOptions o;
  o.vf_coef = 0.0;
  expect_gradient(o, 601);
}
TEST(PpoLoss, ClippedValueGradientMatchesFiniteDifferences) {
  PpoLossOptions o;
  o.clip_value_loss = true;
  o.vf_coef = 0.7;
  expect_gradient(o, 602);
}
TEST(PpoLoss, UnclippedValueGradientMatchesFiniteDifferences) {
  PpoLossOptions o;
  o.clip_value_loss = false;
  expect_gradient(o, 603);
}
TEST(PpoLoss, EntropyGradientMatchesFiniteDifferences) {
  PpoLossOptions o;
  o.ent_coef = 0.05;
  o.normalize_advantages = false;
  expect_gradient(o, 604);
}

TEST(PpoLoss, ValueClippingAsSpecified) {
  // L_v = 0.5 mean(max((v - R)^2, (v_old + clip(v - v_old, -eps, eps) - R)^2)).
  Fixture f(605);
  PpoLossOptions o;
  o.clip_coef = 0.2;
  o.vf_coef = 1.0;
  Eigen::VectorXd g;
  const auto terms = f.agent.loss_and_gradient(f.mb, o, g);
  const Eigen::VectorXd v = f.agent.value(f.mb.observations);
  double expected = 0;
  for (int i = 0; i < v.size(); ++i) {
    const double unclipped = std::pow(v(i) - f.mb.returns(i), 2);
    const double clipped = std::pow(
        f.mb.old_values(i) + std::clamp(v(i) - f.mb.old_values(i), -0.2, 0.2) - f.mb.returns(i), 2);
    expected += 0.5 * std::max(unclipped, clipped);
  }
  EXPECT_NEAR(terms.value, expected / v.size(), 1e-12);
  o.clip_value_loss = false;
  const auto plain = f.agent.loss_and_gradient(f.mb, o, g);
  EXPECT_NEAR(plain.value, 0.5 * (v - f.mb.returns).squaredNorm() / v.size(), 1e-12);
  EXPECT_GE(terms.value, plain.value);  // the max never lowers the loss
}

TEST(PpoLoss, AdvantageNormalisationIsMeanOverStdPlusEps) {
  // With ratio = 1 (old log-probs equal the new) the policy loss is -mean(A_norm) = 0 and its
  // gradient through a single sample shows A_norm = (A - mean) / (std + 1e-8), std unbiased.
  Fixture f(606, 0.0);
  PpoLossOptions o;
  o.vf_coef = 0.0;
  Eigen::VectorXd g;
  const auto terms = f.agent.loss_and_gradient(f.mb, o, g);
  EXPECT_NEAR(terms.policy, 0.0, 1e-12);
  EXPECT_NEAR(terms.approx_kl, 0.0, 1e-15);
  // A constant advantage shift does not change the normalised loss; a wrong (A - mean / std) would.
  Fixture shifted = f;
  shifted.mb.advantages.array() += 100.0;
  shifted.mb.old_log_probs.array() += 0.1;  // ratio != 1 so the advantages matter
  f.mb.old_log_probs.array() += 0.1;
  Eigen::VectorXd g1, g2;
  const double a = f.agent.loss_and_gradient(f.mb, o, g1).policy;
  const double b = shifted.agent.loss_and_gradient(shifted.mb, o, g2).policy;
  EXPECT_NEAR(a, b, 1e-9);
  // And the value matches the formula computed here.
  const Eigen::VectorXd A = f.mb.advantages;
  const double mean = A.mean(), std = std::sqrt((A.array() - mean).square().sum() / (A.size() - 1));
  const Eigen::VectorXd An = (A.array() - mean) / (std + 1e-8);
  const Eigen::VectorXd logp =
      f.agent.log_prob(f.mb.actions, f.agent.mean_action(f.mb.observations));
  const Eigen::VectorXd ratio = (logp - f.mb.old_log_probs).array().exp();
  double pg = 0;
  for (int i = 0; i < A.size(); ++i)
    pg += std::max(-An(i) * ratio(i), -An(i) * std::clamp(ratio(i), 0.8, 1.2));
  EXPECT_NEAR(a, pg / A.size(), 1e-12);
}

TEST(GaussianPolicy, LogProbAndEntropyMatchClosedForms) {
  Fixture f(607);
  const Eigen::MatrixXd mu = f.agent.mean_action(f.mb.observations);
  const Eigen::VectorXd lp = f.agent.log_prob(f.mb.actions, mu);
  const Eigen::VectorXd s = f.agent.log_std().array().exp();
  for (int j = 0; j < 3; ++j) {
    double expected = 0;
    for (int d = 0; d < 3; ++d)
      expected += -0.5 * std::pow((f.mb.actions(d, j) - mu(d, j)) / s(d), 2) - std::log(s(d)) -
                  0.5 * std::log(2 * M_PI);
    EXPECT_NEAR(lp(j), expected, 1e-12);
  }
  double h = 0;
  for (int d = 0; d < 3; ++d) h += 0.5 * std::log(2 * M_PI * M_E * s(d) * s(d));
  EXPECT_NEAR(f.agent.entropy(), h, 1e-12);
}

}  // namespace
