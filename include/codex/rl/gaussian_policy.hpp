// The PPO actor-critic: a diagonal Gaussian policy with a state-independent log-std and a separate
// value network, all parameters in one flat vector [actor | critic | log_std] (one Adam, one global
// gradient norm, one checkpoint), and the PPO minibatch loss with its exact gradient.
#pragma once

#include <codex/rl/mlp.hpp>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>

namespace codex {

template <typename Scalar>
using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

struct ActorCriticShape {
  int observation_size = 0;
  int action_size = 0;
  std::vector<int> actor_hidden{64, 64};
  std::vector<int> critic_hidden{64, 64};
  Activation activation = Activation::kTanh;
};

// One minibatch, one sample per column.
template <typename Scalar>
struct PpoMinibatch {
  MatrixX<Scalar> observations;  // obs x B (already normalised if normalisation is on)
  MatrixX<Scalar> actions;       // act x B, unclipped, as sampled
  VectorX<Scalar> old_log_probs, advantages, returns, old_values;  // B
};

// Copies samples order[start, start + size) of a flat rollout into mb (reusing its storage).
template <typename Scalar, typename Index>
void gather_minibatch(const std::vector<Index>& order, Eigen::Index start, Eigen::Index size,
                      const MatrixX<Scalar>& observations, const MatrixX<Scalar>& actions,
                      const VectorX<Scalar>& log_probs, const VectorX<Scalar>& advantages,
                      const VectorX<Scalar>& returns, const VectorX<Scalar>& values,
                      PpoMinibatch<Scalar>& mb) {
  mb.observations.resize(observations.rows(), size);
  mb.actions.resize(actions.rows(), size);
  mb.advantages.resize(size);
  mb.returns.resize(size);
  mb.old_values.resize(size);
  mb.old_log_probs.resize(size);
  for (Eigen::Index k = 0; k < size; ++k) {
    const auto i = static_cast<Eigen::Index>(order[static_cast<std::size_t>(start + k)]);
    mb.observations.col(k) = observations.col(i);
    mb.actions.col(k) = actions.col(i);
    mb.advantages(k) = advantages(i);
    mb.returns(k) = returns(i);
    mb.old_values(k) = values(i);
    mb.old_log_probs(k) = log_probs(i);
  }
}

struct PpoLossOptions {
  double clip_coef = 0.2;
  bool clip_value_loss = true;  // CleanRL: true; ManiSkill3: false
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  bool normalize_advantages =
      true;  // per minibatch: (A - mean) / (std + 1e-8), std unbiased as torch
};

struct PpoLossTerms {
  double total = 0, policy = 0, value = 0, entropy = 0, approx_kl = 0, clip_fraction = 0;
};

template <typename Scalar>
class ActorCritic {
 public:
  ActorCritic() = default;
  explicit ActorCritic(ActorCriticShape shape) : shape_(std::move(shape)) {
    if (shape_.observation_size < 1 || shape_.action_size < 1)
      throw Error("ActorCritic: observation_size and action_size must be >= 1");
    std::vector<int> a{shape_.observation_size}, c{shape_.observation_size};
    a.insert(a.end(), shape_.actor_hidden.begin(), shape_.actor_hidden.end());
    c.insert(c.end(), shape_.critic_hidden.begin(), shape_.critic_hidden.end());
    a.push_back(shape_.action_size);
    c.push_back(1);
    actor_ = Mlp<Scalar>(a, shape_.activation);
    critic_ = Mlp<Scalar>(c, shape_.activation);
    params_ =
        VectorX<Scalar>::Zero(actor_.num_params() + critic_.num_params() + shape_.action_size);
  }

  // Orthogonal init with the reference gains: sqrt(2) hidden, 0.01 policy head, 1 value head; zero
  // biases; log-std constant.
  template <typename Generator>
  void initialize(Generator& gen, double initial_log_std) {
    actor_.initialize(actor_params(), gen, std::sqrt(2.0), 0.01);
    critic_.initialize(critic_params(), gen, std::sqrt(2.0), 1.0);
    log_std().setConstant(Scalar(initial_log_std));
  }

  const ActorCriticShape& shape() const { return shape_; }
  const Mlp<Scalar>& actor() const { return actor_; }
  const Mlp<Scalar>& critic() const { return critic_; }
  VectorX<Scalar>& params() { return params_; }
  const VectorX<Scalar>& params() const { return params_; }
  Eigen::Index num_params() const { return params_.size(); }

