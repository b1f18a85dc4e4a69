// Propose-and-score search over any candidate type: Algorithm 1 of the CoDex paper (VLM-CEM).
//
//   T0 = AnchorInit(p_fnc, p_tgt); score T0; H = {(T0, s0)}
//   for round = 1..N:  P = Propose(H, K);  score every candidate of P;  H = H ∪ scored(P)
//                      optionally H_work = top ceil(rho |H|) of H (the elites the proposer sees)
//   return argmax_H s, and the full history.
//
// The proposer and the scorer are plug-ins (concepts below): classical CEM on R^n or SE(3)
// (cem_proposer.hpp over the spaces of spaces.hpp), PIVOT (pivot_proposer.hpp), a VLM, or a learned
// model; an analytic scorer
// (geometric_scorer.hpp) or a VLM looking at renders. Failed or NaN scores are recorded as failures
// with their reason and are never chosen. Scoring can run concurrently for scorers that allow it;
// the outcome does not depend on the order in which scores arrive, only on the seed.
#pragma once

#include <codex/callbacks.hpp>
#include <codex/error.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <exception>
#include <limits>
#include <mutex>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace codex {

// The generator every proposer receives: a seed reproduces a search.
using Rng = std::mt19937_64;

// A scorer's verdict on one candidate: a finite value (higher is better), or a failure with a
// reason.
struct Score {
  double value = std::numeric_limits<double>::quiet_NaN();
  std::string failure;  // empty when the score is valid

  static Score of(double v) { return Score{v, {}}; }
  static Score failed(std::string reason) {
    return Score{std::numeric_limits<double>::quiet_NaN(), std::move(reason)};
  }
  bool ok() const { return failure.empty() && std::isfinite(value); }
};

template <typename Candidate>
struct ScoredCandidate {
  Candidate candidate;
  Score score;
  int round = 0;  // 0 = the anchor
  int index = 0;  // position within its round
  bool ok() const { return score.ok(); }
};

template <typename Candidate>
using History = std::vector<ScoredCandidate<Candidate>>;

// Proposer: returns `count` new candidates given the scored history (the elites when rho is set;
// the anchor is always history.front() of the first call). It may keep state between calls (a
// fitted distribution) and must draw all randomness from `gen`. Not called concurrently.
template <typename P, typename Candidate>
concept Proposer = requires(P& p, const History<Candidate>& history, int count, Rng& gen) {
  { p.propose(history, count, gen) } -> std::convertible_to<std::vector<Candidate>>;
};

// Scorer: scores a batch, returning one Score per candidate in the same order. It may be slow and
// I/O bound (a VLM call takes seconds), may fail for some candidates (Score::failed, NaN, or by
// throwing, which fails the whole batch it was given), and says by `concurrent()` whether score()
// may be called from several threads at once.
namespace scorer_requirements {
template <typename S, typename Candidate>
concept HasScore = requires(S& s, std::span<const Candidate> batch) {
  { s.score(batch) } -> std::convertible_to<std::vector<Score>>;
};
template <typename S>
concept HasConcurrent = requires(const S& s) {
  { s.concurrent() } -> std::convertible_to<bool>;
};
}  // namespace scorer_requirements

template <typename S, typename Candidate>
concept Scorer =
    scorer_requirements::HasScore<S, Candidate> && scorer_requirements::HasConcurrent<S>;

// Each asserts its concept with a message naming what is missing; cross_entropy_search calls them,
// so a type that is not a Proposer or Scorer gets that message rather than a list of candidates.
template <typename P, typename Candidate>
consteval bool check_proposer() {
  static_assert(Proposer<P, Candidate>,
                "codex Proposer: needs `std::vector<Candidate> propose(const History<Candidate>& "
                "history, int count, Rng& gen)` (non-const is fine), for the search's Candidate "
                "type");
  return Proposer<P, Candidate>;
}
template <typename S, typename Candidate>
consteval bool check_scorer() {
  static_assert(scorer_requirements::HasScore<S, Candidate>,
                "codex Scorer: needs `std::vector<Score> score(std::span<const Candidate> batch)`, "
                "one Score per candidate in order, for the search's Candidate type");
  static_assert(scorer_requirements::HasConcurrent<S>,
                "codex Scorer: needs `bool concurrent() const` (may score() run on several "
                "threads at once?)");
  return Scorer<S, Candidate>;
}

