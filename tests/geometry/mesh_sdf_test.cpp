#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

#include <numbers>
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

// Asked for the pseudonormal sign, a mesh that does not allow it is refused with the first bad
// edge named; by default the same mesh gets the winding-number sign instead, and says so.
TEST(MeshSdf, PseudonormalSignRefusesOpenOrInconsistentMeshes) {
  using codex::MeshSign;
  auto open = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  open.triangles.pop_back();
  try {
    codex::MeshSdf sdf(open, "open.obj", MeshSign::kPseudonormal);
    FAIL() << "open mesh accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("open.obj: mesh is not closed"), std::string::npos)
        << e.what();
  }
  const codex::MeshSdf automatic(open, "open.obj");
  EXPECT_EQ(automatic.info().sign_method, MeshSign::kWindingNumber);
  EXPECT_FALSE(automatic.info().closed_and_consistent);
  EXPECT_NE(automatic.info().why_not_pseudonormal.find("open.obj: mesh is not closed"),
            std::string::npos);
  auto flipped = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  std::swap(flipped.triangles[0](1), flipped.triangles[0](2));
  EXPECT_THROW(codex::MeshSdf(flipped, "f", MeshSign::kPseudonormal), codex::Error);
  auto degenerate = codex::testing::box_mesh(Vector3(1, 1, 1), 1);
  degenerate.vertices.push_back(Vector3(5, 5, 5));
  degenerate.triangles.emplace_back(8, 8, 8);
  for (MeshSign sign : {MeshSign::kAuto, MeshSign::kPseudonormal, MeshSign::kWindingNumber}) {
    try {
      codex::MeshSdf sdf(degenerate, "d.obj", sign);
      FAIL() << "degenerate triangle accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("d.obj: triangle 12 has zero area"), std::string::npos)
          << e.what();
    }
  }
}

// A closed mesh with every face reversed is consistent but inside out: refused with the fix named
// when the pseudonormal sign is asked for; by default its faces are turned round (and info() says
// so), and the field is the same as the right way round's.
TEST(MeshSdf, InsideOutMeshesAreRefusedOrTurnedRound) {
  auto mesh = codex::testing::box_mesh(Vector3(0.02, 0.03, 0.04), 2);
  for (auto& v : mesh.vertices) v += Vector3(0.5, -0.2, 0.1);
  const codex::MeshSdf right(mesh, "box.obj");
  EXPECT_FALSE(right.info().reversed);
  EXPECT_LT(right.distance(Vector3(0.5, -0.2, 0.1)), 0);  // the centre is inside
  auto inside_out = mesh;
  for (auto& t : inside_out.triangles) std::swap(t(1), t(2));
  try {
    codex::MeshSdf sdf(inside_out, "box.obj", codex::MeshSign::kPseudonormal);
    FAIL() << "inside-out mesh accepted";
  } catch (const codex::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("box.obj: mesh is inside out"), std::string::npos) << m;
    EXPECT_NE(m.find("reverse every face"), std::string::npos) << m;
  }
  const codex::MeshSdf turned(inside_out, "box.obj");
  EXPECT_TRUE(turned.info().reversed);
  EXPECT_EQ(turned.info().sign_method, codex::MeshSign::kPseudonormal);
  const codex::MeshSdf winding(inside_out, "box.obj", codex::MeshSign::kWindingNumber);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  for (int i = 0; i < 300; ++i) {
    const Vector3 p = Vector3(0.5, -0.2, 0.1) + Vector3(u(gen), u(gen), u(gen));
    EXPECT_DOUBLE_EQ(turned.distance(p), right.distance(p));
    EXPECT_DOUBLE_EQ(winding.distance(p), right.distance(p));  // |w| ignores the winding's sign
  }
}

