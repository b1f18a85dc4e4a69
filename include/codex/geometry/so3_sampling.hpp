// Random rotations and small random pose perturbations. Every function takes its generator
// explicitly (any UniformRandomBitGenerator, e.g. std::mt19937_64), so a seed reproduces a run.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace codex {

// A rotation drawn uniformly (Haar measure) from SO(3): Shoemake's subgroup algorithm turns three
// uniform numbers into a uniformly distributed unit quaternion.
template <typename Generator>
Matrix3 random_rotation(Generator& gen) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double u1 = uniform(gen), u2 = uniform(gen), u3 = uniform(gen);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double two_pi = 2.0 * std::numbers::pi;
  const Eigen::Quaterniond q(b * std::cos(two_pi * u3), a * std::sin(two_pi * u2),
                             a * std::cos(two_pi * u2), b * std::sin(two_pi * u3));
  return q.toRotationMatrix();
}

// A 3-vector of independent standard normal numbers.
template <typename Generator>
Vector3 random_normal3(Generator& gen) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double x = normal(gen), y = normal(gen), z = normal(gen);
  return {x, y, z};
}

// R * exp(sigma * n), n ~ N(0, I): an isotropic perturbation of sigma radians per axis in R's own
// (body) frame.
template <typename Generator>
Matrix3 perturb_rotation(const Matrix3& R, double sigma_rad, Generator& gen) {
  if (!(sigma_rad >= 0.0) || !std::isfinite(sigma_rad))
    detail::throw_bad_argument("sigma_rad", detail::format_value(sigma_rad),
                               "must be finite and >= 0");
  return R * so3_exp(sigma_rad * random_normal3(gen));
}

// Perturbs a pose T_frame_body: the translation by N(0, sigma_m^2 I) in the parent frame, the
// rotation as perturb_rotation does, in the body frame.
template <typename Generator>
Pose perturb_pose(const Pose& T_frame_body, double sigma_m, double sigma_rad, Generator& gen) {
  if (!(sigma_m >= 0.0) || !std::isfinite(sigma_m))
    detail::throw_bad_argument("sigma_m", detail::format_value(sigma_m), "must be finite and >= 0");
  Pose out = T_frame_body;
  out.translation() += sigma_m * random_normal3(gen);
  out.linear() = perturb_rotation(T_frame_body.linear(), sigma_rad, gen);
  return out;
}

}  // namespace codex
