#include <codex/primitive/action.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using L = codex::PrimitiveActionLayout;

TEST(PrimitiveAction, LayoutHasExactly38NamedEntries) {
  EXPECT_EQ(L::kSize, 38);
  EXPECT_EQ(L::kNumJointOffsets + L::kNumPregrasp + 6, 38);
  EXPECT_EQ(L::kPregrasp, L::kJointOffsets + L::kNumJointOffsets);
  EXPECT_EQ(L::kHandTranslation, L::kPregrasp + L::kNumPregrasp);
}

TEST(PrimitiveAction, DecodeEncodeRoundTripsAndSquashingStaysInRange) {
  std::mt19937_64 gen(1001);
  std::normal_distribution<double> n(0.0, 3.0);
  const codex::PrimitiveActionScales scales{0.25, 0.03, 0.15};
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd a(38);
    for (int i = 0; i < 38; ++i) a(i) = n(gen);
    const auto p = codex::decode_action(a, scales);
    EXPECT_GE(p.p_pregrasp.minCoeff(), 0.0);
    EXPECT_LE(p.p_pregrasp.maxCoeff(), 1.0);
    EXPECT_LE(p.delta_j_grasp.cwiseAbs().maxCoeff(), 0.25);
    EXPECT_LE(p.delta_translation.cwiseAbs().maxCoeff(), 0.03);
    EXPECT_LE(p.delta_rotation.cwiseAbs().maxCoeff(), 0.15);
    EXPECT_TRUE(p.delta_T_hand.translation().isApprox(p.delta_translation));
    const Eigen::VectorXd back = codex::encode_action(p, scales);
    // Where tanh is not saturated the round trip is exact.
    for (int i = 0; i < 38; ++i) {
      if (std::abs(a(i)) < 5) {
        EXPECT_NEAR(back(i), a(i), 1e-6 * std::max(1.0, std::abs(a(i)))) << i;
      }
    }
    const auto again = codex::decode_action(back, scales);
    EXPECT_NEAR((again.p_pregrasp - p.p_pregrasp).norm(), 0.0, 1e-12);
  }
  const auto zero = codex::decode_action(Eigen::VectorXd::Zero(38));
  EXPECT_EQ(zero.p_pregrasp, Eigen::VectorXd::Constant(16, 0.5));
  // The zero action is the baseline's pre-shape, whatever it is set to; encode inverts it.
  codex::PrimitiveActionScales shifted;
  shifted.pregrasp_at_zero = 0.2;
  const auto at_zero = codex::decode_action(Eigen::VectorXd::Zero(38), shifted);
  EXPECT_NEAR((at_zero.p_pregrasp - Eigen::VectorXd::Constant(16, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(codex::encode_action(at_zero, shifted).norm(), 0.0, 1e-9);
  EXPECT_TRUE(zero.delta_T_hand.isApprox(codex::Pose::Identity()));
}

TEST(PrimitiveAction, BadActionsAreRejected) {
  EXPECT_THROW(codex::decode_action(Eigen::VectorXd::Zero(37)), codex::Error);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(38);
  a(20) = std::nan("");
  EXPECT_THROW(codex::decode_action(a), codex::Error);
}

}  // namespace
