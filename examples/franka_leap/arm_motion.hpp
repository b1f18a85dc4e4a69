// The Panda side that does not need libfranka: palm-pose targets to joint targets through codex's
// Panda IK (seeded from the previous solution, so the arm never jumps between IK branches), and a
// 1 kHz joint motion shaper that follows those targets within the Panda's velocity, acceleration
// and jerk limits (scaled by a safety factor), starting from the measured state at rest.
#pragma once

#include <codex/env/backend.hpp>
#include <codex/kinematics/panda.hpp>

#include <random>

namespace codex::franka_leap {

using Vector7 = Eigen::Matrix<double, 7, 1>;

struct MotionLimits {
  Vector7 velocity, acceleration, jerk;
  // The Panda's limits from the reference, times `scale` (keep below 1 for margin).
  static MotionLimits panda(double scale = 0.5) {
    MotionLimits m;
    for (int i = 0; i < 7; ++i) {
      m.velocity(i) = scale * PandaLimits::kDqMax[i];
      m.acceleration(i) = scale * PandaLimits::kDdqMax[i];
      m.jerk(i) = scale * PandaLimits::kJerkMax[i];
    }
    return m;
  }
};

// Per joint, three nested saturated loops: the wanted velocity (proportional to the error near the
// target, and never more than lets the joint stop in time with half its acceleration limit), the
// acceleration that reaches it (gain velocity_gain), and the jerk that reaches that acceleration
// within one tick; each clipped to its limit.
class JointMotionShaper {
 public:
  explicit JointMotionShaper(MotionLimits limits = MotionLimits::panda(),
                             double position_gain = 6.0, double velocity_gain = 25.0)
      : limits_(limits), kp_(position_gain), kv_(velocity_gain) {}

  // Starts at the measured position with zero velocity and acceleration (libfranka's rule).
  void reset(const Vector7& q_measured) {
    q_ = target_ = q_measured;
    dq_.setZero();
    ddq_.setZero();
  }
  void set_target(const Vector7& target) { target_ = target; }

  // One control tick of dt seconds; returns the commanded position.
  const Vector7& step(double dt) {
    for (int i = 0; i < 7; ++i) {
      const double e = target_(i) - q_(i);
      const double v = limits_.velocity(i), a = limits_.acceleration(i), j = limits_.jerk(i);
      const double speed = std::min({v, kp_ * std::abs(e), std::sqrt(a * std::abs(e))});
      const double v_want = std::copysign(speed, e);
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
  const MotionLimits& limits() const { return limits_; }

 private:
  MotionLimits limits_;
  double kp_, kv_;
  Vector7 q_ = Vector7::Zero(), dq_ = Vector7::Zero(), ddq_ = Vector7::Zero(),
          target_ = Vector7::Zero();
};

struct PalmIkOptions {
  Pose T_world_base = make_pose<double>(Matrix3::Identity(), Vector3(-0.55, 0.0, 0.0));
  // Where the LEAP palm frame sits on the Panda flange: measure your own mount.
  Pose T_flange_palm = make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.06));
  double max_joint_jump_rad = 0.5;  // between consecutive targets (20 Hz): more is a branch switch
};

// Palm pose (world) -> Panda joint targets, continuous along a target stream.
class PalmIk {
 public:
  explicit PalmIk(PalmIkOptions options = {}) : options_(options), arm_(options.T_flange_palm) {
    require_rigid("PalmIkOptions::T_world_base", options_.T_world_base);
  }

  const PandaArm& arm() const { return arm_; }
  const PalmIkOptions& options() const { return options_; }

  Pose palm_pose(const Vector7& q) const { return options_.T_world_base * arm_.hand_pose(q); }

  // Solves from the previous solution (or `seed`), without random restarts; throws HardwareError
  // naming the pose when the target is out of reach or would jump across an IK branch.
  Vector7 solve(const Pose& T_world_palm, const Vector7& seed) {
    IkOptions o;
    o.restarts = 0;
    const Pose target = inverse(options_.T_world_base) * T_world_palm;
    std::mt19937_64 gen(0);
    const IkResult r = arm_.inverse_kinematics(target, seed, gen, o);
    if (!r.success)
      throw HardwareError("franka", "no IK solution for the palm at " +
                                        detail::format_value(T_world_palm.translation()) +
                                        " (position error " +
                                        detail::format_value(r.position_error_m) + " m)");
    const Vector7 q = r.q;
    // The IK clamps to the limits; an arm target outside them is never sent, whatever happened.
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(q(i)) || q(i) < PandaLimits::kQMin[i] || q(i) > PandaLimits::kQMax[i])
        throw HardwareError("franka", "IK gave joint " + std::to_string(i + 1) + " = " +
                                          detail::format_value(q(i)) +
                                          " rad, outside the Panda's limits");
    const double jump = (q - seed).cwiseAbs().maxCoeff();
    if (jump > options_.max_joint_jump_rad)
      throw HardwareError("franka", "IK would jump " + detail::format_value(jump) +
                                        " rad between consecutive targets (branch switch)");
    return q;
  }

 private:
  PalmIkOptions options_;
  PandaArm arm_;
};

}  // namespace codex::franka_leap
