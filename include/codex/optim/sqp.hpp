// Sequential quadratic programming for smooth problems with inequality constraints and bounds,
//
//   minimise f(x)   s.t.  c(x) <= 0 (m constraints),   lo <= x <= hi,     x in R^N,
//
// after Kraft's SLSQP (D. Kraft, "A software package for sequential quadratic programming",
// DFVLR-FB 88-28, 1988; the algorithm NLopt's NLOPT_LD_SLSQP runs), with its quadratic
// subproblem solved by the dual active-set method (codex/optim/dual_active_set_qp.hpp) instead of
// Kraft's least-squares route (LSQ -> LSEI -> LSI -> LDP -> NNLS over all constraint and bound
// rows). The steps:
//   1. the QP  min 1/2 d'Bd + g'd  s.t.  c + A d <= 0,  lo - x <= d <= hi - x  (A = dc/dx);
//      when its linearisation is inconsistent, Kraft's augmented QP with one more variable
//      delta in [0, 1] relaxing the violated rows, c + A d - delta max(c, 0) <= 0, at the cost
//      rho delta^2 / 2 (rho = 100, times 10 up to five times while delta stays at 1; Kraft's
//      SLSQP multiplies rho only while the augmented problem is itself inconsistent, and takes
//      its first solution whatever delta is: a deviation whose cost is measured in
//      benchmarks/README.md ("codex's own SQP"); where the active rows pin delta, every larger
//      rho has the same minimiser, and the last rho's multipliers follow from the first solve by
//      DualActiveSetQp::raise_diagonal instead of five more solves);
//   2. an L1 merit function f + sum mu_j max(c_j, 0) with Kraft's penalty update
//      mu_j = max(lambda_j, (mu_j + lambda_j) / 2) from the QP's multipliers, and his Armijo line
//      search (accept when the merit falls by a tenth of its predicted decrease, else shrink by
//      the minimiser of the quadratic model, at least to 0.1, at most ten times). Optionally
//      (SqpOptions::nonmonotone_memory = M > 1) the test is Grippo, Lampariello and Lucidi's
//      non-monotone one ("A nonmonotone line search technique for Newton's method", SIAM J.
//      Numer. Anal. 23(4), 1986): the merit must fall that far below the largest merit of the
//      last M accepted points, each recomputed with the current weights mu, instead of below
//      the current point's; M = 1, the default, is Kraft's test exactly;
//   3. a BFGS update of B with Powell's damping (B stays positive definite); B = I initially,
//      after a search direction that is not a descent direction of the merit, and after a QP
//      that rounding defeated (B grown too ill-conditioned) — five resets at most, as Kraft's.
// Optionally (SqpOptions::step_regularisation, a codex addition; off by default, which is Kraft's
// iteration exactly) the QP's Hessian is B + sigma I, with sigma adapted from the line search the
// way a trust-region radius is from its ratio test: after a full step is accepted sigma falls to a
// quarter, and after the search had to shrink the step to a fraction t of d sigma rises to at
// least kappa / (5 t), kappa = d'(B + sigma I)d / d'd, so that the next step is about five times
// as long as the one accepted. This is the Levenberg-Marquardt form of a trust region (the
// minimiser of the model over |d| <= Delta solves (B + sigma I) d = -g for some sigma >= 0: Moré
// and Sorensen, "Computing a trust region step", SIAM J. Sci. Stat. Comput. 4(3), 1983; Nocedal
// and Wright, Numerical Optimization, 2nd ed., Thm. 4.1). It matters where B keeps proposing steps
// far longer than the merit allows (in grasp synthesis the full step was rejected at 94 % of
// iterations and the accepted fraction fell to 1e-4..1e-8 while the QP step stayed ~1 rad, since
// the constraint and l* gradients jump). The constraints' linearisation is unchanged, so a
// consistent QP stays consistent. A step that is small only because sigma is large is not taken
// as convergence: sigma is set to 0 and the iteration goes on, at most
// SqpOptions::regularisation_resets times (after which small steps stop the run as usual).
// Stopping follows NLopt's SLSQP wrapper as codex used it: after every line search, when no
// coordinate moved by more than xtol_rel times its magnitude (and before one, when the QP's step
// from a consistent linearisation is that small: a KKT point); after max_evaluations
// evaluations; or after time_limit_s. The point returned is the best one evaluated: the lowest
// objective among the feasible ones (every c_j <= feasibility_tolerance), else the least
// infeasible (as NLopt's current SLSQP wrapper does).
//
// The problem is evaluated through the same two calls NLopt's callbacks make,
//   double objective(const double* x, double* grad /* may be null */);
//   void constraints(const double* x, double* c, double* jac /* row-major m x N, may be null */);
//   int num_constraints() const;
// and the solver asks for gradients only where it uses them: at the point each line search
// accepts. Its trial points are evaluated without (in synthesis the full step is rarely accepted,
// so a gradient there was mostly wasted); the problem is expected to keep what it computed at x
// (the kinematics, in synthesis) for the gradient call that follows at the same x. Each
// objective-and-constraints call pair, that gradient call included, counts as one evaluation
// against max_evaluations.
//
// Sizes: N is compile-time; the constraint rows are dynamic and kept between solves, so a solver
// reused on problems of one shape allocates nothing. One solver per thread.
#pragma once

