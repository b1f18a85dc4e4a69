// The min-weight linear program of FRoGGeR (Li et al., IROS 2023), solved exactly:
//
//   l*(W) = max_{alpha, l} l   s.t.  W alpha = 0,  1' alpha = 1,  alpha >= l 1,      W in R^{6 x
//   m}.
//
// How it is solved. Eliminating the normalisation from the LP's dual gives a problem in six free
// variables with an interior starting point:
//
//   l* = 1/m + min_y c'y   s.t.  (w_j - c)' y <= 1/m  (j = 1..m),   c = W 1 / m (the mean wrench),
//
// whose Lagrange multipliers lambda_j >= 0 give back the primal: l* = (1 - sum lambda) / m and
// alpha_j = lambda_j + l*. y is the multiplier of W alpha = 0 in the primal's Lagrangian, so
// dl*/dW = y alpha' wherever the optimum is unique (see gradient() below).
//
// The dual problem is solved by the simplex method in inequality form: a basis of six rows,
// starting from six fictitious "free-variable" rows e_q (which leave the basis and never return),
// with the basis inverse kept by rank-one updates and refactorised periodically and before the
// answer is reported when needed. Pricing is Dantzig's rule; after repeated degenerate (zero-length)
// steps it switches to Bland's rule, which cannot cycle. At the optimum the basis equations
// (B y = rhs, B' lambda = -c) are checked with the updated inverse; when they hold to 1e-13
// (relative) the answer is reported as is, otherwise it is re-derived from a fresh factorisation of
// the final basis and priced again. Either way it satisfies primal feasibility, dual feasibility and
// complementary slackness to ~1e-12 (the tests check the certificate to 1e-9).
//
// Rows of W are scaled to unit RMS internally; l* is invariant to any invertible linear map of
// wrench space (W -> D W), so this changes nothing but the conditioning.
//
// MinWeightSolver keeps its workspace between calls: solving problems of one size does not
// allocate. One solver per thread.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>

namespace codex {

enum class LpStatus {
  kOptimal,         // solved; l_star is exact
  kInfeasible,      // no alpha with W alpha = 0 and 1'alpha = 1 exists: l_star = -infinity
  kIterationLimit,  // not solved within Options::max_iterations (should not happen; reported
                    // honestly)
};

inline const char* to_string(LpStatus s) {
  switch (s) {
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kIterationLimit:
      return "iteration_limit";
  }
  return "unknown";
}

struct MinWeightSolution {
  LpStatus status = LpStatus::kInfeasible;
  double l_star = -std::numeric_limits<double>::infinity();  // <= 1/m; -inf when infeasible
  double l_bar = -std::numeric_limits<double>::infinity();   // m * l_star, in [.., 1]
  // Force closure: l* > 0 and the primitive wrenches span R^6. (l* > 0 alone is not enough: two
  // antipodal contacts have l* = 1/m yet cannot resist torque about their common axis.)
  bool in_force_closure = false;
  bool full_rank = false;  // the primitive wrenches span R^6
  int iterations = 0;
};

class MinWeightSolver {
 public:
  using WrenchMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;

  struct Options {
    // Safety net; the simplex typically needs 6 + a few pivots. 0 = 200 + 20 m.
    int max_iterations = 0;
    // Relative tolerances on the scaled problem (rows of W at unit RMS).
    double pivot_tolerance = 1e-11;  // smallest ratio-test pivot accepted
    double dual_tolerance = 1e-12;   // multipliers above -tol count as non-negative
    // l_bar above this counts as l* > 0 for the force-closure verdict.
    double force_closure_tolerance = 1e-9;
  };

  MinWeightSolver() = default;
  explicit MinWeightSolver(Options options) : options_(options) {}

  // Solves the LP for W (6 x m, m >= 1, finite). The returned reference stays valid until the next
  // solve. Throws codex::Error for an empty or non-finite W.
  const MinWeightSolution& solve(const Eigen::Ref<const WrenchMatrix>& W);
  // The last solve's result (what solve returned).
  const MinWeightSolution& solution() const { return solution_; }

  // Optimal weights alpha (m); alpha_j = l* for every j outside the basis.
  const Eigen::VectorXd& alpha() const { return alpha_; }
  // Multiplier y of W alpha = 0 (original, unscaled wrench coordinates).
  const Vector6& dual() const { return y_; }
  // Multiplier z of 1'alpha = 1; at the optimum z = l* and mu_j = z - w_j'y >= 0 with sum mu = 1.
  double dual_offset() const { return z_; }
  // Primitive-wrench indices in the final basis: the weights that may exceed l* (at most six; the
  // bound alpha_j >= l is active for all others). -1 marks a basis slot still held by a free row,
  // which happens only when the wrenches do not span R^6 or the optimum is not a vertex.
  std::span<const int> basis() const { return {basis_index_.data(), basis_index_.size()}; }

