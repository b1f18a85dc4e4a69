#include <codex/grasp/batch.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/surface_grasps.hpp"

namespace {

TEST(MinWeightBatch, SameResultsAsOneByOneForAnyThreadCount) {
  std::mt19937_64 gen(51);
  std::vector<std::vector<codex::Contact>> grasps;
  for (int k = 0; k < 300; ++k)
    grasps.push_back(
        codex::testing::random_surface_grasp(codex::testing::Shape::kCylinder, 3 + k % 3, gen));
  const codex::FrictionModel model{0.5, 4, 1.0};
  codex::MinWeightMetric metric(model);
  for (int threads : {1, 2, 3, 8}) {
    const auto results = codex::evaluate_min_weight_batch(grasps, model, threads);
    ASSERT_EQ(results.size(), grasps.size());
    for (std::size_t k = 0; k < grasps.size(); ++k) {
      const auto& one = metric.evaluate(grasps[k]);
      EXPECT_EQ(results[k].status, one.status);
      EXPECT_EQ(results[k].l_star, one.l_star) << "grasp " << k << " threads " << threads;
      EXPECT_EQ(results[k].in_force_closure, one.in_force_closure);
    }
  }
}

TEST(MinWeightBatch, BadGraspIsNamedByIndex) {
  std::vector<std::vector<codex::Contact>> grasps(10, std::vector<codex::Contact>(3));
  grasps[7][1].n_object = codex::Vector3(0, 0, 0);
  try {
    codex::evaluate_min_weight_batch(grasps, {}, 2);
    FAIL() << "bad grasp accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("grasps[7]: argument 'contacts[1].n_object'"),
              std::string::npos)
        << e.what();
  }
}

TEST(MinWeightBatch, EmptyBatch) {
  EXPECT_TRUE(codex::evaluate_min_weight_batch({}, {}, 2).empty());
}

}  // namespace
