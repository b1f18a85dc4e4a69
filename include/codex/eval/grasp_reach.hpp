// The grasp for a start: among the kept candidates, in the pipeline's order of preference, the
// first whose palm poses the arm can take when the object starts there.
//
// A candidate's grasp is fixed in the object's frame, so where the object starts (20 x 20 cm, yaw
// +-45 degrees in the development tasks) decides where the palm must go: a grasp the arm takes at
// one yaw can ask for a wrist orientation past the Panda's joint limits at another. On the arm most
// trials that stopped before the first target did so because no configuration took the pre-grasp
// pose of the one candidate the policy used (benchmarks/README.md, "Planned free motions on the
// arm"). A real pipeline, which perceives the object's pose before it grasps, chooses the grasp for
// that pose; so does this one: the pipeline's order (the grasp choice's graded order on validation
// starts, or the screening's) is kept, and a candidate is passed over for a start when the arm
// cannot take its pre-grasp and the approach from it, or its palm at the goal pose.
//
// The check asks what the arm's planned motion needs (BasicArmPlanner::reaches_palm_path, given as
// a PalmReachCheck): a configuration at the pre-grasp, in the workspace and clear of the obstacles,
// from which continuous IK takes every palm target of the approach and the close, as the motion to
// the pre-grasp must end in; and one at the palm's goal pose. It is necessary for the trial, not
// sufficient: the planner may still find no path to that configuration, and the residual moves
// the palm by up to its bounds.
#pragma once

#include <codex/eval/evaluation.hpp>
#include <codex/primitive/primitive.hpp>

#include <algorithm>
#include <cstddef>
#include <functional>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace codex {

// The palm poses a candidate's grasp asks of the arm from one start, with no residual.
struct GraspPalmPoses {
  Pose pre_grasp = Pose::Identity();  // the end of stage 1 (behind the grasp)
  // The palm targets of stages 2-3 (the approach and the close), in order: the path the arm
  // follows from the pre-grasp.
  std::vector<Pose> approach;
  Pose grasp = Pose::Identity();    // the end of stage 2 (where the hand closes)
  Pose at_goal = Pose::Identity();  // the palm with the object at the goal pose
};

template <HandModel Hand>
GraspPalmPoses grasp_palm_poses(const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                const BasicPrimitiveCandidate<Hand>& candidate,
                                const Pose& T_world_object_start, const Pose& T_world_object_goal,
                                const Pose& T_world_palm_home) {
  require_rigid("T_world_object_goal", T_world_object_goal);
  GraspPalmPoses out;
  bool pre = false, grasp = false;
  for (const PrimitiveTarget& t :
       primitive.plan(candidate, {}, T_world_object_start, T_world_palm_home,
                      Eigen::VectorXd::Zero(Hand::kNumJoints))) {
    if (t.stage == PrimitiveStage::kPreContact) {
      out.pre_grasp = t.T_world_palm, pre = true;
      continue;
    }
    out.approach.push_back(t.T_world_palm);
    if (t.stage == PrimitiveStage::kApproach) out.grasp = t.T_world_palm, grasp = true;
  }
  if (!pre || !grasp)
    throw Error("grasp_palm_poses: the primitive's plan has no pre-contact or approach target");
  out.at_goal = T_world_object_goal * candidate.T_object_palm;
  return out;
}

// Which of a candidate's palm paths the arm takes from a start.
struct GraspReach {
  bool approach = false;  // the pre-grasp, and the approach and the close from it
  bool at_goal = false;   // the palm at the goal pose
  std::string why;        // the first path refused and its reason, when !ok()
  bool ok() const { return approach && at_goal; }
};

// Checks the two paths in the order the trial reaches them and stops at the first refused.
inline GraspReach check_grasp_reach(const GraspPalmPoses& poses, const PalmReachCheck& reaches) {
  if (!reaches) throw Error("check_grasp_reach: no reach check");
  GraspReach out;
  std::string why;
  std::vector<Pose> path;
  path.reserve(1 + poses.approach.size());
  path.push_back(poses.pre_grasp);
  path.insert(path.end(), poses.approach.begin(), poses.approach.end());
  if (!(out.approach = reaches(path, &why))) {
    out.why = "the pre-grasp and the approach from it: " + why;
    return out;
  }
  if (!(out.at_goal = reaches(std::span<const Pose>(&poses.at_goal, 1), &why)))
    out.why = "the palm at the goal: " + why;
  return out;
}

