// A task run's reports: what the run measured (TaskReport) and how it was set up (ReportSetup),
// printed as report.md and report.html: the comparison table (Q1 rows with Wilson intervals), the
// paper's Q3 differences, the failure reasons, and sentences on training, the budget and how the
// grasps were made. report.json (the stages' records, report_records.hpp) backs every figure.
//
// Needs nlohmann/json (Debian nlohmann-json3-dev); CMake users link codex::io.
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>
#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/io/html_report.hpp>
#include <codex/rl/policy_snapshot.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/run_files.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace codex::run {

// A number with three significant digits, as the reports print figures.
inline std::string three_digits(double v) {
  std::ostringstream o;
  o.precision(3);
  o << v;
  return o.str();
}
// A fraction as a whole percentage: "78 %".
inline std::string percent(double fraction) {
  return std::to_string(std::lround(100 * fraction)) + " %";
}

// How the run was set up, as the reports state it.
struct ReportSetup {
  std::string task_name, task_description;
  std::filesystem::path dir;  // the run folder the reports are written to
  std::uint64_t seed = 1;
  int ranks = 1;  // MPI ranks that trained together
  int environments_per_rank = 16;
  int threads_per_rank = 1;             // while training, under MPI
  int threads = 1;                      // of the run (one process)
  int validation_starts = 10;           // the grasp choice's validation starts per candidate
  long zero_updates_before_credit = 2;  // the drop credit's trigger (learning_signal.hpp)
  bool arm = true;                      // the hand rides on the Panda (false: a floating hand)
};

// What one task's run measured: the Analytical baseline, the trained policy's evaluation, the
// grasp choices, training and its budget. The stages fill it; the reports below print it.
struct TaskReport {
  std::string name;
  EvaluationSummary analytic_average, analytic_oracle;
  EvaluationSummary policy;                  // the policy with its grasp (per start, or chosen)
  EvaluationSummary policy_every_candidate;  // the policy with each candidate in turn
  std::size_t chosen_candidate = 0;
  std::size_t oracle_candidate = 0;                       // the best Analytical candidate
  std::vector<EvaluationSummary> analytic_per_candidate;  // each candidate's zero action
  // The grasp per start (codex/eval/grasp_reach.hpp), when the run chooses one: the policy's, in
  // the grasp choice's order (chosen_candidate first), and the Analytical baseline's, in the
  // screening's order (candidate 0 first), with what each did over the test starts.
  bool grasp_per_start = false;
  std::vector<std::size_t> policy_order;
  PerStartChoice policy_per_start, analytic_per_start;
  EvaluationSummary analytic_per_start_summary;
  // The policy validated below its zero action (graded_better), so the zero action of the chosen
  // candidate is what was tested as the policy; with the validations of both.
  bool zero_action_tested = false;
  EvaluationSummary policy_validation, zero_action_validation;
  std::vector<RewardBreakdown> oracle_trials, policy_trials;  // per test start, for the videos
  double training_s = 0, episodes_per_s = 0;
  long training_episodes = 0, training_updates = 0;
  // The learning signal (codex/env/learning_signal.hpp): the drop credit training ended with and
  // after which update it was set (nothing: never, or in a run before a resume that did not say).
  double drop_credit = 0;
  std::optional<long> drop_credit_after_update;
  // The policy returned: the best-validated one in the graded order (graded_better: success,
  // held (lifted, grasp stable), mean reward; update 0, the policy before training, is one of
  // them), with its validation figures, and the last update trained.
  long best_validation_update = -1, last_update = 0;
  double best_validation_success = -1;
  EvaluationSummary best_validation;
  std::optional<PolicySnapshot<float>> best_policy;
  // The training budget: adaptive or fixed, the planned and limit episodes, and how it ended
  // (budget_outcome_name, "fixed" for a fixed budget), with the report's sentence.
  bool adaptive_budget = true;
  long planned_episodes = 0, limit_episodes = 0;
  std::string budget_outcome, budget_sentence;
  bool interrupted = false;
};

