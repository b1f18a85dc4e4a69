// Planned arm motion: the Panda's joint-space path from a start configuration to a goal
// configuration or palm pose, found by OMPL's RRT-Connect (Kuffner and LaValle, 2000) among the
// scene's obstacles, shortened by OMPL's path simplifier, checked state by state, and timed within
// the Panda's velocity and acceleration limits.
//
//   ArmPlanningScene   the table top, obstacle boxes (the target scenery), the hand's joints held
//                      during the motion, and a carried tool as boxes in the palm frame
//   ArmPlanner         is_valid(q): the workspace check (arm_workspace.hpp: the arm's capsules and
//                      flange above the table top, the hand no deeper than its allowance) and FCL
//                      collision of the arm's capsules, the hand's capsules and the carried tool
//                      with the obstacles, each with the scene's clearance; plan(q_start, q_goal);
//                      plan_to_palm(q_start, T_world_palm) (IK from the start and from further
//                      seeds, the valid solution nearest the start)
//   ArmPlan            ok or why not (the reason named, before anything moves), the waypoints, and
//                      the timed trajectory: position(t) within the limits, at rest at each
//                      waypoint
//
// The arm's links are not checked against each other or the hand (the Panda's own self-collision
// reflex covers that on the robot). Needs OMPL (codex::ompl; Debian libompl-dev). Each plan's
// sampling (the planner's, its state sampler's and the simplifier's generators) is seeded from
// ArmPlannerOptions::ik_seed and the start and goal configurations, so that a plan depends on its
// inputs alone, not on how many plans ran before it or on which thread.
#pragma once

#include <codex/geometry/collision.hpp>
#include <codex/geometry/scene_box.hpp>
#include <codex/kinematics/arm_workspace.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace codex {

