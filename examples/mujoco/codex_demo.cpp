// codex-demo: the whole CoDex pipeline on a task in MuJoCo.
//
//   goal pose T* (cross-entropy search, geometric scorer) -> functional grasp candidates ->
//   "Analytical" baseline (each candidate with a zero residual action) -> PPO training of the
//   grasp-move-actuate primitive in parallel environments, from the candidates -> evaluation of the
//   trained policy over randomised start poses -> report (Markdown, JSON, PNG renders).
//
// codex-demo --help lists the options. The stages are the library's (codex/run/); this program
// parses the command line, shows progress and writes the report.
//
// Everything a task produces goes to DIR/<task>/ (default DIR = codex-demo-out), each file written
// atomically. Training checkpoints after every PPO update; Ctrl-C stops after the current update
// with the checkpoint saved, and --resume continues from it (and reuses the goal pose and the
// candidates found before), so an interrupted or crashed run loses at most one update.
//
// Under MPI (mpirun -np K codex-demo ...; built when MPI is found) one policy trains with K x
// --envs environments: rank 0 runs the whole pipeline and writes every file; the other ranks
// receive the goal pose and the candidates from it, run their own environments and join every PPO
// update (codex/rl/ppo.hpp averages the gradients); training.json records the ranks. --threads
// defaults while training to the machine's cores divided among the ranks on it.
#include "pipeline.hpp"
#include "run_renders.hpp"
#include "source_commit.hpp"
#ifdef CODEX_DEMO_HAS_VLM
#include "vlm_goal_stage.hpp"
#endif

#include <codex/distributed/communicator.hpp>
#ifdef CODEX_HAS_MPI
#include <codex/distributed/mpi_communicator.hpp>
#endif
#include <codex/io/arguments.hpp>
#include <codex/io/command_line.hpp>
#include <codex/run/analytic_stage.hpp>
#include <codex/run/candidate_stage.hpp>
#include <codex/run/goal_stage.hpp>
#include <codex/run/mechanism_force.hpp>
#include <codex/run/policy_stage.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/run_folder_lock.hpp>
#include <codex/run/run_observer.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/run/training_plan.hpp>
#include <codex/run/training_stage.hpp>

#include <atomic>
#include <csignal>
#include <iostream>

