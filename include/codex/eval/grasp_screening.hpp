// The pipeline's choice among its grasp candidates: a short physical check (issue 21). A task file
// does not say which fingers may press or whether the grasp must hold without the pressing finger;
// synthesis makes candidates for every option (task_grasps.hpp), and this keeps the ones that work.
//
// Each candidate runs the primitive with the zero residual action, as the Analytical baseline
// executes it, from `starts` screening start poses (drawn from their own seed, apart from the test
// trials and the policy's validation starts), and is scored by its mean reward with dropped
// episodes graded (RewardParams::drop_credit): a grasp that held for part of the move outranks one
// that fell at once, even when every episode drops, and every episode that keeps the object
// outranks any that drops it. The `keep` best are kept, best first; a tie keeps synthesis order.
//
// The check runs before training, on the baseline's own execution, so the Analytical baseline and
// the policy start from the same screened candidates.
#pragma once

#include <codex/eval/evaluation.hpp>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace codex {

// The screening starts' seed is a run's seed plus this (codex-demo and the Python environment
// alike; apart from codex-demo's test starts, +7919, and validation starts, +104729).
inline constexpr std::uint64_t kScreeningSeedOffset = 15485863;

struct GraspScreeningSettings {
  int starts = 4;         // screening start poses per candidate
  std::size_t keep = 5;   // candidates kept
  std::uint64_t seed = 1;  // of the screening start poses
  // The credit a dropped episode earns while screening (RewardParams::drop_credit, at most
  // bonus_grasped): it only ranks drops among themselves and below every held episode.
  double drop_credit = 0.2;
  int num_threads = 0;  // 0: every core
};

struct GraspScreening {
  std::vector<std::size_t> kept;  // indices into the screened candidates, best first
  std::vector<double> score;      // per screened candidate: its mean graded reward
  std::vector<EvaluationSummary> per_candidate;  // per screened candidate, the paper's criteria
};

template <SimulatorFactory MakeSimulator, HandModel Hand>
GraspScreening screen_grasps(MakeSimulator&& make_simulator, const BasicFunctionalTask<Hand>& task,
                             const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                             const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                             const Pose& T_goal, const GraspScreeningSettings& s) {
  if (candidates.empty()) throw Error("screen_grasps: no candidates to screen");
  if (s.starts < 1)
    detail::throw_bad_argument("GraspScreeningSettings::starts", std::to_string(s.starts),
                               "must be >= 1");
  if (s.keep < 1)
    detail::throw_bad_argument("GraspScreeningSettings::keep", std::to_string(s.keep),
                               "must be >= 1");
  RewardParams reward = make_reward_params(task, T_goal);
  reward.drop_credit = s.drop_credit;
  validate(reward);  // names drop_credit if it is out of range
  const auto starts = trial_start_poses(task, s.starts, s.seed);
  std::vector<BasicTrial<Hand>> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& p : starts)
      trials.push_back({p, c, Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize)});
  const auto episodes = evaluate(make_simulator, primitive, candidates,
                                 make_primitive_task(task, T_goal), reward, trials, s.num_threads);
  GraspScreening out;
  out.per_candidate = summarise_per_candidate(episodes, candidates.size());
  for (const auto& summary : out.per_candidate) out.score.push_back(summary.mean_reward);
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return out.score[a] > out.score[b]; });
  order.resize(std::min(order.size(), s.keep));
  out.kept = std::move(order);
  return out;
}

}  // namespace codex