namespace detail {

// OMPL's planner, state sampler and path simplifier with their generators seeded (OMPL seeds each
// from a process-wide sequence otherwise, so plans on several threads would depend on the order).
class SeededRealVectorSampler : public ompl::base::RealVectorStateSampler {
 public:
  SeededRealVectorSampler(const ompl::base::StateSpace* space, std::uint_fast32_t seed)
      : ompl::base::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};
class SeededRrtConnect : public ompl::geometric::RRTConnect {
 public:
  SeededRrtConnect(const ompl::base::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : ompl::geometric::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};
class SeededPathSimplifier : public ompl::geometric::PathSimplifier {
 public:
  SeededPathSimplifier(const ompl::base::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : ompl::geometric::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

// A seed from the configurations' bits (FNV-1a).
inline std::uint_fast32_t plan_seed(std::uint64_t base, const Vector7& a, const Vector7& b) {
  std::uint64_t h = 1469598103934665603ull ^ base;
  for (const Vector7* q : {&a, &b})
    for (int i = 0; i < 7; ++i) {
      std::uint64_t bits;
      const double v = (*q)(i);
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
  return static_cast<std::uint_fast32_t>((h ^ (h >> 32)) & 0xffffffffu);
}

}  // namespace detail

struct ArmPlanningScene {
  ArmWorkspace workspace;           // the table top and the arm's and hand's allowances over it
  std::vector<SceneBox> obstacles;  // world frame
  // More obstacles as exact shapes (world frame), numbered after the boxes: e.g. the task's
  // scenery parts (scenery_shapes, task/scenery_shapes.hpp).
  std::vector<SceneShape> obstacle_shapes;
  double clearance_m = 0.01;  // what the arm, hand and tool keep from every obstacle
  // The hand's joints during the motion (the planner's hand); empty: the hand is not checked.
  Eigen::VectorXd q_hand;
  // A tool held in the hand, as boxes in the palm frame, checked against the obstacles and kept
  // above the table top.
  std::vector<SceneBox> carried_palm;
};

struct ArmPlannerOptions {
  double time_limit_s = 2.0;           // planning gives up after this (no path: the reason says so)
  double check_resolution_rad = 0.01;  // the largest joint step between checked states of an edge
  bool simplify = true;                // shortcut and smooth the path (OMPL's simplifyMax)
  int ik_seeds = 48;  // plan_to_palm, plan_free_motion: random IK seeds after the start itself
  std::uint64_t ik_seed = 1;                       // their generator's seed
  MotionLimits limits = MotionLimits::panda(0.5);  // for the trajectory's timing
  // plan_free_motion: a motion is given at least this times its planned transit's duration at
  // `limits` (FreeMotionPlan::time_scale), so that the arm's motion shaper, at the same limits,
  // has the margin to track it on time; >= 1.
  double timing_margin = 1.25;
};

inline void validate(const ArmPlannerOptions& o) {
  detail::require_positive("ArmPlannerOptions::time_limit_s", o.time_limit_s);
  detail::require_positive("ArmPlannerOptions::check_resolution_rad", o.check_resolution_rad);
  if (o.ik_seeds < 0)
    detail::throw_bad_argument("ArmPlannerOptions::ik_seeds", std::to_string(o.ik_seeds),
                               "must be >= 0");
  if (!(std::isfinite(o.timing_margin) && o.timing_margin >= 1.0))
    detail::throw_bad_argument("ArmPlannerOptions::timing_margin",
                               detail::format_value(o.timing_margin), "must be finite and >= 1");
  for (int i = 0; i < 7; ++i)
    if (!(o.limits.velocity(i) > 0 && o.limits.acceleration(i) > 0))
      detail::throw_bad_argument("ArmPlannerOptions::limits", "joint " + std::to_string(i + 1),
                                 "velocity and acceleration limits must be positive");
}

// Why a plan could not be made.
enum class ArmPlanFailure {
  kNone,
  kInvalidStart,  // the start configuration is outside the limits, the workspace or in collision
  kInvalidGoal,   // the goal configuration is
  kUnreachable,   // the palm pose is farther from the shoulder than the arm reaches
  kNoIkSolution,  // no IK solution in the workspace and free of collision among the seeds
  kNoPath,        // the planner found no path within its time limit
  kTooFast,       // plan_free_motion: every planned motion moves the palm faster than the workspace
                  // allows in the time the motion has (a change of IK branch, typically)
};
inline const char* arm_plan_failure_name(ArmPlanFailure f) {
  switch (f) {
    case ArmPlanFailure::kNone:
      return "none";
    case ArmPlanFailure::kInvalidStart:
      return "invalid start";
    case ArmPlanFailure::kInvalidGoal:
      return "invalid goal";
    case ArmPlanFailure::kUnreachable:
      return "unreachable";
    case ArmPlanFailure::kNoIkSolution:
      return "ik";
    case ArmPlanFailure::kNoPath:
      return "no path";
    case ArmPlanFailure::kTooFast:
      return "too fast";
  }
  return "?";
}

// A planned motion: the waypoints (start first, goal last) and their times; the arm rests at each
// waypoint and between two follows the straight joint-space segment with one trapezoidal speed
// profile scaled so that no joint exceeds its velocity or acceleration limit.
struct ArmPlan {
  ArmPlanFailure failure = ArmPlanFailure::kNone;
  std::string why;  // when !ok(): what was wrong, naming the configuration or pose
  std::vector<Vector7> waypoints;
  std::vector<double> times_s;  // arrival at each waypoint, times_s[0] = 0
  MotionLimits limits = MotionLimits::panda(0.5);
  bool ok() const { return failure == ArmPlanFailure::kNone; }
  double duration_s() const { return times_s.empty() ? 0.0 : times_s.back(); }

  // The joint position at time t (clamped to [0, duration]).
  Vector7 position(double t) const {
    if (waypoints.empty()) return Vector7::Zero();
    if (!(t > 0)) return waypoints.front();
    if (t >= duration_s()) return waypoints.back();
    const auto k = static_cast<std::size_t>(std::upper_bound(times_s.begin(), times_s.end(), t) -
                                            times_s.begin() - 1);
    const Vector7& a = waypoints[k];
    const Vector7& b = waypoints[k + 1];
    return a + segment_fraction(a, b, t - times_s[k]) * (b - a);
  }

  // The time a segment takes at rest at both ends: the path parameter s in [0, 1] moves with the
  // largest speed and acceleration every joint allows (v_i / |dq_i|, a_i / |dq_i|).
  static double segment_duration(const Vector7& a, const Vector7& b, const MotionLimits& m) {
    const auto [v, acc] = segment_limits(a, b, m);
    if (!std::isfinite(v)) return 0.0;
    // A cruise at v when accelerating to it and back covers at most the segment (v^2 / acc <= 1).
    return (v * v <= acc) ? 1.0 / v + v / acc : 2.0 * std::sqrt(1.0 / acc);
  }

 private:
  static std::pair<double, double> segment_limits(const Vector7& a, const Vector7& b,
                                                  const MotionLimits& m) {
    double v = std::numeric_limits<double>::infinity(), acc = v;
    for (int i = 0; i < 7; ++i) {
      const double d = std::abs(b(i) - a(i));
      if (d <= 0) continue;
      v = std::min(v, m.velocity(i) / d);
      acc = std::min(acc, m.acceleration(i) / d);
    }
    return {v, acc};
  }
  double segment_fraction(const Vector7& a, const Vector7& b, double tau) const {
    const auto [v, acc] = segment_limits(a, b, limits);
    if (!std::isfinite(v)) return 1.0;
    const double T = segment_duration(a, b, limits);
    if (v * v <= acc) {  // accelerate to v, cruise, decelerate
      const double ta = v / acc;
      if (tau < ta) return 0.5 * acc * tau * tau;
      if (tau < T - ta) return 0.5 * acc * ta * ta + v * (tau - ta);
      const double r = T - tau;
      return 1.0 - 0.5 * acc * r * r;
    }
    const double half = 0.5 * T;  // a triangle: accelerate to half way, then decelerate
    if (tau < half) return 0.5 * acc * tau * tau;
    const double r = T - tau;
    return 1.0 - 0.5 * acc * r * r;
  }
};

// A free motion within a primitive (stage 1's approach to the pre-grasp pose; stage 4's carry to
// the goal): the times of the palm targets it spans, where it ends, the palm targets that follow it
// (taken by continuous IK from the motion's end configuration, which is chosen so that it can take
// them), and an optional straight lift first (the carry: the tool off the table before the transit
// is planned, so that the carried tool starts clear of it).
struct FreeMotionRequest {
  std::vector<double> times_s;  // each target's time from the motion's start; increasing, > 0
  Pose T_world_palm_end = Pose::Identity();
  std::vector<Pose> then_palm;  // the palm targets after the motion, in order
  // The motion's own palm targets (the primitive's straight interpolation), one per time, or
  // none: continuous IK along them is one way to the end configuration.
  std::vector<Pose> palm_path;
  double lift_m = 0.0;          // the palm first rises straight up by this (0: no lift), <= 0.2 m
  double lift_fraction = 0.25;  // of the motion's time the lift takes, in (0, 1)
};

// The joint targets of a free motion, one per target of FreeMotionRequest::times_s: the lift's by
// continuous IK, then the planned transit's, its timed path stretched over the rest of the motion's
// time. When its timing at the planner's limits (times ArmPlannerOptions::timing_margin) needs
// longer than the motion gives, time_scale > 1 says by how much: the backend then takes each of
// the motion's commands time_scale times as long as the primitive's schedule says (its targets
// are unchanged). Without it the targets came faster than the arm's limits let it follow, and the
// arm arrived at the pre-grasp pose up to 15 cm late, still moving as the fingers closed.
struct FreeMotionPlan {
  ArmPlanFailure failure = ArmPlanFailure::kNone;
  std::string why;
  std::vector<Vector7> joint_targets;
  Vector7 q_end = Vector7::Zero();  // the chosen end configuration
  double transit_duration_s = 0.0;  // the planned transit's duration at the planner's limits
  double transit_time_s = 0.0;      // the time the motion gives it
  double time_scale = 1.0;          // >= 1: how much longer than scheduled each command takes
  bool planned = false;             // false: the straight joint segment was free, no search
  bool ok() const { return failure == ArmPlanFailure::kNone; }
};

inline void validate(const FreeMotionRequest& r) {
  if (r.times_s.empty())
    detail::throw_bad_argument("FreeMotionRequest::times_s", "empty",
                               "must hold the motion's targets");
  double previous = 0.0;
  for (std::size_t k = 0; k < r.times_s.size(); ++k) {
    if (!(std::isfinite(r.times_s[k]) && r.times_s[k] > previous))
      detail::throw_bad_argument("FreeMotionRequest::times_s[" + std::to_string(k) + "]",
                                 detail::format_value(r.times_s[k]),
                                 "must be finite and increase from 0");
    previous = r.times_s[k];
  }
  require_rigid("FreeMotionRequest::T_world_palm_end", r.T_world_palm_end);
  for (std::size_t k = 0; k < r.then_palm.size(); ++k)
    require_rigid("FreeMotionRequest::then_palm[" + std::to_string(k) + "]", r.then_palm[k]);
  if (!r.palm_path.empty() && r.palm_path.size() != r.times_s.size())
    detail::throw_bad_argument(
        "FreeMotionRequest::palm_path", std::to_string(r.palm_path.size()) + " poses",
        "must be empty or one per time (" + std::to_string(r.times_s.size()) + ")");
  if (!(r.lift_m >= 0.0 && r.lift_m <= 0.2))
    detail::throw_bad_argument("FreeMotionRequest::lift_m", detail::format_value(r.lift_m),
                               "must be in [0, 0.2] m");
  if (!(r.lift_fraction > 0.0 && r.lift_fraction < 1.0))
    detail::throw_bad_argument("FreeMotionRequest::lift_fraction",
                               detail::format_value(r.lift_fraction), "must be in (0, 1)");
}

// Hand: the hand on the flange (its capsules are checked with ArmPlanningScene::q_hand).
template <HandModel Hand>
class BasicArmPlanner {
 public:
  BasicArmPlanner(PalmIk ik, ArmPlanningScene scene, ArmPlannerOptions options = {})
      : ik_(std::move(ik)), scene_(std::move(scene)), options_(options) {
    validate(scene_.workspace);
    validate(options_);
    if (!(scene_.clearance_m >= 0) || !std::isfinite(scene_.clearance_m))
      detail::throw_bad_argument("ArmPlanningScene::clearance_m",
                                 detail::format_value(scene_.clearance_m), "must be finite, >= 0");
    for (std::size_t k = 0; k < scene_.obstacles.size(); ++k)
      check_box("ArmPlanningScene::obstacles[" + std::to_string(k) + "]", scene_.obstacles[k]);
    for (std::size_t k = 0; k < scene_.carried_palm.size(); ++k)
      check_box("ArmPlanningScene::carried_palm[" + std::to_string(k) + "]",
                scene_.carried_palm[k]);
    if (scene_.q_hand.size() != 0 &&
        (scene_.q_hand.size() != Hand::kNumJoints || !scene_.q_hand.allFinite()))
      detail::throw_bad_argument("ArmPlanningScene::q_hand", detail::format_value(scene_.q_hand),
                                 "must be empty or the hand's " + std::to_string(Hand::kNumJoints) +
                                     " finite joint angles");
    // The arm's capsules, each inflated by the clearance: a collision is closer than it.
    for (const auto& c : panda_link_capsules()) arm_.push_back(make_capsule(c));
    if (scene_.q_hand.size() != 0)
      for (const auto& c : hand_.collision_capsules()) hand_capsules_.push_back(make_capsule(c));
    for (const auto& b : scene_.obstacles)
      obstacles_.push_back({std::make_shared<fcl::Boxd>(2.0 * b.half_extents_m), b.T_frame_box});
    for (std::size_t k = 0; k < scene_.obstacle_shapes.size(); ++k) {
      const SceneShape& o = scene_.obstacle_shapes[k];
      if (!o.geometry)
        detail::throw_bad_argument("ArmPlanningScene::obstacle_shapes[" + std::to_string(k) + "]",
                                   "no geometry", "must hold a collision shape");
      require_rigid("ArmPlanningScene::obstacle_shapes[" + std::to_string(k) + "].T_world_shape",
                    o.T_world_shape);
      obstacles_.push_back({o.geometry, o.T_world_shape});
    }
    for (const auto& b : scene_.carried_palm)
      carried_.push_back({std::make_shared<fcl::Boxd>(2.0 * b.half_extents_m +
                                                      Vector3::Constant(2 * scene_.clearance_m)),
                          b.T_frame_box});
  }

  const PalmIk& ik() const { return ik_; }
  const ArmPlanningScene& scene() const { return scene_; }
  const ArmPlannerOptions& options() const { return options_; }

  // Whether the arm may be at q: within the joint limits, in the workspace, and every capsule of
  // the arm and the hand and every box of the carried tool at least the clearance from every
  // obstacle. `why`, when given, says what was wrong.
  bool is_valid(const Vector7& q, std::string* why = nullptr) const {
    const auto fail = [&](std::string w) {
      if (why) *why = std::move(w);
      return false;
    };
    if (!q.allFinite()) return fail("a joint angle is not finite");
    for (int i = 0; i < 7; ++i)
      if (q(i) < PandaLimits::kQMin[i] || q(i) > PandaLimits::kQMax[i])
        return fail("joint " + std::to_string(i + 1) + " = " + detail::format_value(q(i), 4) +
                    " rad is outside the Panda's limits");
    const WorkspaceCheck inside = check_arm_configuration(
        scene_.workspace, ik_, q, scene_.q_hand.size() ? &hand_ : nullptr, scene_.q_hand);
    if (!inside.ok()) return fail(inside.why);
    if (obstacles_.empty() && carried_.empty()) return true;
    KinematicState s = ik_.arm().tree().make_state();
    ik_.arm().tree().forward_kinematics(q, ik_.options().T_world_base, s);
    const Pose T_world_palm = s.T_world_link[static_cast<std::size_t>(ik_.arm().flange_link())] *
                              ik_.arm().T_flange_hand();
    for (std::size_t k = 0; k < arm_.size(); ++k)
      if (const auto o = hit(*arm_[k].geometry, s.T_world_link[arm_[k].link] * arm_[k].T_link))
        return fail("arm link " + std::to_string(arm_[k].link) +
                    " within the clearance of obstacle " + std::to_string(*o));
    if (!hand_capsules_.empty()) {
      KinematicState hs = hand_.tree().make_state();
      hand_.tree().forward_kinematics(scene_.q_hand, T_world_palm, hs);
      for (const auto& c : hand_capsules_)
        if (const auto o = hit(*c.geometry, hs.T_world_link[c.link] * c.T_link))
          return fail("the hand within the clearance of obstacle " + std::to_string(*o));
    }
    for (std::size_t k = 0; k < carried_.size(); ++k) {
      const Pose T = T_world_palm * carried_[k].second;
      if (const auto o = hit(*carried_[k].first, T))
        return fail("the carried tool within the clearance of obstacle " + std::to_string(*o));
      const Vector3 h = scene_.carried_palm[k].half_extents_m;
      double lowest = std::numeric_limits<double>::infinity();
      for (int c = 0; c < 8; ++c)
        lowest = std::min(lowest, (T * Vector3((c & 1 ? 1 : -1) * h.x(), (c & 2 ? 1 : -1) * h.y(),
                                               (c & 4 ? 1 : -1) * h.z()))
                                      .z());
      if (lowest < scene_.workspace.table_top_z_m)
        return fail("the carried tool would be " +
                    detail::format_value(scene_.workspace.table_top_z_m - lowest, 4) +
                    " m into the table");
    }
    return true;
  }

  // Every state of the plan's waypoint segments, at the checking resolution, is valid.
  bool path_is_valid(const std::vector<Vector7>& path, std::string* why = nullptr) const {
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const double d = (path[k + 1] - path[k]).cwiseAbs().maxCoeff();
      const int n = std::max(1, static_cast<int>(std::ceil(d / options_.check_resolution_rad)));
      for (int j = 0; j <= n; ++j)
        if (!is_valid(path[k] + (double(j) / n) * (path[k + 1] - path[k]), why)) return false;
    }
    return path.size() != 1 || is_valid(path.front(), why);
  }

  // A collision-free path from q_start to q_goal, or the reason there is none.
  ArmPlan plan(const Vector7& q_start, const Vector7& q_goal) const {
    ArmPlan out;
    out.limits = options_.limits;
    std::string why;
    if (!is_valid(q_start, &why))
      return refused(out, ArmPlanFailure::kInvalidStart, "the start configuration: " + why);
    if (!is_valid(q_goal, &why))
      return refused(out, ArmPlanFailure::kInvalidGoal, "the goal configuration: " + why);
    std::vector<Vector7> path;
    if (path_is_valid({q_start, q_goal})) {
      path = {q_start, q_goal};  // the straight segment is free: no planning needed
    } else {
      namespace ob = ompl::base;
      namespace og = ompl::geometric;
      ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
      auto space = std::make_shared<ob::RealVectorStateSpace>(7);
      ob::RealVectorBounds bounds(7);
      for (int i = 0; i < 7; ++i) {
        bounds.setLow(static_cast<unsigned>(i), PandaLimits::kQMin[i]);
        bounds.setHigh(static_cast<unsigned>(i), PandaLimits::kQMax[i]);
      }
      space->setBounds(bounds);
      const std::uint_fast32_t seed = detail::plan_seed(options_.ik_seed, q_start, q_goal);
      space->setStateSamplerAllocator([seed](const ob::StateSpace* sp) -> ob::StateSamplerPtr {
        return std::make_shared<detail::SeededRealVectorSampler>(sp, seed + 1);
      });
      og::SimpleSetup setup(space);
      setup.setStateValidityChecker([this](const ob::State* st) { return is_valid(to_q(st)); });
      setup.getSpaceInformation()->setStateValidityCheckingResolution(
          options_.check_resolution_rad / space->getMaximumExtent());
      setup.setPlanner(
          std::make_shared<detail::SeededRrtConnect>(setup.getSpaceInformation(), seed + 2));
      ob::ScopedState<> start(space), goal(space);
      for (unsigned i = 0; i < 7; ++i) {
        start[i] = q_start(i);
        goal[i] = q_goal(i);
      }
      setup.setStartAndGoalStates(start, goal);
      const ob::PlannerStatus status = setup.solve(options_.time_limit_s);
      if (status != ob::PlannerStatus::EXACT_SOLUTION)
        return refused(out, ArmPlanFailure::kNoPath,
                       "RRT-Connect found no collision-free path from " +
                           detail::format_value(q_start, 4) + " to " +
                           detail::format_value(q_goal, 4) + " within " +
                           detail::format_value(options_.time_limit_s, 4) + " s");
      og::PathGeometric& p = setup.getSolutionPath();
      if (options_.simplify) {
        detail::SeededPathSimplifier simplifier(setup.getSpaceInformation(), seed + 3);
        simplifier.simplifyMax(p);
      }
      for (std::size_t k = 0; k < p.getStateCount(); ++k) path.push_back(to_q(p.getState(k)));
      // OMPL checks edges at its resolution; the returned path is checked again here at ours.
      if (!path_is_valid(path, &why))
        return refused(out, ArmPlanFailure::kNoPath, "the planned path failed its check: " + why);
    }
    out.waypoints = std::move(path);
    out.times_s.assign(1, 0.0);
    for (std::size_t k = 0; k + 1 < out.waypoints.size(); ++k)
      out.times_s.push_back(out.times_s.back() + ArmPlan::segment_duration(out.waypoints[k],
                                                                           out.waypoints[k + 1],
                                                                           options_.limits));
    return out;
  }

  // A path to a palm pose (world frame): IK from the start, then from ik_seeds random
  // configurations within the limits; of the solutions that are valid, the one nearest the start
  // (largest joint difference) is planned to. An unreachable pose is refused before any planning.
  ArmPlan plan_to_palm(const Vector7& q_start, const Pose& T_world_palm) const {
    require_rigid("T_world_palm", T_world_palm);
    ArmPlan out;
    out.limits = options_.limits;
    const std::optional<Vector7> goal = palm_goal(q_start, T_world_palm, &out);
    if (!goal) return out;
    return plan(q_start, *goal);
  }

  // The free motion from q_start (see FreeMotionRequest): the lift by continuous IK; the end
  // configuration at T_world_palm_end, one from which continuous IK takes every pose of then_palm
  // and to which a transit is planned that keeps the palm within the workspace's speed bound:
  // first where continuous IK from q_start along palm_path ends, else the IK solution from the
  // lift's end (the arm's own branch), else, among the solutions from ik_seeds random seeds, the
  // nearest the lift's end (up to five tried). Refused with the reason when none does. Refused with
  // the reason when no configuration or path does.
  FreeMotionPlan plan_free_motion(const Vector7& q_start, const FreeMotionRequest& r) const {
    validate(r);
    FreeMotionPlan out;
    const auto refuse = [&](ArmPlanFailure f, std::string why) {
      out.failure = f;
      out.why = std::move(why);
      out.joint_targets.clear();
      return out;
    };
    const double total_s = r.times_s.back();
    Vector7 q = q_start;
    std::size_t n_lift = 0;
    if (r.lift_m > 0.0) {
      const double lift_s = r.lift_fraction * total_s;
      while (n_lift + 1 < r.times_s.size() && r.times_s[n_lift] <= lift_s) ++n_lift;
      n_lift = std::max<std::size_t>(n_lift, 1);
      const Pose palm0 = ik_.palm_pose(q_start);
      for (std::size_t k = 0; k < n_lift; ++k) {
        const double s = std::clamp(r.times_s[k] / r.times_s[n_lift - 1], 0.0, 1.0);
        Pose p = palm0;
        p.translation().z() += r.lift_m * s * s * s * (10 - 15 * s + 6 * s * s);
        const PalmIkSolution lifted = ik_.solve(p, q);
        if (!lifted.ok())
          return refuse(ArmPlanFailure::kNoIkSolution, "the lift: " + lifted.message);
        q = lifted.q;
        out.joint_targets.push_back(q);
      }
    }
    const Vector7 q_transit = q;
    const double t0 = n_lift > 0 ? r.times_s[n_lift - 1] : 0.0;
    out.transit_time_s = total_s - t0;
    // Whether continuous IK from q_end takes every pose that follows the motion.
    std::string follow_why;
    const auto follows = [&](const Vector7& q_end) {
      Vector7 qq = q_end;
      for (std::size_t k = 0; k < r.then_palm.size(); ++k) {
        const PalmIkSolution next = ik_.solve(r.then_palm[k], qq);
        if (!next.ok()) {
          follow_why = "target " + std::to_string(k + 1) + " after the motion: " + next.message;
          return false;
        }
        qq = next.q;
      }
      return true;
    };
    IkOptions o;
    o.restarts = 0;
    std::mt19937_64 gen(options_.ik_seed);
    const Pose target = inverse(ik_.options().T_world_base) * r.T_world_palm_end;
    if (const PalmIkSolution own = ik_.solve(r.T_world_palm_end, q_transit);
        own.failure == ArmTargetFailure::kUnreachable)
      return refuse(ArmPlanFailure::kUnreachable, own.message);
    // The transit to an end configuration: planned, its path stretched over the motion's time, and
    // its palm kept within the workspace's speed bound between targets (a path to another IK
    // branch can swing the palm faster than the primitive's own motion).
    const std::vector<Vector7> lift_targets = out.joint_targets;
    ArmPlanFailure failure = ArmPlanFailure::kNone;
    std::string why;
    int tried = 0;
    const auto transit_to = [&](const Vector7& q_end) {
      ++tried;
      const ArmPlan plan = this->plan(q_transit, q_end);
      if (!plan.ok()) {
        if (failure == ArmPlanFailure::kNone) failure = plan.failure, why = plan.why;
        return false;
      }
      std::vector<Vector7> targets = lift_targets;
      for (std::size_t k = n_lift; k < r.times_s.size(); ++k) {
        const double u = out.transit_time_s > 0 ? (r.times_s[k] - t0) / out.transit_time_s : 1.0;
        targets.push_back(plan.position(u * plan.duration_s()));
      }
      targets.back() = plan.waypoints.back();
      const double scale =
          out.transit_time_s > 0
              ? std::max(1.0, options_.timing_margin * plan.duration_s() / out.transit_time_s)
              : 1.0;
      Pose previous = ik_.palm_pose(q_start);
      WorkspaceCheck speed;
      for (std::size_t k = 0; k < targets.size() && speed.ok(); ++k) {
        const Pose palm = ik_.palm_pose(targets[k]);
        speed = check_palm_speed(scene_.workspace, previous, palm,
                                 scale * (r.times_s[k] - (k > 0 ? r.times_s[k - 1] : 0.0)));
        previous = palm;
      }
      if (!speed.ok()) {
        if (failure == ArmPlanFailure::kNone || failure == ArmPlanFailure::kTooFast)
          failure = ArmPlanFailure::kTooFast, why = "the planned motion to end configuration " +
                                                    std::to_string(tried) + ": " + speed.why;
        return false;
      }
      out.joint_targets = std::move(targets);
      out.q_end = plan.waypoints.back();
      out.planned = plan.waypoints.size() > 2;
      out.transit_duration_s = plan.duration_s();
      out.time_scale = scale;
      return true;
    };
    // First where continuous IK along the motion's own path ends (what following the primitive's
    // palm path would give), then the IK solution from the lift's end (the arm's own branch).
    if (!r.palm_path.empty()) {
      Vector7 tracked = q_start;
      bool tracks = true;
      for (const Pose& p : r.palm_path) {
        const PalmIkSolution next = ik_.solve(p, tracked);
        if (!next.ok()) {
          tracks = false;
          break;
        }
        tracked = next.q;
      }
      if (tracks && is_valid(tracked) && follows(tracked) && transit_to(tracked)) return out;
    }
    {
      const IkResult direct = ik_.arm().inverse_kinematics(target, q_transit, gen, o);
      if (direct.success && is_valid(direct.q) && follows(direct.q) && transit_to(direct.q))
        return out;
    }
    // Then the solutions from random seeds, nearest the lift's end first (up to five tried).
    std::string last_why = follow_why.empty() ? "no IK solution met the pose" : follow_why;
    int met = 0, valid = 0;
    std::vector<Vector7> ends;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < options_.ik_seeds; ++k) {
      Vector7 seed;
      for (int i = 0; i < 7; ++i)
        seed(i) = PandaLimits::kQMin[i] + u(gen) * (PandaLimits::kQMax[i] - PandaLimits::kQMin[i]);
      const IkResult sol = ik_.arm().inverse_kinematics(target, seed, gen, o);
      if (!sol.success) continue;
      ++met;
      std::string invalid;
      if (!is_valid(sol.q, &invalid)) {
        last_why = invalid;
        continue;
      }
      ++valid;
      if (!follows(sol.q)) {
        last_why = follow_why;
        continue;
      }
      ends.push_back(sol.q);
    }
    const auto distance = [&](const Vector7& a) { return (a - q_transit).cwiseAbs().maxCoeff(); };
    std::sort(ends.begin(), ends.end(),
              [&](const Vector7& a, const Vector7& b) { return distance(a) < distance(b); });
    for (std::size_t e = 0; e < std::min<std::size_t>(ends.size(), 5); ++e)
      if (transit_to(ends[e])) return out;
    if (tried > 0) return refuse(failure, why);
    return refuse(ArmPlanFailure::kNoIkSolution,
                  "no configuration at the palm pose " +
                      detail::format_value(Vector3(r.T_world_palm_end.translation()), 4) +
                      " takes the targets after it, from " + std::to_string(options_.ik_seeds + 1) +
                      " IK seeds and the motion's own " + "path (" + std::to_string(met) +
                      " met the pose, " + std::to_string(valid) +
                      " of them in the workspace and clear of the obstacles; the last refused: " +
                      last_why + ")");
  }

