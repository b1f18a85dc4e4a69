// Session 23 harness (issue 22): codex SQP synthesis restarts one by one on one object, with the
// instrumented copy of sqp.hpp in instrumented_sqp.diff (apply to 6f57ccd's include/codex/optim/
// sqp.hpp; the diff adds a per-solve trace and environment switches, not for committing).
// argv: object (sphere box cylinder spray flashlight) restarts regularise(0/1) resets(-1 = no limit)
// env: MAXEV=n max_evaluations; V=1 a line per restart; KINK=1 second differences of l* and of the
// near-active constraints at each candidate; KRAFT_AFTER=1 no sigma adaptation after the first
// reset; RESET_FEASIBLE=1 resets only at feasible points, =2 one reset at infeasible points and no
// limit at feasible ones; PROG=eps a reset at a feasible point only if the best objective fell by
// more than eps (relative) since the last one; GRADCHECK=1 (with KINK) the objective gradient against a
// central difference; SMOOTH=kappa the prototype smoothed objective of prototype_smoothing.diff.
// compile: g++ -std=c++20 -O3 -DNDEBUG -isystem /usr/include/eigen3 -I include -I . stats_harness.cpp
//          -lnlopt -lfcl -lccd -lpthread
#include <codex/synthesis/synthesizer.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <chrono>
#include "tests/support/tool_objects.hpp"
using codex::Vector3;
int g_pts = 0, g_obj_kink = 0, g_obj_smooth = 0, g_con_kink = 0, g_con_active = 0;
template <typename S, typename O>
void kink(S&, const O& o, std::optional<codex::ActuationSpec> act, const codex::SynthesisOptions& so, int i, const auto& c, const codex::LeapHand& hand) {
  using P = codex::FunctionalGraspProblem<O, codex::LeapHand>;
  const codex::LeapFinger f = act ? act->allowed_fingers[i % act->allowed_fingers.size()] : codex::LeapFinger(0);
  P p(hand, o, so.problem, act, f);
  std::array<double, P::kNumVariables> x;
  const Vector3 r = codex::so3_log(c.T_object_palm.linear());
  for (int k = 0; k < 3; ++k) { x[k] = c.T_object_palm.translation()(k); x[3 + k] = r(k); }
  for (int j = 0; j < P::kNumVariables - 6; ++j) x[6 + j] = c.q(j);
  p.set_contact_tangents(x.data());
  const int m = p.num_constraints();
  auto eval = [&](const std::array<double, P::kNumVariables>& y, std::vector<double>& cc) { cc.resize(m); p.constraints(y.data(), cc.data(), nullptr); return p.objective(y.data(), nullptr); };
  std::vector<double> c0, cp, cm;
  const double f0 = eval(x, c0);
  std::mt19937 gen(i);
  std::normal_distribution<double> nd;
  int ok = 0, kk = 0, ck = 0, ca = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::array<double, P::kNumVariables> e;
    double nn = 0; for (auto& v : e) { v = nd(gen); nn += v * v; }
    for (int k = 0; k < P::kNumVariables; ++k) e[k] *= (k < 3 ? 0.01 : 0.1) / std::sqrt(nn);
    double D[2]; std::vector<double> DC[2];
    for (int hi = 0; hi < 2; ++hi) {
      const double h = hi == 0 ? 1e-2 : 1e-3;
      auto xp = x, xm = x; for (int k = 0; k < P::kNumVariables; ++k) { xp[k] += h * e[k]; xm[k] -= h * e[k]; }
      D[hi] = eval(xp, cp) + eval(xm, cm) - 2 * f0;
      DC[hi].resize(m); for (int j = 0; j < m; ++j) DC[hi][j] = cp[j] + cm[j] - 2 * c0[j];
    }
    if (std::abs(D[0]) > 1e-9) { const double ratio = D[0] / D[1]; if (std::abs(ratio) < 30) ++kk; else ++ok; }
    for (int j = 0; j < m; ++j) if (std::abs(c0[j]) < 1e-3) { ++ca; if (std::abs(DC[0][j]) > 1e-9 && std::abs(DC[0][j] / DC[1][j]) < 30) ++ck; }
  }
  if (std::getenv("GRADCHECK")) {
    std::array<double, P::kNumVariables> g, e, xp, xm;
    auto y = x; for (int k = 0; k < P::kNumVariables; ++k) y[k] += 1e-3 * nd(gen);
    p.set_contact_tangents(y.data());
    p.objective(y.data(), g.data());
    for (auto& v : e) v = nd(gen);
    double an = 0; for (int k = 0; k < P::kNumVariables; ++k) an += g[k] * e[k];
    const double h = 1e-6; xp = y; xm = y; for (int k = 0; k < P::kNumVariables; ++k) { xp[k] += h * e[k]; xm[k] -= h * e[k]; }
    const double fd = (p.objective(xp.data(), nullptr) - p.objective(xm.data(), nullptr)) / (2 * h);
    std::printf("gradcheck analytic %.6e fd %.6e\n", an, fd);
  }
  g_pts++; g_obj_kink += kk; g_obj_smooth += ok; g_con_kink += ck; g_con_active += ca;
}
template <typename O>
void run(const O& o, Eigen::AlignedBox3d b, std::optional<codex::ActuationSpec> act, int n, int reg, int resets) {
  const codex::LeapHand hand;
  codex::SynthesisOptions so;
  so.solver = codex::SynthesisSolver::kCodexSqp;
  so.sqp_step_regularisation = reg;
  so.sqp_regularisation_resets = resets;
  if (const char* me = std::getenv("MAXEV")) so.max_evaluations = std::atoi(me);
  so.num_threads = 1;
  so.min_palm_separation_m = 0;
  so.time_budget_s = 1e6; so.solve_time_limit_s = 1e6;
  codex::FunctionalGraspSynthesizer<O> s(hand, o, b, act, so);
  int feas = 0; long evf = 0, evi = 0; double lsum = 0; long ffe = 0; int stat[8] = {}; double bestat[11] = {}; long rs = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    bool conv;
    auto c = s.attempt(i, conv);
    auto& t = codex::g_sqp_trace;
    stat[t.status]++;
    rs += t.resets;
    if (c) { ++feas; evf += t.evals; lsum += c->l_bar; ffe += t.first_feasible_eval; for (int k = 0; k < 11; ++k) bestat[k] += t.best_at[k] < 1e8 ? -t.best_at[k]*16 : 0; }
    else evi += t.evals;
    if (c && std::getenv("KINK")) kink(s, o, act, so, i, *c, hand);
    if (std::getenv("V")) std::printf("%d %d st%d ev%d ff%d ffl %.3f l %.3f res %d\n", i, !!c, t.status, t.evals, t.first_feasible_eval, -16*t.first_feasible_f, c ? c->l_bar : 0, t.resets);
  }
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%.2f ms/feas; ", 1e3 * el / std::max(feas, 1));
  std::printf("feasible %d/%d  evals: feasible %ld (%.0f each), infeasible %ld (%.0f each); first feasible at %.0f; mean l_bar %.3f; resets %.1f/run\n", feas, n, evf, double(evf)/std::max(feas,1), evi, double(evi)/std::max(n-feas,1), double(ffe)/std::max(feas,1), lsum/std::max(feas,1), double(rs)/n);
  if (std::getenv("KINK")) std::printf("kink: %d points, objective second differences kink-like %d, smooth-like %d; near-active constraints: kink-like %d of %d\n", g_pts, g_obj_kink, g_obj_smooth, g_con_kink, g_con_active);
  std::printf("status counts: xtol %d maxev %d time %d nodesc %d qpfail %d nonfin %d\n", stat[0], stat[1], stat[2], stat[3], stat[4], stat[5]);
  std::printf("mean best l_bar (feasible runs, 0 if not yet) by eval 0..1000 step 100:"); for (int k = 0; k < 11; ++k) std::printf(" %.3f", bestat[k]/std::max(feas,1)); std::printf("\n");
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
