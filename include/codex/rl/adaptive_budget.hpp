// A training budget that adapts to validation success: training stops when the
// validation success has reached a plateau, and goes on past the planned budget, up to a limit,
// while it is still rising. The rule, applied at each validation (after e episodes, success v):
//
//   improved   v >= best + min_rise, where best is the highest validation before this one (the
//              first validation improves when it is above 0)
//   plateau    best > 0 and either best = 1 (nothing left to gain) or the last `patience`
//              validations did not improve
//   stop       e >= limit_episodes                           (the limit; still rising or not)
//              e >= min_episodes and a plateau               (a plateau: before, at or after the
//                                                             planned budget)
//              e >= planned_episodes and best = 0            (nothing learned: no extension)
// ("the planned budget" is the first validation at or past planned_episodes: where a fixed run
// would have ended.) Training with this callback anneals the learning rate over limit_episodes
// (Ppo anneals over train()'s budget), so its first planned_episodes are not a fixed run's.
//
// A run whose validation never rose above 0 trains the planned budget, never less: a plateau at 0
// is where learning has not begun, not where it has ended.
//
// Use it as a Ppo::train callback after the LogTrainingCurve that validates (codex/callbacks.hpp),
// with train()'s budget set to limit_episodes: on each update it reads the curve's last row, and
// records it when that row has a validation. A resumed run replays its curve (replay()), so the
// decision is the one an uninterrupted run would have made.
#pragma once

#include <codex/error.hpp>
#include <codex/rl/training_log.hpp>

#include <string>

namespace codex {

struct AdaptiveBudgetSettings {
  long planned_episodes = 6000;  // the budget a fixed run trains (codex-demo's --budget)
  long limit_episodes = 12000;   // the most it trains while validation success still rises
  long min_episodes = 3000;      // it never stops on a plateau before this
  int patience = 3;              // validations in a row without a rise that make a plateau
  double min_rise = 0.05;        // a smaller rise over the best so far is no rise
};

inline void validate(const AdaptiveBudgetSettings& s) {
  if (s.planned_episodes < 1)
    detail::throw_bad_argument("AdaptiveBudgetSettings::planned_episodes",
                               std::to_string(s.planned_episodes), "must be >= 1");
  if (s.limit_episodes < s.planned_episodes)
    detail::throw_bad_argument("AdaptiveBudgetSettings::limit_episodes",
                               std::to_string(s.limit_episodes),
                               "must be >= planned_episodes (" +
                                   std::to_string(s.planned_episodes) + ")");
  if (s.min_episodes < 0 || s.min_episodes > s.planned_episodes)
    detail::throw_bad_argument("AdaptiveBudgetSettings::min_episodes",
                               std::to_string(s.min_episodes),
                               "must be in [0, planned_episodes]");
  if (s.patience < 1)
    detail::throw_bad_argument("AdaptiveBudgetSettings::patience", std::to_string(s.patience),
                               "must be >= 1 validation");
  if (!(s.min_rise > 0 && s.min_rise <= 1))
    detail::throw_bad_argument("AdaptiveBudgetSettings::min_rise", detail::format_value(s.min_rise),
                               "must be in (0, 1]");
}

// Why training ended (kRunning while it has not).
enum class BudgetOutcome {
  kRunning,
  kPlateauBeforePlanned,  // stopped early: validation success had plateaued
  kPlanned,               // ran the planned budget: plateaued there, or nothing learned
  kPlateauAfterExtension, // went past the planned budget while rising, then plateaued
  kLimit,                 // reached the limit
};

// A stable name for records (training.json, report.json).
inline const char* budget_outcome_name(BudgetOutcome o) {
  switch (o) {
    case BudgetOutcome::kPlateauBeforePlanned: return "plateau_before_planned";
    case BudgetOutcome::kPlanned: return "planned";
    case BudgetOutcome::kPlateauAfterExtension: return "plateau_after_extension";
    case BudgetOutcome::kLimit: return "limit";
    case BudgetOutcome::kRunning: break;
  }
  return "running";
}

class AdaptiveBudget {
 public:
  explicit AdaptiveBudget(TrainingLog& curve, AdaptiveBudgetSettings s = {})
      : curve_(&curve), s_(s) {
    validate(s_);
  }

