// Functional grasp synthesis: restarts of NLopt's SLSQP on the FunctionalGraspProblem from
// IK-biased initial configurations, in parallel on all cores, collected into a short list of
// candidates sorted by l_bar.
//
// An attempt (numbered 0, 1, 2, ...) draws everything from a generator seeded by (seed, attempt):
//   1. the actuation finger cycles through the allowed ones;
//   2. the palm: with an actuation point, oriented so that the actuation finger's pad (half-closed
//      hand) faces d_act with a random roll about it, and placed so that its tip sits 5 mm outside
//      p_act; without one, its approach axis drawn from the object's bounding-box axes with
//      probability proportional to the side length, perturbed by ~0.2 rad (FRoGGeR's von Mises
//      kappa = 20), and placed so that the fingertips' centroid sits at the surface;
//   3. fingers half closed plus noise, then a damped least-squares pass that pulls every fingertip
//   to
//      the surface (and the actuation finger to p_act along d_act);
//   4. sequential quadratic programming from there (analytic gradients, xtol 1e-6, at most 1000
//      evaluations, FRoGGeR's settings): NLopt's SLSQP by default (what FRoGGeR runs), or codex's
//      SqpSolver (SynthesisSolver::kCodexSqp: Kraft's SLSQP iteration with its subproblem solved
//      by a dual active-set QP, codex/optim/sqp.hpp; benchmarks/README.md compares the two);
//   5. the result is kept only if every constraint holds when re-evaluated.
// Attempts run in batches of one per thread; the run stops after a batch once enough candidates are
// found, the attempt budget is spent, the time budget has passed or the progress callback says
// stop. For a given seed and thread count the result is deterministic unless the time budget cuts
// the run.
#pragma once

#include <codex/callbacks.hpp>
#include <codex/geometry/so3_sampling.hpp>
#include <codex/parallel.hpp>
#include <codex/synthesis/functional_grasp_problem.hpp>

#include <codex/optim/sqp.hpp>

#include <nlopt.h>

#include <atomic>
#include <chrono>
#include <random>
#include <string>
#include <string_view>

