// The grasp-move-actuate primitive: four stages of time-stamped targets (palm pose in the world,
// one target per hand joint) that any backend follows. A template on the hand
// (BasicGraspMoveActuatePrimitive<Hand>, any HandModel); GraspMoveActuatePrimitive is the LEAP
// hand's.
//
//   1 pre-contact     the palm moves to the grasp pose backed off along the approach direction;
//                     the fingers to p_pregrasp between open and grasp
//   2 approach        the palm moves to the grasp pose
//                     T_world_object * T_object_palm(q_cand) * delta_T_hand
//   3 close           the fingers close to q_cand + delta_j_grasp (past contact, so they squeeze);
//                     the acting finger closes to its pre-press posture instead (below)
//   4 move + actuate  the object is carried to T*: the palm follows T(s) * T_object_palm_measured,
//                     T(s) interpolating from the measured object pose to T*, with
//                     T_object_palm_measured the object-to-hand transform measured at the end of
//                     stage 3, for move_s; then the palm holds there for press_hold_s while the acting
//                     fingertip presses the actuation point p_act where the measured transform puts
//                     it: from wherever the tip is to press_approach_m behind p_act on the line
//                     through p_act along d_act (or less far, if the tip is already further back),
//                     then along that line to press_depth_m past p_act (damped least squares on that
//                     finger's own joints, the tip target moving along the two straight segments).
//                     By default the press starts when the move ends
//                     (PrimitiveTiming::press_start_fraction = 1).
// The press aims at p_act, not at the synthesised contact: synthesis lets that contact lie within
// actuation_distance (1 cm) of p_act on any surface, and on a small actuator that is another face
// (cut_box's slider: the tip on its top face pushed forward and passed over it). The
// measured transform corrects for the object's shift in the hand during the close.
// The acting finger is held off the mechanism until the press: the policy's residual does not move
// its joints before then (it is blended in over the press, so the policy still chooses where the
// press ends), and the candidate's q_squeeze holds it press_clearance_m back from the mechanism
// (squeeze.hpp). A press that fired during the close or the carry would trigger the function
// before the tool is aimed.
// Stage 4 needs that measurement, so plan() gives stages 1-3 and carry() gives stage 4.
#pragma once

#include <codex/kinematics/leap_hand.hpp>
#include <codex/primitive/action.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

