// AnchorInit of Algorithm 1: the first goal-pose guess, which places the object so that its
// function point p_fnc sits on the line from its current position to the target p_tgt, `standoff`
// metres short of the target, with its function direction d_fnc aimed at the target.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/frames.hpp>

namespace codex {

// The object's functional frame: where its function acts and in which direction (object frame).
struct FunctionalFrame {
  Vector3 p_fnc_object = Vector3::Zero();   // e.g. a spray nozzle (m)
  Vector3 d_fnc_object = Vector3::UnitX();  // unit direction the function points (spray axis)
};

struct AnchorOptions {
  double standoff_m = 0.15;  // distance from p_fnc to p_tgt along the aim line
  // Rotation about the aim axis applied after the smallest rotation that aims d_fnc (radians); the
  // smallest rotation keeps the object as close to its start orientation as aiming allows.
  double roll_about_aim_rad = 0.0;
};

// T_world_object of the anchor, from the object's start pose T_world_object_start and the target
// point p_tgt_world. Throws codex::Error on non-finite input, a non-unit d_fnc, a non-positive
// standoff, or a function point already at the target (no aim direction).
inline Pose anchor_init(const Pose& T_world_object_start, const FunctionalFrame& frame,
                        const Vector3& p_tgt_world, const AnchorOptions& options = {}) {
  require_rigid("T_world_object_start", T_world_object_start);
  detail::require_finite("FunctionalFrame::p_fnc_object", frame.p_fnc_object);
  detail::require_unit("FunctionalFrame::d_fnc_object", frame.d_fnc_object);
  detail::require_finite("p_tgt_world", p_tgt_world);
  detail::require_positive("AnchorOptions::standoff_m", options.standoff_m);
  detail::require_finite("AnchorOptions::roll_about_aim_rad", options.roll_about_aim_rad);
  const Vector3 p_fnc_world = T_world_object_start * frame.p_fnc_object;
  const Vector3 to_target = p_tgt_world - p_fnc_world;
  if (!(to_target.norm() > 1e-9))
    detail::throw_bad_argument("p_tgt_world", detail::format_value(p_tgt_world),
                               "must differ from the function point's start position");
  const Vector3 aim = to_target.normalized();
  const Vector3 d_world = T_world_object_start.linear() * frame.d_fnc_object;
  const Matrix3 R = Eigen::AngleAxisd(options.roll_about_aim_rad, aim).toRotationMatrix() *
                    rotation_between(d_world.normalized(), aim) * T_world_object_start.linear();
  const Vector3 p_fnc_goal = p_tgt_world - options.standoff_m * aim;
  return make_pose<double>(R, p_fnc_goal - R * frame.p_fnc_object);
}

}  // namespace codex
