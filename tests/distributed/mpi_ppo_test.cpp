// Data-parallel PPO over MPI, run by ctest under `mpirun -np 2`: every test is collective (both
// ranks run it). The main function below initialises MPI, runs the tests and agrees on the result.
#include <codex/distributed/mpi_communicator.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/ppo.hpp>

#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <numeric>

namespace {

using PendulumVec = codex::ParallelVectorEnv<codex::PendulumEnv>;

codex::Communicator& world() {
  static codex::MpiCommunicator comm;
  return comm;
}

std::string bytes_of(const Eigen::VectorXd& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), sizeof(double) * std::size_t(v.size()));
}

// True when every rank holds exactly these values.
bool identical_on_every_rank(const Eigen::VectorXd& v) {
  const auto all = world().all_gather(bytes_of(v));
  for (const auto& part : all)
    if (part != all[0]) return false;
  return true;
}

TEST(MpiCommunicator, SumsBroadcastsAndGathers) {
  codex::Communicator& c = world();
  ASSERT_EQ(c.size(), 2) << "run under mpirun -np 2";
  double v[2] = {double(c.rank() + 1), 10.0 * (c.rank() + 1)};
  c.sum(v, 2);
  EXPECT_EQ(v[0], 3.0);
  EXPECT_EQ(v[1], 30.0);
  float f = 0.5f;
  c.sum(&f, 1);
  EXPECT_EQ(f, 1.0f);
  std::string s = c.is_root() ? std::string("from rank 0\0with a zero byte", 28) : "";
  c.broadcast(s);
  EXPECT_EQ(s, std::string("from rank 0\0with a zero byte", 28));
  // Gathers of different lengths, one of them empty, arrive in rank order.
  const auto parts = c.all_gather(std::string(std::size_t(c.rank() * 3), char('a' + c.rank())));
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0], "");
  EXPECT_EQ(parts[1], "bbb");
  const auto values = c.all_gather(std::vector<double>(std::size_t(c.rank() + 1), c.rank() + 0.5));
  EXPECT_EQ(values, (std::vector<double>{0.5, 1.5, 1.5}));
  EXPECT_TRUE(c.any(c.rank() == 1));
  EXPECT_FALSE(c.any(false));
  EXPECT_GT(c.statistics().calls, 0);
  EXPECT_THROW(c.broadcast(v, sizeof(v), 2), codex::Error);  // no rank 2: refused before MPI
}

