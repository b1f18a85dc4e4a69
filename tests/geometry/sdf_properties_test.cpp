// One typed property fixture that every signed-distance field instantiates: the gradient matches
// finite differences of the distance and has unit length away from the medial axis, the field is
// 1-Lipschitz, the Hessian matches finite differences of the gradient where the gradient is smooth,
// the sign is right (negative at a known interior point, positive outside the bounds), and far away
// the distance grows like the distance to the bounds. A new field is added to the type list below.
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/meshes.hpp"

namespace {

using codex::Vector3;

// Each field with its bounding box and a point known to lie inside it.
template <typename F>
struct FieldCase;

template <>
struct FieldCase<codex::Sphere> {
  static codex::Sphere make() { return codex::Sphere(0.04); }
  static Eigen::AlignedBox3d bounds() {
    return {Vector3::Constant(-0.04), Vector3::Constant(0.04)};
  }
};
template <>
struct FieldCase<codex::Box> {
  static codex::Box make() { return codex::Box(Vector3(0.03, 0.04, 0.06)); }
  static Eigen::AlignedBox3d bounds() { return {-Vector3(0.03, 0.04, 0.06), Vector3(0.03, 0.04, 0.06)}; }
};
template <>
struct FieldCase<codex::Cylinder> {
  static codex::Cylinder make() { return codex::Cylinder(0.03, 0.08); }
  static Eigen::AlignedBox3d bounds() {
    return {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)};
  }
};
template <>
struct FieldCase<codex::Capsule> {
  static codex::Capsule make() { return codex::Capsule(0.025, 0.05); }
  static Eigen::AlignedBox3d bounds() {
    return {Vector3(-0.025, -0.025, -0.075), Vector3(0.025, 0.025, 0.075)};
  }
};
template <>
struct FieldCase<codex::Composite> {
  // A bottle: a box body and a cylinder neck on top.
  static codex::Composite make() {
    codex::Composite c;
    c.add(codex::Box(Vector3(0.03, 0.02, 0.05)));
    c.add(codex::Cylinder(0.01, 0.02),
          codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0, 0, 0.065)));
    return c;
  }
  static Eigen::AlignedBox3d bounds() { return {Vector3(-0.03, -0.02, -0.05), Vector3(0.03, 0.02, 0.085)}; }
};
template <>
struct FieldCase<codex::MeshSdf> {
  static codex::MeshSdf make() {
    return codex::MeshSdf(codex::testing::box_mesh(Vector3(0.03, 0.04, 0.05), 2), "box");
  }
  static Eigen::AlignedBox3d bounds() { return {-Vector3(0.03, 0.04, 0.05), Vector3(0.03, 0.04, 0.05)}; }
};

// Two overlapping closed boxes as one mesh: signed by the generalized winding number.
struct OverlappingBoxesSdf : codex::MeshSdf {
  OverlappingBoxesSdf() : codex::MeshSdf(mesh(), "two boxes") {}
  static codex::TriangleMesh mesh() {
    auto m = codex::testing::box_mesh(Vector3(0.03, 0.04, 0.05), 2);
    const auto b = codex::testing::box_mesh(Vector3(0.03, 0.03, 0.03), 2);
    const int base = static_cast<int>(m.vertices.size());
    for (const auto& v : b.vertices) m.vertices.push_back(v + Vector3(0.02, 0.01, 0.03));
    for (const auto& t : b.triangles) m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    return m;
  }
};
template <>
struct FieldCase<OverlappingBoxesSdf> {
  static OverlappingBoxesSdf make() { return {}; }
  static Eigen::AlignedBox3d bounds() { return {-Vector3(0.03, 0.04, 0.05), Vector3(0.05, 0.04, 0.06)}; }
};

template <typename F>
class SdfProperties : public ::testing::Test {
 protected:
  const F field = FieldCase<F>::make();
  const Eigen::AlignedBox3d box = FieldCase<F>::bounds();
  std::mt19937_64 gen{7};

  // A point in the bounds grown by 3 cm.
  Vector3 sample() {
    const Vector3 lo = box.min() - Vector3::Constant(0.03), hi = box.max() + Vector3::Constant(0.03);
    Vector3 p;
    for (int k = 0; k < 3; ++k) p(k) = std::uniform_real_distribution<double>(lo(k), hi(k))(gen);
    return p;
  }
};