#include <codex/error.hpp>
#include <codex/optim/dual_active_set_qp.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

namespace codex {

struct SqpOptions {
  int max_evaluations = 1000;
  double xtol_rel = 1e-6;
  double time_limit_s = std::numeric_limits<double>::infinity();
  double feasibility_tolerance = 1e-6;  // c_j <= this counts as satisfied
  int max_hessian_resets = 5;           // Kraft's limit
  int max_line_search_steps = 10;       // Kraft's limit
  // How many accepted points the Armijo test compares against (the largest of their merits):
  // 1 is Kraft's monotone test; larger values let the merit rise for a while, which helps where
  // constraint curvature forces short steps. In synthesis, 5 ended more restarts feasible (63 ->
  // 72 % over eight objects) but each restart ran longer, so the time per feasible candidate
  // rose on some objects and fell on others (benchmarks/README.md). At most
  // kMaxNonmonotoneMemory.
  int nonmonotone_memory = 1;
  static constexpr int kMaxNonmonotoneMemory = 100;
  // The adaptive regularisation B + sigma I of the QP's Hessian (see the top of this header);
  // false is Kraft's iteration. In synthesis, with one reset, it cut the instructions per
  // feasible candidate 45-65 % on four of five objects at about the same restart success, but the
  // candidates' l_bar was lower; with no limit on resets, success rose 62 -> 81 % at Kraft's cost
  // (benchmarks/README.md, "A regularised QP step in codex SQP").
  bool step_regularisation = false;
  // How many times a step made small by sigma is answered by setting sigma to 0 and going on
  // rather than by stopping; -1 for no limit (the run then ends on a small unregularised step or
  // on max_evaluations). More resets polish the optimum further at the cost of evaluations.
  int regularisation_resets = 1;
};

enum class SqpStatus {
  kXtolReached,     // converged: the last step moved no coordinate by more than xtol_rel
  kMaxEvaluations,  // stopped after SqpOptions::max_evaluations
  kTimeLimit,       // stopped after SqpOptions::time_limit_s
  kNoDescent,       // the search direction stayed uphill for the merit after every BFGS reset
  kQpFailed,        // the quadratic subproblem failed again after every BFGS reset
  kNonFinite,       // the problem returned a non-finite value or gradient
};

inline const char* to_string(SqpStatus s) {
  switch (s) {
    case SqpStatus::kXtolReached:
      return "xtol_reached";
    case SqpStatus::kMaxEvaluations:
      return "max_evaluations";
    case SqpStatus::kTimeLimit:
      return "time_limit";
    case SqpStatus::kNoDescent:
      return "no_descent";
    case SqpStatus::kQpFailed:
      return "qp_failed";
    case SqpStatus::kNonFinite:
      return "non_finite";
  }
  return "?";
}

namespace detail {

// The Cholesky factor F of L L' + sigma I (L lower triangular, sigma >= 0), without forming the
// product: column j of L L' is sum_{i <= j} L(j, i) L.col(i) (L's zeros above its diagonal make
// that the whole symmetric column), and F is built left-looking from it, F.col(j) = (column j -
// sum_{k < j} F(j, k) F.col(k)) / sqrt(pivot) with the rows above j zeroed. Every operation is on
// a whole fixed-size column, which Eigen vectorises without the set-up cost of variable-length
// segments: for N = 22, 23k instructions against 34k for the lower triangle of the product plus
// Eigen's LLT (a microbenchmark in benchmarks/README.md). False, with F partly written, when a
// pivot is not positive (rounding; not for sigma > 0 in exact arithmetic).
template <int N>
bool regularised_cholesky_factor(const Eigen::Matrix<double, N, N>& L, double sigma,
                                 Eigen::Matrix<double, N, N>& F) {
  using Vector = Eigen::Matrix<double, N, 1>;
  for (int j = 0; j < N; ++j) {
    Vector v = L(j, 0) * L.col(0);
    for (int i = 1; i <= j; ++i) v += L(j, i) * L.col(i);
    v(j) += sigma;
    for (int k = 0; k < j; ++k) v -= F(j, k) * F.col(k);
    const double pivot = v(j);
    if (!(pivot > 0) || !std::isfinite(pivot)) return false;
    v *= 1.0 / std::sqrt(pivot);
    v.head(j).setZero();
    F.col(j) = v;
  }
  return true;
}

// The BFGS update B+ = B + yy'/(s'y) - Bs s'B/(s'Bs) of B = LL' applied to the lower-triangular
// factor L in O(N^2), in the factored form of Dennis and Schnabel (Numerical Methods for
// Unconstrained Optimization, 1983, sec. 9.2 and Alg. A9.4.2): with v = sqrt(s'y / s'Bs) L's and
// u = (y - Lv) / (s'y), J = L + u v' satisfies JJ' = B+, and the QR factorisation J' = QR, updated
// from L' by Givens rotations, gives B+ = R'R. Positive definite whenever s'y > 0 (no downdate, so
// no cancellation); false, with L untouched, when s'y or s'Bs is not positive.
template <int N>
bool bfgs_update_cholesky_factor(Eigen::Matrix<double, N, N>& L, const Eigen::Matrix<double, N, 1>& s,
                                 const Eigen::Matrix<double, N, 1>& y) {
  using Vector = Eigen::Matrix<double, N, 1>;
  const Vector Lts = L.transpose() * s;
  const double sBs = Lts.squaredNorm(), sy = s.dot(y);
  if (!(sBs > 0) || !(sy > 0) || !std::isfinite(sy) || !std::isfinite(sBs)) return false;
  Vector v = std::sqrt(sy / sBs) * Lts;
  const Vector u = (y - L * v) / sy;
  // The rotations act on rows of R = J', which are columns of Rt = R' (column-major, so each
  // rotation is two contiguous columns, which Eigen vectorises; the same arithmetic per entry).
  Eigen::Matrix<double, N, N> Rt = L;
  const auto rotate = [&Rt](int i, int k, double c, double sn) {
    const Vector a = Rt.col(i);
    Rt.col(i) = c * a + sn * Rt.col(k);
    Rt.col(k) = -sn * a + c * Rt.col(k);
  };
  // Rotate v into its first entry (R becomes upper Hessenberg), add the rank one, and rotate R
  // back to triangular.
  for (int k = N - 1; k > 0; --k) {
    const double h = detail::givens_norm(v(k - 1), v(k));
    if (h == 0) continue;
    const double c = v(k - 1) / h, sn = v(k) / h;
    v(k - 1) = h;
    v(k) = 0;
    rotate(k - 1, k, c, sn);
  }
  Rt.col(0) += v(0) * u;
  for (int k = 0; k + 1 < N; ++k) {
    const double h = detail::givens_norm(Rt(k, k), Rt(k, k + 1));
    if (h == 0) continue;
    rotate(k, k + 1, Rt(k, k) / h, Rt(k, k + 1) / h);
    Rt(k, k + 1) = 0;
  }
  for (int i = 0; i < N; ++i)
    if (Rt(i, i) < 0) Rt.col(i) *= -1;
  if (!(Rt.diagonal().minCoeff() > 0) || !Rt.allFinite()) return false;
  L = Rt;
  return true;
}

// SqpOptions::nonmonotone_memory's range, for the solver and for options that forward it (name:
// the option as the caller spelled it).
inline void check_nonmonotone_memory(int memory, const char* name) {
  if (!(memory >= 1 && memory <= SqpOptions::kMaxNonmonotoneMemory))
    throw_bad_argument(name, std::to_string(memory),
                       "must be in [1, " + std::to_string(SqpOptions::kMaxNonmonotoneMemory) +
                           "] (1 is Kraft's monotone line search)");
}

inline void check_regularisation_resets(int resets, const char* name) {
  if (!(resets >= -1))
    throw_bad_argument(name, std::to_string(resets), "must be >= 0, or -1 for no limit");
}

// Whether every entry is finite, without a branch per entry: x * 0 is (+-)0 for finite x and NaN
// for an infinity or a NaN, and a NaN survives the sum (Eigen's allFinite compares entry by entry,
// and the Jacobian is checked at every accepted point).
template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return (m.derived().array() * 0.0).sum() == 0.0;
}

}  // namespace detail

