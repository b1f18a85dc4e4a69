// Evaluating grasp-move-actuate primitives on any Simulator: trials (a start pose, a candidate, an
// action), run in parallel with one simulator per thread from a factory; summaries overall and per
// candidate; the oracle (the best candidate in hindsight); and the trained policy's grasp choice on
// validation starts drawn apart from the test trials.
//
// The factory is any callable `make_simulator()` returning a simulator by value (a MuJoCo adapter
// returns a MujocoSim sharing one loaded model); evaluate() calls it once per worker thread. The
// simulator must satisfy Simulator<Sim, Hand> for the primitive's hand; the check names what is
// missing.
#pragma once

#include <codex/env/executor.hpp>
#include <codex/env/primitive_env.hpp>
#include <codex/parallel.hpp>
#include <codex/task/functional_task.hpp>

#include <atomic>
#include <concepts>
#include <functional>
#include <mutex>
#include <random>
#include <tuple>
#include <type_traits>
#include <vector>

namespace codex {

// n randomised start poses drawn as PrimitiveEnv draws them (StartPoseSampler), from their own
// seed.
template <HandModel Hand>
std::vector<Pose> trial_start_poses(const BasicFunctionalTask<Hand>& task, int n,
                                    std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  StartPoseSampler sample(task.T_world_object_start, task.start_position_noise_m,
                          task.start_yaw_noise_rad);
  std::vector<Pose> out;
  for (int i = 0; i < n; ++i) out.push_back(sample(gen));
  return out;
}

// One episode to run: where the object starts, which candidate, and the policy's raw action for it
// (the zero action is the Analytical baseline's: no residual).
template <HandModel Hand>
struct BasicTrial {
  Pose T_world_object_start = Pose::Identity();
  std::size_t candidate = 0;
  Eigen::VectorXd action = Eigen::VectorXd::Zero(BasicPrimitiveActionLayout<Hand>::kSize);
};
using Trial = BasicTrial<LeapHand>;

struct EvaluationSummary {
  int trials = 0;
  double success = 0, correct_movement = 0, correct_actuation = 0, grasp_stability = 0;
  double mean_reward = 0;
  double grasped = 0, lifted = 0, dropped = 0;  // the stages behind the figures above
};

inline EvaluationSummary summarise(const std::vector<EpisodeResult>& episodes) {
  EvaluationSummary s;
  s.trials = static_cast<int>(episodes.size());
  if (episodes.empty()) return s;
  for (const auto& e : episodes) {
    const RewardBreakdown& r = e.reward;
    s.success += r.success;
    s.correct_movement += r.correct_movement;
    s.correct_actuation += r.correct_actuation;
    s.grasp_stability += r.grasped && !r.dropped;  // held from closing to the end
    s.mean_reward += r.reward;
    s.grasped += r.grasped;
    s.lifted += r.lifted;
    s.dropped += r.dropped;
  }
  const double n = static_cast<double>(episodes.size());
  s.success /= n;
  s.correct_movement /= n;
  s.correct_actuation /= n;
  s.grasp_stability /= n;
  s.mean_reward /= n;
  s.grasped /= n;
  s.lifted /= n;
  s.dropped /= n;
  return s;
}

// A simulator factory: callable with no arguments, returning a simulator by value.
template <typename F>
concept SimulatorFactory = std::invocable<F&> && !std::is_void_v<std::invoke_result_t<F&>>;

// Runs every trial on num_threads threads, one simulator each (trial i resets its simulator with
// seed 1000 + i); results in trial order, independent of the thread count. on_done(n) is called
// (serialised) after each trial with the number done so far.
template <SimulatorFactory MakeSimulator, HandModel Hand>
std::vector<EpisodeResult> evaluate(MakeSimulator&& make_simulator,
                                    const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                    const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                    const PrimitiveTask& task, const RewardParams& reward,
                                    const std::vector<BasicTrial<Hand>>& trials, int num_threads,
                                    const std::function<void(int)>& on_done = {}) {
  using Sim = std::remove_cvref_t<std::invoke_result_t<MakeSimulator&>>;
  static_assert(check_simulator<Sim, Hand>(),
                "evaluate(): the factory's simulator is not a codex Simulator for this hand");
  for (const auto& t : trials)
    if (t.candidate >= candidates.size())
      throw Error("evaluate: a trial asks for candidate " + std::to_string(t.candidate) +
                  " of " + std::to_string(candidates.size()));
  std::vector<EpisodeResult> out(trials.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  parallel_for_chunks(trials.size(), num_threads, [&](std::size_t b, std::size_t e, int) {
    Sim sim = make_simulator();
    for (std::size_t i = b; i < e; ++i) {
      const auto& t = trials[i];
      sim.reset(t.T_world_object_start, 1000 + i);
      out[i] = execute_primitive(sim, primitive, candidates[t.candidate],
                                 decode_action<Hand>(t.action), task, reward);
      const int n = ++done;
      if (on_done) {
        std::lock_guard lock(progress_mutex);
        on_done(n);
      }
    }
  });
  return out;
}

// The same for a task and its goal pose: the task's primitive task and reward for T_goal.
template <SimulatorFactory MakeSimulator, HandModel Hand>
std::vector<EpisodeResult> evaluate(MakeSimulator&& make_simulator,
                                    const BasicFunctionalTask<Hand>& task,
                                    const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                    const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                    const Pose& T_goal, const std::vector<BasicTrial<Hand>>& trials,
                                    int num_threads, const std::function<void(int)>& on_done = {}) {
  return evaluate(make_simulator, primitive, candidates, make_primitive_task(task, T_goal),
                  make_reward_params(task, T_goal), trials, num_threads, on_done);
}

// Episodes laid out candidate by candidate (n_starts each), summarised per candidate.
inline std::vector<EvaluationSummary> summarise_per_candidate(
    const std::vector<EpisodeResult>& episodes, std::size_t n_candidates) {
  const std::size_t n = n_candidates > 0 ? episodes.size() / n_candidates : 0;
  if (n_candidates == 0 || n * n_candidates != episodes.size())
    throw Error("summarise_per_candidate: " + std::to_string(episodes.size()) +
                " episodes do not split evenly over " + std::to_string(n_candidates) +
                " candidates");
  std::vector<EvaluationSummary> out;
  for (std::size_t c = 0; c < n_candidates; ++c)
    out.push_back(summarise(std::vector<EpisodeResult>(
        episodes.begin() + static_cast<long>(c * n),
        episodes.begin() + static_cast<long>((c + 1) * n))));
  return out;
}

// The best summary (the oracle's pick): highest success rate, then highest mean reward; the first
// on a tie.
inline std::size_t best_candidate(const std::vector<EvaluationSummary>& per_candidate) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < per_candidate.size(); ++c) {
    const EvaluationSummary &s = per_candidate[c], &b = per_candidate[best];
    if (std::tie(s.success, s.mean_reward) > std::tie(b.success, b.mean_reward)) best = c;
  }
  return best;
}