  // dl*/dW = y alpha' (6 x m), the LP's sensitivity at the optimal basis. It is the exact
  // derivative where the primal and dual optima are unique (a non-degenerate vertex). At non-smooth
  // points (degenerate vertices, ties) l* has only directional derivatives and this is the gradient
  // of the smooth piece selected by the final basis. Zero when the LP is infeasible.
  void gradient(Eigen::Ref<WrenchMatrix> dl_dW) const {
    if (solution_.status == LpStatus::kInfeasible) {
      dl_dW.setZero();
      return;
    }
    dl_dW.noalias() = y_ * alpha_.transpose();
  }

  const Options& options() const { return options_; }

 private:
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  static constexpr int kFree = -1;

  void resize(Eigen::Index m) {
    if (A_.cols() == m) return;
    A_.resize(6, m);
    slack_.resize(m);
    step_.resize(m);
    alpha_.resize(m);
    in_basis_.assign(static_cast<std::size_t>(m), false);
  }

  Vector6 basis_row(int slot) const {
    return basis_[slot] >= 0 ? Vector6(A_.col(basis_[slot])) : Vector6(Vector6::Unit(slot));
  }

  // Binv from scratch, then y from the basis rows (real rows tight at 1, free rows keep y's value),
  // then the slacks.
  bool refactor() {
    Matrix6 B;
    Vector6 rhs;
    for (int s = 0; s < 6; ++s) {
      B.row(s) = basis_row(s).transpose();
      rhs(s) = basis_[s] >= 0 ? 1.0 : ys_(s);
    }
    if (!invert_basis(B, Binv_)) return false;
    ys_.noalias() = Binv_ * rhs;
    slack_.noalias() = A_.transpose() * ys_;  // a_j'y, then 1 - a_j'y below (no temporary)
    slack_.array() = 1.0 - slack_.array();
    return true;
  }

  // Whether the current y and multipliers solve the basis equations B y = rhs and B' lambda = -c
  // to rounding (1e-13 relative): then the rank-one-updated inverse is as good as a fresh one and
  // the answer is reported without refactorising.
  bool basis_equations_hold() const {
    Vector6 r_y, r_lambda = c_;
    double scale_y = 1.0, scale_lambda = std::max(1.0, c_.cwiseAbs().maxCoeff());
    for (int s = 0; s < 6; ++s) {
      if (basis_[s] >= 0) {
        const auto a = A_.col(basis_[s]);
        r_y(s) = a.dot(ys_) - 1.0;
        r_lambda.noalias() += lambda_(s) * a;
        const double a_max = a.cwiseAbs().maxCoeff();
        scale_y = std::max(scale_y, a_max * ys_.cwiseAbs().maxCoeff());
        scale_lambda = std::max(scale_lambda, a_max * std::abs(lambda_(s)));
      } else {
        r_y(s) = 0.0;  // a free row e_s holds y_s at its own value
        r_lambda(s) += lambda_(s);
      }
    }
    return r_y.cwiseAbs().maxCoeff() <= 1e-13 * scale_y &&
           r_lambda.cwiseAbs().maxCoeff() <= 1e-13 * scale_lambda;
  }

  // Gauss–Jordan inversion of the 6 x 6 basis with partial pivoting (the pivots are those of
  // PartialPivLU). Partial pivoting suffices: the ratio test only admits rows with a pivot above
  // tolerance, so the basis is well-conditioned; a vanishing pivot still reports failure. Written out
  // for the fixed size because Eigen's generic LU inverse spends most of its time in blocked-kernel
  // set-up at 6 x 6.
  static bool invert_basis(const Matrix6& B, Matrix6& inverse) {
    Matrix6 a = B;
    inverse.setIdentity();
    double min_pivot = std::numeric_limits<double>::infinity(), max_pivot = 0.0;
    for (int k = 0; k < 6; ++k) {
      int p = k;
      double best = std::abs(a(k, k));
      for (int r = k + 1; r < 6; ++r)
        if (std::abs(a(r, k)) > best) {
          best = std::abs(a(r, k));
          p = r;
        }
      min_pivot = std::min(min_pivot, best);
      max_pivot = std::max(max_pivot, best);
      if (!(best > 0.0)) return false;
      if (p != k) {
        a.row(p).swap(a.row(k));
        inverse.row(p).swap(inverse.row(k));
      }
      const double inv_pivot = 1.0 / a(k, k);
      a.row(k) *= inv_pivot;
      inverse.row(k) *= inv_pivot;
      for (int r = 0; r < 6; ++r) {
        if (r == k) continue;
        const double f = a(r, k);
        if (f == 0.0) continue;
        a.row(r) -= f * a.row(k);
        inverse.row(r) -= f * inverse.row(k);
      }
    }
    return min_pivot > 1e-14 * std::max(1.0, max_pivot);
  }

