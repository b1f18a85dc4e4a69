// Runs the grasp-move-actuate primitive on any backend (Simulator or Hardware) and measures what
// the reward needs. On Hardware the executor first checks ready(), clips every joint target to the
// hardware's limits, and calls stop() if anything throws before rethrowing.
#pragma once

#include <codex/env/backend.hpp>
#include <codex/geometry/scene_box.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/primitive/reward.hpp>

#include <algorithm>
#include <concepts>
#include <limits>
#include <optional>

namespace codex {

// The task side of an episode: where the object should go and where/how it is actuated (object
// frame).
struct PrimitiveTask {
  Pose T_world_object_goal = Pose::Identity();
  Vector3 p_act_object = Vector3::Zero();
  Vector3 d_act_object = Vector3::UnitX();
  // The tool's parts as boxes (object frame): what a backend that plans its arm's motion
  // (PlansArmMotion) keeps clear of the table and the scenery while carrying it. Empty: the carried
  // tool is not checked.
  std::vector<SceneBox> object_boxes;
};

// How far a backend that plans its arm's motion lifts the palm straight up at the start of the
// carry, before the transit to the goal is planned (the tool off the table first).
inline constexpr double kCarryLiftM = 0.05;

// A fingertip pressing on the object with more than this (N) touches it: the grasp centre, where
// grasp stability's slip is measured, is the centroid of the touching fingertips.
inline constexpr double kGraspTouchForceN = 1e-3;

// The grasp centre in the palm frame: the centroid of the fingertips pressing on the object now
// (every fingertip's, if none does).
template <HandModel Hand, typename B>
Vector3 grasp_centre_palm(const Hand& hand, const B& backend) {
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(hand.tree().clamp_to_limits(backend.joint_positions()),
                                 Pose::Identity(), s);
  Vector3 touching_sum = Vector3::Zero(), all_sum = Vector3::Zero();
  int touching = 0;
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const auto finger = finger_at<Hand>(f);
    const Vector3 tip = fingertip_position(hand, s, finger);
    all_sum += tip;
    if (backend.fingertip_force(finger).norm() > kGraspTouchForceN) {
      touching_sum += tip;
      ++touching;
    }
  }
  return touching > 0 ? Vector3(touching_sum / touching)
                      : Vector3(all_sum / double(Hand::kNumFingers));
}

struct EpisodeResult {
  RewardBreakdown reward;
  EpisodeMeasurements measurements;
  std::vector<PrimitiveTarget> targets;  // everything commanded, in order
};