namespace codex {

// The local solver each restart runs. kNloptSlsqp (FRoGGeR's) is the default. The fastest setting
// measured with candidate quality no worse than NLopt's is use_fast_codex_sqp (below): on five
// held-out seeds of the synthesis benchmark's eight LEAP objects it took 2.8-3.8 ms median per
// feasible candidate where NLopt took 11.7-15.8 ms in the same runs (median ratio 4.3x), with
// higher restart success on 7-8 objects per seed and lower on none, and mean l_bar lower beyond
// the 95 % interval on at most one object per seed (benchmarks/README.md, the rule written before
// those seeds ran). Much of that mean comes from which restarts end feasible: paired by start
// (attempt i draws the same initial guess under either solver), its l_bar is NLopt's within noise
// on most objects, higher on the cylinder and capsule, and about 0.01 lower on the pipeline's grid
// sphere. The seven example tasks end to end were measured with the setting without the polish
// (one reset, no polishing solve): Analytical success NLopt's within noise, grasp stability
// 0.05 +- 0.06 lower.
enum class SynthesisSolver {
  kNloptSlsqp,  // NLopt's NLOPT_LD_SLSQP (Kraft's code through f2c), as FRoGGeR uses it
  kCodexSqp,    // codex::SqpSolver: Kraft's SLSQP iteration, dual active-set QP, fixed sizes
};

inline const char* to_string(SynthesisSolver s) {
  return s == SynthesisSolver::kCodexSqp ? "codex_sqp" : "nlopt_slsqp";
}

struct SynthesisOptions {
  FunctionalGraspOptions problem;
  SynthesisSolver solver = SynthesisSolver::kNloptSlsqp;
  // kCodexSqp only: SqpOptions::nonmonotone_memory (1: Kraft's monotone line search, as NLopt's).
  int sqp_nonmonotone_memory = 1;
  // kCodexSqp only: SqpOptions::step_regularisation and regularisation_resets (false: Kraft's
  // iteration). On, with 1 reset: about 3x less time per feasible candidate at the same restart
  // success, but lower l_bar; with -1 (no limit): more restarts feasible (62 -> 81 % over the
  // benchmark's LEAP objects) and per-object l_bar no lower, at Kraft's cost (benchmarks/README.md).
  bool sqp_step_regularisation = false;
  int sqp_regularisation_resets = 1;
  // kCodexSqp only: the polishing solve (0: none). When > 0, a restart whose solve ends at a
  // feasible point is solved once more from that point by a fresh SqpSolver (B = I and sigma = 0
  // again, penalty weights from zero, the same options otherwise), with at most this many
  // evaluations and sqp_polish_regularisation_resets resets, within what is left of
  // solve_time_limit_s. A restart that ends infeasible is not polished. The polished point is the
  // best feasible point that solve evaluated, and it starts from a feasible one, so its objective
  // is never above the first solve's. From the same point, the fresh solve finds higher l_bar in a
  // few dozen evaluations. With no reset in the first solve (sqp_regularisation_resets = 0) and
  // a polish of 75, on the smoothed l*: the same time per feasible candidate as the one-reset
  // setting without a polish in the same runs, fewer restarts feasible (still more than NLopt's
  // on every object) and higher mean l_bar, mostly because the restarts it no longer makes
  // feasible had low l_bar (benchmarks/README.md). use_fast_codex_sqp is that setting.
  int sqp_polish_evaluations = 0;
  int sqp_polish_regularisation_resets = 1;
  int candidates_wanted = 5;
  int max_attempts = 400;
  double time_budget_s = 20.0;
  int num_threads = 0;  // 0 = all cores
  std::uint64_t seed = 1;
  int max_evaluations = 1000;
  double xtol_rel = 1e-6;
  double solve_time_limit_s = 2.0;
  double initial_joint_noise_rad = 0.15;
  double approach_noise_rad = 0.22;  // ~ von Mises kappa = 20
  double min_palm_separation_m =
      0.005;                       // candidates closer than this (and 5 degrees) are duplicates
  double acceptance_slack = 1e-6;  // constraint values up to this count as satisfied
  // Attempt numbers start here: a run stopped after attempt k resumes with first_attempt = k + 1
  // and draws exactly the restarts an uninterrupted run would have (merge the candidates yourself).
  int first_attempt = 0;
  // Objects whose bounding box is smaller than this along every axis are refused: the hand's
  // fingertips (11 mm capsules) cannot make four separate contacts on them, and the solver's
  // tolerances (0.5 mm contact, 1 mm clearance) would accept meaningless grasps on a speck.
  double min_object_size_m = 0.01;
  // With an exact field beside the solver's (FunctionalGraspSynthesizer's `exact` argument: the
  // solver works on a fast approximation such as a GridSdf of a mesh), a solution is kept only if
  // every constraint evaluated on the exact field is within this of satisfied (metres for the
  // distances; l_bar and the cosine get the same number), and the candidate's contacts, normals,
  // constraint values and l* are the exact field's.
  double exact_check_slack = 2e-4;
};

// The fastest synthesis setting measured with candidate quality no worse than NLopt's (see
// SynthesisSolver): codex's SQP with step regularisation and no reset (the solve ends at its
// first small step), on l* smoothed by kappa = 3e-3 (the candidates' l* and l_bar are still the
// exact LP's), and a feasible end polished by a fresh solve of at most 75 evaluations with one
// reset. The polish is what meets the quality rule: the same setting with one reset and no
// polish missed it on 2 and 3 of 5 held-out seeds (benchmarks/README.md). What a program's
// `--synthesis-solver codex` selects.
// kFastCodexSqpLStarSmoothing is its kappa, which grasp_synthesis_benchmark's smoothed sets also
// use.
inline constexpr double kFastCodexSqpLStarSmoothing = 3e-3;
inline constexpr int kFastCodexSqpPolishEvaluations = 75;
inline void use_fast_codex_sqp(SynthesisOptions& o) {
  o.solver = SynthesisSolver::kCodexSqp;
  o.sqp_step_regularisation = true;
  o.sqp_regularisation_resets = 0;
  o.problem.l_star_smoothing = kFastCodexSqpLStarSmoothing;
  o.sqp_polish_evaluations = kFastCodexSqpPolishEvaluations;
  o.sqp_polish_regularisation_resets = 1;
}

// The synthesis settings programs offer by name (codex-demo and codex-synthesize
// --synthesis-solver): "nlopt" (NLopt's SLSQP on the exact l*, the default) and "codex"
// (use_fast_codex_sqp). Anything else is refused by name.
inline SynthesisSolver parse_synthesis_solver(std::string_view name) {
  if (name == "nlopt") return SynthesisSolver::kNloptSlsqp;
  if (name == "codex") return SynthesisSolver::kCodexSqp;
  throw Error("synthesis solver '" + std::string(name) +
              "' is not one of nlopt (NLopt's SLSQP, the default) and codex (codex's SQP in its "
              "fastest setting, use_fast_codex_sqp)");
}

// The program-level name of a solver choice, as parse_synthesis_solver reads it back.
inline const char* synthesis_solver_name(SynthesisSolver s) {
  return s == SynthesisSolver::kCodexSqp ? "codex" : "nlopt";
}

// Options set to the program-level choice: NLopt's SLSQP as it is, or use_fast_codex_sqp.
inline void use_synthesis_solver(SynthesisOptions& o, SynthesisSolver s) {
  if (s == SynthesisSolver::kCodexSqp)
    use_fast_codex_sqp(o);
  else
    o.solver = SynthesisSolver::kNloptSlsqp;
}

// A synthesised grasp of a hand whose fingers are Finger (Hand::Finger); GraspCandidate is LEAP's.
template <typename Finger>
struct BasicGraspCandidate {
  Pose T_object_palm = Pose::Identity();
  Eigen::VectorXd q;              // the hand's joints, in its order (LEAP: motor ids)
  std::vector<Contact> contacts;  // one per finger, in the hand's finger order
  double l_star = 0, l_bar = 0;   // over the force-closure contacts (see ActuationSpec)
  std::optional<Finger> actuation_finger;
  // Synthesised with ActuationSpec::exclude_from_force_closure: the other fingers hold the object
  // (l* over their contacts), so the acting finger may wait off the mechanism until the press.
  bool holds_without_actuation_finger = false;
  ConstraintValues constraints;
  double solve_time_s = 0;
  int attempt = 0;
};

struct SynthesisStats {
  int attempts = 0, solver_converged = 0, feasible = 0, duplicates = 0;
  int failed_exact_check = 0;  // solutions on the approximate field the exact one refused
  double total_time_s = 0;
  // Counts of several runs (options, rounds) summed.
  SynthesisStats& operator+=(const SynthesisStats& o) {
    attempts += o.attempts;
    solver_converged += o.solver_converged;
    feasible += o.feasible;
    duplicates += o.duplicates;
    failed_exact_check += o.failed_exact_check;
    total_time_s += o.total_time_s;
    return *this;
  }
};

// What synthesis callbacks see after each batch of restarts (codex/callbacks.hpp).
struct SynthesisProgress {
  const SynthesisStats& stats;
  int found = 0;   // distinct feasible candidates so far
  int wanted = 0;  // SynthesisOptions::candidates_wanted
  StepProgress progress() const { return {found, wanted}; }
};

using GraspCandidate = BasicGraspCandidate<LeapFinger>;

template <typename Finger>
struct BasicSynthesisResult {
  std::vector<BasicGraspCandidate<Finger>> candidates;  // sorted by l_bar, best first
  SynthesisStats stats;
  std::string reason;  // why there are no candidates (empty otherwise)
};
using SynthesisResult = BasicSynthesisResult<LeapFinger>;

namespace detail {

// C callbacks for NLopt. Exceptions must not cross NLopt's C frames: they are caught here, NLopt is
// told to stop, and the caller rethrows or reports them.
template <typename Problem>
struct NloptBridge {
  Problem* problem;
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
  // A non-finite iterate (SLSQP diverging) ends the attempt as infeasible, not as an error.
  static constexpr int n = Problem::kNumVariables;
  static bool diverged(const double* x, NloptBridge* self) {
    for (int k = 0; k < n; ++k)
      if (!std::isfinite(x[k])) {
        nlopt_force_stop(self->opt);
        return true;
      }
    return false;
  }
  static double objective(unsigned, const double* x, double* grad, void* data) {
    auto* self = static_cast<NloptBridge*>(data);
    if (diverged(x, self)) {
      if (grad) std::fill(grad, grad + n, 0.0);
      return 1.0;
    }
    try {
      return self->problem->objective(x, grad);
    } catch (...) {
      self->error = std::current_exception();
      nlopt_force_stop(self->opt);
      return 0.0;
    }
  }
  static void constraints(unsigned m, double* result, unsigned, const double* x, double* grad,
                          void* data) {
    auto* self = static_cast<NloptBridge*>(data);
    if (diverged(x, self)) {
      std::fill(result, result + m, 1.0);
      if (grad) std::fill(grad, grad + std::size_t(m) * n, 0.0);
      return;
    }
    try {
      self->problem->constraints(x, result, grad);
    } catch (...) {
      self->error = std::current_exception();
      std::fill(result, result + m, 1.0);
      nlopt_force_stop(self->opt);
    }
  }
};

}  // namespace detail

// Exact: the field the candidates are checked and reported on when the solver runs on an
// approximation (Object, e.g. a GridSdf of a mesh whose MeshSdf is Exact); by default the same
// type, and without an `exact` argument there is no check.
template <typename Object, typename Hand = LeapHand, typename Exact = Object>
class FunctionalGraspSynthesizer {
  static_assert(check_signed_distance_field<Object>());
  static_assert(check_signed_distance_field<Exact>());
  static_assert(check_hand_model<Hand>());

