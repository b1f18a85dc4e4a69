// Environments for the PPO core: a single-environment concept, the vectorised-environment concept
// the trainer consumes, and ParallelVectorEnv, which steps N single environments on worker threads.
//
// Conventions (Gymnasium's vector API with autoreset): observations and actions are matrices with
// one environment per column. step() returns, per environment, the reward, terminated and truncated
// flags, and the next observation; where an episode ended, the next observation is already the
// first of a new episode and final_observations holds the last observation of the ended one (used
// to bootstrap truncated episodes). Episodes of length 1 (one action per episode, the primitive's
// case) are simply environments that report terminated on every step.
#pragma once

#include <codex/error.hpp>
#include <codex/parallel.hpp>

#include <Eigen/Core>

#include <concepts>
#include <istream>
#include <ostream>
#include <random>
#include <vector>

namespace codex {

struct EnvStep {
  Eigen::VectorXd observation;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

// One environment. reset(gen) starts an episode; step(action) advances it (action unclipped: the
// environment clips to its own limits). The generator is the environment's own.
template <typename E>
concept Environment = requires(E& e, const E& ce, const Eigen::VectorXd& action,
                               std::mt19937_64& gen) {
  { ce.observation_size() } -> std::convertible_to<int>;
  { ce.action_size() } -> std::convertible_to<int>;
  { e.reset(gen) } -> std::convertible_to<Eigen::VectorXd>;
  { e.step(action, gen) } -> std::convertible_to<EnvStep>;
};

// Optional: environments that can save and restore their state make training resumable bit for bit.
template <typename E>
concept SerializableEnvironment = Environment<E> &&
    requires(E& e, const E& ce, std::ostream& out, std::istream& in) {
  {ce.save_state(out)};
  {e.load_state(in)};
};

struct VectorStep {
  Eigen::MatrixXd observations;                                 // obs x N, after autoreset
  Eigen::VectorXd rewards;                                      // N
  Eigen::Array<bool, Eigen::Dynamic, 1> terminated, truncated;  // N
  Eigen::MatrixXd final_observations;  // obs x N; meaningful where terminated or truncated
};

template <typename V>
concept VectorEnvironment = requires(V& v, const V& cv, const Eigen::MatrixXd& actions,
                                     std::uint64_t seed) {
  { cv.num_envs() } -> std::convertible_to<int>;
  { cv.observation_size() } -> std::convertible_to<int>;
  { cv.action_size() } -> std::convertible_to<int>;
  { v.reset(seed) } -> std::convertible_to<Eigen::MatrixXd>;
  { v.step(actions) } -> std::convertible_to<VectorStep>;
};

// N copies of an Environment, environment i with its own generator seeded from (seed, i), stepped
// in contiguous chunks on num_threads threads (1 = inline; cheap environments are faster inline).
template <Environment Env>
class ParallelVectorEnv {
 public:
  ParallelVectorEnv(std::vector<Env> envs, int num_threads = 1)
      : envs_(std::move(envs)), gens_(envs_.size()), num_threads_(num_threads) {
    if (envs_.empty()) throw Error("ParallelVectorEnv needs at least one environment");
  }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int observation_size() const { return envs_.front().observation_size(); }
  int action_size() const { return envs_.front().action_size(); }
  std::vector<Env>& envs() { return envs_; }

  Eigen::MatrixXd reset(std::uint64_t seed) {
    Eigen::MatrixXd obs(observation_size(), num_envs());
    for (int i = 0; i < num_envs(); ++i) {
      std::seed_seq seq{seed, static_cast<std::uint64_t>(i)};
      gens_[i].seed(seq);
      obs.col(i) = envs_[i].reset(gens_[i]);
    }
    return obs;
  }

  VectorStep step(const Eigen::MatrixXd& actions) {
    if (actions.rows() != action_size() || actions.cols() != num_envs())
      detail::throw_bad_argument(
          "actions", std::to_string(actions.rows()) + "x" + std::to_string(actions.cols()),
          "must be " + std::to_string(action_size()) + "x" + std::to_string(num_envs()));
    VectorStep out;
    out.observations.resize(observation_size(), num_envs());
    out.final_observations.resize(observation_size(), num_envs());
    out.rewards.resize(num_envs());
    out.terminated.resize(num_envs());
    out.truncated.resize(num_envs());
    parallel_for_chunks(envs_.size(), num_threads_, [&](std::size_t begin, std::size_t end, int) {
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Index c = static_cast<Eigen::Index>(i);
        EnvStep s = envs_[i].step(actions.col(c), gens_[i]);
        out.rewards(c) = s.reward;
        out.terminated(c) = s.terminated;
        out.truncated(c) = s.truncated;
        out.final_observations.col(c) = s.observation;
        out.observations.col(c) =
            (s.terminated || s.truncated) ? envs_[i].reset(gens_[i]) : s.observation;
      }
    });
    return out;
  }

  void save_state(std::ostream& out) const requires SerializableEnvironment<Env> {
    for (std::size_t i = 0; i < envs_.size(); ++i) {
      envs_[i].save_state(out);
      out << gens_[i] << '\n';
    }
  }
  void load_state(std::istream& in) requires SerializableEnvironment<Env> {
    for (std::size_t i = 0; i < envs_.size(); ++i) {
      envs_[i].load_state(in);
      in >> gens_[i];
    }
    if (!in) throw Error("ParallelVectorEnv: environment state is truncated or malformed");
  }

 private:
  std::vector<Env> envs_;
  std::vector<std::mt19937_64> gens_;
  int num_threads_;
};

}  // namespace codex
