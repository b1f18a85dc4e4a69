// The stages of the CoDex pipeline for one task on the MuJoCo adapter, as functions that codex-demo
// (and the tests) call in order:
//   1 search_goal_pose      T* by cross-entropy search on SE(3) with the geometric scorer
//   2 synthesize_grasps     functional grasp candidates (Eq. 1) on the object's SDF, kept only if
//   the
//                           hand also clears the table when the object is at T*
//   3 evaluate              primitive episodes from randomised start poses, in parallel, one
//                           simulator per thread, with any action rule (zero residual =
//                           "Analytical")
//   4 training              PrimitiveEnv<MujocoSim> + the PPO core (in codex-demo)
#pragma once

#include "mujoco_sim.hpp"

#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/geometric_scorer.hpp>
#include <codex/env/primitive_env.hpp>
#include <codex/parallel.hpp>
#include <codex/synthesis/synthesizer.hpp>

#include <atomic>
#include <functional>
#include <mutex>
#include <tuple>

namespace codex::mujoco {

// ---- 1: the goal pose ----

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

inline GeometricTaskScorer make_geometric_scorer(const TaskSpec& task) {
  GeometricTask g;
  g.frame = {task.p_fnc, task.d_fnc};
  g.p_tgt_world = task.p_tgt_world;
  g.T_world_object_start = task.T_world_object_start;
  g.table_height_m = 0.0;
  g.hull_points_object = part_corners(task.all_object_parts());
  for (const auto& p : task.target_parts) {
    SceneBox box;
    box.T_world_box = p.T_frame_part;
    // A part's own bounding box (in its frame) is centred on it: its max corner is the half
    // extents.
    box.half_extents_m =
        bounds_of(part_corners({ShapePart{p.kind, p.size, Pose::Identity(), p.rgba}})).max();
    g.scene_boxes.push_back(box);
  }
  GeometricScorerParams params;
  params.standoff_min_m = task.standoff_min_m;
  params.standoff_max_m = task.standoff_max_m;
  params.min_height_m = task.goal_min_height_m;
  return GeometricTaskScorer(std::move(g), params);
}

// AnchorInit for the task: p_fnc on the line to p_tgt, mid-way through the standoff range.
inline Pose goal_anchor(const TaskSpec& task, const GoalSearchSettings& s) {
  AnchorOptions anchor_options;
  anchor_options.standoff_m = s.anchor_standoff_m > 0
                                  ? s.anchor_standoff_m
                                  : 0.5 * (task.standoff_min_m + task.standoff_max_m);
  return anchor_init(task.T_world_object_start, {task.p_fnc, task.d_fnc}, task.p_tgt_world,
                     anchor_options);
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

// Algorithm 1 with any proposer and scorer (the VLM ones among them).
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
template <typename Progress = std::function<void(int, int)>>
GoalSearchOutcome search_goal_pose(
    const TaskSpec& task, const GoalSearchSettings& s, Progress&& progress = [](int, int) {}) {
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

// ---- 2: grasp candidates ----

struct GraspSettings {
  int candidates_wanted = 5;
  int max_attempts = 300;
  double time_budget_s = 60.0;
  int num_threads = 0;
  std::uint64_t seed = 1;
  double goal_table_clearance_m = 0.005;  // hand capsules above the table with the object at T*
};

struct GraspOutcome {
  std::vector<GraspCandidate> grasps;
  SynthesisStats stats;
  std::string reason;
  int rejected_at_goal = 0;  // feasible at the start, but the hand would hit the table at T*
};

// The lowest point of the hand's collision capsules with the palm at T_world_palm.
inline double lowest_hand_point(const LeapHand& hand, const Pose& T_world_palm,
                                const Eigen::VectorXd& q) {
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(q, T_world_palm, s);
  double lowest = 1e9;
  for (const auto& c : hand.collision_capsules()) {
    const Pose& T = s.T_world_link[static_cast<std::size_t>(c.link)];
    lowest = std::min({lowest, (T * c.a_link).z() - c.radius, (T * c.b_link).z() - c.radius});
  }
  return lowest;
}

template <typename Progress = std::function<void(int, int)>>
GraspOutcome synthesize_grasps(
    const TaskSpec& task, const LeapHand& hand, const Pose& T_world_object_goal,
    const GraspSettings& s, Progress&& progress = [](int, int) {}) {
  const Composite sdf = object_sdf(task);
  const auto bounds = bounds_of(part_corners(task.all_object_parts()));
  SynthesisOptions o;
  o.candidates_wanted = s.candidates_wanted;
  o.max_attempts = s.max_attempts;
  o.time_budget_s = s.time_budget_s;
  o.num_threads = s.num_threads;
  o.seed = s.seed;
  // The table in the object frame at the (upright) start pose.
  o.problem.table_height_m = -task.T_world_object_start.translation().z();
  const ActuationSpec act{task.p_act, task.d_act, task.actuation_fingers,
                          task.actuation_finger_excluded_from_force_closure};
  GraspOutcome out;
  // Ask for more than wanted: some are dropped by the goal-pose check below.
  o.candidates_wanted = 2 * s.candidates_wanted;
  FunctionalGraspSynthesizer<Composite> synth(hand, sdf, bounds, act, o);
  const auto result = synth.run([&](const SynthesisStats& st, int found) {
    progress(std::min(found, o.candidates_wanted), o.candidates_wanted);
    (void)st;
    return false;
  });
  out.stats = result.stats;
  out.reason = result.reason;
  for (const auto& g : result.candidates) {
    if (lowest_hand_point(hand, T_world_object_goal * g.T_object_palm, g.q) <
        s.goal_table_clearance_m) {
      ++out.rejected_at_goal;
      continue;
    }
    if (static_cast<int>(out.grasps.size()) < s.candidates_wanted) out.grasps.push_back(g);
  }
  if (out.grasps.empty() && out.reason.empty())
    out.reason = std::to_string(out.rejected_at_goal) +
                 " candidates were found, but with the object at the goal pose each would put "
                 "the hand into the table";
  return out;
}

inline PrimitiveCandidate to_primitive_candidate(const GraspCandidate& g) {
  return {g.T_object_palm, g.q, g.actuation_finger};
}

// ---- 3: evaluation ----

inline PrimitiveTask make_primitive_task(const TaskSpec& task, const Pose& T_goal) {
  PrimitiveTask t;
  t.T_world_object_goal = T_goal;
  t.p_act_object = task.p_act;
  t.d_act_object = task.d_act;
  return t;
}

// The reward's tilt allowance grows by the tilt the goal itself needs (aiming a tool often means
// tipping it), so that only tilting beyond the goal's counts against lifting.
inline double goal_tilt_rad(const TaskSpec& task, const Pose& T_goal) {
  const Vector3 up0 = task.T_world_object_start.linear().col(2), up = T_goal.linear().col(2);
  return std::atan2(up0.cross(up).norm(), up0.dot(up));
}

inline RewardParams make_reward_params(const TaskSpec& task, const Pose& T_goal) {
  RewardParams r = task.reward;  // the task's weights and scales
  r.max_tilt_rad += goal_tilt_rad(task, T_goal);
  r.actuation_threshold = task.actuation_threshold;
  r.goal_position_tolerance_m = task.goal_position_tolerance_m;
  r.goal_angle_tolerance_rad = task.goal_angle_tolerance_rad;
  return r;
}

// The hand's home pose: 0.3 m above the object's start, palm level.
inline MujocoSimOptions make_sim_options(const TaskSpec& task) {
  MujocoSimOptions o;
  o.T_world_palm_home = make_pose<double>(
      Matrix3::Identity(), task.T_world_object_start.translation() + Vector3(0, 0, 0.3));
  return o;
}

// n randomised start poses drawn as PrimitiveEnv draws them (StartPoseSampler), from their own
// seed.
inline std::vector<Pose> trial_start_poses(const TaskSpec& task, int n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  StartPoseSampler sample(task.T_world_object_start, task.start_position_noise_m,
                          task.start_yaw_noise_rad);
  std::vector<Pose> out;
  for (int i = 0; i < n; ++i) out.push_back(sample(gen));
  return out;
}

struct Trial {
  Pose T_world_object_start = Pose::Identity();
  std::size_t candidate = 0;
  Eigen::VectorXd action = Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize);
};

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

// Runs every trial (seeded by its index) on num_threads threads, one simulator each; results in
// trial order, independent of the thread count.
inline std::vector<EpisodeResult> evaluate(const std::shared_ptr<const MujocoModel>& model,
                                           const TaskSpec& task, const LeapHand& hand,
                                           const GraspMoveActuatePrimitive& primitive,
                                           const std::vector<PrimitiveCandidate>& candidates,
                                           const Pose& T_goal, const std::vector<Trial>& trials,
                                           int num_threads,
                                           const std::function<void(int)>& on_done = {}) {
  std::vector<EpisodeResult> out(trials.size());
  const PrimitiveTask pt = make_primitive_task(task, T_goal);
  const RewardParams rp = make_reward_params(task, T_goal);
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  parallel_for_chunks(trials.size(), num_threads, [&](std::size_t b, std::size_t e, int) {
    MujocoSim sim(model, make_sim_options(task));
    for (std::size_t i = b; i < e; ++i) {
      const Trial& t = trials[i];
      sim.reset(t.T_world_object_start, 1000 + i);
      out[i] = execute_primitive(sim, hand, primitive, candidates.at(t.candidate),
                                 decode_action(t.action), pt, rp);
      const int n = ++done;
      if (on_done) {
        std::lock_guard lock(progress_mutex);
        on_done(n);
      }
    }
  });
  return out;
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

// The best summary: highest success rate, then highest mean reward; the first on a tie.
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

inline CandidateChoice choose_candidate(const std::shared_ptr<const MujocoModel>& model,
                                        const TaskSpec& task, const LeapHand& hand,
                                        const GraspMoveActuatePrimitive& primitive,
                                        const std::vector<PrimitiveCandidate>& candidates,
                                        const std::vector<Eigen::VectorXd>& actions,
                                        const Pose& T_goal, int validation_starts,
                                        std::uint64_t seed, int num_threads) {
  if (candidates.empty() || candidates.size() != actions.size())
    throw Error("choose_candidate: " + std::to_string(candidates.size()) + " candidates and " +
                std::to_string(actions.size()) + " actions (need one action per candidate)");
  if (validation_starts < 1)
    throw Error("choose_candidate: validation_starts must be >= 1 (got " +
                std::to_string(validation_starts) + ")");
  const auto starts = trial_start_poses(task, validation_starts, seed);
  std::vector<Trial> trials;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (const Pose& s : starts) trials.push_back({s, c, actions[c]});
  const auto episodes =
      evaluate(model, task, hand, primitive, candidates, T_goal, trials, num_threads);
  CandidateChoice out;
  out.validation = summarise_per_candidate(episodes, candidates.size());
  out.chosen = best_candidate(out.validation);
  return out;
}

}  // namespace codex::mujoco