template <int N>
class SqpSolver {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  struct Result {
    SqpStatus status = SqpStatus::kMaxEvaluations;
    double objective = std::numeric_limits<double>::infinity();
    double max_violation = std::numeric_limits<double>::infinity();  // max(0, max_j c_j) at x
    bool feasible = false;
    int evaluations = 0, iterations = 0, hessian_resets = 0;
    int backtracks = 0;             // trial points the line search rejected
    int regularisation_resets = 0;  // times sigma was set to 0 instead of stopping
    // A converged run (the step fell below xtol), as NLopt would report success.
    bool converged() const { return status == SqpStatus::kXtolReached; }
  };

  explicit SqpSolver(SqpOptions options = {}) : options_(options) {
    if (!(options_.max_evaluations >= 1))
      detail::throw_bad_argument("SqpOptions::max_evaluations",
                                 std::to_string(options_.max_evaluations), "must be >= 1");
    if (!(options_.xtol_rel >= 0))
      detail::throw_bad_argument("SqpOptions::xtol_rel", detail::format_value(options_.xtol_rel),
                                 "must be >= 0");
    detail::check_nonmonotone_memory(options_.nonmonotone_memory, "SqpOptions::nonmonotone_memory");
    detail::check_regularisation_resets(options_.regularisation_resets,
                                        "SqpOptions::regularisation_resets");
    history_f_.resize(options_.nonmonotone_memory);
  }
  const SqpOptions& options() const { return options_; }

