// Stage 1 of the pipeline for a FunctionalTask: the object's goal pose T* by cross-entropy search
// on SE(3) (Algorithm 1), from the anchor (p_fnc on the line to p_tgt), with the geometric scorer
// by default or with any Proposer and Scorer (the VLM ones among them).
#pragma once

#include <codex/cem/anchor.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/geometric_scorer.hpp>
#include <codex/cem/search.hpp>
#include <codex/task/functional_task.hpp>

#include <functional>

namespace codex {

struct GoalSearchSettings {
  int rounds = 8, proposals_per_round = 48;
  double elite_fraction = 0.1;
  std::uint64_t seed = 1;
  double anchor_standoff_m = 0.0;  // 0: the middle of the task's standoff range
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
  for (const auto& p : task.target_parts) {
    SceneBox box;
    box.T_world_box = p.T_frame_part;
    box.half_extents_m = part_half_extents(p);
    g.scene_boxes.push_back(box);
  }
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
  return Se3GaussianProposer(anchor, stds.cwiseAbs2().asDiagonal(), cem);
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

// The default: Gaussian CEM with the geometric scorer.
template <HandModel Hand, typename Progress = std::function<void(int, int)>>
GoalSearchOutcome search_goal_pose(
    const BasicFunctionalTask<Hand>& task, const GoalSearchSettings& s,
    Progress&& progress = [](int, int) {}) {
  GeometricTaskScorer scorer = make_geometric_scorer(task);
  const Pose anchor = goal_anchor(task, s);
  Se3GaussianProposer proposer = make_goal_proposer(anchor, s);
  const auto result = search_goal_pose_with(anchor, proposer, scorer, s, progress);
  GoalSearchOutcome out;
  out.T_world_object_goal = result.best.candidate;
  out.terms = scorer.terms(out.T_world_object_goal);
  out.anchor_terms = scorer.terms(anchor);
  out.evaluations = static_cast<int>(result.history.size());
  return out;
}

}  // namespace codex
