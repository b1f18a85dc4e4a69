// Stage 1 of a task run: the goal pose T*, by the cross-entropy search on SE(3) with the
// geometric scorer (task/goal_search.hpp): Gaussian CEM as VLM-CEM proposes, or PIVOT's proposals
// (the RL+PIVOT baseline; TaskRunSettings::goal_proposer). goal.json records the pose, the scorer's
// terms, the anchor's score and whether the pose achieves the task's function (the success
// criterion of the reward). A vision-language scorer is an adapter's (examples/vlm/), writing
// the same file.
#pragma once

#include <codex/run/run_files.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/task/goal_search.hpp>

#include <chrono>
#include <filesystem>
#include <numbers>
#include <string>

namespace codex::run {

inline const char* goal_proposer_name(GoalProposer p) {
  return p == GoalProposer::kPivot ? "pivot" : "cem";
}

template <typename Sim, typename Hand>
Pose run_goal_stage(TaskRun<Sim, Hand>& r, const std::filesystem::path& goal_file) {
  RunObserver& observe = r.observe();
  const auto t0 = std::chrono::steady_clock::now();
  GoalSearchSettings gs;
  gs.seed = r.settings.seed;
  gs.proposer = r.settings.goal_proposer;
  gs.cem_covariance_momentum = r.settings.cem_covariance_momentum;
  observe.begin("goal pose search", gs.rounds);
  const auto goal = search_goal_pose(r.task, gs, [&](int round, int) { observe.show(round, ""); });
  const Pose T_goal = goal.T_world_object_goal;
  const double dt = seconds_since(t0);
  observe.finish("score " + three_digits(goal.terms.score) + " (anchor " +
                 three_digits(goal.anchor_terms.score) + "), " + std::to_string(goal.evaluations) +
                 " poses, " + three_digits(dt) + " s");
  const FunctionalCheck function = check_function(functional_success(r.task), T_goal);
  write_json_file(goal_file, {{"T_world_object_goal", pose_json(T_goal)},
                              {"task", r.task_record},
                              {"scorer", "geometric"},
                              {"proposer", goal_proposer_name(r.settings.goal_proposer)},
                              {"cem_covariance_momentum", gs.cem_covariance_momentum},
                              {"function_valid", function.achieved},
                              {"function_aim_deg", function.aim_rad * 180 / std::numbers::pi},
                              {"function_distance_m", function.distance_m},
                              {"score", goal.terms.score},
                              {"aim_rad", goal.terms.aim_rad},
                              {"standoff_m", goal.terms.standoff_m},
                              {"height_m", goal.terms.height_m},
                              {"clearance_m", goal.terms.clearance_m},
                              {"displacement_m", goal.terms.displacement_m},
                              {"anchor_score", goal.anchor_terms.score},
                              {"evaluations", goal.evaluations},
                              {"seconds", dt}});
  return T_goal;
}

}  // namespace codex::run
