#include <codex/grasp/min_weight_lp.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/surface_grasps.hpp"
#include "certificate.hpp"

namespace {

using codex::LpStatus;
using codex::MinWeightSolver;
using Wrenches = MinWeightSolver::WrenchMatrix;
using codex::testing::optimality_certificate;

Wrenches gaussian_wrenches(
    int m, std::mt19937_64& gen,
    Eigen::Matrix<double, 6, 1> shift = Eigen::Matrix<double, 6, 1>::Zero()) {
  std::normal_distribution<double> n(0.0, 1.0);
  Wrenches W(6, m);
  for (int j = 0; j < m; ++j)
    for (int r = 0; r < 6; ++r) W(r, j) = n(gen) + shift(r);
  return W;
}

TEST(MinWeightLp, CertificateHoldsOnRandomWrenchSets) {
  std::mt19937_64 gen(31);
  MinWeightSolver solver;
  int optimal = 0, negative = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int m = 7 + trial % 50;
    // A shifted mean makes many problems have l* < 0 or be infeasible: both sides are exercised.
    Eigen::Matrix<double, 6, 1> shift = Eigen::Matrix<double, 6, 1>::Zero();
    if (trial % 3 == 1) shift(trial % 6) = 0.8;
    if (trial % 3 == 2) shift.setConstant(2.5);
    const Wrenches W = gaussian_wrenches(m, gen, shift);
    const auto& sol = solver.solve(W);
    ASSERT_NE(sol.status, LpStatus::kIterationLimit) << "trial " << trial;
    if (sol.status == LpStatus::kOptimal) {
      ++optimal;
      negative += sol.l_star < 0.0;
      EXPECT_TRUE(optimality_certificate(W, solver, sol.l_star)) << "trial " << trial;
      EXPECT_LE(sol.l_star, 1.0 / m + 1e-15);
      EXPECT_NEAR(sol.l_bar, m * sol.l_star, 1e-15);
    }
  }
  // Seven or more generic wrenches always admit a balancing alpha: every problem is feasible, and
  // the shifted ones have l* < 0 (not in force closure).
  EXPECT_EQ(optimal, 3000);
  EXPECT_GT(negative, 500);
}

TEST(MinWeightLp, CertificateHoldsOnForceClosureGraspsOfEveryShape) {
  std::mt19937_64 gen(32);
  MinWeightSolver solver;
  for (auto shape : {codex::testing::Shape::kSphere, codex::testing::Shape::kBox,
                     codex::testing::Shape::kCylinder}) {
    for (int nc : {2, 3, 4, 5, 8}) {
      for (int ns : {3, 4, 8}) {
        for (int k = 0; k < 30; ++k) {
          const auto grasp = codex::testing::random_surface_grasp(shape, nc, gen);
          const Wrenches W = codex::primitive_wrench_matrix(grasp, {0.5, ns, 1.0});
          const auto& sol = solver.solve(W);
          ASSERT_NE(sol.status, LpStatus::kIterationLimit);
          if (sol.status == LpStatus::kOptimal) {
            EXPECT_TRUE(optimality_certificate(W, solver, sol.l_star))
                << codex::testing::shape_name(shape) << " nc " << nc << " ns " << ns;
          }
        }
      }
    }
  }
}

TEST(MinWeightLp, SymmetricWrenchSetHasTheMaximumValue) {
  // Columns +-e_k: the uniform weights balance, so l* = 1/m exactly, and the set spans R^6.
  Wrenches W(6, 12);
  W << Eigen::Matrix<double, 6, 6>::Identity(), -Eigen::Matrix<double, 6, 6>::Identity();
  MinWeightSolver solver;
  const auto& sol = solver.solve(W);
  ASSERT_EQ(sol.status, LpStatus::kOptimal);
  EXPECT_NEAR(sol.l_star, 1.0 / 12.0, 1e-15);
  EXPECT_TRUE(sol.in_force_closure);
  EXPECT_TRUE(optimality_certificate(W, solver, sol.l_star));
}

TEST(MinWeightLp, KnownValueForAnUnbalancedSet) {
  // +-e_k for k < 5, and e_5 with weight-2 column 2 e_5 against -e_5: the optimum puts
  // alpha(-e_5) = 2 alpha(2 e_5). With m = 12 columns, 10 at l, alpha(2e5) = l, alpha(-e5) = 2l:
  // 13 l = 1.
  Wrenches W = Wrenches::Zero(6, 12);
  for (int k = 0; k < 5; ++k) {
    W(k, 2 * k) = 1.0;
    W(k, 2 * k + 1) = -1.0;
  }
  W(5, 10) = 2.0;
  W(5, 11) = -1.0;
  MinWeightSolver solver;
  const auto& sol = solver.solve(W);
  ASSERT_EQ(sol.status, LpStatus::kOptimal);
  EXPECT_NEAR(sol.l_star, 1.0 / 13.0, 1e-15);
  EXPECT_NEAR(solver.alpha()(11), 2.0 / 13.0, 1e-15);
  EXPECT_TRUE(optimality_certificate(W, solver, sol.l_star));
}

TEST(MinWeightLp, AllWrenchesInAnOpenHalfSpaceIsNotForceClosure) {
  std::mt19937_64 gen(33);
  MinWeightSolver solver;
  for (int k = 0; k < 200; ++k) {
    Wrenches W = gaussian_wrenches(16, gen);
    W.row(0) = W.row(0).cwiseAbs().array() + 0.01;  // every wrench has positive first component
    const auto& sol = solver.solve(W);
    EXPECT_FALSE(sol.in_force_closure);
    EXPECT_TRUE(sol.status == LpStatus::kInfeasible || sol.l_star <= 0.0);
  }
}