TEST(MpiRunningMeanStd, TheRanksStatisticsAreThoseOfTheUnion) {
  // Rank r has 3 + 4r samples; the merged statistics equal one update with all 10 columns.
  std::mt19937_64 gen(5);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd all(4, 10);
  for (Eigen::Index i = 0; i < all.size(); ++i) all.data()[i] = 3.0 + 2.0 * n(gen);
  const Eigen::MatrixXd mine = world().rank() == 0 ? all.leftCols(3) : all.rightCols(7);
  codex::RunningMeanStd distributed(4), single(4);
  distributed.update(mine, world());
  single.update(all);
  // And a second round on top of the first (the running merge).
  distributed.update(mine * 0.5, world());
  single.update(all * 0.5);
  EXPECT_NEAR(distributed.count(), single.count(), 1e-12);
  EXPECT_LT((distributed.mean() - single.mean()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((distributed.var() - single.var()).cwiseAbs().maxCoeff(), 1e-12);
}

codex::PpoConfig small_config(bool clip_value) {
  codex::PpoConfig c = codex::PpoConfig::cleanrl();
  c.num_steps = 32;
  c.num_minibatches = 2;
  c.update_epochs = 2;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  c.loss.clip_value_loss = clip_value;
  c.seed = 3;
  return c;
}

// A minibatch of 2B samples, the same on every rank; rank r's shard is columns [rB, (r+1)B).
codex::PpoMinibatch<double> union_minibatch(Eigen::Index B, int obs, int act) {
  std::mt19937_64 gen(17);
  std::normal_distribution<double> n(0, 1);
  const auto random = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(gen);
    return m;
  };
  codex::PpoMinibatch<double> mb;
  mb.observations = random(obs, 2 * B);
  mb.actions = random(act, 2 * B);
  mb.old_log_probs = random(2 * B, 1) * 0.1 - Eigen::VectorXd::Constant(2 * B, 1.0);
  mb.advantages = random(2 * B, 1) * 3.0 + Eigen::VectorXd::Constant(2 * B, 0.7);
  mb.returns = random(2 * B, 1);
  mb.old_values = random(2 * B, 1) * 0.5;
  return mb;
}

codex::PpoMinibatch<double> shard(const codex::PpoMinibatch<double>& u, int rank, Eigen::Index B) {
  codex::PpoMinibatch<double> s;
  s.observations = u.observations.middleCols(rank * B, B);
  s.actions = u.actions.middleCols(rank * B, B);
  s.old_log_probs = u.old_log_probs.segment(rank * B, B);
  s.advantages = u.advantages.segment(rank * B, B);
  s.returns = u.returns.segment(rank * B, B);
  s.old_values = u.old_values.segment(rank * B, B);
  return s;
}

TEST(MpiPpo, TheAveragedGradientIsTheGradientOfTheUnionMinibatch) {
  for (bool clip_value : {false, true}) {
    PendulumVec env(std::vector<codex::PendulumEnv>(2));
    codex::Ppo<double, PendulumVec> ppo(env, small_config(clip_value), &world());
    // The construction broadcast rank 0's parameters: every rank starts from the same network.
    EXPECT_TRUE(identical_on_every_rank(ppo.agent().params()));
    const Eigen::Index B = 24;
    codex::PpoMinibatch<double> u = union_minibatch(B, 3, 1);
    codex::PpoMinibatch<double> mine = shard(u, world().rank(), B);
    Eigen::VectorXd distributed, single;
    const codex::PpoLossTerms d = ppo.distributed_loss_and_gradient(mine, distributed);
    const codex::PpoLossTerms s = ppo.agent().loss_and_gradient(u, ppo.config().loss, single);
    const double scale = single.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-6);
    EXPECT_LT((distributed - single).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, scale))
        << "clip_value " << clip_value;
    EXPECT_NEAR(d.policy, s.policy, 1e-12);
    EXPECT_NEAR(d.value, s.value, 1e-12);
    EXPECT_NEAR(d.approx_kl, s.approx_kl, 1e-12);
    EXPECT_NEAR(d.clip_fraction, s.clip_fraction, 1e-12);
    EXPECT_NEAR(d.total, s.total, 1e-12);
    EXPECT_TRUE(identical_on_every_rank(distributed));
  }
}

TEST(MpiPpo, RanksStayIdenticalAndCountEveryRanksSteps) {
  PendulumVec env(std::vector<codex::PendulumEnv>(2));
  codex::Ppo<double, PendulumVec> ppo(env, small_config(false), &world());
  EXPECT_EQ(ppo.batch_size(), 32 * 2 * 2);
  long ended = 0;
  for (int i = 0; i < 8; ++i) {
    const codex::PpoUpdateStats s = ppo.iterate(8);
    EXPECT_EQ(s.ranks, 2);
    EXPECT_GT(s.communication.calls, 0);
    ended += long(s.finished_episode_returns.size());
  }
  EXPECT_EQ(ppo.global_step(), 8 * 32 * 2 * 2);
  // 256 steps per environment: each of the 4 environments (2 per rank) ended one episode of 200
  // steps, and every rank saw all 4 (the returns are gathered).
  EXPECT_EQ(ended, 4);
  EXPECT_TRUE(identical_on_every_rank(ppo.agent().params()));
  EXPECT_TRUE(identical_on_every_rank(ppo.observation_statistics().mean()));
  // So is the deterministic policy.
  const Eigen::MatrixXd probe = Eigen::MatrixXd::Random(3, 4);
  EXPECT_TRUE(identical_on_every_rank(
      Eigen::Map<const Eigen::VectorXd>(ppo.act_deterministic(probe).data(), 4)));
}

