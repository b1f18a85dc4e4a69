// A functional-manipulation task, simulator-agnostic: the tool (its shape as primitive parts), where
// and how it is actuated, where its function acts, the target it is aimed at, where it starts, and
// how an episode is rewarded and judged. It is composed from the library's own structs: the
// actuation is synthesis's ActuationSpec, the functional frame the goal search's, the goal-search
// settings the geometric scorer's, the reward and success criteria the primitive's RewardParams, the
// press the primitive's timing and geometry. A simulator adapter adds what is its own (the MuJoCo
// example: masses, the mechanism's joint, physics overrides) by deriving from it.
//
// BasicFunctionalTask<Hand> names fingers of that hand; FunctionalTask is the LEAP hand's. Task
// files (JSON) are read by task_file.hpp. The table top is the plane z = 0.
#pragma once

#include <codex/cem/geometric_scorer.hpp>
#include <codex/env/domain_randomisation.hpp>
#include <codex/env/executor.hpp>
#include <codex/env/primitive_env.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/primitive/reward.hpp>
#include <codex/synthesis/functional_grasp_problem.hpp>
#include <codex/task/object_shape.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace codex {

// The goal search's settings as a task states them: the geometric scorer's, with the object's
// lowest point at T* at least 5 cm above the table.
inline GeometricScorerParams task_goal_search_defaults() {
  GeometricScorerParams p;
  p.min_height_m = 0.05;
  return p;
}

// The press depth for a mechanism whose actuation point travels `full_travel_m` from rest to the
// end of its range: the primitive's default depth, or that travel where it is longer, so that the
// press can take the mechanism all the way (cut_box's slider travels 20 mm and needs 10 mm to
// trigger; the default 12 mm past the actuation point moved it only 7-10 mm).
inline double press_depth_for_travel(double full_travel_m,
                                     double default_depth_m = PrimitiveGeometry{}.press_depth_m) {
  detail::require_positive("press_depth_for_travel: default_depth_m", default_depth_m);
  if (!(full_travel_m >= 0.0) || !std::isfinite(full_travel_m))
    detail::throw_bad_argument("press_depth_for_travel: full_travel_m",
                               detail::format_value(full_travel_m), "must be finite and >= 0");
  return std::max(default_depth_m, full_travel_m);
}

template <HandModel Hand>
struct BasicFunctionalTask {
  using HandType = Hand;
  using Finger = typename Hand::Finger;

  std::string name, description, source;  // source: the file it was read from
  std::string fingerprint;  // io::task_fingerprint() of the file's JSON: which version of the task

  // The tool at rest, object frame: its rigid body and its moving (mechanism) parts.
  std::vector<ShapePart> body_parts, mechanism_parts;
  // The Coulomb friction coefficient between the hand and the tool: the mu of synthesis's friction
  // cones (FrictionModel::mu) and of a simulator's hand contacts alike, so that a grasp is
  // force-closed under the friction it is executed with. The paper's 0.5 unless the task file
  // gives object.friction.
  double contact_friction = 0.5;

  // Where and how it is pressed; synthesis's p_act, d_act (inward normal), the fingers that may
  // press (every finger of the hand unless the task file restricts them) and the force-closure
  // option (set per option by synthesize_grasps, from force_closure_options).
  BasicActuationSpec<Finger> actuation{Vector3::Zero(), -Vector3::UnitX(), all_fingers<Hand>(),
                                       false};
  // The ways of holding the tool the pipeline synthesises grasps for (task_grasps.hpp), each an
  // ActuationSpec::exclude_from_force_closure: false, the acting finger is part of the grasp's
  // force closure (the paper's Eq. 1); true, the other fingers hold the tool and the acting finger
  // waits off the mechanism until the press. Both by default, and the candidates that do best in a
  // short physical check are kept (the pipeline chooses, not the task file); a task
  // file's actuation.exclude_from_force_closure restricts it to one.
  std::vector<bool> force_closure_options = {false, true};
  FunctionalFrame function;  // p_fnc, d_fnc: where and which way the function acts
  // The function needs the object upright within this (radians; infinity: not asked).
  double function_max_tilt_rad = std::numeric_limits<double>::infinity();

  // The force (N) a fingertip must press with at p_act along d_act to take the mechanism to its
  // threshold, when the task file gives it (actuation.force_n): a simulator derives the
  // mechanism's spring from it, and the reward's force term pays in full at it.
  std::optional<double> actuation_force_n;

  std::string target_name = "target";
  Vector3 p_tgt_world = Vector3::Zero();
  std::vector<ShapePart> target_parts;  // static scenery, world frame

  // Start poses: the nominal one, perturbed in the table plane and in yaw (StartPoseSampler):
  // Gaussian noise, plus a uniform region (full sides along world x and y) and yaw range (half).
  Pose T_world_object_start = Pose::Identity();
  double start_position_noise_m = 0.01, start_yaw_noise_rad = 0.0;
  Eigen::Vector2d start_region_m = Eigen::Vector2d::Zero();
  double start_yaw_range_rad = 0.0;
  StartPoseDistribution start_distribution() const {
    return {start_position_noise_m, start_yaw_noise_rad, start_region_m, start_yaw_range_rad};
  }

