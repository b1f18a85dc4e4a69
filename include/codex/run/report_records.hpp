// The records of a task run as its files hold them: an evaluation's summary (report.json's rows,
// with Wilson intervals, slip and failure reasons), the paper's Q3 differences, a per-start grasp
// choice, a policy as policy.json and best_validation.json hold it (run::read_policy_file reads
// both), and the adaptive training budget as training.json and report.json state it.
//
// Needs nlohmann/json (Debian nlohmann-json3-dev); CMake users link codex::io.
#pragma once

#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/primitive/action.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/rl/adaptive_budget.hpp>
#include <codex/rl/policy_snapshot.hpp>
#include <codex/run/run_files.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

namespace codex::run {

inline Json interval_json(const Interval& i) { return Json::array({i.low, i.high}); }

// Failed trials by their reason (trial_failure): unreachable, ik, collision, drop, no_actuation,
// goal.
inline Json failures_json(const EvaluationSummary& s) {
  Json j = Json::object();
  for (int k = 1; k < kTrialFailureKinds; ++k)
    j[trial_failure_name(static_cast<TrialFailure>(k))] = s.failures[static_cast<std::size_t>(k)];
  return j;
}

// The early actuations by where the mechanism passed its threshold
// (EvaluationSummary::early_actuation_stages).
inline Json early_actuation_stages_json(const EvaluationSummary& s) {
  Json j = Json::object();
  for (const auto& [stage, n] : s.early_actuation_stages) j[stage] = n;
  return j;
}

// The robot-fault failures by stage and kind (EvaluationSummary::robot_fault_causes).
inline Json robot_fault_causes_json(const EvaluationSummary& s) {
  Json j = Json::object();
  for (const auto& [cause, n] : s.robot_fault_causes) j[cause] = n;
  return j;
}

// One evaluation (a row of report.json): the rates with their Wilson 95 % intervals, slip, the
// stages reached and the failures by reason.
inline Json summary_json(const EvaluationSummary& s) {
  return {{"trials", s.trials},
          {"success", s.success},
          {"correct_movement", s.correct_movement},
          {"correct_actuation", s.correct_actuation},
          {"grasp_stability", s.grasp_stability},
          {"held", s.held},
          {"reached_goal_pose", s.reached_goal_pose},
          {"movement_only", s.movement_only},
          {"actuation_only", s.actuation_only},
          {"intervals",
           {{"success", interval_json(s.success_ci)},
            {"correct_movement", interval_json(s.correct_movement_ci)},
            {"correct_actuation", interval_json(s.correct_actuation_ci)},
            {"grasp_stability", interval_json(s.grasp_stability_ci)}}},
          {"slip",
           {{"median_m", s.slip_median_m},
            {"p90_m", s.slip_p90_m},
            {"median_deg", s.slip_median_rad * 180 / std::numbers::pi},
            {"p90_deg", s.slip_p90_rad * 180 / std::numbers::pi}}},
          {"approach_shift_median_m", s.approach_shift_median_m},
          {"early_actuation", s.early_actuation},
          {"mean_reward", s.mean_reward},
          {"grasped", s.grasped},
          {"lifted", s.lifted},
          {"dropped", s.dropped},
          {"failures", failures_json(s)},
          {"robot_fault_causes", robot_fault_causes_json(s)},
          {"early_actuation_stages", early_actuation_stages_json(s)}};
}

// The paper's Q3 comparison: the policy's grasp stability and actuation success minus the average
// and the oracle-best Analytical candidate's, in percentage points.
inline Json q3_json(const EvaluationSummary& policy, const EvaluationSummary& average,
                    const EvaluationSummary& oracle) {
  const auto points = [](double a, double b) { return 100.0 * (a - b); };
  return {
      {"stability_vs_average_points", points(policy.grasp_stability, average.grasp_stability)},
      {"actuation_vs_average_points", points(policy.correct_actuation, average.correct_actuation)},
      {"stability_vs_oracle_points", points(policy.grasp_stability, oracle.grasp_stability)},
      {"actuation_vs_oracle_points", points(policy.correct_actuation, oracle.correct_actuation)}};
}

// A per-start grasp choice (eval/grasp_reach.hpp) as report.json records it: the candidate of each
// test start, how often each was used, and the starts from which the arm reaches none.
inline Json per_start_json(const PerStartChoice& choice, std::size_t n_candidates) {
  std::vector<std::size_t> used(n_candidates, 0);
  for (std::size_t c : choice.candidate) ++used.at(c);
  return {{"candidate_per_start", choice.candidate},
          {"starts_per_candidate", used},
          {"unreachable_starts", choice.unreachable_starts()},
          {"reach_checks", choice.checks}};
}

// "candidate 2 x31, candidate 0 x19": how often each candidate of a per-start choice was used, in
// the order's sequence.
inline std::string per_start_use(const PerStartChoice& choice,
                                 const std::vector<std::size_t>& order) {
  std::string out;
  for (std::size_t c : order) {
    const auto n = std::count(choice.candidate.begin(), choice.candidate.end(), c);
    if (n == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string("candidate ") + std::to_string(c) + " x" +
           std::to_string(n);
  }
  return out;
}

// The policy's action for each candidate, in order, as policy.json and best_validation.json hold
// them.
inline Json actions_json(const std::vector<Eigen::VectorXd>& actions) {
  Json list = Json::array();
  for (std::size_t c = 0; c < actions.size(); ++c)
    list.push_back({{"candidate", c},
                    {"action", std::vector<double>(actions[c].data(),
                                                   actions[c].data() + actions[c].size())}});
  return list;
}

// A policy as policy.json and best_validation.json hold it: its network, the base frame it
// observes starts in, and its action for each candidate from the task's nominal start;
// `extra` adds fields. The policy observes as PrimitiveEnv's policy_observation does (the
// candidate and the object's start pose in the robot's base frame).
template <typename Hand>
Json policy_json(const PolicySnapshot<float>& policy,
                 const std::vector<PrimitiveCandidate>& candidates,
                 const Pose& T_world_object_nominal_start, const Pose& T_world_robot_base,
                 Json extra) {
  const TrialPolicy act = observing_policy(policy, candidates, T_world_robot_base);
  std::vector<Eigen::VectorXd> nominal;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    nominal.push_back(act(c, T_world_object_nominal_start));
  extra["actions"] = actions_json(nominal);
  extra["network"] = policy_network_json(policy);
  extra["robot_base"] = pose_json(T_world_robot_base);
  extra["observation"] = "policy_observation: the candidate (" +
                         std::to_string(primitive_observation_size<Hand>) +
                         ") and the object's start pose in the robot's base frame (" +
                         std::to_string(kStartPoseObservationSize) + ")";
  return extra;
}

// The training budget (rl/adaptive_budget.hpp) as training.json records it.
inline Json budget_json(const AdaptiveBudget& b, bool adaptive) {
  const auto& s = b.settings();
  return {{"adaptive", adaptive},
          {"planned_episodes", s.planned_episodes},
          {"limit_episodes", adaptive ? s.limit_episodes : s.planned_episodes},
          {"min_episodes", s.min_episodes},
          {"patience_validations", s.patience},
          {"min_rise", s.min_rise},
          {"outcome", adaptive ? budget_outcome_name(b.outcome()) : "fixed"},
          {"best_validation_success", b.best()}};
}

// How the budget ended, as the report's sentence says it; `episodes` trained in all.
inline std::string budget_sentence(const AdaptiveBudget& b, bool adaptive, long episodes) {
  if (!adaptive)
    return "a fixed budget of " + std::to_string(b.settings().planned_episodes) +
           " episodes (--fixed-budget); " + std::to_string(episodes) + " trained";
  if (b.outcome() == BudgetOutcome::kRunning)  // the ranks stopped for another reason
    return "stopped at " + std::to_string(episodes) + " episodes before the budget decided (" +
           b.describe() + ")";
  return b.describe();
}

}  // namespace codex::run