  // The IK solution plan_to_palm plans to, or nullopt with the reason in `failed`.
  std::optional<Vector7> palm_goal(const Vector7& q_start, const Pose& T_world_palm,
                                   ArmPlan* failed) const {
    return search_palm_configuration(q_start, T_world_palm, failed, false);
  }

  // Whether some arm configuration takes the palm pose, in the workspace and clear of the
  // obstacles: palm_goal's search (the start, then the random seeds), stopped at the first valid
  // solution, so a reach check costs one IK solve where the pose is easy. When none does, `why`
  // (if given) gets the reason.
  bool reaches_palm(const Vector7& q_start, const Pose& T_world_palm,
                    std::string* why = nullptr) const {
    return reaches_palm_path(q_start, std::span<const Pose>(&T_world_palm, 1), why);
  }

  // Whether the arm takes the palm along a path of poses as plan_free_motion's end configuration
  // must: some configuration at the first pose, in the workspace and clear of the obstacles, from
  // which continuous IK takes each of the others in turn (the approach and the close after a
  // pre-grasp). A path of one pose is reaches_palm. The search is reaches_palm's, a solution that
  // does not take the rest of the path counting as refused.
  bool reaches_palm_path(const Vector7& q_start, std::span<const Pose> palm_path,
                         std::string* why = nullptr) const {
    if (palm_path.empty())
      detail::throw_bad_argument("reaches_palm_path: palm_path", "empty",
                                 "must hold the poses to reach, the first where the search ends");
    for (std::size_t k = 0; k < palm_path.size(); ++k)
      require_rigid("reaches_palm_path: palm_path[" + std::to_string(k) + "]", palm_path[k]);
    ArmPlan failed;
    const bool ok = search_palm_configuration(q_start, palm_path.front(), &failed, true,
                                              palm_path.subspan(1))
                        .has_value();
    if (!ok && why) *why = failed.why;
    return ok;
  }

