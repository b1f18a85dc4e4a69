// Generalised advantage estimation with separate terminated and truncated flags.
//
// For step t of one environment, with V_next the value of what follows it:
//   terminated: the episode really ended; nothing follows: V_next = 0.
//   truncated:  the episode was cut (time limit); what follows is the final observation, whose
//   value
//               bootstraps: V_next = V(final observation)  (ManiSkill3, SB3).
//   otherwise:  V_next = V(obs_{t+1}) (for the last step of a rollout, the value of the next
//               observation the environment returned).
//   delta_t = r_t + gamma V_next - V_t,
//   A_t = delta_t + gamma lambda (1 - done_t) A_{t+1},  done = terminated or truncated,
//   returns_t = A_t + V_t.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>

namespace codex {

// Arrays are (num_steps x num_envs), column-major: entry (t, e). next_values(t, e) is V_next as
// above for the non-terminated case (the caller puts V(final obs) at truncated steps and
// V(obs_{t+1}) elsewhere); it is ignored where terminated.
template <typename Scalar>
void compute_gae(const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& rewards,
                 const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& values,
                 const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& next_values,
                 const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>& terminated,
                 const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>& truncated, double gamma,
                 double lambda, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& advantages,
                 Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& returns) {
  const Eigen::Index T = rewards.rows(), N = rewards.cols();
  const auto same = [&](Eigen::Index r, Eigen::Index c, const char* name) {
    if (r != T || c != N)
      detail::throw_bad_argument(
          name, std::to_string(r) + "x" + std::to_string(c),
          "must be " + std::to_string(T) + "x" + std::to_string(N) + " like rewards");
  };
  same(values.rows(), values.cols(), "values");
  same(next_values.rows(), next_values.cols(), "next_values");
  same(terminated.rows(), terminated.cols(), "terminated");
  same(truncated.rows(), truncated.cols(), "truncated");
  advantages.resize(T, N);
  const Scalar g = Scalar(gamma), gl = Scalar(gamma * lambda);
  for (Eigen::Index e = 0; e < N; ++e) {
    Scalar next_advantage = 0;
    for (Eigen::Index t = T - 1; t >= 0; --t) {
      const bool term = terminated(t, e), done = term || truncated(t, e);
      const Scalar v_next = term ? Scalar(0) : next_values(t, e);
      const Scalar delta = rewards(t, e) + g * v_next - values(t, e);
      next_advantage = delta + (done ? Scalar(0) : gl * next_advantage);
      advantages(t, e) = next_advantage;
    }
  }
  returns = advantages + values;
}

}  // namespace codex