namespace codex {

enum class PrimitiveStage { kPreContact = 1, kApproach = 2, kClose = 3, kMoveAndActuate = 4 };
inline const char* primitive_stage_name(PrimitiveStage s) {
  switch (s) {
    case PrimitiveStage::kPreContact:
      return "pre-contact";
    case PrimitiveStage::kApproach:
      return "approach";
    case PrimitiveStage::kClose:
      return "close";
    case PrimitiveStage::kMoveAndActuate:
      return "move and actuate";
  }
  return "?";
}

struct PrimitiveTarget {
  double time_s = 0;  // since the primitive's start
  PrimitiveStage stage = PrimitiveStage::kPreContact;
  Pose T_world_palm = Pose::Identity();
  Eigen::VectorXd q_target;  // one per hand joint, the hand's order
};

// How a stage moves from its start to its end target over normalised time s in [0, 1].
enum class InterpolationProfile {
  kMinimumJerk,  // 10 s^3 - 15 s^4 + 6 s^5: zero velocity and acceleration at both ends
  kLinear,       // constant speed
};

struct PrimitiveTiming {
  double pre_contact_s = 1.0, approach_s = 0.5, close_s = 0.5, move_s = 2.0;
  // Stage 4's hold at T* after the move, during which the press happens (0: no hold, the press
  // must then start within the move).
  double press_hold_s = 0.5;
  double period_s = 0.05;  // spacing of the targets
  InterpolationProfile profile = InterpolationProfile::kMinimumJerk;
  // When, as a fraction of the move, the press begins; it ends with the hold. 1 (the default): the
  // object is at T* before the finger moves. Below 1 the press overlaps the move (0: all the way
  // through it). In [0, 1], and below 1 when press_hold_s is 0. The function acts when the mechanism
  // passes its threshold, so a press during the move sprays before the tool is aimed: on
  // spray_plant the best Analytical candidate achieved the function in 0 % of trials with 0 and
  // 90 % with 0.5.
  double press_start_fraction = 1.0;
};

struct PrimitiveGeometry {
  double backoff_m = 0.06;       // stage 1 distance behind the grasp pose along the approach
  double press_depth_m = 0.012;    // how far past p_act the acting tip presses, along d_act
  double press_approach_m = 0.005;  // how far behind p_act (along -d_act) the press line starts
  // The press's force along d_act (N), commanded the way a position servo commands a force: the
  // acting finger's joint targets on the press path are offset by tau / kp, tau = J^T d_act F
  // (the joint torques that hold F at the tip, J its contact point's Jacobian), so that the
  // servos push with F where the mechanism holds the tip back from its target. The offset grows
  // with the press. 0 (the default): no offset; the press pushes with what its depth past p_act
  // gives (servo_stiffness_nm_per_rad times the tip's shortfall, about 1-2 N for the LEAP hand
  // in simulation at 12 mm).
  double press_force_n = 0.0;
  // The hand servos' position gain kp (N·m/rad) the offset is computed for; needed with a force.
  double servo_stiffness_nm_per_rad = 0.0;
  // The fingers' open posture, one value per hand joint; empty means every joint at 0.
  Eigen::VectorXd q_open;
};

// A grasp candidate as the primitive needs it (object frame).
template <typename Hand>
struct BasicPrimitiveCandidate {
  static_assert(check_hand_model<Hand>());
  using HandType = Hand;
  Pose T_object_palm = Pose::Identity();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(Hand::kNumJoints);
  std::optional<typename Hand::Finger> actuation_finger;
  // Where stage 3 closes the fingers to before the policy's residual: past q so that they squeeze
  // (squeeze.hpp's with_squeeze sets it from the object); empty means q itself.
  Eigen::VectorXd q_squeeze;
  // The grasp holds the object without the acting finger (it was synthesised with force closure
  // over the other fingers): the squeeze may hold that finger off the mechanism until the press.
  // Otherwise the acting finger is part of the grasp and rests at its contact.
  bool holds_without_actuation_finger = false;
};
using PrimitiveCandidate = BasicPrimitiveCandidate<LeapHand>;

inline double minimum_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

inline double interpolation_fraction(InterpolationProfile p, double s) {
  return p == InterpolationProfile::kLinear ? std::clamp(s, 0.0, 1.0) : minimum_jerk(s);
}

template <typename Hand>
class BasicGraspMoveActuatePrimitive {
  static_assert(check_hand_model<Hand>(),
                "BasicGraspMoveActuatePrimitive<Hand>: Hand is not a codex HandModel (see above)");

 public:
  using HandType = Hand;
  using Finger = typename Hand::Finger;
  using Candidate = BasicPrimitiveCandidate<Hand>;
  using Parameters = BasicPrimitiveParameters<Hand>;
  static constexpr int kNumJoints = Hand::kNumJoints;

