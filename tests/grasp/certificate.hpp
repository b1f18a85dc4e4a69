// The LP optimality certificate of a min-weight solution: primal feasibility, dual feasibility,
// complementary slackness and equal objectives. Holding all four proves l* is the LP's optimum.
#pragma once

#include <codex/grasp/min_weight_lp.hpp>

#include <gtest/gtest.h>

#include <sstream>

namespace codex::testing {

inline ::testing::AssertionResult optimality_certificate(
    const Eigen::Ref<const MinWeightSolver::WrenchMatrix>& W, const MinWeightSolver& solver,
    double l_star, double tol = 1e-9) {
  const Eigen::VectorXd& alpha = solver.alpha();
  const Eigen::Matrix<double, 6, 1>& y = solver.dual();
  const double z = solver.dual_offset();
  const Eigen::VectorXd mu = z - (W.transpose() * y).array();
  std::ostringstream why;
  // Residuals are relative to the size of the wrenches, the LP's natural scale.
  const double w_scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  const double primal_eq = (W * alpha).cwiseAbs().maxCoeff() / w_scale;
  const double sum_alpha = std::abs(alpha.sum() - 1.0);
  const double bound = (alpha.array() - l_star).minCoeff();
  const double dual_sign = mu.minCoeff();
  const double sum_mu = std::abs(mu.sum() - 1.0);
  const double slackness = (mu.array() * (alpha.array() - l_star)).abs().maxCoeff();
  const double gap = std::abs(z - l_star);
  if (primal_eq > tol) why << " |W alpha| = " << primal_eq;
  if (sum_alpha > tol) why << " |1'alpha - 1| = " << sum_alpha;
  if (bound < -tol) why << " min(alpha - l) = " << bound;
  if (dual_sign < -tol) why << " min(mu) = " << dual_sign;
  if (sum_mu > tol) why << " |1'mu - 1| = " << sum_mu;
  if (slackness > tol) why << " max|mu (alpha - l)| = " << slackness;
  if (gap > tol) why << " |z - l| = " << gap;
  if (why.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "certificate fails:" << why.str();
}

}  // namespace codex::testing
