// Session 28, issue 22: session 27's paired harness (paired_restarts.cpp) with the polishing solve
// and evaluation counts, for the development runs on seeds 1-5 (polish_raw.txt.xz; analysis:
// analyse_polish.py). Needs instrumentation.patch applied to include/codex/synthesis/synthesizer.hpp
// (evaluation counters; POLALL=1 polishes infeasible ends too). Env for the fast setting:
// RESETS=n (first solve's resets), POLISH=n (SynthesisOptions::sqp_polish_evaluations),
// POLRES=n (sqp_polish_regularisation_resets; unset: -1, no limit, as in the p<N> and r0p<N>
// runs), SKIPNLOPT=1.
// The runs were made with a prototype of the option (the same code path) that also had XTOL (the
// first solve's xtol_rel only; the x5/x4 runs) and a Kraft-iteration polish (box and grid sphere
// on seed 4 only, not in the raw file); the library's option has neither. The prototype's polish
// default was no limit on resets, the library's is 1, so this harness sets -1 unless POLRES is set.
// Build at 2b1e82d (where use_fast_codex_sqp is the one-reset setting without a polish), with the
// patch: g++ -std=c++20 -O3 -DNDEBUG -isystem /usr/include/eigen3 -I include -I . this.cpp
//   -lnlopt -lfcl -lccd -lpthread
#include <cstdio>
#include <cstdlib>
#include <atomic>
// (Session 27's header follows.) Paired restarts: NLopt SLSQP and the fast setting (use_fast_codex_sqp) from the same initial guesses
// (same seed, same attempt index), one thread, 200 restarts; prints attempt, solver, l_bar per feasible.
// Session 27, issue 22. argv: object (box cylinder spray flashlight meshsphere gridsphere meshbox) seed.
// Env: RESETS=n overrides the fast setting's regularisation resets; SKIPNLOPT=1 runs only the fast one
// (both unset for paired_restarts_raw.txt). Objects as grasp_synthesis_benchmark builds them.
// Compile from the repository root: g++ -std=c++20 -O3 -DNDEBUG -isystem /usr/include/eigen3 -I include
//   -I . this.cpp -lnlopt -lfcl -lccd -lpthread
// Analysis: python3 analyse_paired.py <outputs> (paired_restarts_summary.txt).
#include <codex/synthesis/synthesizer.hpp>
#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>
#include "tests/support/tool_objects.hpp"
#include "tests/support/meshes.hpp"
using codex::Vector3;
template <typename O>
void run(const char* name, const O& o, Eigen::AlignedBox3d b, std::optional<codex::ActuationSpec> act, std::uint64_t seed,
         const codex::MeshSdf* exact = nullptr) {
  const codex::LeapHand hand;
  for (int fast = 0; fast < 2; ++fast) {
    codex::SynthesisOptions so;
    if (fast) { codex::use_fast_codex_sqp(so); if (const char* r = std::getenv("RESETS")) so.sqp_regularisation_resets = std::atoi(r); if (const char* p = std::getenv("POLISH")) so.sqp_polish_evaluations = std::atoi(p); so.sqp_polish_regularisation_resets = -1; if (const char* p = std::getenv("POLRES")) so.sqp_polish_regularisation_resets = std::atoi(p); codex::g_polish_evals = 0; codex::g_main_evals = 0; }
    if (!fast && std::getenv("SKIPNLOPT")) continue;
    so.num_threads = 1; so.candidates_wanted = 1000; so.max_attempts = 200; so.time_budget_s = 600;
    so.min_palm_separation_m = 0; so.seed = seed;
    codex::FunctionalGraspSynthesizer<O, codex::LeapHand, codex::MeshSdf> s(hand, o, b, act, so, exact);
    const auto r = s.run();
    std::printf("# %s seed %llu %s: feasible %d of %d, %.3f s\n", name, (unsigned long long)seed, fast ? "fast" : "nlopt",
                r.stats.feasible, r.stats.attempts, r.stats.total_time_s);
    if (fast) std::printf("# evals main %ld polish %ld infeasible %ld\n", codex::g_main_evals.load(), codex::g_polish_evals.load(), codex::g_infeasible_evals.load());
    for (const auto& c : r.candidates) std::printf("%s %llu %s %d %.6f\n", name, (unsigned long long)seed, fast ? "fast" : "nlopt", c.attempt, c.l_bar);
  }
}
int main(int argc, char** argv) {
  const std::string what = argv[1];
  const std::uint64_t seed = std::strtoull(argv[2], nullptr, 10);
  if (what == "box") { const codex::Box box(Vector3(0.03, 0.04, 0.06)); run("box", box, {-box.half_extents(), box.half_extents()}, std::nullopt, seed); }
  if (what == "sphere") run("sphere", codex::Sphere(0.045), {Vector3::Constant(-0.045), Vector3::Constant(0.045)}, std::nullopt, seed);
  if (what == "capsule") run("capsule", codex::Capsule(0.025, 0.05), {Vector3(-0.025, -0.025, -0.075), Vector3(0.025, 0.025, 0.075)}, std::nullopt, seed);
  if (what == "cylinder") run("cylinder", codex::Cylinder(0.03, 0.08), {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)}, std::nullopt, seed);
  if (what == "spray") {
    codex::ActuationSpec act{codex::testing::spray_bottle_p_act(), codex::testing::spray_bottle_d_act(), {codex::LeapFinger::kIndex}};
    run("spray", codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(), act, seed);
  }
  if (what == "flashlight") {
    codex::Composite torch;
    torch.add(codex::Cylinder(0.02, 0.09));
    torch.add(codex::Box(Vector3(0.004, 0.006, 0.008)), codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.022, 0, 0.04)));
    codex::ActuationSpec act{Vector3(0.026, 0, 0.04), Vector3(-1, 0, 0), {codex::LeapFinger::kThumb, codex::LeapFinger::kIndex}};
    run("flashlight", torch, {Vector3(-0.02, -0.02, -0.09), Vector3(0.026, 0.02, 0.09)}, act, seed);
  }
  if (what == "meshsphere") {
    static const auto mesh = codex::testing::uv_sphere(0.045, 24, 48);
    static const codex::MeshSdf sdf(mesh);
    run("meshsphere", sdf, mesh.bounds(), std::nullopt, seed);
  }
  if (what == "gridsphere") {  // the mesh sphere as MeshObject prepares it (> 1000 triangles: a 3 mm GridSdf, exact check)
    codex::MeshObjectOptions mo;
    mo.threads = 1;
    static const codex::MeshObject object(codex::testing::uv_sphere(0.045, 24, 48), "uv sphere", mo);
    if (!object.grid()) return 1;
    run("gridsphere", *object.grid(), object.bounds(), std::nullopt, seed, &object.exact());
  }
  if (what == "meshbox") {
    static const auto mesh = codex::testing::box_mesh(Vector3(0.025, 0.05, 0.07), 4);
    static const codex::MeshSdf sdf(mesh);
    codex::ActuationSpec act{Vector3(0.025, 0, 0.03), Vector3(-1, 0, 0), {codex::LeapFinger::kIndex, codex::LeapFinger::kMiddle}};
    run("meshbox", sdf, mesh.bounds(), act, seed);
  }
}
