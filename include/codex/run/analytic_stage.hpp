// Stage 3 of a task run: the Analytical baseline. Every candidate is executed from every test
// start with a zero residual action (the paper's "Analytical" execution of the synthesised grasp);
// the summary over all of them is the average candidate, the best candidate in the graded order
// (success, held, mean reward) is the oracle. With an arm and a grasp per start, the baseline as a
// pipeline that sees the object's pose runs it is measured too: from each start the first
// candidate, in the screening's order, whose palm poses the arm reaches.
//
// Fills the TaskReport's Analytical fields and report.json's "analytic" section.
#pragma once

#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>

#include <chrono>
#include <numeric>
#include <vector>

namespace codex::run {

template <typename Sim, typename Hand>
void run_analytic_stage(TaskRun<Sim, Hand>& r,
                        const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                        const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                        const Pose& T_goal, const std::vector<Pose>& starts, TaskReport& out) {
  RunObserver& observe = r.observe();
  std::vector<BasicTrial<Hand>> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& s : starts)
      trials.push_back({s, c, Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize)});
  observe.begin("analytic baseline", static_cast<long>(trials.size()));
  const auto t0 = std::chrono::steady_clock::now();
  const auto episodes = evaluate(r.simulation.make, r.task, primitive, candidates, T_goal, trials,
                                 r.threads, [&](int n) { observe.show(n, ""); });
  out.analytic_average = summarise(episodes);
  const auto per_candidate = summarise_per_candidate(episodes, candidates.size());
  out.oracle_candidate = best_candidate(per_candidate);
  out.analytic_oracle = per_candidate[out.oracle_candidate];
  out.analytic_per_candidate = per_candidate;
  for (std::size_t i = 0; i < starts.size(); ++i)
    out.oracle_trials.push_back(episodes[out.oracle_candidate * starts.size() + i].reward);
  // The trial from start i with the candidate chosen there is the one already run with that
  // candidate from start i.
  out.grasp_per_start = r.settings.grasp_per_start && r.simulation.arm;
  if (out.grasp_per_start) {
    std::vector<std::size_t> order(candidates.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    out.analytic_per_start =
        choose_per_start(primitive, candidates, order, starts, T_goal,
                         r.simulation.T_world_palm_home, r.simulation.reach_check());
    std::vector<EpisodeResult> picked;
    for (std::size_t i = 0; i < starts.size(); ++i)
      picked.push_back(episodes[out.analytic_per_start.candidate[i] * starts.size() + i]);
    out.analytic_per_start_summary = summarise(picked);
  }
  Json per = Json::array();
  for (const auto& s : per_candidate) per.push_back(summary_json(s));
  const double seconds = seconds_since(t0);
  observe.finish("success " + percent(out.analytic_average.success) + " average, " +
                 percent(out.analytic_oracle.success) + " best candidate" +
                 (out.grasp_per_start ? ", " + percent(out.analytic_per_start_summary.success) +
                                            " with a grasp per start"
                                      : std::string()) +
                 ", " + three_digits(seconds) + " s");
  r.report["analytic"] = {{"average", summary_json(out.analytic_average)},
                          {"oracle", summary_json(out.analytic_oracle)},
                          {"per_candidate", per}};
  if (out.grasp_per_start) {
    r.report["analytic"]["per_start"] = summary_json(out.analytic_per_start_summary);
    r.report["analytic"]["per_start"]["choice"] =
        per_start_json(out.analytic_per_start, candidates.size());
  }
}

}  // namespace codex::run
