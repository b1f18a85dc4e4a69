#include <codex/geometry/frames.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::Matrix3;
using codex::Vector3;

void expect_rotation(const Matrix3& R, double tol = 1e-13) {
  EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, tol);
  EXPECT_NEAR(R.determinant(), 1.0, tol);
}

std::vector<Vector3> hard_normals() {
  std::vector<Vector3> out;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) {
      Vector3 e = Vector3::Zero();
      e(axis) = sign;
      out.push_back(e);
      for (double eps : {1e-12, 1e-8, 1e-4}) {
        out.push_back((e + eps * Vector3(1, 1, 1)).normalized());
        out.push_back((e - eps * Vector3(0.3, -1, 0.5)).normalized());
      }
    }
  // Around the frame's switching boundary |n_x| = 0.9.
  for (double nx : {0.9 - 1e-12, 0.9, 0.9 + 1e-12, -0.9})
    out.push_back(Vector3(nx, std::sqrt(1 - nx * nx), 0.0));
  return out;
}

TEST(ContactFrame, OrthonormalRightHandedWithNormalLast) {
  std::mt19937_64 gen(21);
  auto normals = hard_normals();
  for (int i = 0; i < 1000; ++i) normals.push_back(codex::random_normal3(gen).normalized());
  for (const Vector3& n : normals) {
    const Matrix3 R = codex::contact_frame(n);
    expect_rotation(R);
    EXPECT_NEAR((R.col(2) - n).norm(), 0.0, 1e-15);
  }
}

TEST(ContactFrame, ExplicitTangentIsRespected) {
  const Vector3 n = Vector3(0.2, -0.4, 0.9).normalized();
  const Vector3 t = codex::any_orthogonal(n);
  const Matrix3 R = codex::contact_frame(n, t + 0.1 * n);  // a slightly off tangent is projected
  expect_rotation(R);
  EXPECT_NEAR((R.col(0) - t).norm(), 0.0, 1e-14);
  EXPECT_THROW(codex::contact_frame(n, 3.0 * n), codex::Error);
}

TEST(ContactFrame, BadNormalsAreRejectedByName) {
  for (const Vector3& bad :
       std::vector<Vector3>{Vector3(0, 0, 0), Vector3(0, 0, 2), Vector3(std::nan(""), 0, 1),
                            Vector3(INFINITY, 0, 0)}) {
    try {
      (void)codex::contact_frame(bad);
      FAIL() << "accepted " << bad.transpose();
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("'normal'"), std::string::npos) << e.what();
    }
  }
}

TEST(RotationBetween, MapsAToBIncludingAntiparallel) {
  std::mt19937_64 gen(22);
  std::vector<std::pair<Vector3, Vector3>> pairs;
  for (const Vector3& a : hard_normals()) {
    pairs.push_back({a, a});
    pairs.push_back({a, -a});
    pairs.push_back({a, (-a + 1e-7 * codex::any_orthogonal(a)).normalized()});
  }
  for (int i = 0; i < 1000; ++i)
    pairs.push_back(
        {codex::random_normal3(gen).normalized(), codex::random_normal3(gen).normalized()});
  for (const auto& [a, b] : pairs) {
    const Matrix3 R = codex::rotation_between(a, b);
    expect_rotation(R, 1e-12);
    EXPECT_NEAR((R * a - b).norm(), 0.0, 1e-12);
  }
}

TEST(RotationBetween, IsTheSmallestRotationAwayFromAntiparallel) {
  std::mt19937_64 gen(23);
  for (int i = 0; i < 200; ++i) {
    const Vector3 a = codex::random_normal3(gen).normalized(),
                  b = codex::random_normal3(gen).normalized();
    if (a.dot(b) < -0.98) continue;
    const Matrix3 R = codex::rotation_between(a, b);
    EXPECT_NEAR(codex::rotation_angle(R), std::acos(std::clamp(a.dot(b), -1.0, 1.0)), 1e-9);
  }
}

TEST(RotationBetween, RejectsNonUnit) {
  EXPECT_THROW(codex::rotation_between(Vector3(1, 0, 0), Vector3(0, 2, 0)), codex::Error);
}

}  // namespace