  // One validation after `episodes` episodes; true: stop training now.
  bool record(long episodes, double success) {
    if (!(success >= 0 && success <= 1))
      detail::throw_bad_argument("AdaptiveBudget::record success", detail::format_value(success),
                                 "must be a fraction in [0, 1]");
    ++validations_;
    // (to 1e-9: a rise of exactly min_rise counts, whatever the rounding of best + min_rise)
    const bool improved = success > 0 && success >= best_ + s_.min_rise - 1e-9;
    if (improved) {
      best_ = success;
      since_rise_ = 0;
    } else {
      ++since_rise_;
    }
    last_ = success;
    episodes_ = episodes;
    const bool plateau = best_ > 0 && (best_ >= 1.0 || since_rise_ >= s_.patience);
    // The first validation at or past the planned budget is where a fixed run would have ended.
    const bool at_planned = episodes >= s_.planned_episodes && !past_planned_;
    if (episodes >= s_.planned_episodes) past_planned_ = true;
    if (episodes >= s_.limit_episodes) {
      outcome_ = BudgetOutcome::kLimit;
    } else if (episodes >= s_.min_episodes && plateau) {
      outcome_ = episodes < s_.planned_episodes ? BudgetOutcome::kPlateauBeforePlanned
                 : at_planned                   ? BudgetOutcome::kPlanned
                                                : BudgetOutcome::kPlateauAfterExtension;
    } else if (at_planned && best_ == 0) {
      outcome_ = BudgetOutcome::kPlanned;
    }
    return outcome_ != BudgetOutcome::kRunning;
  }

  // The curve so far (a resumed run's), as if recorded update by update.
  void replay() {
    for (const auto& row : curve_->rows())
      if (row.validation_success && outcome_ == BudgetOutcome::kRunning)
        record(row.episodes, *row.validation_success);
  }

  // The Ppo::train callback: records the curve's last row when it holds a validation of this
  // update.
  template <typename Loop, typename Event>
  bool on_step(Loop&, const Event& e) {
    if (curve_->empty()) return false;
    const auto& row = curve_->rows().back();
    if (row.update != e.update || !row.validation_success) return outcome_ != BudgetOutcome::kRunning;
    return record(row.episodes, *row.validation_success);
  }

  BudgetOutcome outcome() const { return outcome_; }
  double best() const { return best_; }
  double last() const { return last_; }
  long episodes() const { return episodes_; }
  int validations() const { return validations_; }
  const AdaptiveBudgetSettings& settings() const { return s_; }

  // The outcome in a sentence, for a report.
  std::string describe() const {
    const auto pct = [](double v) { return std::to_string(static_cast<int>(v * 100 + 0.5)) + " %"; };
    const std::string at = std::to_string(episodes_) + " episodes";
    const std::string planned = std::to_string(s_.planned_episodes);
    switch (outcome_) {
      case BudgetOutcome::kPlateauBeforePlanned:
        return "stopped early at " + at + " (planned " + planned +
               "): validation success had plateaued at " + pct(best_);
      case BudgetOutcome::kPlanned: {
        // (training ends at the first validation at or past the planned budget)
        const std::string to = episodes_ > s_.planned_episodes ? " (to the validation at " + at + ")"
                                                               : std::string();
        return best_ > 0 ? "ran the planned " + planned + " episodes" + to +
                               ": validation success had plateaued at " + pct(best_)
                         : "ran the planned " + planned + " episodes" + to +
                               ": validation success never rose above 0 %, so the budget was not "
                               "extended";
      }
      case BudgetOutcome::kPlateauAfterExtension:
        return "extended past the planned " + planned + " episodes while validation success "
               "rose, and stopped at " + at + " on a plateau at " + pct(best_);
      case BudgetOutcome::kLimit:
        return "stopped at the limit of " + std::to_string(s_.limit_episodes) +
               " episodes (planned " + planned + "); validation success " + pct(last_) +
               ", best " + pct(best_);
      case BudgetOutcome::kRunning:
        break;
    }
    return "still training (" + std::to_string(validations_) + " validations, best " + pct(best_) +
           ")";
  }

 private:
  TrainingLog* curve_;
  AdaptiveBudgetSettings s_;
  BudgetOutcome outcome_ = BudgetOutcome::kRunning;
  double best_ = 0, last_ = 0;
  int since_rise_ = 0, validations_ = 0;
  long episodes_ = 0;
  bool past_planned_ = false;
};

}  // namespace codex
