// How a palm-pose target becomes arm motion, the same on the real Panda and in simulation (issue
// 19):
//   PalmIk             palm pose (world) -> Panda joint targets through PandaArm's IK, seeded from
//                      the previous solution so the arm never jumps between IK branches; a target
//                      it cannot meet is refused with the reason (out of reach, no IK solution,
//                      a branch switch) and never sent
//   JointMotionShaper  a 1 kHz joint motion that follows those targets within the Panda's
//                      velocity, acceleration and jerk limits (times a safety factor), starting at
//                      the measured state at rest; a streamed target (follow) is reached on time,
//                      its reference moving there at constant speed with that speed fed forward
//   JointImpedance     the joint torque that tracks the shaped motion: tau = K (q_d - q) - D dq,
//                      at the gains of libfranka's joint impedance example; the robot adds its own
//                      gravity (and the caller the Coriolis) compensation
// The Franka adapter (examples/franka_leap) runs them on the robot's 1 kHz loop; the MuJoCo adapter
// (examples/mujoco, --robot panda) runs them on every physics step.
#pragma once

#include <codex/error.hpp>
#include <codex/kinematics/panda.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace codex {

using Vector7 = Eigen::Matrix<double, 7, 1>;

struct MotionLimits {
  Vector7 velocity, acceleration, jerk;
  // The Panda's limits (PandaLimits, from the datasheet), times `scale` (keep below 1 for margin).
  static MotionLimits panda(double scale = 0.5) {
    detail::require_positive("MotionLimits::panda: scale", scale);
    MotionLimits m;
    for (int i = 0; i < 7; ++i) {
      m.velocity(i) = scale * PandaLimits::kDqMax[i];
      m.acceleration(i) = scale * PandaLimits::kDdqMax[i];
      m.jerk(i) = scale * PandaLimits::kJerkMax[i];
    }
    return m;
  }
};

// Per joint, three nested saturated loops towards a reference: the wanted velocity (the reference's
// own velocity, plus a correction proportional to the error near the reference and never more than
// lets the joint stop in time with half its acceleration limit), the acceleration that reaches it
// (gain velocity_gain), and the jerk that reaches that acceleration within one tick; each clipped
// to its limit. No allocation: fixed-size state.
// The reference: set_target(q) puts it at q at once, at rest (a point-to-point motion, which the
// correction alone drives: it arrives late by design, as a first-order lag of 1 / position_gain
// seconds). follow(q, t) is a target of a stream, due in t seconds: the reference moves from
// where it is to q at constant speed over t and that speed is fed forward, so that a stream whose
// speed the limits allow is tracked on time. Without the feed-forward every streamed target lags
// by its speed / position_gain.
class JointMotionShaper {
 public:
  explicit JointMotionShaper(MotionLimits limits = MotionLimits::panda(),
                             double position_gain = 6.0, double velocity_gain = 25.0)
      : limits_(limits), kp_(position_gain), kv_(velocity_gain) {}

  // Starts at the measured position with zero velocity and acceleration (libfranka's rule).
  void reset(const Vector7& q_measured) {
    q_ = target_ = reference_ = q_measured;
    dq_.setZero();
    ddq_.setZero();
    reference_velocity_.setZero();
    reference_remaining_s_ = 0.0;
  }
  // A point-to-point target: the reference jumps there, at rest.
  void set_target(const Vector7& target) {
    detail::require_finite("JointMotionShaper::set_target: target", target);
    target_ = reference_ = target;
    reference_velocity_.setZero();
    reference_remaining_s_ = 0.0;
  }
  // A streamed target due in arrive_in_s seconds (>= 0; 0 is set_target): the reference moves from
  // where it is now to `target` at constant speed over that time, the speed fed forward.
  void follow(const Vector7& target, double arrive_in_s) {
    detail::require_finite("JointMotionShaper::follow: target", target);
    if (!(std::isfinite(arrive_in_s) && arrive_in_s >= 0.0))
      detail::throw_bad_argument("JointMotionShaper::follow: arrive_in_s",
                                 detail::format_value(arrive_in_s), "must be finite and >= 0");
    if (arrive_in_s == 0.0) return set_target(target);
    target_ = target;
    reference_velocity_ = (target - reference_) / arrive_in_s;
    reference_remaining_s_ = arrive_in_s;
  }

