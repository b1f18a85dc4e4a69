// The SQP solver: problems with known solutions (active nonlinear constraints, active bounds, an
// inconsistent linearisation at the start), infeasible and non-finite problems, the evaluation
// limit, bad input, the factored BFGS update against its dense formula, agreement with NLopt's
// SLSQP from random starts, the step regularisation against Kraft's iteration, and no heap
// allocation on a second solve of one shape.
#include "../support/allocation_counter.hpp"

#include <codex/optim/sqp.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>
#include <nlopt.h>

#include <random>
#include <stdexcept>

CODEX_DEFINE_COUNTING_OPERATOR_NEW()

namespace {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

// min (x-2)^2 + (y-1)^2  s.t.  x^2 - y <= 0,  x + y - 2 <= 0: optimum (1, 1), both active, with
// multipliers 2/3 each.
struct TwoActiveConstraints {
  int num_constraints() const { return 2; }
  double objective(const double* x, double* g) {
    if (g) {
      g[0] = 2 * (x[0] - 2);
      g[1] = 2 * (x[1] - 1);
    }
    return (x[0] - 2) * (x[0] - 2) + (x[1] - 1) * (x[1] - 1);
  }
  void constraints(const double* x, double* c, double* J) {
    c[0] = x[0] * x[0] - x[1];
    c[1] = x[0] + x[1] - 2;
    if (J) {
      J[0] = 2 * x[0];
      J[1] = -1;
      J[2] = 1;
      J[3] = 1;
    }
  }
};

// Rosenbrock's function in N dimensions, inside the ball |x|^2 <= 2 and the half-space
// sum(x) >= 0.5 (both written c <= 0).
template <int N>
struct BallRosenbrock {
  int evaluations = 0;
  int num_constraints() const { return 2; }
  double objective(const double* x, double* g) {
    ++evaluations;
    double f = 0;
    if (g) std::fill(g, g + N, 0.0);
    for (int i = 0; i + 1 < N; ++i) {
      const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
      f += 100 * a * a + b * b;
      if (g) {
        g[i] += -400 * a * x[i] - 2 * b;
        g[i + 1] += 200 * a;
      }
    }
    return f;
  }
  void constraints(const double* x, double* c, double* J) {
    double r = 0, s = 0;
    for (int i = 0; i < N; ++i) {
      r += x[i] * x[i];
      s += x[i];
    }
    c[0] = r - 2.0;
    c[1] = 0.5 - s;
    if (J)
      for (int i = 0; i < N; ++i) {
        J[i] = 2 * x[i];
        J[N + i] = -1;
      }
  }
};

TEST(Sqp, TwoActiveNonlinearConstraints) {
  TwoActiveConstraints p;
  codex::SqpSolver<2> solver;
  Vec<2> x(-1.5, 3.0);
  const auto r = solver.minimize(p, x, Vec<2>::Constant(-10), Vec<2>::Constant(10));
  EXPECT_TRUE(r.converged()) << codex::to_string(r.status) << " after " << r.evaluations
                             << " evaluations";
  EXPECT_TRUE(r.feasible);
  EXPECT_LT((x - Vec<2>(1, 1)).norm(), 1e-6);
  EXPECT_NEAR(r.objective, 1.0, 1e-6);
}

TEST(Sqp, ActiveBoundOnRosenbrock) {
  // min 100 (y - x^2)^2 + (1 - x)^2 with x <= 0.5: y = x^2 and x at its bound, f = 0.25.
  struct Bounded {
    int num_constraints() const { return 0; }
    double objective(const double* x, double* g) {
      const double a = x[1] - x[0] * x[0], b = 1 - x[0];
      if (g) {
        g[0] = -400 * a * x[0] - 2 * b;
        g[1] = 200 * a;
      }
      return 100 * a * a + b * b;
    }
    void constraints(const double*, double*, double*) {}
  } p;
  codex::SqpSolver<2> solver;
  Vec<2> x(-1.2, 1.0);
  const auto r = solver.minimize(p, x, Vec<2>(-5, -5), Vec<2>(0.5, 5));
  EXPECT_TRUE(r.converged()) << codex::to_string(r.status) << " after " << r.evaluations
                             << " evaluations at " << x.transpose() << ", f = " << r.objective;
  EXPECT_NEAR(x(0), 0.5, 1e-6);
  EXPECT_NEAR(x(1), 0.25, 1e-5);
  EXPECT_NEAR(r.objective, 0.25, 1e-8);
}

TEST(Sqp, InconsistentLinearisationAtTheStart) {
  // |x - 3| >= 1 written 1 - (x-3)^2 <= 0: at x = 3 the linearisation reads 1 <= 0, which only the
  // augmented QP can handle. The objective pulls towards 3.5, so the solution is the boundary x = 4.
  struct Annulus {
    int num_constraints() const { return 1; }
    double objective(const double* x, double* g) {
      if (g) g[0] = 2 * (x[0] - 3.5);
      return (x[0] - 3.5) * (x[0] - 3.5);
    }
    void constraints(const double* x, double* c, double* J) {
      c[0] = 1 - (x[0] - 3) * (x[0] - 3);
      if (J) J[0] = -2 * (x[0] - 3);
    }
  } p;
  codex::SqpSolver<1> solver;
  Vec<1> x(3.0);
  const auto r = solver.minimize(p, x, Vec<1>(-10), Vec<1>(10));
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(x(0), 4.0, 1e-6);
  EXPECT_NEAR(r.objective, 0.25, 1e-6);
}

TEST(Sqp, InfeasibleProblemReturnsTheLeastInfeasiblePoint) {
  // x^2 + 1 <= 0 never holds; the least violation is 1, at x = 0.
  struct Impossible {
    int num_constraints() const { return 1; }
    double objective(const double* x, double* g) {
      if (g) g[0] = 1;
      return x[0];
    }
    void constraints(const double* x, double* c, double* J) {
      c[0] = x[0] * x[0] + 1;
      if (J) J[0] = 2 * x[0];
    }
  } p;
  codex::SqpSolver<1> solver;
  Vec<1> x(2.0);
  const auto r = solver.minimize(p, x, Vec<1>(-5), Vec<1>(5));
  EXPECT_FALSE(r.feasible);
  EXPECT_GE(r.max_violation, 1.0 - 1e-12);
  EXPECT_LT(r.max_violation, 5.0);  // better than the start's 5
}

TEST(Sqp, NonFiniteValuesStopTheRunWithoutThrowing) {
  struct NotANumber {
    int num_constraints() const { return 1; }
    double objective(const double*, double* g) {
      if (g) g[0] = 0;
      return std::numeric_limits<double>::quiet_NaN();
    }
    void constraints(const double*, double* c, double* J) {
      c[0] = 0;
      if (J) J[0] = 0;
    }
  } p;
  codex::SqpSolver<1> solver;
  Vec<1> x(0.0);
  const auto r = solver.minimize(p, x, Vec<1>(-1), Vec<1>(1));
  EXPECT_EQ(r.status, codex::SqpStatus::kNonFinite);
  EXPECT_FALSE(r.converged());
}

// The finiteness check on values and Jacobians: any infinity or NaN anywhere, and nothing else.
TEST(Sqp, FinitenessCheckFindsEveryNonFiniteEntry) {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>;
  Rows A = Rows::Constant(7, 5, 1e308);
  A(3, 2) = -1e308;
  A(0, 0) = 0.0;
  EXPECT_TRUE(codex::detail::all_finite(A));
  EXPECT_TRUE(codex::detail::all_finite(Rows(0, 5)));
  for (const double bad : {std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()})
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 5; ++j) {
        Rows B = A;
        B(i, j) = bad;
        EXPECT_FALSE(codex::detail::all_finite(B)) << bad << " at " << i << ", " << j;
      }
  // An infinite Jacobian entry at the start stops the run.
  struct InfiniteJacobian {
    int num_constraints() const { return 2; }
    double objective(const double* x, double* g) {
      if (g) g[0] = g[1] = 1;
      return x[0] + x[1];
    }
    void constraints(const double*, double* c, double* J) {
      c[0] = c[1] = -1;
      if (J) {
        std::fill(J, J + 4, 0.0);
        J[3] = std::numeric_limits<double>::infinity();
      }
    }
  } p;
  codex::SqpSolver<2> solver;
  Vec<2> x(0.0, 0.0);
  EXPECT_EQ(solver.minimize(p, x, Vec<2>(-1, -1), Vec<2>(1, 1)).status,
            codex::SqpStatus::kNonFinite);
}

