// A backend's side of PlansArmMotion, shared by the simulated arm and the real one: the executor's
// ArmFreeMotion (env/backend.hpp) planned from the arm's measured joints by
// BasicArmPlanner::plan_free_motion, among the workspace's table, the given obstacles and the
// motion's own (the object before the grasp, where the motion's end keeps clear of it), with the
// hand's joints (clamped to its limits) and the carried tool the motion names. Needs OMPL
// (codex::ompl).
#pragma once

#include <codex/env/backend.hpp>
#include <codex/kinematics/arm_planner.hpp>

#include <string>
#include <vector>

namespace codex {

template <HandModel Hand = LeapHand>
FreeMotionPlan plan_arm_free_motion(const PalmIk& ik, const ArmFreeMotion& motion,
                                    const Vector7& q_arm_measured, const ArmWorkspace& workspace,
                                    const std::vector<SceneShape>& obstacles,
                                    const ArmPlannerOptions& options) {
  FreeMotionRequest request;
  request.times_s = motion.times_s;
  request.T_world_palm_end = motion.T_world_palm_end;
  request.then_palm = motion.then_palm;
  request.palm_path = motion.palm_path;
  request.lift_m = motion.lift_m;
  const auto plan_among = [&](const std::vector<SceneBox>& boxes) {
    ArmPlanningScene scene;
    scene.workspace = workspace;
    scene.obstacles = boxes;
    scene.obstacle_shapes = obstacles;
    if (motion.q_hand.size() == Hand::kNumJoints)
      scene.q_hand = Hand().tree().clamp_to_limits(motion.q_hand);
    scene.carried_palm = motion.carried_palm;
    const BasicArmPlanner<Hand> planner(ik, std::move(scene), options);
    return planner.plan_free_motion(q_arm_measured, request);
  };
  // Around the motion's own obstacles first; where no plan keeps clear of them (its end is close
  // to one, as a pre-grasp is to the object), without them.
  if (!motion.obstacles_world.empty()) {
    FreeMotionPlan around = plan_among(motion.obstacles_world);
    if (around.ok()) return around;
  }
  return plan_among({});
}

// The fault a free motion that could not be planned is, for a backend that reports its faults
// (ReportsRobotFault): no configuration, or none the arm reaches in the motion's time within the
// palm's speed bound, is ik; out of reach is unreachable; no collision-free path or a start in
// collision is collision.
inline RobotFaultReport free_motion_fault(const FreeMotionPlan& plan) {
  if (plan.ok()) return {};
  const RobotFault kind = plan.failure == ArmPlanFailure::kUnreachable ? RobotFault::kUnreachable
                          : plan.failure == ArmPlanFailure::kNoIkSolution ||
                                  plan.failure == ArmPlanFailure::kInvalidGoal ||
                                  plan.failure == ArmPlanFailure::kTooFast
                              ? RobotFault::kIk
                              : RobotFault::kCollision;
  return {kind,
          std::string("planned motion, ") + arm_plan_failure_name(plan.failure) + ": " + plan.why};
}

}  // namespace codex
