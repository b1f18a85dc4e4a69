// Stage 1 of the pipeline for a FunctionalTask: the object's goal pose T* by cross-entropy search
// on SE(3) (Algorithm 1), from the anchor (p_fnc on the line to p_tgt), with the geometric scorer
// by default or with any Proposer and Scorer (the VLM ones among them).
#pragma once

#include <codex/cem/anchor.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/geometric_scorer.hpp>
#include <codex/cem/pivot_proposer.hpp>
#include <codex/cem/search.hpp>
#include <codex/task/functional_task.hpp>

#include <functional>

namespace codex {

// Which proposer the search uses: Gaussian CEM (the paper's VLM-CEM) or PIVOT (the paper's
// RL+PIVOT baseline, SE(3) variant: each round is drawn from one isotropic Gaussian, the scorer's
// best picks of that round alone are refitted, no picks restart from the initial distribution).
enum class GoalProposer { kCem, kPivot };

struct GoalSearchSettings {
  GoalProposer proposer = GoalProposer::kCem;
  int rounds = 8, proposals_per_round = 48;
  double elite_fraction = 0.1;
  std::uint64_t seed = 1;
  double anchor_standoff_m = 0.0;  // 0: the middle of the task's standoff range
  // CEM only: the covariance refitted each round is blended with the previous one by this weight
  // (CemOptions::covariance_momentum), the smoothed CEM of the literature. With 0 the 6 x 6
  // covariance is fitted to ceil(0.1 x 48) = 5 elites, which spans at most 4 dimensions, so after
  // the first round the search cannot move along the other two: over the seven example tasks x 10
  // seeds CEM's goals were functionally valid in 66 % of runs with 0 and 99 % with 0.5, PIVOT's in
  // 99 % (benchmarks/README.md, goal_proposer_benchmark). Hence the default 0.5.
  double cem_covariance_momentum = 0.5;
};

struct GoalSearchOutcome {
  Pose T_world_object_goal = Pose::Identity();
  GeometricScoreTerms terms, anchor_terms;
  int evaluations = 0;
};

// The geometric scorer for the task: the object's part corners as its hull, the target's parts as
// scene boxes, the table at z = 0.
template <HandModel Hand>
GeometricTaskScorer make_geometric_scorer(const BasicFunctionalTask<Hand>& task) {
  GeometricTask g;
  g.frame = task.function;
  g.p_tgt_world = task.p_tgt_world;
  g.T_world_object_start = task.T_world_object_start;
  g.table_height_m = 0.0;
  g.hull_points_object = part_corners(task.all_object_parts());
  g.scene_boxes = part_boxes(task.target_parts);
  return GeometricTaskScorer(std::move(g), task.goal_search);
}

// AnchorInit for the task: p_fnc on the line to p_tgt, mid-way through the standoff range.
template <HandModel Hand>
Pose goal_anchor(const BasicFunctionalTask<Hand>& task, const GoalSearchSettings& s) {
  AnchorOptions anchor_options;
  anchor_options.standoff_m =
      s.anchor_standoff_m > 0
          ? s.anchor_standoff_m
          : 0.5 * (task.goal_search.standoff_min_m + task.goal_search.standoff_max_m);
  return anchor_init(task.T_world_object_start, task.function, task.p_tgt_world, anchor_options);
}

// The Gaussian CEM proposer on SE(3) around the anchor (4 cm, 0.25 rad).
inline Se3GaussianProposer make_goal_proposer(const Pose& anchor, const GoalSearchSettings& s) {
  Eigen::VectorXd stds(6);
  stds << 0.04, 0.04, 0.04, 0.25, 0.25, 0.25;
  CemOptions cem;
  cem.elite_fraction = s.elite_fraction;
  cem.std_floor = 1e-3;
  cem.covariance_momentum = s.cem_covariance_momentum;
  return Se3GaussianProposer(anchor, stds.cwiseAbs2().asDiagonal(), cem);
}

// PIVOT on SE(3) from the same initial distribution as CEM's (isotropic: 4 cm per axis, 0.25 rad
// per axis), choosing as many poses per round as CEM keeps elites, for the same number of rounds
// and scorer calls, refitting isotropically (one variance for translation, one for rotation).
inline PivotProposer<Se3Space> make_pivot_goal_proposer(const Pose& anchor,
                                                        const GoalSearchSettings& s) {
  Eigen::VectorXd stds(6);
  stds << 0.04, 0.04, 0.04, 0.25, 0.25, 0.25;
  const int picks = std::max(
      1, static_cast<int>(std::lround(s.elite_fraction * s.proposals_per_round)));
  PivotOptions options;
  options.isotropic_blocks = {3, 3};
  return PivotProposer<Se3Space>(anchor, stds.cwiseAbs2().asDiagonal(),
                                 choose_top_scores<Pose>(picks), options);
}

// Algorithm 1 with any proposer and scorer; progress(round, rounds) after each round.
template <typename P, typename S, typename Progress>
SearchResult<Pose> search_goal_pose_with(const Pose& anchor, P& proposer, S& scorer,
                                         const GoalSearchSettings& s, Progress&& progress) {
  SearchOptions search;
  search.rounds = s.rounds;
  search.proposals_per_round = s.proposals_per_round;
  Rng gen(s.seed);
  return cross_entropy_search(anchor, proposer, scorer, search, gen,
                              [&](const SearchProgress<Pose>& p) {
                                progress(p.round, s.rounds);
                                return false;
                              });
}

// The geometric scorer with the settings' proposer (Gaussian CEM by default).
template <HandModel Hand, typename Progress = std::function<void(int, int)>>
GoalSearchOutcome search_goal_pose(
    const BasicFunctionalTask<Hand>& task, const GoalSearchSettings& s,
    Progress&& progress = [](int, int) {}) {
  GeometricTaskScorer scorer = make_geometric_scorer(task);
  const Pose anchor = goal_anchor(task, s);
  SearchResult<Pose> result;
  if (s.proposer == GoalProposer::kPivot) {
    auto proposer = make_pivot_goal_proposer(anchor, s);
    result = search_goal_pose_with(anchor, proposer, scorer, s, progress);
  } else {
    Se3GaussianProposer proposer = make_goal_proposer(anchor, s);
    result = search_goal_pose_with(anchor, proposer, scorer, s, progress);
  }
  GoalSearchOutcome out;
  out.T_world_object_goal = result.best.candidate;
  out.terms = scorer.terms(out.T_world_object_goal);
  out.anchor_terms = scorer.terms(anchor);
  out.evaluations = static_cast<int>(result.history.size());
  return out;
}

}  // namespace codex
