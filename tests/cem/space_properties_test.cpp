// Typed properties every SearchSpace must have (a new space adds a traits specialisation and joins
// the type list): retract and local are inverse near a point, the mean of copies of a point is the
// point, the mean is invariant under reordering, clamping keeps bounded coordinates in the box and
// is the identity inside it, and the Gaussian's samples average back to its mean.
#include <codex/cem/spaces.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

template <typename Space>
struct SpaceTraits;

template <>
struct SpaceTraits<codex::EuclideanSpace> {
  static codex::EuclideanSpace::Point point(std::mt19937_64& gen) {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::VectorXd x(4);
    for (int i = 0; i < 4; ++i) x(i) = n(gen);
    return x;
  }
  static double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - b).norm();
  }
};

template <>
struct SpaceTraits<codex::Se3Space> {
  static codex::Pose point(std::mt19937_64& gen) {
    std::normal_distribution<double> n(0.0, 1.0);
    const codex::Vector3 w(n(gen), n(gen), n(gen));
    return codex::make_pose<double>(codex::so3_exp(codex::Vector3(0.8 * w)),
                                    codex::Vector3(n(gen), n(gen), n(gen)));
  }
  static double distance(const codex::Pose& a, const codex::Pose& b) {
    const auto d = codex::pose_distance(a, b);
    return d.translation + d.angle;
  }
};

template <typename Space>
class SearchSpaceProperties : public ::testing::Test {
 protected:
  using Traits = SpaceTraits<Space>;
  using Point = typename Space::Point;
  static_assert(codex::SearchSpace<Space>);
  std::mt19937_64 gen{42};
  Eigen::VectorXd small_step(int n) {
    std::normal_distribution<double> d(0.0, 0.3);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = d(gen);
    return v;
  }
};
using Spaces = ::testing::Types<codex::EuclideanSpace, codex::Se3Space>;
TYPED_TEST_SUITE(SearchSpaceProperties, Spaces);

TYPED_TEST(SearchSpaceProperties, RetractAndLocalAreInverseNearAPoint) {
  using Traits = typename TestFixture::Traits;
  for (int k = 0; k < 50; ++k) {
    const auto p = Traits::point(this->gen);
    const int n = TypeParam::dimension(p);
    EXPECT_LT(Traits::distance(TypeParam::retract(p, Eigen::VectorXd::Zero(n)), p), 1e-12);
    const Eigen::VectorXd d = this->small_step(n);
    EXPECT_LT((TypeParam::local(p, TypeParam::retract(p, d)) - d).norm(), 1e-9) << k;
    EXPECT_LT(TypeParam::local(p, p).norm(), 1e-12);
  }
}

TYPED_TEST(SearchSpaceProperties, TheMeanOfCopiesIsThePointAndIgnoresOrder) {
  using Traits = typename TestFixture::Traits;
  using Point = typename TestFixture::Point;
  for (int k = 0; k < 20; ++k) {
    const Point p = Traits::point(this->gen);
    const std::vector<Point> copies(5, p);
    EXPECT_LT(Traits::distance(TypeParam::mean(copies), p), 1e-12);
    // A cluster around p: its mean is near p and does not depend on the order (up to where the
    // iteration starts, which callers fix by passing the best first).
    std::vector<Point> cluster{p};
    for (int i = 0; i < 6; ++i)
      cluster.push_back(TypeParam::retract(p, 0.2 * this->small_step(TypeParam::dimension(p))));
    std::vector<Point> shuffled{cluster.front()};
    shuffled.insert(shuffled.end(), cluster.rbegin(), cluster.rend() - 1);
    EXPECT_LT(Traits::distance(TypeParam::mean(cluster), TypeParam::mean(shuffled)), 1e-9) << k;
    EXPECT_LT(Traits::distance(TypeParam::mean(cluster), p), 0.3) << k;
  }
}

TYPED_TEST(SearchSpaceProperties, ClampKeepsTheBoundedCoordinatesInTheBox) {
  using Traits = typename TestFixture::Traits;
  for (int k = 0; k < 50; ++k) {
    const auto p = Traits::point(this->gen);
    const Eigen::VectorXd b = TypeParam::bounded_coordinates(p);
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(b.size(), -0.5),
                          hi = Eigen::VectorXd::Constant(b.size(), 0.5);
    const Eigen::VectorXd c = TypeParam::bounded_coordinates(TypeParam::clamp(p, lo, hi));
    EXPECT_TRUE((c.array() >= -0.5).all() && (c.array() <= 0.5).all());
    // Inside a box that holds it, clamping changes nothing.
    const Eigen::VectorXd wide = Eigen::VectorXd::Constant(b.size(), 1e3);
    EXPECT_LT(Traits::distance(TypeParam::clamp(p, -wide, wide), p), 1e-15);
    EXPECT_TRUE(TypeParam::all_finite(p));
  }
}

TYPED_TEST(SearchSpaceProperties, GaussianSamplesAverageBackToTheMean) {
  using Traits = typename TestFixture::Traits;
  using Point = typename TestFixture::Point;
  const Point mean = Traits::point(this->gen);
  const int n = TypeParam::dimension(mean);
  codex::TangentGaussian<TypeParam> g(mean, 0.01 * Eigen::MatrixXd::Identity(n, n));
  std::vector<Point> samples{mean};
  for (int i = 0; i < 2000; ++i) samples.push_back(g.sample(this->gen));
  // The tangent mean of the samples is within a few standard errors (0.1 / sqrt(2000)) of 0.
  Eigen::VectorXd tangent = Eigen::VectorXd::Zero(n);
  for (const auto& s : samples) tangent += TypeParam::local(mean, s);
  tangent /= static_cast<double>(samples.size());
  EXPECT_LT(tangent.cwiseAbs().maxCoeff(), 5 * 0.1 / std::sqrt(2000.0));
}

}  // namespace