// The comparison table's rows and cells, and the Q3 and training sentences, shared by the
// Markdown and the HTML report.
inline const std::vector<std::string> kQ1Header = {"",
                                                   "trials",
                                                   "success",
                                                   "correct movement",
                                                   "correct actuation",
                                                   "grasp stability",
                                                   "reached T*",
                                                   "movement only",
                                                   "actuation only",
                                                   "slip median / p90"};

inline std::vector<std::pair<std::string, const EvaluationSummary*>> q1_rows(
    const TaskReport& out, std::size_t n_candidates) {
  std::vector<std::pair<std::string, const EvaluationSummary*>> rows = {
      {"Analytical (average over " + std::to_string(n_candidates) + " candidates)",
       &out.analytic_average},
      {"Analytical (best candidate, oracle)", &out.analytic_oracle}};
  if (out.grasp_per_start)
    rows.push_back(
        {"Analytical, a grasp per start (the first in the screening's order the arm "
         "reaches)",
         &out.analytic_per_start_summary});
  const std::string grasp =
      out.grasp_per_start
          ? "a grasp per start (the first the arm reaches in the grasp choice's order, led by "
            "candidate " +
                std::to_string(out.chosen_candidate) + ")"
          : "candidate " + std::to_string(out.chosen_candidate);
  rows.insert(rows.end(),
              {{out.zero_action_tested
                    ? "CoDex policy (PPO): validated below its zero action, so the zero action was "
                      "tested, " +
                          grasp
                    : "CoDex policy (PPO), " + grasp,
                &out.policy},
               {"Analytical, the policy's chosen candidate (" +
                    std::to_string(out.chosen_candidate) + "): its zero action",
                &out.analytic_per_candidate.at(out.chosen_candidate)},
               {"CoDex policy (PPO), every candidate in turn", &out.policy_every_candidate}});
  return rows;
}

inline std::vector<std::string> q1_cells(const std::string& what, const EvaluationSummary& s) {
  const auto ci = [](double v, const Interval& i) {
    return percent(v) + " [" + std::to_string(std::lround(100 * i.low)) + ", " +
           std::to_string(std::lround(100 * i.high)) + "]";
  };
  return {what,
          std::to_string(s.trials),
          ci(s.success, s.success_ci),
          ci(s.correct_movement, s.correct_movement_ci),
          ci(s.correct_actuation, s.correct_actuation_ci),
          ci(s.grasp_stability, s.grasp_stability_ci),
          percent(s.reached_goal_pose),
          percent(s.movement_only),
          percent(s.actuation_only),
          three_digits(1000 * s.slip_median_m) + " / " + three_digits(1000 * s.slip_p90_m) + " mm"};
}

inline constexpr const char* kCriteria =
    "Each rate with its Wilson 95 % interval. Correct movement: the task's function is achieved "
    "(d_fnc aimed at the target within tolerance, in range) when the mechanism passes its "
    "threshold; reached T*: the object ended within tolerance of the searched goal pose; grasp "
    "stability: no in-hand slip beyond 1 cm or 10 degrees after closing.";

inline std::string q3_sentence(const Json& q3) {
  const auto pts = [&](const char* key) {
    const long v = std::lround(q3.at(key).get<double>());
    return (v >= 0 ? "+" : "") + std::to_string(v);
  };
  return "Q3 (the paper: policy +36 stability and +60 actuation over the average candidate, +12 "
         "stability over the oracle): here " +
         pts("stability_vs_average_points") + " stability and " +
         pts("actuation_vs_average_points") + " actuation points over the average candidate, " +
         pts("stability_vs_oracle_points") + " stability and " + pts("actuation_vs_oracle_points") +
         " actuation points over the oracle.";
}

