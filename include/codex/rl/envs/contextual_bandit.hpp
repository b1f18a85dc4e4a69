// A one-step continuous contextual bandit with a known optimum, for validating PPO on episodes of
// length 1 (the grasp-move-actuate primitive's case): context c ~ U[-1, 1]^3, best action a* = M c
// with a fixed 2x3 matrix M, reward = -|a - a*|^2, every step terminates the episode.
#pragma once

#include <codex/rl/vector_env.hpp>

namespace codex {

class ContextualBanditEnv {
 public:
  int observation_size() const { return 3; }
  int action_size() const { return 2; }

  static Eigen::Matrix<double, 2, 3> optimum_map() {
    Eigen::Matrix<double, 2, 3> M;
    M << 0.5, -0.3, 0.2, 0.1, 0.4, -0.5;
    return M;
  }
  static Eigen::VectorXd optimal_action(const Eigen::VectorXd& context) {
    return optimum_map() * context;
  }

  Eigen::VectorXd reset(std::mt19937_64& gen) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double a = u(gen), b = u(gen), c = u(gen);
    context_ = Eigen::Vector3d(a, b, c);
    return context_;
  }

  EnvStep step(const Eigen::VectorXd& action, std::mt19937_64&) {
    const double reward = -(action - optimal_action(context_)).squaredNorm();
    return {context_, reward, true, false};
  }

  void save_state(std::ostream& out) const {
    out.precision(17);
    out << context_(0) << ' ' << context_(1) << ' ' << context_(2) << '\n';
  }
  void load_state(std::istream& in) { in >> context_(0) >> context_(1) >> context_(2); }

 private:
  Eigen::VectorXd context_ = Eigen::VectorXd::Zero(3);
};

}  // namespace codex
