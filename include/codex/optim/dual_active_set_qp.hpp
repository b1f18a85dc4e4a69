// Strictly convex quadratic programs with inequality constraints and simple bounds, solved by the
// dual active-set method of Goldfarb and Idnani (Math. Programming 27, 1983, "A numerically stable
// dual method for solving strictly convex quadratic programs"):
//
//   minimise  1/2 x'Gx + a'x   s.t.  C x >= b  (rows of C),   lo <= x <= hi,
//
// with G symmetric positive definite. The method starts from the unconstrained minimum -G^-1 a and
// adds violated constraints one at a time, dropping active ones whose multipliers would turn
// negative, so every iterate is dual feasible and the first primal-feasible one is optimal. It
// keeps J = L^-T Q (G = LL') and the upper-triangular R of J'N_A = [R; 0] for the active normals
// N_A, updated by Givens rotations when a constraint is added or dropped.
//
// Bounds are constraints like the others, stored as the index of the coordinate (a row of the
// identity) so that J'n is a row of J and no bound row is ever formed; an infinite bound is no
// constraint. The sizes are compile-time (N variables, at most N active constraints); the rows of C
// are dynamic and the solver keeps its workspace between calls, so solving problems of one shape
// does not allocate. One solver per thread.
//
// What it returns is checkable: the solution x and multipliers u >= 0 with G x + a = C'u_C +
// u_lo - u_hi, complementary slackness and feasibility (the tests check this certificate).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace codex {

namespace detail {
// sqrt(a^2 + b^2) for Givens rotations: std::hypot's care for overflow and underflow costs more
// than the rest of a rotation, so it is taken only where the plain formula could lose accuracy
// (the entries rotated here, Cholesky factors and constraint normals in their basis, are almost
// always far from both limits).
inline double givens_norm(double a, double b) {
  const double h = std::sqrt(a * a + b * b);
  return h > 1e-150 && h < 1e150 ? h : std::hypot(a, b);
}
}  // namespace detail

enum class QpStatus {
  kOptimal,
  kInfeasible,            // the constraints admit no x
  kNotPositiveDefinite,   // G is not (numerically) positive definite
  kIterationLimit,        // more iterations than the limit (should not happen; reported honestly)
};

inline const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kNotPositiveDefinite:
      return "not_positive_definite";
    case QpStatus::kIterationLimit:
      return "iteration_limit";
  }
  return "?";
}

template <int N>
class DualActiveSetQp {
  static_assert(N > 0, "DualActiveSetQp needs at least one variable");

 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  // Row-major, so that row r of the problem's Jacobian is N contiguous doubles (Eigen spells an
  // N = 1 matrix column-major, which is the same layout).
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, N, N == 1 ? Eigen::ColMajor : Eigen::RowMajor>;

  struct Solution {
    QpStatus status = QpStatus::kOptimal;
    Vector x = Vector::Zero();
    double objective = 0;
    int iterations = 0;  // constraints added plus dropped
    int active = 0;      // constraints active at x
  };

  // Multipliers of the last solve (>= 0; zero for inactive constraints): of the rows of C, of the
  // lower and of the upper bounds.
  const Eigen::VectorXd& row_multipliers() const { return u_rows_; }
  const Vector& lower_multipliers() const { return u_lo_; }
  const Vector& upper_multipliers() const { return u_hi_; }

  // Post-optimal sensitivity: whether the last solution x stays the minimiser when G's diagonal
  // entry k grows by `increase` >= 0 (the constraints and a unchanged), and if so the multipliers
  // and s.objective become those of the changed problem without a new solve. It holds when the
  // active constraints fix coordinate k (the null space of their normals, spanned by J's columns
  // q..N-1, has no component along e_k: relative to row k of J at most `tolerance`) and the
  // multipliers stay nonnegative: then (G + increase e_k e_k') x + a = N_A (u + increase x_k w)
  // with N_A w = e_k, w = R^-1 (J's first q columns)' e_k, since J' N_A = [R; 0]. x is unchanged
  // (a strictly convex QP has one minimiser). Kraft's augmented SQP subproblem uses it for its
  // penalty rho on the relaxation variable, which the violated rows often pin at 1. Call it only
  // after a solve that returned kOptimal; on false nothing changes.
  bool raise_diagonal(int k, double increase, Solution& s, double tolerance = 1e-12) {
    if (k < 0 || k >= N || !(increase >= 0) || s.status != QpStatus::kOptimal) return false;
    const double scale = J_.row(k).cwiseAbs().maxCoeff();
    for (int j = q_; j < N; ++j)
      if (std::abs(J_(k, j)) > tolerance * scale) return false;
    solve_R(J_.row(k).transpose());  // r_ <- w (solve_R reads the first q_ entries)
    const double step = increase * s.x(k);
    for (int j = 0; j < q_; ++j)
      if (u_(j) + step * r_(j) < 0) return false;
    for (int j = 0; j < q_; ++j) u_(j) += step * r_(j);
    u_rows_.setZero();
    u_lo_.setZero();
    u_hi_.setZero();
    scatter_multipliers(static_cast<int>(u_rows_.size()));
    s.objective += 0.5 * increase * s.x(k) * s.x(k);
    return true;
  }

