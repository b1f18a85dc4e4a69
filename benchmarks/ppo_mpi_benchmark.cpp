// Data-parallel PPO over MPI: Pendulum-v1 with ppo_pendulum_benchmark's settings
// (rl-baselines3-zoo: 4 environments x 1024 steps, minibatches of 64, 10 epochs), the 4
// environments split over the ranks, so that every rank count runs the same algorithm on the same
// union batch. Per seed: the mean return of the last 20 episodes, the steps and wall time at which
// it first reached -200, steps/s, and the communication of one update (collective calls, bytes sent
// by a rank, seconds inside MPI, rank 0's and the slowest rank's). Then MPI_Allreduce's time for
// messages of the sizes PPO sends (the gradient of a network), to predict larger jobs.
//   mpirun -np K ppo_mpi_benchmark [--seeds S] [--steps N] [--envs E]   (K divides E; E = 4)
//   ppo_mpi_benchmark ...                                              (one process)
#include <codex/distributed/mpi_communicator.hpp>
#include <codex/io/command_line.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/ppo.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <numeric>
#include <string>

namespace {

using PendulumVec = codex::ParallelVectorEnv<codex::PendulumEnv>;
using Clock = std::chrono::steady_clock;

double max_over_ranks(codex::Communicator& comm, double v) {
  const std::vector<double> all = comm.all_gather(std::vector<double>{v});
  return *std::max_element(all.begin(), all.end());
}

}  // namespace

int main(int argc, char** argv) {
  codex::MpiSession mpi(argc, argv);
  const auto comm = mpi.communicator();
  int seeds = 3, envs = 4;
  long steps = 196608;
  constexpr const char* kUsage =
      "usage: [mpirun -np K] ppo_mpi_benchmark [--seeds S] [--steps N] [--envs E]\n"
      "  Pendulum PPO with E environments (default 4) split over the K ranks\n";
  codex::io::CommandLine cli;
  cli.integer("--seeds", seeds, 1, 1000)
      .integer("--steps", steps, 1, 1L << 40)
      .integer("--envs", envs, 1, 4096);
  try {
    if (!cli.parse(argc, argv)) {
      if (comm->is_root()) std::fputs(kUsage, stdout);
      return 0;
    }
  } catch (const codex::Error& e) {
    if (comm->is_root()) std::fprintf(stderr, "ppo_mpi_benchmark: %s\n%s", e.what() + 7, kUsage);
    return 2;
  }
  const int K = comm->size();
  if (envs % K != 0) {
    if (comm->is_root())
      std::fprintf(stderr, "ppo_mpi_benchmark: %d ranks do not divide %d environments\n", K, envs);
    return 2;
  }
  if (comm->is_root())
    std::printf("PPO Pendulum-v1 over %d rank(s), %d environments each, %ld steps per seed\n", K,
                envs / K, steps);
  for (int seed = 1; seed <= seeds; ++seed) {
    PendulumVec env(std::vector<codex::PendulumEnv>(std::size_t(envs / K)));
    codex::PpoConfig config = codex::PpoConfig::rl_zoo_pendulum();
    config.seed = std::uint64_t(seed);
    codex::Ppo<double, PendulumVec> ppo(env, config, comm.get());
    std::deque<double> recent;
    double last20 = 0, seconds_to_target = -1;
    long steps_to_target = -1, updates = 0;
    codex::CommunicationStats comm_total;
    const auto t0 = Clock::now();
    ppo.train(steps, [&](const codex::PpoUpdateStats& s) {
      for (double r : s.finished_episode_returns) {
        recent.push_back(r);
        if (recent.size() > 20) recent.pop_front();
      }
      last20 = std::accumulate(recent.begin(), recent.end(), 0.0) /
               double(std::max<std::size_t>(1, recent.size()));
      if (recent.size() == 20 && last20 >= -200 && steps_to_target < 0) {
        steps_to_target = s.global_step;
        seconds_to_target = std::chrono::duration<double>(Clock::now() - t0).count();
      }
      comm_total += s.communication;
      ++updates;
    });
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double comm_s = comm_total.seconds / double(updates);
    const double slowest_comm_s = max_over_ranks(*comm, comm_s);
    if (comm->is_root())
      std::printf(
          "seed %d: last-20 mean %7.1f, >= -200 at %7ld steps / %5.1f s, %6.1f s, %6.0f steps/s; "
          "per update %ld calls, %.1f kB sent, %.3f s in MPI (slowest rank %.3f s)\n",
          seed, last20, steps_to_target, seconds_to_target, wall, double(ppo.global_step()) / wall,
          comm_total.calls / updates, double(comm_total.bytes) / double(updates) / 1e3, comm_s,
          slowest_comm_s);
  }
  // MPI_Allreduce (in place, doubles) of one minibatch's message (gradient + 5 loss terms) for
  // the Pendulum network (64-64) and for ppo_update_benchmark's 3 x 256 network (64-d observations,
  // 38-d actions, the paper's size).
  if (K > 1) {
    const codex::ActorCriticShape pendulum{3, 1, {64, 64}, {64, 64}, codex::Activation::kTanh},
        paper{64, 38, {256, 256, 256}, {256, 256, 256}, codex::Activation::kTanh};
    for (const auto& shape : {pendulum, paper}) {
      const std::size_t n = std::size_t(codex::ActorCritic<double>(shape).num_params()) + 5;
      std::vector<double> buffer(n, 1.0);
      std::vector<double> times;
      for (int rep = 0; rep < 200; ++rep) {
        const auto t = Clock::now();
        comm->sum(buffer.data(), n);
        times.push_back(std::chrono::duration<double>(Clock::now() - t).count());
      }
      std::sort(times.begin(), times.end());
      if (comm->is_root())
        std::printf("MPI_Allreduce of %zu doubles (%.1f kB): median %.1f us over 200\n", n,
                    double(n) * 8 / 1e3, times[times.size() / 2] * 1e6);
    }
  }
  return 0;
}
