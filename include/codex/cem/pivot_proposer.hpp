// PIVOT-style proposer (Nasiriany et al., ICML 2024), the paper's baseline for goal-pose search:
// each round a chooser (in PIVOT a VLM looking at the drawn candidates; here any callable) picks
// the best few of the latest round, and a Gaussian is fitted to the picks — one pick gives mean =
// pick with the std floor; no valid pick resets to the initial distribution. With
// PivotOptions::isotropic_blocks the refit is isotropic per block, as PIVOT's.
#pragma once

#include <codex/cem/search.hpp>
#include <codex/cem/spaces.hpp>

#include <functional>
#include <vector>

namespace codex {

// Chooser: given the latest round (scored candidates), returns the indices into it of its picks.
template <typename Point>
using PivotChooser = std::function<std::vector<int>(const History<Point>& round)>;

// The default chooser: the top `count` valid candidates by score.
template <typename Point>
PivotChooser<Point> choose_top_scores(int count) {
  if (count < 1) detail::throw_bad_argument("count", std::to_string(count), "must be >= 1");
  return [count](const History<Point>& round) {
    std::vector<int> idx;
    for (int i = 0; i < static_cast<int>(round.size()); ++i)
      if (round[i].ok()) idx.push_back(i);
    std::stable_sort(idx.begin(), idx.end(),
                     [&](int a, int b) { return round[a].score.value > round[b].score.value; });
    if (static_cast<int>(idx.size()) > count) idx.resize(count);
    return idx;
  };
}

struct PivotOptions {
  double std_floor = 1e-3;  // PIVOT's min_scale, per tangent coordinate
  // PIVOT refits an isotropic Gaussian to the picks: one variance per block of tangent
  // coordinates (the mean of the block's fitted variances, no correlations). The blocks' sizes
  // must sum to the space's dimension: {3, 3} on SE(3) (metres, radians). Empty: the full fitted
  // covariance.
  std::vector<int> isotropic_blocks;
};

template <SearchSpace Space>
class PivotProposer {
 public:
  using Point = typename Space::Point;

  PivotProposer(Point initial_mean, Eigen::MatrixXd initial_covariance, PivotChooser<Point> chooser,
                PivotOptions options = {})
      : initial_(std::move(initial_mean), std::move(initial_covariance)),
        current_(initial_),
        chooser_(std::move(chooser)),
        options_(options) {
    if (!chooser_) throw Error("PivotProposer: chooser must be callable");
    if (!(options_.std_floor >= 0.0))
      detail::throw_bad_argument("PivotOptions::std_floor",
                                 detail::format_value(options_.std_floor), "must be >= 0");
    if (!options_.isotropic_blocks.empty()) {
      long total = 0;
      for (int size : options_.isotropic_blocks) {
        if (size < 1)
          detail::throw_bad_argument("PivotOptions::isotropic_blocks", std::to_string(size),
                                     "every block needs at least one coordinate");
        total += size;
      }
      if (total != initial_.covariance().rows())
        detail::throw_bad_argument("PivotOptions::isotropic_blocks",
                                   std::to_string(total) + " coordinates",
                                   "must cover the space's " +
                                       std::to_string(initial_.covariance().rows()));
    }
  }

  std::vector<Point> propose(const History<Point>& history, int count, Rng& gen) {
    if (count < 1) detail::throw_bad_argument("count", std::to_string(count), "must be >= 1");
    update(history);
    std::vector<Point> out;
    for (int k = 0; k < count; ++k) out.push_back(current_.sample(gen));
    return out;
  }

  const TangentGaussian<Space>& distribution() const { return current_; }
  int resets() const { return resets_; }

 private:
  void update(const History<Point>& history) {
    int latest = 0;
    for (const auto& e : history) latest = std::max(latest, e.round);
    if (latest == 0 || latest <= last_round_) return;
    last_round_ = latest;
    History<Point> round;
    for (const auto& e : history)
      if (e.round == latest) round.push_back(e);
    std::vector<Point> picks;
    for (int i : chooser_(round))
      if (i >= 0 && i < static_cast<int>(round.size()) && round[i].ok())
        picks.push_back(round[i].candidate);
    if (picks.empty()) {
      current_ = initial_;
      ++resets_;
      return;
    }
    TangentGaussian<Space> fitted = TangentGaussian<Space>::fit(picks);
    Eigen::MatrixXd cov = fitted.covariance();
    if (!options_.isotropic_blocks.empty()) {
      Eigen::MatrixXd iso = Eigen::MatrixXd::Zero(cov.rows(), cov.cols());
      Eigen::Index at = 0;
      for (int size : options_.isotropic_blocks) {
        const double v = cov.diagonal().segment(at, size).mean();
        iso.diagonal().segment(at, size).setConstant(v);
        at += size;
      }
      cov = iso;
    }
    const double floor2 = options_.std_floor * options_.std_floor;
    for (Eigen::Index i = 0; i < cov.rows(); ++i) cov(i, i) = std::max(cov(i, i), floor2);
    current_.set(fitted.mean(), cov);
  }

  TangentGaussian<Space> initial_, current_;
  PivotChooser<Point> chooser_;
  PivotOptions options_;
  int last_round_ = 0;
  int resets_ = 0;
};

}  // namespace codex
