// A backend's side of PlansArmMotion, shared by the simulated arm and the real one: the executor's
// ArmFreeMotion (env/backend.hpp) planned from the arm's measured joints by
// BasicArmPlanner::plan_free_motion, among the workspace's table and the given obstacles, with the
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
  ArmPlanningScene scene;
  scene.workspace = workspace;
  scene.obstacle_shapes = obstacles;
  if (motion.q_hand.size() == Hand::kNumJoints)
    scene.q_hand = Hand().tree().clamp_to_limits(motion.q_hand);
  scene.carried_palm = motion.carried_palm;
  const BasicArmPlanner<Hand> planner(ik, std::move(scene), options);
  FreeMotionRequest request;
  request.times_s = motion.times_s;
  request.T_world_palm_end = motion.T_world_palm_end;
  request.then_palm = motion.then_palm;
  request.palm_path = motion.palm_path;
  request.lift_m = motion.lift_m;
  return planner.plan_free_motion(q_arm_measured, request);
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