 private:
  // `then`: poses continuous IK must take from a solution, in turn, for it to count.
  std::optional<Vector7> search_palm_configuration(const Vector7& q_start,
                                                   const Pose& T_world_palm, ArmPlan* failed,
                                                   bool first_valid,
                                                   std::span<const Pose> then = {}) const {
    const Pose target = inverse(ik_.options().T_world_base) * T_world_palm;
    const Vector3 shoulder(0, 0, 0.333);
    const double distance = (target.translation() - shoulder).norm();
    const std::string at = detail::format_value(Vector3(T_world_palm.translation()), 4);
    if (distance > ik_.reach_m()) {
      refused(*failed, ArmPlanFailure::kUnreachable,
              "the palm at " + at + " is " + detail::format_value(distance, 4) +
                  " m from the shoulder; the arm reaches " +
                  detail::format_value(ik_.reach_m(), 4) + " m");
      return std::nullopt;
    }
    std::mt19937_64 gen(options_.ik_seed);
    IkOptions o;
    o.restarts = 0;
    std::optional<Vector7> best;
    std::string last_why = "no IK solution met the pose";
    std::string path_why;  // why the last valid solution did not take the path
    int solutions = 0;
    for (int k = 0; k <= options_.ik_seeds; ++k) {
      Vector7 seed = q_start;
      if (k > 0) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int i = 0; i < 7; ++i)
          seed(i) =
              PandaLimits::kQMin[i] + u(gen) * (PandaLimits::kQMax[i] - PandaLimits::kQMin[i]);
      }
      const IkResult r = ik_.arm().inverse_kinematics(target, seed, gen, o);
      if (!r.success) continue;
      ++solutions;
      const Vector7 q = r.q;
      std::string why;
      if (!is_valid(q, &why)) {
        last_why = why;
        continue;
      }
      if (!then.empty()) {
        Vector7 qq = q;
        bool follows = true;
        for (std::size_t j = 0; j < then.size() && follows; ++j) {
          const PalmIkSolution next = ik_.solve(then[j], qq);
          if (!next.ok())
            follows = false, path_why = "pose " + std::to_string(j + 2) + " of the path from it: " +
                                        next.message;
          else
            qq = next.q;
        }
        if (!follows) continue;
      }
      if (!best || (q - q_start).cwiseAbs().maxCoeff() < (*best - q_start).cwiseAbs().maxCoeff())
        best = q;
      if (first_valid) break;
    }
    if (!best)
      refused(*failed, ArmPlanFailure::kNoIkSolution,
              "no valid IK solution for the palm at " + at +
                  (then.empty() ? std::string()
                                : " that takes the " + std::to_string(then.size()) +
                                      " poses after it") +
                  " from " +
                  std::to_string(options_.ik_seeds + 1) + " seeds (" + std::to_string(solutions) +
                  " met the pose; " +
                  (path_why.empty() ? "the last was refused: " + last_why
                                    : "the last valid one did not take " + path_why) +
                  ")");
    return best;
  }

