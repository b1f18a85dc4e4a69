// Stage 2 of a task run: the grasp candidates. Either given (TaskRunSettings::candidates_file, e.g.
// codex-synthesize's output), validated by the run-file reader, each pressing with a finger the
// task allows, those that would put the hand into the table at T* dropped; or synthesised for
// every force-closure option of the task (Eq. 1, task/task_grasps.hpp) and screened by a short
// physical check in rounds until one holds the tool (eval/grasp_selection.hpp), the best
// `candidates` kept. With an arm and a grasp per start, the screening runs each candidate where
// the arm reaches it and scores it by how much of the start region it reaches.
//
// Writes candidates.json (what was kept, and every screened candidate with its figures, per
// force-closure option and synthesis round) and returns the kept candidates, best first.
#pragma once

#include <codex/eval/grasp_selection.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/seed_offsets.hpp>
#include <codex/task/task_grasps.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace codex::run {

template <typename Sim, typename Hand>
std::vector<BasicPrimitiveCandidate<Hand>> run_candidate_stage(
    TaskRun<Sim, Hand>& r, const Pose& T_goal, const std::filesystem::path& cand_file) {
  using Clock = std::chrono::steady_clock;
  const auto finger_name = [](const auto& f) -> std::string {
    return f ? std::string(Hand::finger_name(*f)) : std::string("none");
  };
  const TaskRunSettings& o = r.settings;
  const auto& task = r.task;
  const Hand& hand = r.hand;
  const Json& task_record = r.task_record;
  RunObserver& observe = r.observe();
  std::vector<BasicPrimitiveCandidate<Hand>> candidates;
  if (!o.candidates_file.empty()) {
    // Candidates from elsewhere (codex-synthesize, another planner): validated like our own, each
    // must press with a finger the task allows, and those that would put the hand into the table
    // at T* are dropped, as synthesised ones are.
    // A run's candidates.json records the task it was made for: another task's (or another
    // version's) is refused. A file that records none (codex-synthesize's) is checked by finger.
    const RunFileReader given_file(o.candidates_file);
    check_recorded_task(given_file, {task.name, task.fingerprint});
    const auto given = run::read_candidates_file(given_file, hand).candidates;
    Json list = Json::array();
    int rejected = 0;
    for (std::size_t i = 0; i < given.size(); ++i) {
      const auto& c = given[i];
      const bool allowed =
          c.actuation_finger &&
          std::find(task.actuation.allowed_fingers.begin(), task.actuation.allowed_fingers.end(),
                    *c.actuation_finger) != task.actuation.allowed_fingers.end();
      if (!allowed)
        throw Error("'" + o.candidates_file.string() + "': candidates[" + std::to_string(i) +
                    "] presses with '" + finger_name(c.actuation_finger) + "', not a finger task " +
                    task.name +
                    " allows (synthesise with the task's --p-act, --d-act and --fingers)");
      if (lowest_hand_point(hand, T_goal * c.T_object_palm, c.q) <
          GraspSettings{}.goal_table_clearance_m) {
        ++rejected;
        continue;
      }
      candidates.push_back(c);
      list.push_back(run::candidate_json(c));
    }
    if (candidates.empty())
      throw Error("'" + o.candidates_file.string() +
                  "': every candidate would put the hand into "
                  "the table with the object at the goal pose");
    observe.message("grasp candidates: " + std::to_string(candidates.size()) + " from " +
                    o.candidates_file.string() + " (" + std::to_string(rejected) +
                    " dropped: the hand would hit the table at the goal pose)");
    write_json_file(cand_file, {{"candidates", list},
                                {"task", task_record},
                                {"source", o.candidates_file.string()},
                                {"rejected_at_goal", rejected}});
  } else {
    // Synthesis for every force-closure option and the pipeline's choice among the candidates:
    // each executed as the Analytical baseline executes it from a few screening
    // starts of its own, in rounds until one holds the tool; the best --candidates are kept
    // (codex/eval/grasp_selection.hpp).
    const auto t0 = Clock::now();
    GraspSelectionSettings sel;
    sel.synthesis.candidates_wanted = o.candidates;  // for each force-closure option, per round
    sel.synthesis.num_threads = r.threads;
    sel.synthesis.seed = o.seed;
    sel.synthesis.solver = o.synthesis_solver;
    sel.screening.keep = static_cast<std::size_t>(o.candidates);
    sel.screening.seed = o.seed + kScreeningSeedOffset;
    sel.screening.num_threads = r.threads;
    if (o.grasp_per_start && r.simulation.arm) {
      // Screened where the arm reaches each candidate, scored by how much of the start region it
      // reaches (codex/eval/grasp_screening.hpp).
      sel.screening.reach = r.simulation.reach_check();
      sel.screening.T_world_palm_home = r.simulation.T_world_palm_home;
    }
    const int n_options = static_cast<int>(task.force_closure_options.size());
    bool bar = false;
    int bar_round = -1;
    const BasicGraspMoveActuatePrimitive<Hand> primitive = make_primitive(hand, task);
    const auto selection = select_grasps(
        r.simulation.make, task, hand, primitive, T_goal, sel, [&](int round, int found, int) {
          if (round != bar_round) {
            if (bar) observe.finish("none held the tool in screening; synthesising again");
            observe.begin(round == 0 ? std::string("grasp synthesis")
                                     : "grasp synthesis r" + std::to_string(round + 1),
                          2L * o.candidates * n_options);
            bar = true;
            bar_round = round;
          }
          observe.show(found, "");
        });
    const double dt = seconds_since(t0);
    const SynthesisStats stats = selection.stats();
    if (bar)
      observe.finish(std::to_string(selection.grasps.size()) + " candidates from " +
                     std::to_string(stats.attempts) + " restarts in " +
                     std::to_string(selection.rounds.size()) + " round" +
                     (selection.rounds.size() == 1 ? "" : "s") + ", " + three_digits(dt) + " s");
    if (selection.grasps.empty())
      throw Error("task " + task.name + ": no grasp candidates: " + selection.reason);
    const GraspScreening& screening = selection.screening;
    std::vector<bool> kept(selection.grasps.size(), false);
    for (std::size_t k : screening.kept) kept[k] = true;
    Json screened = Json::array();
    for (std::size_t i = 0; i < selection.grasps.size(); ++i) {
      const auto& g = selection.grasps[i];
      screened.push_back({{"actuation_finger", finger_name(g.actuation_finger)},
                          {"holds_without_actuation_finger", g.holds_without_actuation_finger},
                          {"round", selection.round_of[i]},
                          {"score", screening.score[i]},
                          {"reach_fraction", screening.reach_fraction[i]},
                          {"summary", summary_json(screening.per_candidate[i])},
                          {"held", static_cast<bool>(selection.held[i])},
                          {"kept", kept[i]}});
    }
    Json list = Json::array();
    for (std::size_t k : screening.kept) {
      const auto& g = selection.grasps[k];
      candidates.push_back(to_primitive_candidate(g));
      Json c = run::candidate_json(candidates.back());
      c["l_star"] = g.l_star;
      c["l_bar"] = g.l_bar;
      c["worst_constraint"] = g.constraints.worst();
      c["solve_time_s"] = g.solve_time_s;
      c["screening_score"] = screening.score[k];
      c["screening_reach_fraction"] = screening.reach_fraction[k];
      c["synthesis_round"] = selection.round_of[k];
      list.push_back(c);
    }
    // Per force-closure option, summed over the rounds.
    Json options = Json::array();
    for (int k = 0; k < n_options; ++k) {
      const bool exclude = task.force_closure_options[static_cast<std::size_t>(k)];
      int synthesised = 0, restarts = 0, feasible = 0, rejected = 0, kept_of_option = 0;
      std::string reason;
      for (const auto& round : selection.rounds) {
        const auto& option = round.options[static_cast<std::size_t>(k)];
        synthesised += option.kept;
        restarts += option.stats.attempts;
        feasible += option.stats.feasible;
        rejected += option.rejected_at_goal;
        if (!option.reason.empty()) reason = option.reason;
      }
      for (std::size_t i : screening.kept)
        kept_of_option += selection.grasps[i].holds_without_actuation_finger == exclude;
      options.push_back({{"exclude_from_force_closure", exclude},
                         {"synthesised", synthesised},
                         {"kept_after_screening", kept_of_option},
                         {"restarts", restarts},
                         {"feasible", feasible},
                         {"rejected_at_goal", rejected},
                         {"reason", reason}});
    }
    Json rounds = Json::array();
    for (std::size_t k = 0; k < selection.rounds.size(); ++k) {
      int held = 0, n = 0;
      for (std::size_t i = 0; i < selection.grasps.size(); ++i)
        if (selection.round_of[i] == static_cast<int>(k)) {
          ++n;
          held += selection.held[i];
        }
      rounds.push_back({{"seed", sel.synthesis.seed + kGraspRoundSeed * k},
                        {"synthesised", n},
                        {"held", held},
                        {"restarts", selection.rounds[k].stats.attempts}});
    }
    observe.message("grasp screening: kept " + std::to_string(screening.kept.size()) + " of " +
                    std::to_string(selection.grasps.size()) + "; " +
                    std::to_string(selection.holding) + " held the tool (" +
                    std::to_string(sel.screening.starts) + " starts each)");
    write_json_file(
        cand_file,
        {{"candidates", list},
         {"task", task_record},
         {"restarts", stats.attempts},
         {"feasible", stats.feasible},
         {"rejected_at_goal", selection.rejected_at_goal()},
         {"seconds", dt},
         {"synthesis_solver", synthesis_solver_name(o.synthesis_solver)},
         {"synthesis_seconds", stats.total_time_s},
         {"force_closure_options", options},
         {"synthesis_rounds",
          {{"rounds", rounds},
           {"max_rounds", sel.max_rounds},
           {"holding_wanted", sel.holding_wanted},
           {"hold_fraction", sel.hold_fraction},
           {"held", selection.holding}}},
         {"screening",
          {{"starts", sel.screening.starts},
           {"seed", sel.screening.seed},
           {"drop_credit", sel.screening.drop_credit},
           {"reach_starts", sel.screening.reach ? Json(sel.screening.reach_starts) : Json(nullptr)},
           {"screened", screened}}}});
  }
  return candidates;
}

}  // namespace codex::run
