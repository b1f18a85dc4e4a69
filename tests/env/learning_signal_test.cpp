#include <codex/env/learning_signal.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace {

// The two things the callback needs from an environment.
struct RewardHolder {
  codex::RewardParams reward;
  int changes = 0;
  const codex::RewardParams& reward_params() const { return reward; }
  void set_reward_params(const codex::RewardParams& p) {
    codex::validate(p);
    reward = p;
    ++changes;
  }
};

// The parts of PpoUpdateStats the callback reads.
struct Update {
  long update = 0;
  std::vector<double> finished_episode_returns;
};

struct NoLoop {};

TEST(CreditDropsWhenReturnsAreZero, EngagesAfterPatienceUpdatesOfNothingButZeroReturns) {
  RewardHolder env;
  codex::CreditDropsWhenReturnsAreZero credit(env, 0.2, 2);
  NoLoop loop;
  credit.on_begin(loop);
  credit.on_step(loop, Update{1, {0.0, 0.0, 0.0}});
  EXPECT_FALSE(credit.engaged());
  EXPECT_EQ(env.reward.drop_credit, 0.0);
  credit.on_step(loop, Update{2, {0.0, 0.0}});
  EXPECT_TRUE(credit.engaged());
  EXPECT_EQ(env.reward.drop_credit, 0.2);
  ASSERT_TRUE(credit.engaged_after_update().has_value());
  EXPECT_EQ(*credit.engaged_after_update(), 2);
  // Once set it stays, whatever follows.
  credit.on_step(loop, Update{3, {0.0}});
  credit.on_step(loop, Update{4, {1.5}});
  EXPECT_EQ(env.changes, 1);
  EXPECT_EQ(env.reward.drop_credit, 0.2);
}

TEST(CreditDropsWhenReturnsAreZero, AnyRewardDifferenceKeepsThePapersReward) {
  RewardHolder env;
  codex::CreditDropsWhenReturnsAreZero credit(env, 0.2, 2);
  NoLoop loop;
  credit.on_begin(loop);
  long u = 0;
  // Zero updates broken up by one that earned something never make two in a row; an update in
  // which no episode finished says nothing either way and breaks the run too.
  for (const auto& returns : std::vector<std::vector<double>>{
           {0.0, 0.0}, {0.0, 1e-9}, {0.0}, {}, {0.0}, {0.0, 0.3}, {0.0}})
    credit.on_step(loop, Update{++u, returns});
  EXPECT_FALSE(credit.engaged());
  EXPECT_EQ(env.changes, 0);
  EXPECT_EQ(env.reward.drop_credit, 0.0);
}

TEST(CreditDropsWhenReturnsAreZero, AResumedRunThatAlreadyCreditsDropsCountsAsEngaged) {
  RewardHolder env;
  env.reward.drop_credit = 0.2;  // restored from a checkpoint
  codex::CreditDropsWhenReturnsAreZero credit(env, 0.1, 1);
  NoLoop loop;
  credit.on_begin(loop);
  EXPECT_TRUE(credit.engaged());
  EXPECT_FALSE(credit.engaged_after_update().has_value());  // not in this run
  credit.on_step(loop, Update{7, {0.0}});
  EXPECT_EQ(env.reward.drop_credit, 0.2);  // the checkpoint's credit is kept
  EXPECT_EQ(env.changes, 0);
}

TEST(CreditDropsWhenReturnsAreZero, RefusesACreditOrPatienceItCannotUse) {
  RewardHolder env;
  EXPECT_THROW(codex::CreditDropsWhenReturnsAreZero(env, 0.0), codex::Error);
  EXPECT_THROW(codex::CreditDropsWhenReturnsAreZero(env, env.reward.bonus_grasped * 2), codex::Error);
  EXPECT_THROW(codex::CreditDropsWhenReturnsAreZero(env, 0.1, 0), codex::Error);
  EXPECT_NO_THROW(codex::CreditDropsWhenReturnsAreZero(env, 0.1, 1));
}

}  // namespace
