// Test objectives for the search: scorers that maximise -f(x) for classic functions, and a
// pose-distance scorer.
#pragma once

#include <codex/cem/search.hpp>
#include <codex/geometry/se3.hpp>

#include <functional>

namespace codex::testing {

inline double sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

inline double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return f;
}

// Scores -f(x); counts evaluations.
struct FunctionScorer {
  explicit FunctionScorer(std::function<double(const Eigen::VectorXd&)> f) : f_(std::move(f)) {}
  std::vector<Score> score(std::span<const Eigen::VectorXd> batch) {
    std::vector<Score> out;
    for (const auto& x : batch) out.push_back(Score::of(-f_(x)));
    evaluations += static_cast<long>(batch.size());
    return out;
  }
  bool concurrent() const { return false; }
  long evaluations = 0;

 private:
  std::function<double(const Eigen::VectorXd&)> f_;
};

// Scores -(translation / 1 cm + angle / 0.1 rad) to a hidden pose.
struct PoseDistanceScorer {
  explicit PoseDistanceScorer(Pose target) : target_(target) {}
  std::vector<Score> score(std::span<const Pose> batch) const {
    std::vector<Score> out;
    for (const auto& T : batch) {
      const auto d = pose_distance(T, target_);
      out.push_back(Score::of(-(d.translation / 0.01 + d.angle / 0.1)));
    }
    return out;
  }
  bool concurrent() const { return true; }

 private:
  Pose target_;
};

}  // namespace codex::testing
