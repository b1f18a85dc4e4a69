// One task's run of the CoDex pipeline, the state its stages share:
//
//   TaskRunSettings    the method's and the run's settings (seed, budget, environments, ...)
//   TaskSimulation     what the stages need of a simulator adapter: a factory for simulators of the
//                      task's scene, the robot's base and the hand's home pose, and the arm's reach
//   RunObserver        how the stages show progress (a program draws bars; tests stay silent)
//   TaskRun            the task, the hand, the simulation, the run folder (locked) and the records
//                      the stages write there (report.json's sections, training.csv)
//   reuse_or_compute   the one rule of --resume: a run file made for this version of the task is
//                      read back and validated; otherwise it is computed and written
//
// The stages (goal_stage.hpp, candidate_stage.hpp, analytic_stage.hpp, training_stage.hpp,
// policy_stage.hpp) take a TaskRun; any simulator that models the Simulator concept
// (env/backend.hpp) runs them. Needs nlohmann/json (Debian nlohmann-json3-dev); CMake users
// link codex::io.
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/distributed/communicator.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/geometry/se3.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/rl/training_log.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/run_folder_lock.hpp>
#include <codex/run/run_observer.hpp>
#include <codex/run/task_report.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/task/functional_task.hpp>
#include <codex/task/goal_search.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace codex::run {

// The settings of a task run: the method's (as the paper and codex's defaults set them) and the
// run's size. codex-demo's flags set them; a second adapter sets the same.
struct TaskRunSettings {
  std::uint64_t seed = 1;
  // The code the run is made with, as the program knows it (codex-demo: its build's git commit);
  // report.json's "code_commit", so that a result folder says which code produced it. Empty: not
  // recorded.
  std::string code_commit;
  int trials = 50;        // test start poses
  int environments = 16;  // training environments per rank
  int candidates = 5;     // grasp candidates kept (synthesised per force-closure option and round)
  std::filesystem::path candidates_file;  // given candidates instead of synthesis
  SynthesisSolver synthesis_solver = SynthesisSolver::kNloptSlsqp;
  GoalProposer goal_proposer = GoalProposer::kCem;
  double cem_covariance_momentum = GoalSearchSettings{}.cem_covariance_momentum;
  long budget = 6000;         // planned training episodes, every rank's together
  long budget_limit = 0;      // the adaptive budget's limit; 0: twice the budget
  bool fixed_budget = false;  // train exactly `budget`
  double drop_credit = 0.2;   // CreditDropsWhenReturnsAreZero's credit; 0: never
  // Dropped episodes earn a little once this many updates in a row returned exactly 0.
  long zero_updates_before_credit = 2;
  // Validation starts per candidate: the best-validated policy and the grasp choice.
  int validation_starts = 10;
  // With an arm: the grasp for each start among the kept candidates, the first the arm reaches in
  // the pipeline's order (eval/grasp_reach.hpp), in screening, training and testing; false: one
  // candidate for every start and a screening blind to reach.
  bool grasp_per_start = true;
};

// PPO's settings for the grasp-move-actuate primitive: every step one whole episode (one-step
// episodes, so no discounting), two minibatches of the rollout, eight epochs, a fixed learning
// rate, two 64-unit hidden layers and an initial standard deviation of e^-1 per action.
inline PpoConfig primitive_ppo_config(std::uint64_t seed) {
  PpoConfig pc;
  pc.num_steps = 4;
  pc.num_minibatches = 2;
  pc.update_epochs = 8;
  pc.gamma = 0.0;
  pc.gae_lambda = 0.0;
  pc.learning_rate = 3e-4;
  pc.anneal_lr = false;
  pc.actor_hidden = pc.critic_hidden = {64, 64};
  pc.initial_log_std = -1.0;
  pc.target_kl = 0.05;
  pc.seed = seed;
  return pc;
}

