// The codex side of the PPO update benchmark, shared by ppo_update_benchmark and (beside its
// LibTorch twin) ppo_update_libtorch_benchmark: samples per second through one epoch (shuffled
// minibatches of 512, loss, gradient, clipping, Adam) for 3 x 256 tanh actor and critic, 64-d
// observations, 38-d actions (the primitive's action size), on `threads` threads (Eigen's OpenMP
// GEMM).
#pragma once

#include <codex/rl/adam.hpp>
#include <codex/rl/gaussian_policy.hpp>

#include <benchmark/benchmark.h>

#include <numeric>
#include <random>

namespace codex_benchmarks {

constexpr int kPpoObservations = 64, kPpoActions = 38, kPpoMinibatch = 512, kPpoSamples = 8192;

template <typename Scalar>
void BM_PpoEpoch(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  Eigen::setNbThreads(threads);
  const int obs = kPpoObservations, act = kPpoActions, minibatch = kPpoMinibatch,
            samples = kPpoSamples;
  codex::ActorCritic<Scalar> agent(codex::ActorCriticShape{
      obs, act, {256, 256, 256}, {256, 256, 256}, codex::Activation::kTanh});
  std::mt19937_64 gen(1);
  agent.initialize(gen, -0.5);
  codex::Adam<Scalar> adam(agent.num_params(), {3e-4, 0.9, 0.999, 1e-5});
  std::normal_distribution<double> n(0, 1);
  const auto random = [&](Eigen::Index r, Eigen::Index c) {
    codex::MatrixX<Scalar> m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = Scalar(n(gen));
    return m;
  };
  const codex::MatrixX<Scalar> all_obs = random(obs, samples), all_act = random(act, samples);
  const codex::VectorX<Scalar> all_adv = random(samples, 1), all_ret = random(samples, 1),
                               all_val = random(samples, 1);
  const codex::VectorX<Scalar> all_logp = agent.log_prob(all_act, agent.mean_action(all_obs));
  std::vector<int> order(samples);
  std::iota(order.begin(), order.end(), 0);
  codex::PpoMinibatch<Scalar> mb;
  codex::VectorX<Scalar> grads;
  typename codex::ActorCritic<Scalar>::Workspace ws;
  codex::PpoLossOptions options;
  for (auto _ : state) {
    std::shuffle(order.begin(), order.end(), gen);
    for (int start = 0; start + minibatch <= samples; start += minibatch) {
      codex::gather_minibatch(order, start, minibatch, all_obs, all_act, all_logp, all_adv, all_ret,
                              all_val, mb);
      agent.loss_and_gradient(mb, options, grads, ws);
      codex::clip_gradient_norm(grads, 0.5);
      adam.step(agent.params(), grads);
    }
    benchmark::DoNotOptimize(agent.params().data());
  }
  state.SetItemsProcessed(state.iterations() * samples);
  Eigen::setNbThreads(0);
}

}  // namespace codex_benchmarks
