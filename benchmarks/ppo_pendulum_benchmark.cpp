// Learning-quality benchmark: PPO on Pendulum-v1 (exact Gymnasium dynamics) for 5 seeds, 200,000
// environment steps each, two seeds at a time on the two cores. Prints, per seed, the mean episodic
// return of the last 20 episodes, the steps at which it first reached -200 and the wall time;
// target: >= -200 for at least 4 of 5 seeds.
//   ppo_pendulum_benchmark [--steps N] [--seeds K] [--threads T] [--float]
#include <codex/io/command_line.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/ppo.hpp>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>

namespace {

using PendulumVec = codex::ParallelVectorEnv<codex::PendulumEnv>;

// PpoConfig::rl_zoo_pendulum() (rl-baselines3-zoo's Pendulum-v1 settings: 4 envs x 1024 steps,
// gamma 0.9, lambda 0.95, lr 1e-3 annealed, 10 epochs, minibatch 64, no value clipping,
// return-based reward scaling; no observation normalisation: it slowed learning here, 1 of 4 seeds
// vs 4 of 4; no gSDE), with flags for the variants below (their defaults are the preset's).
struct Variant {
  bool value_clip = false, obs_norm = false, reward_scale = true, anneal = true;
  double lr = 1e-3;
};
Variant g_variant;

codex::PpoConfig pendulum_config(std::uint64_t seed) {
  codex::PpoConfig c = codex::PpoConfig::rl_zoo_pendulum();
  c.learning_rate = g_variant.lr;
  c.anneal_lr = g_variant.anneal;
  c.loss.clip_value_loss = g_variant.value_clip;
  c.normalize_observations = g_variant.obs_norm;
  c.scale_rewards = g_variant.reward_scale;
  c.seed = seed;
  return c;
}

struct SeedResult {
  std::uint64_t seed = 0;
  double last20 = 0;
  long steps_to_target = -1;
  double seconds = 0;
  long steps = 0;
};

template <typename Scalar>
SeedResult run_seed(std::uint64_t seed, long total_steps) {
  PendulumVec env(std::vector<codex::PendulumEnv>(4));
  codex::Ppo<Scalar, PendulumVec> ppo(env, pendulum_config(seed));
  std::deque<double> recent;
  SeedResult r;
  r.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  ppo.train(total_steps, [&](const codex::PpoUpdateStats& s) {
    for (double ret : s.finished_episode_returns) {
      recent.push_back(ret);
      if (recent.size() > 20) recent.pop_front();
    }
    const double mean = std::accumulate(recent.begin(), recent.end(), 0.0) /
                        std::max<std::size_t>(1, recent.size());
    if (recent.size() == 20 && mean >= -200 && r.steps_to_target < 0)
      r.steps_to_target = s.global_step;
    r.last20 = mean;
    r.steps = s.global_step;
    return false;
  });
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 200000;
  int seeds = 5, threads = 2;
  bool use_float = false;
  bool no_reward_scale = false, no_anneal = false;
  codex::io::CommandLine cli;
  cli.integer("--steps", steps, 1, 1L << 40)
      .integer("--seeds", seeds, 1, 1000)
      .integer("--threads", threads, 1, 1024)
      .flag("--float", use_float)
      .flag("--value-clip", g_variant.value_clip)
      .flag("--obs-norm", g_variant.obs_norm)
      .flag("--no-reward-scale", no_reward_scale)
      .flag("--no-anneal", no_anneal)
      .number("--lr", g_variant.lr, 1e-8, 1.0);
  codex::io::parse_or_exit(
      cli, argc, argv, "ppo_pendulum_benchmark",
      "usage: ppo_pendulum_benchmark [--steps N] [--seeds K] [--threads T] [--float]\n"
      "                              [--value-clip] [--obs-norm] [--no-reward-scale]\n"
      "                              [--no-anneal] [--lr LR]\n"
      "  PPO on the pendulum over K seeds (default 5), N steps each (200000), in double (or\n"
      "  --float); the other flags change one setting each: value-loss clipping, observation\n"
      "  normalisation, reward scaling, learning-rate annealing, the learning rate (1e-3)\n");
  if (no_reward_scale) g_variant.reward_scale = false;
  if (no_anneal) g_variant.anneal = false;
  std::vector<SeedResult> results(static_cast<std::size_t>(seeds));
  const auto t0 = std::chrono::steady_clock::now();
  codex::parallel_for_chunks(results.size(), threads, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t k = b; k < e; ++k)
      results[k] = use_float ? run_seed<float>(k + 1, steps) : run_seed<double>(k + 1, steps);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int solved = 0;
  std::printf("PPO Pendulum-v1, %ld steps per seed, %s\n", steps, use_float ? "float" : "double");
  for (const auto& r : results) {
    solved += r.last20 >= -200;
    std::printf(
        "seed %llu: last-20 mean return %8.1f, first >= -200 at %7ld steps, %6.1f s for %ld "
        "steps\n",
        static_cast<unsigned long long>(r.seed), r.last20, r.steps_to_target, r.seconds, r.steps);
  }
  std::printf("%d of %d seeds >= -200 (target: 4 of 5); wall time %.1f s on %d threads\n", solved,
              seeds, wall, threads);
  return 0;
}
