// Kinematics and geometry: LEAP hand FK with all four fingertip Jacobians, point SDF queries on
// analytic shapes and on a ~10k-triangle mesh (exact BVH and grid), and a hand-vs-object collision
// check through FCL.
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/so3_sampling.hpp>
#include <codex/kinematics/hand_collision.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <benchmark/benchmark.h>

#include <random>

#include "../tests/support/meshes.hpp"

namespace {

std::vector<Eigen::VectorXd> hand_configurations(const codex::LeapHand& hand) {
  std::mt19937_64 gen(1);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 64; ++k) qs.push_back(hand.tree().random_configuration(gen));
  return qs;
}

void BM_LeapFkAndFingertipJacobians(benchmark::State& state) {
  const codex::LeapHand hand;
  const auto qs = hand_configurations(hand);
  auto s = hand.tree().make_state();
  codex::KinematicTree::Jacobian J(6, 22);
  const codex::Pose palm =
      codex::make_pose<double>(codex::Matrix3::Identity(), codex::Vector3(0.1, 0.2, 0.3));
  const std::array<codex::LeapFinger, 4> fingers = {
      codex::LeapFinger::kIndex, codex::LeapFinger::kMiddle, codex::LeapFinger::kRing,
      codex::LeapFinger::kThumb};
  std::size_t k = 0;
  for (auto _ : state) {
    hand.tree().forward_kinematics(qs[k], palm, s);
    for (auto f : fingers) {
      hand.tree().floating_point_jacobian(s, hand.fingertip_link(f),
                                          codex::LeapHand::fingertip_point(f), J);
      benchmark::DoNotOptimize(J.data());
    }
    k = (k + 1) % qs.size();
  }
}

std::vector<codex::Vector3> query_points() {
  std::mt19937_64 gen(2);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  std::vector<codex::Vector3> ps;
  for (int k = 0; k < 1024; ++k) ps.emplace_back(u(gen), u(gen), u(gen));
  return ps;
}

template <typename Field>
void run_sdf(benchmark::State& state, const Field& field) {
  const auto ps = query_points();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.distance(ps[k]));
    benchmark::DoNotOptimize(field.gradient(ps[k]));
    k = (k + 1) & 1023;
  }
}

void BM_SdfSphere(benchmark::State& s) { run_sdf(s, codex::Sphere(0.05)); }
void BM_SdfBox(benchmark::State& s) { run_sdf(s, codex::Box(codex::Vector3(0.05, 0.03, 0.02))); }
void BM_SdfCylinder(benchmark::State& s) { run_sdf(s, codex::Cylinder(0.03, 0.06)); }

const codex::MeshSdf& sphere_mesh_10k() {
  static const codex::MeshSdf mesh(codex::testing::uv_sphere(0.05, 51, 100));  // 10,000 triangles
  return mesh;
}
void BM_SdfMeshExact10k(benchmark::State& s) { run_sdf(s, sphere_mesh_10k()); }
// The same sphere signed by the generalized winding number (what an open mesh gets), and the
// hierarchical winding number alone (Barill et al. 2018, second-order far field, beta = 2).
void BM_SdfMeshWinding10k(benchmark::State& s) {
  static const codex::MeshSdf mesh(codex::testing::uv_sphere(0.05, 51, 100), "sphere",
                                   codex::MeshSign::kWindingNumber);
  run_sdf(s, mesh);
}
void BM_MeshWindingNumber10k(benchmark::State& state) {
  static const codex::MeshSdf mesh(codex::testing::uv_sphere(0.05, 51, 100), "sphere",
                                   codex::MeshSign::kWindingNumber);
  const auto ps = query_points();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mesh.winding_number(ps[k]));
    k = (k + 1) & 1023;
  }
}
void BM_SdfMeshGrid10k(benchmark::State& s) {
  static const codex::GridSdf grid(sphere_mesh_10k(), sphere_mesh_10k().mesh().bounds(), 0.002,
                                   0.04);
  run_sdf(s, grid);
}

// All 19 hand capsules against a 10k-triangle object mesh, hand posed near the object.
void BM_HandObjectCollisionCheck(benchmark::State& state) {
  const codex::LeapHand hand;
  const codex::HandCollisionModel model(hand);
  const auto object = codex::make_collision_geometry(codex::testing::uv_sphere(0.05, 51, 100));
  const auto qs = hand_configurations(hand);
  auto s = hand.tree().make_state();
  const codex::Pose palm =
      codex::make_pose<double>(codex::Matrix3::Identity(), codex::Vector3(0.05, 0.03, 0.12));
  std::vector<codex::DistanceQuery> d;
  std::size_t k = 0;
  for (auto _ : state) {
    hand.tree().forward_kinematics(qs[k], palm, s);
    model.distances(s, *object, codex::Pose::Identity(), d);
    benchmark::DoNotOptimize(d.data());
    k = (k + 1) % qs.size();
  }
}

// The same check against the mesh's grid SDF, 5 samples per capsule axis.
void BM_HandObjectSdfCheck(benchmark::State& state) {
  const codex::LeapHand hand;
  const codex::HandCollisionModel model(hand);
  static const codex::GridSdf grid(sphere_mesh_10k(), sphere_mesh_10k().mesh().bounds(), 0.002,
                                   0.04);
  const auto qs = hand_configurations(hand);
  auto s = hand.tree().make_state();
  const codex::Pose palm =
      codex::make_pose<double>(codex::Matrix3::Identity(), codex::Vector3(0.05, 0.03, 0.12));
  std::vector<double> d;
  std::size_t k = 0;
  for (auto _ : state) {
    hand.tree().forward_kinematics(qs[k], palm, s);
    model.sdf_distances(s, grid, codex::Pose::Identity(), 5, d);
    benchmark::DoNotOptimize(d.data());
    k = (k + 1) % qs.size();
  }
}

}  // namespace

BENCHMARK(BM_LeapFkAndFingertipJacobians);
BENCHMARK(BM_HandObjectSdfCheck);
BENCHMARK(BM_SdfSphere);
BENCHMARK(BM_SdfBox);
BENCHMARK(BM_SdfCylinder);
BENCHMARK(BM_SdfMeshExact10k);
BENCHMARK(BM_SdfMeshWinding10k);
BENCHMARK(BM_MeshWindingNumber10k);
BENCHMARK(BM_SdfMeshGrid10k);
BENCHMARK(BM_HandObjectCollisionCheck)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