  // Minimises from x (clamped into the bounds first); x holds the best point on return.
  template <typename Problem>
  Result minimize(Problem& problem, Vector& x, const Vector& lo, const Vector& hi) {
    const auto start = std::chrono::steady_clock::now();
    const int m = problem.num_constraints();
    resize(m);
    Result result;
    have_best_ = false;
    for (int k = 0; k < N; ++k) {
      if (!(lo(k) <= hi(k)))
        detail::throw_bad_argument("SqpSolver bounds", "[" + detail::format_value(lo(k)) + ", " +
                                                           detail::format_value(hi(k)) + "]",
                                   "need lo <= hi for every variable");
      x(k) = std::clamp(x(k), lo(k), hi(k));
    }
    // Current point (x, f, g, c, A) and the best one seen.
    double f = 0;
    if (!evaluate(problem, x, f, g_, c_, &A_, result)) return finish(result, x);
    consider_best(x, f, c_, result);
    reset_hessian();
    mu_.setZero();
    sigma_ = 0;
    regularisation_resets_left_ = options_.regularisation_resets;
    history_size_ = history_next_ = 0;
    remember_accepted(f);
    while (true) {
      // The search direction.
      double relax = 0;  // delta of the augmented QP (0: the linearisation was consistent)
      if (search_direction(lo - x, hi - x, relax) != QpStatus::kOptimal) {
        // The subproblem failed (the augmented one is always feasible, so this is rounding: the
        // quasi-Newton B has grown too ill-conditioned, as it does where constraint gradients
        // jump). Start B again from I.
        if (++result.hessian_resets > options_.max_hessian_resets) {
          result.status = SqpStatus::kQpFailed;
          return finish(result, x);
        }
        reset_hessian();
        continue;
      }
      ++result.iterations;
      // A QP step within xtol of zero from a consistent linearisation: x is a KKT point (the
      // relaxed test Kraft and NLopt apply where the merit's slope vanishes).
      if (relax == 0 && within_xtol(d_, x)) {
        if (drop_regularisation(result)) continue;  // small because of sigma: solve without it
        result.status = SqpStatus::kXtolReached;
        return finish(result, x);
      }
      for (int j = 0; j < m; ++j) mu_(j) = std::max(lambda_(j), 0.5 * (mu_(j) + lambda_(j)));
      const double penalty0 = penalty(c_);
      // Predicted change of the merit along d (Kraft's h3), negative for a descent direction.
      double predicted = g_.dot(d_) - penalty0 * (1 - relax);
      if (!(predicted < 0)) {
        if (++result.hessian_resets > options_.max_hessian_resets) {
          result.status = SqpStatus::kNoDescent;
          return finish(result, x);
        }
        reset_hessian();
        continue;
      }
      // Line search on the L1 merit.
      x0_ = x;
      g0_ = g_;
      A0_ = A_;
      const double merit0 = f + penalty0;
      // What the trial merit is tested against: merit0, or the largest merit of the last M
      // accepted points (merit0 among them) under the current weights.
      const double reference = reference_merit(merit0);
      Vector step = d_;
      double fraction = 1;  // of d taken
      bool full_step_accepted = false;
      for (int line = 1;; ++line) {
        x = (x0_ + step).cwiseMax(lo).cwiseMin(hi);
        // Value only (g_ is not written without A).
        if (!evaluate(problem, x, f, g_, c_, nullptr, result)) return finish(result, x);
        consider_best(x, f, c_, result);
        const double merit = f + penalty(c_);
        const double change = merit - merit0;  // the shrink factor models the merit from x0
        const bool sufficient = merit - reference <= predicted / 10;
        full_step_accepted = sufficient && line == 1;
        if (sufficient || line >= options_.max_line_search_steps) break;
        ++result.backtracks;
        if (stop_early(result, start)) return finish(result, x);
        const double alpha = std::max(predicted / (2 * (predicted - change)), 0.1);
        step *= alpha;
        fraction *= alpha;
        predicted *= alpha;
      }
      if (!evaluate(problem, x, f, g_, c_, &A_, result)) return finish(result, x);
      remember_accepted(f);
      if (options_.step_regularisation) adapt_regularisation(full_step_accepted, fraction);
      // Converged when no coordinate moved by more than xtol_rel of its size (unless only sigma
      // kept the step that small).
      if (within_xtol(x - x0_, x) && !drop_regularisation(result)) {
        result.status = SqpStatus::kXtolReached;
        return finish(result, x);
      }
      if (stop_early(result, start)) return finish(result, x);
      // Damped BFGS on the Lagrangian's gradient g + A' lambda.
      const Vector s = x - x0_;
      Vector y = (g_ - g0_) + (A_ - A0_).transpose() * lambda_;
      const Vector Bs = L_ * (L_.transpose() * s);
      const double sy = s.dot(y);
      const double sBs = s.dot(Bs);
      if (!(sBs > 0)) continue;
      if (sy < 0.2 * sBs) {
        const double theta = 0.8 * sBs / (sBs - sy);
        y = theta * y + (1 - theta) * Bs;  // now s'y = 0.2 s'Bs
      }
      // B + yy'/sy - Bs Bs'/sBs, on the Cholesky factor.
      if (!detail::bfgs_update_cholesky_factor(L_, s, y)) reset_hessian();
    }
  }

