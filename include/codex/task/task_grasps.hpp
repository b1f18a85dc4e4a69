// Stage 2 of the pipeline for a FunctionalTask: functional grasp candidates (Eq. 1) on the object's
// SDF with the table under it, kept only if the hand also clears the table with the object at the
// goal pose T*.
#pragma once

#include <codex/primitive/squeeze.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/task/functional_task.hpp>

#include <algorithm>
#include <functional>

namespace codex {

struct GraspSettings {
  int candidates_wanted = 5;
  int max_attempts = 300;
  double time_budget_s = 60.0;
  int num_threads = 0;
  std::uint64_t seed = 1;
  double goal_table_clearance_m = 0.005;  // hand capsules above the table with the object at T*
};

template <HandModel Hand>
struct BasicGraspOutcome {
  std::vector<BasicGraspCandidate<typename Hand::Finger>> grasps;
  SynthesisStats stats;
  std::string reason;
  int rejected_at_goal = 0;  // feasible at the start, but the hand would hit the table at T*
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

// progress(found, wanted) as candidates are found.
template <HandModel Hand, typename Progress = std::function<void(int, int)>>
BasicGraspOutcome<Hand> synthesize_grasps(
    const BasicFunctionalTask<Hand>& task, const Hand& hand, const Pose& T_world_object_goal,
    const GraspSettings& s, Progress&& progress = [](int, int) {}) {
  const Composite sdf = object_sdf(task);
  const auto bounds = bounds_of(part_corners(task.all_object_parts()));
  SynthesisOptions o;
  o.max_attempts = s.max_attempts;
  o.time_budget_s = s.time_budget_s;
  o.num_threads = s.num_threads;
  o.seed = s.seed;
  // The table in the object frame at the (upright) start pose.
  o.problem.table_height_m = -task.T_world_object_start.translation().z();
  // Ask for more than wanted: some are dropped by the goal-pose check below.
  o.candidates_wanted = 2 * s.candidates_wanted;
  BasicGraspOutcome<Hand> out;
  FunctionalGraspSynthesizer<Composite, Hand> synth(hand, sdf, bounds, task.actuation, o);
  const auto result = synth.run([&](const SynthesisProgress& p) {
    progress(std::min(p.found, o.candidates_wanted), o.candidates_wanted);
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

template <HandModel Hand = LeapHand>
BasicPrimitiveCandidate<Hand> to_primitive_candidate(
    const BasicGraspCandidate<typename Hand::Finger>& g) {
  return {g.T_object_palm, g.q, g.actuation_finger, {}};
}

// The candidates as the Analytical baseline executes them (and the policy starts from): each with
// its squeeze on the task's object (squeeze.hpp). The acting finger is held press_clearance_m off
// the mechanism only when the task's grasps hold without it (actuation.exclude_from_force_closure);
// otherwise it is part of the grasp's force closure and rests at its contact until the press.
template <HandModel Hand>
std::vector<BasicPrimitiveCandidate<Hand>> with_squeeze(
    const BasicFunctionalTask<Hand>& task, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    std::vector<BasicPrimitiveCandidate<Hand>> candidates, SqueezeOptions options = {}) {
  const Composite sdf = object_sdf(task);
  if (!task.actuation.exclude_from_force_closure) options.press_clearance_m = 0.0;
  for (auto& c : candidates) c = with_squeeze(primitive, sdf, std::move(c), options);
  return candidates;
}

}  // namespace codex
