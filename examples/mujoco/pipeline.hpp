// The CoDex pipeline for one task on the MuJoCo adapter. The stages are the library's and work over
// any simulator; what is MuJoCo's is only how a simulator for the task is made:
//   1 search_goal_pose      T* by cross-entropy search on SE(3) (codex/task/goal_search.hpp)
//   2 select_grasps         functional grasp candidates (Eq. 1) that also clear the table at T*
//                           (synthesize_grasps, codex/task/task_grasps.hpp), screened by a short
//                           physical check in rounds until one holds the tool
//                           (codex/eval/grasp_selection.hpp)
//   3 evaluate              primitive episodes from randomised start poses, in parallel, one
//                           simulator per thread, with any action rule (zero residual =
//                           "Analytical"), and the policy's grasp choice
//                           (codex/eval/evaluation.hpp)
//   4 training              PrimitiveEnv<MujocoSim> + the PPO core (in codex-demo)
#pragma once

#include "mujoco_sim.hpp"

#include <codex/env/primitive_env.hpp>
#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/eval/grasp_selection.hpp>
#include <codex/run/task_run.hpp>
#include <codex/task/goal_search.hpp>
#include <codex/task/scenery_shapes.hpp>
#include <codex/task/task_grasps.hpp>

#include <memory>

namespace codex::mujoco {

// The hand's home pose: 0.3 m above the object's start, palm level; the task's domain
// randomisation; the task's scenery as the arm planner's obstacles.
inline MujocoSimOptions make_sim_options(const TaskSpec& task) {
  MujocoSimOptions o;
  o.randomisation = task.randomisation;
  o.arm_obstacles = scenery_shapes(task.target_parts);
  o.T_world_palm_home = make_pose<double>(
      Matrix3::Identity(), task.T_world_object_start.translation() + Vector3(0, 0, 0.3));
  return o;
}

// The robot's base in the world, the frame the policy observes where the object starts in
// (PrimitiveEnvConfig::T_world_robot_base): the Panda's, as the model has it, or for the floating
// hand where the Panda would stand (PalmIkOptions' default), so that both observe from one frame.
inline Pose robot_base_pose(const MujocoModel& model) {
  return model.has_arm ? model.arm_mount.T_world_base : PalmIkOptions{}.T_world_base;
}

// The simulator factory for the library's evaluate() and choose_candidate(): a MujocoSim of the
// task's (shared, immutable) model, with the task's home pose.
inline auto simulator_factory(std::shared_ptr<const MujocoModel> model, const TaskSpec& task) {
  return [model = std::move(model), options = make_sim_options(task)] {
    return MujocoSim(model, options);
  };
}

// The per-start grasp choice's reach check in the task's scene (MujocoSim::palm_reach_check): one
// planner, shared by every call of the returned check.
inline PalmReachCheck palm_reach_check(std::shared_ptr<const MujocoModel> model,
                                       const TaskSpec& task) {
  return MujocoSim(std::move(model), make_sim_options(task)).palm_reach_check();
}

// The library's stages' view of the task's scene (codex/run/task_run.hpp): MujocoSims of the
// model, the robot's base and the hand's home pose, and the arm's reach when the model has one.
inline run::TaskSimulation<MujocoSim> task_simulation(std::shared_ptr<const MujocoModel> model,
                                                      const TaskSpec& task) {
  run::TaskSimulation<MujocoSim> s;
  s.make = simulator_factory(model, task);
  s.T_world_robot_base = robot_base_pose(*model);
  s.T_world_palm_home = make_sim_options(task).T_world_palm_home;
  s.arm = model->has_arm;
  if (s.arm) s.reach_check = [model, task] { return palm_reach_check(model, task); };
  return s;
}

}  // namespace codex::mujoco
