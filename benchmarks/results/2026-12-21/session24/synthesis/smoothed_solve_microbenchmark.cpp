// Session 24 (issue 22): the smoothed l* solve on 200 random force-closure grasps of argv[1]
// contacts on a sphere (4 edges: m = 4 x contacts columns), argv[2] passes over them, from
// MinWeightMetric (the LP, then Newton's method from its bound multipliers, kappa = 3e-3).
// Prints Newton steps per call and the wall clock per call (LP included). Instruction counts:
// valgrind --tool=callgrind ./a.out 4 10, then callgrind_annotate --inclusive=yes.
// compile: g++ -std=c++20 -O3 -DNDEBUG -g -isystem /usr/include/eigen3 -I include this.cpp
#include <codex/grasp/min_weight.hpp>
#include <chrono>
#include <cstdio>
#include <random>
int main(int argc, char** argv) {
  int nc = argc > 1 ? std::atoi(argv[1]) : 4;
  std::mt19937_64 gen(3);
  std::normal_distribution<double> N;
  codex::FrictionModel model;
  codex::MinWeightMetric metric(model);
  std::vector<std::vector<codex::Contact>> grasps;
  while (grasps.size() < 200) {
    std::vector<codex::Contact> cs;
    for (int i = 0; i < nc; ++i) {
      codex::Vector3 p(N(gen), N(gen), N(gen)); p = 0.04 * p.normalized();
      codex::Contact c; c.p_object = p; c.n_object = -p.normalized(); cs.push_back(c);
    }
    if (metric.evaluate(cs).l_star > 0) grasps.push_back(cs);
  }
  std::vector<codex::ContactGradient> g;
  long its = 0, calls = 0; double sum = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int rep = 0; rep < (argc > 2 ? std::atoi(argv[2]) : 50); ++rep)
    for (auto& cs : grasps) {
      metric.evaluate(cs);
      const auto& s = metric.smoothed_of_last_evaluation(3e-3, cs, g);
      its += s.iterations; ++calls; sum += s.value;
    }
  auto t1 = std::chrono::steady_clock::now();
  std::printf("m=%d calls %ld its/call %.2f  %.2f us per call (LP included)  sum %.12f\n", nc * 4, calls, double(its) / calls,
              1e6 * std::chrono::duration<double>(t1 - t0).count() / calls, sum);
}