// The trained policy's grasp choice. Its action depends only on the candidate, so deploying it
// means picking one candidate: the one whose deterministic action does best (success rate, then
// mean reward) over validation start poses drawn from their own seed, apart from the test trials.
struct CandidateChoice {
  std::size_t chosen = 0;
  std::vector<EvaluationSummary> validation;  // one per candidate
};

template <SimulatorFactory MakeSimulator, HandModel Hand>
CandidateChoice choose_candidate(MakeSimulator&& make_simulator,
                                 const BasicFunctionalTask<Hand>& task,
                                 const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                 const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                 const std::vector<Eigen::VectorXd>& actions, const Pose& T_goal,
                                 int validation_starts, std::uint64_t seed, int num_threads) {
  if (candidates.empty() || candidates.size() != actions.size())
    throw Error("choose_candidate: " + std::to_string(candidates.size()) + " candidates and " +
                std::to_string(actions.size()) + " actions (need one action per candidate)");
  if (validation_starts < 1)
    throw Error("choose_candidate: validation_starts must be >= 1 (got " +
                std::to_string(validation_starts) + ")");
  const auto starts = trial_start_poses(task, validation_starts, seed);
  std::vector<BasicTrial<Hand>> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& s : starts) trials.push_back({s, c, actions[c]});
  const auto episodes = evaluate(make_simulator, task, primitive, candidates, T_goal, trials,
                                 num_threads);
  CandidateChoice out;
  out.validation = summarise_per_candidate(episodes, candidates.size());
  out.chosen = best_candidate(out.validation);
  return out;
}

}  // namespace codex
