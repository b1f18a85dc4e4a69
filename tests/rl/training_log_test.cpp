// The training curve: one row per PPO update, validation where asked, a CSV that reads back exactly
// and a reader that refuses malformed files by line and column.
#include <codex/rl/envs/contextual_bandit.hpp>
#include <codex/rl/training_log.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using codex::TrainingLog;
using codex::TrainingLogRow;
using BanditEnv = codex::ParallelVectorEnv<codex::ContextualBanditEnv>;

std::filesystem::path temp_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "codex_training_log_test";
  std::filesystem::create_directories(dir);
  return dir / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                "_" + name);
}

TrainingLogRow row(long update, long episodes = 0, double mean_return = 0,
                   std::optional<double> validation = {}) {
  TrainingLogRow r;
  r.update = update;
  r.episodes = episodes;
  r.mean_return = mean_return;
  r.validation_success = validation;
  return r;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const codex::Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrainingLog, PpoTrainingWritesOneRowPerUpdateWithValidationWhereAsked) {
  codex::PpoConfig c;
  c.num_steps = 8;
  c.num_minibatches = 2;
  c.update_epochs = 2;
  c.gamma = 0;
  c.actor_hidden = c.critic_hidden = {16};
  c.seed = 3;
  BanditEnv env(std::vector<codex::ContextualBanditEnv>(4));
  codex::Ppo<double, BanditEnv> ppo(env, c);
  TrainingLog log;
  const auto path = temp_file("training.csv");
  int validations = 0;
  ppo.train(8 * 4 * 7, codex::LogTrainingCurve(
                           log, path, [] { return 1.5; },
                           [&] {
                             ++validations;
                             return 0.25 * validations;
                           },
                           3));
  ASSERT_EQ(log.rows().size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) {
    const TrainingLogRow& r = log.rows()[k];
    EXPECT_EQ(r.update, long(k + 1));
    EXPECT_EQ(r.episodes, long(k + 1) * 32);
    EXPECT_EQ(r.episodes_ended, 32);  // one-step episodes: every step ends one
    EXPECT_GT(r.entropy, 0);          // a Gaussian policy with log std near 0 in 2-D
    EXPECT_DOUBLE_EQ(r.seconds, 1.5);
    // Updates 3 and 6 (multiples of 3) and 7 (the last planned) are validated.
    EXPECT_EQ(r.validation_success.has_value(), r.update % 3 == 0 || r.update == 7) << r.update;
  }
  EXPECT_EQ(validations, 3);
  EXPECT_DOUBLE_EQ(*log.rows()[6].validation_success, 0.75);
  // The file on disk is the log, read back exactly (to the printed precision).
  const TrainingLog back = TrainingLog::read_csv(path);
  ASSERT_EQ(back.rows().size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(back.rows()[k].update, log.rows()[k].update);
    EXPECT_NEAR(back.rows()[k].mean_return, log.rows()[k].mean_return,
                1e-7 * (1 + std::abs(log.rows()[k].mean_return)));
    EXPECT_NEAR(back.rows()[k].approx_kl, log.rows()[k].approx_kl, 1e-9);
    EXPECT_EQ(back.rows()[k].validation_success.has_value(),
              log.rows()[k].validation_success.has_value());
  }
  EXPECT_EQ(back.csv(), log.csv());
}

TEST(TrainingLog, AResumedRunDropsRowsAfterItsCheckpointAndContinues) {
  TrainingLog log;
  for (long u = 1; u <= 5; ++u) log.add(row(u, 10 * u));
  log.truncate_after(3);
  ASSERT_EQ(log.rows().size(), 3u);
  EXPECT_EQ(log.rows().back().update, 3);
  log.add(row(4));
  EXPECT_NE(error_of([&] { log.add(row(4)); }).find("update 4 after update 4"),
            std::string::npos);
}

TEST(TrainingLog, MalformedFilesAreRefusedByLineAndColumn) {
  TrainingLog log;
  log.add(row(1, 64, 0.5, 0.2));
  log.add(row(2, 128, 0.7));
  const std::string good = log.csv();
  const auto with = [&](const std::string& text) {
    const auto path = temp_file("bad.csv");
    std::ofstream(path, std::ios::binary) << text;
    return error_of([&] { TrainingLog::read_csv(path); });
  };
  EXPECT_EQ(with(good), "no error");
  const std::string header = good.substr(0, good.find('\n') + 1);
  const std::string row1 = good.substr(header.size(), good.find('\n', header.size()) + 1 - header.size());
  EXPECT_NE(with("update,episodes\n").find("the header is not"), std::string::npos);
  EXPECT_NE(with("").find("empty file"), std::string::npos);
  std::string bad = row1;
  bad.replace(bad.find(",0.5,"), 5, ",abc,");
  EXPECT_NE(with(header + bad).find("line 2, column mean_return needs a finite number"),
            std::string::npos)
      << with(header + bad);
  bad = row1;
  bad.replace(bad.find(",0.2,"), 5, ",1.2,");
  EXPECT_NE(with(header + bad).find("column validation_success must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(with(header + row1 + row1).find("update 1 does not follow update 1"),
            std::string::npos);
  EXPECT_NE(with(header + "1,2,3\n").find("3 fields, not 14"), std::string::npos);
  EXPECT_NE(with(header + "-1" + row1.substr(1)).find("column update must be in [0,"),
            std::string::npos)
      << with(header + "-1" + row1.substr(1));
  EXPECT_NE(error_of([] { TrainingLog::read_csv("/nonexistent/training.csv"); }).find("cannot open"),
            std::string::npos);
}

}  // namespace