  // One control tick of dt seconds; returns the commanded position.
  const Vector7& step(double dt) {
    if (reference_remaining_s_ > 0.0) {
      const double h = std::min(dt, reference_remaining_s_);
      reference_ += h * reference_velocity_;
      reference_remaining_s_ -= h;
      if (reference_remaining_s_ <= 1e-12) {
        reference_ = target_;
        reference_velocity_.setZero();
        reference_remaining_s_ = 0.0;
      }
    }
    for (int i = 0; i < 7; ++i) {
      const double e = reference_(i) - q_(i);
      const double v = limits_.velocity(i), a = limits_.acceleration(i), j = limits_.jerk(i);
      const double correction = std::min({v, kp_ * std::abs(e), std::sqrt(a * std::abs(e))});
      const double v_want =
          std::clamp(reference_velocity_(i) + std::copysign(correction, e), -v, v);
      const double a_want = std::clamp(kv_ * (v_want - dq_(i)), -a, a);
      const double jerk = std::clamp((a_want - ddq_(i)) / dt, -j, j);
      ddq_(i) = std::clamp(ddq_(i) + jerk * dt, -a, a);
      dq_(i) = std::clamp(dq_(i) + ddq_(i) * dt, -v, v);
      q_(i) += dq_(i) * dt;
    }
    return q_;
  }

  const Vector7& position() const { return q_; }
  const Vector7& velocity() const { return dq_; }
  const Vector7& acceleration() const { return ddq_; }
  const Vector7& target() const { return target_; }
  // Where the reference is now, and its fed-forward velocity (zero once it has arrived).
  const Vector7& reference() const { return reference_; }
  const Vector7& reference_velocity() const { return reference_velocity_; }
  const MotionLimits& limits() const { return limits_; }
  // Whether the shaped motion has arrived: within `tolerance_rad` of the target and at rest.
  bool settled(double tolerance_rad = 1e-3) const {
    return (target_ - q_).cwiseAbs().maxCoeff() < tolerance_rad &&
           dq_.cwiseAbs().maxCoeff() < 10 * tolerance_rad;
  }

 private:
  MotionLimits limits_;
  double kp_, kv_;
  Vector7 q_ = Vector7::Zero(), dq_ = Vector7::Zero(), ddq_ = Vector7::Zero(),
          target_ = Vector7::Zero(), reference_ = Vector7::Zero(),
          reference_velocity_ = Vector7::Zero();
  double reference_remaining_s_ = 0.0;
};

// Joint impedance: tau = K (q_d - q) - D dq, clipped to the Panda's torque limits.
struct JointImpedance {
  Vector7 stiffness, damping;  // N·m/rad, N·m·s/rad
  // The gains of libfranka's joint impedance example (examples/joint_impedance_control.cpp):
  // k = {600, 600, 600, 600, 250, 150, 50}, d = {50, 50, 50, 50, 30, 25, 15}.
  static JointImpedance panda() {
    JointImpedance g;
    g.stiffness << 600, 600, 600, 600, 250, 150, 50;
    g.damping << 50, 50, 50, 50, 30, 25, 15;
    return g;
  }
  Vector7 torque(const Vector7& q_desired, const Vector7& q, const Vector7& dq) const {
    Vector7 tau = stiffness.cwiseProduct(q_desired - q) - damping.cwiseProduct(dq);
    for (int i = 0; i < 7; ++i)
      tau(i) = std::clamp(tau(i), -PandaLimits::kTauMax[i], PandaLimits::kTauMax[i]);
    return tau;
  }
};

// The LEAP hand's palm frame (palm_lower) on the Panda flange for a flat adapter plate under the
// back of the palm: the palm's front (its -z, the side the fingers close towards) along the
// flange's z (out of the arm), the fingers (palm +x) along the flange's x, and the flange 2 cm
// behind the palm frame under the palm's centre (-0.045, -0.02 in the palm frame). The paper's
// mount is not published; this is codex's assumption, shared by the simulated arm and the real
// one's default (measure your own and set PalmIkOptions::T_flange_palm).
inline Pose leap_palm_on_panda_flange() {
  const Matrix3 R = Vector3(1, -1, -1).asDiagonal();  // palm axes in the flange frame
  return make_pose<double>(R, Vector3(0.045, -0.02, 0.02));
}

struct PalmIkOptions {
  // The arm's base in the world: on the table's edge, 0.55 m behind the world origin.
  Pose T_world_base = make_pose<double>(Matrix3::Identity(), Vector3(-0.55, 0.0, 0.0));
  // Where the hand's palm frame sits on the Panda flange (leap_palm_on_panda_flange()).
  Pose T_flange_palm = leap_palm_on_panda_flange();
  double max_joint_jump_rad = 0.5;  // between consecutive targets (20 Hz): more is a branch switch
};