TEST(Sqp, ProblemExceptionsPropagate) {
  struct Throws {
    int num_constraints() const { return 0; }
    double objective(const double*, double*) { throw std::runtime_error("model error"); }
    void constraints(const double*, double*, double*) {}
  } p;
  codex::SqpSolver<1> solver;
  Vec<1> x(0.0);
  EXPECT_THROW(solver.minimize(p, x, Vec<1>(-1), Vec<1>(1)), std::runtime_error);
}

TEST(Sqp, EvaluationLimitIsExact) {
  BallRosenbrock<6> p;
  codex::SqpOptions o;
  o.max_evaluations = 7;
  codex::SqpSolver<6> solver(o);
  Vec<6> x = Vec<6>::Constant(-0.8);
  const auto r = solver.minimize(p, x, Vec<6>::Constant(-2), Vec<6>::Constant(2));
  EXPECT_EQ(r.status, codex::SqpStatus::kMaxEvaluations);
  EXPECT_EQ(r.evaluations, 7);
  EXPECT_EQ(p.evaluations, 7);
}

// Records which calls asked for gradients: the solver asks only at points a line search accepted,
// each right after the value-only call that evaluated that point (and at the start).
struct GradientCallLog {
  BallRosenbrock<6> inner;
  std::vector<std::array<double, 6>> points;
  std::vector<bool> with_gradient;
  int num_constraints() const { return inner.num_constraints(); }
  double objective(const double* x, double* g) {
    std::array<double, 6> p;
    std::copy(x, x + 6, p.begin());
    points.push_back(p);
    with_gradient.push_back(g != nullptr);
    return inner.objective(x, g);
  }
  void constraints(const double* x, double* c, double* J) {
    // The constraints' Jacobian is asked for exactly when the objective's gradient was.
    EXPECT_EQ(J != nullptr, with_gradient.back());
    EXPECT_TRUE(std::equal(x, x + 6, points.back().begin()));
    inner.constraints(x, c, J);
  }
};

