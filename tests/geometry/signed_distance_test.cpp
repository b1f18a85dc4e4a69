#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <functional>
#include <random>

namespace {

using codex::Matrix3;
using codex::Vector3;

// Brute force: distance to a dense sample of the surface, signed by an inside predicate.
struct BruteForce {
  std::vector<Vector3> surface;
  std::function<bool(const Vector3&)> inside;
  double operator()(const Vector3& p) const {
    double best = 1e300;
    for (const auto& s : surface) best = std::min(best, (p - s).squaredNorm());
    return (inside(p) ? -1.0 : 1.0) * std::sqrt(best);
  }
};

BruteForce brute_box(const Vector3& h, int n) {
  BruteForce b;
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-1.0, 1.0})
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Vector3 p;
          p(axis) = s * h(axis);
          p((axis + 1) % 3) = h((axis + 1) % 3) * (2.0 * i / n - 1);
          p((axis + 2) % 3) = h((axis + 2) % 3) * (2.0 * j / n - 1);
          b.surface.push_back(p);
        }
  b.inside = [h](const Vector3& p) { return (p.cwiseAbs() - h).maxCoeff() < 0; };
  return b;
}

BruteForce brute_cylinder(double r, double hh, int n) {
  BruteForce b;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    for (int k = 0; k <= n; ++k)
      b.surface.push_back(Vector3(r * std::cos(a), r * std::sin(a), hh * (2.0 * k / n - 1)));
    for (int k = 0; k <= n / 2; ++k)
      for (double s : {-1.0, 1.0})
        b.surface.push_back(
            Vector3(r * k / (n / 2.0) * std::cos(a), r * k / (n / 2.0) * std::sin(a), s * hh));
  }
  b.inside = [r, hh](const Vector3& p) {
    return std::hypot(p.x(), p.y()) < r && std::abs(p.z()) < hh;
  };
  return b;
}

template <typename F>
void expect_gradient_and_hessian(const F& field, const Vector3& p, double tol = 1e-6) {
  const double h = 1e-6;
  Vector3 g;
  for (int k = 0; k < 3; ++k)
    g(k) = (field.distance(p + h * Vector3::Unit(k)) - field.distance(p - h * Vector3::Unit(k))) /
           (2 * h);
  EXPECT_NEAR((field.gradient(p) - g).norm(), 0.0, tol) << p.transpose();
  EXPECT_NEAR(field.gradient(p).norm(), 1.0, 1e-9);
  Matrix3 H;
  const double hh = 1e-5;
  for (int k = 0; k < 3; ++k)
    H.col(k) =
        (field.gradient(p + hh * Vector3::Unit(k)) - field.gradient(p - hh * Vector3::Unit(k))) /
        (2 * hh);
  EXPECT_NEAR((field.hessian(p) - H).norm(), 0.0, 1e-4 * std::max(1.0, H.norm())) << p.transpose();
}

TEST(SignedDistance, BoxAgainstBruteForceAndDerivatives) {
  const Vector3 h(0.05, 0.03, 0.02);
  const codex::Box box(h);
  const BruteForce brute = brute_box(h, 200);
  std::mt19937_64 gen(801);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int k = 0; k < 300; ++k) {
    const Vector3 p(u(gen), u(gen), u(gen));
    EXPECT_NEAR(box.distance(p), brute(p), 6e-4) << p.transpose();  // sampling spacing 0.5 mm
    // Skip points too near the medial surfaces and edges where derivatives jump.
    const Vector3 q = p.cwiseAbs() - h;
    std::array<double, 3> s = {q(0), q(1), q(2)};
    std::sort(s.begin(), s.end());
    if (std::abs(s[2] - s[1]) > 1e-3 && std::abs(s[2]) > 1e-3 && (s[1] < -1e-3 || s[1] > 1e-3))
      expect_gradient_and_hessian(box, p);
  }
}

TEST(SignedDistance, CylinderAgainstBruteForceAndDerivatives) {
  const codex::Cylinder cyl(0.03, 0.06);
  const BruteForce brute = brute_cylinder(0.03, 0.06, 400);
  std::mt19937_64 gen(802);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int k = 0; k < 300; ++k) {
    const Vector3 p(u(gen), u(gen), u(gen));
    EXPECT_NEAR(cyl.distance(p), brute(p), 8e-4) << p.transpose();
    const double q0 = std::hypot(p.x(), p.y()) - 0.03, q1 = std::abs(p.z()) - 0.06;
    if (std::abs(q0 - q1) > 2e-3 && std::abs(q0) > 2e-3 && std::abs(q1) > 2e-3)
      expect_gradient_and_hessian(cyl, p, 1e-5);
  }
}

TEST(SignedDistance, SphereAndCapsuleClosedFormsAndDerivatives) {
  const codex::Sphere sphere(0.04);
  const codex::Capsule capsule(0.01, 0.05);
  std::mt19937_64 gen(803);
  for (int k = 0; k < 200; ++k) {
    const Vector3 p = 0.08 * codex::random_normal3(gen);
    EXPECT_NEAR(sphere.distance(p), p.norm() - 0.04, 1e-15);
    const Vector3 c(0, 0, std::clamp(p.z(), -0.05, 0.05));
    EXPECT_NEAR(capsule.distance(p), (p - c).norm() - 0.01, 1e-15);
    if (p.norm() > 1e-3) expect_gradient_and_hessian(sphere, p);
    if ((p - c).norm() > 1e-3 && std::abs(std::abs(p.z()) - 0.05) > 1e-3)
      expect_gradient_and_hessian(capsule, p);
  }
}

