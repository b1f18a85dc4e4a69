// Running mean and variance (parallel merge formula of Chan et al., as gym's RunningMeanStd) for
// observation normalisation, and return-based reward scaling (gym's NormalizeReward).
#pragma once

#include <codex/distributed/communicator.hpp>
#include <codex/error.hpp>

#include <Eigen/Core>

#include <algorithm>

namespace codex {

class RunningMeanStd {
 public:
  RunningMeanStd() = default;
  // epsilon: the initial pseudo-count (gym uses 1e-4), so that the first batch dominates.
  explicit RunningMeanStd(Eigen::Index dim, double epsilon = 1e-4)
      : mean_(Eigen::VectorXd::Zero(dim)), var_(Eigen::VectorXd::Ones(dim)), count_(epsilon) {}

  // Merges a batch (dim x n, one sample per column).
  template <typename Derived>
  void update(const Eigen::MatrixBase<Derived>& batch) {
    if (batch.rows() != mean_.size())
      detail::throw_bad_argument("batch", std::to_string(batch.rows()) + " rows",
                                 "must have " + std::to_string(mean_.size()) + " rows");
    const double n = static_cast<double>(batch.cols());
    if (n == 0) return;
    const Eigen::MatrixXd b = batch.template cast<double>();
    const Eigen::VectorXd batch_mean = b.rowwise().mean();
    const Eigen::VectorXd batch_var = (b.colwise() - batch_mean).rowwise().squaredNorm() / n;
    merge(batch_mean, batch_var, n);
  }

  // Merges the union of every rank's batch (collective: every rank calls it with its own batch, all
  // end with the same statistics, equal to one update with all the ranks' columns, to rounding).
  // One rank: exactly update(batch).
  template <typename Derived>
  void update(const Eigen::MatrixBase<Derived>& batch, Communicator& comm) {
    if (!comm.distributed()) return update(batch);
    if (batch.rows() != mean_.size())
      detail::throw_bad_argument("batch", std::to_string(batch.rows()) + " rows",
                                 "must have " + std::to_string(mean_.size()) + " rows");
    const Eigen::MatrixXd b = batch.template cast<double>();
    const Eigen::Index d = mean_.size();
    // Pass 1: the count and the sum; pass 2: squared deviations from the union's mean.
    Eigen::VectorXd buffer(d + 1);
    buffer(0) = double(b.cols());
    buffer.tail(d) = b.rowwise().sum();
    comm.sum(buffer);
    const double n = buffer(0);
    if (n == 0) return;
    const Eigen::VectorXd batch_mean = buffer.tail(d) / n;
    Eigen::VectorXd squares = (b.colwise() - batch_mean).rowwise().squaredNorm();
    comm.sum(squares);
    merge(batch_mean, squares / n, n);
  }

  // Merges statistics of another sample set: mean, population variance and count.
  void merge(const Eigen::VectorXd& batch_mean, const Eigen::VectorXd& batch_var,
             double batch_count) {
    const Eigen::VectorXd delta = batch_mean - mean_;
    const double total = count_ + batch_count;
    mean_ += delta * (batch_count / total);
    const Eigen::VectorXd m2 = var_ * count_ + batch_var * batch_count +
                               delta.cwiseAbs2() * (count_ * batch_count / total);
    var_ = m2 / total;
    count_ = total;
  }

  // (x - mean) / sqrt(var + eps), clipped to [-clip, clip].
  template <typename Derived>
  auto normalize(const Eigen::MatrixBase<Derived>& x, double clip = 10.0, double eps = 1e-8) const {
    using S = typename Derived::Scalar;
    const Eigen::Matrix<S, Eigen::Dynamic, 1> m = mean_.cast<S>();
    const Eigen::Matrix<S, Eigen::Dynamic, 1> inv = (var_.array() + eps).rsqrt().matrix().cast<S>();
    return ((x.colwise() - m).array().colwise() * inv.array())
        .cwiseMax(S(-clip))
        .cwiseMin(S(clip))
        .matrix()
        .eval();
  }

  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }
  double count() const { return count_; }
  void set(Eigen::VectorXd mean, Eigen::VectorXd var, double count) {
    mean_ = std::move(mean);
    var_ = std::move(var);
    count_ = count;
  }

 private:
  Eigen::VectorXd mean_, var_;
  double count_ = 1e-4;
};

// Scales rewards by the running std of the discounted return of each environment (gym
// NormalizeReward): G = gamma * G * (1 - done) + r;  r' = clip(r / sqrt(var(G) + eps), +-clip).
class RewardScaler {
 public:
  RewardScaler() = default;
  RewardScaler(int num_envs, double gamma)
      : returns_(Eigen::VectorXd::Zero(num_envs)), rms_(1), gamma_(gamma) {}

  // rewards and dones are per environment for one step; returns the scaled rewards.
  // With a communicator, the return statistics are those of every rank's environments (collective).
  Eigen::VectorXd scale(const Eigen::VectorXd& rewards,
                        const Eigen::Array<bool, Eigen::Dynamic, 1>& dones, double clip = 10.0,
                        double eps = 1e-8, Communicator* comm = nullptr) {
    returns_ = returns_ * gamma_ + rewards;
    if (comm != nullptr)
      rms_.update(returns_.transpose(), *comm);
    else
      rms_.update(returns_.transpose());
    const double inv = 1.0 / std::sqrt(rms_.var()(0) + eps);
    for (Eigen::Index i = 0; i < returns_.size(); ++i)
      if (dones(i)) returns_(i) = 0.0;
    return (rewards * inv).cwiseMax(-clip).cwiseMin(clip);
  }

  const RunningMeanStd& statistics() const { return rms_; }
  RunningMeanStd& statistics() { return rms_; }
  Eigen::VectorXd& returns() { return returns_; }
  const Eigen::VectorXd& returns() const { return returns_; }

 private:
  Eigen::VectorXd returns_;
  RunningMeanStd rms_{1};
  double gamma_ = 0.99;
};

}  // namespace codex