TEST(MinWeightLp, RankDeficientSetsAreNotForceClosure) {
  // Balanced but spanning only 5 dimensions: l* = 1/m, yet not force closure.
  Wrenches W = Wrenches::Zero(6, 10);
  for (int k = 0; k < 5; ++k) {
    W(k, 2 * k) = 1.0;
    W(k, 2 * k + 1) = -1.0;
  }
  MinWeightSolver solver;
  const auto& sol = solver.solve(W);
  ASSERT_EQ(sol.status, LpStatus::kOptimal);
  EXPECT_NEAR(sol.l_star, 0.1, 1e-15);
  EXPECT_FALSE(sol.full_rank);
  EXPECT_FALSE(sol.in_force_closure);
}

TEST(MinWeightLp, DegenerateInputsTerminateWithCertificates) {
  // Many identical and integer columns: a classic setting for degenerate pivots and cycling.
  std::mt19937_64 gen(34);
  std::uniform_int_distribution<int> small(-1, 1);
  MinWeightSolver solver;
  for (int trial = 0; trial < 2000; ++trial) {
    const int distinct = 3 + trial % 10;
    Wrenches base(6, distinct);
    for (int j = 0; j < distinct; ++j)
      for (int r = 0; r < 6; ++r) base(r, j) = small(gen);
    const int m = distinct * (1 + trial % 4);
    Wrenches W(6, m);
    for (int j = 0; j < m; ++j) W.col(j) = base.col(j % distinct);
    const auto& sol = solver.solve(W);
    ASSERT_NE(sol.status, LpStatus::kIterationLimit) << "trial " << trial;
    if (sol.status == LpStatus::kOptimal) {
      EXPECT_TRUE(optimality_certificate(W, solver, sol.l_star)) << "trial " << trial;
    }
  }
}

TEST(MinWeightLp, SingleAndZeroColumns) {
  MinWeightSolver solver;
  Wrenches one = Wrenches::Zero(6, 1);
  one(2, 0) = 1.0;
  EXPECT_EQ(solver.solve(one).status, LpStatus::kInfeasible);
  const Wrenches zeros = Wrenches::Zero(6, 4);  // zero wrenches balance trivially; rank 0
  const auto& sol = solver.solve(zeros);
  ASSERT_EQ(sol.status, LpStatus::kOptimal);
  EXPECT_NEAR(sol.l_star, 0.25, 1e-15);
  EXPECT_FALSE(sol.in_force_closure);
}

TEST(MinWeightLp, InvariantUnderLinearMapsOfWrenchSpaceAndColumnPermutation) {
  std::mt19937_64 gen(35);
  MinWeightSolver solver;
  for (int trial = 0; trial < 200; ++trial) {
    const Wrenches W = gaussian_wrenches(20, gen);
    const double l0 = solver.solve(W).l_star;
    // Any invertible D: rows scaled, mixed.
    Eigen::Matrix<double, 6, 6> D =
        Eigen::Matrix<double, 6, 6>::Random() + 3.0 * Eigen::Matrix<double, 6, 6>::Identity();
    const Wrenches DW = D * W;
    EXPECT_NEAR(solver.solve(DW).l_star, l0, 1e-12);
    Eigen::PermutationMatrix<Eigen::Dynamic> perm(20);
    perm.setIdentity();
    std::shuffle(perm.indices().data(), perm.indices().data() + 20, gen);
    const Wrenches WP = W * perm;
    EXPECT_NEAR(solver.solve(WP).l_star, l0, 1e-12);
  }
}

TEST(MinWeightLp, GradientWithRespectToWMatchesFiniteDifferences) {
  std::mt19937_64 gen(36);
  MinWeightSolver solver, probe;
  int checked = 0;
  for (int trial = 0; trial < 100 && checked < 30; ++trial) {
    const Wrenches W = gaussian_wrenches(14, gen);
    const auto sol = solver.solve(W);
    if (sol.status != LpStatus::kOptimal || !sol.full_rank) continue;
    // Non-degenerate vertex: basic weights strictly above l*, other multipliers strictly positive.
    const Eigen::VectorXd mu = solver.dual_offset() - (W.transpose() * solver.dual()).array();
    bool degenerate = false;
    for (int j = 0; j < 14; ++j) {
      const bool basic =
          std::find(solver.basis().begin(), solver.basis().end(), j) != solver.basis().end();
      if (basic && solver.alpha()(j) - sol.l_star < 1e-4) degenerate = true;
      if (!basic && mu(j) < 1e-4) degenerate = true;
    }
    if (degenerate) continue;
    Wrenches grad(6, 14);
    solver.gradient(grad);
    const double h = 1e-6;
    for (int r = 0; r < 6; ++r)
      for (int j = 0; j < 14; ++j) {
        Wrenches Wp = W, Wm = W;
        Wp(r, j) += h;
        Wm(r, j) -= h;
        const double fd = (probe.solve(Wp).l_star - probe.solve(Wm).l_star) / (2 * h);
        EXPECT_NEAR(grad(r, j), fd, 1e-5 * std::max(1.0, std::abs(fd)) * 1e-0 + 1e-9);
      }
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(MinWeightLp, BadInputIsRejectedByName) {
  MinWeightSolver solver;
  EXPECT_THROW(solver.solve(Wrenches(6, 0)), codex::Error);
  Wrenches W = Wrenches::Ones(6, 8);
  W(3, 5) = std::nan("");
  try {
    solver.solve(W);
    FAIL() << "NaN accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("W.col(5)"), std::string::npos) << e.what();
  }
}

}  // namespace