  Scalar* actor_params() { return params_.data(); }
  const Scalar* actor_params() const { return params_.data(); }
  Scalar* critic_params() { return params_.data() + actor_.num_params(); }
  const Scalar* critic_params() const { return params_.data() + actor_.num_params(); }
  Eigen::Map<VectorX<Scalar>> log_std() {
    return {params_.data() + actor_.num_params() + critic_.num_params(), shape_.action_size};
  }
  Eigen::Map<const VectorX<Scalar>> log_std() const {
    return {params_.data() + actor_.num_params() + critic_.num_params(), shape_.action_size};
  }

  // Policy mean (act x B) and values (B) of a batch of observations.
  MatrixX<Scalar> mean_action(const Eigen::Ref<const MatrixX<Scalar>>& obs) const {
    typename Mlp<Scalar>::Cache cache;
    return actor_.forward(actor_params(), obs, cache);
  }
  VectorX<Scalar> value(const Eigen::Ref<const MatrixX<Scalar>>& obs) const {
    typename Mlp<Scalar>::Cache cache;
    return critic_.forward(critic_params(), obs, cache).row(0).transpose();
  }

  // Samples actions a = mu + sigma eps; returns log-probs in log_probs (summed over dimensions).
  template <typename Generator>
  MatrixX<Scalar> sample(const Eigen::Ref<const MatrixX<Scalar>>& obs, Generator& gen,
                         VectorX<Scalar>& log_probs) const {
    MatrixX<Scalar> mu = mean_action(obs);
    std::normal_distribution<double> normal(0.0, 1.0);
    const VectorX<Scalar> sigma = log_std().array().exp();
    MatrixX<Scalar> eps(mu.rows(), mu.cols());
    for (Eigen::Index j = 0; j < eps.cols(); ++j)
      for (Eigen::Index i = 0; i < eps.rows(); ++i) eps(i, j) = Scalar(normal(gen));
    MatrixX<Scalar> a = mu + (eps.array().colwise() * sigma.array()).matrix();
    log_probs = log_prob(a, mu);
    return a;
  }

  // log N(a; mu, diag(sigma^2)) summed over action dimensions, per column.
  VectorX<Scalar> log_prob(const MatrixX<Scalar>& a, const MatrixX<Scalar>& mu) const {
    const VectorX<Scalar> ls = log_std();
    const VectorX<Scalar> inv_var = (Scalar(-2) * ls.array()).exp();
    const Scalar constant =
        ls.sum() + Scalar(0.5 * std::log(2.0 * std::numbers::pi)) * Scalar(ls.size());
    const Eigen::Array<Scalar, 1, Eigen::Dynamic> quad =
        ((a - mu).array().square().colwise() * inv_var.array()).colwise().sum();
    return (Scalar(-0.5) * quad - constant).matrix().transpose();
  }

  // Entropy of the policy (state independent): sum over dimensions of 0.5 + 0.5 log(2 pi) +
  // log_std.
  Scalar entropy() const {
    return log_std().sum() +
           Scalar(0.5 + 0.5 * std::log(2.0 * std::numbers::pi)) * Scalar(log_std().size());
  }

  // Buffers of loss_and_gradient, kept by the caller so that repeated minibatches do not allocate.
  struct Workspace {
    typename Mlp<Scalar>::Cache actor_cache, critic_cache;
    MatrixX<Scalar> d_mu, d_v;
  };

  // The PPO loss of a minibatch (pg - ent_coef * H + vf_coef * L_v) and its gradient with respect
  // to every parameter, written into grads (resized and overwritten).
  PpoLossTerms loss_and_gradient(const PpoMinibatch<Scalar>& mb, const PpoLossOptions& opt,
                                 VectorX<Scalar>& grads) const {
    Workspace ws;
    return loss_and_gradient(mb, opt, grads, ws);
  }

