// Functional grasp synthesis over eight objects (primitives, composites with actuation points,
// meshes) with the LEAP hand, and the five without an actuator with the Allegro hand: time per
// feasible candidate on one core (median and 90th percentile over objects), restart success rate,
// candidates per second on both cores, time to five candidates on both cores, and the distribution
// of l_bar. FRoGGeR's published figure (median 0.834 s per grasp) is for the Allegro hand.
// The LEAP objects run seven times in the same process: with each local solver (NLopt's SLSQP, the
// default, and codex's SqpSolver as Kraft's iteration), with codex's SqpSolver under its step
// regularisation, with one sigma reset and with no limit on them, with the barrier-smoothed
// objective (FunctionalGraspOptions::l_star_smoothing) under one reset and under Kraft's
// iteration, and smoothed with no reset and a polishing solve (SynthesisOptions::
// sqp_polish_evaluations), so they are compared on the same machine state. (The non-monotone
// line search, M = 5, was measured in session 21 and is recorded in benchmarks/README.md.)
#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/io/command_line.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/synthesis/synthesizer_instances.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>

#include "../tests/support/meshes.hpp"
#include "../tests/support/tool_objects.hpp"

namespace {

codex::SynthesisSolver g_solver = codex::SynthesisSolver::kNloptSlsqp;
// The restarts' seed for the one-core measurement (--seed; the two-core one uses the next).
std::uint64_t g_seed = 1;
// kCodexSqp's variant: SqpOptions::step_regularisation and regularisation_resets.
bool g_regularise = false;
int g_regularisation_resets = 1;
// FunctionalGraspOptions::l_star_smoothing of the set (0: the exact l* objective).
double g_smoothing = 0;
// SynthesisOptions::sqp_polish_evaluations of the set (0: no polishing solve).
int g_polish_evaluations = 0;
// The smoothed sets' kappa, the library's fast setting's (use_fast_codex_sqp): 1e-3, 3e-3 and 1e-2
// gave the same restart success and l_bar within noise on four objects in session 23's prototype
// (benchmarks/results/2026-12-20/session23).
constexpr double kSmoothing = codex::kFastCodexSqpLStarSmoothing;

// The options of the set being measured (solver and its variant), the rest at their defaults.
codex::SynthesisOptions solver_options() {
  codex::SynthesisOptions o;
  o.solver = g_solver;
  o.sqp_step_regularisation = g_regularise;
  o.sqp_regularisation_resets = g_regularisation_resets;
  o.problem.l_star_smoothing = g_smoothing;
  o.sqp_polish_evaluations = g_polish_evaluations;
  return o;
}

struct Row {
  std::string hand, name, solver;
  double per_candidate_1core_s = 0, success_rate = 0, candidates_per_s_2core = 0,
         time_to_5_2core_s = 0;
  int attempts = 0, found_2core = 0, failed_exact_check_2core = 0;
  std::vector<double> l_bars;
};

// exact: the field candidates are checked on when object approximates it (a mesh's GridSdf).
template <typename Hand = codex::LeapHand, typename Object>
Row measure(const std::string& name, const Object& object, const Eigen::AlignedBox3d& bounds,
            std::optional<codex::BasicActuationSpec<typename Hand::Finger>> act,
            const codex::MeshSdf* exact = nullptr) {
  using Synthesizer = codex::FunctionalGraspSynthesizer<Object, Hand, codex::MeshSdf>;
  const Hand hand;
  Row row;
  row.hand = Hand::kName;
  row.name = name;
  row.solver = codex::to_string(g_solver);
  if (g_regularise)
    row.solver += g_regularisation_resets < 0
                      ? std::string(" reg.")
                      : " reg. " + std::to_string(g_regularisation_resets) +
                            (g_regularisation_resets == 1 ? " reset" : " resets");
  if (g_smoothing > 0) row.solver += " smoothed";
  if (g_polish_evaluations > 0) row.solver += " + polish " + std::to_string(g_polish_evaluations);
  {  // One core: a fixed budget of attempts.
    codex::SynthesisOptions o = solver_options();
    o.num_threads = 1;
    o.candidates_wanted = 1000;
    o.max_attempts = 200;
    o.time_budget_s = 60;
    o.min_palm_separation_m = 0;
    o.seed = g_seed;
    Synthesizer s(hand, object, bounds, act, o, exact);
    const auto r = s.run();
    row.attempts = r.stats.attempts;
    row.success_rate = double(r.stats.feasible) / r.stats.attempts;
    row.per_candidate_1core_s = r.stats.feasible ? r.stats.total_time_s / r.stats.feasible : 1e9;
    for (const auto& c : r.candidates) row.l_bars.push_back(c.l_bar);
  }
  {  // Both cores: time to five candidates (2 s budget).
    codex::SynthesisOptions o = solver_options();
    o.num_threads = 2;
    o.candidates_wanted = 5;
    o.time_budget_s = 2.0;
    o.seed = g_seed + 1;
    Synthesizer s(hand, object, bounds, act, o, exact);
    const auto r = s.run();
    row.found_2core = static_cast<int>(r.candidates.size());
    row.failed_exact_check_2core = r.stats.failed_exact_check;
    row.time_to_5_2core_s = r.stats.total_time_s;
    row.candidates_per_s_2core = r.stats.feasible / std::max(1e-9, r.stats.total_time_s);
  }
  return row;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(
      std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

// Meshes of about 25,000 triangles (issue 20): preparing the object (repair, exact MeshSdf, a 3 mm
// GridSdf on both cores), then synthesis on the grid with every candidate checked on the exact
// mesh, against synthesis on the exact mesh alone (the anchor, same run).
void large_meshes() {
  using codex::Vector3;
  struct Case {
    std::string name;
    codex::TriangleMesh mesh;
    std::optional<codex::ActuationSpec> act;
  };
  std::vector<Case> cases;
  cases.push_back({"UV sphere r4.5cm", codex::testing::uv_sphere(0.045, 80, 160), std::nullopt});
  cases.push_back({"box 5x10x14cm + button (index or middle)",
                   codex::testing::box_mesh(Vector3(0.025, 0.05, 0.07), 46),
                   codex::ActuationSpec{Vector3(0.025, 0, 0.03),
                                        Vector3(-1, 0, 0),
                                        {codex::LeapFinger::kIndex, codex::LeapFinger::kMiddle}}});
  cases.push_back({"open cup r3 h8cm (winding-number sign)",
                   codex::testing::open_cup(0.03, 0.08, 256, 48), std::nullopt});
  std::printf(
      "\n| mesh | triangles | sign | prepare (2 cores) | grid: 5 candidates (2 cores) | grid: per "
      "feasible, 1 core | refused by the exact check | exact only: 5 candidates (2 cores) | exact "
      "only: per feasible, 1 core | l_bar min / median / max (grid) |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (auto& c : cases) {
    codex::MeshObjectOptions mo;
    mo.threads = 2;
    mo.grid_above_triangles = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const codex::MeshObject object(c.mesh, c.name, mo);
    const double prepare_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Row grid = measure(c.name, *object.grid(), object.bounds(), c.act, &object.exact());
    const Row exact = measure(c.name, object.exact(), object.bounds(), c.act);
    const auto five = [](const Row& r) {
      return r.found_2core >= 5 ? std::to_string(int(1e3 * r.time_to_5_2core_s)) + " ms"
                                : std::to_string(r.found_2core) + " found in 2 s";
    };
    std::printf(
        "| %s | %d | %s | %.0f ms | %s (%.0f ms with preparing) | %.1f ms | %d | %s | %.1f ms | "
        "%.2f / %.2f / %.2f |\n",
        c.name.c_str(), object.triangles(), codex::to_string(object.exact().info().sign_method),
        1e3 * prepare_s, five(grid).c_str(), 1e3 * (prepare_s + grid.time_to_5_2core_s),
        1e3 * grid.per_candidate_1core_s, grid.failed_exact_check_2core, five(exact).c_str(),
        1e3 * exact.per_candidate_1core_s, grid.l_bars.empty() ? 0.0 : percentile(grid.l_bars, 0),
        grid.l_bars.empty() ? 0.0 : percentile(grid.l_bars, 0.5),
        grid.l_bars.empty() ? 0.0 : percentile(grid.l_bars, 1));
    std::fflush(stdout);
  }
}

}  // namespace

// The eight LEAP objects with the current g_solver.
std::vector<Row> leap_rows() {
  using codex::Vector3;
  std::vector<Row> rows;
  rows.push_back(measure("sphere r4.5cm", codex::Sphere(0.045),
                         {Vector3::Constant(-0.045), Vector3::Constant(0.045)}, std::nullopt));
  const codex::Box box(Vector3(0.03, 0.04, 0.06));
  rows.push_back(
      measure("box 6x8x12cm", box, {-box.half_extents(), box.half_extents()}, std::nullopt));
  rows.push_back(measure("cylinder r3 h16cm", codex::Cylinder(0.03, 0.08),
                         {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)}, std::nullopt));
  rows.push_back(measure("capsule r2.5 l10cm", codex::Capsule(0.025, 0.05),
                         {Vector3(-0.025, -0.025, -0.075), Vector3(0.025, 0.025, 0.075)},
                         std::nullopt));
  {
    codex::ActuationSpec act{codex::testing::spray_bottle_p_act(),
                             codex::testing::spray_bottle_d_act(),
                             {codex::LeapFinger::kIndex}};
    rows.push_back(measure("spray bottle + trigger", codex::testing::spray_bottle(),
                           codex::testing::spray_bottle_bounds(), act));
  }
  {
    // A flashlight-like composite: a long cylinder with a side button (actuated by the thumb or
    // index).
    codex::Composite torch;
    torch.add(codex::Cylinder(0.02, 0.09));
    torch.add(codex::Box(Vector3(0.004, 0.006, 0.008)),
              codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.022, 0, 0.04)));
    codex::ActuationSpec act{Vector3(0.026, 0, 0.04),
                             Vector3(-1, 0, 0),
                             {codex::LeapFinger::kThumb, codex::LeapFinger::kIndex}};
    rows.push_back(measure("flashlight + button", torch,
                           {Vector3(-0.02, -0.02, -0.09), Vector3(0.026, 0.02, 0.09)}, act));
  }
  {
    static const auto mesh = codex::testing::uv_sphere(0.045, 24, 48);
    static const codex::MeshSdf sdf(mesh);
    rows.push_back(measure("mesh sphere 2.3k tris", sdf, mesh.bounds(), std::nullopt));
  }
  {
    static const auto mesh = codex::testing::box_mesh(Vector3(0.025, 0.05, 0.07), 4);
    static const codex::MeshSdf sdf(mesh);
    codex::ActuationSpec act{Vector3(0.025, 0, 0.03),
                             Vector3(-1, 0, 0),
                             {codex::LeapFinger::kIndex, codex::LeapFinger::kMiddle}};
    rows.push_back(measure("mesh box + button", sdf, mesh.bounds(), act));
  }
  return rows;
}