  BasicGraspMoveActuatePrimitive(const Hand& hand, PrimitiveTiming timing = {},
                                 PrimitiveGeometry geometry = {})
      : hand_(&hand), timing_(timing), geometry_(std::move(geometry)) {
    for (double d : {timing_.pre_contact_s, timing_.approach_s, timing_.close_s, timing_.move_s,
                     timing_.period_s})
      detail::require_positive("PrimitiveTiming durations", d);
    if (!(std::isfinite(timing_.press_hold_s) && timing_.press_hold_s >= 0.0))
      detail::throw_bad_argument("PrimitiveTiming::press_hold_s", detail::format_value(timing_.press_hold_s),
                                 "must be finite and >= 0");
    if (!(timing_.press_start_fraction >= 0.0 && timing_.press_start_fraction <= 1.0))
      detail::throw_bad_argument("PrimitiveTiming::press_start_fraction",
                                 detail::format_value(timing_.press_start_fraction),
                                 "must be in [0, 1]");
    if (timing_.press_hold_s == 0.0 && timing_.press_start_fraction == 1.0)
      detail::throw_bad_argument("PrimitiveTiming::press_start_fraction", "1 with press_hold_s 0",
                                 "leaves no time to press: give press_hold_s > 0 or start the press "
                                 "within the move (< 1)");
    if (geometry_.q_open.size() == 0) geometry_.q_open = Eigen::VectorXd::Zero(kNumJoints);
    if (geometry_.q_open.size() != kNumJoints)
      detail::throw_bad_argument("PrimitiveGeometry::q_open",
                                 std::to_string(geometry_.q_open.size()) + " values",
                                 "must have " + std::to_string(kNumJoints) + " (one per joint " +
                                     "of the " + std::string(Hand::kName) + " hand) or none");
    detail::require_finite("PrimitiveGeometry::q_open", geometry_.q_open);
    if (!(std::isfinite(geometry_.press_force_n) && geometry_.press_force_n >= 0.0))
      detail::throw_bad_argument("PrimitiveGeometry::press_force_n",
                                 detail::format_value(geometry_.press_force_n),
                                 "must be finite and >= 0");
    if (geometry_.press_force_n > 0.0 && !(std::isfinite(geometry_.servo_stiffness_nm_per_rad) &&
                                           geometry_.servo_stiffness_nm_per_rad > 0.0))
      detail::throw_bad_argument("PrimitiveGeometry::servo_stiffness_nm_per_rad",
                                 detail::format_value(geometry_.servo_stiffness_nm_per_rad),
                                 "must be > 0 with a press force (the servos' kp, N·m/rad)");
    // Each finger's joints, for the press: the coordinates on its fingertip's chain.
    for (int f = 0; f < Hand::kNumFingers; ++f) {
      std::vector<int> dofs = hand.tree().ancestor_dofs(hand.fingertip_link(finger_at<Hand>(f)));
      std::sort(dofs.begin(), dofs.end());
      finger_dofs_[static_cast<std::size_t>(f)] = std::move(dofs);
    }
  }

  const Hand& hand() const { return *hand_; }
  const PrimitiveTiming& timing() const { return timing_; }
  const PrimitiveGeometry& geometry() const { return geometry_; }

  // The approach direction (world): from the palm origin towards the candidate's fingertip
  // centroid.
  Vector3 approach_direction(const Pose& T_world_palm, const Eigen::VectorXd& q) const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(q, T_world_palm, s);
    Vector3 c = Vector3::Zero();
    for (int f = 0; f < Hand::kNumFingers; ++f)
      c += fingertip_position(*hand_, s, finger_at<Hand>(f)) / double(Hand::kNumFingers);
    return (c - T_world_palm.translation()).normalized();
  }

  // Stage 3's joint targets: the candidate's squeeze (or q_cand without one) plus the residual,
  // within the joint limits; the acting finger's joints take no residual (they wait for the press).
  Eigen::VectorXd grasp_target(const Candidate& candidate, const Parameters& params) const {
    const Eigen::VectorXd& base = candidate.q_squeeze.size() > 0 ? candidate.q_squeeze : candidate.q;
    if (base.size() != kNumJoints)
      detail::throw_bad_argument("PrimitiveCandidate::q_squeeze",
                                 std::to_string(base.size()) + " values",
                                 "must have " + std::to_string(kNumJoints) + " or none");
    Eigen::VectorXd residual = params.delta_j_grasp;
    if (candidate.actuation_finger)
      for (int j : finger_joints(*candidate.actuation_finger))
        residual(j) = 0.0;
    return hand_->tree().clamp_to_limits(base + residual);
  }