struct SearchOptions {
  int rounds = 6;                // N
  int proposals_per_round = 10;  // K
  // rho in (0, 1]: the proposer sees only the top ceil(rho |H|) entries; 0 = the whole history.
  double elite_fraction = 0.0;
  // Candidates per score() call; 0 = the whole round in one call. A throwing call fails all of its
  // candidates, so the outcome depends on this (and the seed) but never on the concurrency below.
  int score_batch_size = 0;
  // How many score() calls may run at once, for a scorer whose concurrent() is true.
  int max_concurrent_scores = 1;
};

template <typename Candidate>
struct SearchResult {
  ScoredCandidate<Candidate>
      best;  // argmax of the valid scores; the anchor's entry if none is valid
  bool found_valid = false;
  History<Candidate> history;  // every candidate scored, in order, anchor first
  int rounds_completed = 0;
  bool stopped_early = false;
};

// What progress callbacks see after each round (round 0 is the anchor).
template <typename Candidate>
struct SearchProgress {
  int round = 0;
  const History<Candidate>& history;
  const ScoredCandidate<Candidate>* best = nullptr;  // null while no score is valid
  int failures_this_round = 0;
  int rounds_planned = 0;

  // For callbacks (codex/callbacks.hpp): rounds done of planned.
  StepProgress progress() const { return {round, rounds_planned}; }
};

namespace detail {

inline void validate_search_options(const SearchOptions& o) {
  if (o.rounds < 1)
    throw_bad_argument("SearchOptions::rounds", std::to_string(o.rounds), "must be >= 1");
  if (o.proposals_per_round < 1)
    throw_bad_argument("SearchOptions::proposals_per_round", std::to_string(o.proposals_per_round),
                       "must be >= 1");
  if (!(o.elite_fraction == 0.0 || (o.elite_fraction > 0.0 && o.elite_fraction <= 1.0)))
    throw_bad_argument("SearchOptions::elite_fraction", format_value(o.elite_fraction),
                       "must be in (0, 1], or 0 for the whole history");
  if (o.score_batch_size < 0)
    throw_bad_argument("SearchOptions::score_batch_size", std::to_string(o.score_batch_size),
                       "must be >= 0");
  if (o.max_concurrent_scores < 1)
    throw_bad_argument("SearchOptions::max_concurrent_scores",
                       std::to_string(o.max_concurrent_scores), "must be >= 1");
}

inline std::string exception_message(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& ex) {
    return std::string("scorer threw: ") + ex.what();
  } catch (...) {
    return "scorer threw a non-standard exception";
  }
}

// Scores one call's batch, turning exceptions, size mismatches and NaN into recorded failures.
template <typename Candidate, typename S>
void score_into(S& scorer, std::span<const Candidate> batch, std::span<Score> out) {
  std::vector<Score> scores;
  try {
    scores = scorer.score(batch);
  } catch (...) {
    const std::string why = exception_message(std::current_exception());
    for (auto& s : out) s = Score::failed(why);
    return;
  }
  if (scores.size() != batch.size()) {
    for (auto& s : out)
      s = Score::failed("scorer returned " + std::to_string(scores.size()) + " scores for " +
                        std::to_string(batch.size()) + " candidates");
    return;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = std::move(scores[i]);
    if (out[i].failure.empty() && !std::isfinite(out[i].value))
      out[i].failure = "score is not finite (" + format_value(out[i].value) + ")";
  }
}

template <typename Candidate, typename S>
std::vector<Score> score_batch(S& scorer, const std::vector<Candidate>& batch, int batch_size,
                               int max_concurrent) {
  std::vector<Score> out(batch.size());
  const std::span<const Candidate> all(batch.data(), batch.size());
  const std::size_t chunk = batch_size > 0 ? static_cast<std::size_t>(batch_size) : batch.size();
  const std::size_t calls = (batch.size() + chunk - 1) / chunk;
  const auto call = [&](std::size_t c) {
    const std::size_t begin = c * chunk, n = std::min(chunk, batch.size() - begin);
    score_into<Candidate>(scorer, all.subspan(begin, n), std::span<Score>(out).subspan(begin, n));
  };
  const std::size_t workers =
      scorer.concurrent() ? std::min<std::size_t>(static_cast<std::size_t>(max_concurrent), calls)
                          : 1;
  if (workers <= 1) {
    for (std::size_t c = 0; c < calls; ++c) call(c);
    return out;
  }
  // Calls are handed out by an atomic counter; each result lands at its own index.
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t c; (c = next.fetch_add(1)) < calls;) call(c);
  };
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  return out;
}