  PpoLossTerms loss_and_gradient(const PpoMinibatch<Scalar>& mb, const PpoLossOptions& opt,
                                 VectorX<Scalar>& grads, Workspace& ws) const {
    const Eigen::Index B = mb.observations.cols();
    grads.setZero(num_params());
    auto& actor_cache = ws.actor_cache;
    auto& critic_cache = ws.critic_cache;
    const MatrixX<Scalar>& mu = actor_.forward(actor_params(), mb.observations, actor_cache);
    const MatrixX<Scalar>& v_out = critic_.forward(critic_params(), mb.observations, critic_cache);
    const VectorX<Scalar> new_values = v_out.row(0).transpose();
    const VectorX<Scalar> new_log_probs = log_prob(mb.actions, mu);
    const VectorX<Scalar> log_ratio = new_log_probs - mb.old_log_probs;
    const VectorX<Scalar> ratio = log_ratio.array().exp();

    VectorX<Scalar> adv = mb.advantages;
    if (opt.normalize_advantages && B > 1) {
      const Scalar mean = adv.mean();
      const Scalar std = std::sqrt((adv.array() - mean).square().sum() / Scalar(B - 1));
      adv = (adv.array() - mean) / (std + Scalar(1e-8));
    }

    PpoLossTerms terms;
    const Scalar clip = Scalar(opt.clip_coef);
    VectorX<Scalar> d_logp(B);  // dL/d new_log_prob
    double pg = 0.0, clipped = 0.0;
    for (Eigen::Index i = 0; i < B; ++i) {
      const Scalar r = ratio(i);
      const Scalar unclipped_loss = -adv(i) * r;
      const Scalar clipped_loss = -adv(i) * std::clamp(r, Scalar(1) - clip, Scalar(1) + clip);
      // max(unclipped, clipped): the gradient flows through the unclipped term when it is the max.
      const bool use_unclipped = unclipped_loss >= clipped_loss;
      pg += static_cast<double>(use_unclipped ? unclipped_loss : clipped_loss);
      d_logp(i) = use_unclipped ? -adv(i) * r / Scalar(B) : Scalar(0);
      clipped += std::abs(static_cast<double>(r) - 1.0) > opt.clip_coef;
    }
    terms.policy = pg / double(B);
    terms.clip_fraction = clipped / double(B);
    terms.approx_kl = static_cast<double>(((ratio.array() - Scalar(1)) - log_ratio.array()).mean());

    VectorX<Scalar> d_value(B);
    double vloss = 0.0;
    for (Eigen::Index i = 0; i < B; ++i) {
      const Scalar diff = new_values(i) - mb.returns(i);
      if (opt.clip_value_loss) {
        const Scalar delta = std::clamp(new_values(i) - mb.old_values(i), -clip, clip);
        const Scalar clipped_diff = mb.old_values(i) + delta - mb.returns(i);
        const bool use_unclipped = diff * diff >= clipped_diff * clipped_diff;
        vloss +=
            0.5 * static_cast<double>(use_unclipped ? diff * diff : clipped_diff * clipped_diff);
        const bool inside = std::abs(new_values(i) - mb.old_values(i)) < clip;
        d_value(i) = use_unclipped ? diff : (inside ? clipped_diff : Scalar(0));
      } else {
        vloss += 0.5 * static_cast<double>(diff * diff);
        d_value(i) = diff;
      }
    }
    terms.value = vloss / double(B);
    d_value *= Scalar(opt.vf_coef) / Scalar(B);
    terms.entropy = static_cast<double>(entropy());
    terms.total = terms.policy - opt.ent_coef * terms.entropy + opt.vf_coef * terms.value;

    // Through the log-prob: d logp / d mu = (a - mu) / sigma^2; d logp / d log_std = z^2 - 1.
    const VectorX<Scalar> inv_var = (Scalar(-2) * log_std().array()).exp();
    const MatrixX<Scalar> diff = mb.actions - mu;
    MatrixX<Scalar>& d_mu = ws.d_mu;
    d_mu = (diff.array().colwise() * inv_var.array()).matrix();
    d_mu.array().rowwise() *= d_logp.transpose().array();
    const VectorX<Scalar> z2_minus_1_weighted =
        ((diff.array().square().colwise() * inv_var.array()) - Scalar(1)).matrix() * d_logp;
    Eigen::Map<VectorX<Scalar>>(grads.data() + actor_.num_params() + critic_.num_params(),
                                shape_.action_size) =
        z2_minus_1_weighted - VectorX<Scalar>::Constant(shape_.action_size, Scalar(opt.ent_coef));

    actor_.backward(actor_params(), grads.data(), actor_cache, d_mu);
    ws.d_v = d_value.transpose();
    critic_.backward(critic_params(), grads.data() + actor_.num_params(), critic_cache, ws.d_v);
    return terms;
  }

 private:
  ActorCriticShape shape_;
  Mlp<Scalar> actor_, critic_;
  VectorX<Scalar> params_;
};

}  // namespace codex
