// The Panda over libfranka 0.9.x (>= 0.9.1, < 0.10: the Panda; 0.10+ is for FR3): joint impedance
// torque control at 1 kHz towards a target that JointMotionShaper moves within the velocity,
// acceleration and jerk limits, started at the measured state with zero velocity; each target is
// one of a stream, due when the next one is sent (its speed fed forward).
//
//   tau = k (q_d - q) - d dq + coriolis      (JointImpedance::panda(), codex/kinematics/arm_motion.hpp)
// then franka::limitRate on the torque rate (the robot compensates gravity itself). A
// ControlException (a reflex, a limit violation) ends the motion, is recorded with its message,
// and is followed by automaticErrorRecovery(); ready() then reports it, and the executor stops.
//
// Compiled only when CMake finds libfranka (CODEX_HAS_LIBFRANKA); see
// examples/franka_leap/README.md.
#pragma once

#ifndef CODEX_HAS_LIBFRANKA
#error "franka_arm.hpp needs libfranka 0.9.x (find_package(Franka) defines CODEX_HAS_LIBFRANKA)"
#endif

#include <codex/kinematics/arm_motion.hpp>

#include <franka/exception.h>
#include <franka/model.h>
#include <franka/rate_limiting.h>
#include <franka/robot.h>

#include <atomic>
#include <mutex>
#include <thread>

namespace codex::franka_leap {

class FrankaArm {
 public:
  explicit FrankaArm(const std::string& robot_ip, MotionLimits limits = MotionLimits::panda(0.5),
                     franka::RealtimeConfig realtime = franka::RealtimeConfig::kEnforce)
      : robot_(robot_ip, realtime), model_(robot_.loadModel()), shaper_(limits) {
    const franka::RobotState s = robot_.readOnce();
    measured_ = Eigen::Map<const Vector7>(s.q.data());
    shaper_.reset(measured_);
    thread_ = std::thread([this] { run(); });
  }
  FrankaArm(const FrankaArm&) = delete;
  FrankaArm& operator=(const FrankaArm&) = delete;
  ~FrankaArm() {
    stop();
    if (thread_.joinable()) thread_.join();
  }

  ReadyStatus ready() const {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) return {false, error_};
    if (finished_) return {false, "the control loop has ended"};
    return {true, ""};
  }
  // The next target of the stream, due in arrive_in_s (JointMotionShaper::follow).
  void set_target(const Vector7& q, double arrive_in_s) {
    std::lock_guard lock(mutex_);
    shaper_.follow(q, arrive_in_s);
  }
  Vector7 joint_positions() const {
    std::lock_guard lock(mutex_);
    return measured_;
  }
  bool real_time() const { return true; }
  void wait(double) {}
  void stop() noexcept { stop_requested_ = true; }

 private:
  void run() {
    const JointImpedance gains = JointImpedance::panda();
    try {
      robot_.control([this, gains](const franka::RobotState& state,
                                   franka::Duration period) -> franka::Torques {
        Vector7 q_d;
        {
          std::lock_guard lock(mutex_);
          measured_ = Eigen::Map<const Vector7>(state.q.data());
          const double dt = period.toSec();
          q_d = dt > 0 ? shaper_.step(dt) : shaper_.position();
        }
        const std::array<double, 7> coriolis = model_.coriolis(state);
        std::array<double, 7> tau{};
        const Vector7 tau_impedance =
            gains.torque(q_d, Eigen::Map<const Vector7>(state.q.data()),
                         Eigen::Map<const Vector7>(state.dq.data()));
        for (int i = 0; i < 7; ++i) tau[i] = tau_impedance(i) + coriolis[i];
        const franka::Torques out(franka::limitRate(franka::kMaxTorqueRate, tau, state.tau_J_d));
        if (stop_requested_) return franka::MotionFinished(out);
        return out;
      });
    } catch (const franka::ControlException& e) {
      record(std::string("control exception: ") + e.what());
      try {
        robot_.automaticErrorRecovery();
      } catch (const franka::Exception& r) {
        record(std::string("control exception, then recovery failed: ") + r.what());
      }
    } catch (const franka::Exception& e) {
      record(std::string("libfranka: ") + e.what());
    }
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  void record(const std::string& what) {
    std::lock_guard lock(mutex_);
    error_ = what;
  }

  franka::Robot robot_;
  franka::Model model_;
  mutable std::mutex mutex_;
  JointMotionShaper shaper_;
  Vector7 measured_ = Vector7::Zero();
  std::string error_;
  bool finished_ = false;
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

}  // namespace codex::franka_leap
