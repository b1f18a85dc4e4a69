// Stage 2 of the pipeline for a FunctionalTask: functional grasp candidates (Eq. 1) on the object's
// SDF with the table under it, for each way of holding the tool the task leaves open (with the
// acting finger in the grasp's force closure, and without), kept only if the hand also clears the
// table with the object at the goal pose T*.
#pragma once

#include <codex/primitive/squeeze.hpp>
#include <codex/seed_offsets.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/synthesis/synthesizer_instances.hpp>
#include <codex/task/functional_task.hpp>
#include <codex/task/task_squeeze.hpp>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

namespace codex {

struct GraspSettings {
  int candidates_wanted = 5;  // for each of the task's force-closure options
  int max_attempts = 300;     // per option
  double time_budget_s = 60.0;  // per option
  int num_threads = 0;
  std::uint64_t seed = 1;
  double goal_table_clearance_m = 0.005;  // hand capsules above the table with the object at T*
  // The local solver: NLopt's SLSQP, or kCodexSqp in its fast setting (use_fast_codex_sqp).
  SynthesisSolver solver = SynthesisSolver::kNloptSlsqp;
};

// What synthesis gave for one of the task's force-closure options.
struct GraspOptionOutcome {
  bool exclude_from_force_closure = false;
  int kept = 0;              // candidates of this option in BasicGraspOutcome::grasps
  int rejected_at_goal = 0;  // feasible at the start, but the hand would hit the table at T*
  SynthesisStats stats;
  std::string reason;  // why it found none, if it did not
};

template <HandModel Hand>
struct BasicGraspOutcome {
  // Option by option, in the order of the task's force_closure_options; each candidate says
  // which (holds_without_actuation_finger) and which finger presses.
  std::vector<BasicGraspCandidate<typename Hand::Finger>> grasps;
  SynthesisStats stats;  // summed over the options
  std::string reason;    // why there are none, if there are none
  int rejected_at_goal = 0;
  std::vector<GraspOptionOutcome> options;
};
using GraspOutcome = BasicGraspOutcome<LeapHand>;

// The lowest point of the hand's collision capsules with the palm at T_world_palm.
template <HandModel Hand>
double lowest_hand_point(const Hand& hand, const Pose& T_world_palm, const Eigen::VectorXd& q) {
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(q, T_world_palm, s);
  double lowest = 1e9;
  for (const auto& c : hand.collision_capsules()) {
    const Pose& T = s.T_world_link[static_cast<std::size_t>(c.link)];
    lowest = std::min({lowest, (T * c.a_link).z() - c.radius, (T * c.b_link).z() - c.radius});
  }
  return lowest;
}

// The synthesis options synthesize_grasps uses for a task (before each option's seed): the
// settings' budget, the table under the object at its start pose, the task's hand-tool friction
// for the force-closure cones, twice the candidates wanted (some fail the goal-pose check), and the
// settings' solver.
template <HandModel Hand>
SynthesisOptions grasp_synthesis_options(const BasicFunctionalTask<Hand>& task,
                                         const GraspSettings& s) {
  SynthesisOptions o;
  o.max_attempts = s.max_attempts;
  o.time_budget_s = s.time_budget_s;
  o.num_threads = s.num_threads;
  o.seed = s.seed;
  // The table in the object frame at the (upright) start pose.
  o.problem.table_height_m = -task.T_world_object_start.translation().z();
  o.problem.friction.mu = task.contact_friction;
  o.candidates_wanted = 2 * s.candidates_wanted;
  use_synthesis_solver(o, s.solver);
  return o;
}

// Candidates for each of the task's force-closure options (task.force_closure_options), every one
// with the fingers the task allows (every finger unless its file restricts them; synthesis's
// restarts take them in turn): up to candidates_wanted per option. The pipeline's choice among
// them is a short physical check (codex/eval/grasp_screening.hpp), not a setting of the task.
// progress(found, wanted) as candidates are found, over all the options.
template <HandModel Hand, typename Progress = std::function<void(int, int)>>
BasicGraspOutcome<Hand> synthesize_grasps(
    const BasicFunctionalTask<Hand>& task, const Hand& hand, const Pose& T_world_object_goal,
    const GraspSettings& s, Progress&& progress = [](int, int) {}) {
  if (task.force_closure_options.empty())
    detail::throw_bad_argument("FunctionalTask::force_closure_options", "empty",
                               "must hold at least one option (false, true or both)");
  const Composite sdf = object_sdf(task);
  const auto bounds = bounds_of(part_corners(task.all_object_parts()));
  SynthesisOptions o = grasp_synthesis_options(task, s);
  const int n_options = static_cast<int>(task.force_closure_options.size());
  const int wanted_overall = n_options * o.candidates_wanted;
  BasicGraspOutcome<Hand> out;
  for (int k = 0; k < n_options; ++k) {
    auto actuation = task.actuation;
    actuation.exclude_from_force_closure = task.force_closure_options[static_cast<std::size_t>(k)];
    // The first option keeps the run's seed (a one-option task synthesises with it alone); the others
    // their own restarts.
    o.seed = s.seed + kForceClosureOptionSeed * static_cast<std::uint64_t>(k);
    FunctionalGraspSynthesizer<Composite, Hand> synth(hand, sdf, bounds, actuation, o);
    const int found_before = k * o.candidates_wanted;
    const auto result = synth.run([&](const SynthesisProgress& p) {
      progress(found_before + std::min(p.found, o.candidates_wanted), wanted_overall);
    });
    GraspOptionOutcome option;
    option.exclude_from_force_closure = actuation.exclude_from_force_closure;
    option.stats = result.stats;
    option.reason = result.reason;
    for (const auto& g : result.candidates) {
      if (lowest_hand_point(hand, T_world_object_goal * g.T_object_palm, g.q) <
          s.goal_table_clearance_m) {
        ++option.rejected_at_goal;
        continue;
      }
      if (option.kept < s.candidates_wanted) {
        out.grasps.push_back(g);
        ++option.kept;
      }
    }
    if (option.kept == 0 && option.reason.empty())
      option.reason = std::to_string(option.rejected_at_goal) +
                      " candidates were found, but with the object at the goal pose each would "
                      "put the hand into the table";
    out.stats += result.stats;
    out.rejected_at_goal += option.rejected_at_goal;
    out.options.push_back(option);
  }
  if (out.grasps.empty())
    for (const auto& option : out.options)
      out.reason += std::string(out.reason.empty() ? "" : "; ") +
                    (option.exclude_from_force_closure ? "holding without the acting finger: "
                                                       : "holding with the acting finger: ") +
                    option.reason;
  return out;
}

template <HandModel Hand = LeapHand>
BasicPrimitiveCandidate<Hand> to_primitive_candidate(
    const BasicGraspCandidate<typename Hand::Finger>& g) {
  return {g.T_object_palm, g.q, g.actuation_finger, {}, g.holds_without_actuation_finger};
}

}  // namespace codex
