// Adam over a flat parameter vector, global gradient-norm clipping and linear learning-rate
// annealing, as the reference PPO implementations use them (torch.optim.Adam with eps = 1e-5,
// nn.utils.clip_grad_norm_ over all parameters).
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>

#include <cmath>

namespace codex {

template <typename Scalar>
class Adam {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  struct Options {
    double learning_rate = 3e-4;
    double beta1 = 0.9, beta2 = 0.999;
    double epsilon = 1e-5;  // the PPO references' value (torch's default is 1e-8)
  };

  Adam() = default;
  Adam(Eigen::Index num_params, Options options) : options_(options) {
    detail::require_positive("Adam::Options::learning_rate", options.learning_rate);
    detail::require_positive("Adam::Options::epsilon", options.epsilon);
    if (!(options.beta1 >= 0 && options.beta1 < 1 && options.beta2 >= 0 && options.beta2 < 1))
      throw Error("Adam: beta1 and beta2 must be in [0, 1)");
    m_ = Vector::Zero(num_params);
    v_ = Vector::Zero(num_params);
  }

  // One step with the current learning rate (torch's formulation: bias corrections applied to the
  // step size and to sqrt(v_hat) before adding epsilon).
  void step(Eigen::Ref<Vector> params, const Eigen::Ref<const Vector>& grads) {
    ++t_;
    const Scalar b1 = Scalar(options_.beta1), b2 = Scalar(options_.beta2);
    m_ = b1 * m_ + (Scalar(1) - b1) * grads;
    v_ = b2 * v_ + (Scalar(1) - b2) * grads.cwiseAbs2();
    const double bc1 = 1.0 - std::pow(options_.beta1, double(t_));
    const double bc2 = 1.0 - std::pow(options_.beta2, double(t_));
    const Scalar step_size = Scalar(learning_rate_ / bc1);
    const Scalar inv_sqrt_bc2 = Scalar(1.0 / std::sqrt(bc2));
    params.array() -=
        step_size * m_.array() / ((v_.array().sqrt() * inv_sqrt_bc2) + Scalar(options_.epsilon));
  }

  void set_learning_rate(double lr) { learning_rate_ = lr; }
  double learning_rate() const { return learning_rate_; }
  const Options& options() const { return options_; }
  long steps() const { return t_; }
  Vector& first_moment() { return m_; }
  Vector& second_moment() { return v_; }
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }
  void set_steps(long t) { t_ = t; }

 private:
  Options options_;
  double learning_rate_ = options_.learning_rate;
  Vector m_, v_;
  long t_ = 0;
};

// Scales grads in place so that their global L2 norm is at most max_norm (as clip_grad_norm_, with
// its 1e-6 in the denominator); returns the norm before clipping.
template <typename Derived>
double clip_gradient_norm(Eigen::MatrixBase<Derived>& grads, double max_norm) {
  const double norm = static_cast<double>(grads.norm());
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0) grads *= static_cast<typename Derived::Scalar>(coef);
  return norm;
}

// Linear annealing as CleanRL: lr at update u of n (1-based) is (1 - (u - 1) / n) * lr0.
inline double annealed_learning_rate(double lr0, long update, long num_updates) {
  return (1.0 - double(update - 1) / double(num_updates)) * lr0;
}

}  // namespace codex
