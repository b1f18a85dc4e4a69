// Session 29: session 25's seeded harness with POLISH=n, SOLVER=nlopt and a hash of the candidates (see callgrind_seed1.txt).
// Session 25: session 23's callgrind harness with SEED=n (SynthesisOptions::seed) and the total time printed.
// Harness: codex SQP synthesis on one object, N restarts, one thread. argv: object N regularise resets
// (compile: g++ -std=c++20 -O3 -DNDEBUG -g -isystem /usr/include/eigen3 -I include -I . this.cpp -lnlopt -lfcl -lccd -lpthread;
// run under valgrind --tool=callgrind; MAXEV=n overrides SynthesisOptions::max_evaluations)
#include <codex/synthesis/synthesizer.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <cstring>
#include <cstdint>
#include "tests/support/tool_objects.hpp"
using codex::Vector3;
template <typename O>
void run(const O& o, Eigen::AlignedBox3d b, std::optional<codex::ActuationSpec> act, int n, int reg, int resets) {
  const codex::LeapHand hand;
  codex::SynthesisOptions so;
  so.solver = codex::SynthesisSolver::kCodexSqp;
  if (const char* sv = std::getenv("SOLVER"); sv && std::string(sv) == "nlopt") so.solver = codex::SynthesisSolver::kNloptSlsqp;
  so.sqp_step_regularisation = reg;
  so.sqp_regularisation_resets = resets;
  if (const char* pe = std::getenv("POLISH")) so.sqp_polish_evaluations = std::atoi(pe);
  if (const char* me = std::getenv("MAXEV")) so.max_evaluations = std::atoi(me);
  if (const char* sm = std::getenv("SMOOTH")) so.problem.l_star_smoothing = std::atof(sm);
  so.num_threads = 1;
  so.candidates_wanted = 100000;
  so.max_attempts = n;
  so.time_budget_s = 1e6;
  so.solve_time_limit_s = 1e6;
  so.min_palm_separation_m = 0;
  if (const char* sd = std::getenv("SEED")) so.seed = std::strtoull(sd, nullptr, 10);
  codex::FunctionalGraspSynthesizer<O> s(hand, o, b, act, so);
  const auto r = s.run();
  std::vector<double> lb;
  double lsum = 0;
  for (auto& c : r.candidates) { lb.push_back(c.l_bar); lsum += c.l_bar; }
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&](double v) { std::uint64_t b; std::memcpy(&b, &v, 8); hash = (hash ^ b) * 1099511628211ull; };
  for (auto& c : r.candidates) { mix(c.l_star); for (int i = 0; i < c.q.size(); ++i) mix(c.q(i)); mix(c.T_object_palm.translation().x()); mix(c.T_object_palm.translation().z()); }
  std::printf("hash %016llx\n", (unsigned long long)hash);
  std::sort(lb.begin(), lb.end());
  std::printf("feasible %d of %d, %.3f s total, %.1f ms per feasible, l_bar p10 %.3f median %.3f mean %.3f\n", r.stats.feasible,
              r.stats.attempts, r.stats.total_time_s, 1e3 * r.stats.total_time_s / std::max(1, r.stats.feasible),
              lb.empty() ? 0 : lb[lb.size() / 10], lb.empty() ? 0 : lb[lb.size() / 2], lb.empty() ? 0 : lsum / lb.size());
}
int main(int argc, char** argv) {
  const std::string what = argv[1];
  const int n = std::atoi(argv[2]), reg = std::atoi(argv[3]), res = std::atoi(argv[4]);
  if (what == "sphere") run(codex::Sphere(0.045), {Vector3::Constant(-0.045), Vector3::Constant(0.045)}, std::nullopt, n, reg, res);
  if (what == "box") { const codex::Box box(Vector3(0.03, 0.04, 0.06)); run(box, {-box.half_extents(), box.half_extents()}, std::nullopt, n, reg, res); }
  if (what == "cylinder") run(codex::Cylinder(0.03, 0.08), {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)}, std::nullopt, n, reg, res);
  if (what == "spray") {
    codex::ActuationSpec act{codex::testing::spray_bottle_p_act(), codex::testing::spray_bottle_d_act(), {codex::LeapFinger::kIndex}};
    run(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(), act, n, reg, res);
  }
  if (what == "flashlight") {
    codex::Composite torch;
    torch.add(codex::Cylinder(0.02, 0.09));
    torch.add(codex::Box(Vector3(0.004, 0.006, 0.008)), codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.022, 0, 0.04)));
    codex::ActuationSpec act{Vector3(0.026, 0, 0.04), Vector3(-1, 0, 0), {codex::LeapFinger::kThumb, codex::LeapFinger::kIndex}};
    run(torch, {Vector3(-0.02, -0.02, -0.09), Vector3(0.026, 0.02, 0.09)}, act, n, reg, res);
  }
}