// The hand comes from the primitive (BasicGraspMoveActuatePrimitive<Hand>); the backend must drive
// that hand (PrimitiveBackend<B, Hand>, checked with a message naming what is missing).
// on_target(t), when given, is called with every target right after it is commanded and before
// the backend advances to it: it tells an observer (a video recorder, a logger) which stage the
// motion that follows belongs to. It must not command the backend.
template <typename B, HandModel Hand, typename OnTarget>
requires std::invocable<OnTarget&, const PrimitiveTarget&> EpisodeResult execute_primitive(
    B& backend, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    const BasicPrimitiveCandidate<Hand>& candidate, const BasicPrimitiveParameters<Hand>& params,
    const PrimitiveTask& task, const RewardParams& reward_params, OnTarget&& on_target) {
  static_assert(check_primitive_backend<B, Hand>());
  const Hand& hand = primitive.hand();
  validate(reward_params);
  if constexpr (Hardware<B, Hand>) {
    const ReadyStatus status = backend.ready();
    if (!status.ok) throw HardwareError("hardware", "not ready: " + status.why);
  }
  EpisodeResult result;
  EpisodeMeasurements& m = result.measurements;
  // A robot that faulted (ReportsRobotFault) is commanded no further: the episode ends there.
  const auto faulted = [&] {
    if constexpr (backend_requirements::ReportsRobotFault<B>)
      return backend.robot_fault().any();
    else
      return false;
  };
  const auto follow = [&](const std::vector<PrimitiveTarget>& targets, double& clock,
                          auto&& after_step) {
    for (const auto& t : targets) {
      if (faulted()) {
        // A fault found before this target was commanded (a planned motion refused) belongs to
        // its stage.
        if (m.robot_fault_stage.empty()) m.robot_fault_stage = primitive_stage_name(t.stage);
        return;
      }
      Eigen::VectorXd q = t.q_target;
      if constexpr (Hardware<B, Hand>)
        q = q.cwiseMax(backend.joint_lower_limits()).cwiseMin(backend.joint_upper_limits());
      backend.command(t.T_world_palm, q);
      on_target(t);
      backend.advance(t.time_s - clock);
      clock = t.time_s;
      result.targets.push_back(t);
      if (faulted() && m.robot_fault_stage.empty())
        m.robot_fault_stage = primitive_stage_name(t.stage);
      after_step(t);
    }
  };
  const auto run = [&] {
    m.T_world_object_start = backend.object_pose();
    m.T_world_object_goal = task.T_world_object_goal;
    double clock = 0;
    const auto stages = primitive.plan(candidate, params, m.T_world_object_start,
                                       backend.palm_pose(), backend.joint_positions());
    // A backend that plans its arm's motion plans stage 1 to a configuration from which it takes
    // stages 2-3 (the approach and the close), and the carry's move to one at the goal.
    const auto plan_free_motion = [&](const std::vector<PrimitiveTarget>& targets,
                                      std::size_t free_count, double start_s, double lift_m,
                                      std::vector<SceneBox> carried_palm,
                                      std::vector<SceneBox> obstacles_world) {
      if constexpr (backend_requirements::PlansArmMotion<B>) {
        if (free_count == 0) return;
        ArmFreeMotion motion;
        for (std::size_t k = 0; k < free_count; ++k) {
          motion.times_s.push_back(targets[k].time_s - start_s);
          motion.palm_path.push_back(targets[k].T_world_palm);
        }
        motion.T_world_palm_end = targets[free_count - 1].T_world_palm;
        for (std::size_t k = free_count; k < targets.size(); ++k)
          motion.then_palm.push_back(targets[k].T_world_palm);
        motion.lift_m = lift_m;
        motion.carried_palm = std::move(carried_palm);
        motion.obstacles_world = std::move(obstacles_world);
        motion.q_hand = targets[free_count - 1].q_target;
        backend.plan_free_motion(motion);
      } else {
        (void)targets, (void)free_count, (void)start_s, (void)lift_m, (void)carried_palm,
            (void)obstacles_world;
      }
    };
    const auto pre_contact = [](const PrimitiveTarget& t) {
      return t.stage == PrimitiveStage::kPreContact;
    };
    // The motion to the pre-grasp keeps clear of the object where it is, so that the arm does not
    // knock it over on the way (on spray_plant a fifth of the arm's trials did, before the close).
    std::vector<SceneBox> object_on_table;
    if constexpr (backend_requirements::PlansArmMotion<B>)
      for (SceneBox b : task.object_boxes) {
        b.T_frame_box = m.T_world_object_start * b.T_frame_box;
        object_on_table.push_back(b);
      }
    plan_free_motion(
        stages, static_cast<std::size_t>(std::count_if(stages.begin(), stages.end(), pre_contact)),
        0.0, 0.0, {}, std::move(object_on_table));
    Pose object_at_close_start = m.T_world_object_start;
    bool closing = false;
    // The first time the mechanism passes its threshold, in any stage: where the object was, and
    // when and in which stage (in stage 4, during the move or at the goal).
    double move_end_s = std::numeric_limits<double>::infinity();
    const auto watch_threshold = [&](const PrimitiveTarget& t) {
      if (!m.passed_threshold &&
          backend.mechanism_displacement() >= reward_params.actuation_threshold) {
        m.passed_threshold = true;
        m.T_world_object_at_actuation = backend.object_pose();
        m.actuation_time_s = t.time_s;
        m.actuation_stage = primitive_stage_name(t.stage);
        if (t.stage == PrimitiveStage::kMoveAndActuate)
          m.actuation_stage += t.time_s <= move_end_s ? ": the move" : ": at the goal";
      }
    };
    follow(stages, clock, [&](const PrimitiveTarget& t) {
      watch_threshold(t);
      if (t.stage == PrimitiveStage::kClose && !closing) {
        closing = true;
        object_at_close_start = backend.object_pose();
        m.approach_shift_m =
            (object_at_close_start.translation() - m.T_world_object_start.translation()).norm();
      }
    });
    const Pose object_after_grasp = backend.object_pose(), palm_after_grasp = backend.palm_pose();
    m.grasp_shift_during_close_m =
        (object_after_grasp.translation() - object_at_close_start.translation()).norm();
    m.T_palm_object_after_grasp = inverse(palm_after_grasp) * object_after_grasp;
    m.grasp_centre_palm = grasp_centre_palm(hand, backend);
    m.press_start_time_s = clock + primitive.press_start_s();
    const auto carry =
        primitive.carry(candidate, params, object_after_grasp, palm_after_grasp,
                        task.T_world_object_goal, task.p_act_object, task.d_act_object, clock);
    // How long the grasp held: the first target of stage 4 at which the object's in-hand shift
    // (the reward's drop measure) passed the drop threshold.
    const double carry_start_s = clock;
    const double carry_end_s = carry.empty() ? clock : carry.back().time_s;
    std::optional<double> dropped_at_s;
    if (m.grasp_shift_during_close_m > reward_params.drop_shift_m) dropped_at_s = carry_start_s;
    // A backend that plans its arm's motion does not carry a tool the close already lost (moved in
    // the hand past the drop threshold, which makes the episode a drop whatever follows): its arm
    // stops there, as a pipeline that checks its grasp before the carry would, instead of planning
    // a carry to a goal pose the lost grasp puts anywhere.
    const bool carried_by_planning_backend = backend_requirements::PlansArmMotion<B>;
    if (!(carried_by_planning_backend && dropped_at_s)) {
      std::vector<SceneBox> carried;
      if constexpr (backend_requirements::PlansArmMotion<B>)
        for (SceneBox b : task.object_boxes) {
          b.T_frame_box = m.T_palm_object_after_grasp * b.T_frame_box;
          carried.push_back(b);
        }
      move_end_s = carry_start_s + primitive.timing().move_s + 1e-9;
      const auto in_move = [&](const PrimitiveTarget& t) { return t.time_s <= move_end_s; };
      plan_free_motion(carry,
                       static_cast<std::size_t>(std::count_if(carry.begin(), carry.end(), in_move)),
                       carry_start_s, kCarryLiftM, std::move(carried), {});
      follow(carry, clock, [&](const PrimitiveTarget& t) {
        watch_threshold(t);
        const Pose o = backend.object_pose();
        if (!dropped_at_s &&
            in_hand_shift(m.T_palm_object_after_grasp, inverse(backend.palm_pose()) * o,
                          reward_params.rotation_length_m) > reward_params.drop_shift_m)
          dropped_at_s = t.time_s;
        m.max_height_gain_m = std::max(
            m.max_height_gain_m, o.translation().z() - m.T_world_object_start.translation().z());
        // Tilt: how far the object's own up axis has turned from where it pointed at the start (yaw
        // is free).
        const Vector3 up0 = m.T_world_object_start.linear().col(2), up = o.linear().col(2);
        m.max_tilt_rad = std::max(m.max_tilt_rad, std::atan2(up0.cross(up).norm(), up0.dot(up)));
      });
    }
    m.held_fraction = !dropped_at_s ? 1.0
                      : carry_end_s > carry_start_s
                          ? (*dropped_at_s - carry_start_s) / (carry_end_s - carry_start_s)
                          : 0.0;
    m.T_world_object_end = backend.object_pose();
    if (!m.passed_threshold) m.T_world_object_at_actuation = m.T_world_object_end;
    m.T_palm_object_end = inverse(backend.palm_pose()) * m.T_world_object_end;
    m.p_act_world = m.T_world_object_end * task.p_act_object;
    m.d_act_world = m.T_world_object_end.linear() * task.d_act_object;
    if (candidate.actuation_finger) {
      auto s = hand.tree().make_state();
      hand.tree().forward_kinematics(hand.tree().clamp_to_limits(backend.joint_positions()),
                                     backend.palm_pose(), s);
      m.actuation_tip_world = fingertip_position(hand, s, *candidate.actuation_finger);
      m.actuation_pad_normal_world = pad_normal_world(hand, s, *candidate.actuation_finger);
      m.force_along_d_act_n =
          backend.fingertip_force(*candidate.actuation_finger).dot(m.d_act_world);
    }
    m.mechanism_displacement = backend.mechanism_displacement();
    if constexpr (backend_requirements::ReportsRobotFault<B>) {
      m.robot_fault = backend.robot_fault();
      // A fault after the last target (or one raised before any): the stage it ended in.
      if (m.robot_fault.any() && m.robot_fault_stage.empty() && !result.targets.empty())
        m.robot_fault_stage = primitive_stage_name(result.targets.back().stage);
    }
    result.reward = primitive_reward(m, reward_params);
  };
  if constexpr (Hardware<B, Hand>) {
    try {
      run();
    } catch (...) {
      backend.stop();
      throw;
    }
  } else {
    run();
  }
  return result;
}

template <typename B, HandModel Hand>
EpisodeResult execute_primitive(B& backend, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                const BasicPrimitiveCandidate<Hand>& candidate,
                                const BasicPrimitiveParameters<Hand>& params,
                                const PrimitiveTask& task, const RewardParams& reward_params = {}) {
  return execute_primitive(backend, primitive, candidate, params, task, reward_params,
                           [](const PrimitiveTarget&) {});
}

}  // namespace codex
