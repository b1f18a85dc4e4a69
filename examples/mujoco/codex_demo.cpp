// codex-demo: the whole CoDex pipeline on a task in MuJoCo.
//
//   goal pose T* (cross-entropy search, geometric scorer) -> functional grasp candidates ->
//   "Analytical" baseline (each candidate with a zero residual action) -> PPO training of the
//   grasp-move-actuate primitive in parallel environments, from the candidates -> evaluation of the
//   trained policy over randomised start poses -> report (Markdown, JSON, PNG renders).
//
//   codex-demo --task NAME|FILE.json | --all   [--budget EPISODES] [--trials N] [--seed S]
//              [--threads T] [--envs N] [--candidates N|FILE] [--out DIR] [--resume] [--no-render]
//              [--tasks-dir DIR] [--proposer cem|pivot|vlm] [--scorer geometric|vlm
//              --vlm-url URL --vlm-model NAME [--vlm-prompts DIR] [--vlm-timeout S]]
//
// --proposer pivot searches the goal pose with PIVOT (the paper's RL+PIVOT baseline) instead of
// Gaussian CEM, with either scorer; goal.json records whether the goal achieves the task's
// function (the success criterion of reward.hpp).
// With --scorer vlm the goal pose comes from VLM-CEM: MuJoCo renders of each candidate pose are
// scored by any OpenAI-compatible server (CODEX_VLM_URL / CODEX_VLM_MODEL / CODEX_VLM_API_KEY in
// the environment, or the flags); --proposer vlm lets the VLM propose the poses too.
//
// Everything a task produces goes to DIR/<task>/ (default DIR = codex-demo-out), each file written
// atomically. Training checkpoints after every PPO update; Ctrl-C stops after the current update
// with the checkpoint saved, and --resume continues from it (and reuses the goal pose and the
// candidates found before), so an interrupted or crashed run loses at most one update.
//
// Under MPI (mpirun -np K codex-demo ...; built when MPI is found) one policy trains with K x --envs
// environments: rank 0 runs the whole pipeline and writes every file; the other ranks receive the
// goal pose and the candidates from it, run their own environments and join every PPO update
// (codex/rl/ppo.hpp averages the gradients); training.json records the ranks. --threads defaults
// while training to the machine's cores divided among the ranks on it.
#include "offscreen_renderer.hpp"
#include "pipeline.hpp"
#include "training_plot.hpp"
#ifdef CODEX_HAS_VIDEO
#include "trial_video.hpp"
#endif
#ifdef CODEX_DEMO_HAS_VLM
#include "mujoco_imager.hpp"
#endif

#include <codex/distributed/communicator.hpp>
#ifdef CODEX_HAS_MPI
#include <codex/distributed/mpi_communicator.hpp>
#endif
#include <codex/env/learning_signal.hpp>
#include <codex/eval/grasp_selection.hpp>
#include <codex/kinematics/fingertip_force.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/html_report.hpp>
#include <codex/io/run_files.hpp>
#include <codex/io/run_folder_lock.hpp>
#include <codex/io/utf8.hpp>
#include <codex/rl/adaptive_budget.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/rl/training_log.hpp>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <iostream>
#include <map>
#include <numeric>
#include <optional>

namespace {

using namespace codex;
using namespace codex::mujoco;
using json = nlohmann::json;
using io::pose_json;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted = true; }

// The processes training together: this one alone, or the ranks of an mpirun job (set in main).
// Rank 0 runs the pipeline; the others only train (run_training_worker).
Communicator* g_ranks = nullptr;
int g_ranks_on_this_host = 1;

constexpr const char* kUsage =
    "usage: codex-demo --task NAME|FILE.json | --all  [--budget EPISODES] [--trials N]\n"
    "                  [--seed S] [--threads T] [--envs N] [--candidates N|FILE] [--out DIR]\n"
    "                  [--resume] [--no-render] [--video N] [--tasks-dir DIR] [--one-grasp]\n"
    "                  [--robot floating|panda] [--synthesis-solver nlopt|codex]\n"
    "                  [--scorer geometric|vlm] [--proposer cem|pivot|vlm] [--vlm-url URL]\n"
    "                  [--vlm-model NAME] [--vlm-prompts DIR] [--vlm-timeout S]\n"
    "\n"
    "Runs the whole CoDex pipeline on a task in MuJoCo: goal-pose search, grasp synthesis, the\n"
    "Analytical baseline, PPO training, evaluation and a report in DIR/<task>/.\n"
    "  --task NAME|FILE  a task of --tasks-dir by name, or a task file; --all runs every task there\n"
    "  --budget N        planned training episodes (default 6000); training stops earlier when\n"
    "                    validation success has plateaued (not before N/2) and goes on while it\n"
    "                    still rises, up to --budget-limit (codex/rl/adaptive_budget.hpp)\n"
    "  --budget-limit N  the most episodes training may take (default 2 x --budget)\n"
    "  --fixed-budget    train exactly --budget episodes       --trials N  test starts (50)\n"
    "  --one-grasp       the policy's chosen grasp from every start, and a screening blind to\n"
    "                    reach (default with the arm: from each start the first candidate, in\n"
    "                    the grasp choice's order, whose pre-grasp, grasp and palm at the goal\n"
    "                    the arm reaches; training draws among the candidates the arm reaches\n"
    "                    from each episode's start; the screening scores a candidate by the\n"
    "                    share of the start region it reaches)\n"
    "  --seed S          seed (1)  --threads T  threads (all cores)  --envs N  environments (16)\n"
    "  --candidates N|FILE  grasp candidates to synthesise (5), or a file of them (for example\n"
    "                    codex-synthesize's output for the task's object and actuator)\n"
    "  --out DIR         output folder (codex-demo-out)\n"
    "  --robot R         what carries the hand: panda (default: the LEAP hand on a Franka Panda,\n"
    "                    the arm's IK, motion limits and joint impedance as on the real robot;\n"
    "                    unreachable targets, IK failures and arm-table collisions fail the trial,\n"
    "                    with the reason in the report) or floating (a floating palm: no reach,\n"
    "                    joint limits or arm collisions)\n"
    "  --synthesis-solver S  grasp synthesis's local solver: nlopt (NLopt's SLSQP, default) or\n"
    "                    codex (codex's SQP with step regularisation on l* smoothed by 3e-3,\n"
    "                    about 4x faster per candidate; benchmarks/README.md)\n"
    "  --resume          reuse the goal, candidates and checkpoint of DIR/<task>/ when they were\n"
    "                    made for this version of the task file (otherwise they are recomputed)\n"
    "  --overwrite       start afresh in DIR/<task>/ even when it holds a trained policy (without\n"
    "                    it, or --resume, such a folder is refused and left as it is)\n"
    "  --no-render       no rendering at all: no PNG renders, training plot or videos\n"
    "  --video N         film up to N successful and N failed test trials (MP4) of the policy and\n"
    "                    of the best Analytical candidate (default 1; 0: none)\n"
    "  --proposer P      goal-pose proposals: cem (VLM-CEM's Gaussian CEM, default), pivot (the\n"
    "                    RL+PIVOT baseline's), vlm (the VLM proposes; needs --scorer vlm)\n"
    "  --drop-credit C   when two PPO updates in a row return exactly 0 (every episode dropped\n"
    "                    the object), dropped episodes earn up to C from then on, graded by how\n"
    "                    long the grasp held, in [0, 0.25] (default 0.2; 0: the paper's reward\n"
    "                    throughout, which leaves such a run nothing to learn from)\n"
    "  --cem-covariance-momentum M  weight of the previous covariance in each CEM refit, in\n"
    "                    [0, 1] (default 0.5; 0 refits it from the elites alone, as before)\n"
    "  --scorer vlm      goal poses scored by a vision-language model (see README.md)\n"
    "  --vlm-timeout S   seconds per VLM request attempt (default 60; 3 attempts)\n"
    "\n"
    "Under MPI (mpirun -np K codex-demo ...) one policy trains with K x --envs environments; rank 0\n"
    "writes everything, --budget counts every rank's episodes, and --threads defaults while\n"
    "training to this machine's cores divided among its ranks.\n";

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "codex-demo: " << message << "\n" << kUsage;
  std::exit(2);
}

struct Options {
  std::string task;
  bool all = false, resume = false, render = true;
  bool overwrite = false;  // --overwrite: a fresh run may replace a trained one
  long budget = 6000;  // training episodes (primitive executions), all environments together
  long budget_limit = 0;      // the adaptive budget's limit; 0: twice the budget
  bool fixed_budget = false;  // train exactly `budget` (no adaptive budget)
  int trials = 50, envs = 16, candidates = 5, threads = 0;
  int video = 1;  // successful and failed trials filmed per kind (policy, best Analytical)
  std::uint64_t seed = 1;
  std::filesystem::path out = "codex-demo-out", tasks_dir = CODEX_MUJOCO_TASKS_DIR;
  std::string scorer = "geometric", proposer = "cem", vlm_url, vlm_model;
  SynthesisSolver synthesis_solver = SynthesisSolver::kNloptSlsqp;  // --synthesis-solver
  double vlm_timeout_s = 60;  // per request attempt
  double cem_covariance_momentum = GoalSearchSettings{}.cem_covariance_momentum;
  double drop_credit = 0.2;  // CreditDropsWhenReturnsAreZero's credit; 0: never
  std::filesystem::path candidates_file;  // given candidates instead of synthesis
  SceneRobot robot = SceneRobot::kPanda;
  // The grasp for each start among the kept candidates, the first the arm reaches in the
  // pipeline's order (codex/eval/grasp_reach.hpp), in screening, training and testing;
  // --one-grasp: one candidate for every start and a screening blind to reach, as before.
  bool grasp_per_start = true;
#ifdef CODEX_DEMO_HAS_VLM
  std::filesystem::path vlm_prompts = CODEX_VLM_PROMPTS_DIR;
#else
  std::filesystem::path vlm_prompts;
#endif
};

// A one-line progress bar on stderr: redrawn in place on a terminal, every 10 % otherwise.
class ProgressBar {
 public:
  ProgressBar(std::string label, long total)
      : label_(std::move(label)), total_(std::max(1L, total)), tty_(isatty(2)) {
    show(0, "");
  }
  void show(long done, const std::string& note) {
    const int percent = static_cast<int>(100 * std::min(done, total_) / total_);
    if (!tty_ && (percent < next_percent_ || (done >= total_ && note.empty()))) return;
    next_percent_ = (percent / 10 + 1) * 10;
    const int width = 30, filled = percent * width / 100;
    std::cerr << (tty_ ? "\r" : "") << "  " << label_ << " [" << std::string(filled, '#')
              << std::string(width - filled, '.') << "] " << percent << "% " << note
              << (tty_ ? "\033[K" : "\n") << std::flush;
  }
  void finish(const std::string& note) {
    next_percent_ = 0;  // always draw the final state, once
    show(total_, note);
    if (tty_) std::cerr << "\n";
  }