TEST(MpiPpo, ACheckpointRestoresEveryRankBitForBit) {
  const auto path = std::filesystem::temp_directory_path() / "codex_mpi_ppo_resume_test.ckpt";
  if (world().is_root()) std::filesystem::remove(path);
  const codex::PpoConfig c = small_config(false);
  PendulumVec env_a(std::vector<codex::PendulumEnv>(2));
  codex::Ppo<double, PendulumVec> a(env_a, c, &world());
  for (int i = 0; i < 3; ++i) a.iterate(10);
  a.save_checkpoint(path);
  for (int i = 0; i < 3; ++i) a.iterate(10);

  PendulumVec env_b(std::vector<codex::PendulumEnv>(2));
  codex::Ppo<double, PendulumVec> b(env_b, c, &world());
  b.load_checkpoint(path);
  EXPECT_EQ(b.updates_done(), 3);
  for (int i = 0; i < 3; ++i) b.iterate(10);
  EXPECT_EQ(a.agent().params(), b.agent().params());  // bit for bit, on every rank
  EXPECT_EQ(a.global_step(), b.global_step());
  EXPECT_EQ(a.observation_statistics().mean(), b.observation_statistics().mean());

  // One process cannot resume a two-rank run: the error says how to.
  if (world().is_root()) {
    PendulumVec env_c(std::vector<codex::PendulumEnv>(2));
    codex::Ppo<double, PendulumVec> alone(env_c, c);
    try {
      alone.load_checkpoint(path);
      ADD_FAILURE() << "a 2-rank checkpoint was loaded by 1 process";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("mpirun -np 2"), std::string::npos) << e.what();
    }
  }
  // A file rank 0 cannot read fails on every rank alike (nobody waits forever).
  EXPECT_THROW(b.load_checkpoint(path.string() + ".missing"), codex::Error);
  if (world().is_root()) std::filesystem::remove(path);
}

TEST(MpiPpo, TwoRanksLearnPendulum) {
  // ppo_pendulum_benchmark's settings (rl-baselines3-zoo's) with its 4 environments split over
  // the 2 ranks, so the union batch (4096 steps, minibatches of 64) is the benchmark's.
  codex::PpoConfig c = codex::PpoConfig::rl_zoo_pendulum();
  c.seed = 1;
  PendulumVec env(std::vector<codex::PendulumEnv>(2));
  codex::Ppo<double, PendulumVec> ppo(env, c, &world());
  std::deque<double> recent;
  ppo.train(48 * 4096, [&](const codex::PpoUpdateStats& s) {
    for (double r : s.finished_episode_returns) {
      recent.push_back(r);
      if (recent.size() > 20) recent.pop_front();
    }
  });
  const double mean = std::accumulate(recent.begin(), recent.end(), 0.0) / double(recent.size());
  if (world().is_root())
    std::printf("2-rank Pendulum: mean return of the last 20 episodes %.1f after %ld steps\n", mean,
                ppo.global_step());
  EXPECT_EQ(ppo.global_step(), 48 * 4096);
  EXPECT_GE(mean, -200.0);
}

// On ranks other than 0, gtest's report is replaced by this: the failed assertions, with the rank.
class FailurePrinter : public ::testing::EmptyTestEventListener {
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (r.failed())
      std::fprintf(stderr, "rank %d: %s:%d: %s\n", world().rank(),
                   r.file_name() ? r.file_name() : "?", r.line_number(), r.summary());
  }
};

}  // namespace

int main(int argc, char** argv) {
  codex::MpiSession mpi(argc, argv);
  if (!mpi.active()) {
    std::fprintf(stderr, "mpi_ppo_test: run under mpirun -np 2\n");
    return 2;
  }
  ::testing::InitGoogleTest(&argc, argv);
  // Only rank 0 prints gtest's report; a failure on any rank fails every rank's exit code.
  if (!world().is_root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new FailurePrinter);
  }
  const int mine = RUN_ALL_TESTS();
  const bool failed = world().any(mine != 0);
  if (failed && !world().is_root()) std::fprintf(stderr, "mpi_ppo_test: rank %d failed\n", world().rank());
  return failed ? 1 : 0;
}
