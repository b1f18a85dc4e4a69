// Stage 4 of a task run: PPO training of the primitive's residual parameters from the candidates
// (PrimitiveEnv over the run's simulators and the PPO core), in the library's training loop with
// its callbacks: stop on the run's interrupt flag after the update in flight, the learning curve
// (training.csv) with validations about ten times per run, a checkpoint and training.json after
// every update, the adaptive budget (rl/adaptive_budget.hpp) and the drop credit
// (env/learning_signal.hpp).
//
// The policy returned is the best-validated one in the graded order (graded_better: success, then
// held, then mean reward, on validation starts drawn apart from the test starts); update 0, the
// policy before training, is validated first, and a later update replaces the best only when
// strictly better, so ties keep the earlier (the simpler) policy. best_validation.json keeps it
// across a resume. A resumed run (TaskRun::resume with checkpoint.bin present) continues the
// checkpoint, its curve and its budget as an uninterrupted run would have.
//
// Under several ranks (TaskRun::ranks) every rank runs this with its own environments and joins
// every update; rank 0 alone validates, decides the budget and writes the files (the checkpoint
// with every rank's part). Returns nothing when interrupted, or on ranks other than 0.
#pragma once

#include <codex/env/learning_signal.hpp>
#include <codex/env/primitive_env.hpp>
#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/rl/adaptive_budget.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/rl/training_log.hpp>
#include <codex/run/report_records.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/seed_offsets.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