 private:
  std::string label_;
  long total_;
  bool tty_;
  int next_percent_ = 0;
};

std::string format(double v) {
  std::ostringstream o;
  o.precision(3);
  o << v;
  return o.str();
}
std::string percent(double fraction) { return std::to_string(std::lround(100 * fraction)) + " %"; }

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

json interval_json(const Interval& i) { return json::array({i.low, i.high}); }

// Failed trials by their reason (trial_failure): unreachable, ik, collision, drop, no_actuation,
// goal.
json failures_json(const EvaluationSummary& s) {
  json j = json::object();
  for (int k = 1; k < kTrialFailureKinds; ++k)
    j[trial_failure_name(static_cast<TrialFailure>(k))] = s.failures[static_cast<std::size_t>(k)];
  return j;
}

json summary_json(const EvaluationSummary& s) {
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
          {"failures", failures_json(s)}};
}

// The paper's Q3 comparison: the policy's grasp stability and actuation success minus the average
// and the oracle-best Analytical candidate's, in percentage points.
json q3_json(const EvaluationSummary& policy, const EvaluationSummary& average,
             const EvaluationSummary& oracle) {
  const auto points = [](double a, double b) { return 100.0 * (a - b); };
  return {{"stability_vs_average_points", points(policy.grasp_stability, average.grasp_stability)},
          {"actuation_vs_average_points",
           points(policy.correct_actuation, average.correct_actuation)},
          {"stability_vs_oracle_points", points(policy.grasp_stability, oracle.grasp_stability)},
          {"actuation_vs_oracle_points",
           points(policy.correct_actuation, oracle.correct_actuation)}};
}
void write_json(const std::filesystem::path& path, const json& j) {
  write_file_atomically(path, j.dump(2) + "\n");
}

const char* finger_name(std::optional<LeapFinger> f) { return f ? leap_finger_name(*f) : "none"; }

