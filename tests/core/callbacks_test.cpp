// The one callback protocol (codex/callbacks.hpp) on PPO training and the goal-pose search; grasp
// synthesis's loop is tested with the synthesizer (tests/synthesis/synthesizer_test.cpp), whose
// instantiation is compiled there already.
#include <codex/callbacks.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/search.hpp>
#include <codex/rl/envs/contextual_bandit.hpp>
#include <codex/rl/ppo.hpp>

#include <gtest/gtest.h>

#include <filesystem>

#include "../support/callback_recorder.hpp"

namespace {

using BanditEnv = codex::ParallelVectorEnv<codex::ContextualBanditEnv>;

codex::PpoConfig small_config() {
  codex::PpoConfig c;
  c.num_steps = 8;
  c.num_minibatches = 2;
  c.update_epochs = 2;
  c.actor_hidden = c.critic_hidden = {8};
  c.seed = 3;
  return c;
}

using Recorder = codex::testing::CallbackRecorder;

TEST(Callbacks, PpoCallsEveryHookAndEveryCallbackSeesTheStepThatStops) {
  BanditEnv env(std::vector<codex::ContextualBanditEnv>(4));
  codex::Ppo<double, BanditEnv> ppo(env, small_config());
  Recorder first, second;
  first.stop_at = 3;
  int plain_calls = 0;
  ppo.train(8 * 4 * 10, first, second, [&](const codex::PpoUpdateStats& s) {
    ++plain_calls;
    EXPECT_EQ(s.planned_updates, 10);
  });
  EXPECT_EQ(ppo.updates_done(), 3);
  EXPECT_EQ(first.begins, 1);
  EXPECT_EQ(first.ends, 1);
  EXPECT_EQ(second.steps, 3);  // called on the step the first one stopped
  EXPECT_EQ(plain_calls, 3);
  ASSERT_EQ(second.seen.size(), 3u);
  EXPECT_EQ(second.seen.back().done, 3);
  EXPECT_EQ(second.seen.back().planned, 10);
}

TEST(Callbacks, CheckpointEverySavesOnItsPeriodAndAtTheEndAndStopWhenStops) {
  const auto dir = std::filesystem::temp_directory_path() / "codex_callbacks_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "ppo.ckpt";
  std::filesystem::remove(path);
  BanditEnv env(std::vector<codex::ContextualBanditEnv>(4));
  codex::Ppo<double, BanditEnv> ppo(env, small_config());
  std::atomic<bool> interrupted{false};
  long records = 0;
  codex::CheckpointEvery checkpoint(path, 2, [&](const auto& p) { records = p.updates_done(); });
  // The flag is set during update 5, as a SIGINT handler would set it (here by a callback that
  // runs before StopWhen looks).
  ppo.train(8 * 4 * 10,
            [&](const codex::PpoUpdateStats& s) {
              if (s.update == 5) interrupted = true;
            },
            codex::StopWhen(interrupted), checkpoint);
  EXPECT_EQ(ppo.updates_done(), 5);
  EXPECT_EQ(checkpoint.saves(), 3);  // after updates 2 and 4, and at the end (5)
  EXPECT_EQ(records, 5);
  // The last checkpoint is the end state: a resumed trainer continues from update 5.
  BanditEnv env2(std::vector<codex::ContextualBanditEnv>(4));
  codex::Ppo<double, BanditEnv> resumed(env2, small_config());
  resumed.load_checkpoint(path);
  EXPECT_EQ(resumed.updates_done(), 5);
  resumed.train(8 * 4 * 7, codex::StopAfterSteps(100));
  EXPECT_EQ(resumed.updates_done(), 7);
  std::filesystem::remove_all(dir);
}

struct Quadratic {
  std::vector<codex::Score> score(std::span<const Eigen::VectorXd> batch) const {
    std::vector<codex::Score> out;
    for (const auto& x : batch) out.push_back(codex::Score::of(-x.squaredNorm()));
    return out;
  }
  bool concurrent() const { return false; }
};

TEST(Callbacks, TheSearchCountsTheAnchorAsStepZeroAndStopsOnRequest) {
  codex::GaussianProposer proposer(Eigen::VectorXd::Constant(2, 1.0),
                                   Eigen::MatrixXd::Identity(2, 2));
  Quadratic scorer;
  codex::Rng gen(5);
  codex::SearchOptions options;
  options.rounds = 6;
  std::vector<codex::StepProgress> seen;
  const auto result = codex::cross_entropy_search(
      Eigen::VectorXd(Eigen::VectorXd::Constant(2, 1.0)), proposer, scorer, options, gen,
      codex::OnProgress([&](codex::StepProgress p) { seen.push_back(p); }),
      codex::StopAfterSteps(3));
  EXPECT_EQ(result.rounds_completed, 2);  // the anchor (round 0), rounds 1 and 2
  EXPECT_TRUE(result.stopped_early);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].done, 0);
  EXPECT_EQ(seen[2].done, 2);
  EXPECT_EQ(seen[2].planned, 6);
}

}  // namespace
