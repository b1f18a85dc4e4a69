// Rotations from directions: the rotation taking one unit vector to another, and the orthonormal
// contact frame [t_x, t_y, n] built around a contact normal.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <cmath>

namespace codex {

// The fixed axis whose projection gives the default tangent for a unit vector u: x, or y when
// |u_x| >= 0.9 (so that the projection never degenerates).
inline Vector3 default_tangent_reference(const Vector3& u) {
  return std::abs(u.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY();
}

// A unit vector orthogonal to u (unit): the projection of default_tangent_reference(u).
inline Vector3 any_orthogonal(const Vector3& u) {
  const Vector3 ref = default_tangent_reference(u);
  return (ref - ref.dot(u) * u).normalized();
}

// The rotation R with R a = b for unit vectors a and b. Away from b = -a it is the smallest such
// rotation; near antiparallel (a . b <= -0.99), where the smallest rotation is ill-conditioned, it
// is a half turn about an axis orthogonal to a followed by the (small) smallest rotation from -a to
// b.
inline Matrix3 rotation_between(const Vector3& a, const Vector3& b) {
  detail::require_unit("a", a);
  detail::require_unit("b", b);
  const auto minimal = [](const Vector3& from, const Vector3& to) -> Matrix3 {
    const Vector3 v = from.cross(to);
    const double c = from.dot(to);
    const Matrix3 V = hat(v);
    return Matrix3::Identity() + V + V * V / (1.0 + c);
  };
  if (a.dot(b) > -0.99) return minimal(a, b);
  const Vector3 u = any_orthogonal(a);
  const Matrix3 half_turn = 2.0 * u * u.transpose() - Matrix3::Identity();
  return minimal(-a, b) * half_turn;
}

// The contact frame R = [t_x, t_y, n] for a unit normal n: t_x is the projection of a fixed
// reference axis on the plane orthogonal to n (the world x axis, or the y axis when |n_x| > 0.9 so
// that the projection never degenerates), t_y = n x t_x. Deterministic and orthonormal for every
// normal, including the coordinate axes. The friction pyramid's first edge leans towards t_x.
namespace detail {
// contact_frame(n) for a normal already known to be unit (callers on hot paths that validated it).
inline Matrix3 contact_frame_of_unit_normal(const Vector3& n) {
  Matrix3 R;
  R.col(0) = any_orthogonal(n);
  R.col(2) = n;
  R.col(1) = n.cross(R.col(0));
  return R;
}
}  // namespace detail

inline Matrix3 contact_frame(const Vector3& n) {
  detail::require_unit("normal", n);
  return detail::contact_frame_of_unit_normal(n);
}

// The contact frame with an explicit tangent: t_x is the tangent's projection on the plane
// orthogonal to n, so a tangent that is only nearly orthogonal is accepted; one nearly parallel to
// n is not.
inline Matrix3 contact_frame(const Vector3& n, const Vector3& tangent) {
  detail::require_unit("normal", n);
  detail::require_finite("tangent", tangent);
  const Vector3 t = tangent - tangent.dot(n) * n;
  const double len = t.norm();
  if (!(len > 1e-6 * std::max(1.0, tangent.norm())))
    detail::throw_bad_argument("tangent", detail::format_value(tangent),
                               "must not be parallel to the normal " + detail::format_value(n));
  Matrix3 R;
  R.col(0) = t / len;
  R.col(2) = n;
  R.col(1) = n.cross(R.col(0));
  return R;
}

}  // namespace codex
