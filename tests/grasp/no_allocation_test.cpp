// The min-weight metric's hot path does not touch the heap: once a solver or metric has seen a
// problem size, solve(), gradient(), evaluate(), evaluate_with_gradient() and the smoothed value
// (smoothed_of_last_evaluation) allocate nothing, on
// optimal, rank-deficient and infeasible problems alike. Both std (operator new) and Eigen
// (std::malloc through EIGEN_RUNTIME_NO_MALLOC) allocations are counted.
#include "../support/allocation_counter.hpp"

#include <codex/grasp/min_weight.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/surface_grasps.hpp"

CODEX_DEFINE_COUNTING_OPERATOR_NEW()

namespace {

using codex::Contact;
using codex::MinWeightMetric;
using codex::MinWeightSolver;
using codex::Vector3;
using codex::testing::count_allocations;
using codex::testing::Shape;

// Force-closure grasps on the three test shapes and a grasp with every normal in one half-space
// (l* < 0), all with nc contacts.
std::vector<std::vector<Contact>> grasp_mix(int nc, int ns, std::mt19937_64& gen) {
  std::vector<std::vector<Contact>> out;
  for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder}) {
    auto part = codex::testing::random_force_closure_grasps(shape, nc, {0.5, ns, 1.0}, 5, gen);
    out.insert(out.end(), part.begin(), part.end());
  }
  std::vector<Contact> one_side(static_cast<std::size_t>(nc));
  for (int i = 0; i < nc; ++i) {
    one_side[i].p_object = Vector3(0.01 * i, 0.02, -0.03);
    one_side[i].n_object = Vector3(0.1 * i, 0.2, 1.0).normalized();
  }
  out.push_back(one_side);
  return out;
}

TEST(NoAllocation, CountingSeesAllocationsItShouldSee) {
  // The guard itself: an Eigen dynamic matrix and a std::vector are both counted.
  const long eigen = count_allocations([] {
    Eigen::VectorXd v(64);
    v.setZero();
  });
  EXPECT_GE(eigen, 1);
  const long stl = count_allocations([] { std::vector<int> v(64, 1); });
  EXPECT_GE(stl, 1);
}

TEST(NoAllocation, MetricEvaluateAndGradientAfterTheFirstCallOfASize) {
  std::mt19937_64 gen(7);
  for (int nc : {3, 4, 5})
    for (int ns : {4, 8}) {
      const auto grasps = grasp_mix(nc, ns, gen);
      MinWeightMetric metric({0.5, ns, 1.0});
      std::vector<codex::ContactGradient> gradients;
      metric.evaluate_with_gradient(grasps.front(), gradients);  // sizes the workspace
      metric.smoothed_of_last_evaluation(1e-3, grasps.front(), gradients);  // and the smoothed one
      int in_closure = 0, not_in_closure = 0;
      const long allocations = count_allocations([&] {
        for (const auto& g : grasps) {
          const auto& sol = metric.evaluate(g);
          (sol.in_force_closure ? in_closure : not_in_closure) += 1;
          metric.evaluate_with_gradient(g, gradients);
          metric.evaluate(g);
          metric.gradient_of_last_evaluation(g, gradients);
          metric.evaluate(g);
          metric.smoothed_of_last_evaluation(1e-3, g, gradients);  // the smoothed l* too
        }
      });
      EXPECT_EQ(allocations, 0) << nc << " contacts, " << ns << " edges";
      EXPECT_EQ(in_closure, 15);
      EXPECT_EQ(not_in_closure, 1);  // the one-sided grasp
    }
}

TEST(NoAllocation, SolverSolveAndGradient) {
  std::mt19937_64 gen(8);
  const auto grasps = grasp_mix(4, 4, gen);
  MinWeightSolver solver;
  MinWeightSolver::WrenchMatrix W(6, 16), dl_dW(6, 16);
  codex::PyramidEdges edges;
  codex::friction_pyramid_edges(0.5, 4, edges);
  solver.solve(codex::primitive_wrench_matrix(grasps.front(), {0.5, 4, 1.0}));
  bool saw_free_row = false;
  const long allocations = count_allocations([&] {
    for (const auto& g : grasps) {
      codex::primitive_wrench_matrix(g, {0.5, 4, 1.0}, edges, W);
      solver.solve(W);
      solver.gradient(dl_dW);
      for (int j : solver.basis()) saw_free_row |= j < 0;
    }
    // A rank-deficient W of the same size (all wrenches in a 3-D subspace) takes the rank check.
    W.bottomRows<3>().setZero();
    solver.solve(W);
    solver.gradient(dl_dW);
    for (int j : solver.basis()) saw_free_row |= j < 0;
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(saw_free_row);
  EXPECT_FALSE(solver.solve(W).full_rank);
}

TEST(NoAllocation, InfeasibleAndRankDeficientGrasps) {
  // One contact (6 x 4 wrenches: no alpha with W alpha = 0 and 1'alpha = 1) and two antipodal
  // contacts (no torque about their axis), each after a first call of its size.
  std::vector<Contact> single(1);
  single[0].p_object = Vector3(0.02, 0.01, 0.0);
  single[0].n_object = Vector3(-1, 0, 0);
  std::vector<Contact> antipodal(2);
  antipodal[0].p_object = Vector3(0.03, 0, 0);
  antipodal[0].n_object = Vector3(-1, 0, 0);
  antipodal[1].p_object = Vector3(-0.03, 0, 0);
  antipodal[1].n_object = Vector3(1, 0, 0);
  MinWeightMetric one({0.5, 4, 1.0}), two({0.5, 4, 1.0});
  std::vector<codex::ContactGradient> gradients;
  one.evaluate_with_gradient(single, gradients);
  two.evaluate_with_gradient(antipodal, gradients);
  codex::LpStatus single_status{};
  bool antipodal_full_rank = true;
  const long allocations = count_allocations([&] {
    single_status = one.evaluate_with_gradient(single, gradients).status;
    antipodal_full_rank = two.evaluate_with_gradient(antipodal, gradients).full_rank;
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(single_status, codex::LpStatus::kInfeasible);
  EXPECT_FALSE(antipodal_full_rank);
}

}  // namespace