// Seconds of the steady clock since t (the stages' timings).
inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// What the stages need of a simulator adapter for one task.
template <typename Sim>
struct TaskSimulation {
  std::function<Sim()> make;  // a simulator of the task's scene (one per thread or environment)
  // The frame the policy observes the object's start in (PrimitiveEnvConfig::T_world_robot_base).
  Pose T_world_robot_base = Pose::Identity();
  Pose T_world_palm_home = Pose::Identity();  // where the hand waits before each episode
  // Whether an arm carries the hand; then reach_check() makes a check of the arm's reach (a planner
  // of its own each time it is called).
  bool arm = false;
  std::function<PalmReachCheck()> reach_check;
};

// What every stage of one task's run shares.
template <typename Sim, typename Hand>
struct TaskRun {
  TaskRunSettings settings;
  BasicFunctionalTask<Hand> task;
  Hand hand;
  TaskSimulation<Sim> simulation;
  std::filesystem::path dir;  // the run folder
  int threads = 1;            // the stages this process runs alone
  int training_threads = 1;   // while training: the cores divided among the ranks on this machine
  Communicator* ranks = nullptr;  // the processes training together (nullptr: this one alone)
  const std::atomic<bool>* interrupted = nullptr;  // set (e.g. by SIGINT): stop after this update
  RunObserver* observer = nullptr;
  Json task_record;     // the provenance every run file carries (record_run_identity)
  std::string run_id;   // the id every file of this run carries
  bool resume = false;  // reuse run files (false when one was made for another version of the task)
  bool overwrite = false;    // a trained policy in the folder may be replaced (open_run_folder)
  Json report;               // report.json, section by section
  TrainingLog training_log;  // training.csv
  // Held for the whole run: a second run into the same folder is refused while this one writes.
  std::optional<RunFolderLock> lock;

  RunObserver& observe() const {
    static RunObserver silent;
    return observer ? *observer : silent;
  }
  int rank_count() const { return ranks ? ranks->size() : 1; }
};

// The one "reuse the file if present, else compute and write it" rule of --resume: the run file
// `name` in the task's folder is read back (validated; read(path) says what it reused) when
// resuming and it exists, and computed (compute(path) writes it) otherwise; either way its JSON
// goes into the report under `key`.
template <typename Run, typename Read, typename Compute>
auto reuse_or_compute(Run& r, const char* name, const char* key, Read&& read, Compute&& compute) {
  const auto file = r.dir / name;
  if (r.resume && std::filesystem::exists(file)) {
    auto value = read(file);
    r.report[key] = RunFileReader(file).root();
    return value;
  }
  auto value = compute(file);
  r.report[key] = RunFileReader(file).root();
  return value;
}

// Opens the run folder r.dir: creates it and locks it for the whole run (a second run into it is
// refused while this one holds it). A trained policy is not replaced by accident: a fresh run
// (not r.resume) over one needs `overwrite`; refused before anything in the folder is written.
template <typename Sim, typename Hand>
void open_run_folder(TaskRun<Sim, Hand>& r, bool overwrite) {
  std::filesystem::create_directories(r.dir);
  r.lock.emplace(r.dir);
  r.overwrite = overwrite;
  if (!r.resume && !overwrite)
    for (const char* name : {"policy.json", "checkpoint.bin"})
      if (std::filesystem::exists(r.dir / name))
        throw Error("'" + (r.dir / name).string() +
                    "' holds a trained policy: continue that run with --resume, replace it with "
                    "--overwrite, or write to another --out; nothing was changed");
}