  // Solves the QP. C and b give the general constraints C x >= b (C may have zero rows); lo and hi
  // the bounds (-inf / +inf for none). Constraints count as satisfied within `tolerance`.
  Solution solve(const Matrix& G, const Vector& a, const Rows& C, const Eigen::VectorXd& b,
                 const Vector& lo, const Vector& hi, double tolerance = 1e-10) {
    llt_.compute(G);
    if (llt_.info() != Eigen::Success) {
      u_rows_.setZero(C.rows());
      u_lo_.setZero();
      u_hi_.setZero();
      Solution out;
      out.status = QpStatus::kNotPositiveDefinite;
      return out;
    }
    L_ = llt_.matrixL();
    return solve_factored(L_, a, C, b, lo, hi, tolerance);
  }

  // The same with G given by its lower-triangular Cholesky factor L (G = LL', positive diagonal),
  // for callers that keep the factor up to date themselves (a quasi-Newton method's updates).
  Solution solve_factored(const Matrix& L, const Vector& a, const Rows& C,
                          const Eigen::VectorXd& b, const Vector& lo, const Vector& hi,
                          double tolerance = 1e-10) {
    const int m = static_cast<int>(C.rows());
    u_rows_.setZero(m);
    u_lo_.setZero();
    u_hi_.setZero();
    Solution out;
    if (!(L.diagonal().minCoeff() > 0)) {
      out.status = QpStatus::kNotPositiveDefinite;
      return out;
    }
    // J = L^-T, and the unconstrained minimum -G^-1 a.
    invert_transposed_factor(L);
    out.x = -a;
    L.template triangularView<Eigen::Lower>().solveInPlace(out.x);
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(out.x);
    q_ = 0;
    const int total = m + 2 * N;
    is_active_.assign(static_cast<std::size_t>(total), 0);  // no allocation once sized
    const int max_iterations = 10 * (total + N) + 50;
    int iterations = 0;
    while (true) {
      // The most violated constraint not in the active set.
      int p = -1;
      double worst = -tolerance;
      row_slack_.noalias() = C * out.x;
      row_slack_ -= b;
      for (int i = 0; i < total; ++i) {
        if (is_active_[static_cast<std::size_t>(i)]) continue;
        const double s = i < m ? row_slack_(i) : slack(i, C, b, lo, hi, out.x);
        if (s < worst) {
          worst = s;
          p = i;
        }
      }
      if (p < 0) break;  // primal feasible: optimal
      double u_p = 0;    // the multiplier p would have on entering
      while (true) {
        if (++iterations > max_iterations) {
          out.status = QpStatus::kIterationLimit;
          return finish(out, L, a, m);
        }
        Vector d = J_transpose_normal(p, C);
        // Primal direction z = J2 d2 and dual direction r = R^-1 d1.
        Vector z = Vector::Zero();
        for (int k = q_; k < N; ++k) z += J_.col(k) * d(k);
        solve_R(d);  // r_ in the first q_ entries
        double t1 = std::numeric_limits<double>::infinity();
        int drop = -1;
        for (int j = 0; j < q_; ++j)
          if (r_(j) > 1e-14 && u_(j) / r_(j) < t1) {
            t1 = u_(j) / r_(j);
            drop = j;
          }
        double t2 = std::numeric_limits<double>::infinity();
        const double zn = normal_dot(p, C, z);
        if (z.squaredNorm() > 1e-28 && zn > 1e-28)
          t2 = -slack(p, C, b, lo, hi, out.x) / zn;
        const double t = std::min(t1, t2);
        if (!std::isfinite(t)) {
          out.status = QpStatus::kInfeasible;
          return finish(out, L, a, m);
        }
        for (int j = 0; j < q_; ++j) u_(j) -= t * r_(j);
        u_p += t;
        if (std::isfinite(t2)) out.x += t * z;
        if (t == t2) {
          add_constraint(p, d, u_p);
          break;
        }
        drop_constraint(drop);
      }
    }
    out.iterations = iterations;
    return finish(out, L, a, m);
  }

