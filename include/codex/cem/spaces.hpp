// Spaces a Gaussian search distribution can live on, and the Gaussian itself (mean point plus a
// covariance in the tangent space at the mean).
//
// A Space says how to step from a mean along a tangent vector (retract), how to express a point in
// the tangent space at a mean (local), and how to average points. Two are provided:
//   EuclideanSpace  points are Eigen::VectorXd; retract/local are + and -.
//   Se3Space        points are poses T_world_object; tangent [dt (world frame, m); dw (object
//   frame,
//                   rad)], retract(T, d) = (t + dt, R exp(dw)); the mean is the translation average
//                   and the Karcher (geodesic L2) mean of the rotations, so clustered rotations
//                   average correctly also near 180 degrees, where averaging matrices or
//                   quaternions fails.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <concepts>
#include <random>
#include <span>
#include <vector>

namespace codex {

template <typename S>
concept SearchSpace = requires(const typename S::Point& a, const Eigen::VectorXd& d,
                               std::span<const typename S::Point> points) {
  typename S::Point;
  { S::dimension(a) } -> std::convertible_to<int>;
  { S::retract(a, d) } -> std::convertible_to<typename S::Point>;
  { S::local(a, a) } -> std::convertible_to<Eigen::VectorXd>;
  { S::mean(points) } -> std::convertible_to<typename S::Point>;
  // Coordinates that box bounds apply to, and the point with those coordinates clamped.
  { S::bounded_coordinates(a) } -> std::convertible_to<Eigen::VectorXd>;
  { S::clamp(a, d, d) } -> std::convertible_to<typename S::Point>;
  { S::all_finite(a) } -> std::convertible_to<bool>;
};

struct EuclideanSpace {
  using Point = Eigen::VectorXd;
  static int dimension(const Point& x) { return static_cast<int>(x.size()); }
  static Point retract(const Point& x, const Eigen::VectorXd& d) { return x + d; }
  static Eigen::VectorXd local(const Point& mean, const Point& x) { return x - mean; }
  static Point mean(std::span<const Point> points) {
    Point m = Point::Zero(points.front().size());
    for (const auto& p : points) m += p;
    return m / static_cast<double>(points.size());
  }
  static Eigen::VectorXd bounded_coordinates(const Point& x) { return x; }
  static Point clamp(const Point& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    return x.cwiseMax(lo).cwiseMin(hi);
  }
  static bool all_finite(const Point& x) { return x.allFinite(); }
};

struct Se3Space {
  using Point = Pose;
  static int dimension(const Point&) { return 6; }
  static Point retract(const Point& T, const Eigen::VectorXd& d) {
    return make_pose<double>(T.linear() * so3_exp(Vector3(d.tail<3>())),
                             T.translation() + d.head<3>());
  }
  static Eigen::VectorXd local(const Point& mean, const Point& T) {
    Eigen::VectorXd d(6);
    d.head<3>() = T.translation() - mean.translation();
    d.tail<3>() = so3_log(Matrix3(mean.linear().transpose() * T.linear()));
    return d;
  }
  // Karcher mean of the rotations, started at the first point (callers pass the best elite first).
  static Point mean(std::span<const Point> points) {
    Vector3 t = Vector3::Zero();
    for (const auto& p : points) t += p.translation();
    t /= static_cast<double>(points.size());
    Matrix3 R = points.front().linear();
    for (int it = 0; it < 50; ++it) {
      Vector3 step = Vector3::Zero();
      for (const auto& p : points) step += so3_log(Matrix3(R.transpose() * p.linear()));
      step /= static_cast<double>(points.size());
      R = R * so3_exp(step);
      if (step.norm() < 1e-13) break;
    }
    return make_pose<double>(R, t);
  }
  static Eigen::VectorXd bounded_coordinates(const Point& T) { return T.translation(); }
  static Point clamp(const Point& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    Point out = T;
    out.translation() = T.translation().cwiseMax(lo).cwiseMin(hi);
    return out;
  }
  static bool all_finite(const Point& T) { return T.matrix().allFinite(); }
};

// A Gaussian on a space: samples are retract(mean, L z), z ~ N(0, I), L L' = covariance.
template <SearchSpace Space>
class TangentGaussian {
 public:
  using Point = typename Space::Point;

  TangentGaussian() = default;
  TangentGaussian(Point mean, Eigen::MatrixXd covariance) {
    set(std::move(mean), std::move(covariance));
  }

  void set(Point mean, Eigen::MatrixXd covariance) {
    if (!Space::all_finite(mean)) throw Error("TangentGaussian: the mean must be finite");
    const int n = Space::dimension(mean);
    if (covariance.rows() != n || covariance.cols() != n)
      detail::throw_bad_argument(
          "covariance", std::to_string(covariance.rows()) + "x" + std::to_string(covariance.cols()),
          "must be " + std::to_string(n) + "x" + std::to_string(n));
    detail::require_finite("covariance", covariance);
    mean_ = std::move(mean);
    covariance_ = 0.5 * (covariance + covariance.transpose());
    // A tiny jitter keeps the factorisation defined for singular (collapsed) covariances.
    Eigen::LLT<Eigen::MatrixXd> llt(covariance_ + 1e-300 * Eigen::MatrixXd::Identity(n, n));
    if (llt.info() != Eigen::Success) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(covariance_);
      const Eigen::VectorXd clipped = eig.eigenvalues().cwiseMax(0.0);
      covariance_ = eig.eigenvectors() * clipped.asDiagonal() * eig.eigenvectors().transpose();
      factor_ = eig.eigenvectors() * clipped.cwiseSqrt().asDiagonal();
    } else {
      factor_ = llt.matrixL();
    }
  }

  const Point& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  int dimension() const { return static_cast<int>(covariance_.rows()); }

  template <typename Generator>
  Point sample(Generator& gen) const {
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::VectorXd z(dimension());
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = normal(gen);
    return Space::retract(mean_, factor_ * z);
  }

  // Maximum-likelihood fit: mean = Space::mean (first point is the averaging seed), covariance of
  // the points' tangent coordinates at that mean.
  static TangentGaussian fit(std::span<const Point> points) {
    if (points.empty()) throw Error("TangentGaussian::fit needs at least one point");
    Point m = Space::mean(points);
    const int n = Space::dimension(m);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
    for (const auto& p : points) {
      const Eigen::VectorXd d = Space::local(m, p);
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(points.size());
    return TangentGaussian(std::move(m), std::move(cov));
  }

 private:
  Point mean_{};
  Eigen::MatrixXd covariance_;
  Eigen::MatrixXd factor_;
};

}  // namespace codex