  // The acting fingertip's press path (palm frame): from `tip_now` to `start`, press_approach_m
  // behind the actuation point on the line through it along d_act (or tip_now's own distance
  // behind, if larger), then along d_act to `end`, press_depth_m past it. The actuation point is
  // p_act (object frame) seen from the palm at T_object_palm (measured), moved by the policy's
  // residual on that finger's joints (the tip's shift from q_cand to q_cand + residual).
  struct PressPath {
    Vector3 tip_now = Vector3::Zero(), start = Vector3::Zero(), end = Vector3::Zero();
    // The point a fraction f in [0, 1] of the way along the two segments, by length.
    Vector3 at(double f) const {
      const double a = (start - tip_now).norm(), b = (end - start).norm();
      const double s = std::clamp(f, 0.0, 1.0) * (a + b);
      if (a + b == 0.0) return end;
      if (s <= a) return a > 0.0 ? Vector3(tip_now + (s / a) * (start - tip_now)) : start;
      return start + ((s - a) / b) * (end - start);
    }
  };
  PressPath press_path(const Candidate& candidate, const Parameters& params,
                       const Pose& T_object_palm, const Vector3& p_act_object,
                       const Vector3& d_act_object, const Vector3& tip_now) const {
    if (!candidate.actuation_finger)
      detail::throw_bad_argument("press_path: the candidate", "no actuation finger",
                                 "must have one to press with");
    const Finger finger = *candidate.actuation_finger;
    auto s = hand_->tree().make_state();
    Eigen::VectorXd q = candidate.q;
    hand_->tree().forward_kinematics(hand_->tree().clamp_to_limits(q), Pose::Identity(), s);
    const Vector3 tip_cand = fingertip_position(*hand_, s, finger);
    for (int j : finger_joints(finger)) q(j) += params.delta_j_grasp(j);
    hand_->tree().forward_kinematics(hand_->tree().clamp_to_limits(q), Pose::Identity(), s);
    const Vector3 shift = fingertip_position(*hand_, s, finger) - tip_cand;
    const Pose T_palm_object = inverse(T_object_palm);
    const Vector3 d = (T_palm_object.linear() * d_act_object).normalized();
    const Vector3 a = T_palm_object * p_act_object + shift;
    const double behind = std::min((tip_now - a).dot(d), -geometry_.press_approach_m);
    return {tip_now, a + behind * d, a + geometry_.press_depth_m * d};
  }