inline std::string training_sentence(const ReportSetup& setup, const TaskReport& out) {
  return "Training: " + std::to_string(out.training_episodes) + " episodes in " +
         three_digits(out.training_s) + " s (" + three_digits(out.episodes_per_s) +
         " episodes/s, " +
         (setup.ranks > 1 ? std::to_string(setup.ranks) + " MPI ranks x " +
                                std::to_string(setup.environments_per_rank) + " environments, " +
                                std::to_string(setup.threads_per_rank) + " threads each"
                          : std::to_string(setup.environments_per_rank) + " environments, " +
                                std::to_string(setup.threads) + " threads") +
         "). Seed " + std::to_string(setup.seed) +
         ". The grasp choice ranks the candidates by how their actions did on " +
         std::to_string(setup.validation_starts) +
         " validation starts, drawn apart from the test starts" +
         (out.grasp_per_start
              ? "; from each test start the policy uses the first in that order whose pre-grasp, "
                "grasp and palm at the goal the arm reaches (candidates used: " +
                    per_start_use(out.policy_per_start, out.policy_order) + "; " +
                    std::to_string(out.policy_per_start.unreachable_starts()) +
                    " starts with none), and training drew each episode's candidate among those "
                    "the arm reaches from its start."
              : std::string(", and the policy uses the first from every start.")) +
         (out.zero_action_tested
              ? " On those starts the policy (validation success " +
                    percent(out.policy_validation.success) + ", held " +
                    percent(out.policy_validation.held) + ", mean reward " +
                    codex::detail::format_value(out.policy_validation.mean_reward, 5) +
                    ") did worse than the candidates' zero action (" +
                    percent(out.zero_action_validation.success) + ", " +
                    percent(out.zero_action_validation.held) + ", " +
                    codex::detail::format_value(out.zero_action_validation.mean_reward, 5) +
                    "), so the zero action of candidate " + std::to_string(out.chosen_candidate) +
                    " is what was tested, and what policy.json holds for the robot."
              : std::string()) +
         (out.budget_sentence.empty() ? std::string()
                                      : " Training budget: " + out.budget_sentence + ".") +
         (out.best_validation_update < 0
              ? std::string()
              : std::string(out.zero_action_tested ? " The policy compared with it was"
                                                   : " The policy tested is") +
                    " the best-validated one: " +
                    (out.best_validation_update == 0
                         ? std::string("the policy before training (no update validated better "
                                       "in success, then held, then mean reward)")
                         : "after update " + std::to_string(out.best_validation_update) + " of " +
                               std::to_string(out.last_update)) +
                    ", validation success " + percent(out.best_validation_success) +
                    (out.best_validation.held >= 0
                         ? ", held (lifted, grasp stable) " + percent(out.best_validation.held)
                         : std::string()) +
                    ".") +
         (out.drop_credit > 0
              ? " Every episode of " + std::to_string(setup.zero_updates_before_credit) +
                    " updates in a row dropped the object (return 0), so from " +
                    (out.drop_credit_after_update
                         ? "after update " + std::to_string(*out.drop_credit_after_update)
                         : std::string("an update before the resume")) +
                    " on a dropped episode earned up to " + three_digits(out.drop_credit) +
                    ", graded by how long the grasp held (--drop-credit)."
              : std::string());
}

