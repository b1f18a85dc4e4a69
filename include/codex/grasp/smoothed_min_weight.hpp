// The min-weight metric with its kinks smoothed by a logarithmic barrier, for optimisers that
// maximise l*:
//
//   V(W) = max_{alpha, l}  l + tau sum_j log(alpha_j - l)   s.t.  W alpha = 0,  1'alpha = 1,
//   tau = kappa / m   (W in R^{6 x m}, kappa > 0 dimensionless).
//
// Why. l*(W) is the value of a linear program (min_weight_lp.hpp): piecewise smooth in W, with a
// gradient that jumps wherever the optimal basis changes, and the optima of grasp synthesis sit on
// such kinks (in most directions l*'s second differences there scale like a kink's; measured in
// benchmarks/README.md, "The l* objective smoothed by a barrier"). A quasi-Newton SQP method models
// l* as smooth and stalls there. The barrier problem is strictly concave in (alpha, l), so its
// maximiser is unique, lies on the LP's central path, and V is smooth (analytic) in W. Its l,
// l_tau, is within the central path's duality gap of l*:  l* - m tau = l* - kappa <= l_tau <= l*.
// V itself is l_tau + tau sum log(alpha_j - l_tau) (below l_tau when the gaps alpha_j - l_tau are
// below 1, as they are here).
//
// Gradient (envelope theorem): dV/dW = y alpha' at the maximiser, y = -lambda with lambda the
// multiplier of W alpha = 0: the LP's form (dl*/dW = y alpha'), so MinWeightMetric chains it to
// contact positions and normals the same way (min_weight.hpp).
//
// How it is solved. Newton's method in s = alpha - l 1 (> 0) and l, with a fraction-to-boundary
// rule and an Armijo line search outside the quadratic region, started either on the constraints
// (the LP's optimum with l lowered by a fraction of kappa, which keeps W alpha = 0 and 1'alpha = 1)
// or, given the LP's bound multipliers, at the central path's first-order guess off them, which
// the first full step brings onto them (MinWeightMetric's choice: ~7 steps on 4-contact grasps
// against ~8). s enters the objective through a diagonal Hessian tau / s^2 and l linearly, so each
// step eliminates s and solves one 7 x 7 system for the multipliers of [W alpha = 0; 1'alpha = 1]
// and a scalar for the step in l: O(28 m) per step (S's lower triangle as the sum of the columns'
// outer products, tabulated once per call, weighted by d, then a 7 x 7 Cholesky factorisation
// written out in fixed-size loops). The workspace is kept between calls: solving
// problems of one size does not allocate. One solver per thread.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace codex {

struct SmoothedMinWeightSolution {
  bool converged = false;  // Newton's decrement fell below Options::tolerance within the iterations
  double value = -std::numeric_limits<double>::infinity();  // V
  double l = -std::numeric_limits<double>::infinity();      // l_tau, within kappa below l*
  int iterations = 0;
};

class SmoothedMinWeightSolver {
 public:
  using WrenchMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;

  struct Options {
    int max_iterations = 50;
    // Stop when Newton's decrement over tau, lambda^2 (scale-free: the barrier objective over tau
    // is self-concordant), is at most this. The objective is then within tau lambda^2 / 2 of its
    // maximum and the stationarity conditions hold to about lambda relative; the rounding floor
    // of lambda^2 is about m 1e-16.
    double tolerance = 1e-14;
  };

  SmoothedMinWeightSolver() = default;
  explicit SmoothedMinWeightSolver(Options options) : options_(options) {}

