// The space the arm and hand may work in, checked before anything moves and on every target:
//   object poses   the tool on or above the table, within the arm's reach, not tipped past a bound
//                  (a start pose given by a user, a goal pose read from a run file)
//   configurations every arm capsule and the flange (panda_collision.hpp) at least arm_clearance_m
//                  above the table top, every hand capsule no lower than hand_clearance_m
//   palm speed     between consecutive palm targets, at most max_palm_speed_m_s
// A check returns a WorkspaceCheck naming what was outside and by how much; the hardware adapter
// (examples/franka_leap) refuses such a target before anything is sent to the robot.
#pragma once

#include <codex/kinematics/arm_motion.hpp>
#include <codex/kinematics/hand_model.hpp>
#include <codex/kinematics/panda_collision.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <string>

namespace codex {

struct ArmWorkspace {
  double table_top_z_m = 0.0;     // world frame: the plane nothing of the robot goes below
  double arm_clearance_m = 0.01;  // the arm's capsules and the flange stay this far above it
  // The hand's capsules stay at least this high over the table top. Negative: the squeeze
  // (primitive/squeeze.hpp) commands each fingertip 1 cm past its contact, so a finger on a
  // tool's lower edge is commanded up to 1 cm into the table, where the servos' current limit
  // stops it on the surface; 1.5 cm allows that and the capsules' error. The arm gets no such
  // allowance: it is stiff and strong.
  double hand_clearance_m = -0.015;
  // The palm's speed between consecutive targets: below the Panda's 1.7 m/s Cartesian limit
  // (datasheet). The primitive's targets reach about 1.1 m/s (the approach from the ready pose);
  // the joint motion shaper then keeps the arm within its joint limits.
  double max_palm_speed_m_s = 1.5;
  // An object pose (start or goal): its lowest point no more than this below the table top (the
  // error of a measured pose), its highest no more than max_object_height_m above it, and its up
  // axis tipped at most max_object_tilt_rad from the world's.
  double object_below_table_tolerance_m = 0.005;
  double max_object_height_m = 1.0;
  double max_object_tilt_rad = 120.0 * std::numbers::pi / 180.0;
};

inline void validate(const ArmWorkspace& w) {
  detail::require_finite("ArmWorkspace::table_top_z_m", w.table_top_z_m);
  detail::require_finite("ArmWorkspace::arm_clearance_m", w.arm_clearance_m);
  detail::require_finite("ArmWorkspace::hand_clearance_m", w.hand_clearance_m);
  detail::require_positive("ArmWorkspace::max_palm_speed_m_s", w.max_palm_speed_m_s);
  if (!(w.object_below_table_tolerance_m >= 0) || !std::isfinite(w.object_below_table_tolerance_m))
    detail::throw_bad_argument("ArmWorkspace::object_below_table_tolerance_m",
                               detail::format_value(w.object_below_table_tolerance_m, 4),
                               "must be finite and >= 0");
  detail::require_positive("ArmWorkspace::max_object_height_m", w.max_object_height_m);
  if (!(w.max_object_tilt_rad > 0 && w.max_object_tilt_rad <= std::numbers::pi))
    detail::throw_bad_argument("ArmWorkspace::max_object_tilt_rad",
                               detail::format_value(w.max_object_tilt_rad, 4),
                               "must be in (0, pi]");
}

// The outcome of a workspace check: ok, or what was outside the workspace.
struct WorkspaceCheck {
  bool inside = true;
  std::string why;  // when !inside: what, where, and the bound it broke
  bool ok() const { return inside; }
  static WorkspaceCheck outside(std::string why) { return {false, std::move(why)}; }
};

// The lowest point (world z) of capsules on a kinematic state's links.
inline double lowest_capsule_point(std::span<const LinkCapsule> capsules, const KinematicState& s) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& c : capsules) {
    const Pose& T = s.T_world_link[static_cast<std::size_t>(c.link)];
    lowest = std::min({lowest, (T * c.a_link).z() - c.radius, (T * c.b_link).z() - c.radius});
  }
  return lowest;
}