// How the candidates were made: the force-closure options synthesised, the fingers, and what the
// screening kept (empty for given candidates or files from before the screening).
inline std::string grasp_sentence(const Json& candidates) {
  if (!candidates.contains("screening") || !candidates.contains("force_closure_options")) return {};
  std::string s = "Grasps: synthesised for ";
  const auto& options = candidates.at("force_closure_options");
  for (std::size_t i = 0; i < options.size(); ++i) {
    const auto& o = options[i];
    s += std::string(i == 0 ? "" : " and ") + std::to_string(o.at("synthesised").get<int>()) +
         (o.at("exclude_from_force_closure").get<bool>()
              ? " holding without the acting finger"
              : " with the acting finger in the force closure") +
         " (" + std::to_string(o.at("kept_after_screening").get<int>()) + " kept)";
  }
  const auto& screening = candidates.at("screening");
  std::map<std::string, int> fingers;
  for (const auto& c : candidates.at("candidates"))
    ++fingers[c.at("actuation_finger").get<std::string>()];
  std::string pressing;
  for (const auto& [name, n] : fingers)
    pressing += std::string(pressing.empty() ? "" : ", ") + name + " " + std::to_string(n);
  std::string rounds;
  if (candidates.contains("synthesis_rounds")) {
    const auto& sr = candidates.at("synthesis_rounds");
    const auto n = sr.at("rounds").size();
    const int held = sr.at("held").get<int>();
    rounds = n == 1 ? " " + std::to_string(held) + " of them held the tool in screening."
                    : " Synthesis ran " + std::to_string(n) + " rounds (of at most " +
                          std::to_string(sr.at("max_rounds").get<int>()) +
                          "): another with fresh restarts while no candidate held the tool " +
                          "in at least " +
                          std::to_string(static_cast<int>(
                              std::lround(100 * sr.at("hold_fraction").get<double>()))) +
                          " % of its screening starts; " + std::to_string(held) + " held.";
  }
  return s + "; the best " + std::to_string(candidates.at("candidates").size()) + " of " +
         std::to_string(screening.at("screened").size()) +
         " kept by a physical check (the Analytical execution from " +
         std::to_string(screening.at("starts").get<int>()) +
         (screening.contains("reach_starts") && !screening.at("reach_starts").is_null()
              ? " screening starts each where the arm reaches it, drops graded, scaled by the "
                "share of " +
                    std::to_string(screening.at("reach_starts").get<int>()) + " starts it reaches)."
              : std::string(" screening starts each, drops graded).")) +
         rounds + " Pressing fingers of the kept: " + pressing + "." +
         (candidates.contains("synthesis_solver") && candidates.at("synthesis_solver") == "codex"
              ? " Synthesised with codex's SQP (--synthesis-solver codex)."
              : "");
}

// The robot and why test trials failed: "The hand is carried by ... Failed test trials by reason:
// CoDex policy 3 drop, 1 collision; Analytical best ... The policy's robot faults by stage: 1 in
// move and actuate: planned motion, ik.".
inline std::string failures_sentence(const ReportSetup& setup, const TaskReport& out) {
  std::string s = setup.arm
                      ? "Robot: the LEAP hand on a Franka Panda (the arm's IK, motion limits and "
                        "joint impedance; an unreachable target, an IK failure or an arm-table "
                        "collision fails the trial)."
                      : "Robot: a floating LEAP hand (no reach, joint limits or arm collisions).";
  s += " Failed test trials by reason:";
  const auto list = [](const EvaluationSummary& e) {
    std::string l;
    for (int k = 1; k < kTrialFailureKinds; ++k)
      if (const int n = e.failures[static_cast<std::size_t>(k)]; n > 0)
        l += (l.empty() ? " " : ", ") + std::to_string(n) + " " +
             trial_failure_name(static_cast<TrialFailure>(k));
    return l.empty() ? std::string(" none") : l;
  };
  s += " CoDex policy" + list(out.policy) + "; Analytical, best candidate" +
       list(out.analytic_oracle) + ".";
  // Where and why the policy's robot faults happened (the stage, the kind of refusal).
  std::string causes;
  for (const auto& [cause, n] : out.policy.robot_fault_causes)
    causes += (causes.empty() ? " " : "; ") + std::to_string(n) + " in " + cause;
  if (!causes.empty()) s += " The policy's robot faults by stage:" + causes + ".";
  // Where the policy's early actuations fired (the mechanism past its threshold before the press).
  std::string early;
  for (const auto& [stage, n] : out.policy.early_actuation_stages)
    early += (early.empty() ? " " : "; ") + std::to_string(n) + " in " + stage;
  if (!early.empty())
    s += " The policy's early actuations (before the press) by stage:" + early + ".";
  return s;
}