 public:
  using Finger = typename Hand::Finger;
  using Problem = FunctionalGraspProblem<Object, Hand>;
  using Actuation = BasicActuationSpec<Finger>;
  using Candidate = BasicGraspCandidate<Finger>;
  using Result = BasicSynthesisResult<Finger>;
  static constexpr int kNumJoints = Hand::kNumJoints;
  static constexpr int kNumVariables = Problem::kNumVariables;
  using Variables = std::array<double, kNumVariables>;

  // object_bounds: the object's axis-aligned box in its frame (for the palm bounds and approach
  // axes).
  FunctionalGraspSynthesizer(const Hand& hand, const Object& object,
                             Eigen::AlignedBox3d object_bounds, std::optional<Actuation> actuation,
                             SynthesisOptions options, const Exact* exact = nullptr)
      : hand_(&hand),
        object_(&object),
        exact_(exact),
        bounds_(object_bounds),
        actuation_(std::move(actuation)),
        options_(options) {
    if (options_.candidates_wanted < 1)
      detail::throw_bad_argument("SynthesisOptions::candidates_wanted",
                                 std::to_string(options_.candidates_wanted), "must be >= 1");
    if (options_.max_attempts < 1)
      detail::throw_bad_argument("SynthesisOptions::max_attempts",
                                 std::to_string(options_.max_attempts), "must be >= 1");
    detail::check_nonmonotone_memory(options_.sqp_nonmonotone_memory,
                                     "SynthesisOptions::sqp_nonmonotone_memory");
    detail::check_regularisation_resets(options_.sqp_regularisation_resets,
                                        "SynthesisOptions::sqp_regularisation_resets");
    detail::check_regularisation_resets(options_.sqp_polish_regularisation_resets,
                                        "SynthesisOptions::sqp_polish_regularisation_resets");
    if (!(options_.sqp_polish_evaluations >= 0))
      detail::throw_bad_argument("SynthesisOptions::sqp_polish_evaluations",
                                 std::to_string(options_.sqp_polish_evaluations),
                                 "must be >= 0 (0: no polishing solve)");
    if (bounds_.isEmpty() || !bounds_.min().allFinite() || !bounds_.max().allFinite())
      throw Error("object_bounds must be a finite, non-empty box");
    if (bounds_.sizes().maxCoeff() < options_.min_object_size_m)
      throw Error("the object is " + detail::format_value(bounds_.sizes().maxCoeff()) +
                  " m across at most, smaller than SynthesisOptions::min_object_size_m = " +
                  detail::format_value(options_.min_object_size_m) +
                  " m: too small for the hand to grasp (is the mesh in millimetres? scale it)");
    if (actuation_) {
      detail::require_finite("ActuationSpec::p_act_object", actuation_->p_act_object);
      detail::require_finite("ActuationSpec::d_act_object", actuation_->d_act_object);
      if (!(actuation_->d_act_object.norm() > 1e-9))
        detail::throw_bad_argument("ActuationSpec::d_act_object",
                                   detail::format_value(actuation_->d_act_object),
                                   "must be nonzero");
      actuation_->d_act_object.normalize();
      if (actuation_->allowed_fingers.empty())
        throw Error("ActuationSpec::allowed_fingers is empty: no finger may actuate");
      for (auto f : actuation_->allowed_fingers)
        if (static_cast<int>(f) < 0 || static_cast<int>(f) >= Hand::kNumFingers)
          detail::throw_bad_argument("ActuationSpec::allowed_fingers",
                                     std::to_string(static_cast<int>(f)),
                                     "must name a finger of the hand (0.." +
                                         std::to_string(Hand::kNumFingers - 1) + ")");
    }
  }