TEST(Sqp, GradientsOnlyAtAcceptedPointsAfterTheirValueCall) {
  GradientCallLog p;
  codex::SqpSolver<6> solver;
  Vec<6> x = Vec<6>::Constant(-0.8);
  const auto r = solver.minimize(p, x, Vec<6>::Constant(-2), Vec<6>::Constant(2));
  EXPECT_TRUE(r.converged()) << codex::to_string(r.status);
  ASSERT_GE(p.points.size(), 3u);
  EXPECT_TRUE(p.with_gradient[0]);  // the starting point
  int gradient_calls = 0, value_calls = 0;
  for (std::size_t k = 1; k < p.points.size(); ++k) {
    if (!p.with_gradient[k]) {
      ++value_calls;
      continue;
    }
    ++gradient_calls;
    EXPECT_FALSE(p.with_gradient[k - 1]) << "call " << k;
    EXPECT_EQ(p.points[k], p.points[k - 1]) << "call " << k;
  }
  EXPECT_GT(gradient_calls, 0);
  EXPECT_GE(value_calls, gradient_calls);
  EXPECT_EQ(r.evaluations, static_cast<int>(p.points.size()));
}

// Rosenbrock's banana in 2-D without constraints (the merit is f itself), logging the objective
// at each accepted point (the gradient calls) and how many value-only trials preceded it.
struct LoggedBanana {
  std::vector<double> accepted_f;
  std::vector<int> trials_before;
  int trials = 0;
  int num_constraints() const { return 0; }
  double objective(const double* x, double* g) {
    const double a = x[1] - x[0] * x[0], b = 1 - x[0];
    const double f = 100 * a * a + b * b;
    if (g) {
      g[0] = -400 * a * x[0] - 2 * b;
      g[1] = 200 * a;
      accepted_f.push_back(f);
      trials_before.push_back(trials);
      trials = 0;
    } else {
      ++trials;
    }
    return f;
  }
  void constraints(const double*, double*, double*) {}
};