  // Each episode's physics drawn around the nominal, in training and evaluation alike
  // (DomainRandomisation: +-20 % of the tool's mass, the hand's friction, the mechanism's spring
  // and the servo gains by default; a simulator applies it).
  DomainRandomisation randomisation;

  GeometricScorerParams goal_search = task_goal_search_defaults();
  // The reward's weights and scales, the success tolerances (goal_position_tolerance_m,
  // goal_angle_tolerance_rad) and the mechanism travel that counts as actuated
  // (actuation_threshold, in the mechanism joint's unit).
  RewardParams reward;
  // The press: its depth along d_act (geometry.press_depth_m) and when in the move it begins
  // (timing.press_start_fraction) and the hold at T* it happens in (timing.press_hold_s).
  PrimitiveTiming timing;
  PrimitiveGeometry geometry;

  // Every part of the object at rest (body and mechanism), object frame.
  std::vector<ShapePart> all_object_parts() const {
    std::vector<ShapePart> out = body_parts;
    out.insert(out.end(), mechanism_parts.begin(), mechanism_parts.end());
    return out;
  }
};
using FunctionalTask = BasicFunctionalTask<LeapHand>;

// The object at rest as one signed-distance field (object frame).
template <HandModel Hand>
Composite object_sdf(const BasicFunctionalTask<Hand>& task) {
  return parts_sdf(task.all_object_parts());
}

// The grasp-move-actuate primitive as this task runs it (its press depth and press timing); the
// trainer and the robot program both build it this way.
template <HandModel Hand>
BasicGraspMoveActuatePrimitive<Hand> make_primitive(const Hand& hand,
                                                    const BasicFunctionalTask<Hand>& task) {
  return BasicGraspMoveActuatePrimitive<Hand>(hand, task.timing, task.geometry);
}

// The task side of an episode with the object's goal pose T_goal.
template <HandModel Hand>
PrimitiveTask make_primitive_task(const BasicFunctionalTask<Hand>& task, const Pose& T_goal) {
  PrimitiveTask t;
  t.T_world_object_goal = T_goal;
  t.p_act_object = task.actuation.p_act_object;
  t.d_act_object = task.actuation.d_act_object;
  t.object_boxes = part_boxes(task.all_object_parts());
  return t;
}

// How far the goal tips the object's up axis from its start (aiming a tool often means tipping it).
template <HandModel Hand>
double goal_tilt_rad(const BasicFunctionalTask<Hand>& task, const Pose& T_goal) {
  const Vector3 up0 = task.T_world_object_start.linear().col(2), up = T_goal.linear().col(2);
  return std::atan2(up0.cross(up).norm(), up0.dot(up));
}

// The task's function as a success criterion, independent of any searched goal pose: d_fnc aimed
// at p_tgt within the task's angle tolerance, |p_tgt - p_fnc| within the goal search's standoff
// range widened by the task's position tolerance (the same execution allowance "reached T*"
// gets), upright where the task asks.
template <HandModel Hand>
FunctionalSuccess functional_success(const BasicFunctionalTask<Hand>& task) {
  FunctionalSuccess f;
  f.enabled = true;
  f.p_fnc_object = task.function.p_fnc_object;
  f.d_fnc_object = task.function.d_fnc_object;
  f.p_tgt_world = task.p_tgt_world;
  f.aim_tolerance_rad = task.reward.goal_angle_tolerance_rad;
  f.min_distance_m =
      std::max(0.0, task.goal_search.standoff_min_m - task.reward.goal_position_tolerance_m);
  f.max_distance_m = task.goal_search.standoff_max_m + task.reward.goal_position_tolerance_m;
  f.max_tilt_rad = task.function_max_tilt_rad;
  return f;
}

// The task's reward for the goal T_goal: its own parameters, with the tilt allowance grown by the
// tilt the goal itself needs, so that only tilting beyond the goal's counts against lifting, and
// correct movement judged by the task's function (functional_success).
template <HandModel Hand>
RewardParams make_reward_params(const BasicFunctionalTask<Hand>& task, const Pose& T_goal) {
  RewardParams r = task.reward;
  r.max_tilt_rad += goal_tilt_rad(task, T_goal);
  r.function = functional_success(task);
  return r;
}

// The training environment's configuration for the task at the goal T_goal: the task's start
// distribution and reward, on num_threads threads (0 = every core).
template <HandModel Hand>
PrimitiveEnvConfig make_env_config(const BasicFunctionalTask<Hand>& task, const Pose& T_goal,
                                   int num_threads = 0) {
  PrimitiveEnvConfig ec;
  ec.task = make_primitive_task(task, T_goal);
  ec.T_world_object_start = task.T_world_object_start;
  ec.start_position_noise_m = task.start_position_noise_m;
  ec.start_yaw_noise_rad = task.start_yaw_noise_rad;
  ec.start_region_m = task.start_region_m;
  ec.start_yaw_range_rad = task.start_yaw_range_rad;
  ec.reward = make_reward_params(task, T_goal);
  ec.num_threads = num_threads;
  return ec;
}

}  // namespace codex
