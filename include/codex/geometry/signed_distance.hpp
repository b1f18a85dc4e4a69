// Signed distance fields of objects, in the object frame: distance (metres, negative inside), its
// gradient (the outward unit normal where the field is smooth) and the normal's derivative (the
// Hessian of the distance, dn/dp).
//
// Exact implementations: Sphere, Box, Cylinder (axis z), Capsule (axis z); Composite, a union of
// shapes with poses for tools built from primitives and meshes (a mesh enters as a SharedField). Hessians are analytic for Sphere, Box and
// Capsule; Cylinder and Composite use the documented central difference of the analytic gradient
// (finite_difference_hessian, step 1e-6 m, error O(h^2) away from edges).
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <concepts>
#include <limits>
#include <memory>
#include <utility>
#include <variant>
#include <vector>

namespace codex {

// distance(p): signed distance (m), negative inside. gradient(p): d distance / dp, the outward unit
// normal where the field is differentiable. hessian(p): d gradient / dp (symmetric 3x3). All take
// points in the object frame, are const and thread-safe.
namespace sdf_requirements {
template <typename S>
concept HasDistance = requires(const S& s, const Vector3& p) {
  { s.distance(p) } -> std::convertible_to<double>;
};
template <typename S>
concept HasGradient = requires(const S& s, const Vector3& p) {
  { s.gradient(p) } -> std::convertible_to<Vector3>;
};
template <typename S>
concept HasHessian = requires(const S& s, const Vector3& p) {
  { s.hessian(p) } -> std::convertible_to<Matrix3>;
};
}  // namespace sdf_requirements

template <typename S>
concept SignedDistanceField = sdf_requirements::HasDistance<S> &&
                              sdf_requirements::HasGradient<S> && sdf_requirements::HasHessian<S>;

// Asserts each requirement with a message naming it; grasp synthesis calls it in its bodies.
template <typename S>
consteval bool check_signed_distance_field() {
  static_assert(sdf_requirements::HasDistance<S>,
                "codex SignedDistanceField: needs `double distance(const Vector3& p) const` "
                "(metres, negative inside, object frame)");
  static_assert(sdf_requirements::HasGradient<S>,
                "codex SignedDistanceField: needs `Vector3 gradient(const Vector3& p) const` (the "
                "outward unit normal)");
  static_assert(sdf_requirements::HasHessian<S>,
                "codex SignedDistanceField: needs `Matrix3 hessian(const Vector3& p) const` "
                "(finite_difference_hessian() gives one from the gradient)");
  return SignedDistanceField<S>;
}

// Central differences of the gradient, symmetrised: the documented scheme for fields without an
// analytic Hessian.
template <typename F>
Matrix3 finite_difference_hessian(const F& field, const Vector3& p, double h = 1e-6) {
  Matrix3 H;
  for (int k = 0; k < 3; ++k) {
    const Vector3 e = h * Vector3::Unit(k);
    H.col(k) = (field.gradient(p + e) - field.gradient(p - e)) / (2.0 * h);
  }
  return 0.5 * (H + H.transpose());
}

namespace detail {
// A unit vector for the gradient at a point where the field has no unique direction (the centre).
inline Vector3 any_direction() { return Vector3::UnitZ(); }
}  // namespace detail

class Sphere {
 public:
  explicit Sphere(double radius) : r_(radius) { detail::require_positive("Sphere radius", radius); }
  double radius() const { return r_; }
  double distance(const Vector3& p) const { return p.norm() - r_; }
  Vector3 gradient(const Vector3& p) const {
    const double n = p.norm();
    return n > 0 ? Vector3(p / n) : detail::any_direction();
  }
  Matrix3 hessian(const Vector3& p) const {
    const double n = p.norm();
    if (n == 0) return Matrix3::Zero();
    const Vector3 u = p / n;
    return (Matrix3::Identity() - u * u.transpose()) / n;
  }

