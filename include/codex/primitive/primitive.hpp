// The grasp-move-actuate primitive: four stages of time-stamped targets (palm pose in the world,
// 16 joint targets) that any backend follows.
//
//   1 pre-contact  the palm moves to the grasp pose backed off along the approach direction;
//   fingers
//                  at p_pregrasp between open and grasp
//   2 approach     the palm moves to the grasp pose T_world_object * T_object_palm(q_cand) *
//   delta_T_hand 3 close        the fingers close to q_cand + delta_j_grasp (past contact, so that
//   they squeeze) 4 move + act   the object is carried towards T*: the palm follows T(s) *
//   T_object_palm_measured,
//                  T(s) interpolating from the measured object pose to T*, with
//                  T_object_palm_measured the object-to-hand transform measured at the end of stage
//                  3; meanwhile the actuation finger's joint targets move its tip press_depth along
//                  d_act (differential IK on that finger's four joints, tip target moving linearly;
//                  PrimitiveTiming::press_start_fraction delays the press to later in the move)
// Stage 4 needs that measurement, so plan() gives stages 1-3 and carry() gives stage 4.
#pragma once

#include <codex/kinematics/leap_hand.hpp>
#include <codex/primitive/action.hpp>

#include <Eigen/Cholesky>

#include <optional>
#include <vector>

namespace codex {

enum class PrimitiveStage { kPreContact = 1, kApproach = 2, kClose = 3, kMoveAndActuate = 4 };

struct PrimitiveTarget {
  double time_s = 0;  // since the primitive's start
  PrimitiveStage stage = PrimitiveStage::kPreContact;
  Pose T_world_palm = Pose::Identity();
  Eigen::VectorXd q_target = Eigen::VectorXd::Zero(16);
};

// How a stage moves from its start to its end target over normalised time s in [0, 1].
enum class InterpolationProfile {
  kMinimumJerk,  // 10 s^3 - 15 s^4 + 6 s^5: zero velocity and acceleration at both ends
  kLinear,       // constant speed
};

struct PrimitiveTiming {
  double pre_contact_s = 1.0, approach_s = 0.5, close_s = 0.5, move_s = 2.0;
  double period_s = 0.05;  // spacing of the targets
  InterpolationProfile profile = InterpolationProfile::kMinimumJerk;
  // When, as a fraction of stage 4, the press begins: 0 presses all the way through the move; 0.5
  // carries the object for the first half and presses in the second (the press then has its own
  // profile over the remaining time). In [0, 1).
  double press_start_fraction = 0.0;
};

struct PrimitiveGeometry {
  double backoff_m = 0.06;       // stage 1 distance behind the grasp pose along the approach
  double press_depth_m = 0.012;  // stage 4 travel of the actuation fingertip along d_act
  Eigen::VectorXd q_open = Eigen::VectorXd::Zero(16);
};

// A grasp candidate as the primitive needs it (object frame).
struct PrimitiveCandidate {
  Pose T_object_palm = Pose::Identity();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  std::optional<LeapFinger> actuation_finger;
};

inline double minimum_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

inline double interpolation_fraction(InterpolationProfile p, double s) {
  return p == InterpolationProfile::kLinear ? std::clamp(s, 0.0, 1.0) : minimum_jerk(s);
}

class GraspMoveActuatePrimitive {
 public:
  GraspMoveActuatePrimitive(const LeapHand& hand, PrimitiveTiming timing = {},
                            PrimitiveGeometry geometry = {})
      : hand_(&hand), timing_(timing), geometry_(std::move(geometry)) {
    for (double d : {timing_.pre_contact_s, timing_.approach_s, timing_.close_s, timing_.move_s,
                     timing_.period_s})
      detail::require_positive("PrimitiveTiming durations", d);
    if (!(timing_.press_start_fraction >= 0.0 && timing_.press_start_fraction < 1.0))
      detail::throw_bad_argument("PrimitiveTiming::press_start_fraction",
                                 detail::format_value(timing_.press_start_fraction),
                                 "must be in [0, 1)");
    if (geometry_.q_open.size() != 16)
      detail::throw_bad_argument("PrimitiveGeometry::q_open",
                                 std::to_string(geometry_.q_open.size()) + " values",
                                 "must have 16");
  }

  const PrimitiveTiming& timing() const { return timing_; }

  // The approach direction (world): from the palm origin towards the candidate's fingertip
  // centroid.
  Vector3 approach_direction(const Pose& T_world_palm, const Eigen::VectorXd& q) const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(q, T_world_palm, s);
    Vector3 c = Vector3::Zero();
    for (int f = 0; f < 4; ++f) c += hand_->fingertip_position(s, static_cast<LeapFinger>(f)) / 4.0;
    return (c - T_world_palm.translation()).normalized();
  }

  // Stages 1-3 from the palm's current pose.
  std::vector<PrimitiveTarget> plan(const PrimitiveCandidate& candidate,
                                    const PrimitiveParameters& params, const Pose& T_world_object,
                                    const Pose& T_world_palm_now,
                                    const Eigen::VectorXd& q_now) const {
    require_rigid("T_world_object", T_world_object);
    require_rigid("T_world_palm_now", T_world_palm_now);
    const Pose grasp = T_world_object * candidate.T_object_palm * params.delta_T_hand;
    const Eigen::VectorXd q_grasp =
        hand_->tree().clamp_to_limits(candidate.q + params.delta_j_grasp);
    const Eigen::VectorXd q_pre =
        geometry_.q_open + params.p_pregrasp.cwiseProduct(candidate.q - geometry_.q_open);
    Pose pre = grasp;
    pre.translation() -= geometry_.backoff_m * approach_direction(grasp, candidate.q);
    std::vector<PrimitiveTarget> out;
    double t0 = 0;
    append(out, t0, timing_.pre_contact_s, PrimitiveStage::kPreContact, T_world_palm_now, pre,
           q_now, q_pre);
    t0 += timing_.pre_contact_s;
    append(out, t0, timing_.approach_s, PrimitiveStage::kApproach, pre, grasp, q_pre, q_pre);
    t0 += timing_.approach_s;
    append(out, t0, timing_.close_s, PrimitiveStage::kClose, grasp, grasp, q_pre, q_grasp);
    return out;
  }

