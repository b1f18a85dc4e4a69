// The adaptive budget's rule on closed-form validation sequences: a plateau stops early, a rise
// extends, the limit holds, nothing learned trains the planned budget, a resumed run decides the
// same, and bad settings are refused by name.
#include <codex/rl/adaptive_budget.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace {

codex::AdaptiveBudgetSettings settings() {
  codex::AdaptiveBudgetSettings s;
  s.planned_episodes = 1000;
  s.limit_episodes = 2000;
  s.min_episodes = 500;
  s.patience = 3;
  s.min_rise = 0.05;
  return s;
}

// Feeds one validation per 100 episodes; returns the episodes at which it stopped (0: never).
long run(codex::AdaptiveBudget& b, const std::vector<double>& successes) {
  long e = 0;
  for (double v : successes) {
    e += 100;
    if (b.record(e, v)) return e;
  }
  return 0;
}

TEST(AdaptiveBudget, APlateauAfterTheMinimumStopsEarly) {
  codex::TrainingLog log;
  codex::AdaptiveBudget b(log, settings());
  // Rises to 0.6 by 300 episodes, then three validations without a rise: a plateau at 600, past
  // the minimum of 500.
  EXPECT_EQ(run(b, {0.2, 0.4, 0.6, 0.6, 0.62, 0.5, 0.6, 0.6}), 600);
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kPlateauBeforePlanned);
  EXPECT_DOUBLE_EQ(b.best(), 0.6);
  EXPECT_NE(b.describe().find("stopped early at 600 episodes"), std::string::npos);
}

TEST(AdaptiveBudget, APlateauBeforeTheMinimumWaitsForIt) {
  codex::TrainingLog log;
  codex::AdaptiveBudget b(log, settings());
  EXPECT_EQ(run(b, {1.0, 1.0, 1.0, 1.0, 1.0, 1.0}), 500);  // best = 1 from the start
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kPlateauBeforePlanned);
}

TEST(AdaptiveBudget, StillRisingAtThePlannedBudgetExtendsThenStopsOnAPlateau) {
  codex::TrainingLog log;
  codex::AdaptiveBudget b(log, settings());
  // 0.1 per 100 episodes up to 0.9 at 900, 0.95 at 1000 (a rise of 0.05: still rising), then flat.
  EXPECT_EQ(run(b, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.95, 0.96, 0.95, 0.9}),
            1300);
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kPlateauAfterExtension);
  EXPECT_NE(b.describe().find("extended past the planned 1000"), std::string::npos);
}

TEST(AdaptiveBudget, TheLimitHoldsWhileStillRising) {
  codex::TrainingLog log;
  auto s = settings();
  s.min_rise = 0.01;
  codex::AdaptiveBudget b(log, s);
  std::vector<double> rising;
  for (int i = 1; i <= 30; ++i) rising.push_back(0.02 * i);
  EXPECT_EQ(run(b, rising), 2000);
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kLimit);
  EXPECT_NE(b.describe().find("limit of 2000"), std::string::npos);
}

TEST(AdaptiveBudget, NothingLearnedTrainsThePlannedBudgetAndNoMore) {
  codex::TrainingLog log;
  codex::AdaptiveBudget b(log, settings());
  EXPECT_EQ(run(b, std::vector<double>(20, 0.0)), 1000);
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kPlanned);
  EXPECT_DOUBLE_EQ(b.best(), 0.0);
  EXPECT_NE(b.describe().find("never rose above 0"), std::string::npos);
}

TEST(AdaptiveBudget, APlateauReachedAtThePlannedBudgetEndsThere) {
  codex::TrainingLog log;
  auto s = settings();
  s.min_episodes = 1000;  // never stops before the planned budget
  codex::AdaptiveBudget b(log, s);
  // Validations every 150 episodes, flat at 0.5 from 300: a plateau from 750, but the first
  // validation it may stop at is 1050, the first at or past the planned 1000.
  long e = 0, stopped = 0;
  for (double x : {0.1, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}) {
    e += 150;
    if (b.record(e, x)) {
      stopped = e;
      break;
    }
  }
  EXPECT_EQ(stopped, 1050);
  EXPECT_EQ(b.outcome(), codex::BudgetOutcome::kPlanned);
  EXPECT_NE(b.describe().find("ran the planned 1000 episodes (to the validation at 1050 "
                              "episodes): validation success had plateaued at 50 %"),
            std::string::npos)
      << b.describe();
}

TEST(AdaptiveBudget, AResumedRunReplaysItsCurveToTheSameDecision) {
  codex::TrainingLog log;
  const std::vector<double> v = {0.2, 0.4, 0.6, 0.6, 0.62, 0.5, 0.6, 0.6};
  codex::AdaptiveBudget uninterrupted(log, settings());
  const long stop = run(uninterrupted, v);
  // The first five validations, as a curve read back from training.csv (rows without a
  // validation between them).
  for (long u = 1; u <= 10; ++u) {
    codex::TrainingLogRow r;
    r.update = u;
    r.episodes = 50 * u;
    if (u % 2 == 0) r.validation_success = v[static_cast<std::size_t>(u / 2 - 1)];
    log.add(r);
  }
  codex::AdaptiveBudget resumed(log, settings());
  resumed.replay();
  EXPECT_EQ(resumed.outcome(), codex::BudgetOutcome::kRunning);
  EXPECT_EQ(resumed.validations(), 5);
  long e = 500, stopped = 0;
  for (std::size_t i = 5; i < v.size() && !stopped; ++i) {
    e += 100;
    if (resumed.record(e, v[i])) stopped = e;
  }
  EXPECT_EQ(stopped, stop);
  EXPECT_EQ(resumed.outcome(), uninterrupted.outcome());
}

TEST(AdaptiveBudget, RefusesBadSettingsAndValuesByName) {
  codex::TrainingLog log;
  const auto refuses = [&](auto edit, const char* field) {
    auto s = settings();
    edit(s);
    try {
      codex::AdaptiveBudget b(log, s);
      ADD_FAILURE() << field << " was accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refuses([](auto& s) { s.limit_episodes = 999; }, "limit_episodes");
  refuses([](auto& s) { s.min_episodes = 1001; }, "min_episodes");
  refuses([](auto& s) { s.patience = 0; }, "patience");
  refuses([](auto& s) { s.min_rise = 0; }, "min_rise");
  refuses([](auto& s) { s.planned_episodes = 0; }, "planned_episodes");
  codex::AdaptiveBudget b(log, settings());
  EXPECT_THROW(b.record(100, 1.5), codex::Error);
}

}  // namespace