// Every run file records the task it was made for (name and fingerprint), the robot that carries
// the hand (candidates are screened and the policy trained in its scene), the seed and the run's
// id. When resuming, a file made for another version of the task, another robot, another seed or
// (candidates) another synthesis solver is not reused, nor are files of two different runs: the
// run says so and recomputes everything, which, over a trained policy, only --overwrite allows
// (refused before anything is written otherwise, so that a failed resume never replaces a good
// run). A resumed run keeps its files' run id; any other gets a new one. Starts report.json with
// the run's identity.
template <typename Sim, typename Hand>
void record_run_identity(TaskRun<Sim, Hand>& r, const std::filesystem::path& task_file,
                         const std::string& robot) {
  const RunProvenance provenance{r.task.name, r.task.fingerprint};
  const std::string solver_wanted = synthesis_solver_name(r.settings.synthesis_solver);
  std::string run_id;
  if (r.resume) {
    try {
      std::vector<RunFileReader> files;
      for (const char* name : {"goal.json", "candidates.json", "policy.json", "training.json"})
        if (std::filesystem::exists(r.dir / name)) files.emplace_back(r.dir / name);
      for (const RunFileReader& file : files) {
        check_run_provenance(file, provenance);
        const auto& t = file.root().at("task");
        const std::string made_with = t.contains("robot") && t["robot"].is_string()
                                          ? t["robot"].get<std::string>()
                                          : "floating";
        if (made_with != robot)
          file.fail(
              "task.robot",
              "is " + made_with + ": this run was made with the other robot than --robot " + robot);
        const RunProvenance made = file.provenance();
        if (made.seed && *made.seed != r.settings.seed)
          file.fail("task.seed", "is " + std::to_string(*made.seed) +
                                     ": this run was made with another seed than --seed " +
                                     std::to_string(r.settings.seed));
        if (run_id.empty()) run_id = made.run_id;
        // A candidates file made before the solver was recorded was NLopt's.
        if (file.path().filename() == "candidates.json" && r.settings.candidates_file.empty()) {
          const auto& root = file.root();
          const std::string solver =
              root.contains("synthesis_solver") && root["synthesis_solver"].is_string()
                  ? root["synthesis_solver"].get<std::string>()
                  : std::string("nlopt");
          if (root.contains("restarts") && solver != solver_wanted)
            file.fail("synthesis_solver",
                      "is " + solver +
                          ": these candidates were synthesised with another solver than "
                          "--synthesis-solver " +
                          solver_wanted);
        }
      }
      std::vector<const RunFileReader*> all;
      for (const RunFileReader& file : files) all.push_back(&file);
      check_one_run(all);
    } catch (const Error& e) {
      const bool trained = std::filesystem::exists(r.dir / "policy.json") ||
                           std::filesystem::exists(r.dir / "checkpoint.bin");
      if (trained && !r.overwrite)
        throw Error("cannot resume: " + std::string(message_for_program(e)) + "\n  '" +
                    r.dir.string() +
                    "' holds a trained policy, which resuming would have to replace: give "
                    "--overwrite to recompute it, or write to another --out; nothing was changed");
      r.observe().warning("not resuming: " + std::string(message_for_program(e)) +
                          "\n  the goal pose, the candidates and the policy are recomputed");
      r.resume = false;
      run_id.clear();
    }
  }
  r.run_id = run_id.empty() ? new_run_id() : run_id;
  r.task_record = provenance_json(
      {provenance.task_name, provenance.task_fingerprint, r.run_id, r.settings.seed});
  r.task_record["robot"] = robot;
  r.report = {{"task", r.task.name},
              {"task_fingerprint", r.task.fingerprint},
              {"run_id", r.run_id},
              {"description", r.task.description},
              {"task_file", task_file.string()},
              {"seed", r.settings.seed},
              {"robot", robot},
              {"synthesis_solver", solver_wanted},
              {"threads", r.threads}};
  if (!r.settings.code_commit.empty()) r.report["code_commit"] = r.settings.code_commit;
}

// How the run was set up, as its reports state it (task_report.hpp).
template <typename Sim, typename Hand>
ReportSetup report_setup(const TaskRun<Sim, Hand>& r) {
  ReportSetup s;
  s.task_name = r.task.name;
  s.task_description = r.task.description;
  s.dir = r.dir;
  s.seed = r.settings.seed;
  s.ranks = r.rank_count();
  s.environments_per_rank = r.settings.environments;
  s.threads_per_rank = r.training_threads;
  s.threads = r.threads;
  s.validation_starts = r.settings.validation_starts;
  s.zero_updates_before_credit = r.settings.zero_updates_before_credit;
  s.arm = r.simulation.arm;
  return s;
}

}  // namespace codex::run
