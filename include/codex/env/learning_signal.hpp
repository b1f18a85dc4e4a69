// CreditDropsWhenReturnsAreZero: a training callback (codex/callbacks.hpp) that gives PPO a reward
// difference to learn from when the paper's reward gives none.
//
// The paper's unified reward is 0 for an episode that drops the object. On a tool whose grasps
// all drop at first (a new trigger tool trained 5,952 episodes at a mean return of exactly 0;
// illuminate_toy under the 4 mm tip sphere), every advantage is 0 and the policy never changes.
// This callback watches the returns of each update's finished episodes (every rank's: the decision
// is the same on every rank) and, after `patience` updates in a row in which every episode returned
// exactly 0, sets the environment's RewardParams::drop_credit: from the next update on, a dropped
// episode earns a little, graded by how long its grasp held and how little its closing pushed the
// object, and still less than any episode that keeps the object (codex/primitive/reward.hpp).
// Where the paper's reward already gives a signal, nothing changes.
//
// The environment must offer reward_params() and set_reward_params(RewardParams) (PrimitiveEnv
// does) and must outlive the callback. The drop credit is part of PrimitiveEnv's saved state, so a
// resumed run keeps it; on_begin notices a credit already set and counts it as engaged.
#pragma once

#include <codex/error.hpp>
#include <codex/primitive/reward.hpp>

#include <concepts>
#include <optional>

namespace codex {

template <typename Env>
  requires requires(Env& e, const RewardParams& p) {
    { e.reward_params() } -> std::convertible_to<const RewardParams&>;
    e.set_reward_params(p);
  }
class CreditDropsWhenReturnsAreZero {
 public:
  // credit: the drop credit to set (RewardParams::drop_credit, in (0, bonus_grasped]); patience:
  // how many updates in a row of nothing but zero returns engage it (>= 1).
  explicit CreditDropsWhenReturnsAreZero(Env& env, double credit = 0.2, long patience = 2)
      : env_(&env), credit_(credit), patience_(patience) {
    RewardParams p = env.reward_params();
    p.drop_credit = credit;
    if (!(credit > 0))
      detail::throw_bad_argument("CreditDropsWhenReturnsAreZero credit",
                                 detail::format_value(credit),
                                 "must be > 0 (to keep the paper's reward, leave the callback out)");
    validate(p);  // names the credit when it exceeds bonus_grasped
    if (patience < 1)
      detail::throw_bad_argument("CreditDropsWhenReturnsAreZero patience",
                                 std::to_string(patience), "must be >= 1 update");
  }

  template <typename Loop>
  void on_begin(const Loop&) {
    if (env_->reward_params().drop_credit > 0) engaged_ = true;  // resumed after it engaged
  }

  template <typename Loop, typename Stats>
  void on_step(Loop&, const Stats& stats) {
    if (engaged_) return;
    bool all_zero = !stats.finished_episode_returns.empty();
    for (double r : stats.finished_episode_returns) all_zero = all_zero && r == 0.0;
    zero_streak_ = all_zero ? zero_streak_ + 1 : 0;
    if (zero_streak_ >= patience_) {
      RewardParams p = env_->reward_params();
      p.drop_credit = credit_;
      env_->set_reward_params(p);
      engaged_ = true;
      engaged_after_update_ = stats.update;
    }
  }

  // Whether dropped episodes earn the credit now, and after which update of this run it was set
  // (nothing when it was not set in this run: never, or before a resume).
  bool engaged() const { return engaged_; }
  std::optional<long> engaged_after_update() const { return engaged_after_update_; }
  double credit() const { return credit_; }

 private:
  Env* env_;
  double credit_;
  long patience_;
  long zero_streak_ = 0;
  bool engaged_ = false;
  std::optional<long> engaged_after_update_;
};

}  // namespace codex
