// The LEAP hand's 16 XC330 servos on one Dynamixel bus: the LEAP start-up sequence, then a control
// loop of one SYNC_WRITE of goal positions and one SYNC_READ of current, velocity and position.
//
// Angles: codex uses the simulation convention (0 = the flat hand of the URDF); a motor reads
// sim + pi (a flat hand reads ~2048 ticks), at 4096 ticks per turn. Joint k of codex's order drives
// motor motor_ids[k] (identity for LEAP: codex's joint order is the motor-id order). Every target
// is clipped to the URDF joint limits and rate-limited (max_speed_rad_s); the servos' current is
// capped by Goal Current (register 102, LEAP's "current limit"). Any bus failure stops the hand:
// torque off for every servo that still listens, then the error is rethrown naming the servo.
#pragma once

#include "dynamixel_bus.hpp"

#include <codex/kinematics/leap_hand.hpp>

#include <numbers>

namespace codex::dynamixel {

// XC330 control table (e-Manual): address, size.
struct Xc330 {
  static constexpr std::uint16_t kBaudRate = 8, kOperatingMode = 11, kCurrentLimit = 38,
                                 kTorqueEnable = 64, kHardwareError = 70, kPositionD = 80,
                                 kPositionI = 82, kPositionP = 84, kGoalCurrent = 102,
                                 kGoalPosition = 116, kPresentCurrent = 126, kPresentVelocity = 128,
                                 kPresentPosition = 132, kTemperature = 146;
  static constexpr std::uint8_t kCurrentBasedPositionMode = 5;
  static constexpr double kTicksPerRad = 4096.0 / (2 * std::numbers::pi);
  static constexpr double kRpmPerVelocityUnit = 0.229;
};

struct LeapHandDriverOptions {
  std::array<std::uint8_t, 16> motor_ids{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  int position_p = 600, position_d = 200, position_i = 0;
  double abduction_gain_scale = 0.75;  // LEAP: motors 0, 4, 8 at 0.75 x the gains
  std::array<int, 3> abduction_motors{0, 4, 8};
  int goal_current_ma = 350;     // ~300 mA safe on the lite hand, up to 550 on the full
  double max_speed_rad_s = 4.0;  // target rate limit per joint
};

struct LeapHandState {
  Eigen::VectorXd position_rad = Eigen::VectorXd::Zero(16);  // simulation convention, codex order
  Eigen::VectorXd velocity_rad_s = Eigen::VectorXd::Zero(16);
  Eigen::VectorXd current_ma = Eigen::VectorXd::Zero(16);
};

// A hand target clipped to [lower, upper] and moved at most max_step from the previous target.
inline Eigen::VectorXd clip_and_rate_limit(const Eigen::VectorXd& previous,
                                           const Eigen::VectorXd& target,
                                           const Eigen::VectorXd& lower,
                                           const Eigen::VectorXd& upper, double max_step) {
  const Eigen::VectorXd clipped = target.cwiseMax(lower).cwiseMin(upper);
  return previous + (clipped - previous).cwiseMax(-max_step).cwiseMin(max_step);
}

inline std::int32_t sim_angle_to_ticks(double sim_rad) {
  return static_cast<std::int32_t>(std::lround((sim_rad + std::numbers::pi) * Xc330::kTicksPerRad));
}
inline double ticks_to_sim_angle(std::int32_t ticks) {
  return ticks / Xc330::kTicksPerRad - std::numbers::pi;
}

class LeapHandDriver {
 public:
  LeapHandDriver(DynamixelBus& bus, LeapHandDriverOptions options = {})
      : bus_(&bus), options_(options) {
    if (options_.goal_current_ma <= 0 || options_.goal_current_ma > 550)
      throw Error("LeapHandDriverOptions::goal_current_ma = " +
                  std::to_string(options_.goal_current_ma) + " must be in (0, 550] mA");
    detail::require_positive("LeapHandDriverOptions::max_speed_rad_s", options_.max_speed_rad_s);
    lower_ = hand_.tree().lower_limits();
    upper_ = hand_.tree().upper_limits();
  }