// The hierarchical winding number agrees with the exact sum of solid angles, on a closed sphere
// (where it is 1 inside and 0 outside) and on an open cup (fractional near the opening).
TEST(MeshSdf, HierarchicalWindingNumberMatchesTheExactSum) {
  using codex::MeshSign;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const codex::MeshSdf sphere(codex::testing::uv_sphere(0.05, 30, 60), "sphere",
                              MeshSign::kWindingNumber);
  const codex::MeshSdf cup(codex::testing::open_cup(0.03, 0.08, 48, 16), "cup");
  ASSERT_EQ(cup.info().sign_method, MeshSign::kWindingNumber);
  double worst = 0;
  for (int i = 0; i < 500; ++i) {
    const Vector3 p = 0.1 * Vector3(u(gen), u(gen), u(gen));
    const double exact = sphere.winding_number_exact(p);
    // (The facets lie between 0.04993 and 0.05 from the centre.)
    if (p.norm() < 0.0499 || p.norm() > 0.0501) {
      EXPECT_NEAR(exact, p.norm() < 0.05 ? 1.0 : 0.0, 1e-9) << p.transpose();
    }
    worst = std::max(worst, std::abs(sphere.winding_number(p) - exact));
    const Vector3 q = Vector3(0, 0, 0.04) + 0.1 * Vector3(u(gen), u(gen), u(gen));
    worst = std::max(worst, std::abs(cup.winding_number(q) - cup.winding_number_exact(q)));
  }
  std::printf("hierarchical winding number: worst error %.2e over 1000 points\n", worst);
  EXPECT_LT(worst, 5e-3);
}

// Analytic distances for an open cup (radius 3 cm, height 8 cm, no lid): inside near the bottom
// the winding number is about 0.94 and the point is inside at the distance to the bottom; beside
// the wall, below the bottom and above the opening (distance to the rim) it is outside.
TEST(MeshSdf, OpenCupIsSignedByItsWindingNumber) {
  const int segments = 96;
  const codex::MeshSdf cup(codex::testing::open_cup(0.03, 0.08, segments, 16), "cup");
  const double chord = 0.03 * std::cos(std::numbers::pi / segments);  // the wall's nearest facet
  EXPECT_NEAR(cup.distance(Vector3(0, 0, 0.024)), -0.024, 1e-12);
  EXPECT_NEAR(cup.distance(Vector3(0.01, 0, 0.05)), -(chord - 0.01), 1e-4);
  EXPECT_NEAR(cup.distance(Vector3(0.05, 0, 0.04)), 0.02, 1e-4);
  EXPECT_NEAR(cup.distance(Vector3(0, 0, -0.01)), 0.01, 1e-12);
  EXPECT_NEAR(cup.distance(Vector3(0, 0, 0.12)), 0.05, 1e-4);
  EXPECT_NEAR(cup.distance(Vector3(0.02, 0, 0.1)), std::hypot(0.01, 0.02), 1e-4);
  // The gradient points out through the wall from either side.
  EXPECT_GT(cup.gradient(Vector3(0.05, 0, 0.04)).x(), 0.99);
  EXPECT_GT(cup.gradient(Vector3(0.01, 0, 0.05)).x(), 0.99);
}

// A UV sphere whose seam and poles are duplicated, as textured exports are, is open as indexed:
// the winding number signs it, and it gives the same field as the welded, closed sphere signed by
// pseudonormals; both are within the tessellation's error of the analytic sphere.
TEST(MeshSdf, SeamDuplicatedSphereMatchesItsWeldedTwin) {
  const auto seamed = codex::testing::seamed_uv_sphere(0.05, 30, 60);
  const codex::MeshSdf raw(seamed, "seamed");
  EXPECT_EQ(raw.info().sign_method, codex::MeshSign::kWindingNumber);
  // The same surface welded: the seam column and the pole copies become one vertex each.
  auto welded = seamed;
  std::vector<int> remap(welded.vertices.size());
  std::vector<Vector3> unique;
  for (std::size_t v = 0; v < welded.vertices.size(); ++v) {
    int found = -1;
    for (std::size_t k = 0; k < unique.size() && found < 0; ++k)
      if ((unique[k] - welded.vertices[v]).norm() < 1e-12) found = static_cast<int>(k);
    if (found < 0) {
      found = static_cast<int>(unique.size());
      unique.push_back(welded.vertices[v]);
    }
    remap[v] = found;
  }
  welded.vertices = unique;
  for (auto& t : welded.triangles)
    for (int k = 0; k < 3; ++k) t(k) = remap[static_cast<std::size_t>(t(k))];
  const codex::MeshSdf closed(welded, "welded");
  ASSERT_EQ(closed.info().sign_method, codex::MeshSign::kPseudonormal);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  for (int i = 0; i < 400; ++i) {
    const Vector3 p(u(gen), u(gen), u(gen));
    EXPECT_NEAR(raw.distance(p), closed.distance(p), 1e-12) << p.transpose();
    EXPECT_NEAR(raw.distance(p), p.norm() - 0.05, 2e-3) << p.transpose();
  }
}