// The task's Markdown report.
inline void write_markdown_report(const ReportSetup& setup, const TaskReport& out,
                                  const Json& report, std::size_t n_candidates,
                                  const Json& renders) {
  const auto& dir = setup.dir;
  std::ostringstream md;
  md << "# codex-demo: " << setup.task_name << "\n\n" << setup.task_description << "\n\n";
  // Warnings of the goal-pose search (e.g. a fallback to the anchor) head the report.
  if (report.contains("goal") && report.at("goal").contains("warnings"))
    for (const auto& w : report.at("goal").at("warnings"))
      md << "**Warning:** " << w.get<std::string>() << "\n\n";
  md << kCriteria << "\n\n";
  const auto md_row = [&](const std::vector<std::string>& cells) {
    md << "|";
    for (const auto& c : cells) md << " " << c << " |";
    md << "\n";
  };
  md_row(kQ1Header);
  md << "|";
  for (std::size_t k = 0; k < kQ1Header.size(); ++k) md << "---|";
  md << "\n";
  for (const auto& [what, s] : q1_rows(out, n_candidates)) md_row(q1_cells(what, *s));
  md << "\n" << q3_sentence(report.at("q3")) << "\n";
  md << "\n" << failures_sentence(setup, out) << "\n";
  md << "\n" << training_sentence(setup, out) << "\n\n";
  if (const std::string g = grasp_sentence(report.at("candidates")); !g.empty()) md << g << "\n\n";
  if (renders.contains("goal"))
    md << "Goal pose: ![goal](goal.png)  Chosen grasp: ![grasp](grasp.png)  Final state: "
          "![final](final.png)\n";
  if (renders.contains("training_curves"))
    md << "\nTraining curves (training.csv): ![training curves](training.png)\n";
  if (renders.contains("videos") && !renders.at("videos").empty()) {
    md << "\nVideos of test trials:\n";
    for (const auto& v : renders.at("videos"))
      md << "- [" << v.at("file").get<std::string>() << "](" << v.at("file").get<std::string>()
         << "): " << v.at("label").get<std::string>() << ", test trial "
         << v.at("trial").get<long>() << ", " << v.at("verdict").get<std::string>() << "\n";
  }
  md << "\nThe same report with the renders and videos side by side: report.html\n";
  write_file_atomically(dir / "report.md", md.str());
}

// The task's HTML report: the same tables, with the renders, curves and videos beside them.
inline void write_html_report(const ReportSetup& setup, const TaskReport& out, const Json& report,
                              std::size_t n_candidates, const Json& renders) {
  io::HtmlReport page("codex-demo: " + setup.task_name);
  page.paragraph(setup.task_description);
  if (report.contains("goal") && report.at("goal").contains("warnings"))
    for (const auto& w : report.at("goal").at("warnings")) page.warning(w.get<std::string>());
  page.heading("Evaluation");
  page.paragraph(kCriteria);
  std::vector<std::vector<io::HtmlReport::Cell>> rows;
  for (const auto& [what, s] : q1_rows(out, n_candidates)) {
    std::vector<io::HtmlReport::Cell> cells;
    for (auto& c : q1_cells(what, *s)) cells.emplace_back(std::move(c));
    rows.push_back(std::move(cells));
  }
  page.table(kQ1Header, rows);
  page.paragraph(q3_sentence(report.at("q3")));
  page.paragraph(failures_sentence(setup, out));
  page.paragraph(training_sentence(setup, out));
  if (const std::string g = grasp_sentence(report.at("candidates")); !g.empty()) page.paragraph(g);
  if (renders.contains("goal")) {
    page.heading("Renders");
    page.begin_gallery();
    page.image("goal.png", "goal pose T*");
    page.image("grasp.png",
               "the chosen grasp (candidate " + std::to_string(out.chosen_candidate) + ")");
    page.image("final.png", "the end of the first test trial");
    page.end_gallery();
  }
  if (renders.contains("videos") && !renders.at("videos").empty()) {
    page.heading("Test trials");
    page.paragraph(
        "Chapters and captions name the stage (1 pre-contact, 2 approach, 3 close, 4 "
        "move + actuate); the last second holds the final state with the verdict.");
    page.begin_gallery();
    for (const auto& v : renders.at("videos"))
      page.video(v.at("file").get<std::string>(),
                 v.at("label").get<std::string>() + ", test trial " +
                     std::to_string(v.at("trial").get<long>()) + ": " +
                     v.at("verdict").get<std::string>(),
                 v.at("poster").get<std::string>());
    page.end_gallery();
  }
  page.heading("Training");
  if (renders.contains("training_curves")) page.image("training.png", "training curves");
  page.link("training.csv", "training.csv (one row per PPO update)");
  page.heading("Files");
  page.link("report.md", "report.md");
  page.link("report.json", "report.json (every figure above, machine-readable)");
  page.link("goal.json", "goal.json");
  page.link("candidates.json", "candidates.json");
  page.link("policy.json", "policy.json (for codex-run-policy)");
  page.write(setup.dir / "report.html");
}