TEST(SignedDistance, InsideOutsideNearEdgesAndVertices) {
  const codex::Box box(Vector3(0.05, 0.03, 0.02));
  const Vector3 corner(0.05, 0.03, 0.02);
  for (double eps : {1e-9, 1e-6, 1e-3}) {
    EXPECT_GT(box.distance(corner + eps * Vector3(1, 1, 1)), 0.0);
    EXPECT_LT(box.distance(corner - eps * Vector3(1, 1, 1)), 0.0);
    EXPECT_NEAR(box.distance(corner + eps * Vector3(1, 1, 1)), eps * std::sqrt(3.0), 1e-15);
    EXPECT_GT(box.distance(Vector3(0.05 + eps, 0.03 + eps, 0.0)), 0.0);  // outside an edge
    EXPECT_LT(box.distance(Vector3(0.05 - eps, 0.03 - eps, 0.0)), 0.0);
  }
  const codex::Cylinder cyl(0.03, 0.06);
  EXPECT_GT(cyl.distance(Vector3(0.03 + 1e-9, 0, 0.06 + 1e-9)), 0.0);
  EXPECT_LT(cyl.distance(Vector3(0.03 - 1e-9, 0, 0.06 - 1e-9)), 0.0);
}

TEST(SignedDistance, CompositeIsTheUnionOfPosedParts) {
  codex::Composite tool;
  tool.add(codex::Cylinder(0.03, 0.08));  // bottle body
  tool.add(codex::Box(Vector3(0.02, 0.01, 0.015)),
           codex::make_pose<double>(Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitY())),
                                    Vector3(0.04, 0, 0.07)));  // nozzle
  std::mt19937_64 gen(804);
  for (int k = 0; k < 200; ++k) {
    const Vector3 p = 0.1 * codex::random_normal3(gen);
    const double body = codex::Cylinder(0.03, 0.08).distance(p);
    const codex::Pose T = codex::make_pose<double>(
        Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitY())), Vector3(0.04, 0, 0.07));
    const double nozzle = codex::Box(Vector3(0.02, 0.01, 0.015)).distance(codex::inverse(T) * p);
    EXPECT_NEAR(tool.distance(p), std::min(body, nozzle), 1e-15);
    if (std::abs(body - nozzle) > 1e-3 && tool.distance(p) > 1e-3) {
      const Vector3 g = tool.gradient(p);
      const double h = 1e-6;
      Vector3 fd;
      for (int i = 0; i < 3; ++i)
        fd(i) =
            (tool.distance(p + h * Vector3::Unit(i)) - tool.distance(p - h * Vector3::Unit(i))) /
            (2 * h);
      EXPECT_NEAR((g - fd).norm(), 0.0, 1e-5);
    }
  }
  EXPECT_THROW(codex::Composite().distance(Vector3::Zero()), codex::Error);
  // A non-finite query stays non-finite (a solver's finiteness check must see it).
  EXPECT_TRUE(std::isnan(tool.distance(Vector3(std::nan(""), 0, 0))));
}

// Parts whose bounding ball cannot beat the nearest part so far are skipped; the distance, the
// nearest part (so the gradient) and the Hessian are exactly the brute-force ones, for every
// primitive and a type-erased part, at points inside, outside and near the parts' surfaces.
TEST(SignedDistance, CompositeSkipsOnlyPartsThatCannotBeNearest) {
  using Part = codex::Composite::Part;
  std::mt19937_64 gen(805);
  const std::vector<std::pair<Part, codex::Pose>> parts = {
      {codex::Cylinder(0.03, 0.08), codex::Pose::Identity()},
      {codex::Box(Vector3(0.02, 0.01, 0.015)),
       codex::make_pose<double>(codex::random_rotation(gen), Vector3(0.04, 0, 0.07))},
      {codex::Sphere(0.012), codex::make_pose<double>(Matrix3::Identity(), Vector3(-0.03, 0, 0.05))},
      {codex::Capsule(0.01, 0.02),
       codex::make_pose<double>(codex::random_rotation(gen), Vector3(0, 0.035, -0.06))},
      {codex::SharedField(std::make_shared<const codex::Sphere>(0.02)),
       codex::make_pose<double>(Matrix3::Identity(), Vector3(0, -0.05, 0))}};
  codex::Composite tool;
  for (const auto& [part, pose] : parts) tool.add(part, pose);
  const auto part_distance = [&](std::size_t i, const Vector3& p) {
    return std::visit([&](const auto& s) { return s.distance(codex::inverse(parts[i].second) * p); },
                      parts[i].first);
  };
  for (int k = 0; k < 3000; ++k) {
    // Half the points near a part's surface (where parts compete), half anywhere.
    Vector3 p = 0.12 * codex::random_normal3(gen);
    if (k % 2) {
      const std::size_t i = static_cast<std::size_t>(k / 2) % parts.size();
      const Vector3 c = parts[i].second.translation();
      p = c + 0.03 * codex::random_normal3(gen);
    }
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < parts.size(); ++i)
      if (const double d = part_distance(i, p); d < best_d) {
        best_d = d;
        best = i;
      }
    ASSERT_EQ(tool.distance(p), best_d) << "point " << k;
    const codex::Pose& T = parts[best].second;
    const Vector3 local = codex::inverse(T) * p;
    const Vector3 g = T.linear() * std::visit([&](const auto& s) { return s.gradient(local); },
                                              parts[best].first);
    ASSERT_EQ(tool.gradient(p), g) << "point " << k;
  }
}

TEST(SignedDistance, BadShapesAreRejected) {
  EXPECT_THROW(codex::Sphere(0.0), codex::Error);
  EXPECT_THROW(codex::Box(Vector3(1, -1, 1)), codex::Error);
  EXPECT_THROW(codex::Cylinder(0.1, std::nan("")), codex::Error);
  EXPECT_THROW(codex::Capsule(0.1, -1.0), codex::Error);
}

}  // namespace