  // Maximises the barrier problem for W (6 x m) with tau = kappa / m, from the weights alpha0 of a
  // point with W alpha0 = 0 and 1'alpha0 = 1 and its least weight l0 (the LP's optimum, or a
  // previous maximiser). Throws codex::Error for kappa not > 0 or finite, or mismatched sizes.
  //
  // With the LP's bound multipliers mu (mu_j = z - w_j'y >= 0, summing to 1; null for none) the
  // start is instead the central path's first-order guess, s_j = alpha0_j - l0 + tau / max(mu_j,
  // 0.05) at l = l0, which is off the constraints; the first full Newton step puts it on them
  // (the infeasible-start Newton method, Boyd and Vandenberghe 10.3), usually in fewer steps.
  const SmoothedMinWeightSolution& solve(const Eigen::Ref<const WrenchMatrix>& W,
                                         const Eigen::VectorXd& alpha0, double l0, double kappa,
                                         const Eigen::VectorXd* bound_multipliers = nullptr) {
    const Eigen::Index m = W.cols();
    if (!(kappa > 0) || !std::isfinite(kappa))
      throw Error("SmoothedMinWeightSolver::solve: kappa = " + std::to_string(kappa) +
                  "; it must be a finite number > 0 (the barrier weight, tau = kappa / m)");
    if (m < 1 || alpha0.size() != m)
      throw Error("SmoothedMinWeightSolver::solve: W has " + std::to_string(m) +
                  " columns but the starting weights have " + std::to_string(alpha0.size()));
    resize(m);
    const double md = static_cast<double>(m);
    const double tau = kappa / md;
    solution_ = SmoothedMinWeightSolution{};
    // The start: l below every weight by a part of the gap the central path keeps (s_j u_j = tau
    // with the LP's bound multipliers u summing to 1, so the active gaps are a few tau).
    bool on_constraints = bound_multipliers == nullptr;
    if (on_constraints) {
      l_ = std::min(l0, alpha0.minCoeff()) - 0.5 * kappa;
      s_ = alpha0.array() - l_;
    } else {
      if (bound_multipliers->size() != m)
        throw Error("SmoothedMinWeightSolver::solve: W has " + std::to_string(m) +
                    " columns but the bound multipliers have " +
                    std::to_string(bound_multipliers->size()));
      l_ = std::min(l0, alpha0.minCoeff());
      s_ = alpha0.array() - l_ + tau / bound_multipliers->array().max(0.05);
    }
    // a_l = [W 1; m], the constraints' column for l; P's column j the 28 products a_ij a_kj
    // (i >= k) of a_j = [w_j; 1], the lower triangle of a_j a_j', so that S's lower triangle
    // is P d.
    a_l_.head<6>() = W.rowwise().sum();
    a_l_(6) = md;
    for (Eigen::Index j = 0; j < m; ++j) {
      Vector7 a;
      a.head<6>() = W.col(j);
      a(6) = 1;
      int row = 0;
#pragma GCC unroll 7
      for (int k = 0; k < 7; ++k)
#pragma GCC unroll 7
        for (int i = k; i < 7; ++i) P_(row++, j) = a(i) * a(k);
    }
    double objective = barrier_objective(s_, l_, tau);
    for (int it = 0;; ++it) {
      solution_.iterations = it;
      // S = A_s D A_s' with A_s = [W; 1'] and D = diag(d), d = s^2 / tau (its lower triangle,
      // P d), and r = A_s s.
      d_ = s_.array().square() / tau;
      // P d and W s column by column, each entry summed in column order as Eigen 3.4's
      // column-major matrix-vector kernel sums it (the synthesis benchmark's candidates were the
      // same to the bit), without that kernel's run-time-sized set-up. With the unrolled loops,
      // 36 % fewer instructions per solve on 4-contact grasps (benchmarks/README.md).
      Eigen::Matrix<double, 28, 1> packed_S = Eigen::Matrix<double, 28, 1>::Zero();
      Vector6 Ws = Vector6::Zero();
      for (Eigen::Index j = 0; j < m; ++j) {
        packed_S += P_.col(j) * d_(j);
        Ws += W.col(j) * s_(j);
      }
      int row = 0;
#pragma GCC unroll 7
      for (int k = 0; k < 7; ++k)
#pragma GCC unroll 7
        for (int i = k; i < 7; ++i) S_(i, k) = packed_S(row++);
      r_.head<6>() = Ws;
      r_(6) = s_.sum();
      if (!on_constraints) {  // the residual of [W alpha = 0; 1'alpha = 1] joins r
        Vector7 residual = r_ + l_ * a_l_;
        residual(6) -= 1;
        r_ += residual;
      }
      if (!cholesky7()) return solution_;  // W alpha = 0 rank-deficient
      Vector7 Sr = r_, Sa = a_l_;
      cholesky7_solve(Sr, Sa);
      const double aSa = a_l_.dot(Sa);
      if (!(aSa > 0)) return solution_;
      const double dl = (1 - a_l_.dot(Sr)) / aSa;
      w_ = Sr + dl * Sa;
      // ds = s - D A_s' w.
      ds_.noalias() = W.transpose() * w_.head<6>();
      ds_ = s_.array() - d_.array() * (ds_.array() + w_(6));
      // Newton's decrement: the barrier objective's directional derivative along the step. G / tau
      // (G the negated objective) is self-concordant, so lambda^2 = decrement / tau is the
      // scale-free measure: a full step stays inside the barrier for lambda < 1 and converges
      // quadratically for lambda < 1/4 (Boyd and Vandenberghe, Convex Optimization, 9.6).
      const double lambda2 = (tau * (ds_.array() / s_.array()).sum() + dl) / tau;
      if (!on_constraints) {
        // Off the constraints: the longest step up to 1 that keeps s > 0; a full one lands on them.
        const double t = step_inside_barrier();
        s_ += t * ds_;
        l_ += t * dl;
        on_constraints = t == 1;
        objective = barrier_objective(s_, l_, tau);
        if (it >= options_.max_iterations) break;
        continue;
      }
      if (lambda2 <= options_.tolerance) {
        solution_.converged = true;
        break;
      }
      if (it >= options_.max_iterations) {
        solution_.converged = lambda2 <= 1e-10;  // at the rounding floor, not short of it
        break;
      }
      if (lambda2 < 1.0 / 16) {  // the quadratic region: the full step
        s_ += ds_;
        l_ += dl;
        objective = barrier_objective(s_, l_, tau);
        continue;
      }
      double t = step_inside_barrier();
      bool stepped = false;
      for (int ls = 0; ls < 60; ++ls, t *= 0.5) {
        trial_s_ = s_ + t * ds_;
        const double trial = barrier_objective(trial_s_, l_ + t * dl, tau);
        if (trial >= objective + 0.25 * t * lambda2 * tau) {
          s_ = trial_s_;
          l_ += t * dl;
          objective = trial;
          stepped = true;
          break;
        }
      }
      if (!stepped) break;  // no ascent outside the quadratic region: not converged
    }
    alpha_ = s_.array() + l_;
    y_ = -w_.head<6>();
    // The Lagrangian's value F - w'(A z - b) rather than F: W alpha = 0 and 1'alpha = 1 hold only
    // to the rounding accumulated over the steps (~1e-12), which moves F to first order but the
    // Lagrangian, stationary at the maximiser, only to second order. Difference quotients of V
    // then resolve its gradient (the tests take them at 1e-7).
    const double residual_sum = alpha_.sum() - 1;
    objective -= w_(6) * residual_sum;
    for (int i = 0; i < 6; ++i) objective -= w_(i) * W.row(i).dot(alpha_);
    solution_.value = objective;
    solution_.l = l_;
    return solution_;
  }

