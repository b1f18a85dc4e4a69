// The PPO update of ppo_update_benchmark in LibTorch, beside codex's in the same run: the same
// networks (actor and critic 64 -> 3 x 256 tanh -> 38 and -> 1, a state-independent log-std), the
// same loss (CleanRL's: per-minibatch advantage normalisation, clipped surrogate at 0.2, clipped
// value loss x 0.5, entropy coefficient 0), gradient-norm clipping at 0.5 and Adam (lr 3e-4, eps
// 1e-5), one epoch of 8,192 samples in shuffled minibatches of 512, in float and double, on 1 and 2
// threads (torch::set_num_threads; codex: Eigen's OpenMP). Built when CMake finds LibTorch (Debian
// libtorch-dev); nothing else depends on it.
#include <torch/torch.h>

#include <cmath>
#include <numbers>

#include "ppo_update_codex.hpp"

namespace {

using codex_benchmarks::kPpoActions;
using codex_benchmarks::kPpoMinibatch;
using codex_benchmarks::kPpoObservations;
using codex_benchmarks::kPpoSamples;

torch::nn::Sequential mlp(int in, int out) {
  return torch::nn::Sequential(torch::nn::Linear(in, 256), torch::nn::Tanh(),
                               torch::nn::Linear(256, 256), torch::nn::Tanh(),
                               torch::nn::Linear(256, 256), torch::nn::Tanh(),
                               torch::nn::Linear(256, out));
}

struct ActorCriticImpl : torch::nn::Module {
  ActorCriticImpl()
      : actor(register_module("actor", mlp(kPpoObservations, kPpoActions))),
        critic(register_module("critic", mlp(kPpoObservations, 1))),
        log_std(register_parameter("log_std", torch::full({kPpoActions}, -0.5))) {}
  torch::nn::Sequential actor, critic;
  torch::Tensor log_std;
};
TORCH_MODULE(ActorCritic);

template <typename Scalar>
void BM_PpoEpochLibTorch(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  torch::set_num_threads(threads);
  torch::manual_seed(1);
  const auto dtype = std::is_same_v<Scalar, float> ? torch::kFloat32 : torch::kFloat64;
  ActorCritic agent;
  agent->to(dtype);
  torch::optim::Adam adam(agent->parameters(),
                          torch::optim::AdamOptions(3e-4).betas({0.9, 0.999}).eps(1e-5));
  const auto opts = torch::TensorOptions().dtype(dtype);
  const torch::Tensor all_obs = torch::randn({kPpoSamples, kPpoObservations}, opts);
  const torch::Tensor all_act = torch::randn({kPpoSamples, kPpoActions}, opts);
  const torch::Tensor all_adv = torch::randn({kPpoSamples}, opts);
  const torch::Tensor all_ret = torch::randn({kPpoSamples}, opts);
  const torch::Tensor all_val = torch::randn({kPpoSamples}, opts);
  const double half_log_2pi = 0.5 * std::log(2.0 * std::numbers::pi);
  const auto log_prob = [&](const torch::Tensor& a, const torch::Tensor& mu) {
    const torch::Tensor z = (a - mu) * torch::exp(-agent->log_std);
    return (-0.5 * z.square() - agent->log_std - half_log_2pi).sum(-1);
  };
  torch::Tensor all_logp;
  {
    torch::NoGradGuard no_grad;
    all_logp = log_prob(all_act, agent->actor->forward(all_obs));
  }
  const double clip = 0.2, vf_coef = 0.5, ent_coef = 0.0;
  for (auto _ : state) {
    const torch::Tensor order = torch::randperm(kPpoSamples, torch::kLong);
    for (int start = 0; start + kPpoMinibatch <= kPpoSamples; start += kPpoMinibatch) {
      const torch::Tensor idx = order.narrow(0, start, kPpoMinibatch);
      const torch::Tensor obs = all_obs.index_select(0, idx), act = all_act.index_select(0, idx),
                          old_logp = all_logp.index_select(0, idx),
                          ret = all_ret.index_select(0, idx), old_v = all_val.index_select(0, idx);
      torch::Tensor adv = all_adv.index_select(0, idx);
      adv = (adv - adv.mean()) / (adv.std() + 1e-8);  // torch's std is unbiased, as codex's
      const torch::Tensor mu = agent->actor->forward(obs);
      const torch::Tensor v = agent->critic->forward(obs).squeeze(-1);
      const torch::Tensor ratio = torch::exp(log_prob(act, mu) - old_logp);
      const torch::Tensor pg =
          torch::max(-adv * ratio, -adv * torch::clamp(ratio, 1.0 - clip, 1.0 + clip)).mean();
      const torch::Tensor v_clipped = old_v + torch::clamp(v - old_v, -clip, clip);
      const torch::Tensor v_loss =
          0.5 * torch::max((v - ret).square(), (v_clipped - ret).square()).mean();
      const torch::Tensor entropy = (0.5 + half_log_2pi + agent->log_std).sum();
      const torch::Tensor loss = pg - ent_coef * entropy + vf_coef * v_loss;
      adam.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(agent->parameters(), 0.5);
      adam.step();
    }
    benchmark::DoNotOptimize(agent->log_std.data_ptr());
  }
  state.SetItemsProcessed(state.iterations() * kPpoSamples);
}

}  // namespace

using codex_benchmarks::BM_PpoEpoch;
BENCHMARK(BM_PpoEpoch<float>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PpoEpochLibTorch<float>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PpoEpoch<double>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PpoEpochLibTorch<double>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