  // Stages 1-3 from the palm's current pose.
  std::vector<PrimitiveTarget> plan(const Candidate& candidate, const Parameters& params, const Pose& T_world_object,
                                    const Pose& T_world_palm_now,
                                    const Eigen::VectorXd& q_now) const {
    require_rigid("T_world_object", T_world_object);
    require_rigid("T_world_palm_now", T_world_palm_now);
    const Pose grasp = T_world_object * candidate.T_object_palm * params.delta_T_hand;
    const Eigen::VectorXd q_grasp = grasp_target(candidate, params);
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

  // Stage 4 from the state measured at the end of stage 3; times continue from start_time_s. The
  // fingers start at grasp_target(candidate, params); p_act_object and d_act_object are the
  // actuation point and the pressing direction (object frame).
  std::vector<PrimitiveTarget> carry(const Candidate& candidate, const Parameters& params,
                                     const Pose& T_world_object_measured,
                                     const Pose& T_world_palm_measured,
                                     const Pose& T_world_object_goal, const Vector3& p_act_object,
                                     const Vector3& d_act_object, double start_time_s) const {
    require_rigid("T_world_object_goal", T_world_object_goal);
    require_rigid("T_world_object_measured", T_world_object_measured);
    require_rigid("T_world_palm_measured", T_world_palm_measured);
    const Pose T_object_palm = inverse(T_world_object_measured) * T_world_palm_measured;
    std::vector<PrimitiveTarget> out;
    const int n_move = std::max(1, static_cast<int>(std::ceil(timing_.move_s / timing_.period_s)));
    const int n_hold = static_cast<int>(std::ceil(timing_.press_hold_s / timing_.period_s));
    Eigen::VectorXd q = grasp_target(candidate, params);
    PressPath press{};
    Vector3 d_palm = Vector3::Zero();
    if (candidate.actuation_finger) {
      detail::require_finite("p_act_object", p_act_object);
      if (!(d_act_object.allFinite() && d_act_object.norm() > 0.0))
        detail::throw_bad_argument("d_act_object", detail::format_value(d_act_object),
                                   "must be a finite non-zero direction");
      auto st = hand_->tree().make_state();
      hand_->tree().forward_kinematics(q, Pose::Identity(), st);
      press = press_path(candidate, params, T_object_palm, p_act_object, d_act_object,
                         fingertip_position(*hand_, st, *candidate.actuation_finger));
      d_palm = T_object_palm.linear().transpose() * d_act_object.normalized();
    }
    const double total_s = timing_.move_s + timing_.press_hold_s;
    for (int k = 1; k <= n_move + n_hold; ++k) {
      const double t_rel = k <= n_move ? k * timing_.move_s / n_move
                                       : timing_.move_s + (k - n_move) * timing_.press_hold_s / n_hold;
      const double u = interpolation_fraction(timing_.profile, std::min(1.0, t_rel / timing_.move_s));
      const Pose T_object = interpolate(T_world_object_measured, T_world_object_goal, u);
      PrimitiveTarget t;
      t.time_s = start_time_s + t_rel;
      t.stage = PrimitiveStage::kMoveAndActuate;
      t.T_world_palm = T_object * T_object_palm;
      if (candidate.actuation_finger) {
        // Press: the tip target moves along the press path (fixed in the object frame, so in the
        // palm frame too); each step corrects towards it from the previous joint target.
        const double f = press_fraction(t_rel / total_s);
        if (f > 0.0) q = press_towards(q, *candidate.actuation_finger, press.at(f), 2);
        t.q_target = f > 0.0 && geometry_.press_force_n > 0.0
                         ? hand_->tree().clamp_to_limits(
                               q + press_force_offset(q, *candidate.actuation_finger, d_palm,
                                                      f * geometry_.press_force_n))
                         : q;
      } else {
        t.q_target = q;
      }
      out.push_back(t);
    }
    return out;
  }

  // The joint target offsets (finger joints only) at which the servos, of stiffness
  // servo_stiffness_nm_per_rad, hold force_n along direction_palm at the finger's tip when the
  // tip is held at q's position: J^T d F / kp.
  Eigen::VectorXd press_force_offset(const Eigen::VectorXd& q, Finger finger,
                                     const Vector3& direction_palm, double force_n) const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(q, Pose::Identity(), s);
    KinematicTree::Jacobian J(6, kNumJoints);
    hand_->tree().point_jacobian(s, hand_->fingertip_link(finger), hand_->fingertip_point(finger),
                                 J);
    Eigen::VectorXd out = Eigen::VectorXd::Zero(kNumJoints);
    if (!(force_n > 0.0)) return out;
    for (int j : finger_joints(finger))
      out(j) = J.col(j).template head<3>().dot(direction_palm) * force_n /
               geometry_.servo_stiffness_nm_per_rad;
    return out;
  }