// "candidate 2 x31, candidate 0 x19" in the order's sequence, for the report's sentence.
std::string per_start_use(const PerStartChoice& choice, const std::vector<std::size_t>& order) {
  std::string out;
  for (std::size_t c : order) {
    const auto n = std::count(choice.candidate.begin(), choice.candidate.end(), c);
    if (n == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string("candidate ") + std::to_string(c) + " x" +
           std::to_string(n);
  }
  return out;
}

// A per-start grasp choice as report.json records it: the candidate of each test start, how often
// each was used, and the starts from which the arm reaches none.
json per_start_json(const PerStartChoice& choice, std::size_t n_candidates) {
  std::vector<std::size_t> used(n_candidates, 0);
  for (std::size_t c : choice.candidate) ++used.at(c);
  return {{"candidate_per_start", choice.candidate},
          {"starts_per_candidate", used},
          {"unreachable_starts", choice.unreachable_starts()},
          {"reach_checks", choice.checks}};
}

struct TaskReport {
  std::string name;
  EvaluationSummary analytic_average, analytic_oracle;
  EvaluationSummary policy;                  // the policy with its grasp (per start, or chosen)
  EvaluationSummary policy_every_candidate;  // the policy with each candidate in turn
  std::size_t chosen_candidate = 0;
  std::size_t oracle_candidate = 0;         // the best Analytical candidate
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
  // The training budget: adaptive or fixed, the planned and limit episodes, and how it ended
  // (budget_outcome_name, "fixed" for a fixed budget), with the report's sentence.
  // The policy returned: the best-validated one in the graded order (graded_better: success,
  // held (lifted, grasp stable), mean reward; update 0, the policy before training, is one of
  // them), with its
  // validation figures, and the last update trained.
  long best_validation_update = -1, last_update = 0;
  double best_validation_success = -1;
  EvaluationSummary best_validation;
  std::optional<PolicySnapshot<float>> best_policy;
  bool adaptive_budget = true;
  long planned_episodes = 0, limit_episodes = 0;
  std::string budget_outcome, budget_sentence;
  bool interrupted = false;
};

constexpr int kVideoFps = 30;
constexpr int kValidationStarts = 10;  // the policy's grasp choice: validation starts per candidate
// Dropped episodes earn a little once this many updates in a row returned exactly 0.
constexpr long kZeroUpdatesBeforeCredit = 2;

// What every stage of one task's run shares.
struct TaskRun {
  const Options& o;
  TaskSpec task;
  std::filesystem::path dir;
  int threads = 1;
  LeapHand hand;
  std::shared_ptr<const MujocoModel> model;
  json task_record;
  bool resume = false;  // false when a run file was made for another version of the task
  json report;
  TrainingLog training_log;  // training.csv
  // Held for the whole run: a second run into the same folder is refused while this one writes.
  std::optional<io::RunFolderLock> lock;
};

int training_threads(const Options& o) {
  return o.threads > 0 ? o.threads : std::max(1, default_thread_count() / g_ranks_on_this_host);
}

// The one "reuse the file if present, else compute and write it" rule of --resume: the run file
// `name` in the task's folder is read back (validated; read(path) says what it reused) when
// resuming and it exists, and computed (compute(path) writes it) otherwise; either way its JSON
// goes into the report under `key`.
template <typename Read, typename Compute>
auto reuse_or_compute(TaskRun& r, const char* name, const char* key, Read&& read,
                      Compute&& compute) {
  const auto file = r.dir / name;
  if (r.resume && std::filesystem::exists(file)) {
    auto value = read(file);
    r.report[key] = io::RunFileReader(file).root();
    return value;
  }
  auto value = compute(file);
  r.report[key] = io::RunFileReader(file).root();
  return value;
}

// 1: the goal pose T*, by the VLM or the geometric search; writes goal_file.
Pose compute_goal(TaskRun& r, const std::filesystem::path& goal_file) {
  const Options& o = r.o;
  const TaskSpec& task = r.task;
  const json& task_record = r.task_record;
  Pose T_goal;
  if (o.scorer == "vlm") {
#ifdef CODEX_DEMO_HAS_VLM
    const auto t0 = Clock::now();
    vlm::ChatOptions co = vlm::ChatOptions::from_environment();
    if (!o.vlm_url.empty()) co.base_url = o.vlm_url;
    if (!o.vlm_model.empty()) co.model = o.vlm_model;
    co.seed = static_cast<int>(o.seed % 2147483647);
    co.timeout = std::chrono::milliseconds(std::lround(1000 * o.vlm_timeout_s));
    co.cancel = &g_interrupted;  // Ctrl-C aborts the requests in flight
    vlm::ChatClient client(co);
    if (const auto why = client.unreachable(std::min(co.timeout, std::chrono::milliseconds(10000))))
      throw Error("--scorer vlm: " + *why +
                  " (start the server first, or give --vlm-url; see README.md)");
    vlm::MujocoPoseImager imager(r.model, task);
    const vlm::VlmTaskText text{task.description, task.target_name, task.p_tgt_world};
    vlm::VlmPoseScorer scorer(client, text, std::ref(imager),
                              vlm::read_prompt(o.vlm_prompts / "score_pose.txt"));
    // A pose that puts the object into the table is refused before it is rendered or sent.
    const GeometricTaskScorer geometry = make_geometric_scorer(task);
    const auto below_table = [&](const Pose& T) -> std::optional<std::string> {
      const double below = geometry.terms(T).height_m - geometry.params().min_height_m;
      if (below > 0)
        return "the object's lowest point is " + format(1000 * below) + " mm below the table";
      return std::nullopt;
    };
    scorer.set_pose_check(below_table);
    GoalSearchSettings gs;  // the paper's N = 6 rounds of K = 10
    gs.seed = o.seed;
    gs.rounds = 6;
    gs.proposals_per_round = 10;
    gs.cem_covariance_momentum = o.cem_covariance_momentum;
    const Pose anchor = goal_anchor(task, gs);
    ProgressBar bar("goal pose (VLM)    ", gs.rounds);
    const auto progress = [&](int round, int) { bar.show(round, ""); };
    SearchResult<Pose> result;
    if (o.proposer == "vlm") {
      vlm::VlmPoseProposer proposer(
          client, text, vlm::read_prompt(o.vlm_prompts / "propose_poses.txt"),
          0.5 * (task.T_world_object_start.translation() + task.p_tgt_world));
      result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
    } else if (o.proposer == "pivot") {
      auto proposer = make_pivot_goal_proposer(anchor, gs);
      result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
    } else {
      Se3GaussianProposer proposer = make_goal_proposer(anchor, gs);
      result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
    }
    if (g_interrupted)
      throw Error("interrupted during the VLM goal-pose search: nothing of it was saved (" +
                  std::to_string(result.history.size()) + " poses asked); run again to redo it");
    T_goal = result.best.candidate;
    json warnings = json::array();
    if (!result.found_valid) {
      // The anchor is the fallback; it must not put the object into the table either.
      if (const auto why = below_table(T_goal))
        throw Error("the VLM scored no pose validly and the anchor pose is unusable: " + *why);
      warnings.push_back("the VLM scored no pose validly: the goal is the anchor pose, not a "
                         "searched one");
    }
    json history = json::array();
    int failures = 0;
    for (const auto& h : result.history) {
      failures += !h.ok();
      history.push_back({{"round", h.round},
                         {"pose", pose_json(h.candidate)},
                         {"score", h.ok() ? json(h.score.value) : json(nullptr)},
                         {"failure", io::sanitize_utf8(h.score.failure)}});
    }
    const double dt = seconds_since(t0);
    bar.finish(
        (result.found_valid ? "best score " + format(result.best.score.value) : "no valid score") +
        ", " + std::to_string(failures) + " failed of " + std::to_string(result.history.size()) +
        ", " + format(dt) + " s");
    if (!result.found_valid)
      std::cerr << "codex-demo: WARNING: the VLM scored no pose validly (" << failures
                << " failures, see goal.json); the goal is the anchor pose\n";
    write_json(goal_file,
               {{"T_world_object_goal", pose_json(T_goal)},
                {"task", task_record},
                {"scorer", "vlm"},
                {"proposer", o.proposer},
                {"model", co.model},
                {"endpoint", client.endpoint()},
                {"score", result.found_valid ? json(result.best.score.value) : json(nullptr)},
                {"failures", failures},
                {"evaluations", result.history.size()},
                {"history", history},
                {"warnings", warnings},
                {"fallback_to_anchor", !result.found_valid},
                {"seconds", dt}});
#else
    throw Error("this codex-demo was built without the VLM adapter (install libcurl4-openssl-dev)");
#endif
  } else {
    const auto t0 = Clock::now();
    GoalSearchSettings gs;
    gs.seed = o.seed;
    gs.proposer = o.proposer == "pivot" ? GoalProposer::kPivot : GoalProposer::kCem;
    gs.cem_covariance_momentum = o.cem_covariance_momentum;
    ProgressBar bar("goal pose search   ", gs.rounds);
    const auto goal = search_goal_pose(task, gs, [&](int round, int) { bar.show(round, ""); });
    T_goal = goal.T_world_object_goal;
    const double dt = seconds_since(t0);
    bar.finish("score " + format(goal.terms.score) + " (anchor " + format(goal.anchor_terms.score) +
               "), " + std::to_string(goal.evaluations) + " poses, " + format(dt) + " s");
    const FunctionalCheck function = check_function(functional_success(task), T_goal);
    write_json(goal_file, {{"T_world_object_goal", pose_json(T_goal)},
                           {"task", task_record},
                           {"scorer", "geometric"},
                           {"proposer", o.proposer},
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
  }
  return T_goal;
}

// 2: grasp candidates, from --candidates or synthesised; writes cand_file.
std::vector<PrimitiveCandidate> compute_candidates(TaskRun& r, const Pose& T_goal,
                                                   const std::filesystem::path& cand_file) {
  const Options& o = r.o;
  const TaskSpec& task = r.task;
  const LeapHand& hand = r.hand;
  const json& task_record = r.task_record;
  std::vector<PrimitiveCandidate> candidates;
  if (!o.candidates_file.empty()) {
    // Candidates from elsewhere (codex-synthesize, another planner): validated like our own, each
    // must press with a finger the task allows, and those that would put the hand into the table
    // at T* are dropped, as synthesised ones are.
    const auto given = io::read_candidates_file(o.candidates_file, hand).candidates;
    json list = json::array();
    int rejected = 0;
    for (std::size_t i = 0; i < given.size(); ++i) {
      const auto& c = given[i];
      const bool allowed =
          c.actuation_finger &&
          std::find(task.actuation.allowed_fingers.begin(), task.actuation.allowed_fingers.end(),
                    *c.actuation_finger) != task.actuation.allowed_fingers.end();
      if (!allowed)
        throw Error("'" + o.candidates_file.string() + "': candidates[" + std::to_string(i) +
                    "] presses with '" + finger_name(c.actuation_finger) +
                    "', not a finger task " + task.name +
                    " allows (synthesise with the task's --p-act, --d-act and --fingers)");
      if (lowest_hand_point(hand, T_goal * c.T_object_palm, c.q) <
          GraspSettings{}.goal_table_clearance_m) {
        ++rejected;
        continue;
      }
      candidates.push_back(c);
      list.push_back(io::candidate_json(c));
    }
    if (candidates.empty())
      throw Error("'" + o.candidates_file.string() + "': every candidate would put the hand into "
                  "the table with the object at the goal pose");
    std::cerr << "  grasp candidates: " << candidates.size() << " from "
              << o.candidates_file.string() << " (" << rejected
              << " dropped: the hand would hit the table at the goal pose)\n";
    write_json(cand_file, {{"candidates", list},
                           {"task", task_record},
                           {"source", o.candidates_file.string()},
                           {"rejected_at_goal", rejected}});
  } else {
    // Synthesis for every force-closure option and the pipeline's choice among the candidates
    // (issue 21): each executed as the Analytical baseline executes it from a few screening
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
    if (o.grasp_per_start && r.model->has_arm) {
      // Screened where the arm reaches each candidate, scored by how much of the start region it
      // reaches (codex/eval/grasp_screening.hpp).
      sel.screening.reach = palm_reach_check(r.model, task);
      sel.screening.T_world_palm_home = make_sim_options(task).T_world_palm_home;
    }
    const int n_options = static_cast<int>(task.force_closure_options.size());
    std::optional<ProgressBar> bar;
    int bar_round = -1;
    const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
    const GraspSelection selection = select_grasps(
        simulator_factory(r.model, task), task, hand, primitive, T_goal, sel,
        [&](int round, int found, int) {
          if (round != bar_round) {
            if (bar) bar->finish("none held the tool in screening; synthesising again");
            bar.emplace(round == 0 ? std::string("grasp synthesis    ")
                                   : "grasp synthesis r" + std::to_string(round + 1) + " ",
                        2L * o.candidates * n_options);
            bar_round = round;
          }
          bar->show(found, "");
        });
    const double dt = seconds_since(t0);
    const SynthesisStats stats = selection.stats();
    if (bar)
      bar->finish(std::to_string(selection.grasps.size()) + " candidates from " +
                  std::to_string(stats.attempts) + " restarts in " +
                  std::to_string(selection.rounds.size()) + " round" +
                  (selection.rounds.size() == 1 ? "" : "s") + ", " + format(dt) + " s");
    if (selection.grasps.empty())
      throw Error("task " + task.name + ": no grasp candidates: " + selection.reason);
    const GraspScreening& screening = selection.screening;
    std::vector<bool> kept(selection.grasps.size(), false);
    for (std::size_t k : screening.kept) kept[k] = true;
    json screened = json::array();
    for (std::size_t i = 0; i < selection.grasps.size(); ++i) {
      const auto& g = selection.grasps[i];
      screened.push_back(
          {{"actuation_finger", finger_name(g.actuation_finger)},
           {"holds_without_actuation_finger", g.holds_without_actuation_finger},
           {"round", selection.round_of[i]},
           {"score", screening.score[i]},
           {"reach_fraction", screening.reach_fraction[i]},
           {"summary", summary_json(screening.per_candidate[i])},
           {"held", static_cast<bool>(selection.held[i])},
           {"kept", kept[i]}});
    }
    json list = json::array();
    for (std::size_t k : screening.kept) {
      const auto& g = selection.grasps[k];
      candidates.push_back(to_primitive_candidate(g));
      json c = io::candidate_json(candidates.back());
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
    json options = json::array();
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
    json rounds = json::array();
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
    std::cerr << "  grasp screening: kept " << screening.kept.size() << " of "
              << selection.grasps.size() << "; " << selection.holding << " held the tool ("
              << sel.screening.starts << " starts each)\n";
    write_json(cand_file, {{"candidates", list},
                           {"task", task_record},
                           {"restarts", stats.attempts},
                           {"feasible", stats.feasible},
                           {"rejected_at_goal", selection.rejected_at_goal()},
                           {"seconds", dt},
                           {"synthesis_solver", synthesis_solver_name(o.synthesis_solver)},
                           {"synthesis_seconds", stats.total_time_s},
                           {"force_closure_options", options},
                           {"synthesis_rounds", {{"rounds", rounds},
                                                 {"max_rounds", sel.max_rounds},
                                                 {"holding_wanted", sel.holding_wanted},
                                                 {"hold_fraction", sel.hold_fraction},
                                                 {"held", selection.holding}}},
                           {"screening", {{"starts", sel.screening.starts},
                                          {"seed", sel.screening.seed},
                                          {"drop_credit", sel.screening.drop_credit},
                                          {"reach_starts", sel.screening.reach
                                                               ? json(sel.screening.reach_starts)
                                                               : json(nullptr)},
                                          {"screened", screened}}}});
  }
  return candidates;
}

// What the mechanism asks of the hand: the force at p_act along d_act that takes it to its
// threshold, and the most each candidate's acting finger can press that way at its grasp (the
// servos' torque limit over the finger's longest lever: codex/kinematics/fingertip_force.hpp). A
// candidate whose finger cannot give the force cannot actuate, whatever the policy learns.
json mechanism_force_report(const TaskRun& r, const std::vector<PrimitiveCandidate>& candidates) {
  const TaskSpec& task = r.task;
  const double needed = mechanism_force_at_threshold(task);
  json per = json::array();
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  int short_of = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const auto& cand = candidates[c];
    if (!cand.actuation_finger) {
      per.push_back({{"candidate", c}, {"finger", nullptr}, {"limit_n", nullptr}});
      continue;
    }
    const Vector3 d_palm = cand.T_object_palm.linear().transpose() * task.actuation.d_act_object;
    const double limit = fingertip_force_limit(r.hand, cand.q, *cand.actuation_finger, d_palm,
                                               LeapHand::kJointTorqueLimitNm);
    lo = std::min(lo, limit);
    hi = std::max(hi, limit);
    short_of += limit < needed;
    per.push_back({{"candidate", c},
                   {"finger", leap_finger_name(*cand.actuation_finger)},
                   {"limit_n", std::isfinite(limit) ? json(limit) : json(nullptr)}});
  }
  std::cerr << "  mechanism: needs " << format(needed) << " N at p_act ("
            << (task.actuation_force_n ? "actuation.force_n" : "from its stiffness") << ")";
  if (hi > 0)
    std::cerr << "; the acting fingers can press " << format(lo) << "-" << format(hi)
              << " N at their grasps" << (short_of ? ", " + std::to_string(short_of) +
                                                         " candidate(s) short of it"
                                                   : std::string());
  std::cerr << "\n";
  return {{"force_n", needed},
          {"given_as", task.actuation_force_n ? "force_n" : "stiffness"},
          {"stiffness", task.mechanism.stiffness},
          {"joint_torque_limit_nm", LeapHand::kJointTorqueLimitNm},
          {"candidates_short_of_force", short_of},
          {"finger_limits", per}};
}

// 3: the Analytical baseline: every candidate from every start pose, zero residual action.
void evaluate_analytic(TaskRun& r, const GraspMoveActuatePrimitive& primitive,
                       const std::vector<PrimitiveCandidate>& candidates, const Pose& T_goal,
                       const std::vector<Pose>& starts, TaskReport& out) {
  const TaskSpec& task = r.task;
  std::vector<Trial> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& s : starts)
      trials.push_back({s, c, Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize)});
  ProgressBar bar("analytic baseline  ", static_cast<long>(trials.size()));
  const auto t0 = Clock::now();
  const auto episodes = evaluate(simulator_factory(r.model, task), task, primitive, candidates,
                                 T_goal, trials, r.threads, [&](int n) { bar.show(n, ""); });
  out.analytic_average = summarise(episodes);
  const auto per_candidate = summarise_per_candidate(episodes, candidates.size());
  out.oracle_candidate = best_candidate(per_candidate);
  out.analytic_oracle = per_candidate[out.oracle_candidate];
  out.analytic_per_candidate = per_candidate;
  for (std::size_t i = 0; i < starts.size(); ++i)
    out.oracle_trials.push_back(episodes[out.oracle_candidate * starts.size() + i].reward);
  // The baseline as a pipeline that sees the object's pose runs it: from each start the first
  // candidate in the screening's order (best first) whose palm poses the arm reaches. Its trial
  // from start i is the one already run with that candidate from start i.
  out.grasp_per_start = r.o.grasp_per_start && r.model->has_arm;
  if (out.grasp_per_start) {
    std::vector<std::size_t> order(candidates.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    out.analytic_per_start =
        choose_per_start(primitive, candidates, order, starts, T_goal,
                         make_sim_options(task).T_world_palm_home,
                         palm_reach_check(r.model, task));
    std::vector<EpisodeResult> picked;
    for (std::size_t i = 0; i < starts.size(); ++i)
      picked.push_back(episodes[out.analytic_per_start.candidate[i] * starts.size() + i]);
    out.analytic_per_start_summary = summarise(picked);
  }
  json per = json::array();
  for (const auto& s : per_candidate) per.push_back(summary_json(s));
  bar.finish("success " + percent(out.analytic_average.success) + " average, " +
             percent(out.analytic_oracle.success) + " best candidate" +
             (out.grasp_per_start
                  ? ", " + percent(out.analytic_per_start_summary.success) + " with a grasp per start"
                  : std::string()) +
             ", " + format(seconds_since(t0)) + " s");
  r.report["analytic"] = {{"average", summary_json(out.analytic_average)},
                          {"oracle", summary_json(out.analytic_oracle)},
                          {"per_candidate", per}};
  if (out.grasp_per_start) {
    r.report["analytic"]["per_start"] = summary_json(out.analytic_per_start_summary);
    r.report["analytic"]["per_start"]["choice"] =
        per_start_json(out.analytic_per_start, candidates.size());
  }
}

// 4: PPO training of the residual primitive parameters (resumed from the checkpoint on --resume);
// returns the trained policy (the best-validated one's network), or nothing when interrupted.
// The training budget as the records and the report state it.
// The policy's action for each candidate, in order, as policy.json and best_validation.json hold
// them (io::read_policy_file reads both).
json actions_json(const std::vector<Eigen::VectorXd>& actions) {
  json list = json::array();
  for (std::size_t c = 0; c < actions.size(); ++c)
    list.push_back({{"candidate", c},
                    {"action", std::vector<double>(actions[c].data(),
                                                   actions[c].data() + actions[c].size())}});
  return list;
}

// A policy as policy.json and best_validation.json hold it (io::read_policy_file reads both): its
// network, the base frame it observes starts in, and its action for each candidate from the task's
// nominal start; `extra` adds fields.
json policy_json(const PolicySnapshot<float>& policy, const std::vector<PrimitiveCandidate>& candidates,
                 const TaskSpec& task, const Pose& base, json extra) {
  const TrialPolicy act = observing_policy(policy, candidates, base);
  std::vector<Eigen::VectorXd> nominal;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    nominal.push_back(act(c, task.T_world_object_start));
  extra["actions"] = actions_json(nominal);
  extra["network"] = io::policy_network_json(policy);
  extra["robot_base"] = io::pose_json(base);
  extra["observation"] = "policy_observation: the candidate (" +
                         std::to_string(primitive_observation_size<LeapHand>) +
                         ") and the object's start pose in the robot's base frame (" +
                         std::to_string(kStartPoseObservationSize) + ")";
  return extra;
}

json budget_json(const AdaptiveBudget& b, bool adaptive) {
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

std::string budget_sentence(const AdaptiveBudget& b, bool adaptive, long episodes) {
  if (!adaptive)
    return "a fixed budget of " + std::to_string(b.settings().planned_episodes) +
           " episodes (--fixed-budget); " + std::to_string(episodes) + " trained";
  if (b.outcome() == BudgetOutcome::kRunning)  // the ranks stopped for another reason
    return "stopped at " + std::to_string(episodes) + " episodes before the budget decided (" +
           b.describe() + ")";
  return b.describe();
}

std::optional<PolicySnapshot<float>> train_policy(
    TaskRun& r, const GraspMoveActuatePrimitive& primitive,
    const std::vector<PrimitiveCandidate>& candidates, const Pose& T_goal, TaskReport& out) {
  const Options& o = r.o;
  const TaskSpec& task = r.task;
  const auto& dir = r.dir;
  const auto& model = r.model;
  const json& task_record = r.task_record;
  const bool resume = r.resume;
  // While training, this machine's cores are divided among the ranks on it (the other stages run
  // on rank 0 alone, with all of them).
  const int threads = training_threads(o);
  const bool root = g_ranks->is_root();
  PrimitiveEnvConfig ec = make_env_config(task, T_goal, threads);
  ec.T_world_robot_base = robot_base_pose(*model);
  if (o.grasp_per_start && model->has_arm)
    ec.candidate_reachable =
        reach_predicate(primitive, candidates, T_goal, make_sim_options(task).T_world_palm_home,
                        palm_reach_check(model, task));
  std::vector<MujocoSim> sims;
  for (int i = 0; i < o.envs; ++i) sims.emplace_back(model, make_sim_options(task));
  using Env = PrimitiveEnv<MujocoSim>;
  Env env(primitive, std::move(sims), candidates, ec);
  PpoConfig pc;
  pc.num_steps = 4;  // every step is one whole episode
  pc.num_minibatches = 2;
  pc.update_epochs = 8;
  pc.gamma = 0.0;
  pc.gae_lambda = 0.0;
  pc.learning_rate = 3e-4;
  pc.anneal_lr = false;
  pc.actor_hidden = pc.critic_hidden = {64, 64};
  pc.initial_log_std = -1.0;
  pc.target_kl = 0.05;
  pc.seed = o.seed;
  Ppo<float, Env> ppo(env, pc, g_ranks);
  // Dropped episodes earn a little once kZeroUpdatesBeforeCredit updates in a row returned 0
  // (every rank decides alike: the returns are every rank's).
  std::optional<CreditDropsWhenReturnsAreZero<Env>> drop_credit;
  if (o.drop_credit > 0) drop_credit.emplace(env, o.drop_credit, kZeroUpdatesBeforeCredit);
  std::optional<long> drop_credit_after_update;
  const auto credit_drops = [&](const PpoUpdateStats& stats) {
    if (!drop_credit) return;
    drop_credit->on_step(ppo, stats);
    if (drop_credit->engaged_after_update()) {
      drop_credit_after_update = drop_credit->engaged_after_update();
      if (root && *drop_credit_after_update == stats.update)
        std::cerr << "\n  training: every episode of " << kZeroUpdatesBeforeCredit
                  << " updates returned 0 (all dropped); dropped episodes now earn up to "
                  << format(o.drop_credit) << " (--drop-credit)\n";
    }
  };
  const auto checkpoint = dir / "checkpoint.bin", train_state = dir / "training.json";
  double trained_s = 0;
  // Rank 0 decides whether to resume (only it needs to see the files); every rank restores its part.
  std::uint8_t resume_training = root && resume && std::filesystem::exists(checkpoint);
  g_ranks->broadcast(&resume_training, 1);
  if (resume_training) {
    ppo.load_checkpoint(checkpoint);
    if (root && std::filesystem::exists(train_state)) {
      const auto record = io::read_training_file(train_state);
      trained_s = record.training_seconds;
      drop_credit_after_update = record.drop_credit_after_update;
    }
    if (root)
      std::cerr << "  training: resumed from " << checkpoint.string() << " at "
                << ppo.global_step() << " episodes\n";
  }
  const long batch = ppo.batch_size();  // every rank's environments
  const long planned = std::max(1L, o.budget / batch);
  // The adaptive budget (codex/rl/adaptive_budget.hpp), in whole updates: planned as a fixed run,
  // at least half of it before a plateau stops training, at most the limit while validation
  // success still rises. --fixed-budget trains the planned updates.
  const long limit = o.fixed_budget ? planned
                                    : std::max(planned, (o.budget_limit > 0 ? o.budget_limit
                                                                            : 2 * o.budget) /
                                                            batch);
  AdaptiveBudgetSettings budget_settings;
  budget_settings.planned_episodes = planned * batch;
  budget_settings.limit_episodes = limit * batch;
  budget_settings.min_episodes = (planned / 2) * batch;
  // The learning curve, one row per update (training.csv); a resumed run continues its file from
  // the checkpoint's update.
  const auto curve_file = dir / "training.csv";
  TrainingLog& curve = r.training_log;
  curve = TrainingLog{};
  if (root && resume_training && std::filesystem::exists(curve_file)) {
    curve = TrainingLog::read_csv(curve_file);
    curve.truncate_after(ppo.updates_done());
  }
  // Validation success for the curve: the deterministic policy on the validation starts (the
  // grasp choice's, never the test starts), candidates in turn, about ten times per run. Its time
  // is not counted as training time.
  const auto validation_starts = trial_start_poses(task, kValidationStarts, o.seed + 104729);
  double validation_s = 0;
  // The best-validated policy (its network: the policy observes the candidate and where the
  // object starts) in the graded order: success, then held (lifted, grasp stable), then mean reward on the
  // validation starts (graded_better), so that a run whose validations all fail keeps the policy
  // that holds the tool best, not the last. Update 0, the policy before training, is validated
  // first; a later update replaces the best only when strictly better, so ties keep the earlier
  // (the simpler) policy. Kept in best_validation.json so that a resumed run keeps it.
  const auto best_file = dir / "best_validation.json";
  const Pose base = robot_base_pose(*model);
  const auto validate = [&] {
    const auto t = Clock::now();
    const PolicySnapshot<float> policy = ppo.policy_snapshot();
    const auto trials = policy_trials(observing_policy(policy, candidates, base), validation_starts,
                                      [&](std::size_t i) { return i % candidates.size(); });
    const EvaluationSummary v = summarise(
        evaluate(simulator_factory(model, task), task, primitive, candidates, T_goal, trials,
                 threads));
    const double success = v.success;
    if (out.best_validation_update < 0 || graded_better(v, out.best_validation)) {
      out.best_validation = v;
      out.best_validation_success = success;
      out.best_validation_update = ppo.updates_done();
      out.best_policy = policy;
      write_json(best_file, policy_json(policy, candidates, task, base,
                                        {{"update", out.best_validation_update},
                                         {"validation_success", success},
                                         {"validation_held", v.held},
                                         {"validation_mean_reward", v.mean_reward},
                                         {"task", task_record}}));
    }
    validation_s += seconds_since(t);
    return success;
  };
  if (!root) {
    // Another rank: the same updates (the library's loop keeps the ranks in step and stops them
    // together); rank 0 writes the checkpoint with this rank's part, the curve and the record.
    // (rank 0 alone validates and decides when the adaptive budget ends; the ranks stop together)
    if (drop_credit) drop_credit->on_begin(ppo);
    ppo.train(limit * batch, StopWhen(g_interrupted), credit_drops,
              CheckpointEvery(checkpoint, 1));
    return std::nullopt;
  }
  {
    // The library's training loop with the callback protocol: stop on Ctrl-C (after the update in
    // flight), log the curve, checkpoint and record after every update, show progress.
    ProgressBar bar("PPO training       ", limit);
    // A resumed run replays its curve, so the budget decides as an uninterrupted run would have.
    AdaptiveBudget budget(curve, budget_settings);
    budget.replay();
    // The best validation so far: a resumed run's from its file, a new run's before training.
    if (resume_training && std::filesystem::exists(best_file)) {
      const io::RunFileReader f(best_file);
      const auto saved = io::read_policy_file(f, candidates.size());
      if (!saved.network)
        f.fail("network", "is missing: the file is from a codex that saved actions only; start "
                          "the run afresh (without --resume)");
      out.best_policy = saved.network;
      out.best_validation_update = static_cast<long>(
          f.integer(f.member(f.root(), "", "update"), "update", 0, ppo.updates_done()));
      out.best_validation_success =
          f.number(f.member(f.root(), "", "validation_success"), "validation_success");
      if (!(out.best_validation_success >= 0 && out.best_validation_success <= 1))
        f.fail("validation_success", "must be a fraction in [0, 1]");
      out.best_validation.success = out.best_validation_success;
      // A file from before the graded order holds success only: its stability and reward count
      // as the lowest, so an equally successful later validation replaces it (the old rule).
      out.best_validation.held = -std::numeric_limits<double>::infinity();
      out.best_validation.mean_reward = -std::numeric_limits<double>::infinity();
      if (f.has(f.root(), "validation_held")) {
        out.best_validation.held =
            f.number(f.member(f.root(), "", "validation_held"), "validation_held");
        if (!(out.best_validation.held >= 0 && out.best_validation.held <= 1))
          f.fail("validation_held", "must be a fraction in [0, 1]");
        out.best_validation.mean_reward = f.number(
            f.member(f.root(), "", "validation_mean_reward"), "validation_mean_reward");
      }
    } else if (ppo.updates_done() == 0) {
      validate();
    }
    double recent = curve.empty() ? 0 : curve.rows().back().mean_return;
    const auto t0 = Clock::now();
    const double trained_before = trained_s;
    // Validations during this run's training are not training time; the one before it (update 0)
    // ran before t0 and is not in seconds_since(t0) either.
    const double validation_before = validation_s;
    const auto training_seconds = [&] {
      return trained_before + seconds_since(t0) - (validation_s - validation_before);
    };
    // Rank 0's collective calls per update of this run (rollout normalisers, gradients, returns).
    CommunicationStats communication;
    long updates_this_run = 0;
    const auto communication_json = [&] {
      const double n = double(std::max(1L, updates_this_run));
      return json{{"calls", double(communication.calls) / n},
                  {"bytes", double(communication.bytes) / n},
                  {"seconds", communication.seconds / n}};
    };
    const auto write_record = [&](const Ppo<float, Env>& p) {
      write_json(train_state, {{"training_seconds", trained_s},
                               {"validation_seconds", validation_s},
                               {"training_log", curve_file.filename().string()},
                               {"task", task_record},
                               {"episodes", p.global_step()},
                               {"updates", p.updates_done()},
                               {"ranks", g_ranks->size()},
                               {"environments_per_rank", o.envs},
                               {"communication_per_update", communication_json()},
                               {"drop_credit", env.reward_params().drop_credit},
                               {"budget", budget_json(budget, !o.fixed_budget)},
                               {"drop_credit_after_update",
                                drop_credit_after_update ? json(*drop_credit_after_update)
                                                         : json(nullptr)},
                               {"last_mean_return", recent}});
    };
    if (drop_credit) drop_credit->on_begin(ppo);
    // A run resumed after its adaptive budget had already ended trains no further. A fixed budget
    // trains to its end whatever the replayed curve says (the other ranks always do: rank 0
    // stopping short of them would leave them waiting in the next update's collectives).
    const bool budget_ended = !o.fixed_budget && budget.outcome() != BudgetOutcome::kRunning;
    const long train_to = budget_ended ? ppo.global_step() : limit * batch;
    const auto adapt = [&](const PpoUpdateStats& stats) {
      return !o.fixed_budget && budget.on_step(ppo, stats);
    };
    ppo.train(train_to, StopWhen(g_interrupted), credit_drops,
              [&](const PpoUpdateStats& stats) {
                recent = stats.mean_finished_return();
                trained_s = training_seconds();
                communication += stats.communication;
                ++updates_this_run;
              },
              LogTrainingCurve(curve, curve_file, training_seconds, validate,
                               std::max(1L, planned / 10)),
              adapt, CheckpointEvery(checkpoint, 1, write_record), OnProgress([&](StepProgress p) {
                bar.show(p.done, "mean return " + format(recent) + ", " +
                                     std::to_string(ppo.global_step()) + " episodes");
              }));
    bar.finish("mean return " + format(recent) + ", " + format(trained_s) + " s");
    out.adaptive_budget = !o.fixed_budget;
    out.planned_episodes = budget_settings.planned_episodes;
    out.limit_episodes = budget_settings.limit_episodes;
    out.budget_outcome = o.fixed_budget ? "fixed" : budget_outcome_name(budget.outcome());
    out.budget_sentence = budget_sentence(budget, !o.fixed_budget, ppo.global_step());
    if (!g_interrupted) std::cerr << "  training budget: " << out.budget_sentence << "\n";
  }
  // A run resumed after its last update from a folder without the curve still gets the file.
  if (!std::filesystem::exists(curve_file)) curve.write_csv(curve_file);
  out.training_s = trained_s;
  out.training_episodes = ppo.global_step();
  out.episodes_per_s = trained_s > 0 ? out.training_episodes / trained_s : 0;
  out.training_updates = ppo.updates_done();
  out.drop_credit = env.reward_params().drop_credit;
  out.drop_credit_after_update = drop_credit_after_update;
  if (g_interrupted) {
    out.interrupted = true;
    std::cerr << "codex-demo: interrupted; the checkpoint is saved. Continue with --resume.\n";
    return std::nullopt;
  }
  out.last_update = ppo.updates_done();
  if (out.best_policy) {
    std::cerr << "  training: the policy tested is the one after update "
              << out.best_validation_update << " (validation success "
              << percent(out.best_validation_success)
              << ", the best in success, then held, then reward; the last update is "
              << out.last_update << ")\n";
    return out.best_policy;
  }
  return ppo.policy_snapshot();
}

// 5: the trained policy: its grasp choice on validation starts, saved for the robot, then tested
// from the same start poses as the baseline. Returns the test trials.
std::vector<Trial> evaluate_policy(TaskRun& r, const GraspMoveActuatePrimitive& primitive,
                                   const std::vector<PrimitiveCandidate>& candidates,
                                   const PolicySnapshot<float>& policy, const Pose& T_goal,
                                   const std::vector<Pose>& starts, TaskReport& out) {
  const Options& o = r.o;
  const TaskSpec& task = r.task;
  const auto& dir = r.dir;
  const auto& model = r.model;
  const json& task_record = r.task_record;
  const int threads = r.threads;
  json& report = r.report;
  // The policy acts on the candidate and where the object starts; deploying it means choosing a
  // grasp: the candidate whose actions do best on validation starts of their own (never the test
  // starts below).
  const Pose base = robot_base_pose(*model);
  const TrialPolicy trained = observing_policy(policy, candidates, base);
  const std::vector<Eigen::VectorXd> zeros(candidates.size(),
                                           Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize));
  CandidateChoice choice;
  TrialPolicy act = trained;
  {
    ProgressBar bar("grasp choice       ", 1);
    const auto t0 = Clock::now();
    choice = choose_candidate(simulator_factory(model, task), task, primitive, candidates, trained,
                              T_goal, kValidationStarts, o.seed + 104729, threads);
    // Never worse than the starting point: the candidates' zero actions (the Analytical execution
    // the residual starts from) on the same validation starts. When the policy's best validates
    // below the zero action's best in the graded order, the zero action is tested instead.
    const CandidateChoice zero = choose_candidate(simulator_factory(model, task), task, primitive,
                                                  candidates, fixed_actions(zeros), T_goal,
                                                  kValidationStarts, o.seed + 104729, threads);
    out.policy_validation = choice.validation[choice.chosen];
    out.zero_action_validation = zero.validation[zero.chosen];
    out.zero_action_tested = graded_better(out.zero_action_validation, out.policy_validation);
    if (out.zero_action_tested) {
      choice = zero;
      act = fixed_actions(zeros);
    }
    out.chosen_candidate = choice.chosen;
    out.policy_order = graded_order(choice.validation);  // choice.chosen first
    out.grasp_per_start = o.grasp_per_start && model->has_arm;
    if (out.grasp_per_start)
      out.policy_per_start =
          choose_per_start(primitive, candidates, out.policy_order, starts, T_goal,
                           make_sim_options(task).T_world_palm_home,
                           palm_reach_check(model, task));
    bar.finish("candidate " + std::to_string(choice.chosen) +
               (out.zero_action_tested ? " with its zero action (it validated above the policy)"
                                       : std::string()) +
               " (validation success " + percent(choice.validation[choice.chosen].success) +
               " over " + std::to_string(kValidationStarts) + " starts), " +
               format(seconds_since(t0)) + " s");
  }
  // Saved for running on the robot (codex-run-policy), with the chosen candidate.
  {
    json file = policy_json(policy, candidates, task, base,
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
      file["observation"] = "none: the zero action of each candidate (the policy validated below it)";
    }
    file["zero_action_tested"] = out.zero_action_tested;
    for (std::size_t c = 0; c < candidates.size(); ++c)
      file["actions"][c]["validation"] = summary_json(choice.validation[c]);
    write_json(dir / "policy.json", file);
  }
  // Test trials: the chosen grasp from every start, and every candidate in turn (as the
  // Analytical average does) to show what the choice is worth.
  const std::vector<Trial> trials = policy_trials(act, starts, [&](std::size_t i) {
    return out.grasp_per_start ? out.policy_per_start.candidate[i] : choice.chosen;
  });
  // (every candidate in turn: the trained policy, whichever was tested)
  const std::vector<Trial> trials_every =
      policy_trials(trained, starts, [&](std::size_t i) { return i % candidates.size(); });
  {
    ProgressBar bar("policy evaluation  ", static_cast<long>(trials.size() + trials_every.size()));
    const auto t0 = Clock::now();
    const auto episodes = evaluate(simulator_factory(model, task), task, primitive, candidates,
                                   T_goal, trials, threads, [&](int n) { bar.show(n, ""); });
    out.policy = summarise(episodes);
    for (const auto& e : episodes) out.policy_trials.push_back(e.reward);
    const auto every = evaluate(
        simulator_factory(model, task), task, primitive, candidates, T_goal, trials_every, threads,
        [&](int n) { bar.show(static_cast<long>(trials.size()) + n, ""); });
    out.policy_every_candidate = summarise(every);
    bar.finish("success " + percent(out.policy.success) + " with its chosen grasp, " +
               percent(out.policy_every_candidate.success) + " over every candidate, " +
               format(seconds_since(t0)) + " s");
  }
  report["policy"] = summary_json(out.policy);
  report["policy"]["chosen_candidate"] = choice.chosen;
  report["policy"]["candidate_order"] = out.policy_order;
  if (out.grasp_per_start)
    report["policy"]["per_start"] = per_start_json(out.policy_per_start, candidates.size());
  report["policy"]["validation_starts"] = kValidationStarts;
  report["policy"]["zero_action_tested"] = out.zero_action_tested;
  report["policy"]["validation"] = summary_json(out.policy_validation);
  report["policy"]["zero_action_validation"] = summary_json(out.zero_action_validation);
  // Beside it, what its chosen candidate's zero action did on the same test starts.
  report["policy"]["chosen_candidate_zero_action"] =
      summary_json(out.analytic_per_candidate.at(choice.chosen));
  report["policy_every_candidate"] = summary_json(out.policy_every_candidate);
  report["q3"] = q3_json(out.policy, out.analytic_average, out.analytic_oracle);
  report["training"] = {{"episodes", out.training_episodes},
                        {"seconds", out.training_s},
                        {"episodes_per_second", out.episodes_per_s},
                        {"environments", o.envs * g_ranks->size()},
                        {"ranks", g_ranks->size()},
                        {"updates", out.training_updates},
                        {"drop_credit", out.drop_credit},
                        {"drop_credit_after_update", out.drop_credit_after_update
                                                         ? json(*out.drop_credit_after_update)
                                                         : json(nullptr)},
                        {"policy_from_update", out.best_validation_update >= 0
                                                   ? json(out.best_validation_update)
                                                   : json(nullptr)},
                        {"policy_validation_success", out.best_validation_update >= 0
                                                          ? json(out.best_validation_success)
                                                          : json(nullptr)},
                        {"budget", {{"adaptive", out.adaptive_budget},
                                    {"planned_episodes", out.planned_episodes},
                                    {"limit_episodes", out.limit_episodes},
                                    {"outcome", out.budget_outcome},
                                    {"sentence", out.budget_sentence}}}};
  return trials;
}

// 6: renders of the goal, the chosen grasp and the first test trial's end, the training curves,
// and videos of test trials (a machine without EGL still gets the report). All rendering happens
// here, after training and evaluation: filming never slows either.
json render_views(TaskRun& r, const GraspMoveActuatePrimitive& primitive,
                  const std::vector<PrimitiveCandidate>& candidates, const Pose& T_goal,
                  const std::vector<Trial>& trials, const std::vector<Pose>& starts,
                  const TaskReport& out) {
  const Options& o = r.o;
  const TaskSpec& task = r.task;
  const auto& dir = r.dir;
  const auto& model = r.model;
  json renders = json::object();
  if (!o.render) return renders;
  try {
    OffscreenRenderer renderer(model->get());
    MujocoSim sim(model, make_sim_options(task));
    const Vector3 mid = 0.5 * (task.T_world_object_start.translation() + T_goal.translation()) +
                        Vector3(0, 0, 0.08);
    const CameraView view{mid, 0.75, 135, -22};
    const PrimitiveTask primitive_task = make_primitive_task(task, T_goal);
    const RewardParams reward = make_reward_params(task, T_goal);
    sim.place(T_goal, make_sim_options(task).T_world_palm_home,
              Eigen::VectorXd::Zero(LeapHand::kNumJoints));
    write_file_atomically(dir / "goal.png", renderer.render_png(sim.data(), view));
    const PrimitiveCandidate& shown = candidates[out.chosen_candidate];
    sim.place(task.T_world_object_start, task.T_world_object_start * shown.T_object_palm,
              shown.q);
    write_file_atomically(
        dir / "grasp.png",
        renderer.render_png(
            sim.data(),
            {task.T_world_object_start.translation() + Vector3(0, 0, 0.1), 0.5, 135, -22}));
    sim.reset(trials[0].T_world_object_start, trial_reset_seed(0));
    execute_primitive(sim, primitive, candidates[trials[0].candidate],
                      decode_action(trials[0].action), primitive_task, reward);
    write_file_atomically(dir / "final.png", renderer.render_png(sim.data(), view));
    renders = {{"goal", "goal.png"}, {"grasp", "grasp.png"}, {"final", "final.png"}};
    if (!r.training_log.empty()) {
      write_file_atomically(dir / "training.png", training_curves_png(renderer, r.training_log));
      renders["training_curves"] = "training.png";
    }
#ifdef CODEX_HAS_VIDEO
    // Up to --video successes and failures of each kind, the first in test order. A trial is
    // filmed by running it again from the same start and reset seed as in evaluation, which is
    // deterministic; the video's verdict is checked against the evaluation's.
    json videos = json::array();
    if (o.video > 0) {
      std::filesystem::create_directories(dir / "videos");
      struct Kind {
        const char* name;
        std::string label;
        const std::vector<RewardBreakdown>* results;
        std::function<std::size_t(std::size_t)> candidate;   // of test trial i
        std::function<Eigen::VectorXd(std::size_t)> action;  // of test trial i
        std::size_t first_index;  // of the kind's trials in their evaluate() call
      };
      const std::vector<Kind> kinds = {
          {"policy", "CoDex policy", &out.policy_trials,
           [&](std::size_t i) { return trials[i].candidate; },
           [&](std::size_t i) { return trials[i].action; }, 0},
          {"analytical_best",
           "Analytical, best candidate (" + std::to_string(out.oracle_candidate) + ")",
           &out.oracle_trials, [&](std::size_t) { return out.oracle_candidate; },
           [](std::size_t) { return Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize).eval(); },
           out.oracle_candidate * starts.size()}};
      ProgressBar bar("trial videos       ", 4L * o.video);
      long filmed = 0;
      for (const Kind& k : kinds) {
        for (const bool want_success : {true, false}) {
          int n = 0;
          for (std::size_t i = 0; i < k.results->size() && n < o.video; ++i) {
            if ((*k.results)[i].success != want_success) continue;
            ++n;
            char name[96];
            std::snprintf(name, sizeof(name), "%s_%s_trial%02zu", k.name,
                          want_success ? "success" : "failure", i);
            const std::string file = std::string("videos/") + name + ".mp4";
            sim.reset(starts[i], trial_reset_seed(k.first_index + i));
            const std::size_t c = k.candidate(i);
            const std::string label =
                std::string(k.name) == "policy"
                    ? k.label + ", candidate " + std::to_string(c) : k.label;
            const auto f = film_trial(renderer, sim, view, dir / file,
                                      label + ", test trial " + std::to_string(i), primitive,
                                      candidates[c], decode_action(k.action(i)),
                                      primitive_task, reward, kVideoFps);
            const std::string poster = std::string("videos/") + name + ".png";
            write_file_atomically(
                dir / poster, encode_png(f.last_frame, renderer.width(), renderer.height()));
            const bool same = f.episode.reward.success == want_success;
            if (!same)
              std::cerr << "codex-demo: warning: " << file
                        << " ended differently from its evaluation trial\n";
            videos.push_back({{"file", file},
                              {"poster", poster},
                              {"kind", k.name},
                              {"label", label},
                              {"trial", i},
                              {"candidate", c},
                              {"success", f.episode.reward.success},
                              {"verdict", trial_verdict(f.episode.reward)},
                              {"matches_evaluation", same},
                              {"frames", f.frames},
                              {"fps", kVideoFps}});
            bar.show(++filmed, "");
          }
        }
      }
      bar.finish(std::to_string(filmed) + " videos in " + (dir / "videos").string());
    }
    renders["videos"] = videos;
#else
    if (o.video > 0)
      std::cerr << "codex-demo: no videos: this build has no FFmpeg (install libavcodec-dev "
                   "libavformat-dev libswscale-dev and rebuild)\n";
#endif
  } catch (const Error& e) {
    std::cerr << "codex-demo: no renders: " << e.what() << "\n";
    renders["error"] = e.what();
  }
  return renders;
}

// The comparison table's rows and cells, and the Q3 and training sentences, shared by the
// Markdown and the HTML report.
const std::vector<std::string> kQ1Header = {
    "", "trials", "success", "correct movement", "correct actuation", "grasp stability",
    "reached T*", "movement only", "actuation only", "slip median / p90"};

std::vector<std::pair<std::string, const EvaluationSummary*>> q1_rows(const TaskReport& out,
                                                                      std::size_t n_candidates) {
  std::vector<std::pair<std::string, const EvaluationSummary*>> rows = {
          {"Analytical (average over " + std::to_string(n_candidates) + " candidates)",
           &out.analytic_average},
          {"Analytical (best candidate, oracle)", &out.analytic_oracle}};
  if (out.grasp_per_start)
    rows.push_back({"Analytical, a grasp per start (the first in the screening's order the arm "
                    "reaches)",
                    &out.analytic_per_start_summary});
  const std::string grasp =
      out.grasp_per_start
          ? "a grasp per start (the first the arm reaches in the grasp choice's order, led by "
            "candidate " + std::to_string(out.chosen_candidate) + ")"
          : "candidate " + std::to_string(out.chosen_candidate);
  rows.insert(rows.end(),
         {{out.zero_action_tested
               ? "CoDex policy (PPO): validated below its zero action, so the zero action was "
                 "tested, " + grasp
               : "CoDex policy (PPO), " + grasp,
           &out.policy},
          {"Analytical, the policy's chosen candidate (" + std::to_string(out.chosen_candidate) +
               "): its zero action",
           &out.analytic_per_candidate.at(out.chosen_candidate)},
          {"CoDex policy (PPO), every candidate in turn", &out.policy_every_candidate}});
  return rows;
}

std::vector<std::string> q1_cells(const std::string& what, const EvaluationSummary& s) {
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
          format(1000 * s.slip_median_m) + " / " + format(1000 * s.slip_p90_m) + " mm"};
}