 private:
  using Rows = typename DualActiveSetQp<N>::Rows;
  using AugRows = typename DualActiveSetQp<N + 1>::Rows;

  void resize(int m) {
    if (history_c_.rows() != m || history_c_.cols() != options_.nonmonotone_memory)
      history_c_.resize(m, options_.nonmonotone_memory);
    if (A_.rows() == m) return;
    A_.resize(m, N);
    A0_.resize(m, N);
    C_.resize(m, N);
    C_aug_.resize(m, N + 1);
    c_.resize(m);
    lambda_.resize(m);
    mu_.resize(m);
  }

  template <typename Problem>
  bool evaluate(Problem& problem, const Vector& x, double& f, Vector& g, Eigen::VectorXd& c,
                Rows* A, Result& result) {
    if (result.evaluations >= options_.max_evaluations) {
      result.status = SqpStatus::kMaxEvaluations;
      return false;
    }
    ++result.evaluations;
    f = problem.objective(x.data(), A ? g.data() : nullptr);
    problem.constraints(x.data(), c.data(), A ? A->data() : nullptr);
    const bool finite = std::isfinite(f) && detail::all_finite(c) &&
                        (A == nullptr || (detail::all_finite(g) && detail::all_finite(*A)));
    if (!finite) result.status = SqpStatus::kNonFinite;
    return finite;
  }

