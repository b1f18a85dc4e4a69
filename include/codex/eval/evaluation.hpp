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
#include <codex/rl/policy_snapshot.hpp>
#include <codex/task/functional_task.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <string>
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
  StartPoseSampler sample(task.T_world_object_start, task.start_distribution());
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

// The Wilson score interval for k successes in n trials (z = 1.96: 95 %); [0, 1] for n = 0.
struct Interval {
  double low = 0, high = 1;
};
inline Interval wilson_interval(double successes, double n, double z = 1.959963984540054) {
  if (!(n > 0)) return {};
  const double p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// The value at fraction q in [0, 1] of the sorted values (linear between neighbours); 0 if empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Rates over the trials (fractions in [0, 1]); see reward.hpp for each criterion.
// Why a trial failed: the first that applies, in the order the primitive meets them. A robot fault
// (the arm: out of reach, no IK solution, a collision with the table) ended the episode; the
// object was dropped (or pushed away while the fingers closed); the mechanism never passed its
// threshold; or it did, but the function was not achieved (not aimed at the target from the
// standoff and upright as the task asks: "goal").
enum class TrialFailure { kNone, kUnreachable, kIk, kCollision, kDrop, kNoActuation, kGoal };
inline constexpr int kTrialFailureKinds = 7;
inline const char* trial_failure_name(TrialFailure f) {
  switch (f) {
    case TrialFailure::kNone:
      return "none";
    case TrialFailure::kUnreachable:
      return "unreachable";
    case TrialFailure::kIk:
      return "ik";
    case TrialFailure::kCollision:
      return "collision";
    case TrialFailure::kDrop:
      return "drop";
    case TrialFailure::kNoActuation:
      return "no_actuation";
    case TrialFailure::kGoal:
      return "goal";
  }
  return "?";
}
inline TrialFailure trial_failure(const RewardBreakdown& r) {
  if (r.success) return TrialFailure::kNone;
  switch (r.robot_fault) {
    case RobotFault::kUnreachable:
      return TrialFailure::kUnreachable;
    case RobotFault::kIk:
      return TrialFailure::kIk;
    case RobotFault::kCollision:
      return TrialFailure::kCollision;
    case RobotFault::kNone:
      break;
  }
  if (!r.grasped || r.dropped) return TrialFailure::kDrop;
  if (!r.correct_actuation) return TrialFailure::kNoActuation;
  return TrialFailure::kGoal;
}

struct EvaluationSummary {
  int trials = 0;
  // Trials by their failure (trial_failure), indexed by TrialFailure; [kNone] counts successes.
  std::array<int, kTrialFailureKinds> failures{};
  int failed(TrialFailure f) const { return failures[static_cast<std::size_t>(f)]; }
  // The trials that failed by a robot fault (unreachable, ik, collision) by where and why:
  // "<stage>: <fault>", the primitive's stage and the head of the backend's fault detail (e.g.
  // "move and actuate: planned motion, too fast"; robot_fault_cause).
  std::map<std::string, int> robot_fault_causes;
  double success = 0, correct_movement = 0, correct_actuation = 0, grasp_stability = 0;
  double reached_goal_pose = 0;  // within tolerance of T* at the end (secondary)
  // Movement only / actuation only: the paper's partial successes.
  double movement_only = 0, actuation_only = 0;
  double mean_reward = 0;
  double grasped = 0, lifted = 0, dropped = 0;  // the stages behind the figures above
  // Held: lifted with the grasp stable, i.e. the grasp was tested by the carry and kept. A trial
  // the arm stopped before lifting (an IK failure) is "stable" (nothing slipped) but not held.
  double held = 0;
  // The mechanism passed its threshold before the press began (pushed by another finger or a
  // collision): the function then fires wherever the tool happens to be.
  double early_actuation = 0;
  // Those trials by where the mechanism passed it (EpisodeMeasurements::actuation_stage: "close",
  // "move and actuate: the move", ...).
  std::map<std::string, int> early_actuation_stages;
  // The in-hand slip from the end of closing to the end: median and 90th percentile.
  double slip_median_m = 0, slip_p90_m = 0, slip_median_rad = 0, slip_p90_rad = 0;
  double approach_shift_median_m = 0;  // how far the object was pushed before the close
  // Wilson 95 % intervals of the four rates.
  Interval success_ci, correct_movement_ci, correct_actuation_ci, grasp_stability_ci;
};

// One trial's robot fault as robot_fault_causes counts it: its stage, and its detail up to the
// first ':' (what kind of refusal; the rest names poses and joints, which differ every trial).
inline std::string robot_fault_cause(const EpisodeMeasurements& m) {
  const std::string& d = m.robot_fault.detail;
  const std::string head =
      d.empty() ? std::string(robot_fault_name(m.robot_fault.kind)) : d.substr(0, d.find(':'));
  return (m.robot_fault_stage.empty() ? std::string("?") : m.robot_fault_stage) + ": " + head;
}

inline EvaluationSummary summarise(const std::vector<EpisodeResult>& episodes) {
  EvaluationSummary s;
  s.trials = static_cast<int>(episodes.size());
  if (episodes.empty()) return s;
  std::vector<double> slip_m, slip_rad, approach;
  for (const auto& e : episodes) {
    const RewardBreakdown& r = e.reward;
    const TrialFailure failure = trial_failure(r);
    ++s.failures[static_cast<std::size_t>(failure)];
    if (failure == TrialFailure::kUnreachable || failure == TrialFailure::kIk ||
        failure == TrialFailure::kCollision)
      ++s.robot_fault_causes[robot_fault_cause(e.measurements)];
    s.success += r.success;
    s.correct_movement += r.correct_movement;
    s.correct_actuation += r.correct_actuation;
    s.grasp_stability += r.stable;
    s.reached_goal_pose += r.reached_goal_pose;
    s.movement_only += r.correct_movement && !r.correct_actuation;
    s.actuation_only += r.correct_actuation && !r.correct_movement;
    s.mean_reward += r.reward;
    s.grasped += r.grasped;
    s.lifted += r.lifted;
    s.dropped += r.dropped;
    s.held += r.lifted && r.stable;
    s.early_actuation += r.early_actuation;
    if (r.early_actuation)
      ++s.early_actuation_stages[e.measurements.actuation_stage.empty()
                                     ? std::string("?")
                                     : e.measurements.actuation_stage];
    slip_m.push_back(r.slip_m);
    slip_rad.push_back(r.slip_rad);
    approach.push_back(e.measurements.approach_shift_m);
  }
  const double n = static_cast<double>(episodes.size());
  s.success_ci = wilson_interval(s.success, n);
  s.correct_movement_ci = wilson_interval(s.correct_movement, n);
  s.correct_actuation_ci = wilson_interval(s.correct_actuation, n);
  s.grasp_stability_ci = wilson_interval(s.grasp_stability, n);
  for (double* v : {&s.success, &s.correct_movement, &s.correct_actuation, &s.grasp_stability,
                    &s.reached_goal_pose, &s.movement_only, &s.actuation_only, &s.mean_reward,
                    &s.grasped, &s.lifted, &s.dropped, &s.held, &s.early_actuation})
    *v /= n;
  s.slip_median_m = quantile(slip_m, 0.5);
  s.slip_p90_m = quantile(slip_m, 0.9);
  s.slip_median_rad = quantile(slip_rad, 0.5);
  s.slip_p90_rad = quantile(slip_rad, 0.9);
  s.approach_shift_median_m = quantile(approach, 0.5);
  return s;
}

// The reset seed evaluate() gives trial i of its list: replaying trial i (to film it, say) means
// resetting with the same start and this seed.
inline std::uint64_t trial_reset_seed(std::size_t i) {
  return 1000 + static_cast<std::uint64_t>(i);
}

// A simulator factory: callable with no arguments, returning a simulator by value.
template <typename F>
concept SimulatorFactory = std::invocable<F&> && !std::is_void_v<std::invoke_result_t<F&>>;

// Runs every trial on num_threads threads, one simulator each (trial i resets its simulator with
// seed trial_reset_seed(i)); results in trial order, independent of the thread count. on_done(n) is
// called (serialised) after each trial with the number done so far.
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
      throw Error("evaluate: a trial asks for candidate " + std::to_string(t.candidate) + " of " +
                  std::to_string(candidates.size()));
  std::vector<EpisodeResult> out(trials.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  parallel_for_chunks(trials.size(), num_threads, [&](std::size_t b, std::size_t e, int) {
    Sim sim = make_simulator();
    for (std::size_t i = b; i < e; ++i) {
      const auto& t = trials[i];
      sim.reset(t.T_world_object_start, trial_reset_seed(i));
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
    out.push_back(
        summarise(std::vector<EpisodeResult>(episodes.begin() + static_cast<long>(c * n),
                                             episodes.begin() + static_cast<long>((c + 1) * n))));
  return out;
}

// The graded order every choice of the pipeline ranks by (the oracle, the policy's grasp choice,
// the best-validated policy): success rate first, then how often the tool was held (lifted with
// the grasp stable: EvaluationSummary::held), then mean reward, so that when no trial succeeds the
// choice still follows what differs (whether the tool is held through the carry, then how far the
// episode got), not a tie-break. Held, not grasp stability: on the arm a trial stopped by IK
// before lifting slips nothing and so counts as stable, and a grasp the arm cannot lift would
// rank first. True when a is strictly better than b; an exact tie is not, so a choice keeps the
// simpler option it met first (the lower index, the policy before training).
inline bool graded_better(const EvaluationSummary& a, const EvaluationSummary& b) {
  return std::tie(a.success, a.held, a.mean_reward) > std::tie(b.success, b.held, b.mean_reward);
}

// The best summary (the oracle's pick) in the graded order; the first on a tie.
inline std::size_t best_candidate(const std::vector<EvaluationSummary>& per_candidate) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < per_candidate.size(); ++c)
    if (graded_better(per_candidate[c], per_candidate[best])) best = c;
  return best;
}

// What a policy does in a trial: its action for a candidate from where the object starts. A
// policy that observes the start (PrimitiveEnv's: policy_observation) is observing_policy(); one
// fixed action per candidate (the Analytical baseline's zeros) is fixed_actions().
using TrialPolicy =
    std::function<Eigen::VectorXd(std::size_t candidate, const Pose& T_world_object_start)>;

// A deterministic policy acting on policy_observation(candidate, start in the robot's base frame),
// as PrimitiveEnv observes them.
template <HandModel Hand, typename Scalar>
TrialPolicy observing_policy(PolicySnapshot<Scalar> policy,
                             std::vector<BasicPrimitiveCandidate<Hand>> candidates,
                             const Pose& T_world_robot_base) {
  require_rigid("T_world_robot_base", T_world_robot_base);
  if (policy.empty()) throw Error("observing_policy: the policy is empty");
  if (policy.observation_size() != policy_observation_size<Hand> ||
      policy.action_size() != BasicPrimitiveActionLayout<Hand>::kSize)
    throw Error("observing_policy: the policy maps " + std::to_string(policy.observation_size()) +
                " observations to " + std::to_string(policy.action_size()) +
                " actions; the primitive's are " + std::to_string(policy_observation_size<Hand>) +
                " and " + std::to_string(BasicPrimitiveActionLayout<Hand>::kSize));
  const Pose base_inverse = inverse(T_world_robot_base);
  return [policy = std::move(policy), candidates = std::move(candidates), base_inverse](
             std::size_t c, const Pose& start) -> Eigen::VectorXd {
    if (c >= candidates.size())
      throw Error("observing_policy: candidate " + std::to_string(c) + " of " +
                  std::to_string(candidates.size()));
    return policy.act_one(policy_observation(candidates[c], base_inverse * start));
  };
}

// One fixed action per candidate, whatever the start.
inline TrialPolicy fixed_actions(std::vector<Eigen::VectorXd> actions) {
  return [actions = std::move(actions)](std::size_t c, const Pose&) -> Eigen::VectorXd {
    if (c >= actions.size())
      throw Error("fixed_actions: candidate " + std::to_string(c) + " of " +
                  std::to_string(actions.size()));
    return actions[c];
  };
}

// Trials of `policy` with candidate candidate_of(i) from starts[i].
template <HandModel Hand = LeapHand, typename CandidateOf>
std::vector<BasicTrial<Hand>> policy_trials(const TrialPolicy& policy,
                                            const std::vector<Pose>& starts,
                                            CandidateOf&& candidate_of) {
  std::vector<BasicTrial<Hand>> out;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const std::size_t c = candidate_of(i);
    out.push_back({starts[i], c, policy(c, starts[i])});
  }
  return out;
}

// The trained policy's grasp choice: deploying it means picking one candidate, the one whose
// deterministic actions do best (in the graded order: success rate, held, mean reward)
// over validation start poses drawn from their own seed, apart from the test trials.
struct CandidateChoice {
  std::size_t chosen = 0;
  std::vector<EvaluationSummary> validation;  // one per candidate
};

// `policy` is a TrialPolicy or any callable policy(candidate, start) -> action (a template, so
// that a braced list of actions picks the overload below).
template <SimulatorFactory MakeSimulator, HandModel Hand, typename Policy>
requires std::is_invocable_r_v<Eigen::VectorXd, const Policy&, std::size_t, const Pose&>
    CandidateChoice choose_candidate(MakeSimulator&& make_simulator,
                                     const BasicFunctionalTask<Hand>& task,
                                     const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                     const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                     const Policy& policy, const Pose& T_goal,
                                     int validation_starts, std::uint64_t seed, int num_threads) {
  if (candidates.empty()) throw Error("choose_candidate: no candidates");
  if constexpr (std::is_same_v<Policy, TrialPolicy>)
    if (!policy) throw Error("choose_candidate: no policy");
  if (validation_starts < 1)
    throw Error("choose_candidate: validation_starts must be >= 1 (got " +
                std::to_string(validation_starts) + ")");
  const auto starts = trial_start_poses(task, validation_starts, seed);
  std::vector<BasicTrial<Hand>> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& s : starts) trials.push_back({s, c, policy(c, s)});
  const auto episodes =
      evaluate(make_simulator, task, primitive, candidates, T_goal, trials, num_threads);
  CandidateChoice out;
  out.validation = summarise_per_candidate(episodes, candidates.size());
  out.chosen = best_candidate(out.validation);
  return out;
}

// The same for one fixed action per candidate.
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
  return choose_candidate(make_simulator, task, primitive, candidates, fixed_actions(actions),
                          T_goal, validation_starts, seed, num_threads);
}

}  // namespace codex