// M = 1 is Kraft's monotone test: every accepted point lowers f (unless the line search ran out
// of steps). M = 5 lets f rise above the previous point but never above the largest of the last
// five accepted, and it still converges.
TEST(Sqp, NonmonotoneLineSearchComparesWithTheLastMAcceptedPoints) {
  const Vec<2> lo = Vec<2>::Constant(-3), hi = Vec<2>::Constant(3);
  int rises_with_memory = 0;
  for (const int memory : {1, 5}) {
    codex::SqpOptions o;
    o.nonmonotone_memory = memory;
    o.xtol_rel = 1e-10;
    codex::SqpSolver<2> solver(o);
    LoggedBanana p;
    Vec<2> x(-1.2, 1.0);
    const auto r = solver.minimize(p, x, lo, hi);
    EXPECT_TRUE(r.converged()) << memory << ": " << codex::to_string(r.status);
    EXPECT_NEAR(x(0), 1.0, 1e-5) << memory;
    EXPECT_NEAR(x(1), 1.0, 1e-5) << memory;
    ASSERT_GE(p.accepted_f.size(), 5u);
    for (std::size_t k = 1; k < p.accepted_f.size(); ++k) {
      if (p.trials_before[k] >= o.max_line_search_steps) continue;  // accepted at the limit
      double reference = p.accepted_f[k - 1];
      for (std::size_t j = k - std::min<std::size_t>(k, memory); j < k; ++j)
        reference = std::max(reference, p.accepted_f[j]);
      EXPECT_LT(p.accepted_f[k], reference) << "memory " << memory << ", accepted point " << k;
      if (p.accepted_f[k] > p.accepted_f[k - 1]) {
        EXPECT_GT(memory, 1) << "accepted point " << k << " rose under the monotone test";
        ++rises_with_memory;
      }
    }
  }
  EXPECT_GT(rises_with_memory, 0) << "M = 5 accepted no point above its predecessor";
}

// The adaptive regularisation B + sigma I changes the path, not the answer: from 30 random starts
// on a problem with two local optima every regularised run ends where Kraft's iteration ends from
// the same start, and with a bounded number of sigma resets the line search rejects fewer trial
// points in all (it would reject as many if the option were ignored). Resets are counted and
// bounded by regularisation_resets. The regularised iteration ends where Kraft's does (nearly
// always), with fewer backtracks under a reset limit. 200 starts: on 30, a 1e-15 relative change of
// sigma moved the backtrack totals by up to 15 % and turned converged starts into no-descent ones
// (rounding decides single runs on this problem), so fewer starts would test the rounding rather
// than the method. Measured on 200 starts: Kraft 3,616 backtracks; one reset 3,212-3,428, none
// 2,807-2,902; with no limit on resets 8,680-12,217, and up to 9 % of the starts end by no descent
// or the evaluation limit.
TEST(Sqp, StepRegularisationEndsAtKraftsOptimaWithFewerBacktracks) {
  constexpr int N = 8;
  const Vec<N> lo = Vec<N>::Constant(-2), hi = Vec<N>::Constant(2);
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec<N>> starts(200);
  for (auto& x0 : starts)
    for (int i = 0; i < N; ++i) x0(i) = u(gen);
  std::vector<double> kraft_f;
  std::vector<Vec<N>> kraft_x;
  long kraft_backtracks = 0;
  for (const auto& x0 : starts) {
    BallRosenbrock<N> p;
    codex::SqpSolver<N> solver;
    Vec<N> x = x0;
    const auto r = solver.minimize(p, x, lo, hi);
    kraft_f.push_back(r.objective);
    kraft_x.push_back(x);
    kraft_backtracks += r.backtracks;
  }
  for (const int resets : {0, 1, -1}) {
    codex::SqpOptions o;
    o.step_regularisation = true;
    o.regularisation_resets = resets;
    codex::SqpSolver<N> solver(o);
    long backtracks = 0;
    int most_resets = 0, not_converged = 0, other_minimum = 0;
    for (std::size_t t = 0; t < starts.size(); ++t) {
      BallRosenbrock<N> p;
      Vec<N> x = starts[t];
      const auto r = solver.minimize(p, x, lo, hi);
      // Every start's best point is one of the local minima Kraft's iteration reaches (the
      // problem has two, f = 3.1727 and 6.7020), and nearly always the one it reaches from the
      // same start (6 of 200 starts differ, in both directions). The run stops by convergence,
      // or at that point by no descent (rounding: the QP's step there is not a descent
      // direction of the merit, where Kraft's SLSQP stops with a positive directional
      // derivative); with no limit on resets also by the evaluation limit (sigma reset and
      // regrown at the optimum).
      EXPECT_TRUE(r.feasible) << resets << ", start " << t;
      const bool at_krafts_minimum = std::abs(r.objective - kraft_f[t]) < 1e-6 &&
                                     (x - kraft_x[t]).norm() < 1e-3;
      const bool at_a_krafts_minimum = std::any_of(kraft_f.begin(), kraft_f.end(), [&](double f) {
        return std::abs(r.objective - f) < 1e-6;
      });
      EXPECT_TRUE(at_a_krafts_minimum) << resets << ", start " << t << ": f " << r.objective;
      other_minimum += !at_krafts_minimum;
      const bool allowed_ending =
          r.converged() || r.status == codex::SqpStatus::kNoDescent ||
          (resets < 0 && r.status == codex::SqpStatus::kMaxEvaluations);
      EXPECT_TRUE(allowed_ending) << resets << ", start " << t << ": "
                                  << codex::to_string(r.status);
      not_converged += !r.converged();
      backtracks += r.backtracks;
      if (resets >= 0) {
        EXPECT_LE(r.regularisation_resets, resets) << "start " << t;
      }
      most_resets = std::max(most_resets, r.regularisation_resets);
    }
    EXPECT_LE(other_minimum, 12) << resets << " resets";
    EXPECT_LE(not_converged, resets >= 0 ? 4 : 30) << resets << " resets";
    // Steps made small by sigma do occur here, and are answered by resets up to the limit: some
    // start uses all it is allowed, and without a limit some start needs more than one.
    if (resets >= 0) {
      EXPECT_EQ(most_resets, resets);
    } else {
      EXPECT_GT(most_resets, 1);
    }
    if (resets >= 0) {
      EXPECT_LT(backtracks, kraft_backtracks) << resets << " resets";
    }
  }
  EXPECT_GT(kraft_backtracks, 0);
}

