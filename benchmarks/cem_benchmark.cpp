// Cross-entropy search: evaluations to target on the 10-D sphere (f < 1e-8) and 4-D Rosenbrock
// (f < 1e-4) over 5 seeds, and the search's own overhead per round with a trivial scorer.
#include <codex/cem/cem_proposer.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>

#include "../tests/support/objectives.hpp"

namespace {

struct TargetRun {
  long evaluations = -1;  // -1: target not reached within the budget
};

TargetRun run_to_target(bool rosenbrock, std::uint64_t seed) {
  const int n = rosenbrock ? 4 : 10;
  codex::testing::FunctionScorer scorer(rosenbrock ? codex::testing::rosenbrock
                                                   : codex::testing::sphere);
  codex::CemOptions options;
  options.elite_fraction = 0.2;
  options.covariance_momentum = rosenbrock ? 0.9 : 0.7;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n, rosenbrock ? 0.0 : 3.0);
  codex::GaussianProposer proposer(x0, (rosenbrock ? 1.0 : 4.0) * Eigen::MatrixXd::Identity(n, n),
                                   options);
  codex::SearchOptions search;
  search.rounds = rosenbrock ? 1000 : 400;
  search.proposals_per_round = 50;
  codex::Rng gen(seed);
  TargetRun run;
  const double target = rosenbrock ? 1e-4 : 1e-8;
  codex::cross_entropy_search<Eigen::VectorXd>(
      x0, proposer, scorer, search, gen, [&](const codex::SearchProgress<Eigen::VectorXd>& p) {
        if (p.best && -p.best->score.value < target) {
          run.evaluations = static_cast<long>(p.history.size());
          return true;
        }
        return false;
      });
  return run;
}

void evaluations_to_target(benchmark::State& state, bool rosenbrock) {
  std::vector<double> evals;
  for (auto _ : state) {
    evals.clear();
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const auto run = run_to_target(rosenbrock, 1000 + seed);
      evals.push_back(run.evaluations < 0 ? 1e12 : double(run.evaluations));
    }
  }
  std::sort(evals.begin(), evals.end());
  state.counters["evals_median"] = evals[2];
  state.counters["evals_max"] = evals.back();
}

void BM_CemSphere10D(benchmark::State& s) { evaluations_to_target(s, false); }
void BM_CemRosenbrock4D(benchmark::State& s) { evaluations_to_target(s, true); }

// One round of Algorithm 1 on SE(3) with K proposals and a scorer that does nothing: what the
// search itself costs (propose: refit + sampling; bookkeeping), to set beside a VLM call's seconds.
struct TrivialPoseScorer {
  std::vector<codex::Score> score(std::span<const codex::Pose> batch) const {
    return std::vector<codex::Score>(batch.size(), codex::Score::of(0.0));
  }
  bool concurrent() const { return false; }
};

void BM_SearchRoundOverhead(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  const codex::Pose start = codex::Pose::Identity();
  TrivialPoseScorer scorer;
  codex::SearchOptions search;
  search.rounds = 6;
  search.proposals_per_round = K;
  codex::Rng gen(7);
  for (auto _ : state) {
    codex::Se3GaussianProposer proposer(start, 0.01 * Eigen::MatrixXd::Identity(6, 6));
    benchmark::DoNotOptimize(codex::cross_entropy_search(start, proposer, scorer, search, gen));
  }
  state.counters["per_round"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * search.rounds,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_CemSphere10D)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CemRosenbrock4D)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SearchRoundOverhead)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