// Why PalmIk refused a palm target.
enum class ArmTargetFailure {
  kNone,
  kUnreachable,   // farther from the shoulder than the arm reaches
  kNoIkSolution,  // within reach, but the IK met no solution within the joint limits
  kBranchSwitch,  // the solution jumps more than max_joint_jump_rad from the previous one
};
inline const char* arm_target_failure_name(ArmTargetFailure f) {
  switch (f) {
    case ArmTargetFailure::kNone:
      return "none";
    case ArmTargetFailure::kUnreachable:
      return "unreachable";
    case ArmTargetFailure::kNoIkSolution:
      return "ik";
    case ArmTargetFailure::kBranchSwitch:
      return "ik branch switch";
  }
  return "?";
}

struct PalmIkSolution {
  Vector7 q = Vector7::Zero();  // the joint target when ok(); the seed otherwise
  ArmTargetFailure failure = ArmTargetFailure::kNone;
  std::string message;  // what was wrong, naming the pose, when !ok()
  bool ok() const { return failure == ArmTargetFailure::kNone; }
};

// Palm pose (world) -> Panda joint targets, continuous along a target stream.
class PalmIk {
 public:
  explicit PalmIk(PalmIkOptions options = {}) : options_(options), arm_(options.T_flange_palm) {
    require_rigid("PalmIkOptions::T_world_base", options_.T_world_base);
    detail::require_positive("PalmIkOptions::max_joint_jump_rad", options_.max_joint_jump_rad);
    // The farthest the palm gets from the shoulder (joint 2's axis, 0.333 m above the base): the
    // upper arm, the forearm, and the wrist with the flange and the mount, stretched out.
    reach_m_ = std::hypot(0.316, 0.0825) + std::hypot(0.384, 0.0825) + std::hypot(0.088, 0.107) +
               options_.T_flange_palm.translation().norm();
  }

  const PandaArm& arm() const { return arm_; }
  const PalmIkOptions& options() const { return options_; }
  double reach_m() const { return reach_m_; }

  Pose palm_pose(const Vector7& q) const { return options_.T_world_base * arm_.hand_pose(q); }

  // Solves from the previous solution (or `seed`), without random restarts.
  PalmIkSolution solve(const Pose& T_world_palm, const Vector7& seed) const {
    require_rigid("T_world_palm", T_world_palm);
    detail::require_finite("seed", seed);
    PalmIkSolution out;
    out.q = seed;
    const Pose target = inverse(options_.T_world_base) * T_world_palm;
    const Vector3 shoulder(0, 0, 0.333);
    const double distance = (target.translation() - shoulder).norm();
    if (distance > reach_m_) {
      out.failure = ArmTargetFailure::kUnreachable;
      out.message = "the palm at " + detail::format_value(Vector3(T_world_palm.translation())) +
                    " is " + detail::format_value(distance) +
                    " m from the shoulder; the arm reaches " + detail::format_value(reach_m_) +
                    " m";
      return out;
    }
    IkOptions o;
    o.restarts = 0;
    std::mt19937_64 gen(0);
    const IkResult r = arm_.inverse_kinematics(target, seed, gen, o);
    if (!r.success) {
      out.failure = ArmTargetFailure::kNoIkSolution;
      // Which joints the solution is pinned at: what keeps the arm from the target.
      std::string pinned;
      for (int i = 0; i < 7; ++i)
        if (r.q(i) <= PandaLimits::kQMin[i] + 1e-3 || r.q(i) >= PandaLimits::kQMax[i] - 1e-3)
          pinned += (pinned.empty() ? "" : ", ") + std::to_string(i + 1);
      out.message = "no IK solution for the palm at " +
                    detail::format_value(Vector3(T_world_palm.translation())) +
                    " (position error " + detail::format_value(r.position_error_m) + " m, " +
                    "rotation error " + detail::format_value(r.rotation_error_rad) + " rad" +
                    (pinned.empty() ? std::string(")") : "; at their limits: joint " + pinned + ")");
      return out;
    }
    const Vector7 q = r.q;
    // The IK clamps to the limits; an arm target outside them is never given, whatever happened.
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(q(i)) || q(i) < PandaLimits::kQMin[i] || q(i) > PandaLimits::kQMax[i]) {
        out.failure = ArmTargetFailure::kNoIkSolution;
        out.message = "IK gave joint " + std::to_string(i + 1) + " = " +
                      detail::format_value(q(i)) + " rad, outside the Panda's limits";
        return out;
      }
    const double jump = (q - seed).cwiseAbs().maxCoeff();
    if (jump > options_.max_joint_jump_rad) {
      out.failure = ArmTargetFailure::kBranchSwitch;
      out.message = "IK would jump " + detail::format_value(jump) +
                    " rad between consecutive targets (branch switch)";
      return out;
    }
    out.q = q;
    return out;
  }

 private:
  PalmIkOptions options_;
  PandaArm arm_;
  double reach_m_ = 0;
};

}  // namespace codex