namespace {

using namespace codex;
using namespace codex::mujoco;
using json = nlohmann::json;
using namespace codex::run;  // the run layer: run files, records, reports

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
    "  --task NAME|FILE  a task of --tasks-dir by name, or a task file; --all runs every task "
    "there\n"
    "  --budget N        planned training episodes (default 6000); training stops earlier when\n"
    "                    validation success has plateaued (not before N/2) and goes on while it\n"
    "                    still rises, up to --budget-limit (codex/rl/adaptive_budget.hpp)\n"
    "  --budget-limit N  the most episodes training may take (default 2 x --budget)\n"
    "  --fixed-budget    train exactly --budget episodes       --trials N  test starts (50)\n"
    "  --one-grasp       the policy's chosen grasp from every start, and a screening blind to\n"
    "                    reach (default with the arm: from each start the first candidate, in\n"
    "                    the grasp choice's order, whose pre-grasp with the approach from it,\n"
    "                    and palm at the goal, the arm reaches; training draws among the\n"
    "                    candidates the arm reaches\n"
    "                    from each episode's start; the screening scores a candidate by the\n"
    "                    share of the start region it reaches)\n"
    "  --seed S          seed (1)  --threads T  threads (all cores)  --envs N  environments (16)\n"
    "  --candidates N|FILE  grasp candidates to synthesise (5), or a file of them (for example\n"
    "                    codex-synthesize's output for the task's object and actuator)\n"
    "  --out DIR         output folder (codex-demo-out)\n"
    "  --robot R         what carries the hand: panda (default: the LEAP hand on a Franka Panda,\n"
    "                    the arm's IK, motion limits and joint impedance as on the real robot;\n"
    "                    unreachable targets, IK failures and arm-table collisions fail the "
    "trial,\n"
    "                    with the reason in the report) or floating (a floating palm: no reach,\n"
    "                    joint limits or arm collisions)\n"
    "  --synthesis-solver S  grasp synthesis's local solver: nlopt (NLopt's SLSQP, default) or\n"
    "                    codex (codex's SQP with step regularisation on l* smoothed by 3e-3,\n"
    "                    about 4x faster per candidate; benchmarks/README.md)\n"
    "  --resume          reuse the goal, candidates and checkpoint of DIR/<task>/ when they were\n"
    "                    made by one run, for this version of the task file, robot and seed;\n"
    "                    otherwise they are recomputed, which over a trained policy needs\n"
    "                    --overwrite (refused, and nothing changed, without it)\n"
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
    "                    [0, 1] (default 0.5; 0 refits it from the elites alone)\n"
    "  --scorer vlm      goal poses scored by a vision-language model (see README.md)\n"
    "  --vlm-timeout S   seconds per VLM request attempt (default 60; 3 attempts)\n"
    "\n"
    "Under MPI (mpirun -np K codex-demo ...) one policy trains with K x --envs environments; rank "
    "0\n"
    "writes everything, --budget counts every rank's episodes, and --threads defaults while\n"
    "training to this machine's cores divided among its ranks.\n";

[[noreturn]] void usage(const std::string& message) {
  io::exit_with_usage("codex-demo", message, kUsage);
}

struct Options {
  run::TaskRunSettings run;  // the method's and the run's settings (seed, budget, ...)
  std::string task;
  bool all = false, resume = false, render = true;
  bool overwrite = false;  // --overwrite: a fresh run may replace a trained one
  int threads = 0;         // 0: every core
  int video = 1;           // successful and failed trials filmed per kind (policy, best Analytical)
  std::filesystem::path out = "codex-demo-out", tasks_dir = CODEX_MUJOCO_TASKS_DIR;
  std::string scorer = "geometric", proposer = "cem", vlm_url, vlm_model;
  double vlm_timeout_s = 60;  // per request attempt
  SceneRobot robot = SceneRobot::kPanda;
#ifdef CODEX_DEMO_HAS_VLM
  std::filesystem::path vlm_prompts = CODEX_VLM_PROMPTS_DIR;
#else
  std::filesystem::path vlm_prompts;
#endif
};

run::ProgressBarObserver g_display("codex-demo");

// One task's run in MuJoCo: the library's TaskRun (over the task's functional part) with the
// MuJoCo task and model it was made from.
struct TaskRun : run::TaskRun<MujocoSim, LeapHand> {
  TaskRun(const Options& options, TaskSpec task_spec) : o(options), spec(std::move(task_spec)) {
    settings = o.run;
    task = spec;
    resume = o.resume;
    ranks = g_ranks;
    interrupted = &g_interrupted;
    observer = &g_display;
    training_threads =
        o.threads > 0 ? o.threads : std::max(1, default_thread_count() / g_ranks_on_this_host);
  }
  // The scene's model, and the stages' simulation of it.
  void set_model(std::shared_ptr<const MujocoModel> m) {
    model = std::move(m);
    simulation = task_simulation(model, spec);
  }
  const Options& o;
  TaskSpec spec;  // the MuJoCo task (task is its functional part)
  std::shared_ptr<const MujocoModel> model;
};

// 1 (with --scorer vlm): the goal pose T* by VLM-CEM (examples/vlm/vlm_goal_stage.hpp).
Pose vlm_goal(TaskRun& r, const std::filesystem::path& goal_file) {
#ifdef CODEX_DEMO_HAS_VLM
  vlm::VlmGoalSettings s;
  s.url = r.o.vlm_url;
  s.model = r.o.vlm_model;
  s.timeout_s = r.o.vlm_timeout_s;
  s.prompts = r.o.vlm_prompts;
  s.proposer = r.o.proposer;
  s.seed = r.o.run.seed;
  s.cem_covariance_momentum = r.o.run.cem_covariance_momentum;
  s.cancel = &g_interrupted;  // Ctrl-C aborts the requests in flight
  return vlm::run_vlm_goal_stage(r.model, r.spec, r.task_record, s, goal_file, r.observe());
#else
  (void)r;
  (void)goal_file;
  throw Error("this codex-demo was built without the VLM adapter (install libcurl4-openssl-dev)");
#endif
}

TaskRun start_task_run(const Options& o, const std::filesystem::path& task_file) {
  TaskRun r(o, load_task(task_file));
  const TaskSpec& task = r.spec;
  r.dir = o.out / task.name;
  run::open_run_folder(r, o.overwrite);
  r.threads = o.threads > 0 ? o.threads : default_thread_count();
  r.settings.code_commit = describe(source_commit());
  std::cerr << "codex-demo: task " << task.name << " (" << task.description << ")\n"
            << "  output in " << r.dir.string() << ", " << r.threads << " threads, seed "
            << o.run.seed << ", code " << r.settings.code_commit << "\n";
  // Before anything is written: a resume that cannot continue over a trained policy stops here.
  run::record_run_identity(r, task_file, scene_robot_name(o.robot));
  const std::string xml = scene_mjcf(r.hand, task, o.robot);
  write_file_atomically(r.dir / "scene.xml", xml);
  r.set_model(MujocoModel::from_string(xml, task.mechanism.joint_name));
  return r;
}

// Ranks other than 0: train each task rank 0 announces (codex/run/training_plan.hpp), until it
// says the run is over. Nothing is written (rank 0 writes the checkpoint with every rank's part).
int run_training_worker(const Options& o) {
  const LeapHand hand;
  while (const auto plan = run::receive_training_plan(*g_ranks, hand)) {
    TaskRun r(o, load_task(plan->task_file));
    r.dir = o.out / r.spec.name;
    r.set_model(
        MujocoModel::from_string(scene_mjcf(r.hand, r.spec, o.robot), r.spec.mechanism.joint_name));
    const GraspMoveActuatePrimitive primitive = make_primitive(r.hand, r.task);
    const auto candidates = with_squeeze(r.task, primitive, plan->candidates, SqueezeOptions{});
    TaskReport out;
    run_training_stage(r, primitive, candidates, plan->T_world_object_goal, out);
    if (g_interrupted) return 130;
  }
  return 0;
}

TaskReport run_task(const Options& o, const std::filesystem::path& task_file) {
  TaskRun r = start_task_run(o, task_file);
  const Pose T_goal = reuse_or_compute(
      r, "goal.json", "goal",
      [](const std::filesystem::path& f) {
        const Pose T = run::read_goal_file(f).T_world_object_goal;
        std::cerr << "  goal pose: reused from " << f.string() << "\n";
        return T;
      },
      [&](const std::filesystem::path& f) {
        return o.scorer == "vlm" ? vlm_goal(r, f) : run_goal_stage(r, f);
      });
  const GraspMoveActuatePrimitive primitive = make_primitive(r.hand, r.task);
  // The candidates as the Analytical baseline executes them: squeezed past the synthesised
  // contacts (DexGraspNet's scheme, squeeze.hpp); the policy's residual acts on top.
  const SqueezeOptions squeeze;
  const auto candidates = with_squeeze(
      r.task, primitive,
      reuse_or_compute(
          r, "candidates.json", "candidates",
          [&](const std::filesystem::path& f) {
            auto c = run::read_candidates_file(f, r.hand).candidates;
            std::cerr << "  grasp candidates: " << c.size() << " reused from " << f.string()
                      << "\n";
            return c;
          },
          [&](const std::filesystem::path& f) { return run_candidate_stage(r, T_goal, f); }),
      squeeze);
  const auto starts = trial_start_poses(r.task, o.run.trials, o.run.seed + kTestStartSeedOffset);
  TaskReport out;
  out.name = r.task.name;
  r.report["mechanism"] =
      mechanism_force_record(r.hand, candidates, r.spec.actuation.d_act_object,
                             {mechanism_force_at_threshold(r.spec),
                              r.spec.actuation_force_n.has_value(), r.spec.mechanism.stiffness});
  std::cerr << "  mechanism: " << mechanism_force_summary(r.report["mechanism"]) << "\n";
  run_analytic_stage(r, primitive, candidates, T_goal, starts, out);
  run::send_training_plan(*g_ranks, task_file, r.report);
  const auto policy = run_training_stage(r, primitive, candidates, T_goal, out);
  if (!policy) return out;
  const auto trials = run_policy_stage(r, primitive, candidates, *policy, T_goal, starts, out);
  const json renders = o.render
                           ? render_run({r.spec, r.model, r.dir, primitive, candidates, T_goal,
                                         trials, starts, out, r.training_log, o.video, g_display})
                           : json::object();
  r.report["renders"] = renders;
  write_json_file(r.dir / "report.json", r.report);
  const ReportSetup setup = report_setup(r);
  write_markdown_report(setup, out, r.report, candidates.size(), renders);
  std::cerr << "codex-demo: report in " << (r.dir / "report.md").string() << "\n";
  write_html_report(setup, out, r.report, candidates.size(), renders);
  return out;
}

// The command line, checked: a bad argument exits 2 with the usage; --help prints it and exits 0.
Options parse_options(int argc, char** argv) {
  Options o;
  bool one_grasp = false;
  std::string robot = "panda", candidates;
  io::CommandLine cli;
  cli.text("--task", o.task)
      .flag("--all", o.all)
      .integer("--budget", o.run.budget, 1, 1LL << 40)
      .integer("--budget-limit", o.run.budget_limit, 1, 1LL << 40)
      .flag("--fixed-budget", o.run.fixed_budget)
      .flag("--one-grasp", one_grasp)
      .integer("--trials", o.run.trials, 1, 1 << 20)
      .integer("--seed", o.run.seed, 0, std::numeric_limits<long long>::max())
      .integer("--threads", o.threads, 1, 1024)
      .integer("--envs", o.run.environments, 1, 1 << 16)
      .text("--candidates", candidates)
      .path("--out", o.out)
      .path("--tasks-dir", o.tasks_dir)
      .choice("--robot", robot, {"panda", "floating"})
      .custom("--synthesis-solver",
              [&](const std::string& v) { o.run.synthesis_solver = parse_synthesis_solver(v); })
      .flag("--resume", o.resume)
      .flag("--overwrite", o.overwrite)
      .flag("--no-render", o.render, false)
      .integer("--video", o.video, 0, 50)
      .choice("--scorer", o.scorer, {"geometric", "vlm"})
      .choice("--proposer", o.proposer, {"cem", "pivot", "vlm"})
      .text("--vlm-url", o.vlm_url)
      .text("--vlm-model", o.vlm_model)
      .number("--vlm-timeout", o.vlm_timeout_s, 0.1, 3600)
      .number("--drop-credit", o.run.drop_credit, 0.0, RewardParams{}.bonus_grasped)
      .number("--cem-covariance-momentum", o.run.cem_covariance_momentum, 0.0, 1.0)
      .path("--vlm-prompts", o.vlm_prompts);
  io::parse_or_exit(cli, argc, argv, "codex-demo", kUsage);
  if (one_grasp) o.run.grasp_per_start = false;
  o.robot = robot == "floating" ? SceneRobot::kFloatingHand : SceneRobot::kPanda;
  // --candidates: a count of candidates to synthesise, or a file of them (codex-synthesize's).
  if (!candidates.empty() && candidates.find_first_not_of("+0123456789") == std::string::npos) {
    try {
      o.run.candidates =
          static_cast<int>(io::parse_integer_argument("--candidates", candidates, 1, 1000));
    } catch (const Error& e) {
      usage(e.what());
    }
  } else if (cli.given("--candidates")) {
    if (!std::filesystem::is_regular_file(candidates))
      usage("--candidates '" + candidates + "' is neither a count nor a candidates file");
    o.run.candidates_file = candidates;
  }
  if (o.all == !o.task.empty()) usage("give exactly one of --task and --all");
  if (o.run.budget_limit > 0 && o.run.budget_limit < o.run.budget)
    usage("--budget-limit " + std::to_string(o.run.budget_limit) + " is below --budget " +
          std::to_string(o.run.budget) + ": the limit is the most training may take");
  if (o.run.budget_limit > 0 && o.run.fixed_budget)
    usage("--budget-limit has no effect with --fixed-budget: give one of them");
  if (o.proposer == "vlm" && o.scorer != "vlm") usage("--proposer vlm needs --scorer vlm");
  o.run.goal_proposer = o.proposer == "pivot" ? GoalProposer::kPivot : GoalProposer::kCem;
  return o;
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
  const Options o = parse_options(argc, argv);
  std::signal(SIGINT, on_sigint);
  if (!g_ranks->is_root()) {
    try {
      return run_training_worker(o);
    } catch (const std::exception& e) {
      std::cerr << "codex-demo (rank " << g_ranks->rank() << "): " << message_for_program(e)
                << "\n";
#ifdef CODEX_HAS_MPI
      mpi.abort(1);  // rank 0 would wait for this rank forever
#endif
      return 1;
    }
  }
  try {
    const std::vector<std::filesystem::path> files =
        o.all ? task_files_in(o.tasks_dir)
              : std::vector<std::filesystem::path>{resolve_task(o.task, o.tasks_dir)};
    std::vector<TaskReport> reports;
    for (const auto& f : files) {
      reports.push_back(run_task(o, f));
      if (g_interrupted) {
        run::send_end_of_run(*g_ranks);
        return 130;
      }
    }
    run::send_end_of_run(*g_ranks);
    if (o.all) {
      std::cout << run::write_task_summary(o.out, reports);
      std::cerr << "codex-demo: summary in " << (o.out / "summary.md").string() << "\n";
    } else {
      std::cout << (o.out / reports[0].name / "report.md").string() << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "codex-demo: " << message_for_program(e) << "\n";
#ifdef CODEX_HAS_MPI
    if (g_ranks->distributed()) mpi.abort(1);  // the other ranks would wait for rank 0 forever
#endif
    return 1;
  }
  return 0;
}