using Fields = ::testing::Types<codex::Sphere, codex::Box, codex::Cylinder, codex::Capsule,
                                codex::Composite, codex::MeshSdf, OverlappingBoxesSdf>;
TYPED_TEST_SUITE(SdfProperties, Fields);

TYPED_TEST(SdfProperties, SatisfiesTheConcept) {
  static_assert(codex::SignedDistanceField<TypeParam>);
}

// Where the distance is smooth (forward and backward differences agree), the gradient is its
// central difference and has unit length.
TYPED_TEST(SdfProperties, GradientMatchesFiniteDifferencesAndHasUnitLength) {
  const double h = 1e-6;
  int compared = 0;
  for (int t = 0; t < 400; ++t) {
    const Vector3 p = this->sample();
    const double d0 = this->field.distance(p);
    Vector3 central, fwd, bwd;
    for (int k = 0; k < 3; ++k) {
      const Vector3 e = h * Vector3::Unit(k);
      const double dp = this->field.distance(p + e), dm = this->field.distance(p - e);
      central(k) = (dp - dm) / (2 * h);
      fwd(k) = (dp - d0) / h;
      bwd(k) = (d0 - dm) / h;
    }
    if ((fwd - bwd).norm() > 1e-4) continue;  // a kink: medial axis or an edge of a union
    const Vector3 g = this->field.gradient(p);
    EXPECT_LT((g - central).norm(), 1e-5) << p.transpose();
    EXPECT_NEAR(g.norm(), 1.0, 1e-6) << p.transpose();
    ++compared;
  }
  EXPECT_GT(compared, 300);  // most points are smooth ones
}

TYPED_TEST(SdfProperties, IsOneLipschitz) {
  for (int t = 0; t < 400; ++t) {
    const Vector3 p = this->sample(), q = this->sample();
    EXPECT_LE(std::abs(this->field.distance(p) - this->field.distance(q)), (p - q).norm() + 1e-12);
  }
}

// The Hessian against central differences of the gradient, at points where the gradient is smooth
// (its own forward and backward differences agree).
TYPED_TEST(SdfProperties, HessianMatchesFiniteDifferencesOfTheGradient) {
  const double h = 1e-6;
  int compared = 0;
  for (int t = 0; t < 200; ++t) {
    const Vector3 p = this->sample();
    codex::Matrix3 central, fwd, bwd;
    const Vector3 g0 = this->field.gradient(p);
    for (int k = 0; k < 3; ++k) {
      const Vector3 e = h * Vector3::Unit(k);
      const Vector3 gp = this->field.gradient(p + e), gm = this->field.gradient(p - e);
      central.col(k) = (gp - gm) / (2 * h);
      fwd.col(k) = (gp - g0) / h;
      bwd.col(k) = (g0 - gm) / h;
    }
    if ((fwd - bwd).norm() > 1e-2 * std::max(1.0, central.norm())) continue;
    EXPECT_LT((this->field.hessian(p) - central).norm(), 1e-3 * std::max(1.0, central.norm()))
        << p.transpose();
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TYPED_TEST(SdfProperties, SignIsNegativeInsideAndPositiveOutside) {
  EXPECT_LT(this->field.distance(this->box.center()), 0.0);
  // Outside the bounding box by r, the distance is at least r, and at most r plus the box diagonal.
  for (int t = 0; t < 200; ++t) {
    const Vector3 dir = codex::random_normal3(this->gen).normalized();
    const double r = 0.01 + 0.2 * std::uniform_real_distribution<double>(0, 1)(this->gen);
    // From the centre, out of the box along dir, then r further.
    double s = 0;
    while (this->box.contains(this->box.center() + s * dir)) s += 1e-3;
    const Vector3 p = this->box.center() + (s + r) * dir;
    const double d = this->field.distance(p);
    EXPECT_GT(d, 0.0) << p.transpose();
    EXPECT_LE(d, r + 1e-3 + this->box.diagonal().norm()) << p.transpose();
  }
}

}  // namespace