  // Runs restarts in batches (one per thread) until candidates_wanted distinct candidates, the
  // attempts or the time budget run out. Callbacks follow codex/callbacks.hpp: each is called after
  // every batch with (*this, const SynthesisProgress&) or with the progress alone; one returning
  // true stops after that batch.
  template <typename... Callbacks>
  Result run(Callbacks&&... callbacks) {
    Result result;
    if (actuation_) {
      const double off = std::abs(object_->distance(actuation_->p_act_object));
      if (off > 2 * options_.problem.actuation_distance_m) {
        result.reason = "p_act is " + detail::format_value(off) +
                        " m from the surface (more than twice actuation_distance_m)";
        return result;
      }
    }
    detail::callbacks_begin(*this, callbacks...);
    const auto t0 = std::chrono::steady_clock::now();
    const int threads = options_.num_threads > 0 ? options_.num_threads : default_thread_count();
    std::vector<Candidate> found;
    int next_attempt = options_.first_attempt;
    const int end_attempt = options_.first_attempt + options_.max_attempts;
    while (next_attempt < end_attempt &&
           static_cast<int>(found.size()) < options_.candidates_wanted) {
      const int batch = std::min(threads, end_attempt - next_attempt);
      std::vector<std::optional<Candidate>> outcomes(static_cast<std::size_t>(batch));
      std::vector<int> converged(static_cast<std::size_t>(batch), 0),
          refused_exact(static_cast<std::size_t>(batch), 0);
      parallel_for_chunks(static_cast<std::size_t>(batch), threads,
                          [&](std::size_t b, std::size_t e, int) {
                            for (std::size_t k = b; k < e; ++k) {
                              bool ok = false, refused = false;
                              outcomes[k] =
                                  attempt(next_attempt + static_cast<int>(k), ok, &refused);
                              converged[k] = ok;
                              refused_exact[k] = refused;
                            }
                          });
      for (int k = 0; k < batch; ++k) {
        ++result.stats.attempts;
        result.stats.solver_converged += converged[static_cast<std::size_t>(k)];
        result.stats.failed_exact_check += refused_exact[static_cast<std::size_t>(k)];
        if (!outcomes[static_cast<std::size_t>(k)]) continue;
        ++result.stats.feasible;
        if (is_duplicate(*outcomes[static_cast<std::size_t>(k)], found)) {
          ++result.stats.duplicates;
          continue;
        }
        found.push_back(std::move(*outcomes[static_cast<std::size_t>(k)]));
      }
      next_attempt += batch;
      result.stats.total_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const SynthesisProgress step{result.stats, static_cast<int>(found.size()),
                                   options_.candidates_wanted};
      if (detail::callbacks_step(*this, step, callbacks...)) break;
      if (result.stats.total_time_s > options_.time_budget_s) break;
    }
    detail::callbacks_end(*this, callbacks...);
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.l_bar > b.l_bar; });
    if (static_cast<int>(found.size()) > options_.candidates_wanted)
      found.resize(static_cast<std::size_t>(options_.candidates_wanted));
    result.candidates = std::move(found);
    if (result.candidates.empty())
      result.reason = "no feasible grasp in " + std::to_string(result.stats.attempts) +
                      " attempts (" + std::to_string(result.stats.solver_converged) +
                      " solver runs converged)";
    return result;
  }

  // One attempt; converged says whether SLSQP stopped on its tolerances, failed_exact_check
  // whether a solution on the solver's field was refused by the exact one.
  std::optional<Candidate> attempt(int index, bool& converged,
                                   bool* failed_exact_check = nullptr) const;

 private:
  Variables initial_guess(Problem& problem, Finger act, std::mt19937_64& gen) const;

  // Damped least squares on the fingertips: each to its closest surface point (the actuation finger
  // to p_act), joints clamped to their limits.
  void warm_start(Problem& problem, Finger act, Variables& x) const;

  bool is_duplicate(const Candidate& c, const std::vector<Candidate>& found) const {
    for (const auto& o : found) {
      const auto d = pose_distance(c.T_object_palm, o.T_object_palm);
      if (d.translation < options_.min_palm_separation_m &&
          d.angle < 5.0 * std::numbers::pi / 180.0 && (c.q - o.q).cwiseAbs().maxCoeff() < 0.05)
        return true;
    }
    return false;
  }

  const Hand* hand_;
  const Object* object_;
  const Exact* exact_ = nullptr;
  Eigen::AlignedBox3d bounds_;
  std::optional<Actuation> actuation_;
  SynthesisOptions options_;
};