// The candidates in the graded order of their summaries (best first; a tie keeps the lower
// index, as best_candidate does): the preference the per-start choice walks.
inline std::vector<std::size_t> graded_order(const std::vector<EvaluationSummary>& per_candidate) {
  std::vector<std::size_t> order(per_candidate.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return graded_better(per_candidate[a], per_candidate[b]);
  });
  return order;
}

// The grasp for each start.
struct PerStartChoice {
  std::vector<std::size_t> candidate;  // one per start
  // Per start: whether the candidate chosen is one the arm reaches (false: no candidate is, and
  // the first in the order is used, so the trial is expected to stop on the arm).
  std::vector<bool> reachable;
  // How many reach checks ran (two paths per candidate tried, one when the first is refused).
  std::size_t checks = 0;
  std::size_t unreachable_starts() const {
    return static_cast<std::size_t>(std::count(reachable.begin(), reachable.end(), false));
  }
};

// For every start, the first candidate in `order` whose approach and palm at the goal the arm
// takes; the first in the order when none does. `order` holds each candidate index at most
// once (a subset is allowed: the candidates left out are never chosen).
template <HandModel Hand>
PerStartChoice choose_per_start(const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                const std::vector<std::size_t>& order,
                                const std::vector<Pose>& starts, const Pose& T_world_object_goal,
                                const Pose& T_world_palm_home, const PalmReachCheck& reaches) {
  if (order.empty()) throw Error("choose_per_start: the order names no candidate");
  std::vector<bool> seen(candidates.size(), false);
  for (std::size_t c : order) {
    if (c >= candidates.size())
      throw Error("choose_per_start: the order names candidate " + std::to_string(c) + " of " +
                  std::to_string(candidates.size()));
    if (seen[c])
      throw Error("choose_per_start: the order names candidate " + std::to_string(c) + " twice");
    seen[c] = true;
  }
  if (!reaches) throw Error("choose_per_start: no reach check");
  PerStartChoice out;
  out.candidate.reserve(starts.size());
  out.reachable.reserve(starts.size());
  for (const Pose& start : starts) {
    std::optional<std::size_t> chosen;
    for (std::size_t c : order) {
      std::size_t checks = 0;
      const PalmReachCheck counted = [&](std::span<const Pose> path, std::string* why) {
        ++checks;
        return reaches(path, why);
      };
      const GraspReach r = check_grasp_reach(
          grasp_palm_poses(primitive, candidates[c], start, T_world_object_goal, T_world_palm_home),
          counted);
      out.checks += checks;
      if (r.ok()) {
        chosen = c;
        break;
      }
    }
    out.candidate.push_back(chosen.value_or(order.front()));
    out.reachable.push_back(chosen.has_value());
  }
  return out;
}

// PrimitiveEnvConfig::candidate_reachable for these candidates: candidate c's palm paths from a
// start pass the check. The primitive must outlive the predicate; the candidates are copied.
template <HandModel Hand>
std::function<bool(std::size_t, const Pose&)> reach_predicate(
    const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    std::vector<BasicPrimitiveCandidate<Hand>> candidates, const Pose& T_world_object_goal,
    const Pose& T_world_palm_home, PalmReachCheck reaches) {
  if (!reaches) throw Error("reach_predicate: no reach check");
  require_rigid("T_world_object_goal", T_world_object_goal);
  require_rigid("T_world_palm_home", T_world_palm_home);
  return [&primitive, candidates = std::move(candidates), T_world_object_goal, T_world_palm_home,
          reaches = std::move(reaches)](std::size_t c, const Pose& start) {
    if (c >= candidates.size())
      throw Error("reach_predicate: candidate " + std::to_string(c) + " of " +
                  std::to_string(candidates.size()));
    return check_grasp_reach(grasp_palm_poses(primitive, candidates[c], start, T_world_object_goal,
                                              T_world_palm_home),
                             reaches)
        .ok();
  };
}

}  // namespace codex
