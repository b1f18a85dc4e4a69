// Rigid transforms: hat/vee, SO(3) and SE(3) exponential and logarithm, interpolation, pose
// distance.
//
// Poses are Eigen isometries, named by frames: T_world_object maps object-frame points into the
// world frame, and T_a_b * T_b_c = T_a_c. Twists are 6-vectors ordered [v; w]: v the translational
// part (metres), w the rotation vector (radians), matching se3_exp/se3_log below. All functions are
// exact to double precision over the whole range, including rotation angles near 0 and near pi, and
// none allocates.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace codex {

template <typename Scalar>
using Vector3T = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Vector6T = Eigen::Matrix<Scalar, 6, 1>;
template <typename Scalar>
using Matrix3T = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar>
using PoseT = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

using Vector3 = Vector3T<double>;
using Vector6 = Vector6T<double>;
using Matrix3 = Matrix3T<double>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Pose = PoseT<double>;

// The skew-symmetric matrix [w]x with [w]x v = w x v.
template <typename Derived>
Matrix3T<typename Derived::Scalar> hat(const Eigen::MatrixBase<Derived>& w) {
  using S = typename Derived::Scalar;
  Matrix3T<S> m;
  m << S(0), -w(2), w(1), w(2), S(0), -w(0), -w(1), w(0), S(0);
  return m;
}

// Inverse of hat for a skew-symmetric matrix (the antisymmetric part is used if it is not exactly
// so).
template <typename Derived>
Vector3T<typename Derived::Scalar> vee(const Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  return Vector3T<S>(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) * S(0.5);
}

namespace detail {

// Below this angle the closed-form coefficients lose precision to cancellation; their Taylor series
// to theta^4 is then exact to double precision (the first omitted term is below 1e-16 relative).
inline constexpr double kSmallAngle = 1e-2;

// sin(t)/t, (1-cos t)/t^2, (t - sin t)/t^3 for the rotation angle t.
template <typename S>
struct RodriguesCoefficients {
  S a, b, c;
};

template <typename S>
RodriguesCoefficients<S> rodrigues_coefficients(S theta) {
  using std::cos;
  using std::sin;
  const S t2 = theta * theta;
  if (theta < S(kSmallAngle)) {
    return {S(1) - t2 / S(6) + t2 * t2 / S(120), S(0.5) - t2 / S(24) + t2 * t2 / S(720),
            S(1) / S(6) - t2 / S(120) + t2 * t2 / S(5040)};
  }
  return {sin(theta) / theta, (S(1) - cos(theta)) / t2, (theta - sin(theta)) / (t2 * theta)};
}

}  // namespace detail

// exp: rotation vector (axis * angle, radians) -> rotation matrix (Rodrigues).
template <typename Derived>
Matrix3T<typename Derived::Scalar> so3_exp(const Eigen::MatrixBase<Derived>& w) {
  using S = typename Derived::Scalar;
  const auto k = detail::rodrigues_coefficients<S>(w.norm());
  const Matrix3T<S> W = hat(w);
  return Matrix3T<S>::Identity() + k.a * W + k.b * W * W;
}

// log: rotation matrix -> rotation vector with angle in [0, pi]. Goes through the unit quaternion
// (Shepperd's method inside Eigen), which stays accurate near pi where the trace formula does not.
template <typename Derived>
Vector3T<typename Derived::Scalar> so3_log(const Eigen::MatrixBase<Derived>& R) {
  using S = typename Derived::Scalar;
  using std::atan2;
  Eigen::Quaternion<S> q{Matrix3T<S>(R)};
  q.normalize();
  if (q.w() < S(0)) q.coeffs() = -q.coeffs();
  const S n = q.vec().norm();
  const S w = q.w();
  // angle = 2 atan2(n, w); the vector part has length sin(angle/2).
  S factor;
  if (n < S(1e-8)) {
    factor = S(2) / w * (S(1) - n * n / (S(3) * w * w));
  } else {
    factor = S(2) * atan2(n, w) / n;
  }
  return factor * q.vec();
}

// Rotation angle of R in [0, pi].
template <typename Derived>
typename Derived::Scalar rotation_angle(const Eigen::MatrixBase<Derived>& R) {
  using S = typename Derived::Scalar;
  using std::abs;
  using std::atan2;
  Eigen::Quaternion<S> q{Matrix3T<S>(R)};
  return S(2) * atan2(q.vec().norm(), abs(q.w()));
}

