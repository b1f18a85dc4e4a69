// The one callback protocol (codex/callbacks.hpp) on the three long loops: PPO training, grasp
// synthesis and the goal-pose search.
#include <codex/callbacks.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/search.hpp>
#include <codex/geometry/signed_distance.hpp>
#include <codex/rl/envs/contextual_bandit.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/synthesis/synthesizer.hpp>

#include <gtest/gtest.h>

#include <filesystem>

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

// Counts every hook it gets, and may ask to stop at a given step.
struct Recorder {
  int begins = 0, steps = 0, ends = 0;
  long stop_at = -1;
  std::vector<codex::StepProgress> seen;
  template <typename Loop>
  void on_begin(const Loop&) {
    ++begins;
  }
  template <typename Loop, typename Event>
  bool on_step(Loop&, const Event& e) {
    ++steps;
    seen.push_back(e.progress());
    return steps == stop_at;
  }
  template <typename Loop>
  void on_end(Loop&) {
    ++ends;
  }
};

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

TEST(Callbacks, SynthesisReportsFoundOfWantedAndStopsAfterTheBatch) {
  const codex::LeapHand hand;
  const codex::Sphere ball(0.04);
  const Eigen::AlignedBox3d box(codex::Vector3::Constant(-0.04), codex::Vector3::Constant(0.04));
  codex::SynthesisOptions o;
  o.candidates_wanted = 50;
  o.max_attempts = 6;
  o.num_threads = 2;
  codex::FunctionalGraspSynthesizer<codex::Sphere> synth(hand, ball, box, std::nullopt, o);
  Recorder r;
  r.stop_at = 2;
  const auto result = synth.run(r);
  EXPECT_EQ(result.stats.attempts, 4);  // two batches of two restarts
  EXPECT_EQ(r.begins, 1);
  EXPECT_EQ(r.ends, 1);
  ASSERT_EQ(r.seen.size(), 2u);
  EXPECT_EQ(r.seen.back().planned, 50);
  EXPECT_LE(r.seen.front().done, r.seen.back().done);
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
