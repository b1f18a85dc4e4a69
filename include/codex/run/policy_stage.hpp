// Stage 5 of a task run: the trained policy deployed and tested. Deploying it means choosing a
// grasp: the candidate whose actions do best on validation starts of their own (never the test
// starts), in the graded order. Never worse than the starting point: when the policy's best
// validates below the candidates' zero action (the Analytical execution the residual starts from)
// on the same starts, the zero action is what is tested, and what policy.json holds for the
// robot. With an arm and a grasp per start, each test start uses the first candidate in that
// order the arm reaches. The test trials run from the same starts as the Analytical baseline,
// with the chosen grasp and with every candidate in turn (what the choice is worth).
//
// Writes policy.json (for codex-run-policy) and report.json's "policy", "q3" and "training"
// sections; returns the test trials. Runs after the Analytical stage (analytic_stage.hpp) on the
// same candidates and starts, whose rows it reports beside the policy's.
#pragma once

#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/rl/policy_snapshot.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/seed_offsets.hpp>

#include <chrono>
#include <vector>

namespace codex::run {

template <typename Sim, typename Hand>
std::vector<BasicTrial<Hand>> run_policy_stage(
    TaskRun<Sim, Hand>& r, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
    const PolicySnapshot<float>& policy, const Pose& T_goal, const std::vector<Pose>& starts,
    TaskReport& out) {
  using Clock = std::chrono::steady_clock;
  const TaskRunSettings& o = r.settings;
  const auto& task = r.task;
  const auto& dir = r.dir;
  const Json& task_record = r.task_record;
  const int threads = r.threads;
  Json& report = r.report;
  RunObserver& observe = r.observe();
  if (out.analytic_per_candidate.size() != candidates.size())
    throw Error("run_policy_stage: the report holds the Analytical rows of " +
                std::to_string(out.analytic_per_candidate.size()) + " candidates, not of these " +
                std::to_string(candidates.size()) +
                " (run run_analytic_stage on the same candidates and starts first: the policy's "
                "row is reported beside its candidate's zero action)");
  // The policy acts on the candidate and where the object starts; deploying it means choosing a
  // grasp: the candidate whose actions do best on validation starts of their own (never the test
  // starts below).
  const Pose base = r.simulation.T_world_robot_base;
  const TrialPolicy trained = observing_policy(policy, candidates, base);
  const std::vector<Eigen::VectorXd> zeros(candidates.size(),
                                           Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize));
  CandidateChoice choice;
  TrialPolicy act = trained;
  {
    observe.begin("grasp choice", 1);
    const auto t0 = Clock::now();
    choice = choose_candidate(r.simulation.make, task, primitive, candidates, trained, T_goal,
                              o.validation_starts, o.seed + kValidationStartSeedOffset, threads);
    // Never worse than the starting point: the candidates' zero actions (the Analytical execution
    // the residual starts from) on the same validation starts. When the policy's best validates
    // below the zero action's best in the graded order, the zero action is tested instead.
    const CandidateChoice zero =
        choose_candidate(r.simulation.make, task, primitive, candidates, fixed_actions(zeros),
                         T_goal, o.validation_starts, o.seed + kValidationStartSeedOffset, threads);
    out.policy_validation = choice.validation[choice.chosen];
    out.zero_action_validation = zero.validation[zero.chosen];
    out.zero_action_tested = graded_better(out.zero_action_validation, out.policy_validation);
    if (out.zero_action_tested) {
      choice = zero;
      act = fixed_actions(zeros);
    }
    out.chosen_candidate = choice.chosen;
    out.policy_order = graded_order(choice.validation);  // choice.chosen first
    out.grasp_per_start = o.grasp_per_start && r.simulation.arm;
    if (out.grasp_per_start)
      out.policy_per_start =
          choose_per_start(primitive, candidates, out.policy_order, starts, T_goal,
                           r.simulation.T_world_palm_home, r.simulation.reach_check());
    observe.finish("candidate " + std::to_string(choice.chosen) +
                   (out.zero_action_tested ? " with its zero action (it validated above the policy)"
                                           : std::string()) +
                   " (validation success " + percent(choice.validation[choice.chosen].success) +
                   " over " + std::to_string(o.validation_starts) + " starts), " +
                   three_digits(seconds_since(t0)) + " s");
  }
  // Saved for running on the robot (codex-run-policy), with the chosen candidate.
  {
    Json file =
        policy_json<Hand>(policy, candidates, task.T_world_object_start, base,
                          {{"task", task_record},
                           {"chosen_candidate", choice.chosen},
                           {"candidate_order", out.policy_order},
                           {"grasp_per_start", out.grasp_per_start},
                           {"layout", "codex PrimitiveActionLayout (" +
                                          std::to_string(PrimitiveActionLayout::kSize) + ")"}});
    if (out.zero_action_tested) {
      // What was tested is what the robot runs: the zero action, with no network.
      file["actions"] = actions_json(zeros);
      file["network"] = nullptr;
      file["observation"] =
          "none: the zero action of each candidate (the policy validated below it)";
    }
    file["zero_action_tested"] = out.zero_action_tested;
    for (std::size_t c = 0; c < candidates.size(); ++c)
      file["actions"][c]["validation"] = summary_json(choice.validation[c]);
    write_json_file(dir / "policy.json", file);
  }
  // Test trials: the chosen grasp from every start, and every candidate in turn (as the
  // Analytical average does) to show what the choice is worth.
  const std::vector<BasicTrial<Hand>> trials = policy_trials(act, starts, [&](std::size_t i) {
    return out.grasp_per_start ? out.policy_per_start.candidate[i] : choice.chosen;
  });
  // (every candidate in turn: the trained policy, whichever was tested)
  const std::vector<BasicTrial<Hand>> trials_every =
      policy_trials(trained, starts, [&](std::size_t i) { return i % candidates.size(); });
  {
    observe.begin("policy evaluation", static_cast<long>(trials.size() + trials_every.size()));
    const auto t0 = Clock::now();
    const auto episodes = evaluate(r.simulation.make, task, primitive, candidates, T_goal, trials,
                                   threads, [&](int n) { observe.show(n, ""); });
    out.policy = summarise(episodes);
    for (const auto& e : episodes) out.policy_trials.push_back(e.reward);
    const auto every =
        evaluate(r.simulation.make, task, primitive, candidates, T_goal, trials_every, threads,
                 [&](int n) { observe.show(static_cast<long>(trials.size()) + n, ""); });
    out.policy_every_candidate = summarise(every);
    observe.finish("success " + percent(out.policy.success) + " with its chosen grasp, " +
                   percent(out.policy_every_candidate.success) + " over every candidate, " +
                   three_digits(seconds_since(t0)) + " s");
  }
  report["policy"] = summary_json(out.policy);
  report["policy"]["chosen_candidate"] = choice.chosen;
  report["policy"]["candidate_order"] = out.policy_order;
  if (out.grasp_per_start)
    report["policy"]["per_start"] = per_start_json(out.policy_per_start, candidates.size());
  report["policy"]["validation_starts"] = o.validation_starts;
  report["policy"]["zero_action_tested"] = out.zero_action_tested;
  report["policy"]["validation"] = summary_json(out.policy_validation);
  report["policy"]["zero_action_validation"] = summary_json(out.zero_action_validation);
  // Beside it, what its chosen candidate's zero action did on the same test starts.
  report["policy"]["chosen_candidate_zero_action"] =
      summary_json(out.analytic_per_candidate.at(choice.chosen));
  report["policy_every_candidate"] = summary_json(out.policy_every_candidate);
  report["q3"] = q3_json(out.policy, out.analytic_average, out.analytic_oracle);
  report["training"] = {
      {"episodes", out.training_episodes},
      {"seconds", out.training_s},
      {"episodes_per_second", out.episodes_per_s},
      {"environments", o.environments * r.rank_count()},
      {"ranks", r.rank_count()},
      {"updates", out.training_updates},
      {"drop_credit", out.drop_credit},
      {"drop_credit_after_update",
       out.drop_credit_after_update ? Json(*out.drop_credit_after_update) : Json(nullptr)},
      {"policy_from_update",
       out.best_validation_update >= 0 ? Json(out.best_validation_update) : Json(nullptr)},
      {"policy_validation_success",
       out.best_validation_update >= 0 ? Json(out.best_validation_success) : Json(nullptr)},
      {"budget",
       {{"adaptive", out.adaptive_budget},
        {"planned_episodes", out.planned_episodes},
        {"limit_episodes", out.limit_episodes},
        {"outcome", out.budget_outcome},
        {"sentence", out.budget_sentence}}}};
  return trials;
}

}  // namespace codex::run
