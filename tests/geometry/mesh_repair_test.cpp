// repair_mesh: welding seams, dropping degenerate and duplicate faces, consistent outward winding,
// and an honest report of what is left open.
#include <codex/geometry/mesh_repair.hpp>
#include <codex/geometry/mesh_sdf.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::MeshRepairReport;
using codex::TriangleMesh;
using codex::Vector3;

// A box of half extents h written as a textured exporter writes it: every face has its own four
// vertices (24 in all, each corner three times), counter-clockwise from outside.
TriangleMesh seamed_box(const Vector3& h) {
  TriangleMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = static_cast<int>(m.vertices.size());
      for (auto [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        Vector3 p;
        p(axis) = sign * h(axis);
        p(u) = a * h(u);
        p(v) = b * h(v);
        m.vertices.push_back(p);
      }
      // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
      if (sign > 0) {
        m.triangles.emplace_back(base, base + 1, base + 2);
        m.triangles.emplace_back(base, base + 2, base + 3);
      } else {
        m.triangles.emplace_back(base, base + 2, base + 1);
        m.triangles.emplace_back(base, base + 3, base + 2);
      }
    }
  return m;
}

double box_distance(const Vector3& p, const Vector3& h) {
  const Vector3 q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

void expect_box_sdf(const TriangleMesh& m, const Vector3& h) {
  const codex::MeshSdf sdf(m, "repaired box");
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int k = 0; k < 200; ++k) {
    const Vector3 p(u(gen) * h.x(), u(gen) * h.y(), u(gen) * h.z());
    EXPECT_NEAR(sdf.distance(p), box_distance(p, h), 1e-12);
  }
}

const Vector3 kHalf(0.03, 0.02, 0.05);

TEST(MeshRepair, WeldsSeamDuplicatedVerticesIntoAClosedMesh) {
  TriangleMesh m = seamed_box(kHalf);
  // Open along every seam as given: no pseudonormal sign (the winding number would still sign it).
  EXPECT_THROW(codex::MeshSdf(m, "seamed", codex::MeshSign::kPseudonormal), codex::Error);
  const MeshRepairReport r = codex::repair_mesh(m);
  EXPECT_EQ(r.welded_vertices, 16);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.boundary_edges, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_TRUE(r.closed) << r.summary();
  expect_box_sdf(m, kHalf);
}

TEST(MeshRepair, WeldsWithinTheToleranceOnly) {
  TriangleMesh m = seamed_box(kHalf);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> jitter(-1e-9, 1e-9);
  for (auto& v : m.vertices) v += Vector3(jitter(gen), jitter(gen), jitter(gen));
  EXPECT_TRUE(codex::repair_mesh(m).closed);  // 1e-9 << 1e-6 of the diagonal
  TriangleMesh apart = seamed_box(kHalf);
  codex::MeshRepairOptions exact;
  exact.weld_tolerance_m = 0;
  apart.vertices[0] += Vector3(1e-4, 0, 0);
  const auto r = codex::repair_mesh(apart, exact);
  EXPECT_EQ(r.welded_vertices, 15);
  EXPECT_FALSE(r.closed);
  EXPECT_GT(r.boundary_edges, 0);
}

TEST(MeshRepair, FlipsInconsistentFacesAndTurnsAnInsideOutMeshOutward) {
  TriangleMesh m = seamed_box(kHalf);
  codex::repair_mesh(m);
  TriangleMesh mixed = m;
  for (int f : {1, 4, 7}) std::swap(mixed.triangles[f](1), mixed.triangles[f](2));
  auto r = codex::repair_mesh(mixed);
  EXPECT_EQ(r.flipped_faces, 3);
  EXPECT_TRUE(r.closed);
  expect_box_sdf(mixed, kHalf);
  TriangleMesh inside_out = m;
  for (auto& t : inside_out.triangles) std::swap(t(1), t(2));
  r = codex::repair_mesh(inside_out);
  EXPECT_EQ(r.flipped_faces, 12);
  EXPECT_TRUE(r.closed);
  expect_box_sdf(inside_out, kHalf);
}

TEST(MeshRepair, DropsDegenerateAndDuplicateFacesAndUnusedVertices) {
  TriangleMesh m = seamed_box(kHalf);
  const Eigen::Vector3i first = m.triangles[0], fourth = m.triangles[3];
  m.triangles.push_back(first);                                   // duplicate
  m.triangles.emplace_back(fourth(0), fourth(2), fourth(1));      // reversed duplicate
  m.triangles.emplace_back(0, 0, 1);                                   // repeated corner
  m.vertices.push_back(Vector3(0, 0, 0.5 * kHalf.z()));                // collinear sliver:
  m.vertices.push_back(Vector3(0, 0, 0.6 * kHalf.z()));
  m.vertices.push_back(Vector3(0, 0, 0.7 * kHalf.z()));
  const int n = static_cast<int>(m.vertices.size());
  m.triangles.emplace_back(n - 3, n - 2, n - 1);
  m.vertices.push_back(Vector3(1, 1, 1));  // used by nothing
  const auto r = codex::repair_mesh(m);
  EXPECT_EQ(r.duplicate_faces, 2);
  EXPECT_EQ(r.degenerate_faces, 2);
  EXPECT_EQ(r.unused_vertices, 4);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(r.closed) << r.summary();
  expect_box_sdf(m, kHalf);
}

TEST(MeshRepair, ReportsOpenAndNonManifoldMeshesWithoutRefusingThem) {
  TriangleMesh open = seamed_box(kHalf);
  open.triangles.resize(10);  // one face of the box removed: a hole with a 4-edge rim
  auto r = codex::repair_mesh(open);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.boundary_edges, 4);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_EQ(open.triangles.size(), 10u);
  TriangleMesh fin = seamed_box(kHalf);
  codex::repair_mesh(fin);
  fin.vertices.push_back(Vector3(0, 0, 2 * kHalf.z()));  // a fin on an existing edge
  const auto e = fin.triangles[0];
  fin.triangles.emplace_back(e(0), e(1), static_cast<int>(fin.vertices.size()) - 1);
  r = codex::repair_mesh(fin);
  EXPECT_EQ(r.non_manifold_edges, 1);
  EXPECT_FALSE(r.closed);
}

TEST(MeshRepair, TwoSeparateBoxesAreTwoClosedComponents) {
  TriangleMesh m = seamed_box(kHalf);
  TriangleMesh other = seamed_box(kHalf);
  const int base = static_cast<int>(m.vertices.size());
  for (auto v : other.vertices) m.vertices.push_back(v + Vector3(1, 0, 0));
  for (auto t : other.triangles) {
    std::swap(t(1), t(2));  // the second one inside out
    m.triangles.emplace_back(t(0) + base, t(1) + base, t(2) + base);
  }
  const auto r = codex::repair_mesh(m);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.flipped_faces, 12);
  EXPECT_TRUE(r.closed);
}

TEST(MeshRepair, BadIndicesAreRefusedByName) {
  TriangleMesh m = seamed_box(kHalf);
  m.triangles.emplace_back(0, 1, 99);
  EXPECT_THROW(
      {
        try {
          codex::repair_mesh(m);
        } catch (const codex::Error& e) {
          EXPECT_NE(std::string(e.what()).find("refers to vertex 99"), std::string::npos);
          throw;
        }
      },
      codex::Error);
}

}  // namespace