// A sphere with a hole (three triangles near the north pole removed) keeps its inside: the
// centre and points near the hole inside, points beside it outside.
TEST(MeshSdf, MeshWithAHoleKeepsItsInside) {
  auto mesh = codex::testing::uv_sphere(0.05, 30, 60);
  mesh.triangles.erase(mesh.triangles.begin() + 61, mesh.triangles.begin() + 64);
  const codex::MeshSdf sdf(mesh, "holed");
  EXPECT_EQ(sdf.info().sign_method, codex::MeshSign::kWindingNumber);
  EXPECT_NEAR(sdf.distance(Vector3::Zero()), -0.05, 2e-3);
  EXPECT_LT(sdf.distance(Vector3(0, 0, 0.04)), 0);
  EXPECT_GT(sdf.distance(Vector3(0, 0, 0.06)), 0);
  EXPECT_NEAR(sdf.distance(Vector3(0.07, 0, 0)), 0.02, 1e-3);
}

// Two closed boxes that overlap, as one mesh of two components: inside either box is inside. The
// pseudonormal sign (asked for explicitly) is wrong in A near B's face that lies inside A; the
// winding number, which the default picks for several components, is right everywhere. Outside
// the union the magnitude is the distance to the union.
TEST(MeshSdf, OverlappingClosedBoxesAreInsideWhereEitherIs) {
  const Vector3 h(0.03, 0.03, 0.03);
  auto a = codex::testing::box_mesh(h, 2), b = codex::testing::box_mesh(h, 2);
  const Vector3 shift(0.04, 0, 0);  // B spans x in [0.01, 0.07]; A spans [-0.03, 0.03]
  codex::TriangleMesh both = a;
  const int base = static_cast<int>(both.vertices.size());
  for (const auto& v : b.vertices) both.vertices.push_back(v + shift);
  for (const auto& t : b.triangles) both.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  const codex::MeshSdf sdf(both, "two boxes");
  EXPECT_EQ(sdf.info().sign_method, codex::MeshSign::kWindingNumber);
  EXPECT_EQ(sdf.info().components, 2);
  const codex::Box box_a(h), box_b(h);
  const auto union_distance = [&](const Vector3& p) {
    return std::min(box_a.distance(p), box_b.distance(p - shift));
  };
  // In A only, nearest to B's face x = 0.01 which lies inside A.
  const Vector3 in_a(0.005, 0, 0);
  EXPECT_LT(sdf.distance(in_a), 0);
  const codex::MeshSdf pseudo(both, "two boxes", codex::MeshSign::kPseudonormal);
  EXPECT_GT(pseudo.distance(in_a), 0) << "the pseudonormal sign should fail here";
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> ux(-0.06, 0.1), u(-0.06, 0.06);
  int outside = 0;
  for (int i = 0; i < 600; ++i) {
    const Vector3 p(ux(gen), u(gen), u(gen));
    const double expected = union_distance(p), got = sdf.distance(p);
    if (std::abs(expected) < 1e-6) continue;
    EXPECT_EQ(got < 0, expected < 0) << p.transpose();
    if (expected > 0) {
      EXPECT_NEAR(got, expected, 1e-12) << p.transpose();
      ++outside;
    } else {
      // Inside, the nearest surface may be a face inside the other box: never farther than the
      // union's boundary.
      EXPECT_GE(got, expected - 1e-12) << p.transpose();
    }
  }
  EXPECT_GT(outside, 300);
}

// The grid sampled on two threads is the grid sampled on one.
TEST(GridSdf, ThreadsDoNotChangeTheSamples) {
  const codex::MeshSdf cup(codex::testing::open_cup(0.03, 0.08, 32, 8), "cup");
  const Eigen::AlignedBox3d bounds = cup.mesh().bounds();
  const codex::GridSdf one(cup, bounds, 0.005, 0.01, 1), two(cup, bounds, 0.005, 0.01, 2);
  std::mt19937_64 gen(2);
  std::uniform_real_distribution<double> u(-0.05, 0.1);
  for (int i = 0; i < 200; ++i) {
    const Vector3 p(u(gen), u(gen), u(gen));
    EXPECT_EQ(one.distance(p), two.distance(p));
  }
  EXPECT_THROW(codex::GridSdf(cup, bounds, 0.005, 0.01, -1), codex::Error);
}

}  // namespace
