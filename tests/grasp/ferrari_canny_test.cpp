#include <codex/grasp/ferrari_canny.hpp>
#include <codex/grasp/min_weight.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "../support/surface_grasps.hpp"

namespace {

using codex::testing::Shape;

TEST(FerrariCanny, UnitCrossPolytopeHasKnownEpsilon) {
  // conv{+-e_k} in R^6: facets are x . s = 1 for sign vectors s, at distance 1/sqrt(6).
  codex::WrenchMatrix W(6, 12);
  W << Eigen::Matrix<double, 6, 6>::Identity(), -Eigen::Matrix<double, 6, 6>::Identity();
  const auto r = codex::ferrari_canny_epsilon(W);
  ASSERT_EQ(r.status, codex::HullStatus::kOk);
  EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_EQ(r.num_facets, 64);
}

TEST(FerrariCanny, NegativeWhenTheOriginIsOutside) {
  codex::WrenchMatrix W(6, 12);
  W << Eigen::Matrix<double, 6, 6>::Identity(), -Eigen::Matrix<double, 6, 6>::Identity();
  W.row(0).array() += 2.0;  // the cross-polytope moved to centre 2 e_0: the origin is outside
  const auto r = codex::ferrari_canny_epsilon(W);
  ASSERT_EQ(r.status, codex::HullStatus::kOk);
  // The most violated facet planes, s'(x - 2 e_0) = 1 with s_0 = -1, pass at signed distance
  // (1 - 2) / sqrt(6) from the origin.
  EXPECT_NEAR(r.epsilon, -1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_FALSE(r.in_force_closure);
}

TEST(FerrariCanny, DegenerateHullsGiveZero) {
  std::vector<codex::Contact> grasp(2);
  grasp[0].p_object = codex::Vector3(0.03, 0, 0);
  grasp[0].n_object = codex::Vector3(-1, 0, 0);
  grasp[1].p_object = codex::Vector3(-0.03, 0, 0);
  grasp[1].n_object = codex::Vector3(1, 0, 0);
  const auto r = codex::ferrari_canny_epsilon(grasp, {0.5, 8, 1.0});
  EXPECT_EQ(r.status, codex::HullStatus::kDegenerate);
  EXPECT_EQ(r.epsilon, 0.0);
  EXPECT_FALSE(r.in_force_closure);
  EXPECT_EQ(codex::ferrari_canny_epsilon(codex::WrenchMatrix::Ones(6, 3)).epsilon, 0.0);
}

TEST(FerrariCanny, RefusesMoreWrenchesThanTheBoundByName) {
  codex::FerrariCannyOptions options;
  options.max_wrenches = 40;
  const codex::WrenchMatrix W = codex::WrenchMatrix::Random(6, 41);
  try {
    (void)codex::ferrari_canny_epsilon(W, options);
    FAIL() << "41 wrenches passed a bound of 40";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_wrenches = 40"), std::string::npos) << e.what();
  }
  std::vector<codex::Contact> grasp(11);
  for (auto& c : grasp) c.n_object = codex::Vector3(0, 0, 1);
  EXPECT_THROW((void)codex::ferrari_canny_epsilon(grasp, {0.5, 4, 1.0}, options), codex::Error);
  // Within the bound it is computed as before.
  options.max_wrenches = 41;
  EXPECT_NO_THROW((void)codex::ferrari_canny_epsilon(W, options));
}

// What qhull cannot compute is reported as such, never as a 0 that reads like "no force closure":
// a full-dimensional random cloud is computed; where qhull fails for a reason other than singular
// input (here an overflow), the status says so, with NaN and qhull's reason.
TEST(FerrariCanny, AFailedHullIsNotComputedNotZero) {
  std::mt19937_64 gen(3);
  std::normal_distribution<double> n(0, 1);
  codex::WrenchMatrix W(6, 200);
  for (Eigen::Index i = 0; i < W.size(); ++i) W.data()[i] = n(gen);
  const auto ok = codex::ferrari_canny_epsilon(W);
  EXPECT_EQ(ok.status, codex::HullStatus::kOk);
  EXPECT_GT(ok.epsilon, 0);
  EXPECT_TRUE(ok.error.empty());
  // Wrenches of magnitude 1e300: qhull's arithmetic overflows and it stops with an internal error.
  codex::WrenchMatrix huge(6, 50);
  for (Eigen::Index i = 0; i < huge.size(); ++i) huge.data()[i] = 1e300 * n(gen);
  const auto r = codex::ferrari_canny_epsilon(huge);
  EXPECT_EQ(r.status, codex::HullStatus::kNotComputed);
  EXPECT_TRUE(std::isnan(r.epsilon));
  EXPECT_FALSE(r.in_force_closure);
  EXPECT_NE(r.error.find("qhull failed with exit code 5 (internal error) on 50 wrenches"),
            std::string::npos)
      << r.error;
}

TEST(FerrariCanny, AgreesWithMinWeightOnForceClosureAndBoundsIt) {
  std::mt19937_64 gen(61);
  const codex::FrictionModel model{0.5, 4, 0.05};
  codex::MinWeightMetric metric(model);
  int inside = 0, outside = 0;
  for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder}) {
    for (int k = 0; k < 150; ++k) {
      const auto grasp = codex::testing::random_surface_grasp(shape, 2 + k % 4, gen);
      const auto& lw = metric.evaluate(grasp);
      const auto fc = codex::ferrari_canny_epsilon(grasp, model);
      // Skip grasps at the boundary, where either verdict is a matter of rounding.
      if (std::abs(fc.epsilon) < 1e-9 ||
          (lw.status == codex::LpStatus::kOptimal && std::abs(lw.l_bar) < 1e-9))
        continue;
      EXPECT_EQ(fc.in_force_closure, lw.in_force_closure)
          << codex::testing::shape_name(shape) << " grasp " << k << " eps " << fc.epsilon
          << " l_bar " << lw.l_bar;
      (fc.in_force_closure ? inside : outside)++;
    }
  }
  EXPECT_GT(inside, 30);
  EXPECT_GT(outside, 30);
}

TEST(FerrariCanny, ConcurrentCallsAgree) {
  std::mt19937_64 gen(62);
  const codex::FrictionModel model{0.5, 8, 0.05};
  const auto grasps = codex::testing::random_force_closure_grasps(Shape::kBox, 4, model, 20, gen);
  std::vector<double> serial;
  for (const auto& g : grasps) serial.push_back(codex::ferrari_canny_epsilon(g, model).epsilon);
  std::vector<double> a(grasps.size()), b(grasps.size());
  std::thread ta([&] {
    for (std::size_t k = 0; k < grasps.size(); ++k)
      a[k] = codex::ferrari_canny_epsilon(grasps[k], model).epsilon;
  });
  std::thread tb([&] {
    for (std::size_t k = 0; k < grasps.size(); ++k)
      b[k] = codex::ferrari_canny_epsilon(grasps[k], model).epsilon;
  });
  ta.join();
  tb.join();
  EXPECT_EQ(a, serial);
  EXPECT_EQ(b, serial);
}

TEST(FerrariCanny, RejectsNonFiniteWrenches) {
  codex::WrenchMatrix W = codex::WrenchMatrix::Ones(6, 8);
  W(0, 0) = std::nan("");
  EXPECT_THROW(codex::ferrari_canny_epsilon(W), codex::Error);
}

}  // namespace