int main(int argc, char** argv) {
  using codex::Vector3;
  codex::io::CommandLine cli;
  cli.integer("--seed", g_seed, 0, std::numeric_limits<long long>::max());
  codex::io::parse_or_exit(
      cli, argc, argv, "grasp_synthesis_benchmark",
      "usage: grasp_synthesis_benchmark [--seed S]\n\n"
      "Functional grasp synthesis over the benchmark's objects with the LEAP hand under each\n"
      "local solver set (and the Allegro hand under NLopt's): time per feasible candidate on\n"
      "one core (200 restarts), restart success, l_bar, and object-by-object quality\n"
      "comparisons, as markdown on stdout. S (default 1) seeds the one-core restarts; the\n"
      "two-core measurement uses S + 1.\n");
  std::printf("restart seed %llu (one core), %llu (two cores)\n\n",
              static_cast<unsigned long long>(g_seed), static_cast<unsigned long long>(g_seed + 1));
  std::vector<Row> rows = leap_rows();
  g_solver = codex::SynthesisSolver::kCodexSqp;
  const std::vector<Row> sqp_rows = leap_rows();
  g_regularise = true;
  g_regularisation_resets = 1;
  const std::vector<Row> reg_rows = leap_rows();
  g_regularisation_resets = -1;
  const std::vector<Row> reg_unlimited_rows = leap_rows();
  // The barrier-smoothed objective, with one reset and with Kraft's iteration.
  g_smoothing = kSmoothing;
  g_regularisation_resets = 1;
  const std::vector<Row> reg_smoothed_rows = leap_rows();
  g_regularise = false;
  const std::vector<Row> sqp_smoothed_rows = leap_rows();
  // The regularised solve stopped at its first small step (no reset), and a feasible end polished
  // by a fresh solve of at most 75 evaluations with one reset (SynthesisOptions::
  // sqp_polish_evaluations), on the smoothed l*: use_fast_codex_sqp since session 29 (the
  // one-reset set above was it before).
  g_regularise = true;
  g_regularisation_resets = 0;
  g_polish_evaluations = 75;
  const std::vector<Row> polished_rows = leap_rows();
  g_regularise = false;
  g_regularisation_resets = 1;
  g_polish_evaluations = 0;
  g_smoothing = 0;
  g_solver = codex::SynthesisSolver::kNloptSlsqp;
  const codex::Box box(Vector3(0.03, 0.04, 0.06));
  // The Allegro hand on the objects without an actuator (its own rows; not in the LEAP medians).
  std::vector<Row> allegro;
  using codex::AllegroHand;
  allegro.push_back(measure<AllegroHand>("sphere r4.5cm", codex::Sphere(0.045),
                                         {Vector3::Constant(-0.045), Vector3::Constant(0.045)},
                                         std::nullopt));
  allegro.push_back(measure<AllegroHand>("box 6x8x12cm", box,
                                         {-box.half_extents(), box.half_extents()}, std::nullopt));
  allegro.push_back(measure<AllegroHand>("cylinder r3 h16cm", codex::Cylinder(0.03, 0.08),
                                         {Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)},
                                         std::nullopt));
  allegro.push_back(measure<AllegroHand>(
      "capsule r2.5 l10cm", codex::Capsule(0.025, 0.05),
      {Vector3(-0.025, -0.025, -0.075), Vector3(0.025, 0.025, 0.075)}, std::nullopt));
  {
    static const auto mesh = codex::testing::uv_sphere(0.045, 24, 48);
    static const codex::MeshSdf sdf(mesh);
    allegro.push_back(
        measure<AllegroHand>("mesh sphere 2.3k tris", sdf, mesh.bounds(), std::nullopt));
  }
  std::printf(
      "| hand | solver | object | time per feasible candidate, 1 core | restart success | "
      "candidates/s, 2 cores | 5 candidates in (2 cores) | l_bar min / median / max |\n"
      "|---|---|---|---|---|---|---|---|\n");
  std::vector<double> per, all_l, per_allegro;
  for (const auto& r : allegro) per_allegro.push_back(r.per_candidate_1core_s);
  std::vector<Row> all_rows = rows;
  all_rows.insert(all_rows.end(), sqp_rows.begin(), sqp_rows.end());
  all_rows.insert(all_rows.end(), reg_rows.begin(), reg_rows.end());
  all_rows.insert(all_rows.end(), reg_unlimited_rows.begin(), reg_unlimited_rows.end());
  all_rows.insert(all_rows.end(), reg_smoothed_rows.begin(), reg_smoothed_rows.end());
  all_rows.insert(all_rows.end(), sqp_smoothed_rows.begin(), sqp_smoothed_rows.end());
  all_rows.insert(all_rows.end(), polished_rows.begin(), polished_rows.end());
  all_rows.insert(all_rows.end(), allegro.begin(), allegro.end());
  // One codex SQP set's summary line: per-object times, all l_bar values, mean restart success.
  const auto summarise = [](const char* what, const std::vector<Row>& set) {
    std::vector<double> per, l_bars;
    double success = 0;
    for (const auto& r : set) {
      per.push_back(r.per_candidate_1core_s);
      l_bars.insert(l_bars.end(), r.l_bars.begin(), r.l_bars.end());
      success += r.success_rate / set.size();
    }
    std::printf(
        "LEAP with %s: median %.1f ms, 90th percentile %.1f ms per feasible candidate on one "
        "core; l_bar 10th %.2f, median %.2f, 90th %.2f (n = %zu); mean restart success %.0f %%\n",
        what, 1e3 * percentile(per, 0.5), 1e3 * percentile(per, 0.9), percentile(l_bars, 0.1),
        percentile(l_bars, 0.5), percentile(l_bars, 0.9), l_bars.size(), 100 * success);
  };
  // A set's candidate quality against an anchor's, object by object, so that every object weighs
  // the same however many candidates it gave (the pooled percentiles above weight objects by their
  // candidate counts, which differ between sets): per object, the difference of the mean l_bar and
  // of the restart success rate with normal-approximation 95 % intervals.
  const auto compare_quality = [](const char* what, const std::vector<Row>& set,
                                  const char* anchor_name, const std::vector<Row>& anchor) {
    const auto mean_and_variance = [](const std::vector<double>& v) {
      double mean = 0, var = 0;
      for (double x : v) mean += x / v.size();
      for (double x : v) var += (x - mean) * (x - mean) / std::max<std::size_t>(1, v.size() - 1);
      return std::pair{mean, var};
    };
    std::printf(
        "\nl_bar and restart success object by object, %s against %s (difference, 95 %% "
        "interval):\n\n| object | mean l_bar, %s | mean l_bar, %s | difference | "
        "success, %s | success, %s | difference |\n|---|---|---|---|---|---|---|\n",
        what, anchor_name, anchor_name, what, anchor_name, what);
    double balanced_set = 0, balanced_anchor = 0;
    int lower = 0, higher = 0, success_lower = 0, success_higher = 0;
    for (std::size_t k = 0; k < set.size() && k < anchor.size(); ++k) {
      const Row &a = anchor[k], &b = set[k];
      const auto [ma, va] = mean_and_variance(a.l_bars);
      const auto [mb, vb] = mean_and_variance(b.l_bars);
      const double dl = mb - ma;
      const double hl = 1.96 * std::sqrt(va / std::max<std::size_t>(1, a.l_bars.size()) +
                                         vb / std::max<std::size_t>(1, b.l_bars.size()));
      const double pa = a.success_rate, pb = b.success_rate;
      const double ds = pb - pa;
      const double hs = 1.96 * std::sqrt(pa * (1 - pa) / std::max(1, a.attempts) +
                                         pb * (1 - pb) / std::max(1, b.attempts));
      balanced_set += mb / set.size();
      balanced_anchor += ma / set.size();
      lower += dl < -hl;
      higher += dl > hl;
      success_lower += ds < -hs;
      success_higher += ds > hs;
      std::printf(
          "| %s | %.3f (n = %zu) | %.3f (n = %zu) | %+.3f ± %.3f | %.0f %% | %.0f %% | "
          "%+.0f ± %.0f %% |\n",
          a.name.c_str(), ma, a.l_bars.size(), mb, b.l_bars.size(), dl, hl, 100 * pa, 100 * pb,
          100 * ds, 100 * hs);
    }
    std::printf(
        "\nObject-balanced mean l_bar: %s %.3f, %s %.3f; mean l_bar lower beyond the "
        "interval on %d objects, higher on %d; restart success lower on %d, higher on %d "
        "(of %zu)\n",
        anchor_name, balanced_anchor, what, balanced_set, lower, higher, success_lower,
        success_higher, set.size());
  };
  double success_nlopt = 0;
  for (const auto& r : rows) success_nlopt += r.success_rate / rows.size();
  for (const auto& r : all_rows) {
    if (r.hand == "leap" && r.solver == codex::to_string(codex::SynthesisSolver::kNloptSlsqp)) {
      per.push_back(r.per_candidate_1core_s);
      all_l.insert(all_l.end(), r.l_bars.begin(), r.l_bars.end());
    }
    std::printf("| %s | %s | %s | %.1f ms | %.0f %% | %.0f | %s | %.2f / %.2f / %.2f |\n",
                r.hand.c_str(), r.solver.c_str(), r.name.c_str(), 1e3 * r.per_candidate_1core_s,
                100 * r.success_rate, r.candidates_per_s_2core,
                r.found_2core >= 5
                    ? (std::to_string(int(1e3 * r.time_to_5_2core_s)) + " ms").c_str()
                    : (std::to_string(r.found_2core) + " found").c_str(),
                r.l_bars.empty() ? 0.0 : percentile(r.l_bars, 0),
                r.l_bars.empty() ? 0.0 : percentile(r.l_bars, 0.5),
                r.l_bars.empty() ? 0.0 : percentile(r.l_bars, 1));
  }
  std::printf(
      "\nLEAP over objects: median %.1f ms, 90th percentile %.1f ms per feasible candidate on one "
      "core\n",
      1e3 * percentile(per, 0.5), 1e3 * percentile(per, 0.9));
  std::printf(
      "l_bar over all candidates: 10th %.2f, median %.2f, 90th %.2f (n = %zu); mean restart "
      "success %.0f %%\n",
      percentile(all_l, 0.1), percentile(all_l, 0.5), percentile(all_l, 0.9), all_l.size(),
      100 * success_nlopt);
  summarise("codex_sqp (Kraft's iteration)", sqp_rows);
  summarise("codex_sqp, step regularisation, 1 reset", reg_rows);
  summarise("codex_sqp, step regularisation, resets without limit", reg_unlimited_rows);
  summarise("codex_sqp, step regularisation, 1 reset, smoothed l*", reg_smoothed_rows);
  summarise("codex_sqp (Kraft's iteration), smoothed l*", sqp_smoothed_rows);
  summarise("codex_sqp, step regularisation, 0 resets, smoothed l*, polish 75", polished_rows);
  compare_quality("nlopt_slsqp", rows, "codex_sqp Kraft", sqp_rows);
  compare_quality("codex_sqp reg. 1 reset", reg_rows, "codex_sqp Kraft", sqp_rows);
  compare_quality("codex_sqp reg.", reg_unlimited_rows, "codex_sqp Kraft", sqp_rows);
  compare_quality("codex_sqp reg. 1 reset", reg_rows, "nlopt_slsqp", rows);
  compare_quality("codex_sqp reg.", reg_unlimited_rows, "nlopt_slsqp", rows);
  compare_quality("codex_sqp reg. 1 reset smoothed", reg_smoothed_rows, "codex_sqp Kraft",
                  sqp_rows);
  compare_quality("codex_sqp reg. 1 reset smoothed", reg_smoothed_rows, "nlopt_slsqp", rows);
  compare_quality("codex_sqp smoothed", sqp_smoothed_rows, "codex_sqp Kraft", sqp_rows);
  compare_quality("codex_sqp reg. 0 resets smoothed + polish 75", polished_rows, "nlopt_slsqp",
                  rows);
  compare_quality("codex_sqp reg. 0 resets smoothed + polish 75", polished_rows,
                  "codex_sqp reg. 1 reset smoothed", reg_smoothed_rows);
  std::printf(
      "Allegro over its %zu objects: median %.1f ms per feasible candidate on one core "
      "(FRoGGeR's published median for the Allegro hand: 834 ms per grasp, its own machine)\n",
      per_allegro.size(), 1e3 * percentile(per_allegro, 0.5));
  large_meshes();
  return 0;
}