const char* kCriteria =
    "Each rate with its Wilson 95 % interval. Correct movement: the task's function is achieved "
    "(d_fnc aimed at the target within tolerance, in range) when the mechanism passes its "
    "threshold; reached T*: the object ended within tolerance of the searched goal pose; grasp "
    "stability: no in-hand slip beyond 1 cm or 10 degrees after closing.";

std::string q3_sentence(const json& q3) {
  const auto pts = [&](const char* key) {
    const long v = std::lround(q3.at(key).get<double>());
    return (v >= 0 ? "+" : "") + std::to_string(v);
  };
  return "Q3 (the paper: policy +36 stability and +60 actuation over the average candidate, +12 "
         "stability over the oracle): here " +
         pts("stability_vs_average_points") + " stability and " +
         pts("actuation_vs_average_points") + " actuation points over the average candidate, " +
         pts("stability_vs_oracle_points") + " stability and " +
         pts("actuation_vs_oracle_points") + " actuation points over the oracle.";
}

std::string training_sentence(const TaskRun& r, const TaskReport& out) {
  return "Training: " + std::to_string(out.training_episodes) + " episodes in " +
         format(out.training_s) + " s (" + format(out.episodes_per_s) + " episodes/s, " +
         (g_ranks->distributed()
              ? std::to_string(g_ranks->size()) + " MPI ranks x " + std::to_string(r.o.envs) +
                    " environments, " + std::to_string(training_threads(r.o)) + " threads each"
              : std::to_string(r.o.envs) + " environments, " + std::to_string(r.threads) +
                    " threads") +
         "). Seed " + std::to_string(r.o.seed) +
         ". The grasp choice ranks the candidates by how their actions did on " +
         std::to_string(kValidationStarts) +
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
              ? " Every episode of " + std::to_string(kZeroUpdatesBeforeCredit) +
                    " updates in a row dropped the object (return 0), so from " +
                    (out.drop_credit_after_update
                         ? "after update " + std::to_string(*out.drop_credit_after_update)
                         : std::string("an update before the resume")) +
                    " on a dropped episode earned up to " + format(out.drop_credit) +
                    ", graded by how long the grasp held (--drop-credit)."
              : std::string());
}