// The table of a run over several tasks (codex-demo --all): summary.md, summary.json and
// summary.html in `out_dir`, each task's row linking its own report; returns the Markdown table.
inline std::string write_task_summary(const std::filesystem::path& out_dir,
                                      const std::vector<TaskReport>& reports) {
  std::ostringstream md;
  Json rows = Json::array();
  md << "| task | Analytical avg success | Analytical best | CoDex policy success | movement | "
        "actuation | grasp stability | policy, every candidate | training episodes | "
        "training s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : reports) {
    md << "| " << r.name << " | " << percent(r.analytic_average.success) << " | "
       << percent(r.analytic_oracle.success) << " | " << percent(r.policy.success) << " | "
       << percent(r.policy.correct_movement) << " | " << percent(r.policy.correct_actuation)
       << " | " << percent(r.policy.grasp_stability) << " | "
       << percent(r.policy_every_candidate.success) << " | " << r.training_episodes << " | "
       << three_digits(r.training_s) << " |\n";
    rows.push_back({{"task", r.name},
                    {"analytic_average", summary_json(r.analytic_average)},
                    {"analytic_oracle", summary_json(r.analytic_oracle)},
                    {"policy", summary_json(r.policy)},
                    {"chosen_candidate", r.chosen_candidate},
                    {"policy_every_candidate", summary_json(r.policy_every_candidate)},
                    {"training_episodes", r.training_episodes},
                    {"training_seconds", r.training_s}});
  }
  std::filesystem::create_directories(out_dir);
  write_file_atomically(out_dir / "summary.md", md.str());
  write_json_file(out_dir / "summary.json", rows);
  // The same table as HTML, each task linking its own report.
  io::HtmlReport page("codex-demo: every task");
  std::vector<std::vector<io::HtmlReport::Cell>> cells;
  for (const auto& r : reports)
    cells.push_back({io::HtmlReport::Cell(r.name, r.name + "/report.html"),
                     percent(r.analytic_average.success), percent(r.analytic_oracle.success),
                     percent(r.policy.success), percent(r.policy.correct_movement),
                     percent(r.policy.correct_actuation), percent(r.policy.grasp_stability),
                     percent(r.policy_every_candidate.success), std::to_string(r.training_episodes),
                     three_digits(r.training_s)});
  page.table({"task", "Analytical avg success", "Analytical best", "CoDex policy success",
              "movement", "actuation", "grasp stability", "policy, every candidate",
              "training episodes", "training s"},
             cells);
  page.link("summary.md", "summary.md");
  page.link("summary.json", "summary.json");
  page.write(out_dir / "summary.html");
  return md.str();
}

}  // namespace codex::run