  // Pings every servo (naming each that is missing), then: torque off, current-based position mode,
  // P/I/D gains (abduction motors scaled), goal current, torque on. Reads the start position so the
  // first target can start from where the hand is.
  void start() {
    guarded([&] {
      std::vector<int> missing;
      for (std::uint8_t id : options_.motor_ids) {
        try {
          bus_->ping(id);
        } catch (const DynamixelError&) {
          missing.push_back(id);
        }
      }
      if (!missing.empty()) {
        std::string list;
        for (int id : missing) list += (list.empty() ? "" : ", ") + std::to_string(id);
        throw DynamixelError(missing.front(), "not answering PING (missing servos: " + list + ")");
      }
      for (std::uint8_t id : options_.motor_ids) {
        bus_->write_value(id, Xc330::kTorqueEnable, 0, 1);
        bus_->write_value(id, Xc330::kOperatingMode, Xc330::kCurrentBasedPositionMode, 1);
        const bool abduction =
            std::find(options_.abduction_motors.begin(), options_.abduction_motors.end(), id) !=
            options_.abduction_motors.end();
        const double s = abduction ? options_.abduction_gain_scale : 1.0;
        bus_->write_value(id, Xc330::kPositionP,
                          static_cast<std::uint32_t>(std::lround(options_.position_p * s)), 2);
        bus_->write_value(id, Xc330::kPositionI,
                          static_cast<std::uint32_t>(std::lround(options_.position_i * s)), 2);
        bus_->write_value(id, Xc330::kPositionD,
                          static_cast<std::uint32_t>(std::lround(options_.position_d * s)), 2);
        bus_->write_value(id, Xc330::kGoalCurrent,
                          static_cast<std::uint32_t>(options_.goal_current_ma), 2);
        bus_->write_value(id, Xc330::kTorqueEnable, 1, 1);
      }
      last_target_ = read().position_rad.cwiseMax(lower_).cwiseMin(upper_);
      started_ = true;
    });
  }

  // Sends goal positions towards q_target (codex order, simulation angles), clipped to the joint
  // limits and moved at most max_speed_rad_s * dt from the previous target. Returns what was sent.
  Eigen::VectorXd command(const Eigen::VectorXd& q_target, double dt) {
    if (!started_) throw Error("LeapHandDriver::command before start()");
    if (q_target.size() != 16 || !q_target.allFinite())
      detail::throw_bad_argument("q_target", detail::format_value(q_target),
                                 "must be 16 finite angles");
    const Eigen::VectorXd goal = limited_target(q_target, dt);
    guarded([&] {
      std::vector<SyncWriteItem> items;
      for (int k = 0; k < 16; ++k) {
        SyncWriteItem item;
        item.id = options_.motor_ids[k];
        append_le(item.data, static_cast<std::uint32_t>(sim_angle_to_ticks(goal(k))), 4);
        items.push_back(std::move(item));
      }
      bus_->sync_write(Xc330::kGoalPosition, 4, items);
    });
    last_target_ = goal;
    return goal;
  }

  // The clipping and rate limiting of command(), without sending.
  Eigen::VectorXd limited_target(const Eigen::VectorXd& q_target, double dt) const {
    return clip_and_rate_limit(last_target_, q_target, lower_, upper_,
                               options_.max_speed_rad_s * std::max(0.0, dt));
  }

  // One SYNC_READ at Present Current (126), 10 bytes: current (2), velocity (4), position (4).
  LeapHandState read() {
    LeapHandState s;
    guarded([&] {
      const auto data = bus_->sync_read(Xc330::kPresentCurrent, 10, options_.motor_ids);
      for (int k = 0; k < 16; ++k) {
        const auto& d = data[static_cast<std::size_t>(k)];
        s.current_ma(k) = static_cast<std::int16_t>(read_le(d, 0, 2));
        const double rpm = static_cast<std::int32_t>(read_le(d, 2, 4)) * Xc330::kRpmPerVelocityUnit;
        s.velocity_rad_s(k) = rpm * 2 * std::numbers::pi / 60.0;
        s.position_rad(k) = ticks_to_sim_angle(static_cast<std::int32_t>(read_le(d, 6, 4)));
      }
    });
    last_state_ = s;
    return s;
  }

  // Torque off for every servo, ignoring the ones that no longer answer. Never throws.
  void stop() noexcept {
    for (std::uint8_t id : options_.motor_ids) {
      try {
        bus_->write_value(id, Xc330::kTorqueEnable, 0, 1);
      } catch (...) {
      }
    }
    started_ = false;
  }

  bool started() const { return started_; }
  const Eigen::VectorXd& last_target() const { return last_target_; }
  const LeapHandState& last_state() const { return last_state_; }
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }

 private:
  template <typename F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const DynamixelError&) {
      stop();
      throw;
    } catch (const SerialError& e) {
      stop();
      throw HardwareError("LEAP hand bus", e.what());
    }
  }

  DynamixelBus* bus_;
  LeapHandDriverOptions options_;
  LeapHand hand_;
  Eigen::VectorXd lower_, upper_;
  Eigen::VectorXd last_target_ = Eigen::VectorXd::Zero(16);
  LeapHandState last_state_;
  bool started_ = false;
};

}  // namespace codex::dynamixel