  Options options_;
  MinWeightSolution solution_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> A_;  // scaled, centred constraint rows a_j as columns
  Vector6 row_scale_ = Vector6::Ones();
  Vector6 c_ = Vector6::Zero();   // objective (scaled mean wrench)
  Vector6 ys_ = Vector6::Zero();  // dual iterate in scaled coordinates, constraints a_j'y <= 1
  Matrix6 Binv_ = Matrix6::Identity();
  std::array<int, 6>
      basis_{};  // per slot: constraint index, or kFree for the fictitious row e_slot
  std::array<int, 6> basis_index_{};
  std::vector<bool> in_basis_;
  Eigen::VectorXd slack_, step_, alpha_;
  Vector6 lambda_ = Vector6::Zero();
  Vector6 y_ = Vector6::Zero();
  double z_ = 0.0;
};

inline const MinWeightSolution& MinWeightSolver::solve(const Eigen::Ref<const WrenchMatrix>& W) {
  const Eigen::Index m = W.cols();
  if (m < 1) detail::throw_bad_argument("W", "(6 x 0)", "must have at least one column");
  if (!W.allFinite()) {
    for (Eigen::Index j = 0; j < m; ++j)
      if (!W.col(j).allFinite())
        detail::throw_bad_argument("W.col(" + std::to_string(j) + ")",
                                   detail::format_value(W.col(j)), "must be finite");
  }
  resize(m);
  solution_ = MinWeightSolution{};
  const double inv_m = 1.0 / static_cast<double>(m);

  // Scale rows to unit RMS, centre the columns on the mean wrench.
  for (int r = 0; r < 6; ++r) {
    const double rms = std::sqrt(W.row(r).squaredNorm() * inv_m);
    row_scale_(r) = rms > 0.0 ? 1.0 / rms : 1.0;
  }
  A_.noalias() = row_scale_.asDiagonal() * W;
  c_ = A_.rowwise().sum() * inv_m;
  A_.colwise() -= c_;

  ys_.setZero();
  Binv_.setIdentity();
  basis_.fill(kFree);
  std::fill(in_basis_.begin(), in_basis_.end(), false);
  slack_.setOnes();

  const int max_iterations =
      options_.max_iterations > 0 ? options_.max_iterations : 200 + 20 * static_cast<int>(m);
  const double ptol = options_.pivot_tolerance;
  const double dtol = options_.dual_tolerance * std::max(1.0, c_.norm());
  bool bland = false;
  int degenerate_steps = 0;
  int since_refactor = 0;
  int refinements = 0;
  int iteration = 0;
  LpStatus status = LpStatus::kIterationLimit;

  for (; iteration < max_iterations; ++iteration) {
    lambda_.noalias() = -(Binv_.transpose() * c_);

    // Pricing: a free row with a nonzero multiplier leaves first (towards a vertex); then a real
    // row with a negative multiplier. Dantzig picks the largest violation, Bland the lowest index.
    int leave = -1;
    double direction_sign = 1.0;
    double best = 0.0;
    for (int s = 0; s < 6; ++s) {
      if (basis_[s] != kFree) continue;
      const double v = std::abs(lambda_(s));
      if (v > dtol && (leave < 0 || (!bland && v > best))) {
        leave = s;
        best = v;
        if (bland) break;
      }
    }
    if (leave >= 0) {
      direction_sign = lambda_(leave) > 0.0 ? -1.0 : 1.0;
    } else {
      for (int s = 0; s < 6; ++s) {
        if (basis_[s] == kFree || !(lambda_(s) < -dtol)) continue;
        if (leave < 0 || (bland ? basis_[s] < basis_[leave] : lambda_(s) < best)) {
          leave = s;
          best = lambda_(s);
        }
      }
    }

    if (leave < 0) {
      // Optimal for the current (updated) inverse. Accept when the basis equations hold to
      // rounding; otherwise confirm on a fresh factorisation before reporting.
      if (since_refactor == 0 || refinements >= 3 || basis_equations_hold()) {
        status = LpStatus::kOptimal;
        break;
      }
      ++refinements;
      since_refactor = 0;
      if (!refactor()) {
        status = LpStatus::kIterationLimit;
        break;
      }
      continue;
    }

    // Edge direction: keeps the other basis rows tight, moves row `leave` inwards (c'd < 0).
    const Vector6 d = -direction_sign * Binv_.col(leave);
    step_.noalias() = A_.transpose() * d;

    // Ratio test over rows outside the basis; near-ties go to the larger pivot (stability), or the
    // lowest index under Bland's rule.
    int enter = -1;
    double t_min = std::numeric_limits<double>::infinity();
    double pivot = 0.0;
    for (Eigen::Index j = 0; j < m; ++j) {
      const double v = step_(j);
      if (!(v > ptol)) continue;
      const double s = std::max(slack_(j), 0.0);
      // Rows whose step length is clearly above the best so far are skipped without the division
      // (the bound is looser than the tie test below, so no decision changes).
      if (s > (t_min + 2e-12 * std::max(1.0, t_min)) * v) continue;
      if (in_basis_[static_cast<std::size_t>(j)]) continue;
      const double t = s / v;
      const double tie = 1e-12 * std::max(1.0, t_min);
      if (t < t_min - tie || (std::abs(t - t_min) <= tie && !bland && v > pivot)) {
        enter = static_cast<int>(j);
        t_min = t;
        pivot = v;
      }
    }
    if (enter < 0) {
      // c'y decreases without bound: the primal has no feasible alpha.
      status = LpStatus::kInfeasible;
      break;
    }

    ys_ += t_min * d;
    slack_ -= t_min * step_;
    slack_(enter) = 0.0;

    // Sherman–Morrison update of Binv for replacing row `leave` with a_enter.
    Eigen::Matrix<double, 1, 6> delta = A_.col(enter).transpose() * Binv_;
    const double denom = delta(leave);  // a_enter' Binv e_leave, equals -v / sign: nonzero
    delta(leave) -= 1.0;
    const Vector6 col = Binv_.col(leave) / denom;
    for (int k = 0; k < 6; ++k) Binv_.col(k) -= delta(k) * col;
    if (basis_[leave] >= 0) in_basis_[static_cast<std::size_t>(basis_[leave])] = false;
    basis_[leave] = enter;
    in_basis_[static_cast<std::size_t>(enter)] = true;

    if (t_min <= 1e-14) {
      if (++degenerate_steps > 12) bland = true;
    }
    if (++since_refactor >= 24) {
      since_refactor = 0;
      if (!refactor()) {
        status = LpStatus::kIterationLimit;
        break;
      }
    }
  }
  solution_.iterations = iteration;
  solution_.status = status;

  if (status != LpStatus::kOptimal) {
    alpha_.setZero();
    y_.setZero();
    z_ = 0.0;
    for (int s = 0; s < 6; ++s) basis_index_[s] = basis_[s];
    return solution_;
  }

  // Primal from the multipliers: l* = (1 - sum lambda) / m, alpha_j = lambda_j + l* in the basis.
  double lambda_sum = 0.0;
  for (int s = 0; s < 6; ++s)
    if (basis_[s] >= 0) lambda_sum += lambda_(s);
  const double l_star = (1.0 - lambda_sum) * inv_m;
  alpha_.setConstant(l_star);
  for (int s = 0; s < 6; ++s) {
    basis_index_[s] = basis_[s];
    if (basis_[s] >= 0) alpha_(basis_[s]) += lambda_(s);
  }
  // Back to the original wrench coordinates: the scaled problem's constraint is m * (a_j'y) <= 1.
  y_ = row_scale_.cwiseProduct(ys_) * inv_m;
  z_ = (1.0 + W.rowwise().sum().dot(y_)) * inv_m;  // 1'W'y without an m-vector temporary

  // Rank: free rows left in the basis span the null space of the real basis rows; the wrenches span
  // R^6 only if every combination of those directions is seen by some a_j.
  int n_free = 0;
  for (int s = 0; s < 6; ++s) n_free += basis_[s] == kFree;
  bool full_rank = true;
  if (n_free > 0) {
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> D(6, n_free);
    for (int s = 0, k = 0; s < 6; ++s)
      if (basis_[s] == kFree) D.col(k++) = Binv_.col(s).normalized();
    const Matrix6 gram_a = A_ * A_.transpose();
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> G =
        D.transpose() * gram_a * D;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>>
        eig(G, Eigen::EigenvaluesOnly);
    full_rank = eig.eigenvalues().minCoeff() > 1e-10 * std::max(1.0, gram_a.trace());
  }
  solution_.l_star = l_star;
  solution_.l_bar = l_star * static_cast<double>(m);
  solution_.full_rank = full_rank;
  solution_.in_force_closure = full_rank && solution_.l_bar > options_.force_closure_tolerance;
  return solution_;
}

// One-shot convenience: solves with a thread-local solver (no allocation after the first call of a
// size on a thread) and returns the solution. Use MinWeightSolver directly for alpha, y and
// gradients.
inline MinWeightSolution min_weight_metric(
    const Eigen::Ref<const MinWeightSolver::WrenchMatrix>& W) {
  thread_local MinWeightSolver solver;
  return solver.solve(W);
}

}  // namespace codex