// How the candidates were made: the force-closure options synthesised, the fingers, and what the
// screening kept (empty for given candidates or files from before the screening).
std::string grasp_sentence(const json& candidates) {
  if (!candidates.contains("screening") || !candidates.contains("force_closure_options"))
    return {};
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
                "share of " + std::to_string(screening.at("reach_starts").get<int>()) +
                    " starts it reaches)."
              : std::string(" screening starts each, drops graded).")) +
         rounds + " Pressing fingers of the kept: " +
         pressing + "." +
         (candidates.contains("synthesis_solver") &&
                  candidates.at("synthesis_solver") == "codex"
              ? " Synthesised with codex's SQP (--synthesis-solver codex)."
              : "");
}

// The robot and why test trials failed: "The hand is carried by ... Failed test trials by reason:
// CoDex policy 3 drop, 1 collision; Analytical best ...".
std::string failures_sentence(const TaskRun& r, const TaskReport& out) {
  std::string s = r.o.robot == SceneRobot::kPanda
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
  return s;
}

// The task's Markdown report.
void write_markdown_report(const TaskRun& r, const TaskReport& out, std::size_t n_candidates,
                           const json& renders) {
  const TaskSpec& task = r.task;
  const auto& dir = r.dir;
  const json& report = r.report;
  std::ostringstream md;
  md << "# codex-demo: " << task.name << "\n\n" << task.description << "\n\n";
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
  md << "\n" << failures_sentence(r, out) << "\n";
  md << "\n" << training_sentence(r, out) << "\n\n";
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
         << "): " << v.at("label").get<std::string>() << ", test trial " << v.at("trial").get<long>()
         << ", " << v.at("verdict").get<std::string>() << "\n";
  }
  md << "\nThe same report with the renders and videos side by side: report.html\n";
  write_file_atomically(dir / "report.md", md.str());
  std::cerr << "codex-demo: report in " << (dir / "report.md").string() << "\n";
}