  const SmoothedMinWeightSolution& solution() const { return solution_; }
  // The maximiser's weights alpha (m) and y (dV/dW = y alpha'), unscaled wrench coordinates.
  const Eigen::VectorXd& alpha() const { return alpha_; }
  const Vector6& dual() const { return y_; }
  const Options& options() const { return options_; }

 private:
  using Vector7 = Eigen::Matrix<double, 7, 1>;
  using Matrix7 = Eigen::Matrix<double, 7, 7>;

  // l + tau sum log s_j, by one logarithm of the product (kept in range by its binary exponent);
  // -inf unless every s_j > 0.
  static double barrier_objective(const Eigen::VectorXd& s, double l, double tau) {
    double product = 1;
    int exponent = 0;
    for (Eigen::Index j = 0; j < s.size(); ++j) {
      if (!(s(j) > 0)) return -std::numeric_limits<double>::infinity();
      product *= s(j);
      if (product < 1e-150 || product > 1e150) {
        int e = 0;
        product = std::frexp(product, &e);
        exponent += e;
      }
    }
    return l + tau * (std::log(product) + exponent * std::numbers::ln2);
  }

  // The longest step along ds_ up to 1 that keeps every s_j above 1 % of its value (the
  // fraction-to-boundary rule).
  double step_inside_barrier() const {
    double t = 1;
    for (Eigen::Index j = 0; j < s_.size(); ++j)
      if (ds_(j) < 0) t = std::min(t, -0.99 * s_(j) / ds_(j));
    return t;
  }

