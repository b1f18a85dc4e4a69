// The barrier-smoothed min-weight value V (smoothed_min_weight.hpp): its optimality certificate
// (the barrier problem's KKT conditions), the central path's bounds against the exact l*, its
// invariance under a change of wrench coordinates, gradients against central differences at every
// grasp (including where l* has a kink), and bad input.
#include <codex/grasp/min_weight.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "../support/surface_grasps.hpp"

namespace {

using codex::Contact;
using codex::FrictionModel;
using codex::Matrix3;
using codex::MinWeightMetric;
using codex::SmoothedMinWeightSolver;
using codex::Vector3;
using codex::testing::Shape;

// The barrier problem's KKT conditions at the solver's answer: W alpha = 0, 1'alpha = 1, gaps
// s = alpha - l > 0, sum tau / s_j = 1 (stationarity in l) and tau / s_j + y'w_j the same for every
// j (stationarity in alpha, with y = -lambda). The solver stops at lambda^2 <= 1e-14 (Newton's
// decrement over tau), where stationarity holds to about lambda = 1e-7 relative.
void expect_certificate(const Eigen::Ref<const SmoothedMinWeightSolver::WrenchMatrix>& W,
                        const SmoothedMinWeightSolver& solver, double kappa,
                        const std::string& what) {
  const auto& sol = solver.solution();
  ASSERT_TRUE(sol.converged) << what;
  const Eigen::VectorXd& alpha = solver.alpha();
  const double tau = kappa / static_cast<double>(W.cols());
  EXPECT_LT((W * alpha).norm(), 1e-10 * (1 + W.norm())) << what;  // rounding over the steps
  EXPECT_NEAR(alpha.sum(), 1.0, 1e-11) << what;
  const Eigen::ArrayXd gaps = alpha.array() - sol.l;
  EXPECT_GT(gaps.minCoeff(), 0.0) << what;
  EXPECT_NEAR((tau / gaps).sum(), 1.0, 1e-6) << what;
  const Eigen::ArrayXd offset = tau / gaps + (W.transpose() * solver.dual()).array();
  EXPECT_LT(offset.maxCoeff() - offset.minCoeff(), 1e-6 * (1 + offset.abs().maxCoeff())) << what;
  // V is reported as the Lagrangian's value, F less w' times the constraints' rounding residual.
  EXPECT_NEAR(sol.value, sol.l + tau * gaps.log().sum(), 1e-12) << what;
}

TEST(SmoothedMinWeight, CertificateAndCentralPathBoundsOnRandomGrasps) {
  std::mt19937_64 gen(61);
  for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder})
    for (int ns : {4, 8}) {
      const FrictionModel model{0.5, ns, 1.0};
      MinWeightMetric metric(model);
      const auto grasps = codex::testing::random_force_closure_grasps(shape, 4, model, 20, gen);
      // (Below about 1e-4 the barrier problem nears the LP and Newton's method may stop short of
      // the tolerance, which the answer reports and callers fall back on l*.)
      for (double kappa : {1e-2, 3e-3, 1e-3}) {
        for (std::size_t g = 0; g < grasps.size(); ++g) {
          const std::string what = std::string(codex::testing::shape_name(shape)) + " ns " +
                                   std::to_string(ns) + " kappa " + std::to_string(kappa) +
                                   " grasp " + std::to_string(g);
          const double l_star = metric.evaluate(grasps[g]).l_star;
          std::vector<codex::ContactGradient> grad;
          const auto sol = metric.smoothed_of_last_evaluation(kappa, grasps[g], grad);
          expect_certificate(metric.wrench_matrix(), metric.smoothed_solver(), kappa, what);
          // The central path's duality gap: l* - m tau = l* - kappa <= l_tau <= l*.
          EXPECT_LE(sol.l, l_star + 1e-12) << what;
          EXPECT_GE(sol.l, l_star - kappa - 1e-12) << what;
          // Every gap is at least tau (s_j u_j = tau with LP-like multipliers u_j <= 1) and below
          // 1 + kappa here (l* > 0), so V is within kappa (1 + |log tau|) below l* + kappa^2.
          const double tau = kappa / (4.0 * ns);
          EXPECT_LE(sol.value, l_star + kappa * kappa) << what;
          EXPECT_GE(sol.value, l_star - kappa * (1 + std::abs(std::log(tau)))) << what;
        }
      }
    }
}

TEST(SmoothedMinWeight, TendsToLStarAsKappaFalls) {
  std::mt19937_64 gen(62);
  const FrictionModel model{0.5, 4, 1.0};
  MinWeightMetric metric(model);
  for (const auto& grasp :
       codex::testing::random_force_closure_grasps(Shape::kBox, 4, model, 10, gen)) {
    const double l_star = metric.evaluate(grasp).l_star;
    std::vector<codex::ContactGradient> grad;
    double previous = std::numeric_limits<double>::infinity();
    for (double kappa : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      const double error =
          std::abs(metric.smoothed_of_last_evaluation(kappa, grasp, grad).value - l_star);
      EXPECT_LT(error, previous) << "kappa " << kappa;
      previous = error;
    }
    EXPECT_LT(previous, 1e-4 * std::max(1e-3, std::abs(l_star)) + 1e-5);
  }
}