  // Stage 4 from the state measured at the end of stage 3; times continue from start_time_s.
  std::vector<PrimitiveTarget> carry(const Pose& T_world_object_measured,
                                     const Pose& T_world_palm_measured,
                                     const Eigen::VectorXd& q_grasp_target,
                                     const Pose& T_world_object_goal,
                                     std::optional<LeapFinger> actuation_finger,
                                     const Vector3& d_act_object, double start_time_s) const {
    require_rigid("T_world_object_goal", T_world_object_goal);
    const Pose T_object_palm = inverse(T_world_object_measured) * T_world_palm_measured;
    std::vector<PrimitiveTarget> out;
    const int n = std::max(1, static_cast<int>(std::ceil(timing_.move_s / timing_.period_s)));
    Eigen::VectorXd q = q_grasp_target;
    for (int k = 1; k <= n; ++k) {
      const double u = interpolation_fraction(timing_.profile, double(k) / n);
      const Pose T_object = interpolate(T_world_object_measured, T_world_object_goal, u);
      PrimitiveTarget t;
      t.time_s = start_time_s + k * timing_.move_s / n;
      t.stage = PrimitiveStage::kMoveAndActuate;
      t.T_world_palm = T_object * T_object_palm;
      if (actuation_finger) {
        // Press: the tip target advances along d_act (fixed in the object frame, so in the palm
        // frame too), by differential IK on the finger's own joints from the previous target.
        const Vector3 d_palm = T_object_palm.linear().transpose() * d_act_object;
        const double step =
            geometry_.press_depth_m * (press_fraction(double(k) / n) - press_fraction(double(k - 1) / n));
        q = press_step(q, *actuation_finger, step * d_palm);
      }
      t.q_target = q;
      out.push_back(t);
    }
    return out;
  }

  // Joint targets after moving the finger's tip by delta_palm (palm frame), finger joints only.
  Eigen::VectorXd press_step(const Eigen::VectorXd& q, LeapFinger finger,
                             const Vector3& delta_palm) const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(q, Pose::Identity(), s);
    KinematicTree::Jacobian J(6, 16);
    hand_->tree().point_jacobian(s, hand_->fingertip_link(finger),
                                 LeapHand::fingertip_point(finger), J);
    const std::array<int, 4> joints = finger_joints(finger);
    Eigen::Matrix<double, 3, 4> Jf;
    for (int k = 0; k < 4; ++k) Jf.col(k) = J.col(joints[k]).head<3>();
    const Eigen::Matrix3d JJt = Jf * Jf.transpose() + 1e-6 * Eigen::Matrix3d::Identity();
    const Eigen::Vector4d dq = Jf.transpose() * JJt.ldlt().solve(delta_palm);
    Eigen::VectorXd out = q;
    for (int k = 0; k < 4; ++k) out(joints[k]) += dq(k);
    return hand_->tree().clamp_to_limits(out);
  }

  // How much of the press is done at normalised stage-4 time s.
  double press_fraction(double s) const {
    const double f = timing_.press_start_fraction;
    return interpolation_fraction(timing_.profile, (s - f) / (1.0 - f));
  }

  static std::array<int, 4> finger_joints(LeapFinger f) {
    const int b = 4 * static_cast<int>(f);
    return {b, b + 1, b + 2, b + 3};
  }

 private:
  void append(std::vector<PrimitiveTarget>& out, double t0, double duration, PrimitiveStage stage,
              const Pose& from, const Pose& to, const Eigen::VectorXd& q_from,
              const Eigen::VectorXd& q_to) const {
    const int n = std::max(1, static_cast<int>(std::ceil(duration / timing_.period_s)));
    for (int k = 1; k <= n; ++k) {
      const double u = interpolation_fraction(timing_.profile, double(k) / n);
      PrimitiveTarget t;
      t.time_s = t0 + k * duration / n;
      t.stage = stage;
      t.T_world_palm = interpolate(from, to, u);
      t.q_target = q_from + u * (q_to - q_from);
      out.push_back(t);
    }
  }

  const LeapHand* hand_;
  PrimitiveTiming timing_;
  PrimitiveGeometry geometry_;
};

// The policy's observation: the candidate palm pose relative to the object (position, then the
// first two columns of its rotation: a continuous 6-D representation), q_cand, and the actuation
// finger one-hot (zeros without one): 3 + 6 + 16 + 4 = 29 values.
inline constexpr int kPrimitiveObservationSize = 29;
inline Eigen::VectorXd primitive_observation(const PrimitiveCandidate& c) {
  Eigen::VectorXd o = Eigen::VectorXd::Zero(kPrimitiveObservationSize);
  o.head<3>() = c.T_object_palm.translation();
  o.segment<3>(3) = c.T_object_palm.linear().col(0);
  o.segment<3>(6) = c.T_object_palm.linear().col(1);
  o.segment<16>(9) = c.q;
  if (c.actuation_finger) o(25 + static_cast<int>(*c.actuation_finger)) = 1.0;
  return o;
}

}  // namespace codex
