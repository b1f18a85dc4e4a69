// Harness: codex SQP synthesis on one object, N restarts, one thread; prints feasible count,
// time, evaluations. argv: object (sphere|box|cylinder|spray|flashlight) N memory
#include <codex/synthesis/synthesizer.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>
#include "tests/support/tool_objects.hpp"
using codex::Vector3;
template <typename O>
void run(const O& o, Eigen::AlignedBox3d b, std::optional<codex::ActuationSpec> act, int n, int mem) {
  const codex::LeapHand hand;
  codex::SynthesisOptions so;
  so.solver = codex::SynthesisSolver::kCodexSqp;
  so.sqp_nonmonotone_memory = mem;
  so.num_threads = 1;
  so.candidates_wanted = 100000;
  so.max_attempts = n;
  so.time_budget_s = 1e6;
  so.solve_time_limit_s = 1e6;
  so.min_palm_separation_m = 0;
  codex::FunctionalGraspSynthesizer<O> s(hand, o, b, act, so);
  const auto r = s.run();
  double lsum = 0;
  for (auto& c : r.candidates) lsum += c.l_bar;
  std::printf("feasible %d of %d, %.1f ms per feasible, l_bar sum %.6f\n", r.stats.feasible,
              r.stats.attempts, 1e3 * r.stats.total_time_s / std::max(1, r.stats.feasible), lsum);
}
int main(int argc, char** argv) {
  const std::string what = argv[1];
  const int n = std::atoi(argv[2]), mem = std::atoi(argv[3]);
  if (what == "sphere") run(codex::Sphere(0.045), {Vector3::Constant(-0.045), Vector3::Constant(0.045)}, std::nullopt, n, mem);
  if (what == "box") { const codex::Box box(Vector3(0.03, 0.04, 0.06)); run(box, {-box.half_extents(), box.half_extents()}, std::nullopt, n, mem); }
  if (what == "cylinder") run(codex::Cylinder(0.03, 0.08), {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)}, std::nullopt, n, mem);
  if (what == "spray") {
    codex::ActuationSpec act{codex::testing::spray_bottle_p_act(), codex::testing::spray_bottle_d_act(), {codex::LeapFinger::kIndex}};
    run(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(), act, n, mem);
  }
  if (what == "flashlight") {
    codex::Composite torch;
    torch.add(codex::Cylinder(0.02, 0.09));
    torch.add(codex::Box(Vector3(0.004, 0.006, 0.008)), codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.022, 0, 0.04)));
    codex::ActuationSpec act{Vector3(0.026, 0, 0.04), Vector3(-1, 0, 0), {codex::LeapFinger::kThumb, codex::LeapFinger::kIndex}};
    run(torch, {Vector3(-0.02, -0.02, -0.09), Vector3(0.026, 0.02, 0.09)}, act, n, mem);
  }
}