// The members with long bodies, apart from the class's declaration. Not being inline, they are what
// an explicit instantiation (`template class FunctionalGraspSynthesizer<...>;` in one translation
// unit, `extern template` in the others) compiles once.
template <typename Object, typename Hand, typename Exact>
auto FunctionalGraspSynthesizer<Object, Hand, Exact>::attempt(int index, bool& converged,
                                                              bool* failed_exact_check) const
    -> std::optional<Candidate> {
  converged = false;
  if (failed_exact_check) *failed_exact_check = false;
  std::seed_seq seq{options_.seed, static_cast<std::uint64_t>(index)};
  std::mt19937_64 gen(seq);
  const Finger act = actuation_
                         ? actuation_->allowed_fingers[static_cast<std::size_t>(index) %
                                                       actuation_->allowed_fingers.size()]
                         : static_cast<Finger>(0);
  Problem problem(*hand_, *object_, options_.problem, actuation_, act);
  Variables x = initial_guess(problem, act, gen);
  const auto start = std::chrono::steady_clock::now();
  problem.set_contact_tangents(x.data());

  Variables lo, hi;
  for (int k = 0; k < 3; ++k) {
    lo[k] = bounds_.min()(k) - options_.problem.palm_range_m;
    hi[k] = bounds_.max()(k) + options_.problem.palm_range_m;
    lo[3 + k] = -6.0;
    hi[3 + k] = 6.0;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    lo[6 + j] = hand_->tree().lower_limits()(j);
    hi[6 + j] = hand_->tree().upper_limits()(j);
  }
  for (int k = 0; k < kNumVariables; ++k) x[k] = std::clamp(x[k], lo[k], hi[k]);
  if (options_.solver == SynthesisSolver::kCodexSqp) {
    SqpOptions so;
    so.max_evaluations = options_.max_evaluations;
    so.xtol_rel = options_.xtol_rel;
    so.time_limit_s = options_.solve_time_limit_s;
    so.feasibility_tolerance = options_.acceptance_slack;  // the point kept is one we accept
    so.nonmonotone_memory = options_.sqp_nonmonotone_memory;
    so.step_regularisation = options_.sqp_step_regularisation;
    so.regularisation_resets = options_.sqp_regularisation_resets;
    SqpSolver<kNumVariables> solver(so);
    using Vec = typename SqpSolver<kNumVariables>::Vector;
    Vec xv = Eigen::Map<const Vec>(x.data());
    // Problem exceptions (a bug or bad input, not an infeasible start) propagate from here.
    const auto r = solver.minimize(problem, xv, Eigen::Map<const Vec>(lo.data()),
                                   Eigen::Map<const Vec>(hi.data()));
    converged = r.converged();
    if (options_.sqp_polish_evaluations > 0 && r.feasible) {
      const double left =
          options_.solve_time_limit_s -
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (left > 0) {
        SqpOptions po = so;
        po.max_evaluations = options_.sqp_polish_evaluations;
        po.regularisation_resets = options_.sqp_polish_regularisation_resets;
        po.time_limit_s = left;
        SqpSolver<kNumVariables> polisher(po);
        polisher.minimize(problem, xv, Eigen::Map<const Vec>(lo.data()),
                          Eigen::Map<const Vec>(hi.data()));
      }
    }
    Eigen::Map<Vec>(x.data()) = xv;
  } else {
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, kNumVariables);
    detail::NloptBridge<Problem> bridge{&problem, opt, nullptr};
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_min_objective(opt, &decltype(bridge)::objective, &bridge);
    const std::vector<double> tol(static_cast<std::size_t>(problem.num_constraints()), 1e-8);
    nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(problem.num_constraints()),
                                     &decltype(bridge)::constraints, &bridge, tol.data());
    nlopt_set_xtol_rel(opt, options_.xtol_rel);
    nlopt_set_maxeval(opt, options_.max_evaluations);
    nlopt_set_maxtime(opt, options_.solve_time_limit_s);
    double f = 0;
    const nlopt_result rc = nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);
    if (bridge.error)
      std::rethrow_exception(bridge.error);  // a bug or bad input, not an infeasible start
    converged = rc > 0 && rc != NLOPT_MAXEVAL_REACHED && rc != NLOPT_MAXTIME_REACHED;
  }
  if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); }))
    return std::nullopt;

  const ConstraintValues values = problem.evaluate_constraints(x.data());
  if (values.worst() > options_.acceptance_slack) return std::nullopt;
  Candidate c;
  c.T_object_palm = Problem::palm_pose(x.data());
  c.q = Problem::joints(x.data());
  // What the candidate reports (contacts, normals, constraint values, l*) comes from the exact
  // field when there is one (its friction pyramids set up at the solution).
  const auto describe = [&](auto& on, const ConstraintValues& constraints) {
    on.update(x.data());
    c.contacts = on.contacts();
    MinWeightMetric metric(options_.problem.friction);
    const auto sol = metric.evaluate(on.force_closure_contacts());
    c.l_star = sol.l_star;
    c.l_bar = sol.l_bar;
    c.constraints = constraints;
  };
  if (exact_ != nullptr &&
      static_cast<const void*>(exact_) != static_cast<const void*>(object_)) {
    FunctionalGraspProblem<Exact, Hand> check(*hand_, *exact_, options_.problem, actuation_, act);
    check.set_contact_tangents(x.data());
    const ConstraintValues exact_values = check.evaluate_constraints(x.data());
    if (exact_values.worst() > options_.exact_check_slack) {
      if (failed_exact_check) *failed_exact_check = true;
      return std::nullopt;
    }
    describe(check, exact_values);
  } else {
    describe(problem, values);
  }
  if (actuation_) {
    c.actuation_finger = act;
    c.holds_without_actuation_finger = actuation_->exclude_from_force_closure;
  }
  c.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  c.attempt = index;
  return c;
}