namespace codex::run {

template <typename Sim, typename Hand>
std::optional<PolicySnapshot<float>> run_training_stage(
    TaskRun<Sim, Hand>& r, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    const std::vector<BasicPrimitiveCandidate<Hand>>& candidates, const Pose& T_goal,
    TaskReport& out) {
  using Clock = std::chrono::steady_clock;
  const TaskRunSettings& o = r.settings;
  const auto& task = r.task;
  const auto& dir = r.dir;
  const Json& task_record = r.task_record;
  const bool resume = r.resume;
  RunObserver& observe = r.observe();
  SingleProcess alone;
  Communicator& ranks = r.ranks ? *r.ranks : alone;
  static const std::atomic<bool> never{false};
  const std::atomic<bool>& interrupted = r.interrupted ? *r.interrupted : never;
  // While training, this machine's cores are divided among the ranks on it (the other stages run
  // on rank 0 alone, with all of them).
  const int threads = r.training_threads;
  const bool root = ranks.is_root();
  PrimitiveEnvConfig ec = make_env_config(task, T_goal, threads);
  ec.T_world_robot_base = r.simulation.T_world_robot_base;
  if (o.grasp_per_start && r.simulation.arm)
    ec.candidate_reachable = reach_predicate(
        primitive, candidates, T_goal, r.simulation.T_world_palm_home, r.simulation.reach_check());
  std::vector<Sim> sims;
  for (int i = 0; i < o.environments; ++i) sims.push_back(r.simulation.make());
  using Env = PrimitiveEnv<Sim, Hand>;
  Env env(primitive, std::move(sims), candidates, ec);
  Ppo<float, Env> ppo(env, primitive_ppo_config(o.seed), &ranks);
  // Dropped episodes earn a little once zero_updates_before_credit updates in a row returned 0
  // (every rank decides alike: the returns are every rank's).
  std::optional<CreditDropsWhenReturnsAreZero<Env>> drop_credit;
  if (o.drop_credit > 0) drop_credit.emplace(env, o.drop_credit, o.zero_updates_before_credit);
  std::optional<long> drop_credit_after_update;
  const auto credit_drops = [&](const PpoUpdateStats& stats) {
    if (!drop_credit) return;
    drop_credit->on_step(ppo, stats);
    if (drop_credit->engaged_after_update()) {
      drop_credit_after_update = drop_credit->engaged_after_update();
      if (root && *drop_credit_after_update == stats.update)
        observe.message("training: every episode of " +
                        std::to_string(o.zero_updates_before_credit) +
                        " updates returned 0 (all dropped); dropped episodes now earn up to " +
                        three_digits(o.drop_credit) + " (--drop-credit)");
    }
  };
  const auto checkpoint = dir / "checkpoint.bin", train_state = dir / "training.json";
  double trained_s = 0;
  // Rank 0 decides whether to resume (only it needs to see the files); every rank restores its
  // part.
  std::uint8_t resume_training = root && resume && std::filesystem::exists(checkpoint);
  ranks.broadcast(&resume_training, 1);
  if (resume_training) {
    ppo.load_checkpoint(checkpoint);
    if (root && std::filesystem::exists(train_state)) {
      const auto record = read_training_file(train_state);
      trained_s = record.training_seconds;
      drop_credit_after_update = record.drop_credit_after_update;
    }
    if (root)
      observe.message("training: resumed from " + checkpoint.string() + " at " +
                      std::to_string(ppo.global_step()) + " episodes");
  }
  const long batch = ppo.batch_size();  // every rank's environments
  const long planned = std::max(1L, o.budget / batch);
  // The adaptive budget (codex/rl/adaptive_budget.hpp), in whole updates: planned as a fixed run,
  // at least half of it before a plateau stops training, at most the limit while validation
  // success still rises. --fixed-budget trains the planned updates.
  const long limit =
      o.fixed_budget
          ? planned
          : std::max(planned, (o.budget_limit > 0 ? o.budget_limit : 2 * o.budget) / batch);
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
  const auto validation_starts =
      trial_start_poses(task, o.validation_starts, o.seed + kValidationStartSeedOffset);
  double validation_s = 0;
  // The best-validated policy (its network: the policy observes the candidate and where the
  // object starts) in the graded order: success, then held (lifted, grasp stable), then mean reward
  // on the validation starts (graded_better), so that a run whose validations all fail keeps the
  // policy that holds the tool best, not the last. Update 0, the policy before training, is
  // validated first; a later update replaces the best only when strictly better, so ties keep the
  // earlier (the simpler) policy. Kept in best_validation.json so that a resumed run keeps it.
  const auto best_file = dir / "best_validation.json";
  const Pose base = r.simulation.T_world_robot_base;
  const auto validate = [&] {
    const auto t = Clock::now();
    const PolicySnapshot<float> policy = ppo.policy_snapshot();
    const auto trials = policy_trials(observing_policy(policy, candidates, base), validation_starts,
                                      [&](std::size_t i) { return i % candidates.size(); });
    const EvaluationSummary v = summarise(
        evaluate(r.simulation.make, task, primitive, candidates, T_goal, trials, threads));
    const double success = v.success;
    if (out.best_validation_update < 0 || graded_better(v, out.best_validation)) {
      out.best_validation = v;
      out.best_validation_success = success;
      out.best_validation_update = ppo.updates_done();
      out.best_policy = policy;
      write_json_file(best_file,
                      policy_json<Hand>(policy, candidates, task.T_world_object_start, base,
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
    ppo.train(limit * batch, StopWhen(interrupted), credit_drops, CheckpointEvery(checkpoint, 1));
    return std::nullopt;
  }
  {
    // The library's training loop with the callback protocol: stop on Ctrl-C (after the update in
    // flight), log the curve, checkpoint and record after every update, show progress.
    observe.begin("PPO training", limit);
    // A resumed run replays its curve, so the budget decides as an uninterrupted run would have.
    AdaptiveBudget budget(curve, budget_settings);
    budget.replay();
    // The best validation so far: a resumed run's from its file, a new run's before training.
    if (resume_training && std::filesystem::exists(best_file)) {
      const RunFileReader f(best_file);
      const auto saved = read_policy_file<Hand>(f, candidates.size());
      if (!saved.network)
        f.fail("network",
               "is missing: the file is from a codex that saved actions only; start "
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
        out.best_validation.mean_reward =
            f.number(f.member(f.root(), "", "validation_mean_reward"), "validation_mean_reward");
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
      return Json{{"calls", double(communication.calls) / n},
                  {"bytes", double(communication.bytes) / n},
                  {"seconds", communication.seconds / n}};
    };
    const auto write_record = [&](const Ppo<float, Env>& p) {
      write_json_file(train_state,
                      {{"training_seconds", trained_s},
                       {"validation_seconds", validation_s},
                       {"training_log", curve_file.filename().string()},
                       {"task", task_record},
                       {"episodes", p.global_step()},
                       {"updates", p.updates_done()},
                       {"ranks", ranks.size()},
                       {"environments_per_rank", o.environments},
                       {"communication_per_update", communication_json()},
                       {"drop_credit", env.reward_params().drop_credit},
                       {"budget", budget_json(budget, !o.fixed_budget)},
                       {"drop_credit_after_update",
                        drop_credit_after_update ? Json(*drop_credit_after_update) : Json(nullptr)},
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
    ppo.train(
        train_to, StopWhen(interrupted), credit_drops,
        [&](const PpoUpdateStats& stats) {
          recent = stats.mean_finished_return();
          trained_s = training_seconds();
          communication += stats.communication;
          ++updates_this_run;
        },
        LogTrainingCurve(curve, curve_file, training_seconds, validate, std::max(1L, planned / 10)),
        adapt, CheckpointEvery(checkpoint, 1, write_record), OnProgress([&](StepProgress p) {
          observe.show(p.done, "mean return " + three_digits(recent) + ", " +
                                   std::to_string(ppo.global_step()) + " episodes");
        }));
    observe.finish("mean return " + three_digits(recent) + ", " + three_digits(trained_s) + " s");
    out.adaptive_budget = !o.fixed_budget;
    out.planned_episodes = budget_settings.planned_episodes;
    out.limit_episodes = budget_settings.limit_episodes;
    out.budget_outcome = o.fixed_budget ? "fixed" : budget_outcome_name(budget.outcome());
    out.budget_sentence = budget_sentence(budget, !o.fixed_budget, ppo.global_step());
    if (!interrupted) observe.message("training budget: " + out.budget_sentence);
  }
  // A run resumed after its last update from a folder without the curve still gets the file.
  if (!std::filesystem::exists(curve_file)) curve.write_csv(curve_file);
  out.training_s = trained_s;
  out.training_episodes = ppo.global_step();
  out.episodes_per_s = trained_s > 0 ? out.training_episodes / trained_s : 0;
  out.training_updates = ppo.updates_done();
  out.drop_credit = env.reward_params().drop_credit;
  out.drop_credit_after_update = drop_credit_after_update;
  if (interrupted) {
    out.interrupted = true;
    observe.warning("interrupted; the checkpoint is saved. Continue with --resume.");
    return std::nullopt;
  }
  out.last_update = ppo.updates_done();
  if (out.best_policy) {
    observe.message("training: the policy tested is the one after update " +
                    std::to_string(out.best_validation_update) + " (validation success " +
                    percent(out.best_validation_success) +
                    ", the best in success, then held, then reward; the last update is " +
                    std::to_string(out.last_update) + ")");
    return out.best_policy;
  }
  return ppo.policy_snapshot();
}

}  // namespace codex::run
