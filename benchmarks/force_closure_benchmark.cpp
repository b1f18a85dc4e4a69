// Force-closure metrics: min-weight l* (with and without gradients) against Ferrari–Canny on the
// same fixed set of random force-closure grasps on spheres, boxes and cylinders.
#include <codex/grasp/batch.hpp>
#include <codex/grasp/min_weight.hpp>
#ifdef CODEX_HAS_QHULL
#include <codex/grasp/ferrari_canny.hpp>
#endif

#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <random>

#include "../tests/support/surface_grasps.hpp"

namespace {

using codex::testing::Shape;

// 60 grasps per (nc, ns): 20 on each shape, in force closure, fixed seed.
const std::vector<std::vector<codex::Contact>>& grasp_set(int nc, int ns) {
  static std::map<std::pair<int, int>, std::vector<std::vector<codex::Contact>>> cache;
  auto& set = cache[{nc, ns}];
  if (set.empty()) {
    std::mt19937_64 gen(1000 + 10 * nc + ns);
    for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder}) {
      auto part =
          codex::testing::random_force_closure_grasps(shape, nc, {0.5, ns, 1.0}, 20, gen, 0.01);
      set.insert(set.end(), part.begin(), part.end());
    }
  }
  return set;
}

void BM_MinWeight(benchmark::State& state) {
  const int nc = static_cast<int>(state.range(0)), ns = static_cast<int>(state.range(1));
  const auto& grasps = grasp_set(nc, ns);
  codex::MinWeightMetric metric({0.5, ns, 1.0});
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(metric.evaluate(grasps[k]).l_star);
    k = (k + 1) % grasps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_MinWeightWithGradient(benchmark::State& state) {
  const int nc = static_cast<int>(state.range(0)), ns = static_cast<int>(state.range(1));
  const auto& grasps = grasp_set(nc, ns);
  codex::MinWeightMetric metric({0.5, ns, 1.0});
  std::vector<codex::ContactGradient> grad(nc);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(metric.evaluate_with_gradient(grasps[k], grad).l_star);
    benchmark::DoNotOptimize(grad.data());
    k = (k + 1) % grasps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

#ifdef CODEX_HAS_QHULL
void BM_FerrariCanny(benchmark::State& state) {
  const int nc = static_cast<int>(state.range(0)), ns = static_cast<int>(state.range(1));
  const auto& grasps = grasp_set(nc, ns);
  const codex::FrictionModel model{0.5, ns, 1.0};
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(codex::ferrari_canny_epsilon(grasps[k], model).epsilon);
    k = (k + 1) % grasps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// qhull's own time for the same hulls: qh_new_qhull on the wrenches already laid out as qhull's
// coordinates, with the options ferrari_canny_epsilon passes, and the facet scan; none of codex's
// wrapper (validation, wrench matrix, copies, result). The difference to BM_FerrariCanny is all
// the wrapper costs.
void BM_QhullHullOnly(benchmark::State& state) {
  const int nc = static_cast<int>(state.range(0)), ns = static_cast<int>(state.range(1));
  const auto& grasps = grasp_set(nc, ns);
  std::vector<std::vector<coordT>> points;
  for (const auto& g : grasps) {
    const codex::WrenchMatrix W = codex::primitive_wrench_matrix(g, {0.5, ns, 1.0});
    points.emplace_back(W.data(), W.data() + W.size());
  }
  FILE* err = std::fopen("/dev/null", "w");
  std::vector<coordT> work(points.front().size());
  std::size_t k = 0;
  qhT qh;
  for (auto _ : state) {
    std::copy(points[k].begin(), points[k].end(), work.begin());  // qhull may scale its input
    qh_zero(&qh, err);
    char command[sizeof(codex::kFerrariCannyQhullOptions)];
    std::memcpy(command, codex::kFerrariCannyQhullOptions, sizeof(command));
    double eps = 0.0;
    if (qh_new_qhull(&qh, 6, nc * ns, work.data(), False, command, nullptr, err) == 0)
      for (facetT* f = qh.facet_list; f && f->next; f = f->next)
        eps = std::min(eps, -static_cast<double>(f->offset));
    benchmark::DoNotOptimize(eps);
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
    k = (k + 1) % grasps.size();
  }
  std::fclose(err);
  state.SetItemsProcessed(state.iterations());
}
#endif

// Grasps per second through evaluate_min_weight_batch on `threads` threads (4/4 grasps).
void BM_MinWeightBatch(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const auto& base = grasp_set(4, 4);
  std::vector<std::vector<codex::Contact>> grasps;
  for (int r = 0; r < 200; ++r) grasps.insert(grasps.end(), base.begin(), base.end());
  std::vector<codex::MinWeightSolution> results;
  for (auto _ : state) {
    codex::evaluate_min_weight_batch(grasps, {0.5, 4, 1.0}, results, threads);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grasps.size()));
}

// The grasps the Python batch benchmark (python_batch_benchmark.py) streams: 60,000 force-closure
// grasps of 4 contacts at directions drawn from an isotropic Gaussian on a sphere of radius 5 cm,
// inward normals; the same distribution, drawn here, so that the bindings' throughput has a C++
// anchor on the same kind of input (not in cache, a new grasp every time).
const std::vector<std::vector<codex::Contact>>& sphere_stream() {
  static const auto set = [] {
    std::vector<std::vector<codex::Contact>> out;
    std::mt19937_64 gen(7);
    std::normal_distribution<double> normal;
    codex::MinWeightMetric metric({0.5, 4, 1.0});
    while (out.size() < 60000) {
      std::vector<codex::Contact> g(4);
      for (auto& c : g) {
        const codex::Vector3 d =
            codex::Vector3(normal(gen), normal(gen), normal(gen)).normalized();
        c.p_object = 0.05 * d;
        c.n_object = -d;
      }
      if (metric.evaluate(g).in_force_closure) out.push_back(std::move(g));
    }
    return out;
  }();
  return set;
}

void BM_MinWeightBatchSphereStream(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const auto& grasps = sphere_stream();
  std::vector<codex::MinWeightSolution> results;
  for (auto _ : state) {
    codex::evaluate_min_weight_batch(grasps, {0.5, 4, 1.0}, results, threads);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grasps.size()));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int nc : {3, 4, 5})
    for (int ns : {4, 8}) b->Args({nc, ns});
}

}  // namespace

BENCHMARK(BM_MinWeight)->Apply(sizes);
BENCHMARK(BM_MinWeightWithGradient)->Apply(sizes);
#ifdef CODEX_HAS_QHULL
BENCHMARK(BM_FerrariCanny)->Apply(sizes);
BENCHMARK(BM_QhullHullOnly)->Apply(sizes);
#endif
BENCHMARK(BM_MinWeightBatch)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_MinWeightBatchSphereStream)->Arg(1)->Arg(2)->UseRealTime();

BENCHMARK_MAIN();