  bool within_xtol(const Vector& step, const Vector& x) const {
    for (int k = 0; k < N; ++k)
      if (std::abs(step(k)) > options_.xtol_rel * std::abs(x(k))) return false;
    return true;
  }

  template <typename Constraints>
  double penalty(const Constraints& c) const {
    double p = 0;
    for (int j = 0; j < c.size(); ++j) p += mu_(j) * std::max(c(j), 0.0);
    return p;
  }

  // The non-monotone history: f and c of the last M accepted points (the current one included),
  // a ring buffer sized once.
  void remember_accepted(double f) {
    if (options_.nonmonotone_memory == 1) return;  // Kraft's test needs only the current point
    history_f_(history_next_) = f;
    history_c_.col(history_next_) = c_;
    history_next_ = (history_next_ + 1) % options_.nonmonotone_memory;
    history_size_ = std::min(history_size_ + 1, options_.nonmonotone_memory);
  }
  double reference_merit(double merit0) const {
    double reference = merit0;
    for (int k = 0; k < history_size_; ++k)
      reference = std::max(reference, history_f_(k) + penalty(history_c_.col(k)));
    return reference;
  }

  void consider_best(const Vector& x, double f, const Eigen::VectorXd& c, Result& result) {
    const double violation = c.size() ? std::max(0.0, c.maxCoeff()) : 0.0;
    const bool feasible = violation <= options_.feasibility_tolerance;
    const bool better = feasible ? (!result.feasible || f < result.objective)
                                 : (!result.feasible && violation < result.max_violation);
    if (have_best_ && !better) return;
    have_best_ = true;
    best_x_ = x;
    result.objective = f;
    result.max_violation = violation;
    result.feasible = feasible;
  }

