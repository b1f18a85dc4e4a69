// The squeeze of an analytic grasp: joint targets past the synthesised configuration, so that the
// position-controlled fingers press on the object instead of only reaching it. This is how
// DexGraspNet executes its analytic grasps in simulation (its validation's move_along_normal: each
// fingertip in contact has its target moved a fixed distance along the inward contact normal, and
// the joint targets follow), and it is the Analytical baseline's close in codex: the primitive
// closes to BasicPrimitiveCandidate::q_squeeze when it is set.
//
//   for every finger except the acting one (which presses the mechanism in stage 4), whose
//   fingertip contact point lies within contact_distance_m of the surface:
//     n_in   = -grad sdf(p_tip) / |grad sdf(p_tip)|        (inward surface normal, object frame)
//     target = p_tip + (max(sdf(p_tip), 0) + depth_m) n_in  (through the gap, then depth_m deeper)
//   and the finger's own joints are moved there by damped least squares on the tip's position
//   Jacobian (a few iterations, clamped to the joint limits).
// The acting finger instead is held off the mechanism until the press (primitive.hpp): its tip's
// target is press_clearance_m out along the outward normal, n_out = grad sdf / |grad sdf|,
//     target = p_tip + max(press_clearance_m - sdf(p_tip), 0) n_out
// and stage 4's press then moves it back through the contact point to press_depth_m past it.
#pragma once

#include <codex/geometry/signed_distance.hpp>
#include <codex/primitive/primitive.hpp>

namespace codex {

struct SqueezeOptions {
  // How far past the surface each fingertip's target goes (m). With the LEAP hand's servos in the
  // MuJoCo adapter (kp = 4 N·m/rad on a ~0.1 m lever) 1 cm is a few newtons of normal force.
  double depth_m = 0.01;
  // Fingertips farther than this from the surface are not in contact and are left alone (m).
  double contact_distance_m = 0.01;
  int iterations = 4;  // damped-least-squares steps towards each target
  // How far the acting fingertip is held off the surface until the press (m); 0 leaves it at its
  // contact.
  double press_clearance_m = 0.01;
};

// The squeezed joint targets for a grasp (T_object_palm, q) on the object field `object` (object
// frame); `acting` is held press_clearance_m off the surface.
template <HandModel Hand, SignedDistanceField Field>
Eigen::VectorXd squeeze_configuration(const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                      const Field& object, const Pose& T_object_palm,
                                      const Eigen::VectorXd& q,
                                      std::optional<typename Hand::Finger> acting,
                                      const SqueezeOptions& options = {}) {
  require_rigid("T_object_palm", T_object_palm);
  detail::require_finite("q", q);
  if (q.size() != Hand::kNumJoints)
    detail::throw_bad_argument("q", std::to_string(q.size()) + " values",
                               "must have " + std::to_string(Hand::kNumJoints));
  for (double v : {options.depth_m, options.contact_distance_m, options.press_clearance_m})
    if (!(std::isfinite(v) && v >= 0))
      detail::throw_bad_argument("SqueezeOptions", detail::format_value(v),
                                 "depth_m, contact_distance_m and press_clearance_m must be "
                                 "finite and >= 0");
  if (options.iterations < 1)
    detail::throw_bad_argument("SqueezeOptions::iterations", std::to_string(options.iterations),
                               "must be >= 1");
  const Hand& hand = primitive.hand();
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(q, Pose::Identity(), s);
  Eigen::VectorXd out = q;
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const auto finger = finger_at<Hand>(f);
    const bool is_acting = acting && *acting == finger;
    if (is_acting && options.press_clearance_m == 0.0) continue;
    const Vector3 tip_palm = fingertip_position(hand, s, finger);
    const Vector3 tip_object = T_object_palm * tip_palm;
    const double d = object.distance(tip_object);
    if (!(std::abs(d) <= options.contact_distance_m)) continue;
    const Vector3 g = object.gradient(tip_object);
    if (!(g.norm() > 1e-9)) continue;
    const Vector3 n_in_palm = -(T_object_palm.linear().transpose() * g.normalized());
    const Vector3 target =
        is_acting ? Vector3(tip_palm - std::max(options.press_clearance_m - d, 0.0) * n_in_palm)
                  : Vector3(tip_palm + (std::max(d, 0.0) + options.depth_m) * n_in_palm);
    out = primitive.press_towards(out, finger, target, options.iterations);
  }
  return out;
}

// The candidate with its squeeze set (see above).
template <HandModel Hand, SignedDistanceField Field>
BasicPrimitiveCandidate<Hand> with_squeeze(const BasicGraspMoveActuatePrimitive<Hand>& primitive,
                                           const Field& object,
                                           BasicPrimitiveCandidate<Hand> candidate,
                                           const SqueezeOptions& options = {}) {
  candidate.q_squeeze = squeeze_configuration(primitive, object, candidate.T_object_palm,
                                              candidate.q, candidate.actuation_finger, options);
  return candidate;
}

}  // namespace codex
