// The one-process communicator and what the library does with it: Ppo given SingleProcess is the
// Ppo given none, bit for bit. (The collective behaviour over MPI is tested under mpirun -np 2 in
// mpi_ppo_test.cpp.)
#include <codex/distributed/communicator.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/ppo.hpp>

#include <gtest/gtest.h>

#include <set>

namespace {

TEST(SingleProcess, IsRankZeroOfOneAndLeavesDataAlone) {
  codex::SingleProcess c;
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  EXPECT_TRUE(c.is_root());
  EXPECT_FALSE(c.distributed());
  double v[3] = {1, -2, 3.5};
  c.sum(v, 3);
  EXPECT_EQ(v[2], 3.5);
  std::string s = "abc";
  c.broadcast(s);
  EXPECT_EQ(s, "abc");
  EXPECT_EQ(c.all_gather(std::string("xy")), std::vector<std::string>{"xy"});
  EXPECT_EQ(c.all_gather(std::vector<double>{1, 2}), (std::vector<double>{1, 2}));
  EXPECT_TRUE(c.any(true));
  EXPECT_FALSE(c.any(false));
  // Traffic is counted: 3 doubles, the string's length and bytes, ...
  EXPECT_GE(c.statistics().calls, 4);
  EXPECT_GE(c.statistics().bytes, 3 * sizeof(double) + sizeof(std::uint64_t) + 3);
  EXPECT_THROW(c.broadcast(v, sizeof(v), 1), codex::Error);  // there is no rank 1
}

TEST(RankSeed, RankZeroKeepsTheSeedAndOtherRanksGetDistinctReproducibleSeeds) {
  EXPECT_EQ(codex::rank_seed(42, 0), 42u);
  std::set<std::uint64_t> seeds;
  for (int r = 0; r < 64; ++r) seeds.insert(codex::rank_seed(42, r));
  EXPECT_EQ(seeds.size(), 64u);
  EXPECT_EQ(codex::rank_seed(42, 5), codex::rank_seed(42, 5));
  EXPECT_NE(codex::rank_seed(42, 5), codex::rank_seed(43, 5));
  EXPECT_THROW(codex::rank_seed(42, -1), codex::Error);
}

TEST(RunningMeanStd, WithOneProcessTheCollectiveUpdateIsThePlainUpdate) {
  const Eigen::MatrixXd batch = Eigen::MatrixXd::Random(3, 7) * 4.0;
  codex::SingleProcess c;
  codex::RunningMeanStd a(3), b(3);
  a.update(batch);
  b.update(batch, c);
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.var(), b.var());
  EXPECT_EQ(a.count(), b.count());
}

TEST(Ppo, GivenSingleProcessItIsTheSingleProcessRunBitForBit) {
  using PendulumVec = codex::ParallelVectorEnv<codex::PendulumEnv>;
  codex::PpoConfig c = codex::PpoConfig::cleanrl();
  c.num_steps = 32;
  c.num_minibatches = 4;
  c.update_epochs = 2;
  c.actor_hidden = c.critic_hidden = {16, 16};
  c.seed = 9;
  codex::SingleProcess comm;
  PendulumVec env_a(std::vector<codex::PendulumEnv>(2)), env_b(std::vector<codex::PendulumEnv>(2));
  codex::Ppo<double, PendulumVec> a(env_a, c), b(env_b, c, &comm);
  for (int i = 0; i < 3; ++i) {
    const auto sa = a.iterate(3), sb = b.iterate(3);
    EXPECT_EQ(sa.ranks, 1);
    EXPECT_EQ(sa.finished_episode_returns, sb.finished_episode_returns);
    EXPECT_EQ(sa.mean_approx_kl, sb.mean_approx_kl);
  }
  EXPECT_EQ(a.agent().params(), b.agent().params());
  EXPECT_EQ(a.global_step(), 3 * 32 * 2);
  EXPECT_EQ(b.batch_size(), 32 * 2);
  EXPECT_EQ(&b.communicator(), &comm);
}

}  // namespace