// V depends on W only through {alpha : W alpha = 0}: an invertible map of wrench space (W -> D W)
// changes neither V nor the maximiser, and y maps by D^-T. The start does not matter either.
TEST(SmoothedMinWeight, InvariantUnderAChangeOfWrenchCoordinates) {
  std::mt19937_64 gen(63);
  const FrictionModel model{0.5, 4, 1.0};
  MinWeightMetric metric(model);
  codex::MinWeightSolver lp;
  SmoothedMinWeightSolver a, b, c;
  std::normal_distribution<double> normal;
  for (const auto& grasp :
       codex::testing::random_force_closure_grasps(Shape::kCylinder, 4, model, 10, gen)) {
    metric.evaluate(grasp);
    const SmoothedMinWeightSolver::WrenchMatrix W = metric.wrench_matrix();
    Eigen::Matrix<double, 6, 6> D;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) D(i, j) = (i == j ? 3.0 : 0.0) + 0.3 * normal(gen);
    const SmoothedMinWeightSolver::WrenchMatrix DW = D * W;
    const auto& exact = lp.solve(W);
    const Eigen::VectorXd alpha0 = lp.alpha();
    const double va = a.solve(W, alpha0, exact.l_star, 1e-3).value;
    const double vb = b.solve(DW, alpha0, exact.l_star, 1e-3).value;
    // Each answer is within tau lambda^2 / 2 (lambda^2 <= 1e-14) of the maximum in value, and
    // within about lambda of the maximiser in the barrier's local norm, |d|^2 = sum tau d_j^2 /
    // s_j^2 (self-concordance); in the plain norm that is up to lambda max_j s_j / sqrt(tau).
    EXPECT_NEAR(va, vb, 1e-11);  // W alpha = 0 holds to rounding, ~1e-11, in each
    const double tau = 1e-3 / static_cast<double>(W.cols());
    const Eigen::ArrayXd gaps = a.alpha().array() - a.solution().l;
    EXPECT_LT(std::sqrt(tau * ((a.alpha() - b.alpha()).array() / gaps).square().sum()), 1e-6);
    EXPECT_LT((D.transpose() * b.dual() - a.dual()).norm(), 1e-5 * (1 + a.dual().norm()));
    // Started off the constraints from the LP's bound multipliers (MinWeightMetric's start), the
    // same maximiser.
    const Eigen::VectorXd mu = lp.dual_offset() - (W.transpose() * lp.dual()).array();
    EXPECT_GT(mu.minCoeff(), -1e-9);
    EXPECT_NEAR(mu.sum(), 1.0, 1e-9);
    const double vc = c.solve(W, alpha0, exact.l_star, 1e-3, &mu).value;
    EXPECT_TRUE(c.solution().converged);
    EXPECT_NEAR(va, vc, 1e-11);
    EXPECT_LT((a.alpha() - c.alpha()).norm(), 1e-6);
  }
}

double value_along(MinWeightMetric& metric, const std::vector<Contact>& grasp, int i, int kind,
                   const Vector3& v, double t, double kappa) {
  auto moved = grasp;
  if (kind == 0)
    moved[i].p_object += t * v;
  else
    moved[i].n_object = (grasp[i].n_object + t * v).normalized();
  const double l_star = metric.evaluate(moved).l_star;
  if (kappa == 0) return l_star;
  std::vector<codex::ContactGradient> unused;
  return metric.smoothed_of_last_evaluation(kappa, moved, unused).value;
}

