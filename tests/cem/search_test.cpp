#include <codex/cem/search.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <set>
#include <thread>

namespace {

using codex::History;
using codex::Rng;
using codex::Score;

// Proposes consecutive integers after the largest candidate seen, recording what it was shown.
struct CountingProposer {
  std::vector<std::size_t> seen_sizes;
  std::vector<std::vector<int>> seen;
  int next = 1;
  std::vector<int> propose(const History<int>& h, int count, Rng&) {
    seen_sizes.push_back(h.size());
    std::vector<int> shown;
    for (const auto& e : h) shown.push_back(e.candidate);
    seen.push_back(shown);
    std::vector<int> out;
    for (int k = 0; k < count; ++k) out.push_back(next++);
    return out;
  }
};

// Score = -(x - 17)^2; candidates divisible by 7 fail, 11 gives NaN, 13 throws (when scored alone).
struct PeakScorer {
  bool allow_concurrent = false;
  std::vector<Score> score(std::span<const int> batch) const {
    std::vector<Score> out;
    for (int x : batch) {
      if (x % 13 == 0 && batch.size() == 1) throw std::runtime_error("scorer crashed on 13");
      if (x != 0 && x % 7 == 0)
        out.push_back(Score::failed("divisible by 7"));
      else if (x == 11)
        out.push_back(Score::of(std::nan("")));
      else
        out.push_back(Score::of(-double((x - 17) * (x - 17))));
    }
    return out;
  }
  bool concurrent() const { return allow_concurrent; }
};

static_assert(codex::Proposer<CountingProposer, int>);
static_assert(codex::Scorer<PeakScorer, int>);
static_assert(!codex::Scorer<CountingProposer, int>, "a proposer is not a scorer");

TEST(CrossEntropySearch, AlgorithmOneHistoryAndArgmax) {
  CountingProposer proposer;
  PeakScorer scorer;
  Rng gen(1);
  codex::SearchOptions options;  // N = 6, K = 10
  const auto result = codex::cross_entropy_search(0, proposer, scorer, options, gen);
  ASSERT_EQ(result.history.size(), 1u + 6u * 10u);
  EXPECT_EQ(result.history.front().candidate, 0);  // the anchor is scored first
  EXPECT_EQ(result.history.front().round, 0);
  EXPECT_EQ(result.rounds_completed, 6);
  // The proposer saw the growing history: 1, 11, 21, ... entries.
  ASSERT_EQ(proposer.seen_sizes.size(), 6u);
  for (std::size_t r = 0; r < 6; ++r) EXPECT_EQ(proposer.seen_sizes[r], 1 + 10 * r);
  EXPECT_TRUE(result.found_valid);
  EXPECT_EQ(result.best.candidate, 17);
  EXPECT_EQ(result.best.score.value, 0.0);
  for (const auto& e : result.history) {
    if (e.candidate != 0 && e.candidate % 7 == 0) {
      EXPECT_FALSE(e.ok());
      EXPECT_EQ(e.score.failure, "divisible by 7");
    }
    if (e.candidate == 11) {
      EXPECT_FALSE(e.ok());
      EXPECT_NE(e.score.failure.find("not finite"), std::string::npos);
    }
  }
}

TEST(CrossEntropySearch, EliteTruncationShowsOnlyTheTopRho) {
  CountingProposer proposer;
  PeakScorer scorer;
  Rng gen(2);
  codex::SearchOptions options;
  options.rounds = 3;
  options.elite_fraction = 0.3;
  const auto result = codex::cross_entropy_search(0, proposer, scorer, options, gen);
  EXPECT_EQ(result.history.size(), 31u);  // the result keeps everything
  // Round 2 saw ceil(0.3 * 11) = 4 of the 11 entries: the best valid ones, best first.
  ASSERT_EQ(proposer.seen.size(), 3u);
  EXPECT_EQ(proposer.seen[1], (std::vector<int>{10, 9, 8, 6}));
  EXPECT_EQ(proposer.seen_sizes[2], 7u);  // ceil(0.3 * 21)
}

TEST(CrossEntropySearch, FailuresAreNeverChosen) {
  struct AllFail {
    std::vector<Score> score(std::span<const int> b) const {
      return std::vector<Score>(b.size(), Score::failed("no"));
    }
    bool concurrent() const { return true; }
  } scorer;
  CountingProposer proposer;
  Rng gen(3);
  const auto result = codex::cross_entropy_search(0, proposer, scorer, {}, gen);
  EXPECT_FALSE(result.found_valid);
  EXPECT_EQ(result.best.candidate, 0);
  EXPECT_FALSE(result.best.ok());
}

TEST(CrossEntropySearch, ThrowingScorerAndWrongCountsAreRecordedNotFatal) {
  struct Throws {
    std::vector<Score> score(std::span<const int> b) const {
      if (b.size() > 1) throw std::runtime_error("batch too large");
      return {Score::of(1.0), Score::of(2.0)};  // wrong size for one candidate
    }
    bool concurrent() const { return false; }
  } scorer;
  CountingProposer proposer;
  Rng gen(4);
  const auto result = codex::cross_entropy_search(0, proposer, scorer, {}, gen);
  EXPECT_NE(result.history[0].score.failure.find("returned 2 scores for 1"), std::string::npos);
  EXPECT_NE(result.history[1].score.failure.find("scorer threw: batch too large"),
            std::string::npos);
}

TEST(CrossEntropySearch, CallbacksReportProgressAndStopEarly) {
  CountingProposer proposer;
  PeakScorer scorer;
  Rng gen(5);
  std::vector<int> rounds;
  const auto result = codex::cross_entropy_search(
      0, proposer, scorer, {}, gen,
      [&](const codex::SearchProgress<int>& p) {
        rounds.push_back(p.round);
        return false;
      },
      codex::StopAtScore{-1.0});  // 16 or 18 reach -1 in round 2
  EXPECT_EQ(rounds, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(result.stopped_early);
  EXPECT_EQ(result.rounds_completed, 2);
}

// Random proposals, a scorer that sleeps a random time: the result must not depend on arrival
// order.
struct RandomProposer {
  std::vector<double> propose(const History<double>& h, int count, Rng& gen) {
    std::normal_distribution<double> n(h.empty() ? 0.0 : h.front().candidate, 1.0);
    std::vector<double> out;
    for (int k = 0; k < count; ++k) out.push_back(n(gen));
    return out;
  }
};
struct SlowScorer {
  mutable std::mutex mutex;
  mutable std::mt19937 jitter{77};
  mutable int max_in_flight = 0, in_flight = 0;
  std::vector<Score> score(std::span<const double> batch) const {
    int sleep_us;
    {
      std::lock_guard<std::mutex> lock(mutex);
      max_in_flight = std::max(max_in_flight, ++in_flight);
      sleep_us = std::uniform_int_distribution<int>(0, 2000)(jitter);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
    {
      std::lock_guard<std::mutex> lock(mutex);
      --in_flight;
    }
    std::vector<Score> out;
    for (double x : batch) {
      if (x > 1.5) throw std::runtime_error("too far");
      out.push_back(Score::of(-(x - 0.3) * (x - 0.3)));
    }
    return out;
  }
  bool concurrent() const { return true; }
};

TEST(CrossEntropySearch, SameSeedSameResultWithOneOrEightConcurrentScorers) {
  std::vector<std::vector<double>> runs;
  for (int concurrency : {1, 8}) {
    RandomProposer proposer;
    SlowScorer scorer;
    Rng gen(6);
    codex::SearchOptions options;
    options.max_concurrent_scores = concurrency;
    options.score_batch_size = 1;
    options.proposals_per_round = 16;
    const auto result = codex::cross_entropy_search(0.0, proposer, scorer, options, gen);
    std::vector<double> flat;
    for (const auto& e : result.history) flat.push_back(e.ok() ? e.score.value : -1e300);
    runs.push_back(flat);
    if (concurrency == 8) {
      EXPECT_GT(scorer.max_in_flight, 1);
    } else {
      EXPECT_EQ(scorer.max_in_flight, 1);
    }
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST(CrossEntropySearch, BadOptionsAreRejectedByName) {
  CountingProposer proposer;
  PeakScorer scorer;
  Rng gen(7);
  const auto expect = [&](codex::SearchOptions o, const std::string& name) {
    try {
      codex::cross_entropy_search(0, proposer, scorer, o, gen);
      FAIL() << "accepted " << name;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  codex::SearchOptions o;
  o.proposals_per_round = 0;
  expect(o, "proposals_per_round");
  o = {};
  o.rounds = 0;
  expect(o, "rounds");
  o = {};
  o.elite_fraction = 1.5;
  expect(o, "elite_fraction");
  o.elite_fraction = -0.1;
  expect(o, "elite_fraction");
  o.elite_fraction = std::nan("");
  expect(o, "elite_fraction");
}

}  // namespace
