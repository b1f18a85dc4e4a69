// Classical cross-entropy proposers: a Gaussian refitted to the elites of the latest round.
//
//   GaussianProposer     on R^n            (CemProposer<EuclideanSpace>)
//   Se3GaussianProposer  on poses (SE(3))  (CemProposer<Se3Space>): mean pose plus a 6x6 covariance
//                        over [translation (world, m); rotation vector (object frame, rad)]
//
// Each propose() call first refits to what the search has scored since the last call: the top
// ceil(elite_fraction * population) valid candidates of the latest round (or of the whole history
// it is given, with fit_to_history), blends with the previous distribution by the momenta, applies
// the std floor and the extra (Noisy CEM) variance, then samples. Bounds are enforced by resampling
// (a truncated Gaussian), falling back to clamping after 100 tries. A round without valid scores
// leaves the distribution unchanged.
#pragma once

#include <codex/cem/search.hpp>
#include <codex/cem/spaces.hpp>

#include <optional>

namespace codex {

struct CemOptions {
  double elite_fraction = 0.1;  // of the population being fitted; at least one elite
  // Momenta in [0, 1]: new = momentum * old + (1 - momentum) * fitted (0 = the elites' fit alone).
  double mean_momentum = 0.0;
  double covariance_momentum = 0.0;
  double std_floor = 0.0;        // minimum standard deviation of every tangent coordinate
  double extra_std = 0.0;        // Noisy CEM: added in quadrature to every std after each fit,
  double extra_std_decay = 1.0;  // then multiplied by this factor
  bool fit_to_history = false;   // fit to the whole history given, not just its latest round
  std::optional<Eigen::VectorXd> lower, upper;  // bounds on Space::bounded_coordinates
};

template <SearchSpace Space>
class CemProposer {
 public:
  using Point = typename Space::Point;

  CemProposer(Point initial_mean, Eigen::MatrixXd initial_covariance, CemOptions options = {})
      : options_(std::move(options)),
        distribution_(std::move(initial_mean), std::move(initial_covariance)) {
    validate();
  }

  std::vector<Point> propose(const History<Point>& history, int count, Rng& gen) {
    if (count < 1) detail::throw_bad_argument("count", std::to_string(count), "must be >= 1");
    refit(history);
    std::vector<Point> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) out.push_back(sample_in_bounds(gen));
    return out;
  }

  const TangentGaussian<Space>& distribution() const { return distribution_; }
  int fits() const { return fits_; }

 private:
  void validate() const {
    const auto in_unit = [](const char* name, double v, bool open_low) {
      if (!(std::isfinite(v) && (open_low ? v > 0.0 : v >= 0.0) && v <= 1.0))
        detail::throw_bad_argument(name, detail::format_value(v),
                                   open_low ? "must be in (0, 1]" : "must be in [0, 1]");
    };
    in_unit("CemOptions::elite_fraction", options_.elite_fraction, true);
    in_unit("CemOptions::mean_momentum", options_.mean_momentum, false);
    in_unit("CemOptions::covariance_momentum", options_.covariance_momentum, false);
    if (!(options_.std_floor >= 0.0) || !(options_.extra_std >= 0.0) ||
        !(options_.extra_std_decay >= 0.0))
      throw Error("CemOptions: std_floor, extra_std and extra_std_decay must be >= 0");
    if (options_.lower.has_value() != options_.upper.has_value())
      throw Error("CemOptions: give both lower and upper bounds, or neither");
    if (options_.lower && (options_.lower->array() > options_.upper->array()).any())
      detail::throw_bad_argument("CemOptions::lower", detail::format_value(*options_.lower),
                                 "must not exceed upper " + detail::format_value(*options_.upper));
  }

  void refit(const History<Point>& history) {
    if (history.empty()) return;
    // Entries newer than the last fit (rounds are increasing in the history).
    int latest = -1;
    for (const auto& e : history) latest = std::max(latest, e.round);
    if (latest <= last_round_fitted_ || latest == 0) return;
    last_round_fitted_ = latest;
    std::vector<const ScoredCandidate<Point>*> pool;
    for (const auto& e : history)
      if (e.ok() && (options_.fit_to_history || e.round == latest)) pool.push_back(&e);
    if (pool.empty()) return;
    std::stable_sort(pool.begin(), pool.end(),
                     [](auto* a, auto* b) { return a->score.value > b->score.value; });
    std::size_t population = 0;
    for (const auto& e : history) population += (options_.fit_to_history || e.round == latest);
    const std::size_t n_elite = std::max<std::size_t>(
        1, static_cast<std::size_t>(
               std::ceil(options_.elite_fraction * static_cast<double>(population))));
    std::vector<Point> elites;
    for (std::size_t i = 0; i < std::min(n_elite, pool.size()); ++i)
      elites.push_back(pool[i]->candidate);

    TangentGaussian<Space> fitted = TangentGaussian<Space>::fit(elites);
    const int n = fitted.dimension();
    // Momentum: step from the fitted mean back towards the old one.
    Point mean = Space::retract(
        fitted.mean(), options_.mean_momentum * Space::local(fitted.mean(), distribution_.mean()));
    Eigen::MatrixXd cov = (1.0 - options_.covariance_momentum) * fitted.covariance() +
                          options_.covariance_momentum * distribution_.covariance();
    const double floor2 = options_.std_floor * options_.std_floor;
    for (int i = 0; i < n; ++i) cov(i, i) = std::max(cov(i, i), floor2);
    cov.diagonal().array() += extra_std_ * extra_std_;
    extra_std_ *= options_.extra_std_decay;
    distribution_.set(std::move(mean), std::move(cov));
    ++fits_;
  }

  Point sample_in_bounds(Rng& gen) const {
    Point x = distribution_.sample(gen);
    if (!options_.lower) return x;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const Eigen::VectorXd c = Space::bounded_coordinates(x);
      if ((c.array() >= options_.lower->array()).all() &&
          (c.array() <= options_.upper->array()).all())
        return x;
      x = distribution_.sample(gen);
    }
    return Space::clamp(x, *options_.lower, *options_.upper);
  }

  CemOptions options_;
  TangentGaussian<Space> distribution_;
  int last_round_fitted_ = 0;
  int fits_ = 0;
  double extra_std_ = options_.extra_std;
};

using GaussianProposer = CemProposer<EuclideanSpace>;
using Se3GaussianProposer = CemProposer<Se3Space>;

}  // namespace codex