  bool stop_early(Result& result, std::chrono::steady_clock::time_point start) const {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        options_.time_limit_s) {
      result.status = SqpStatus::kTimeLimit;
      return true;
    }
    return false;
  }

  // The QP for d (and lambda_); relax gets the augmented QP's delta when the plain one is
  // inconsistent.
  QpStatus search_direction(const Vector& dlo, const Vector& dhi, double& relax) {
    const int m = static_cast<int>(c_.size());
    C_ = -A_;  // c + A d <= 0  <=>  -A d >= c
    // The QP's Hessian: B, or B + sigma I by its Cholesky factor (fixed size, no allocation).
    const Matrix* factor = &L_;
    if (sigma_ > 0 && detail::regularised_cholesky_factor(L_, sigma_, regularised_))
      factor = &regularised_;
    const auto s = qp_.solve_factored(*factor, g_, C_, c_, dlo, dhi);
    if (s.status == QpStatus::kOptimal) {
      d_ = s.x;
      lambda_ = qp_.row_multipliers();
      relax = 0;
      return s.status;
    }
    if (s.status != QpStatus::kInfeasible) return s.status;
    // Kraft's augmented problem: delta in [0, 1] relaxes every violated row.
    // Its Hessian diag(B, rho) is given by its factor diag(L, sqrt(rho)).
    typename DualActiveSetQp<N + 1>::Matrix G = DualActiveSetQp<N + 1>::Matrix::Zero();
    G.template topLeftCorner<N, N>() = *factor;
    typename DualActiveSetQp<N + 1>::Vector a = DualActiveSetQp<N + 1>::Vector::Zero(), lo, hi;
    a.template head<N>() = g_;
    lo.template head<N>() = dlo;
    hi.template head<N>() = dhi;
    lo(N) = 0;
    hi(N) = 1;
    C_aug_.template leftCols<N>() = C_;
    for (int j = 0; j < m; ++j) C_aug_(j, N) = std::max(c_(j), 0.0);
    constexpr int kAttempts = 6;
    constexpr double kFirstRho = 100;
    constexpr double kLastRho = [] {  // the loop's rho at its last attempt (1e7)
      double r = kFirstRho;
      for (int i = 1; i < kAttempts; ++i) r *= 10;
      return r;
    }();
    double rho = kFirstRho;
    for (int attempt = 0; attempt < kAttempts; ++attempt, rho *= 10) {
      G(N, N) = std::sqrt(rho);
      auto t = qp_aug_.solve_factored(G, a, C_aug_, c_, lo, hi);
      if (t.status != QpStatus::kOptimal) return t.status;
      relax = t.x(N);
      // When the active rows pin delta (at 1: the rows violated at d = 0 cannot be reduced),
      // every larger rho has the same minimiser, so the last attempt's result, multipliers
      // included, follows from this one without solving the others (on the box, 164 of 211
      // inconsistent linearisations).
      if (relax < 1 - 1e-12 || attempt == kAttempts - 1 ||
          qp_aug_.raise_diagonal(N, kLastRho - rho, t)) {
        d_ = t.x.template head<N>();
        lambda_ = qp_aug_.row_multipliers();
        return QpStatus::kOptimal;
      }
    }
    return QpStatus::kIterationLimit;
  }


  // sigma after a line search that took the fraction of d_ (full_step: at the first trial).
  void adapt_regularisation(bool full_step, double fraction) {
    const double dd = d_.squaredNorm();
    if (!(dd > 0)) return;
    const double curvature_of_b = (L_.transpose() * d_).squaredNorm() / dd;  // d'Bd / d'd
    if (full_step) {
      sigma_ /= 4;
      if (sigma_ <= 1e-6 * curvature_of_b) sigma_ = 0;
    } else {
      // (B + sigma I)'s curvature along d over the next step's wanted length, five times the
      // accepted one (|d| falls as 1/sigma where sigma dominates).
      sigma_ = std::max(sigma_, (curvature_of_b + sigma_) / (5 * fraction));
    }
  }
  // Sets sigma to 0 when it is positive and resets are left; whether it did.
  bool drop_regularisation(Result& result) {
    if (!(sigma_ > 0) || regularisation_resets_left_ == 0) return false;
    if (regularisation_resets_left_ > 0) --regularisation_resets_left_;
    sigma_ = 0;
    ++result.regularisation_resets;
    return true;
  }

  Result& finish(Result& result, Vector& x) {
    if (have_best_) x = best_x_;
    return result;
  }

  SqpOptions options_;
  bool have_best_ = false;
  DualActiveSetQp<N> qp_;
  DualActiveSetQp<N + 1> qp_aug_;
  void reset_hessian() { L_.setIdentity(); }

  Matrix L_ = Matrix::Identity();  // the quasi-Newton Hessian B = L L', kept as its factor
  double sigma_ = 0;                // SqpOptions::step_regularisation's sigma
  int regularisation_resets_left_ = 0;
  Matrix regularised_;  // the Cholesky factor of B + sigma I
  Rows A_, A0_, C_;
  AugRows C_aug_;
  Eigen::VectorXd c_, lambda_, mu_;
  Eigen::VectorXd history_f_;  // nonmonotone_memory entries
  Eigen::MatrixXd history_c_;  // m x nonmonotone_memory
  int history_size_ = 0, history_next_ = 0;
  Vector g_ = Vector::Zero(), g0_ = Vector::Zero(), d_ = Vector::Zero(),
         x0_ = Vector::Zero(), best_x_ = Vector::Zero();
};

}  // namespace codex