TEST(Sqp, BadInputIsRefusedWithItsName) {
  {
    codex::SqpOptions bad;
    bad.regularisation_resets = -2;
    try {
      codex::SqpSolver<2> s(bad);
      FAIL() << "regularisation_resets -2 accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("regularisation_resets"), std::string::npos)
          << e.what();
    }
  }
  for (const int memory : {0, codex::SqpOptions::kMaxNonmonotoneMemory + 1}) {
    codex::SqpOptions bad;
    bad.nonmonotone_memory = memory;
    try {
      codex::SqpSolver<2> s(bad);
      FAIL() << "nonmonotone_memory " << memory << " accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("nonmonotone_memory"), std::string::npos) << e.what();
    }
  }
  codex::SqpOptions o;
  o.max_evaluations = 0;
  EXPECT_THROW(codex::SqpSolver<2>{o}, codex::Error);
  TwoActiveConstraints p;
  codex::SqpSolver<2> solver;
  Vec<2> x(0, 0);
  try {
    solver.minimize(p, x, Vec<2>(1, 0), Vec<2>(0, 1));
    FAIL() << "lo > hi accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bounds"), std::string::npos) << e.what();
  }
}

TEST(Sqp, FactoredBfgsUpdateMatchesTheDenseFormula) {
  std::mt19937_64 gen(5);
  std::normal_distribution<double> g(0.0, 1.0);
  constexpr int N = 9;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, N, N> M;
    for (int i = 0; i < N * N; ++i) M.data()[i] = g(gen);
    const Eigen::Matrix<double, N, N> B =
        M * M.transpose() + 0.01 * Eigen::Matrix<double, N, N>::Identity();
    Eigen::Matrix<double, N, N> L = B.llt().matrixL();
    Vec<N> s, y;
    for (int i = 0; i < N; ++i) {
      s(i) = g(gen);
      y(i) = g(gen);
    }
    if (s.dot(y) < 0) y = -y;
    const Vec<N> Bs = B * s;
    const Eigen::Matrix<double, N, N> expected =
        B + y * y.transpose() / s.dot(y) - Bs * Bs.transpose() / s.dot(Bs);
    ASSERT_TRUE(codex::detail::bfgs_update_cholesky_factor(L, s, y));
    const Eigen::Matrix<double, N, N> got = L * L.transpose();
    EXPECT_LT((got - expected).norm(), 1e-10 * expected.norm());
    EXPECT_LT((got * s - y).norm(), 1e-9 * (1 + y.norm()));  // the secant condition
    EXPECT_GT(L.diagonal().minCoeff(), 0.0);
    EXPECT_EQ(L.template triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
  }
  // Curvature s'y <= 0 is refused and leaves L as it was.
  Eigen::Matrix<double, 2, 2> L = Eigen::Matrix<double, 2, 2>::Identity();
  EXPECT_FALSE(codex::detail::bfgs_update_cholesky_factor<2>(L, Vec<2>(1, 0), Vec<2>(-1, 0)));
  EXPECT_EQ(L, (Eigen::Matrix<double, 2, 2>::Identity()));
}