 private:
  double r_;
};

// Axis-aligned box centred at the origin with the given half extents.
class Box {
 public:
  explicit Box(const Vector3& half_extents) : h_(half_extents) {
    for (int k = 0; k < 3; ++k) detail::require_positive("Box half_extents", half_extents(k));
  }
  const Vector3& half_extents() const { return h_; }
  double distance(const Vector3& p) const {
    const Vector3 q = p.cwiseAbs() - h_;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  Vector3 gradient(const Vector3& p) const {
    const Vector3 q = p.cwiseAbs() - h_;
    const Vector3 sign = p.unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
    if (q.maxCoeff() > 0) {
      const Vector3 out = q.cwiseMax(0.0);
      return sign.cwiseProduct(out) / out.norm();
    }
    Eigen::Index k;
    q.maxCoeff(&k);
    return sign(k) * Vector3::Unit(k);
  }
  Matrix3 hessian(const Vector3& p) const {
    const Vector3 q = p.cwiseAbs() - h_;
    if (q.maxCoeff() <= 0) return Matrix3::Zero();  // inside: piecewise linear
    const Vector3 n = gradient(p);
    Matrix3 D = Matrix3::Zero();
    for (int k = 0; k < 3; ++k) D(k, k) = q(k) > 0 ? 1.0 : 0.0;
    const double d = q.cwiseMax(0.0).norm();
    return D * (Matrix3::Identity() - n * n.transpose()) * D / d;
  }

 private:
  Vector3 h_;
};

// Cylinder along z, centred at the origin.
class Cylinder {
 public:
  Cylinder(double radius, double half_height) : r_(radius), hh_(half_height) {
    detail::require_positive("Cylinder radius", radius);
    detail::require_positive("Cylinder half_height", half_height);
  }
  double radius() const { return r_; }
  double half_height() const { return hh_; }
  // sqrt(a^2 + b^2), not std::hypot: hypot's overflow-safe scaling costs about 15 % of a grasp
  // synthesis on a composite with a cylinder, and lengths here are metres (no overflow).
  double distance(const Vector3& p) const {
    const double q0 = std::sqrt(p.x() * p.x() + p.y() * p.y()) - r_, q1 = std::abs(p.z()) - hh_;
    const double o0 = std::max(q0, 0.0), o1 = std::max(q1, 0.0);
    return std::sqrt(o0 * o0 + o1 * o1) + std::min(std::max(q0, q1), 0.0);
  }
  Vector3 gradient(const Vector3& p) const {
    const double rho = std::sqrt(p.x() * p.x() + p.y() * p.y());
    const Vector3 radial = rho > 0 ? Vector3(p.x() / rho, p.y() / rho, 0.0) : Vector3::UnitX();
    const Vector3 axial(0, 0, p.z() < 0 ? -1.0 : 1.0);
    const double q0 = rho - r_, q1 = std::abs(p.z()) - hh_;
    if (q0 > 0 && q1 > 0) return (q0 * radial + q1 * axial) / std::sqrt(q0 * q0 + q1 * q1);
    if (q0 > 0 || (q1 <= 0 && q0 >= q1)) return radial;
    return axial;
  }
  Matrix3 hessian(const Vector3& p) const { return finite_difference_hessian(*this, p); }

 private:
  double r_, hh_;
};

// Capsule along z: the segment from (0, 0, -half_length) to (0, 0, half_length) swept by a sphere.
class Capsule {
 public:
  Capsule(double radius, double half_length) : r_(radius), hl_(half_length) {
    detail::require_positive("Capsule radius", radius);
    if (!(half_length >= 0) || !std::isfinite(half_length))
      detail::throw_bad_argument("Capsule half_length", detail::format_value(half_length),
                                 "must be >= 0");
  }
  double radius() const { return r_; }
  double half_length() const { return hl_; }
  double distance(const Vector3& p) const { return (p - closest(p)).norm() - r_; }
  Vector3 gradient(const Vector3& p) const {
    const Vector3 d = p - closest(p);
    const double n = d.norm();
    return n > 0 ? Vector3(d / n) : Vector3::UnitX();
  }
  Matrix3 hessian(const Vector3& p) const {
    const Vector3 d = p - closest(p);
    const double n = d.norm();
    if (n == 0) return Matrix3::Zero();
    const Vector3 u = d / n;
    Matrix3 P = Matrix3::Identity();
    if (std::abs(p.z()) < hl_) P(2, 2) = 0.0;  // along the segment the closest point moves with p
    return (P - u * u.transpose()) / n;
  }

 private:
  Vector3 closest(const Vector3& p) const { return Vector3(0, 0, std::clamp(p.z(), -hl_, hl_)); }
  double r_, hl_;
};

// Any signed-distance field under shared ownership, its type erased: how a Composite holds a
// mesh (mesh_object.hpp's MeshObject) beside primitives. Copies share the field.
class SharedField {
 public:
  template <typename F>
  explicit SharedField(std::shared_ptr<const F> field)
      : field_(field),
        distance_([](const void* f, const Vector3& p) {
          return static_cast<const F*>(f)->distance(p);
        }),
        gradient_([](const void* f, const Vector3& p) -> Vector3 {
          return static_cast<const F*>(f)->gradient(p);
        }),
        hessian_([](const void* f, const Vector3& p) -> Matrix3 {
          return static_cast<const F*>(f)->hessian(p);
        }) {
    if (!field_) throw Error("SharedField: no field");
  }
  double distance(const Vector3& p) const { return distance_(field_.get(), p); }
  Vector3 gradient(const Vector3& p) const { return gradient_(field_.get(), p); }
  Matrix3 hessian(const Vector3& p) const { return hessian_(field_.get(), p); }