template <typename Object, typename Hand, typename Exact>
auto FunctionalGraspSynthesizer<Object, Hand, Exact>::initial_guess(Problem& problem, Finger act,
                                                                    std::mt19937_64& gen) const
    -> Variables {
  const Hand& hand = *hand_;
  Eigen::VectorXd q = hand.reference_posture();
  std::normal_distribution<double> noise(0.0, options_.initial_joint_noise_rad);
  for (int j = 0; j < kNumJoints; ++j) q(j) += noise(gen);
  q = hand.tree().clamp_to_limits(q);
  // Fingertips and pads of the reference posture in the palm frame.
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(q, Pose::Identity(), s);
  std::array<Vector3, Hand::kNumFingers> tips;
  Vector3 centroid = Vector3::Zero();
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    tips[static_cast<std::size_t>(f)] = fingertip_position(hand, s, Problem::finger(f));
    centroid += tips[static_cast<std::size_t>(f)] / double(Hand::kNumFingers);
  }
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Matrix3 R;
  Vector3 t;
  if (actuation_) {
    const Vector3 pad = pad_normal_world(hand, s, act);
    const double roll = (u01(gen) - 0.5) * std::numbers::pi;
    R = Eigen::AngleAxisd(roll, actuation_->d_act_object).toRotationMatrix() *
        rotation_between(pad, actuation_->d_act_object);
    t = actuation_->p_act_object - 0.005 * actuation_->d_act_object -
        R * tips[static_cast<std::size_t>(static_cast<int>(act))];
  } else {
    const Vector3 sides = bounds_.sizes();
    double pick = u01(gen) * sides.sum();
    int axis = 0;
    while (axis < 2 && pick > sides(axis)) pick -= sides(axis++);
    Vector3 out = Vector3::Zero();
    out(axis) = u01(gen) < 0.5 ? -1.0 : 1.0;
    out = so3_exp(Vector3(options_.approach_noise_rad * random_normal3(gen))) * out;
    // Palm approach: from the palm origin towards the fingertips' centroid, pointing into the
    // object.
    const Vector3 approach = centroid.normalized();
    const double roll = 2 * std::numbers::pi * u01(gen);
    R = Eigen::AngleAxisd(roll, out).toRotationMatrix() * rotation_between(approach, -out);
    // March in from outside along -out to the surface.
    const Vector3 center = bounds_.center();
    Vector3 p = center + out * (bounds_.sizes().norm());
    for (int it = 0; it < 64; ++it) {
      const double d = object_->distance(p);
      if (d < 1e-4) break;
      p -= out * d;
    }
    t = p - R * centroid;
  }
  Variables x{};
  const Vector3 r = so3_log(R);
  for (int k = 0; k < 3; ++k) {
    x[k] = t(k);
    x[3 + k] = r(k);
  }
  for (int j = 0; j < kNumJoints; ++j) x[6 + j] = q(j);
  warm_start(problem, act, x);
  return x;
}

