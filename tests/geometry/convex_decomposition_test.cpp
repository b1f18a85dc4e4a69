// convex_decomposition on a thick-walled cup (a closed surface of revolution): the cup's hollow
// and the space around it stay outside every piece, every point of the cup's surface lies in some
// piece, and a convex solid is one piece.
#include <codex/geometry/convex_decomposition.hpp>
#include <codex/geometry/mesh_sdf.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/meshes.hpp"

namespace {

using codex::Vector3;

// Distance from p to the convex hull of `points` (Frank-Wolfe on the simplex of weights).
double hull_distance(const std::vector<Vector3>& points, const Vector3& p) {
  Vector3 x = points.front();
  for (int it = 0; it < 4000; ++it) {
    const Vector3 g = x - p;
    std::size_t best = 0;
    double best_dot = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i)
      if (points[i].dot(g) < best_dot) best_dot = points[i].dot(g), best = i;
    const Vector3 d = points[best] - x;
    const double gap = -g.dot(d);
    if (gap < 1e-12) break;
    const double step = std::clamp(gap / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    x += step * d;
  }
  return (x - p).norm();
}

bool in_some_piece(const std::vector<codex::ConvexPiece>& pieces, const Vector3& p, double tol) {
  for (const auto& piece : pieces)
    if (hull_distance(piece.points, p) <= tol) return true;
  return false;
}

// Outer radius 4 cm, wall 6 mm, floor 6 mm, 10 cm tall.
codex::TriangleMesh cup() {
  return codex::testing::lathe(
      {{0, 0}, {0.04, 0}, {0.04, 0.1}, {0.034, 0.1}, {0.034, 0.006}, {0, 0.006}}, 64);
}

TEST(ConvexDecomposition, TheCupsHollowStaysOpen) {
  const auto mesh = cup();
  const codex::MeshSdf sdf(mesh, "cup");
  codex::ConvexDecompositionOptions o;
  o.voxel_m = 0.002;
  const auto pieces = codex::convex_decomposition(sdf, mesh.bounds(), o);
  std::printf("cup: %zu pieces\n", pieces.size());
  EXPECT_GT(pieces.size(), 4u);
  EXPECT_LE(static_cast<int>(pieces.size()), o.max_pieces);
  // The hollow: along the axis from just above the floor to the rim, and off the axis up to 2 cm
  // (the inner wall is at 3.4 cm), nothing is inside a piece by more than a millimetre.
  for (double z : {0.015, 0.03, 0.05, 0.07, 0.09})
    for (double r : {0.0, 0.01, 0.02}) {
      const Vector3 p(r, 0, z);
      EXPECT_FALSE(in_some_piece(pieces, p, 1e-3)) << "hollow point " << p.transpose();
    }
  // Every surface point is in a piece, to within a voxel.
  std::mt19937_64 gen(3);
  for (int i = 0; i < 150; ++i) {
    const auto& t = mesh.triangles[std::uniform_int_distribution<std::size_t>(
        0, mesh.triangles.size() - 1)(gen)];
    const Vector3 p = (mesh.vertices[t(0)] + mesh.vertices[t(1)] + mesh.vertices[t(2)]) / 3;
    EXPECT_TRUE(in_some_piece(pieces, p, o.voxel_m)) << "surface point " << p.transpose();
  }
  // Outside the cup, a few millimetres off the wall, is outside every piece.
  for (double z : {0.02, 0.05, 0.08}) {
    const Vector3 p(0.046, 0, z);
    EXPECT_FALSE(in_some_piece(pieces, p, 1e-3)) << "outside point " << p.transpose();
  }
}

TEST(ConvexDecomposition, AConvexSolidIsOnePiece) {
  const codex::Box box(Vector3(0.03, 0.02, 0.05));
  const auto pieces =
      codex::convex_decomposition(box, {-Vector3(0.03, 0.02, 0.05), Vector3(0.03, 0.02, 0.05)});
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_GT(pieces[0].fill, 0.9);
  // Its points lie on the box's surface.
  for (const auto& p : pieces[0].points) EXPECT_NEAR(box.distance(p), 0.0, 1e-9);
}

TEST(ConvexDecomposition, BadInputIsRefused) {
  const codex::Sphere s(0.01);
  const Eigen::AlignedBox3d b(Vector3::Constant(-0.01), Vector3::Constant(0.01));
  codex::ConvexDecompositionOptions o;
  o.min_fill = 0;
  EXPECT_THROW(codex::convex_decomposition(s, b, o), codex::Error);
  EXPECT_THROW(codex::convex_decomposition(s, Eigen::AlignedBox3d(), {}), codex::Error);
  // A field that is positive everywhere has no solid.
  const codex::Sphere far(0.01);
  const Eigen::AlignedBox3d away(Vector3::Constant(1), Vector3::Constant(1.02));
  EXPECT_THROW(codex::convex_decomposition(far, away, {}), codex::Error);
}

}  // namespace
