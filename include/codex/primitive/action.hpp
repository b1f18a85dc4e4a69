// The 38-d action of the grasp-move-actuate primitive (CoDex, stage 3): the policy outputs one
// unbounded vector per episode, decoded here into the primitive's parameters.
//
//   [ 0, 16)  delta_j_grasp   target grasp joint offsets added to q_cand (rad), motor-id order
//   [16, 32)  p_pregrasp      pre-grasp joint percentages between open and grasp, in [0, 1]
//   [32, 35)  delta_T_hand translation (m), in the candidate palm frame
//   [35, 38)  delta_T_hand rotation vector (rad), in the candidate palm frame
//
// Squashing: delta_j = joint_offset_scale * tanh(a), p = (tanh(a) + 1) / 2, translation =
// translation_scale * tanh(a), rotation = rotation_scale * tanh(a); encode() is the exact inverse
// (atanh, with inputs clipped just inside the open interval).
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <cmath>

namespace codex {

struct PrimitiveActionLayout {
  static constexpr int kJointOffsets = 0, kNumJointOffsets = 16;
  static constexpr int kPregrasp = 16, kNumPregrasp = 16;
  static constexpr int kHandTranslation = 32, kHandRotation = 35;
  static constexpr int kSize = 38;
};
static_assert(PrimitiveActionLayout::kHandRotation + 3 == PrimitiveActionLayout::kSize);

struct PrimitiveActionScales {
  double joint_offset_rad = 0.3;
  double translation_m = 0.02;
  double rotation_rad = 0.2;
};

struct PrimitiveParameters {
  Eigen::VectorXd delta_j_grasp = Eigen::VectorXd::Zero(16);
  Eigen::VectorXd p_pregrasp = Eigen::VectorXd::Constant(16, 0.5);
  Pose delta_T_hand = Pose::Identity();  // T_candidate-palm_new-palm
  Vector3 delta_translation = Vector3::Zero(), delta_rotation = Vector3::Zero();
};

inline PrimitiveParameters decode_action(const Eigen::Ref<const Eigen::VectorXd>& a,
                                         const PrimitiveActionScales& s = {}) {
  using L = PrimitiveActionLayout;
  if (a.size() != L::kSize)
    detail::throw_bad_argument("action", std::to_string(a.size()) + " values",
                               "must have 38 (the primitive's layout)");
  detail::require_finite("action", a);
  PrimitiveParameters p;
  p.delta_j_grasp = s.joint_offset_rad * a.segment<16>(L::kJointOffsets).array().tanh();
  p.p_pregrasp = 0.5 * (a.segment<16>(L::kPregrasp).array().tanh() + 1.0);
  p.delta_translation = s.translation_m * a.segment<3>(L::kHandTranslation).array().tanh();
  p.delta_rotation = s.rotation_rad * a.segment<3>(L::kHandRotation).array().tanh();
  p.delta_T_hand = make_pose<double>(so3_exp(p.delta_rotation), p.delta_translation);
  return p;
}

inline Eigen::VectorXd encode_action(const PrimitiveParameters& p,
                                     const PrimitiveActionScales& s = {}) {
  using L = PrimitiveActionLayout;
  const auto atanh_clipped = [](const Eigen::ArrayXd& y) {
    return y.cwiseMax(-1 + 1e-12).cwiseMin(1 - 1e-12).atanh();
  };
  Eigen::VectorXd a(L::kSize);
  a.segment<16>(L::kJointOffsets) = atanh_clipped(p.delta_j_grasp.array() / s.joint_offset_rad);
  a.segment<16>(L::kPregrasp) = atanh_clipped(2.0 * p.p_pregrasp.array() - 1.0);
  a.segment<3>(L::kHandTranslation) = atanh_clipped(p.delta_translation.array() / s.translation_m);
  a.segment<3>(L::kHandRotation) = atanh_clipped(p.delta_rotation.array() / s.rotation_rad);
  return a;
}

}  // namespace codex
