// Where and why the arm stops: runs the Analytical execution (zero residual) of every candidate of
// a codex-demo run folder on the simulated Panda from randomised starts, and for each trial the arm
// ended early records the stage of the target it could not take and the fault; then asks, for that
// target's palm pose and for the ends of the stages (pre-grasp, grasp, the goal's palm pose),
// whether any arm configuration takes it (IK from 64 seeds, within the joint limits and the
// workspace). "continuous IK lost it" (a configuration exists) is what planning to a chosen
// configuration fixes; "no configuration" is what only a different grasp or goal fixes.
//
//   arm_reach_diagnosis TASK_FILE RUN_DIR [TRIALS] [--no-plan | --reach]
// --no-plan: every palm target by continuous IK, as before the free motions were planned.
// --reach: how well the per-start grasp choice's static reach check (codex/eval/grasp_reach.hpp,
// MujocoSim::palm_reach_check) predicts the arm faults of the trials, what it costs per check, and
// from how many starts no candidate passes it.
#include "pipeline.hpp"

#include <codex/run/run_files.hpp>
#include <codex/kinematics/arm_planner.hpp>
#include <codex/task/task_squeeze.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

using namespace codex;
using namespace codex::mujoco;

int main(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) == "--help") {
    std::cout << "usage: arm_reach_diagnosis TASK_FILE RUN_DIR [TRIALS] [--no-plan | --reach]\n"
                 "Runs every candidate of RUN_DIR (goal.json, candidates.json) with the zero\n"
                 "residual on the simulated Panda from TRIALS randomised starts (default 30) and\n"
                 "tells, for each trial the arm stopped, the stage and whether any arm\n"
                 "configuration takes the palm pose it stopped at.\n";
    return argc < 3 ? 1 : 0;
  }
  try {
    const TaskSpec task = load_task(argv[1]);
    const std::filesystem::path dir = argv[2];
    const int trials = argc > 3 ? std::stoi(argv[3]) : 30;
    const bool plan = !(argc > 4 && std::string(argv[4]) == "--no-plan");
    const bool reach_mode = argc > 4 && std::string(argv[4]) == "--reach";
    const LeapHand hand;
    const auto model = MujocoModel::from_string(scene_mjcf(hand, task, SceneRobot::kPanda),
                                                task.mechanism.joint_name);
    const Pose T_goal = run::read_goal_file(dir / "goal.json").T_world_object_goal;
    const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
    const auto candidates = with_squeeze(
        task, primitive, run::read_candidates_file(dir / "candidates.json", hand).candidates,
        SqueezeOptions{});
    const PrimitiveTask ptask = make_primitive_task(task, T_goal);
    const RewardParams reward = make_reward_params(task, T_goal);
    MujocoSimOptions sim_options = make_sim_options(task);
    sim_options.plan_arm_motion = plan;
    MujocoSim sim(model, sim_options);
    ArmPlannerOptions po;
    po.ik_seeds = 64;
    const ArmPlanner planner(sim.arm_ik(), ArmPlanningScene{}, po);
    const auto reachable = [&](const Pose& T, const Vector7& from) {
      ArmPlan why;
      return planner.palm_goal(from, T, &why).has_value();
    };
    const auto starts = trial_start_poses(task, trials, 20261222);
    if (reach_mode) {
      const PalmReachCheck check = sim.palm_reach_check();
      std::size_t checks = 0;
      double check_s = 0;
      const PalmReachCheck timed = [&](std::span<const Pose> path, std::string* why) {
        const auto t0 = std::chrono::steady_clock::now();
        const bool ok = check(path, why);
        check_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++checks;
        return ok;
      };
      const Pose home = make_sim_options(task).T_world_palm_home;
      std::vector<int> none_reachable(starts.size(), 1);
      int pass_fault = 0, pass_clear = 0, fail_fault = 0, fail_clear = 0;
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        int passed = 0;
        for (std::size_t k = 0; k < starts.size(); ++k) {
          const bool ok = check_grasp_reach(
              grasp_palm_poses(primitive, candidates[c], starts[k], T_goal, home), timed).ok();
          sim.reset(starts[k], 1000 + static_cast<std::uint64_t>(k));
          execute_primitive(sim, primitive, candidates[c], BasicPrimitiveParameters<LeapHand>{},
                            ptask, reward);
          const bool fault = sim.robot_fault().any();
          passed += ok;
          if (ok) none_reachable[k] = 0;
          (ok ? (fault ? pass_fault : pass_clear) : (fault ? fail_fault : fail_clear)) += 1;
        }
        std::printf("candidate %zu: the check passes from %d of %zu starts\n", c, passed,
                    starts.size());
      }
      std::printf("check passed: %d trials, %d of them stopped on the arm; check refused: %d "
                  "trials, %d of them stopped on the arm\n",
                  pass_fault + pass_clear, pass_fault, fail_fault + fail_clear, fail_fault);
      std::printf("starts from which no candidate passes: %d of %zu\n",
                  static_cast<int>(std::count(none_reachable.begin(), none_reachable.end(), 1)),
                  starts.size());
      std::printf("%zu reach checks, %.2f ms each on average\n", checks,
                  1e3 * check_s / static_cast<double>(std::max<std::size_t>(1, checks)));
      return 0;
    }
    const char* stage_names[] = {"", "pre-contact", "approach", "close", "move+actuate"};
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      std::map<std::string, int> counts;
      int faults = 0, successes = 0, dropped = 0, lifted = 0;
      for (int k = 0; k < trials; ++k) {
        sim.reset(starts[static_cast<std::size_t>(k)], 1000 + static_cast<std::uint64_t>(k));
        const Vector7 q_home = sim.arm_joint_positions();
        const auto r = execute_primitive(sim, primitive, candidates[c],
                                         BasicPrimitiveParameters<LeapHand>{}, ptask, reward);
        successes += r.reward.success;
        dropped += r.reward.dropped;
        lifted += r.reward.lifted;
        if (!sim.robot_fault().any()) continue;
        ++faults;
        const std::string what = sim.robot_fault().detail;
        if (std::getenv("CODEX_DIAGNOSIS_VERBOSE"))
          std::printf("    [%zu/%d] %s\n", c, k, what.c_str());
        if (r.targets.empty()) {
          ++counts["before the first target | " + what.substr(0, what.find(':'))];
          continue;
        }
        const PrimitiveTarget& last = r.targets.back();
        const std::string kind = what.substr(0, what.find(':'));
        const bool exists = reachable(last.T_world_palm, q_home);
        // The stage ends: the pre-grasp (last pre-contact target), the grasp (last approach
        // target) and the goal's palm pose (the object at T* with the candidate's grasp).
        Pose pre = Pose::Identity(), grasp = Pose::Identity();
        for (const auto& t :
             primitive.plan(candidates[c], {}, starts[static_cast<std::size_t>(k)],
                            make_sim_options(task).T_world_palm_home, Eigen::VectorXd::Zero(16))) {
          if (t.stage == PrimitiveStage::kPreContact) pre = t.T_world_palm;
          if (t.stage == PrimitiveStage::kApproach) grasp = t.T_world_palm;
        }
        const Pose goal_palm = T_goal * candidates[c].T_object_palm;
        const std::string key = std::string(stage_names[static_cast<int>(last.stage)]) + " | " +
                                kind + " | target " + (exists ? "has" : "has no") +
                                " configuration | pre " + (reachable(pre, q_home) ? "y" : "n") +
                                " grasp " + (reachable(grasp, q_home) ? "y" : "n") + " goal " +
                                (reachable(goal_palm, q_home) ? "y" : "n");
        ++counts[key];
      }
      std::printf("candidate %zu: %d/%d success, %d/%d arm faults, %d dropped, %d lifted\n", c,
                  successes, trials, faults, trials, dropped, lifted);
      for (const auto& [key, n] : counts) std::printf("  %3d  %s\n", n, key.c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "arm_reach_diagnosis: " << message_for_program(e) << "\n";
    return 1;
  }
}