  struct LinkGeometry {
    std::size_t link;
    Pose T_link;  // the capsule's frame (FCL: along its z, centred) in the link frame
    CollisionGeometryPtr geometry;
  };

  static void check_box(const std::string& name, const SceneBox& b) {
    require_rigid(name + ".T_frame_box", b.T_frame_box);
    if (!(b.half_extents_m.array() > 0).all() || !b.half_extents_m.allFinite())
      detail::throw_bad_argument(name + ".half_extents_m", detail::format_value(b.half_extents_m),
                                 "must be three positive finite lengths");
  }
  LinkGeometry make_capsule(const LinkCapsule& c) const {
    const Vector3 axis = c.b_link - c.a_link;
    const double length = axis.norm();
    const double r = c.radius + scene_.clearance_m;
    Pose T = Pose::Identity();
    T.translation() = 0.5 * (c.a_link + c.b_link);
    if (length > 1e-12)
      T.linear() =
          Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis / length).toRotationMatrix();
    const CollisionGeometryPtr g = length > 1e-12
                                       ? make_capsule_geometry(r, length)
                                       : CollisionGeometryPtr(std::make_shared<fcl::Sphered>(r));
    return {static_cast<std::size_t>(c.link), T, g};
  }
  // The first obstacle the geometry at T_world touches, if any.
  std::optional<std::size_t> hit(const fcl::CollisionGeometryd& g, const Pose& T_world) const {
    for (std::size_t k = 0; k < obstacles_.size(); ++k) {
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      fcl::collide(&g, T_world, obstacles_[k].first.get(), obstacles_[k].second, request, result);
      if (result.isCollision()) return k;
    }
    return std::nullopt;
  }
  static Vector7 to_q(const ompl::base::State* st) {
    const auto* v = st->as<ompl::base::RealVectorStateSpace::StateType>();
    Vector7 q;
    for (int i = 0; i < 7; ++i) q(i) = v->values[i];
    return q;
  }
  static ArmPlan& refused(ArmPlan& out, ArmPlanFailure f, std::string why) {
    out.failure = f;
    out.why = std::move(why);
    return out;
  }

  PalmIk ik_;
  ArmPlanningScene scene_;
  ArmPlannerOptions options_;
  Hand hand_;
  std::vector<LinkGeometry> arm_, hand_capsules_;
  std::vector<std::pair<CollisionGeometryPtr, Pose>> obstacles_, carried_;
};
using ArmPlanner = BasicArmPlanner<LeapHand>;

}  // namespace codex
