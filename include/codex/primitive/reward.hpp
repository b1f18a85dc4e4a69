// The paper's unified, constraint-guided reward and its success criteria for one primitive episode.
//
// R = (sum_i w_i term_i) / (sum_i w_i) + sum_k bonus_k [stage k completed] + success_bonus
// [success], and R = 0 when a drop (a significant grasp displacement) is detected. Shaped terms,
// each in [0, 1]:
//   stability  exp(-shift / stability_scale): the in-hand object shift between the end of grasping
//              and the end of the episode (translation + rotation_length x angle of T_palm_object)
//   lifting    the object's rise towards lift_height while it stays upright (tilt below max_tilt)
//   alignment  the acting fingertip's distance to p_act and its pad normal's alignment with d_act
//   force      the force along d_act relative to the required actuation force
// Stage bonuses: grasped (object shift during closing below the drop threshold), lifted, at goal,
// actuated. Success = correct movement (object within position/orientation tolerance of T*) AND
// correct actuation (mechanism displacement beyond its threshold) AND no drop; each is reported.
#pragma once

#include <codex/geometry/se3.hpp>

#include <cmath>

namespace codex {

// What the reward needs from one episode, measured by the backend.
struct EpisodeMeasurements {
  Pose T_world_object_start = Pose::Identity();
  Pose T_world_object_end = Pose::Identity();
  Pose T_palm_object_after_grasp = Pose::Identity();  // end of stage 3
  Pose T_palm_object_end = Pose::Identity();          // end of stage 4
  Pose T_world_object_goal = Pose::Identity();
  double max_height_gain_m = 0;  // highest object rise above its start during stage 4
  double max_tilt_rad = 0;       // largest object tilt from its start orientation during stage 4
  double grasp_shift_during_close_m = 0;
  Vector3 actuation_tip_world = Vector3::Zero();  // acting fingertip at the end
  Vector3 actuation_pad_normal_world = Vector3::UnitX();
  Vector3 p_act_world = Vector3::Zero(), d_act_world = Vector3::UnitX();
  double force_along_d_act_n = 0;     // the acting fingertip's contact force along d_act (N)
  double mechanism_displacement = 0;  // the internal mechanism's displacement (m or rad)
};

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
};

struct RewardBreakdown {
  double stability = 0, lifting = 0, alignment = 0, force = 0;
  bool grasped = false, lifted = false, at_goal = false, actuated = false;
  bool dropped = false, correct_movement = false, correct_actuation = false, success = false;
  double reward = 0;
};

inline double in_hand_shift(const Pose& a, const Pose& b, double rotation_length_m) {
  const PoseDistance d = pose_distance(a, b);
  return d.translation + rotation_length_m * d.angle;
}

inline RewardBreakdown primitive_reward(const EpisodeMeasurements& m, const RewardParams& p = {}) {
  RewardBreakdown r;
  const double shift =
      in_hand_shift(m.T_palm_object_after_grasp, m.T_palm_object_end, p.rotation_length_m);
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
  reward += p.bonus_grasped * r.grasped + p.bonus_lifted * r.lifted + p.bonus_at_goal * r.at_goal +
            p.bonus_actuated * r.actuated;
  r.correct_movement = r.at_goal;
  r.correct_actuation = r.actuated;
  r.success = r.correct_movement && r.correct_actuation && !r.dropped;
  if (r.success) reward += p.success_bonus;
  r.reward = r.dropped ? 0.0 : reward;
  return r;
}

// The largest reward an episode can earn with these parameters.
inline double max_primitive_reward(const RewardParams& p = {}) {
  return 1.0 + p.bonus_grasped + p.bonus_lifted + p.bonus_at_goal + p.bonus_actuated +
         p.success_bonus;
}

}  // namespace codex