  // The Cholesky factor of S's lower triangle, in place (S = L L', L in S_'s lower triangle);
  // false unless S is positive definite. Written out for the fixed size: Eigen's LLT spent ~3k
  // instructions on each 7 x 7 factorisation and its two solves here. The pragmas
  // ask for complete unrolling, which GCC 12 does not do by itself for these triangular loops
  // (the same operations in the same order; clang reads the same pragma).
  bool cholesky7() {
#pragma GCC unroll 7
    for (int j = 0; j < 7; ++j) {
      double djj = S_(j, j);
#pragma GCC unroll 7
      for (int k = 0; k < j; ++k) djj -= S_(j, k) * S_(j, k);
      if (!(djj > 0)) return false;
      const double ljj = std::sqrt(djj);
      S_(j, j) = ljj;
      const double inv = 1 / ljj;
#pragma GCC unroll 7
      for (int i = j + 1; i < 7; ++i) {
        double sij = S_(i, j);
#pragma GCC unroll 7
        for (int k = 0; k < j; ++k) sij -= S_(i, k) * S_(j, k);
        S_(i, j) = sij * inv;
      }
    }
    return true;
  }
  // b <- S^-1 b and c <- S^-1 c by the factor cholesky7() left in S_.
  void cholesky7_solve(Vector7& b, Vector7& c) const {
#pragma GCC unroll 7
    for (int i = 0; i < 7; ++i) {
#pragma GCC unroll 7
      for (int k = 0; k < i; ++k) {
        b(i) -= S_(i, k) * b(k);
        c(i) -= S_(i, k) * c(k);
      }
      b(i) /= S_(i, i);
      c(i) /= S_(i, i);
    }
#pragma GCC unroll 7
    for (int i = 6; i >= 0; --i) {
#pragma GCC unroll 7
      for (int k = i + 1; k < 7; ++k) {
        b(i) -= S_(k, i) * b(k);
        c(i) -= S_(k, i) * c(k);
      }
      b(i) /= S_(i, i);
      c(i) /= S_(i, i);
    }
  }

  void resize(Eigen::Index m) {
    if (s_.size() == m) return;
    P_.resize(28, m);
    d_.resize(m);
    s_.resize(m);
    ds_.resize(m);
    trial_s_.resize(m);
    alpha_.resize(m);
  }

  Options options_;
  SmoothedMinWeightSolution solution_;
  Eigen::VectorXd s_, ds_, trial_s_, alpha_, d_;
  Eigen::Matrix<double, 28, Eigen::Dynamic> P_;  // the lower triangles of a_j a_j', by column
  Matrix7 S_ = Matrix7::Zero();  // A_s D A_s' (lower triangle), then its Cholesky factor
  Vector7 r_ = Vector7::Zero(), a_l_ = Vector7::Zero(), w_ = Vector7::Zero();
  Vector6 y_ = Vector6::Zero();
  double l_ = 0;
};

}  // namespace codex