 private:
  // Constraint i: rows of C first, then the N lower bounds, then the N upper bounds (an infinite
  // bound has infinite slack and never enters).
  double slack(int i, const Rows& C, const Eigen::VectorXd& b, const Vector& lo, const Vector& hi,
               const Vector& x) const {
    const int m = static_cast<int>(C.rows());
    if (i < m) return C.row(i).dot(x) - b(i);
    if (i < m + N) {
      const double l = lo(i - m);
      return std::isfinite(l) ? x(i - m) - l : std::numeric_limits<double>::infinity();
    }
    const double h = hi(i - m - N);
    return std::isfinite(h) ? h - x(i - m - N) : std::numeric_limits<double>::infinity();
  }
  double normal_dot(int i, const Rows& C, const Vector& v) const {
    const int m = static_cast<int>(C.rows());
    if (i < m) return C.row(i).dot(v);
    if (i < m + N) return v(i - m);
    return -v(i - m - N);
  }
  Vector J_transpose_normal(int i, const Rows& C) const {
    const int m = static_cast<int>(C.rows());
    if (i < m) return J_.transpose() * C.row(i).transpose();
    if (i < m + N) return J_.row(i - m).transpose();
    return -J_.row(i - m - N).transpose();
  }
  void solve_R(const Vector& d) {
    for (int j = q_ - 1; j >= 0; --j) {
      double s = d(j);
      for (int k = j + 1; k < q_; ++k) s -= R_(j, k) * r_(k);
      r_(j) = s / R_(j, j);
    }
  }
  // J = L^-T, upper triangular, by back substitution: J(i, j) = -sum_{k=i+1..j} L(k, i) J(k, j) /
  // L(i, i) from the bottom row up (N^3/6 multiply-adds; a general triangular solve against the
  // identity costs several times that at these sizes). Row i of J is built as column i of
  // X = J', from sum_k L(k, i) X.col(k) over k = i+1..N-1 in that order: each entry adds its terms
  // in the order of the scalar recurrence (the extra terms, k > j, are products with J's zeros
  // below its diagonal), and whole fixed-size columns vectorise.
  void invert_transposed_factor(const Matrix& L) {
    for (int i = N - 1; i >= 0; --i) {
      Vector sum = Vector::Zero();
      for (int k = i + 1; k < N; ++k) sum += L(k, i) * X_.col(k);
      X_.col(i) = -sum / L(i, i);
      X_(i, i) = 1.0 / L(i, i);
      X_.col(i).head(i).setZero();
    }
    J_ = X_.transpose();
  }
  // Rotates columns (j, k) of J by (c, s): J_j <- c J_j + s J_k, J_k <- -s J_j + c J_k (whole
  // columns, which Eigen vectorises; the same arithmetic per entry as a loop over rows).
  void rotate_J(int j, int k, double c, double s) {
    const Vector a = J_.col(j);
    J_.col(j) = c * a + s * J_.col(k);
    J_.col(k) = -s * a + c * J_.col(k);
  }
  void add_constraint(int p, Vector d, double u_p) {
    for (int j = N - 1; j > q_; --j) {
      const double h = detail::givens_norm(d(j - 1), d(j));
      if (h == 0) continue;
      const double c = d(j - 1) / h, s = d(j) / h;
      d(j - 1) = h;
      d(j) = 0;
      rotate_J(j - 1, j, c, s);
    }
    for (int k = 0; k <= q_; ++k) R_(k, q_) = d(k);
    active_[static_cast<std::size_t>(q_)] = p;
    is_active_[static_cast<std::size_t>(p)] = 1;
    u_(q_) = u_p;
    ++q_;
  }
  void drop_constraint(int l) {
    is_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(l)])] = 0;
    for (int j = l; j < q_ - 1; ++j) {
      R_.col(j) = R_.col(j + 1);
      active_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j + 1)];
      u_(j) = u_(j + 1);
    }
    --q_;
    // R is upper Hessenberg from column l on: rotate rows (j, j+1) to clear R(j+1, j).
    for (int j = l; j < q_; ++j) {
      const double h = detail::givens_norm(R_(j, j), R_(j + 1, j));
      if (h == 0) continue;
      const double c = R_(j, j) / h, s = R_(j + 1, j) / h;
      for (int k = j; k < q_; ++k) {
        const double a = R_(j, k), b = R_(j + 1, k);
        R_(j, k) = c * a + s * b;
        R_(j + 1, k) = -s * a + c * b;
      }
      R_(j + 1, j) = 0;
      rotate_J(j, j + 1, c, s);
    }
  }
  Solution& finish(Solution& out, const Matrix& L, const Vector& a, int m) {
    out.active = q_;
    scatter_multipliers(m);
    out.objective = 0.5 * (L.transpose() * out.x).squaredNorm() + a.dot(out.x);
    return out;
  }
  // The active constraints' multipliers into the per-row and per-bound vectors (zeroed before).
  void scatter_multipliers(int m) {
    for (int j = 0; j < q_; ++j) {
      const int i = active_[static_cast<std::size_t>(j)];
      if (i < m)
        u_rows_(i) = u_(j);
      else if (i < m + N)
        u_lo_(i - m) = u_(j);
      else
        u_hi_(i - m - N) = u_(j);
    }
  }

  Eigen::LLT<Matrix> llt_;
  Matrix L_ = Matrix::Identity();
  Matrix J_ = Matrix::Identity();
  Matrix X_ = Matrix::Zero();  // J' while invert_transposed_factor builds it
  Matrix R_ = Matrix::Zero();
  Vector u_ = Vector::Zero(), r_ = Vector::Zero();
  std::array<int, N> active_{};
  std::vector<char> is_active_;  // per constraint (rows, lower bounds, upper bounds)
  Eigen::VectorXd row_slack_;    // C x - b at the current iterate
  int q_ = 0;
  Eigen::VectorXd u_rows_;
  Vector u_lo_ = Vector::Zero(), u_hi_ = Vector::Zero();
};

}  // namespace codex