// dV/dp and dV/dn against central differences at every grasp, with no smoothness filter: V is
// smooth where l* is not. Where l*'s forward and backward differences disagree (a kink of l*: the
// gap does not shrink with h), V's gap shrinks in proportion to h (V is twice differentiable).
TEST(SmoothedMinWeight, GradientsMatchFiniteDifferencesEvenWhereLStarKinks) {
  std::mt19937_64 gen(64);
  const double kappa = 1e-2, h = 1e-6;
  int kinks_of_l_star = 0, compared = 0;
  for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder}) {
    const FrictionModel model{0.5, 4, 1.0};
    MinWeightMetric metric(model), probe(model);
    for (const auto& grasp :
         codex::testing::random_force_closure_grasps(shape, 4, model, 15, gen, 0.1)) {
      metric.evaluate(grasp);
      std::vector<codex::ContactGradient> grad;
      const auto sol = metric.smoothed_of_last_evaluation(kappa, grasp, grad);
      ASSERT_TRUE(sol.converged);
      const double v0 = sol.value;
      const double l0 = probe.evaluate(grasp).l_star;
      double scale = 0;
      for (const auto& g : grad) scale = std::max({scale, g.dl_dp.norm(), g.dl_dn.norm()});
      for (int i = 0; i < 4; ++i) {
        const Matrix3 frame = codex::contact_frame(grasp[i].n_object);
        for (int kind = 0; kind < 2; ++kind)
          for (int k = 0; k < (kind == 0 ? 3 : 2); ++k) {
            const Vector3 v = kind == 0 ? Vector3(Vector3::Unit(k)) : Vector3(frame.col(k));
            const auto along = [&](double t, double smoothing) {
              return value_along(probe, grasp, i, kind, v, t, smoothing);
            };
            const double vp = along(h, kappa), vm = along(-h, kappa);
            const double analytic = kind == 0 ? grad[i].dl_dp.dot(v) : grad[i].dl_dn.dot(v);
            EXPECT_NEAR(analytic, (vp - vm) / (2 * h), 1e-5 * std::max(scale, 1e-3))
                << codex::testing::shape_name(shape) << " contact " << i
                << (kind == 0 ? " dp" : " dn") << k;
            ++compared;
            // l*'s one-sided slopes at h and h / 10: a kink keeps their gap.
            const auto gap = [&](double step, double smoothing, double at0) {
              return std::abs((along(step, smoothing) - at0) / step -
                              (at0 - along(-step, smoothing)) / step);
            };
            const double l_gap = gap(h, 0, l0), l_gap_small = gap(h / 10, 0, l0);
            if (l_gap > 1e-3 * scale && l_gap_small > 0.5 * l_gap) {
              ++kinks_of_l_star;
              const double v_gap = gap(h, kappa, v0), v_gap_small = gap(h / 10, kappa, v0);
              EXPECT_LT(v_gap, 1e-2 * l_gap) << "V kinks where l* does";
              // (to the noise of a difference quotient at h / 10: V's rounding ~1e-12 over 1e-7)
              EXPECT_LT(v_gap_small, 0.3 * v_gap + 1e-7 * scale) << "V's gap does not shrink";
            }
          }
        EXPECT_NEAR(grad[i].dl_dn.dot(grasp[i].n_object), 0.0, 1e-12);
      }
    }
  }
  EXPECT_GT(compared, 400);
  EXPECT_GT(kinks_of_l_star, 0) << "no kink of l* was probed; the comparison proves nothing";
}

TEST(SmoothedMinWeight, BadInputIsRejectedByName) {
  const FrictionModel model{0.5, 4, 1.0};
  std::mt19937_64 gen(65);
  const auto grasp =
      codex::testing::random_force_closure_grasps(Shape::kSphere, 4, model, 1, gen).front();
  MinWeightMetric metric(model);
  metric.evaluate(grasp);
  std::vector<codex::ContactGradient> grad;
  for (double bad : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    try {
      metric.smoothed_of_last_evaluation(bad, grasp, grad);
      FAIL() << "accepted kappa = " << bad;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("kappa"), std::string::npos) << e.what();
    }
  }
  const std::vector<Contact> three(grasp.begin(), grasp.begin() + 3);
  try {
    metric.smoothed_of_last_evaluation(1e-3, three, grad);
    FAIL() << "3 contacts accepted after evaluating 4";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("smoothed_of_last_evaluation"), std::string::npos)
        << e.what();
  }
  SmoothedMinWeightSolver solver;
  const SmoothedMinWeightSolver::WrenchMatrix W = metric.wrench_matrix();
  EXPECT_THROW(solver.solve(W, Eigen::VectorXd::Constant(3, 1.0 / 3), 0.0, 1e-3), codex::Error);
}

// Without force closure's LP optimum (a single contact: no alpha with W alpha = 0) there is nothing
// to smooth: the answer says so and the gradients are zero.
TEST(SmoothedMinWeight, InfeasibleLpGivesNoSmoothedValue) {
  std::vector<Contact> single(1);
  single[0].p_object = Vector3(0.02, 0.01, 0.0);
  single[0].n_object = Vector3(-1, 0, 0);
  MinWeightMetric metric({0.5, 4, 1.0});
  ASSERT_EQ(metric.evaluate(single).status, codex::LpStatus::kInfeasible);
  std::vector<codex::ContactGradient> grad;
  const auto sol = metric.smoothed_of_last_evaluation(1e-3, single, grad);
  EXPECT_FALSE(sol.converged);
  ASSERT_EQ(grad.size(), 1u);
  EXPECT_EQ(grad[0].dl_dp, Vector3::Zero());
  EXPECT_EQ(grad[0].dl_dn, Vector3::Zero());
}

}  // namespace
