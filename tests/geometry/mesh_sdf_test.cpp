#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/meshes.hpp"

namespace {

using codex::Vector3;

TEST(MeshSdf, TessellatedSphereAgreesWithTheAnalyticSphere) {
  const double r = 0.05;
  const int lat = 60, lon = 120;
  const codex::MeshSdf mesh(codex::testing::uv_sphere(r, lat, lon));
  const codex::Sphere sphere(r);
  // The mesh is inscribed: it lies inside by at most the sagitta of its coarsest edge.
  const double sagitta = r * (1 - std::cos(M_PI / lon));
  std::mt19937_64 gen(821);
  for (int k = 0; k < 500; ++k) {
    const Vector3 dir = codex::random_normal3(gen).normalized();
    const double radius = std::uniform_real_distribution<double>(0.01, 0.1)(gen);
    const Vector3 p = radius * dir;
    EXPECT_NEAR(mesh.distance(p), sphere.distance(p), 2 * sagitta + 1e-12) << p.transpose();
    if (std::abs(sphere.distance(p)) > 5e-3) {
      EXPECT_GT(mesh.gradient(p).dot(sphere.gradient(p)), std::cos(2 * M_PI / lon))
          << p.transpose();
    }
  }
}

TEST(MeshSdf, TessellatedBoxIsExactIncludingEdgesAndCorners) {
  const Vector3 h(0.05, 0.03, 0.02);
  const codex::MeshSdf mesh(codex::testing::box_mesh(h, 4));
  const codex::Box box(h);
  std::mt19937_64 gen(822);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  for (int k = 0; k < 2000; ++k) {
    const Vector3 p(u(gen), u(gen), u(gen));
    EXPECT_NEAR(mesh.distance(p), box.distance(p), 1e-12) << p.transpose();
  }
  // Right at the corner and edges, from both sides.
  for (double eps : {1e-9, 1e-6}) {
    EXPECT_GT(mesh.distance(h + eps * Vector3(1, 1, 1)), 0.0);
    EXPECT_LT(mesh.distance(h - eps * Vector3(1, 1, 1)), 0.0);
    EXPECT_GT(mesh.distance(Vector3(h.x() + eps, 0.0, h.z() + eps)), 0.0);
    EXPECT_LT(mesh.distance(Vector3(h.x() - eps, 0.0, h.z() - eps)), 0.0);
  }
}

TEST(MeshSdf, GradientAndNormalDerivativeMatchFiniteDifferences) {
  const codex::MeshSdf mesh(codex::testing::uv_sphere(0.05, 30, 60));
  std::mt19937_64 gen(823);
  for (int k = 0; k < 100; ++k) {
    const Vector3 p = 0.08 * codex::random_normal3(gen).normalized();
    const double h = 1e-6;
    Vector3 fd;
    for (int i = 0; i < 3; ++i)
      fd(i) = (mesh.distance(p + h * Vector3::Unit(i)) - mesh.distance(p - h * Vector3::Unit(i))) /
              (2 * h);
    EXPECT_NEAR((mesh.gradient(p) - fd).norm(), 0.0, 1e-6);
    // Outside a convex mesh, near a face the normal does not turn; the Hessian is symmetric and has
    // the gradient in its null space.
    const codex::Matrix3 H = mesh.hessian(p);
    EXPECT_NEAR((H - H.transpose()).norm(), 0.0, 1e-12);
    EXPECT_LT((H * mesh.gradient(p)).norm(), 1e-3 * std::max(1.0, H.norm()));
  }
}

TEST(GridSdf, InterpolationStaysWithinTheDocumentedBound) {
  const codex::MeshSdf mesh(codex::testing::uv_sphere(0.05, 40, 80));
  const codex::GridSdf grid(mesh, mesh.mesh().bounds(), 0.004, 0.02);
  std::mt19937_64 gen(824);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  double worst = 0, mean = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vector3 p(u(gen), u(gen), u(gen));
    const double e = std::abs(grid.distance(p) - mesh.distance(p));
    worst = std::max(worst, e);
    mean += e / 2000;
  }
  EXPECT_LE(worst, grid.error_bound());
  std::printf("grid sdf (h = 4 mm): mean error %.2e m, worst %.2e m, bound %.2e m\n", mean, worst,
              grid.error_bound());
  // Outside the grid the value grows by the distance to it.
  EXPECT_GT(grid.distance(Vector3(1, 0, 0)), 0.9);
}

TEST(MeshSdf, OpenOrInconsistentMeshesAreRejected) {
  auto open = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  open.triangles.pop_back();
  try {
    codex::MeshSdf sdf(open, "open.obj");
    FAIL() << "open mesh accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("open.obj: mesh is not closed"), std::string::npos)
        << e.what();
  }
  auto flipped = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  std::swap(flipped.triangles[0](1), flipped.triangles[0](2));
  EXPECT_THROW(codex::MeshSdf{flipped}, codex::Error);
  auto degenerate = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  degenerate.vertices.push_back(Vector3(5, 5, 5));
  degenerate.triangles.emplace_back(8, 8, 8);
  EXPECT_THROW(codex::MeshSdf{degenerate}, codex::Error);
}

// A closed mesh with every face reversed is consistent but inside out: refused with the fix named,
// while the same mesh the right way round (away from the origin, so the volume is not an accident of
// placement) is accepted with the right sign.
TEST(MeshSdf, InsideOutMeshesAreRejectedWithTheFix) {
  auto mesh = codex::testing::box_mesh(Vector3(0.02, 0.03, 0.04), 2);
  for (auto& v : mesh.vertices) v += Vector3(0.5, -0.2, 0.1);
  const codex::MeshSdf right(mesh, "box.obj");
  EXPECT_LT(right.distance(Vector3(0.5, -0.2, 0.1)), 0);  // the centre is inside
  auto inside_out = mesh;
  for (auto& t : inside_out.triangles) std::swap(t(1), t(2));
  try {
    codex::MeshSdf sdf(inside_out, "box.obj");
    FAIL() << "inside-out mesh accepted";
  } catch (const codex::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("box.obj: mesh is inside out"), std::string::npos) << m;
    EXPECT_NE(m.find("reverse every face"), std::string::npos) << m;
  }
}

}  // namespace
