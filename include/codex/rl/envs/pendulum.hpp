// Pendulum-v1 with Gymnasium's exact dynamics (gymnasium/envs/classic_control/pendulum.py):
// g = 10, m = l = 1, dt = 0.05, max speed 8, max torque 2; observation [cos th, sin th, thdot];
// reward = -(angle_normalize(th)^2 + 0.1 thdot^2 + 0.001 u^2) with u = clip(action, -2, 2);
// reset th ~ U[-pi, pi], thdot ~ U[-1, 1]; truncated after 200 steps, never terminated.
#pragma once

#include <codex/rl/vector_env.hpp>

#include <cmath>
#include <numbers>

namespace codex {

class PendulumEnv {
 public:
  static constexpr double kGravity = 10.0, kMass = 1.0, kLength = 1.0, kDt = 0.05;
  static constexpr double kMaxSpeed = 8.0, kMaxTorque = 2.0;
  static constexpr int kMaxEpisodeSteps = 200;

  int observation_size() const { return 3; }
  int action_size() const { return 1; }

  static double angle_normalize(double x) {
    const double two_pi = 2.0 * std::numbers::pi;
    // Python's % is a floored modulo: the result has the divisor's sign.
    double r = std::fmod(x + std::numbers::pi, two_pi);
    if (r < 0) r += two_pi;
    return r - std::numbers::pi;
  }

  Eigen::VectorXd reset(std::mt19937_64& gen) {
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi),
        speed(-1.0, 1.0);
    theta_ = angle(gen);
    theta_dot_ = speed(gen);
    steps_ = 0;
    return observation();
  }

  EnvStep step(const Eigen::VectorXd& action, std::mt19937_64&) {
    const double u = std::clamp(action(0), -kMaxTorque, kMaxTorque);
    const double th = theta_, thdot = theta_dot_;
    const double cost = std::pow(angle_normalize(th), 2) + 0.1 * thdot * thdot + 0.001 * u * u;
    double new_thdot = thdot + (3.0 * kGravity / (2.0 * kLength) * std::sin(th) +
                                3.0 / (kMass * kLength * kLength) * u) *
                                   kDt;
    new_thdot = std::clamp(new_thdot, -kMaxSpeed, kMaxSpeed);
    theta_ = th + new_thdot * kDt;
    theta_dot_ = new_thdot;
    ++steps_;
    return {observation(), -cost, false, steps_ >= kMaxEpisodeSteps};
  }

  void set_state(double theta, double theta_dot) {
    theta_ = theta;
    theta_dot_ = theta_dot;
  }
  double theta() const { return theta_; }
  double theta_dot() const { return theta_dot_; }

  void save_state(std::ostream& out) const {
    out.precision(17);
    out << theta_ << ' ' << theta_dot_ << ' ' << steps_ << '\n';
  }
  void load_state(std::istream& in) { in >> theta_ >> theta_dot_ >> steps_; }

 private:
  Eigen::VectorXd observation() const {
    return Eigen::Vector3d(std::cos(theta_), std::sin(theta_), theta_dot_);
  }
  double theta_ = 0.0, theta_dot_ = 0.0;
  int steps_ = 0;
};

}  // namespace codex