 private:
  std::shared_ptr<const void> field_;
  double (*distance_)(const void*, const Vector3&);
  Vector3 (*gradient_)(const void*, const Vector3&);
  Matrix3 (*hessian_)(const void*, const Vector3&);
};

// A union of shapes placed in the object frame (T_object_shape). The distance is the minimum of the
// parts': exact outside the union, and inside it the depth in the deepest part (a lower bound on
// the true depth where parts overlap). Gradient and Hessian come from the part that attains the
// minimum.
class Composite {
 public:
  using Part = std::variant<Sphere, Box, Cylinder, Capsule, SharedField>;

  Composite& add(Part shape, const Pose& T_object_shape = Pose::Identity()) {
    require_rigid("T_object_shape", T_object_shape);
    const double reach = std::visit([](const auto& s) { return bounding_radius(s); }, shape);
    parts_.push_back({std::move(shape), T_object_shape, inverse(T_object_shape), reach});
    return *this;
  }
  std::size_t size() const { return parts_.size(); }

  double distance(const Vector3& p) const {
    if (parts_.empty()) empty();
    return nearest_with_distance(p).second;  // each part's distance once
  }
  Vector3 gradient(const Vector3& p) const {
    if (parts_.empty()) empty();
    const auto& part = parts_[nearest(p)];
    const Vector3 local = part.T_shape_object * p;
    return part.T_object_shape.linear() *
           std::visit([&](const auto& s) { return s.gradient(local); }, part.shape);
  }
  Matrix3 hessian(const Vector3& p) const {
    if (parts_.empty()) empty();
    const auto& part = parts_[nearest(p)];
    const Vector3 local = part.T_shape_object * p;
    const Matrix3 R = part.T_object_shape.linear();
    return R * std::visit([&](const auto& s) { return Matrix3(s.hessian(local)); }, part.shape) *
           R.transpose();
  }

 private:
  struct Placed {
    Part shape;
    Pose T_object_shape, T_shape_object;
    // The radius of a ball about the part's origin that holds the part (infinite when unknown:
    // a SharedField). Since the part lies in the ball, its signed distance at p is at least
    // |p - centre| - radius, inside and out, so a part whose bound is not below the best
    // distance so far cannot be the nearest and is not evaluated.
    double bounding_radius;
  };
  static double bounding_radius(const Sphere& s) { return s.radius(); }
  static double bounding_radius(const Box& b) { return b.half_extents().norm(); }
  static double bounding_radius(const Cylinder& c) { return std::hypot(c.radius(), c.half_height()); }
  static double bounding_radius(const Capsule& c) { return c.radius() + c.half_length(); }
  static double bounding_radius(const SharedField&) { return std::numeric_limits<double>::infinity(); }
  [[noreturn]] static double empty() { throw Error("Composite has no parts"); }
  double part_distance(std::size_t i, const Vector3& p) const {
    const Vector3 local = parts_[i].T_shape_object * p;
    return std::visit([&](const auto& s) { return s.distance(local); }, parts_[i].shape);
  }
  // The part nearest p (the least signed distance; the first on ties) and its distance.
  std::pair<std::size_t, double> nearest_with_distance(const Vector3& p) const {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      // Skipped when |p - centre| - radius >= best_d + 1 nm (the nanometre keeps rounding in the
      // squared test from skipping a part that is nearer by less than that).
      const double reach = best_d + parts_[i].bounding_radius + 1e-9;
      if (reach < std::numeric_limits<double>::infinity() &&
          (reach < 0 ||
           (p - parts_[i].T_object_shape.translation()).squaredNorm() >= reach * reach))
        continue;
      const double d = part_distance(i, p);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    // No part below infinity (a non-finite p): part 0's own value, NaN included.
    if (!(best_d < std::numeric_limits<double>::infinity())) return {0, part_distance(0, p)};
    return {best, best_d};
  }
  std::size_t nearest(const Vector3& p) const { return nearest_with_distance(p).first; }
  std::vector<Placed> parts_;
};

}  // namespace codex