namespace detail {
// The left Jacobian V of SO(3): the translation of exp([v; w]) is V v.
template <typename S>
Matrix3T<S> so3_left_jacobian(const Vector3T<S>& w) {
  const auto k = rodrigues_coefficients<S>(w.norm());
  const Matrix3T<S> W = hat(w);
  return Matrix3T<S>::Identity() + k.b * W + k.c * W * W;
}

template <typename S>
Matrix3T<S> so3_left_jacobian_inverse(const Vector3T<S>& w) {
  using std::cos;
  using std::sin;
  const S theta = w.norm();
  const S t2 = theta * theta;
  S d;  // (1 - theta sin(theta) / (2 (1 - cos theta))) / theta^2
  if (theta < S(kSmallAngle)) {
    d = S(1) / S(12) + t2 / S(720) + t2 * t2 / S(30240);
  } else {
    d = (S(1) - theta * sin(theta) / (S(2) * (S(1) - cos(theta)))) / t2;
  }
  const Matrix3T<S> W = hat(w);
  return Matrix3T<S>::Identity() - S(0.5) * W + d * W * W;
}
}  // namespace detail

// exp: twist [v; w] -> pose.
template <typename Derived>
PoseT<typename Derived::Scalar> se3_exp(const Eigen::MatrixBase<Derived>& xi) {
  using S = typename Derived::Scalar;
  static_assert(Derived::SizeAtCompileTime == 6 || Derived::SizeAtCompileTime == Eigen::Dynamic,
                "se3_exp takes a 6-vector [v; w]");
  const Vector3T<S> v = xi.template head<3>();
  const Vector3T<S> w = xi.template tail<3>();
  PoseT<S> T = PoseT<S>::Identity();
  T.linear() = so3_exp(w);
  T.translation() = detail::so3_left_jacobian<S>(w) * v;
  return T;
}

// log: pose -> twist [v; w] with |w| in [0, pi].
template <typename S>
Vector6T<S> se3_log(const PoseT<S>& T) {
  const Vector3T<S> w = so3_log(T.linear());
  Vector6T<S> xi;
  xi.template head<3>() = detail::so3_left_jacobian_inverse<S>(w) * T.translation();
  xi.template tail<3>() = w;
  return xi;
}

// Inverse of a rigid transform, using R^T rather than a general matrix inverse.
template <typename S>
PoseT<S> inverse(const PoseT<S>& T) {
  PoseT<S> out = PoseT<S>::Identity();
  out.linear() = T.linear().transpose();
  out.translation() = -(out.linear() * T.translation());
  return out;
}

// Pose from a rotation and a translation.
template <typename S>
PoseT<S> make_pose(const Matrix3T<S>& R, const Vector3T<S>& p) {
  PoseT<S> T = PoseT<S>::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// Decoupled interpolation between two poses expressed in the same frame: translation linearly,
// rotation along the geodesic (slerp), t in [0, 1] gives T_a at 0 and T_b at 1. This is what a
// robot following a straight-line Cartesian path expects; the screw motion exp(t log(T_a^-1 T_b))
// is interpolate_screw below.
template <typename S>
PoseT<S> interpolate(const PoseT<S>& T_a, const PoseT<S>& T_b, S t) {
  const Matrix3T<S> R_ab = T_a.linear().transpose() * T_b.linear();
  return make_pose<S>(T_a.linear() * so3_exp(t * so3_log(R_ab)),
                      T_a.translation() + t * (T_b.translation() - T_a.translation()));
}

template <typename S>
PoseT<S> interpolate_screw(const PoseT<S>& T_a, const PoseT<S>& T_b, S t) {
  const Vector6T<S> xi = se3_log<S>(inverse(T_a) * T_b);
  return T_a * se3_exp(t * xi);
}

// Translation distance (metres) and rotation angle (radians, in [0, pi]) between two poses
// expressed in the same frame.
struct PoseDistance {
  double translation = 0.0;
  double angle = 0.0;
};

template <typename S>
PoseDistance pose_distance(const PoseT<S>& T_a, const PoseT<S>& T_b) {
  return {static_cast<double>((T_a.translation() - T_b.translation()).norm()),
          static_cast<double>(rotation_angle(T_a.linear().transpose() * T_b.linear()))};
}

// Checks that a pose argument is a finite rigid transform (orthonormal, det +1 to 1e-6).
template <typename S>
void require_rigid(std::string_view name, const PoseT<S>& T) {
  detail::require_finite(name, T.matrix());
  const Matrix3T<S> R = T.linear();
  const S err = (R.transpose() * R - Matrix3T<S>::Identity()).cwiseAbs().maxCoeff();
  if (err > S(1e-6) || R.determinant() < S(0))
    detail::throw_bad_argument(name, detail::format_value(T.matrix()),
                               "must be a rigid transform (orthonormal rotation with det +1)");
}

}  // namespace codex
