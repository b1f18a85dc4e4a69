// The paper's unified, constraint-guided reward and its success criteria for one primitive episode.
//
// R = (sum_i w_i term_i) / (sum_i w_i) + sum_k bonus_k [stage k completed] + success_bonus
// [success], and R = 0 when a drop (a significant grasp displacement) is detected (the paper), or
// when the robot itself failed (RobotFault: out of reach, no IK solution, the arm hit the table).
// With drop_credit > 0 a dropped episode instead earns a little, graded by how long the grasp held
// (the learning signal of env/learning_signal.hpp; see drop_credit below). Shaped terms, each in
// [0, 1]:
//   stability  exp(-shift / stability_scale): the in-hand object shift between the end of grasping
//              and the end of the episode (translation + rotation_length x angle of T_palm_object)
//   lifting    the object's rise towards lift_height while it stays upright (tilt below max_tilt)
//   alignment  the acting fingertip's distance to p_act and its pad normal's alignment with d_act
//   force      the force along d_act relative to the required actuation force
// Stage bonuses: grasped (object shift during closing below the drop threshold), lifted, at goal
// (within tolerance of the searched pose T*), actuated (the mechanism passed its threshold, and not
// before the press began: an early actuation, the closing hand or a collision pushing the
// mechanism, completes no stage of the primitive, so it earns no bonus: while the bonus paid for
// it, two runs of the six-task table settled on it).
//
// Success criteria (what evaluation reports):
//   correct movement   the task's function is achieved, judged from the task and not from T*: at
//                      the moment the mechanism first passes its threshold (or at the end, if it
//                      never does) d_fnc points at p_tgt within aim_tolerance_rad, |p_tgt - p_fnc|
//                      lies in [min_distance_m, max_distance_m], and, where the task asks, the
//                      object is upright within max_tilt_rad (RewardParams::function). Unless
//                      function.enabled, it falls back to "reached T*".
//   reached goal pose  the object ended within goal_position/angle tolerance of T* (secondary)
//   correct actuation  the mechanism's displacement passed its threshold
//   grasp stability    the object did not slip in the hand by more than slip_translation_m or
//                      slip_angle_rad from the end of closing to the end of the episode; the
//                      translation is that of the object's point at the grasp centre (where the
//                      fingertips touched it), so it does not depend on where the object's frame
//                      has its origin (EpisodeMeasurements::grasp_centre_palm)
//   success            correct movement AND correct actuation AND no drop
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace codex {

// What the reward needs from one episode, measured by the backend.
// A failure of the robot itself that ends an episode (a backend with an arm reports it; see
// ReportsRobotFault in codex/env/backend.hpp): a palm target beyond the arm's reach, one the arm's
// IK cannot meet (or only by a jump between IK branches), or the arm touching the table or the
// scenery. Such an episode is a failure and earns 0.
enum class RobotFault { kNone, kUnreachable, kIk, kCollision };
inline const char* robot_fault_name(RobotFault f) {
  switch (f) {
    case RobotFault::kNone:
      return "none";
    case RobotFault::kUnreachable:
      return "unreachable";
    case RobotFault::kIk:
      return "ik";
    case RobotFault::kCollision:
      return "collision";
  }
  return "?";
}
struct RobotFaultReport {
  RobotFault kind = RobotFault::kNone;
  std::string detail;  // what happened, e.g. which link touched what
  bool any() const { return kind != RobotFault::kNone; }
};

struct EpisodeMeasurements {
  // The robot's fault that ended the episode early, if any (the rest is measured where it stopped).
  RobotFaultReport robot_fault;
  // The primitive's stage in which it occurred (primitive_stage_name; empty without a fault).
  std::string robot_fault_stage;
  Pose T_world_object_start = Pose::Identity();
  Pose T_world_object_end = Pose::Identity();
  Pose T_palm_object_after_grasp = Pose::Identity();  // end of stage 3
  Pose T_palm_object_end = Pose::Identity();          // end of stage 4
  // The grasp centre in the palm frame at the end of stage 3: the centroid of the fingertips that
  // touch the object (the executor measures it). Grasp stability's slip is the displacement, in the
  // palm frame, of the object's point that was there; without it, of the object frame's origin,
  // which for an origin far from the grasp counts a small in-hand rotation as centimetres of slip.
  std::optional<Vector3> grasp_centre_palm;
  Pose T_world_object_goal = Pose::Identity();
  double max_height_gain_m = 0;  // highest object rise above its start during stage 4
  double max_tilt_rad = 0;       // largest object tilt from its start orientation during stage 4
  double grasp_shift_during_close_m = 0;
  Vector3 actuation_tip_world = Vector3::Zero();  // acting fingertip at the end
  Vector3 actuation_pad_normal_world = Vector3::UnitX();
  Vector3 p_act_world = Vector3::Zero(), d_act_world = Vector3::UnitX();
  double force_along_d_act_n = 0;     // the acting fingertip's contact force along d_act (N)
  double mechanism_displacement = 0;  // the internal mechanism's displacement (m or rad)
  // Where the object was when the mechanism first passed the actuation threshold during stage 4
  // (the end pose if it never did), and whether it did.
  Pose T_world_object_at_actuation = Pose::Identity();
  bool passed_threshold = false;
  // When it did (s since the primitive's start; 0 if never), and when the press began: a crossing
  // before the press is an early actuation (another finger or a collision pushed the mechanism).
  double actuation_time_s = 0, press_start_time_s = 0;
  // Where in the primitive it did (empty if never): the stage's name (primitive_stage_name), and
  // in stage 4 whether during the move ("move and actuate: the move") or after it, at the goal.
  std::string actuation_stage;
  // How far the object was pushed before the fingers closed (start to end of stage 2, m).
  double approach_shift_m = 0;
  // The fraction of stage 4 (move and press) before the object's in-hand shift first exceeded the
  // drop threshold: 1 when it never did, 0 when the grasp had already failed during closing.
  double held_fraction = 1;
};

// The task's function, as a success criterion independent of the searched goal pose.
struct FunctionalSuccess {
  bool enabled = false;  // judge correct movement by it (functional_success(task) sets it)
  Vector3 p_fnc_object = Vector3::Zero(), d_fnc_object = Vector3::UnitX();
  Vector3 p_tgt_world = Vector3::Zero();
  double aim_tolerance_rad = 0.35;
  double min_distance_m = 0.0, max_distance_m = std::numeric_limits<double>::infinity();
  // Largest tilt of the object's up axis from the world's z allowed (infinity: not asked).
  double max_tilt_rad = std::numeric_limits<double>::infinity();
};

struct FunctionalCheck {
  double aim_rad = 0, distance_m = 0, tilt_rad = 0;
  bool aimed = false, in_range = false, upright = false, achieved = false;
};

// The criterion for the object at T_world_object.
inline FunctionalCheck check_function(const FunctionalSuccess& f, const Pose& T_world_object) {
  FunctionalCheck c;
  const Vector3 p = T_world_object * f.p_fnc_object;
  const Vector3 d = (T_world_object.linear() * f.d_fnc_object).normalized();
  const Vector3 to_target = f.p_tgt_world - p;
  c.distance_m = to_target.norm();
  c.aim_rad = c.distance_m > 0 ? std::atan2(d.cross(to_target).norm(), d.dot(to_target)) : 0.0;
  const Vector3 up = T_world_object.linear().col(2);
  c.tilt_rad = std::atan2(Vector3::UnitZ().cross(up).norm(), up.z());
  c.aimed = c.aim_rad <= f.aim_tolerance_rad;
  c.in_range = c.distance_m >= f.min_distance_m && c.distance_m <= f.max_distance_m;
  c.upright = c.tilt_rad <= f.max_tilt_rad;
  c.achieved = c.aimed && c.in_range && c.upright;
  return c;
}

struct RewardParams {
  double w_stability = 1.0, w_lifting = 1.0, w_alignment = 1.0, w_force = 1.0;
  double stability_scale_m = 0.01, rotation_length_m = 0.05;
  double lift_height_m = 0.05, max_tilt_rad = 0.5;
  double alignment_scale_m = 0.01;
  double required_force_n = 2.0;
  double drop_shift_m = 0.03;  // in-hand shift beyond this is a drop
  double bonus_grasped = 0.25, bonus_lifted = 0.25, bonus_at_goal = 0.5, bonus_actuated = 0.5,
         success_bonus = 2.0;
  double goal_position_tolerance_m = 0.03, goal_angle_tolerance_rad = 0.35;
  double actuation_threshold = 0.005;  // mechanism displacement that counts as actuated
  // Grasp stability: the in-hand slip allowed from the end of closing to the end (the paper:
  // "whether the object slips from the hand").
  double slip_translation_m = 0.01, slip_angle_rad = 10.0 * 3.14159265358979323846 / 180.0;
  // Correct movement by the task's function when function.enabled; otherwise by reaching T*.
  FunctionalSuccess function;
  // What a dropped episode earns. 0 (the paper's reward): nothing. When every episode drops, that
  // leaves PPO no reward difference to learn from (a new tool trained 5,952 episodes at a mean
  // return of exactly 0). With drop_credit = C in (0, bonus_grasped], a dropped episode earns
  //   C (exp(-s_close / drop_shift_m) + held_fraction) / 2
  // (s_close: the object's shift while the fingers closed): a grasp that held longer, or a closing
  // that pushed the object less, earns more, and, since a held episode earns at least bonus_grasped
  // plus a positive stability term, every episode that keeps the object still earns more than any
  // that drops it. CreditDropsWhenReturnsAreZero (codex/env/learning_signal.hpp) sets it during
  // training only when the paper's reward gives nothing to learn from.
  double drop_credit = 0;
};

// Checks what primitive_reward relies on; throws an Error naming the field otherwise.
inline void validate(const RewardParams& p) {
  if (!(std::isfinite(p.drop_shift_m) && p.drop_shift_m > 0))
    detail::throw_bad_argument("RewardParams::drop_shift_m", detail::format_value(p.drop_shift_m),
                               "must be finite and > 0");
  if (!(std::isfinite(p.drop_credit) && p.drop_credit >= 0 && p.drop_credit <= p.bonus_grasped))
    detail::throw_bad_argument(
        "RewardParams::drop_credit", detail::format_value(p.drop_credit),
        "must be in [0, bonus_grasped = " + detail::format_value(p.bonus_grasped) +
            "], so that an episode that keeps the object always earns more than one that drops it");
}

// A dropped episode's reward under p.drop_credit (0 when it is 0).
inline double dropped_episode_reward(const EpisodeMeasurements& m, const RewardParams& p) {
  if (p.drop_credit <= 0) return 0.0;
  const double closing = std::exp(-m.grasp_shift_during_close_m / p.drop_shift_m);
  const double held =
      m.grasp_shift_during_close_m > p.drop_shift_m ? 0.0 : std::clamp(m.held_fraction, 0.0, 1.0);
  return p.drop_credit * 0.5 * (closing + held);
}

struct RewardBreakdown {
  double stability = 0, lifting = 0, alignment = 0, force = 0;
  bool grasped = false, lifted = false, at_goal = false, actuated = false;
  bool dropped = false, correct_movement = false, correct_actuation = false, success = false;
  bool reached_goal_pose = false;  // within tolerance of T* at the end (secondary to movement)
  bool stable = false;             // grasped, and slipped no more than the allowance
  bool early_actuation = false;    // the mechanism passed its threshold before the press began
  RobotFault robot_fault = RobotFault::kNone;  // the robot's fault that ended the episode, if any
  // In-hand slip from the end of closing to the end: the translation at the grasp centre (the
  // object's origin if it was not measured) and the rotation.
  double slip_m = 0, slip_rad = 0;
  FunctionalCheck function;  // at actuation (or the end), when RewardParams::function is set
  double reward = 0;
};

inline double in_hand_shift(const Pose& a, const Pose& b, double rotation_length_m) {
  const PoseDistance d = pose_distance(a, b);
  return d.translation + rotation_length_m * d.angle;
}

// How far the object moved in the hand between two palm-frame poses of it, measured at the palm-
// frame point `centre` (the object's point that was there at `before`): translation and angle.
inline PoseDistance in_hand_slip(const Pose& T_palm_object_before, const Pose& T_palm_object_after,
                                 const Vector3& centre) {
  const Vector3 moved = T_palm_object_after * (inverse(T_palm_object_before) * centre);
  PoseDistance d = pose_distance(T_palm_object_before, T_palm_object_after);
  d.translation = (moved - centre).norm();
  return d;
}

inline RewardBreakdown primitive_reward(const EpisodeMeasurements& m, const RewardParams& p = {}) {
  RewardBreakdown r;
  // The reward's shift and the drop test keep the paper's object-pose difference; the stability
  // criterion measures the slip where the hand holds the object.
  const PoseDistance slip = pose_distance(m.T_palm_object_after_grasp, m.T_palm_object_end);
  const PoseDistance slip_at_grasp =
      m.grasp_centre_palm
          ? in_hand_slip(m.T_palm_object_after_grasp, m.T_palm_object_end, *m.grasp_centre_palm)
          : slip;
  r.slip_m = slip_at_grasp.translation;
  r.slip_rad = slip_at_grasp.angle;
  const double shift = slip.translation + p.rotation_length_m * slip.angle;
  r.dropped = shift > p.drop_shift_m || m.grasp_shift_during_close_m > p.drop_shift_m;
  r.stability = std::exp(-shift / p.stability_scale_m);
  const bool upright = m.max_tilt_rad <= p.max_tilt_rad;
  r.lifting = upright ? std::clamp(m.max_height_gain_m / p.lift_height_m, 0.0, 1.0) : 0.0;
  const double tip_distance = (m.actuation_tip_world - m.p_act_world).norm();
  const double align =
      std::max(0.0, m.actuation_pad_normal_world.normalized().dot(m.d_act_world.normalized()));
  r.alignment = std::exp(-tip_distance / p.alignment_scale_m) * align;
  r.force = std::clamp(m.force_along_d_act_n / p.required_force_n, 0.0, 1.0);
  const double weights = p.w_stability + p.w_lifting + p.w_alignment + p.w_force;
  double reward = (p.w_stability * r.stability + p.w_lifting * r.lifting +
                   p.w_alignment * r.alignment + p.w_force * r.force) /
                  weights;
  r.grasped = m.grasp_shift_during_close_m <= p.drop_shift_m;
  r.lifted = upright && m.max_height_gain_m >= p.lift_height_m;
  const PoseDistance to_goal = pose_distance(m.T_world_object_end, m.T_world_object_goal);
  r.at_goal = to_goal.translation <= p.goal_position_tolerance_m &&
              to_goal.angle <= p.goal_angle_tolerance_rad;
  r.actuated = m.mechanism_displacement >= p.actuation_threshold;
  if (p.function.enabled) {
    r.function = check_function(
        p.function, m.passed_threshold ? m.T_world_object_at_actuation : m.T_world_object_end);
    r.correct_movement = r.function.achieved;
  } else {
    r.correct_movement = r.at_goal;
  }
  r.early_actuation = m.passed_threshold && m.actuation_time_s < m.press_start_time_s;
  reward += p.bonus_grasped * r.grasped + p.bonus_lifted * r.lifted + p.bonus_at_goal * r.at_goal +
            p.bonus_actuated * (r.actuated && !r.early_actuation);
  r.reached_goal_pose = r.at_goal;
  r.stable = r.grasped && r.slip_m <= p.slip_translation_m && r.slip_rad <= p.slip_angle_rad;
  r.correct_actuation = r.actuated;
  r.robot_fault = m.robot_fault.kind;
  r.success = r.correct_movement && r.correct_actuation && !r.dropped && !m.robot_fault.any();
  if (r.success) reward += p.success_bonus;
  r.reward = m.robot_fault.any() ? 0.0 : r.dropped ? dropped_episode_reward(m, p) : reward;
  return r;
}

// The largest reward an episode can earn with these parameters.
inline double max_primitive_reward(const RewardParams& p = {}) {
  return 1.0 + p.bonus_grasped + p.bonus_lifted + p.bonus_at_goal + p.bonus_actuated +
         p.success_bonus;
}

}  // namespace codex