// The update as it was first written, rotating rows of R = L' one entry at a time. The library's
// rotates columns of R' instead (contiguous, vectorised); the arithmetic per entry is the same, so
// the factors must agree to the bit (without fused multiply-adds, which a compiler may contract
// differently in the two forms), and synthesis's candidates with them (benchmarks/README.md).
template <int N>
bool row_rotation_bfgs_update(Eigen::Matrix<double, N, N>& L, const Vec<N>& s, const Vec<N>& y) {
  const Vec<N> Lts = L.transpose() * s;
  const double sBs = Lts.squaredNorm(), sy = s.dot(y);
  if (!(sBs > 0) || !(sy > 0)) return false;
  Vec<N> v = std::sqrt(sy / sBs) * Lts;
  const Vec<N> u = (y - L * v) / sy;
  Eigen::Matrix<double, N, N> R = L.transpose();
  const auto rotate_rows = [&R](int i, int k, double c, double sn) {
    for (int j = 0; j < N; ++j) {
      const double a = R(i, j), b = R(k, j);
      R(i, j) = c * a + sn * b;
      R(k, j) = -sn * a + c * b;
    }
  };
  for (int k = N - 1; k > 0; --k) {
    const double h = codex::detail::givens_norm(v(k - 1), v(k));
    if (h == 0) continue;
    const double c = v(k - 1) / h, sn = v(k) / h;
    v(k - 1) = h;
    v(k) = 0;
    rotate_rows(k - 1, k, c, sn);
  }
  R.row(0) += v(0) * u.transpose();
  for (int k = 0; k + 1 < N; ++k) {
    const double h = codex::detail::givens_norm(R(k, k), R(k + 1, k));
    if (h == 0) continue;
    rotate_rows(k, k + 1, R(k, k) / h, R(k + 1, k) / h);
    R(k + 1, k) = 0;
  }
  for (int i = 0; i < N; ++i)
    if (R(i, i) < 0) R.row(i) *= -1;
  L = R.transpose();
  return true;
}

template <int N>
void expect_bit_for_bit_row_rotation_form(std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::Matrix<double, N, N> M;
    for (int i = 0; i < N * N; ++i) M.data()[i] = g(gen);
    Eigen::Matrix<double, N, N> L =
        (M * M.transpose() + 0.01 * Eigen::Matrix<double, N, N>::Identity()).llt().matrixL();
    Eigen::Matrix<double, N, N> reference = L;
    Vec<N> s, y;
    for (int i = 0; i < N; ++i) {
      s(i) = g(gen);
      y(i) = g(gen);
    }
    if (s.dot(y) < 0) y = -y;
    ASSERT_TRUE(codex::detail::bfgs_update_cholesky_factor(L, s, y));
    ASSERT_TRUE(row_rotation_bfgs_update(reference, s, y));
#ifndef __FMA__
    for (int i = 0; i < N * N; ++i)
      ASSERT_EQ(L.data()[i], reference.data()[i]) << "N = " << N << ", trial " << trial;
#else  // the compiler may fuse multiply-adds differently in the two forms
    ASSERT_LT((L - reference).norm(), 1e-14 * reference.norm()) << "N = " << N;
#endif
  }
}

TEST(Sqp, FactoredBfgsUpdateIsBitForBitTheRowRotationForm) {
  expect_bit_for_bit_row_rotation_form<9>(11);
  expect_bit_for_bit_row_rotation_form<22>(12);  // synthesis's size (LEAP: 6 + 16)
}