template <typename Object, typename Hand, typename Exact>
void FunctionalGraspSynthesizer<Object, Hand, Exact>::warm_start(Problem& problem, Finger act,
                                                                 Variables& x) const {
  constexpr int n_res = 3 * Hand::kNumFingers;
  Eigen::Matrix<double, n_res, kNumVariables> J;
  Eigen::Matrix<double, n_res, 1> r;
  for (int it = 0; it < 30; ++it) {
    problem.update(x.data());
    for (int f = 0; f < Hand::kNumFingers; ++f) {
      const Vector3 p = problem.tip_position(f);
      Vector3 target;
      if (actuation_ && f == static_cast<int>(act))
        target = actuation_->p_act_object;
      else
        target = p - object_->distance(p) * object_->gradient(p);
      r.template segment<3>(3 * f) = target - p;
      J.template middleRows<3>(3 * f) = problem.tip_jacobian(f);
    }
    if (r.norm() < 1e-4) break;
    const Eigen::Matrix<double, n_res, n_res> JJt =
        J * J.transpose() + 1e-4 * Eigen::Matrix<double, n_res, n_res>::Identity();
    const Eigen::Matrix<double, kNumVariables, 1> dx = J.transpose() * JJt.ldlt().solve(r);
    const double scale = std::min(
        1.0,
        0.05 / std::max(1e-12, dx.template head<6>().norm() +
                                   0.2 * dx.template tail<kNumJoints>().cwiseAbs().maxCoeff()));
    for (int k = 0; k < kNumVariables; ++k) x[k] += scale * dx(k);
    for (int j = 0; j < kNumJoints; ++j)
      x[6 + j] =
          std::clamp(x[6 + j], hand_->tree().lower_limits()(j), hand_->tree().upper_limits()(j));
  }
}

}  // namespace codex
