// Q2 of the paper (is the searched goal pose functionally valid?): VLM-CEM's Gaussian CEM against
// RL+PIVOT's proposer, both with the geometric scorer, the same rounds, proposals and scorer calls,
// on every task file of a folder over several seeds. A goal is valid when the task's function is
// achieved there by the criterion evaluation uses (check_function of functional_success(task):
// d_fnc aimed at p_tgt within the task's angle tolerance, the distance within its range, upright
// where the task asks), which is computed from the task and not from the search's own score. Per
// task and proposer: the valid fraction with its Wilson 95 % interval, the median aim error, the
// median score; then the pooled figures.
//   goal_proposer_benchmark [--tasks-dir DIR] [--seeds N] [--rounds R] [--proposals P]
//                           [--cem-covariance-momentum M]
#include <codex/eval/evaluation.hpp>
#include <codex/io/command_line.hpp>
#include <codex/task/goal_search.hpp>
#include <codex/task/task_file.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#ifndef CODEX_BENCHMARK_TASKS_DIR
#define CODEX_BENCHMARK_TASKS_DIR "examples/mujoco/tasks"
#endif

namespace {

struct Tally {
  int valid = 0, runs = 0;
  std::vector<double> aim_deg, score;
};

void print_row(const std::string& task, const char* proposer, const Tally& t) {
  const codex::Interval ci = codex::wilson_interval(t.valid, t.runs);
  std::printf("| %s | %s | %d / %d = %.0f %% [%.0f, %.0f] | %.1f | %.3f |\n", task.c_str(),
              proposer, t.valid, t.runs, 100.0 * t.valid / std::max(1, t.runs), 100 * ci.low,
              100 * ci.high, codex::quantile(t.aim_deg, 0.5), codex::quantile(t.score, 0.5));
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = CODEX_BENCHMARK_TASKS_DIR;
  int seeds = 10;
  codex::GoalSearchSettings base;
  const std::string usage =
      "usage: goal_proposer_benchmark [--tasks-dir DIR] [--seeds N] [--rounds R] "
      "[--proposals P]\n"
      "                               [--cem-covariance-momentum M]\n\n"
      "The paper's Q2: how often the goal pose searched by Gaussian CEM (VLM-CEM's proposer)\n"
      "and by PIVOT (RL+PIVOT's) is functionally valid by the task's own criterion, with the\n"
      "geometric scorer, over seeds 1..N (default 10) of every task file in DIR (default\n" +
      std::string(CODEX_BENCHMARK_TASKS_DIR) +
      "); rounds (8) and proposals per round (48) as the pipeline's. M in [0, 1]\n"
      "(default 0.5, the pipeline's): CEM's covariance blended with the previous round's.\n";
  codex::io::CommandLine cli;
  cli.path("--tasks-dir", dir)
      .integer("--seeds", seeds, 1, 100000)
      .integer("--rounds", base.rounds, 1, 100000)
      .integer("--proposals", base.proposals_per_round, 1, 100000)
      .number("--cem-covariance-momentum", base.cem_covariance_momentum, 0.0, 1.0);
  codex::io::parse_or_exit(cli, argc, argv, "goal_proposer_benchmark", usage);
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  if (ec || files.empty()) {
    std::fprintf(stderr, "goal_proposer_benchmark: no task files (*.json) in '%s'\n",
                 dir.string().c_str());
    return 2;
  }
  std::sort(files.begin(), files.end());
  std::printf(
      "seeds 1..%d, %d rounds x %d proposals, geometric scorer, CEM covariance momentum %g\n\n",
      seeds, base.rounds, base.proposals_per_round, base.cem_covariance_momentum);
  std::printf("| task | proposer | functionally valid | median aim error (deg) | median score |\n");
  std::printf("|---|---|---|---|---|\n");
  Tally pooled[2];
  for (const auto& file : files) {
    codex::FunctionalTask task;
    try {
      task = codex::io::load_functional_task(file);
    } catch (const codex::Error& e) {
      std::printf("| %s | skipped: %s | | | |\n", file.stem().string().c_str(), e.what());
      continue;
    }
    const codex::FunctionalSuccess criterion = codex::functional_success(task);
    Tally per[2];
    for (int p = 0; p < 2; ++p)
      for (int seed = 1; seed <= seeds; ++seed) {
        codex::GoalSearchSettings s = base;
        s.seed = static_cast<std::uint64_t>(seed);
        s.proposer = p == 0 ? codex::GoalProposer::kCem : codex::GoalProposer::kPivot;
        const codex::GoalSearchOutcome goal = codex::search_goal_pose(task, s);
        const codex::FunctionalCheck c = codex::check_function(criterion, goal.T_world_object_goal);
        for (Tally* t : {&per[p], &pooled[p]}) {
          t->valid += c.achieved;
          t->runs += 1;
          t->aim_deg.push_back(c.aim_rad * 180 / std::numbers::pi);
          t->score.push_back(goal.terms.score);
        }
      }
    print_row(task.name, "CEM", per[0]);
    print_row(task.name, "PIVOT", per[1]);
  }
  print_row("all tasks", "CEM", pooled[0]);
  print_row("all tasks", "PIVOT", pooled[1]);
  return 0;
}