// The regularised QP's factor: F F' = L L' + sigma I with F lower triangular and a positive
// diagonal (so F is the Cholesky factor, unique), against Eigen's LLT of the formed matrix; for
// sigma = 0 it gives L back; a factor whose product is not positive definite is refused.
TEST(Sqp, RegularisedCholeskyFactorIsTheFactorOfTheShiftedMatrix) {
  std::mt19937_64 gen(9);
  std::normal_distribution<double> g(0.0, 1.0);
  constexpr int N = 22;
  using M = Eigen::Matrix<double, N, N>;
  for (int trial = 0; trial < 30; ++trial) {
    M A;
    for (int i = 0; i < N * N; ++i) A.data()[i] = g(gen);
    const M L = (A * A.transpose() + 0.01 * M::Identity()).llt().matrixL();
    const double sigma = trial == 0 ? 0.0 : std::pow(10.0, -4 + 6 * (trial % 7) / 6.0);
    M F = M::Constant(std::numeric_limits<double>::quiet_NaN());
    ASSERT_TRUE(codex::detail::regularised_cholesky_factor(L, sigma, F));
    const M shifted = L * L.transpose() + sigma * M::Identity();
    const M expected = shifted.llt().matrixL();
    EXPECT_LT((F - expected).norm(), 1e-12 * expected.norm()) << "sigma " << sigma;
    EXPECT_LT((F * F.transpose() - shifted).norm(), 1e-12 * shifted.norm());
    EXPECT_EQ(F.template triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
    if (sigma == 0) {
      EXPECT_LT((F - L).norm(), 1e-12 * L.norm());
    }
  }
  // A zero column makes L L' singular: its pivot is 0 and the factor is refused.
  Eigen::Matrix<double, 3, 3> L = Eigen::Matrix<double, 3, 3>::Identity(), F;
  L(1, 1) = 0;
  EXPECT_FALSE(codex::detail::regularised_cholesky_factor<3>(L, 0.0, F));
  EXPECT_TRUE(codex::detail::regularised_cholesky_factor<3>(L, 1e-3, F));
  EXPECT_NEAR(F(1, 1), std::sqrt(1e-3), 1e-15);
}

double nlopt_objective(unsigned, const double* x, double* g, void* data) {
  return static_cast<BallRosenbrock<8>*>(data)->objective(x, g);
}
void nlopt_constraints(unsigned, double* c, unsigned, const double* x, double* g, void* data) {
  static_cast<BallRosenbrock<8>*>(data)->constraints(x, c, g);
}

TEST(Sqp, AgreesWithNloptSlsqpFromRandomStarts) {
  // The same iteration as NLopt's SLSQP, so from the same starts both end at the same local
  // optimum (this problem has two) to the solvers' tolerance.
  constexpr int N = 8;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int agree = 0;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    Vec<N> x0;
    for (int i = 0; i < N; ++i) x0(i) = u(gen);
    BallRosenbrock<N> a, b;
    Vec<N> xa = x0;
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, N);
    const Vec<N> lo = Vec<N>::Constant(-2), hi = Vec<N>::Constant(2);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_min_objective(opt, nlopt_objective, &a);
    const double tol[2] = {1e-8, 1e-8};
    nlopt_add_inequality_mconstraint(opt, 2, nlopt_constraints, &a, tol);
    nlopt_set_xtol_rel(opt, 1e-6);
    nlopt_set_maxeval(opt, 1000);
    double fa = 0;
    nlopt_optimize(opt, xa.data(), &fa);
    nlopt_destroy(opt);
    codex::SqpSolver<N> solver;
    Vec<N> xb = x0;
    const auto r = solver.minimize(b, xb, lo, hi);
    EXPECT_TRUE(r.feasible);
    if (std::abs(r.objective - fa) < 1e-6 && (xa - xb).norm() < 1e-3) ++agree;
  }
  EXPECT_GE(agree, trials - 2);
}

TEST(Sqp, SolvingAgainAllocatesNothing) {
  const Vec<8> lo = Vec<8>::Constant(-2), hi = Vec<8>::Constant(2);
  // A first solve sizes the workspace; the second, from another start, is counted.
  const auto check_second_solve = [&](const codex::SqpOptions& o, const char* what) {
    BallRosenbrock<8> p;
    codex::SqpSolver<8> solver(o);
    Vec<8> x = Vec<8>::Constant(0.3);
    solver.minimize(p, x, lo, hi);
    x = Vec<8>::Constant(-0.4);
    codex::SqpSolver<8>::Result r;
    const long n = codex::testing::count_allocations([&] { r = solver.minimize(p, x, lo, hi); });
    EXPECT_EQ(n, 0) << what;
    EXPECT_TRUE(r.feasible) << what;
  };
  check_second_solve({}, "Kraft's iteration");
  // The non-monotone history is sized with the rest.
  codex::SqpOptions nonmonotone;
  nonmonotone.nonmonotone_memory = 5;
  check_second_solve(nonmonotone, "non-monotone, M = 5");
  // So is the regularised Hessian's factorisation (fixed size).
  codex::SqpOptions regularised;
  regularised.step_regularisation = true;
  check_second_solve(regularised, "step regularisation");
}

}  // namespace