template <typename Candidate>
const ScoredCandidate<Candidate>* best_of(const History<Candidate>& h) {
  const ScoredCandidate<Candidate>* best = nullptr;
  for (const auto& e : h)  // ties keep the earliest entry
    if (e.ok() && (!best || e.score.value > best->score.value)) best = &e;
  return best;
}

// The top ceil(rho |H|) valid entries, best first (stable for ties); failures never count as
// elites.
template <typename Candidate>
History<Candidate> elites_of(const History<Candidate>& h, double rho) {
  History<Candidate> valid;
  for (const auto& e : h)
    if (e.ok()) valid.push_back(e);
  std::stable_sort(valid.begin(), valid.end(),
                   [](const auto& a, const auto& b) { return a.score.value > b.score.value; });
  const std::size_t keep = static_cast<std::size_t>(std::ceil(rho * static_cast<double>(h.size())));
  if (valid.size() > keep) valid.resize(std::max<std::size_t>(keep, 1));
  return valid;
}

}  // namespace detail

// Runs Algorithm 1 from `anchor`. Callbacks follow codex/callbacks.hpp: each is called after the
// anchor is scored and after every round, with (the result so far, const SearchProgress&) or with
// the progress alone; one returning true stops the search.
template <typename Candidate, typename P, typename S, typename... Callbacks>
SearchResult<Candidate> cross_entropy_search(const Candidate& anchor, P& proposer, S& scorer,
                                             const SearchOptions& options, Rng& gen,
                                             Callbacks&&... callbacks) {
  static_assert(check_proposer<P, Candidate>());
  static_assert(check_scorer<S, Candidate>());
  detail::validate_search_options(options);
  SearchResult<Candidate> result;
  auto& history = result.history;

  const auto notify = [&](int round, int failures) {
    const SearchProgress<Candidate> progress{round, history, detail::best_of(history), failures,
                                             options.rounds};
    return detail::callbacks_step(result, progress, callbacks...);
  };
  detail::callbacks_begin(result, callbacks...);

  {
    std::vector<Candidate> first{anchor};
    const auto scores = detail::score_batch(scorer, first, 0, 1);
    history.push_back({anchor, scores[0], 0, 0});
  }
  bool stop = notify(0, history[0].ok() ? 0 : 1);

  for (int round = 1; round <= options.rounds && !stop; ++round) {
    std::vector<Candidate> proposals;
    if (options.elite_fraction > 0.0) {
      proposals = proposer.propose(detail::elites_of(history, options.elite_fraction),
                                   options.proposals_per_round, gen);
    } else {
      proposals = proposer.propose(history, options.proposals_per_round, gen);
    }
    if (static_cast<int>(proposals.size()) != options.proposals_per_round)
      throw Error("proposer returned " + std::to_string(proposals.size()) +
                  " candidates in round " + std::to_string(round) + ", expected " +
                  std::to_string(options.proposals_per_round));
    auto scores = detail::score_batch(scorer, proposals, options.score_batch_size,
                                      options.max_concurrent_scores);
    int failures = 0;
    for (std::size_t i = 0; i < proposals.size(); ++i) {
      failures += !scores[i].ok();
      history.push_back(
          {std::move(proposals[i]), std::move(scores[i]), round, static_cast<int>(i)});
    }
    result.rounds_completed = round;
    stop = notify(round, failures);
    result.stopped_early = stop && round < options.rounds;
  }
  if (const auto* best = detail::best_of(history)) {
    result.best = *best;
    result.found_valid = true;
  } else {
    result.best = history.front();
  }
  detail::callbacks_end(result, callbacks...);
  return result;
}

// Callback: stop once the best valid score reaches `target`.
struct StopAtScore {
  double target;
  template <typename Candidate>
  bool operator()(const SearchProgress<Candidate>& p) const {
    return p.best && p.best->score.value >= target;
  }
};

}  // namespace codex
