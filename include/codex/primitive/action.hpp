// The action of the grasp-move-actuate primitive (CoDex, stage 3): the policy outputs one unbounded
// vector per episode, decoded here into the primitive's parameters. Its size follows the hand:
// 2 n + 6 values for a hand of n joints (PrimitiveActionLayout::kSize for the LEAP hand):
//
//   [ 0,  n)      delta_j_grasp   target grasp joint offsets added to q_cand (rad), the hand's order
//   [ n, 2n)      p_pregrasp      pre-grasp joint percentages between open and grasp, in [0, 1]
//   [2n, 2n + 3)  delta_T_hand translation (m), in the candidate palm frame
//   [2n + 3, 2n + 6)  delta_T_hand rotation vector (rad), in the candidate palm frame
//
// Squashing: delta_j = joint_offset_scale * tanh(a), p = (tanh(a) + 1) / 2, translation =
// translation_scale * tanh(a), rotation = rotation_scale * tanh(a); encode() is the exact inverse
// (atanh, with inputs clipped just inside the open interval).
//
// Every type here is a template on the hand (BasicPrimitiveActionLayout<Hand>, ...); the names
// without "Basic" are the LEAP hand's, which the examples use.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <cmath>

namespace codex {

template <typename Hand>
struct BasicPrimitiveActionLayout {
  static_assert(check_hand_model<Hand>());
  static constexpr int kJoints = Hand::kNumJoints;
  static constexpr int kJointOffsets = 0, kNumJointOffsets = kJoints;
  static constexpr int kPregrasp = kJoints, kNumPregrasp = kJoints;
  static constexpr int kHandTranslation = 2 * kJoints, kHandRotation = 2 * kJoints + 3;
  static constexpr int kSize = 2 * kJoints + 6;
  static_assert(kHandRotation + 3 == kSize);
};
using PrimitiveActionLayout = BasicPrimitiveActionLayout<LeapHand>;

struct PrimitiveActionScales {
  double joint_offset_rad = 0.3;
  double translation_m = 0.02;
  double rotation_rad = 0.2;
  // The pre-grasp closure the zero action gives (the Analytical baseline's pre-shape), in (0, 1):
  // p = (tanh(a + atanh(2 pregrasp_at_zero - 1)) + 1) / 2.
  // 0.5 keeps the pre-shape half-way between open and q_cand: on spray_plant the Analytical
  // baseline held the bottle equally at 0.25, 0.5 and 0.75, and not at 0.05 (fully open fingers
  // reach past the object on the approach).
  double pregrasp_at_zero = 0.5;
};

template <typename Hand>
struct BasicPrimitiveParameters {
  static_assert(check_hand_model<Hand>());
  using HandType = Hand;
  Eigen::VectorXd delta_j_grasp = Eigen::VectorXd::Zero(Hand::kNumJoints);
  Eigen::VectorXd p_pregrasp = Eigen::VectorXd::Constant(Hand::kNumJoints, 0.5);
  Pose delta_T_hand = Pose::Identity();  // T_candidate-palm_new-palm
  Vector3 delta_translation = Vector3::Zero(), delta_rotation = Vector3::Zero();
};
using PrimitiveParameters = BasicPrimitiveParameters<LeapHand>;

template <HandModel Hand = LeapHand>
BasicPrimitiveParameters<Hand> decode_action(const Eigen::Ref<const Eigen::VectorXd>& a,
                                             const PrimitiveActionScales& s = {}) {
  using L = BasicPrimitiveActionLayout<Hand>;
  if (a.size() != L::kSize)
    detail::throw_bad_argument("action", std::to_string(a.size()) + " values",
                               "must have " + std::to_string(L::kSize) + " (the primitive's " +
                                   "layout for the " + std::string(Hand::kName) + " hand)");
  detail::require_finite("action", a);
  if (!(s.pregrasp_at_zero > 0.0 && s.pregrasp_at_zero < 1.0))
    detail::throw_bad_argument("PrimitiveActionScales::pregrasp_at_zero",
                               detail::format_value(s.pregrasp_at_zero), "must be in (0, 1)");
  BasicPrimitiveParameters<Hand> p;
  p.delta_j_grasp =
      s.joint_offset_rad * a.template segment<L::kJoints>(L::kJointOffsets).array().tanh();
  const double p_shift = std::atanh(2.0 * s.pregrasp_at_zero - 1.0);
  p.p_pregrasp =
      0.5 * ((a.template segment<L::kJoints>(L::kPregrasp).array() + p_shift).tanh() + 1.0);
  p.delta_translation = s.translation_m * a.template segment<3>(L::kHandTranslation).array().tanh();
  p.delta_rotation = s.rotation_rad * a.template segment<3>(L::kHandRotation).array().tanh();
  p.delta_T_hand = make_pose<double>(so3_exp(p.delta_rotation), p.delta_translation);
  return p;
}

template <HandModel Hand>
Eigen::VectorXd encode_action(const BasicPrimitiveParameters<Hand>& p,
                              const PrimitiveActionScales& s = {}) {
  using L = BasicPrimitiveActionLayout<Hand>;
  const auto atanh_clipped = [](const Eigen::ArrayXd& y) {
    return y.cwiseMax(-1 + 1e-12).cwiseMin(1 - 1e-12).atanh();
  };
  Eigen::VectorXd a(L::kSize);
  a.template segment<L::kJoints>(L::kJointOffsets) =
      atanh_clipped(p.delta_j_grasp.array() / s.joint_offset_rad);
  a.template segment<L::kJoints>(L::kPregrasp) =
      atanh_clipped(2.0 * p.p_pregrasp.array() - 1.0) - std::atanh(2.0 * s.pregrasp_at_zero - 1.0);
  a.template segment<3>(L::kHandTranslation) =
      atanh_clipped(p.delta_translation.array() / s.translation_m);
  a.template segment<3>(L::kHandRotation) = atanh_clipped(p.delta_rotation.array() / s.rotation_rad);
  return a;
}

}  // namespace codex