// The task's HTML report: the same tables, with the renders, curves and videos beside them.
void write_html_report(const TaskRun& r, const TaskReport& out, std::size_t n_candidates,
                       const json& renders) {
  const json& report = r.report;
  io::HtmlReport page("codex-demo: " + r.task.name);
  page.paragraph(r.task.description);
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
  page.paragraph(failures_sentence(r, out));
  page.paragraph(training_sentence(r, out));
  if (const std::string g = grasp_sentence(r.report.at("candidates")); !g.empty()) page.paragraph(g);
  if (renders.contains("goal")) {
    page.heading("Renders");
    page.begin_gallery();
    page.image("goal.png", "goal pose T*");
    page.image("grasp.png", "the chosen grasp (candidate " +
                                std::to_string(out.chosen_candidate) + ")");
    page.image("final.png", "the end of the first test trial");
    page.end_gallery();
  }
  if (renders.contains("videos") && !renders.at("videos").empty()) {
    page.heading("Test trials");
    page.paragraph("Chapters and captions name the stage (1 pre-contact, 2 approach, 3 close, 4 "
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
  page.write(r.dir / "report.html");
}

TaskRun start_task_run(const Options& o, const std::filesystem::path& task_file) {
  TaskRun r{o, load_task(task_file), {}, 1, {}, {}, {}, o.resume, {}, {}, {}};
  const TaskSpec& task = r.task;
  r.dir = o.out / task.name;
  const auto& dir = r.dir;
  std::filesystem::create_directories(dir);
  r.lock.emplace(dir);
  // A trained policy is not replaced by accident: a fresh run over one needs --overwrite (and
  // --resume continues it). Refused before anything in the folder is written.
  if (!o.resume && !o.overwrite)
    for (const char* name : {"policy.json", "checkpoint.bin"})
      if (std::filesystem::exists(dir / name))
        throw Error("'" + (dir / name).string() + "' holds a trained policy: continue that run "
                    "with --resume, replace it with --overwrite, or write to another --out; "
                    "nothing was changed");
  r.threads = o.threads > 0 ? o.threads : default_thread_count();
  const int threads = r.threads;
  std::cerr << "codex-demo: task " << task.name << " (" << task.description << ")\n"
            << "  output in " << dir.string() << ", " << threads << " threads, seed " << o.seed
            << "\n";
  const std::string xml = scene_mjcf(r.hand, task, o.robot);
  write_file_atomically(dir / "scene.xml", xml);
  r.model = MujocoModel::from_string(xml, task.mechanism.joint_name);
  // Every run file records the task it was made for; on --resume, files made for another version
  // of the task file are not reused (the run says so and recomputes everything).
  const io::RunProvenance provenance{task.name, task.fingerprint};
  r.task_record = io::provenance_json(provenance);
  // The robot the run was made with: candidates are screened and the policy trained in its
  // scene, so a run of the other robot is not resumed.
  r.task_record["robot"] = scene_robot_name(o.robot);
  if (r.resume) {
    for (const char* name : {"goal.json", "candidates.json", "policy.json", "training.json"}) {
      if (!std::filesystem::exists(dir / name)) continue;
      try {
        const io::RunFileReader file(dir / name);
        io::check_run_provenance(file, provenance);
        const auto& t = file.root().at("task");
        const std::string robot =
            t.contains("robot") && t["robot"].is_string() ? t["robot"].get<std::string>()
                                                           : "floating";
        if (robot != scene_robot_name(o.robot))
          file.fail("task.robot", "is " + robot + ": this run was made with the other robot than "
                                  "--robot " + scene_robot_name(o.robot));
        // Synthesised candidates of the other solver are not reused (a candidates file made
        // before the option existed was NLopt's).
        if (std::string(name) == "candidates.json" && o.candidates_file.empty()) {
          const auto& root = file.root();
          const std::string solver =
              root.contains("synthesis_solver") && root["synthesis_solver"].is_string()
                  ? root["synthesis_solver"].get<std::string>()
                  : std::string("nlopt");
          if (root.contains("restarts") && solver != synthesis_solver_name(o.synthesis_solver))
            file.fail("synthesis_solver", "is " + solver + ": these candidates were synthesised "
                                          "with another solver than --synthesis-solver " +
                                          synthesis_solver_name(o.synthesis_solver));
        }
      } catch (const Error& e) {
        std::cerr << "codex-demo: not resuming: " << e.what()
                  << "\n  the goal pose, the candidates and the policy are recomputed\n";
        r.resume = false;
        break;
      }
    }
  }
  r.report = {{"task", task.name},
              {"task_fingerprint", task.fingerprint},
              {"description", task.description},
              {"task_file", task_file.string()},
              {"seed", o.seed},
              {"robot", scene_robot_name(o.robot)},
              {"synthesis_solver", synthesis_solver_name(o.synthesis_solver)},
              {"threads", threads}};
  return r;
}

// Under MPI: what the other ranks need to train with rank 0 (the task file and rank 0's goal and
// candidates files, as read back); an empty plan tells them the run is over.
void send_training_plan(const std::filesystem::path& task_file, const TaskRun& r) {
  if (!g_ranks->distributed()) return;
  std::string plan = json{{"task_file", task_file.string()},
                          {"goal", r.report.at("goal")},
                          {"candidates", r.report.at("candidates")}}
                         .dump();
  g_ranks->broadcast_idle(plan);
}
void send_end_of_run() {
  if (!g_ranks->distributed()) return;
  std::string none;
  g_ranks->broadcast_idle(none);
}

// Ranks other than 0: train each task rank 0 announces, until it says the run is over. Nothing is
// written (rank 0 writes the checkpoint with every rank's part); the task file must be readable
// here too (the same path on every machine).
int run_training_worker(const Options& o) {
  for (;;) {
    std::string plan;
    g_ranks->broadcast_idle(plan);  // while rank 0 searches, synthesises and evaluates
    if (plan.empty()) return 0;
    const json p = json::parse(plan);
    const std::filesystem::path task_file = p.at("task_file").get<std::string>();
    TaskRun r{o, load_task(task_file), {}, 1, {}, {}, {}, o.resume, {}, {}, {}};
    r.dir = o.out / r.task.name;
    r.model = MujocoModel::from_string(scene_mjcf(r.hand, r.task, o.robot),
                                       r.task.mechanism.joint_name);
    const Pose T_goal =
        io::read_goal_file(io::RunFileReader("goal.json (from rank 0)", p.at("goal").dump()))
            .T_world_object_goal;
    const GraspMoveActuatePrimitive primitive = make_primitive(r.hand, r.task);
    const auto candidates = with_squeeze(
        r.task, primitive,
        io::read_candidates_file(
            io::RunFileReader("candidates.json (from rank 0)", p.at("candidates").dump()), r.hand)
            .candidates,
        SqueezeOptions{});
    TaskReport out;
    train_policy(r, primitive, candidates, T_goal, out);
    if (g_interrupted) return 130;
  }
}

TaskReport run_task(const Options& o, const std::filesystem::path& task_file) {
  TaskRun r = start_task_run(o, task_file);
  const Pose T_goal = reuse_or_compute(
      r, "goal.json", "goal",
      [](const std::filesystem::path& f) {
        const Pose T = io::read_goal_file(f).T_world_object_goal;
        std::cerr << "  goal pose: reused from " << f.string() << "\n";
        return T;
      },
      [&](const std::filesystem::path& f) { return compute_goal(r, f); });
  const GraspMoveActuatePrimitive primitive = make_primitive(r.hand, r.task);
  // The candidates as the Analytical baseline executes them: squeezed past the synthesised
  // contacts (DexGraspNet's scheme, squeeze.hpp); the policy's residual acts on top.
  const SqueezeOptions squeeze;
  const auto candidates = with_squeeze(r.task, primitive, reuse_or_compute(
      r, "candidates.json", "candidates",
      [&](const std::filesystem::path& f) {
        auto c = io::read_candidates_file(f, r.hand).candidates;
        std::cerr << "  grasp candidates: " << c.size() << " reused from " << f.string() << "\n";
        return c;
      },
      [&](const std::filesystem::path& f) { return compute_candidates(r, T_goal, f); }), squeeze);
  const auto starts = trial_start_poses(r.task, o.trials, o.seed + 7919);
  TaskReport out;
  out.name = r.task.name;
  r.report["mechanism"] = mechanism_force_report(r, candidates);
  evaluate_analytic(r, primitive, candidates, T_goal, starts, out);
  send_training_plan(task_file, r);
  const auto policy = train_policy(r, primitive, candidates, T_goal, out);
  if (!policy) return out;
  const auto trials = evaluate_policy(r, primitive, candidates, *policy, T_goal, starts, out);
  const json renders =
      render_views(r, primitive, candidates, T_goal, trials, starts, out);
  r.report["renders"] = renders;
  write_json(r.dir / "report.json", r.report);
  write_markdown_report(r, out, candidates.size(), renders);
  write_html_report(r, out, candidates.size(), renders);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef CODEX_HAS_MPI
  // MPI only when started by mpirun (a plain run never touches it).
  MpiSession mpi(argc, argv);
  const std::unique_ptr<Communicator> ranks = mpi.communicator();
  g_ranks_on_this_host = MpiSession::ranks_on_this_host();
#else
  const auto ranks = std::make_unique<SingleProcess>();
#endif
  g_ranks = ranks.get();
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    const auto integer = [&](long long lo, long long hi) {
      const std::string v = value();
      try {
        return io::parse_integer_argument(a, v, lo, hi);
      } catch (const Error& e) {
        usage(e.what());
      }
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--task")
      o.task = value();
    else if (a == "--all")
      o.all = true;
    else if (a == "--budget")
      o.budget = static_cast<long>(integer(1, 1LL << 40));
    else if (a == "--budget-limit")
      o.budget_limit = static_cast<long>(integer(1, 1LL << 40));
    else if (a == "--fixed-budget")
      o.fixed_budget = true;
    else if (a == "--one-grasp")
      o.grasp_per_start = false;
    else if (a == "--trials")
      o.trials = static_cast<int>(integer(1, 1 << 20));
    else if (a == "--seed")
      o.seed = static_cast<std::uint64_t>(integer(0, std::numeric_limits<long long>::max()));
    else if (a == "--threads")
      o.threads = static_cast<int>(integer(1, 1024));
    else if (a == "--envs")
      o.envs = static_cast<int>(integer(1, 1 << 16));
    else if (a == "--candidates") {
      // A count of candidates to synthesise, or a file of candidates (codex-synthesize's output).
      const std::string v = value();
      if (!v.empty() && v.find_first_not_of("+0123456789") == std::string::npos) {
        try {
          o.candidates = static_cast<int>(io::parse_integer_argument(a, v, 1, 1000));
        } catch (const Error& e) {
          usage(e.what());
        }
      } else {
        if (!std::filesystem::is_regular_file(v))
          usage("--candidates '" + v + "' is neither a count nor a candidates file");
        o.candidates_file = v;
      }
    }
    else if (a == "--out")
      o.out = value();
    else if (a == "--tasks-dir")
      o.tasks_dir = value();
    else if (a == "--robot") {
      const std::string v = value();
      if (v == "panda")
        o.robot = SceneRobot::kPanda;
      else if (v == "floating")
        o.robot = SceneRobot::kFloatingHand;
      else
        usage("--robot must be floating or panda (got '" + v + "')");
    }
    else if (a == "--synthesis-solver") {
      try {
        o.synthesis_solver = parse_synthesis_solver(value());
      } catch (const Error& e) {
        usage(e.what());
      }
    }
    else if (a == "--resume")
      o.resume = true;
    else if (a == "--overwrite")
      o.overwrite = true;
    else if (a == "--no-render")
      o.render = false;
    else if (a == "--video")
      o.video = static_cast<int>(integer(0, 50));
    else if (a == "--scorer")
      o.scorer = value();
    else if (a == "--proposer")
      o.proposer = value();
    else if (a == "--vlm-url")
      o.vlm_url = value();
    else if (a == "--vlm-model")
      o.vlm_model = value();
    else if (a == "--vlm-timeout") {
      try {
        o.vlm_timeout_s = io::parse_number_argument(a, value(), 0.1, 3600);
      } catch (const Error& e) {
        usage(e.what());
      }
    } else if (a == "--drop-credit") {
      try {
        o.drop_credit = io::parse_number_argument(a, value(), 0.0, RewardParams{}.bonus_grasped);
      } catch (const Error& e) {
        usage(e.what());
      }
    } else if (a == "--cem-covariance-momentum") {
      try {
        o.cem_covariance_momentum = io::parse_number_argument(a, value(), 0.0, 1.0);
      } catch (const Error& e) {
        usage(e.what());
      }
    } else if (a == "--vlm-prompts")
      o.vlm_prompts = value();
    else
      usage("unknown argument '" + a + "'");
  }
  if (o.all == !o.task.empty()) usage("give exactly one of --task and --all");
  if (o.budget_limit > 0 && o.budget_limit < o.budget)
    usage("--budget-limit " + std::to_string(o.budget_limit) + " is below --budget " +
          std::to_string(o.budget) + ": the limit is the most training may take");
  if (o.budget_limit > 0 && o.fixed_budget)
    usage("--budget-limit has no effect with --fixed-budget: give one of them");
  if (o.scorer != "geometric" && o.scorer != "vlm") usage("--scorer must be geometric or vlm");
  if (o.proposer != "cem" && o.proposer != "vlm" && o.proposer != "pivot")
    usage("--proposer must be cem, pivot or vlm");
  if (o.proposer == "vlm" && o.scorer != "vlm") usage("--proposer vlm needs --scorer vlm");
  std::signal(SIGINT, on_sigint);
  if (!g_ranks->is_root()) {
    try {
      return run_training_worker(o);
    } catch (const std::exception& e) {
      std::cerr << "codex-demo (rank " << g_ranks->rank() << "): " << e.what() << "\n";
#ifdef CODEX_HAS_MPI
      mpi.abort(1);  // rank 0 would wait for this rank forever
#endif
      return 1;
    }
  }
  try {
    std::vector<std::filesystem::path> files;
    if (o.all) {
      for (const auto& e : std::filesystem::directory_iterator(o.tasks_dir))
        if (e.path().extension() == ".json") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) throw Error("no task files in '" + o.tasks_dir.string() + "'");
    } else {
      files.push_back(resolve_task(o.task, o.tasks_dir));
    }
    std::vector<TaskReport> reports;
    for (const auto& f : files) {
      reports.push_back(run_task(o, f));
      if (g_interrupted) {
        send_end_of_run();
        return 130;
      }
    }
    send_end_of_run();
    if (o.all) {
      std::ostringstream md;
      json rows = json::array();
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
           << format(r.training_s) << " |\n";
        rows.push_back({{"task", r.name},
                        {"analytic_average", summary_json(r.analytic_average)},
                        {"analytic_oracle", summary_json(r.analytic_oracle)},
                        {"policy", summary_json(r.policy)},
                        {"chosen_candidate", r.chosen_candidate},
                        {"policy_every_candidate", summary_json(r.policy_every_candidate)},
                        {"training_episodes", r.training_episodes},
                        {"training_seconds", r.training_s}});
      }
      std::filesystem::create_directories(o.out);
      write_file_atomically(o.out / "summary.md", md.str());
      write_json(o.out / "summary.json", rows);
      // The same table as HTML, each task linking its own report.
      io::HtmlReport page("codex-demo: every task");
      std::vector<std::vector<io::HtmlReport::Cell>> cells;
      for (const auto& r : reports)
        cells.push_back({io::HtmlReport::Cell(r.name, r.name + "/report.html"),
                         percent(r.analytic_average.success), percent(r.analytic_oracle.success),
                         percent(r.policy.success), percent(r.policy.correct_movement),
                         percent(r.policy.correct_actuation), percent(r.policy.grasp_stability),
                         percent(r.policy_every_candidate.success),
                         std::to_string(r.training_episodes), format(r.training_s)});
      page.table({"task", "Analytical avg success", "Analytical best", "CoDex policy success",
                  "movement", "actuation", "grasp stability", "policy, every candidate",
                  "training episodes", "training s"},
                 cells);
      page.link("summary.md", "summary.md");
      page.link("summary.json", "summary.json");
      page.write(o.out / "summary.html");
      std::cout << md.str();
      std::cerr << "codex-demo: summary in " << (o.out / "summary.md").string() << "\n";
    } else {
      std::cout << (o.out / reports[0].name / "report.md").string() << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "codex-demo: " << e.what() << "\n";
#ifdef CODEX_HAS_MPI
    if (g_ranks->distributed()) mpi.abort(1);  // the other ranks would wait for rank 0 forever
#endif
    return 1;
  }
  return 0;
}