// An object pose (`what` names it in the message: "the object's start pose (--object)") with the
// object's extreme points (object frame, e.g. its parts' box corners): on or above the table,
// below max_object_height_m, within the arm's reach from its shoulder, and not tipped past the
// bound.
inline WorkspaceCheck check_object_pose(const ArmWorkspace& w, const PalmIk& ik,
                                        const std::string& what, const Pose& T_world_object,
                                        std::span<const Vector3> points_object) {
  validate(w);
  if (!T_world_object.matrix().allFinite()) return WorkspaceCheck::outside(what + " is not finite");
  if (points_object.empty())
    detail::throw_bad_argument("check_object_pose: points_object", "empty",
                               "needs the object's extreme points");
  const Vector3 p = T_world_object.translation();
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest, farthest = 0;
  const Vector3 shoulder = ik.options().T_world_base * Vector3(0, 0, 0.333);
  for (const Vector3& q : points_object) {
    const Vector3 x = T_world_object * q;
    lowest = std::min(lowest, x.z());
    highest = std::max(highest, x.z());
    farthest = std::max(farthest, (x - shoulder).norm());
  }
  const auto at = [&] { return what + " (object at " + detail::format_value(p, 4) + ")"; };
  const Vector3 up = T_world_object.linear().col(2);
  const double tilt = std::acos(std::clamp(up.z() / up.norm(), -1.0, 1.0));
  if (tilt > w.max_object_tilt_rad)
    return WorkspaceCheck::outside(
        at() + " tips the object's up axis " +
        detail::format_value(tilt * 180 / std::numbers::pi, 4) +
        " degrees from the vertical; at most " +
        detail::format_value(w.max_object_tilt_rad * 180 / std::numbers::pi, 4) + " are allowed");
  if (lowest < w.table_top_z_m - w.object_below_table_tolerance_m)
    return WorkspaceCheck::outside(
        at() + " puts the object's lowest point " +
        detail::format_value(w.table_top_z_m - lowest, 4) +
        " m below the table top (z = " + detail::format_value(w.table_top_z_m, 4) + "); at most " +
        detail::format_value(w.object_below_table_tolerance_m, 4) + " m is allowed");
  if (highest > w.table_top_z_m + w.max_object_height_m)
    return WorkspaceCheck::outside(at() + " puts the object's highest point " +
                                   detail::format_value(highest - w.table_top_z_m, 4) +
                                   " m above the table top; the workspace ends at " +
                                   detail::format_value(w.max_object_height_m, 4) + " m");
  if (farthest > ik.reach_m())
    return WorkspaceCheck::outside(at() + " puts a point of the object " +
                                   detail::format_value(farthest, 4) +
                                   " m from the arm's shoulder; the arm reaches " +
                                   detail::format_value(ik.reach_m(), 4) + " m");
  return {};
}

// An arm configuration (joint angles within the Panda's limits) and, when `hand` is given, the
// hand's joints q_hand at the palm the arm then holds: every arm capsule and the flange at least
// arm_clearance_m above the table top, every hand capsule at least hand_clearance_m.
template <HandModel Hand>
WorkspaceCheck check_arm_configuration(const ArmWorkspace& w, const PalmIk& ik,
                                       const Vector7& q_arm, const Hand* hand,
                                       const Eigen::VectorXd& q_hand) {
  validate(w);
  if (!q_arm.allFinite()) return WorkspaceCheck::outside("the arm's joint target is not finite");
  const KinematicTree& tree = ik.arm().tree();
  KinematicState s = tree.make_state();
  tree.forward_kinematics(q_arm, ik.options().T_world_base, s);
  const double floor = w.table_top_z_m + w.arm_clearance_m;
  const double arm_low = lowest_capsule_point(panda_link_capsules(), s);
  const LinkCapsule flange = panda_flange_sphere();
  const double flange_low = lowest_capsule_point(std::span<const LinkCapsule>(&flange, 1), s);
  const auto joints = [&] { return " (arm joints " + detail::format_value(q_arm, 4) + ")"; };
  if (flange_low < floor)
    return WorkspaceCheck::outside("the flange would be " +
                                   detail::format_value(flange_low - w.table_top_z_m, 4) +
                                   " m over the table top, below the arm's clearance of " +
                                   detail::format_value(w.arm_clearance_m, 4) + " m" + joints());
  if (arm_low < floor)
    return WorkspaceCheck::outside("an arm link would be " +
                                   detail::format_value(arm_low - w.table_top_z_m, 4) +
                                   " m over the table top, below the arm's clearance of " +
                                   detail::format_value(w.arm_clearance_m, 4) + " m" + joints());
  if (hand) {
    const Pose T_world_palm = ik.palm_pose(q_arm);
    auto hs = hand->tree().make_state();
    hand->tree().forward_kinematics(q_hand, T_world_palm, hs);
    const double hand_low = lowest_capsule_point(hand->collision_capsules(), hs);
    if (hand_low < w.table_top_z_m + w.hand_clearance_m)
      return WorkspaceCheck::outside(
          "the hand would reach " + detail::format_value(w.table_top_z_m - hand_low, 4) +
          " m into the table (palm at " +
          detail::format_value(Vector3(T_world_palm.translation()), 4) + ")");
  }
  return {};
}

// The palm's move from one target to the next, dt seconds apart.
inline WorkspaceCheck check_palm_speed(const ArmWorkspace& w, const Pose& T_world_palm_from,
                                       const Pose& T_world_palm_to, double dt) {
  validate(w);
  const double d = (T_world_palm_to.translation() - T_world_palm_from.translation()).norm();
  if (!std::isfinite(d)) return WorkspaceCheck::outside("the palm target is not finite");
  if (d <= w.max_palm_speed_m_s * std::max(dt, 0.0) + 1e-9) return {};
  return WorkspaceCheck::outside(
      "the palm would move " + detail::format_value(d, 4) + " m in " + detail::format_value(dt, 4) +
      " s (to " + detail::format_value(Vector3(T_world_palm_to.translation()), 4) +
      "), faster than the bound of " + detail::format_value(w.max_palm_speed_m_s, 4) + " m/s");
}

}  // namespace codex