  // Joint targets after moving the finger's tip by delta_palm (palm frame), finger joints only
  // (damped least squares on the tip's position Jacobian).
  Eigen::VectorXd press_step(const Eigen::VectorXd& q, Finger finger,
                             const Vector3& delta_palm) const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(q, Pose::Identity(), s);
    return step_from(s, q, finger, delta_palm);
  }

  // Joint targets after `iterations` such steps of the finger's tip towards target_palm (palm
  // frame), each from the tip where the previous one left it (one forward kinematics per step).
  Eigen::VectorXd press_towards(Eigen::VectorXd q, Finger finger, const Vector3& target_palm,
                                int iterations) const {
    auto s = hand_->tree().make_state();
    for (int it = 0; it < iterations; ++it) {
      hand_->tree().forward_kinematics(q, Pose::Identity(), s);
      q = step_from(s, q, finger, target_palm - fingertip_position(*hand_, s, finger));
    }
    return q;
  }

 private:
  // press_step's damped-least-squares step with the forward kinematics of q already in s.
  Eigen::VectorXd step_from(const KinematicState& s, const Eigen::VectorXd& q, Finger finger,
                            const Vector3& delta_palm) const {
    KinematicTree::Jacobian J(6, kNumJoints);
    hand_->tree().point_jacobian(s, hand_->fingertip_link(finger), hand_->fingertip_point(finger),
                                 J);
    const std::vector<int>& joints = finger_joints(finger);
    const int n = static_cast<int>(joints.size());
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kNumJoints> Jf(3, n);
    for (int k = 0; k < n; ++k) Jf.col(k) = J.col(joints[static_cast<std::size_t>(k)]).head<3>();
    const Eigen::Matrix3d JJt = Jf * Jf.transpose() + 1e-6 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNumJoints, 1> dq =
        Jf.transpose() * JJt.ldlt().solve(delta_palm);
    Eigen::VectorXd out = q;
    for (int k = 0; k < n; ++k) out(joints[static_cast<std::size_t>(k)]) += dq(k);
    return hand_->tree().clamp_to_limits(out);
  }

 public:
  // How much of the press is done at normalised stage-4 time s (s = 1 at the end of the hold).
  double press_fraction(double s) const {
    const double total = timing_.move_s + timing_.press_hold_s;
    const double start = timing_.press_start_fraction * timing_.move_s / total;
    return interpolation_fraction(timing_.profile, (s - start) / (1.0 - start));
  }

  // When the press begins, in seconds after the start of stage 4.
  double press_start_s() const { return timing_.press_start_fraction * timing_.move_s; }

  // The joint coordinates that move finger f's tip, ascending.
  const std::vector<int>& finger_joints(Finger f) const {
    return finger_dofs_[static_cast<std::size_t>(f)];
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

  const Hand* hand_;
  PrimitiveTiming timing_;
  PrimitiveGeometry geometry_;
  std::array<std::vector<int>, Hand::kNumFingers> finger_dofs_;
};
using GraspMoveActuatePrimitive = BasicGraspMoveActuatePrimitive<LeapHand>;

// The candidate's part of the policy's observation: the candidate palm pose relative to the object (position, then the
// first two columns of its rotation: a continuous 6-D representation), q_cand, and the actuation
// finger one-hot (zeros without one): 3 + 6 + joints + fingers values.
template <HandModel Hand>
inline constexpr int primitive_observation_size = 9 + Hand::kNumJoints + Hand::kNumFingers;
inline constexpr int kPrimitiveObservationSize = primitive_observation_size<LeapHand>;

template <HandModel Hand>
Eigen::VectorXd primitive_observation(const BasicPrimitiveCandidate<Hand>& c) {
  Eigen::VectorXd o = Eigen::VectorXd::Zero(primitive_observation_size<Hand>);
  o.head<3>() = c.T_object_palm.translation();
  o.segment<3>(3) = c.T_object_palm.linear().col(0);
  o.segment<3>(6) = c.T_object_palm.linear().col(1);
  o.template segment<Hand::kNumJoints>(9) = c.q;
  if (c.actuation_finger) o(9 + Hand::kNumJoints + static_cast<int>(*c.actuation_finger)) = 1.0;
  return o;
}

// The policy's whole observation: the candidate's (above), then where the object starts in the
// robot's base frame, T_base_object (its position, then the first two columns of its rotation), so
// that the residual can depend on where the tool stands (the paper's relative hand pose).
inline constexpr int kStartPoseObservationSize = 9;
template <HandModel Hand>
inline constexpr int policy_observation_size =
    primitive_observation_size<Hand> + kStartPoseObservationSize;

template <HandModel Hand>
Eigen::VectorXd policy_observation(const BasicPrimitiveCandidate<Hand>& c,
                                   const Pose& T_base_object) {
  Eigen::VectorXd o(policy_observation_size<Hand>);
  o.head<primitive_observation_size<Hand>>() = primitive_observation(c);
  o.segment<3>(primitive_observation_size<Hand>) = T_base_object.translation();
  o.segment<3>(primitive_observation_size<Hand> + 3) = T_base_object.linear().col(0);
  o.segment<3>(primitive_observation_size<Hand> + 6) = T_base_object.linear().col(1);
  return o;
}

}  // namespace codex
