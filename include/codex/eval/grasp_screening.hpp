// The pipeline's choice among its grasp candidates: a short physical check. A task file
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
//
// On an arm, where the object starts decides whether the arm can take a grasp at all, and the
// pipeline chooses the grasp per start among the kept ones (codex/eval/grasp_reach.hpp). With a
// reach check (GraspScreeningSettings::reach) each candidate is first checked from `reach_starts`
// start poses drawn as the screening's (the first `starts` of them are the screening starts
// without a check); it is then run from the first `starts` of those where the arm reaches it, and
// scored by its mean graded reward there times the fraction of the reach starts it is reachable
// from: what a per-start choice can expect of it over the start region. A candidate the arm
// reaches from no start scores 0 (and is run from the first `starts`, where it stops on the arm).
#pragma once

#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/seed_offsets.hpp>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace codex {

struct GraspScreeningSettings {
  int starts = 4;         // screening start poses per candidate
  std::size_t keep = 5;   // candidates kept
  std::uint64_t seed = 1;  // of the screening start poses
  // The credit a dropped episode earns while screening (RewardParams::drop_credit, at most
  // bonus_grasped): it only ranks drops among themselves and below every held episode.
  double drop_credit = 0.2;
  int num_threads = 0;  // 0: every core
  // Optional: the arm's reach (see above) from `reach_starts` starts, with the palm's home pose
  // the primitive's stage 1 starts from.
  PalmReachCheck reach;
  int reach_starts = 32;
  Pose T_world_palm_home = Pose::Identity();
};

struct GraspScreening {
  std::vector<std::size_t> kept;  // indices into the screened candidates, best first
  // Per screened candidate: its mean graded reward (times its reach_fraction with a reach check).
  std::vector<double> score;
  std::vector<EvaluationSummary> per_candidate;  // per screened candidate, the paper's criteria
  // Per screened candidate: the fraction of the reach starts the arm takes its grasp from (1
  // without a reach check).
  std::vector<double> reach_fraction;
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
  if (s.reach && s.reach_starts < 1)
    detail::throw_bad_argument("GraspScreeningSettings::reach_starts",
                               std::to_string(s.reach_starts), "must be >= 1");
  if (s.reach) require_rigid("GraspScreeningSettings::T_world_palm_home", s.T_world_palm_home);
  const auto pool = trial_start_poses(
      task, s.reach ? std::max(s.starts, s.reach_starts) : s.starts, s.seed);
  const std::size_t n_starts = static_cast<std::size_t>(s.starts);
  GraspScreening out;
  std::vector<BasicTrial<Hand>> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    std::vector<Pose> starts;
    if (s.reach) {
      const std::size_t n_reach = static_cast<std::size_t>(s.reach_starts);
      std::size_t reachable = 0;
      for (std::size_t k = 0; k < n_reach; ++k) {
        const bool ok = check_grasp_reach(grasp_palm_poses(primitive, candidates[c], pool[k],
                                                           T_goal, s.T_world_palm_home),
                                          s.reach)
                            .ok();
        reachable += ok;
        if (ok && starts.size() < n_starts) starts.push_back(pool[k]);
      }
      out.reach_fraction.push_back(static_cast<double>(reachable) / static_cast<double>(n_reach));
      // Too few reachable starts: the rest from the pool's front, where the arm stops.
      for (std::size_t k = 0; starts.size() < n_starts; ++k) starts.push_back(pool[k]);
    } else {
      starts.assign(pool.begin(), pool.begin() + static_cast<long>(n_starts));
      out.reach_fraction.push_back(1.0);
    }
    for (const Pose& p : starts)
      trials.push_back({p, c, Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize)});
  }
  const auto episodes = evaluate(make_simulator, primitive, candidates,
                                 make_primitive_task(task, T_goal), reward, trials, s.num_threads);
  out.per_candidate = summarise_per_candidate(episodes, candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c)
    out.score.push_back(out.per_candidate[c].mean_reward * out.reach_fraction[c]);
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return out.score[a] > out.score[b]; });
  order.resize(std::min(order.size(), s.keep));
  out.kept = std::move(order);
  return out;
}

}  // namespace codex
