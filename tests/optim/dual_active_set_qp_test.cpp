// The Goldfarb-Idnani QP: closed-form cases, the KKT certificate on random problems (for a
// strictly convex QP it proves optimality), infeasible and indefinite input, and no heap
// allocation once the solver has seen a problem's shape.
#include "../support/allocation_counter.hpp"

#include <codex/optim/dual_active_set_qp.hpp>

#include <gtest/gtest.h>

#include <random>

CODEX_DEFINE_COUNTING_OPERATOR_NEW()

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <int N>
struct Qp {
  using Solver = codex::DualActiveSetQp<N>;
  typename Solver::Matrix G;
  typename Solver::Vector a, lo, hi;
  typename Solver::Rows C;
  Eigen::VectorXd b;
};

template <int N>
Qp<N> random_qp(int rows, std::mt19937_64& gen, bool bounds) {
  std::normal_distribution<double> g(0.0, 1.0);
  Qp<N> p;
  Eigen::Matrix<double, N, N> M;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) M(i, j) = g(gen);
  p.G = M * M.transpose() + 0.1 * Eigen::Matrix<double, N, N>::Identity();
  for (int i = 0; i < N; ++i) p.a(i) = 3 * g(gen);
  // Rows through a known feasible point x0, so the problem is feasible.
  Eigen::Matrix<double, N, 1> x0;
  for (int i = 0; i < N; ++i) x0(i) = 0.5 * g(gen);
  p.C.resize(rows, N);
  p.b.resize(rows);
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < N; ++i) p.C(r, i) = g(gen);
    p.b(r) = p.C.row(r).dot(x0) - std::abs(g(gen));
  }
  for (int i = 0; i < N; ++i) {
    p.lo(i) = bounds ? x0(i) - 0.3 - std::abs(g(gen)) : -kInf;
    p.hi(i) = bounds ? x0(i) + 0.3 + std::abs(g(gen)) : kInf;
  }
  return p;
}

// Feasibility, dual feasibility, complementary slackness and stationarity.
template <int N>
void expect_kkt(const Qp<N>& p, const codex::DualActiveSetQp<N>& qp,
                const typename codex::DualActiveSetQp<N>::Solution& s, double tol = 1e-8) {
  ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
  const auto& uC = qp.row_multipliers();
  const auto& ul = qp.lower_multipliers();
  const auto& uh = qp.upper_multipliers();
  const Eigen::VectorXd slack = p.C * s.x - p.b;
  for (int r = 0; r < p.C.rows(); ++r) {
    EXPECT_GE(slack(r), -tol) << "row " << r;
    EXPECT_GE(uC(r), 0.0);
    EXPECT_NEAR(uC(r) * slack(r), 0.0, tol) << "row " << r;
  }
  for (int i = 0; i < N; ++i) {
    EXPECT_GE(s.x(i), p.lo(i) - tol);
    EXPECT_LE(s.x(i), p.hi(i) + tol);
    EXPECT_GE(ul(i), 0.0);
    EXPECT_GE(uh(i), 0.0);
    if (std::isfinite(p.lo(i))) {
      EXPECT_NEAR(ul(i) * (s.x(i) - p.lo(i)), 0.0, tol);
    }
    if (std::isfinite(p.hi(i))) {
      EXPECT_NEAR(uh(i) * (p.hi(i) - s.x(i)), 0.0, tol);
    }
  }
  const Eigen::Matrix<double, N, 1> stationarity =
      p.G * s.x + p.a - p.C.transpose() * uC - ul + uh;
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), tol * (1 + p.a.cwiseAbs().maxCoeff()));
}

TEST(DualActiveSetQp, UnconstrainedMinimum) {
  std::mt19937_64 gen(1);
  auto p = random_qp<5>(0, gen, false);
  codex::DualActiveSetQp<5> qp;
  const auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
  ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
  EXPECT_LT((p.G * s.x + p.a).norm(), 1e-10);
  EXPECT_EQ(s.active, 0);
}

TEST(DualActiveSetQp, ProjectionOntoAHalfSpace) {
  // min 1/2 |x - x0|^2 s.t. n'x >= beta: x = x0 + (beta - n'x0) n / |n|^2 when x0 violates it.
  codex::DualActiveSetQp<3> qp;
  Qp<3> p;
  p.G.setIdentity();
  const Eigen::Vector3d x0(1.0, -2.0, 0.5), n(1.0, 2.0, -2.0);
  p.a = -x0;
  p.C = n.transpose();
  p.b = Eigen::VectorXd::Constant(1, 4.0);
  p.lo.setConstant(-kInf);
  p.hi.setConstant(kInf);
  const auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
  ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
  const Eigen::Vector3d expected = x0 + (4.0 - n.dot(x0)) * n / n.squaredNorm();
  EXPECT_LT((s.x - expected).norm(), 1e-12);
  EXPECT_NEAR(qp.row_multipliers()(0), (4.0 - n.dot(x0)) / n.squaredNorm(), 1e-12);
}

TEST(DualActiveSetQp, DiagonalHessianWithBoundsClamps) {
  // Separable: the solution is the unconstrained minimum clamped to the box.
  codex::DualActiveSetQp<4> qp;
  Qp<4> p;
  p.G = Eigen::Vector4d(1, 2, 3, 4).asDiagonal();
  p.a = Eigen::Vector4d(-3, 4, -0.3, 8);
  p.C.resize(0, 4);
  p.b.resize(0);
  p.lo = Eigen::Vector4d(-1, -1, -1, -kInf);
  p.hi = Eigen::Vector4d(1, 1, 1, kInf);
  const auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
  ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
  EXPECT_NEAR(s.x(0), 1.0, 1e-12);
  EXPECT_NEAR(s.x(1), -1.0, 1e-12);
  EXPECT_NEAR(s.x(2), 0.1, 1e-12);
  EXPECT_NEAR(s.x(3), -2.0, 1e-12);
  EXPECT_NEAR(qp.upper_multipliers()(0), 2.0, 1e-12);  // G x + a at the bound
  EXPECT_NEAR(qp.lower_multipliers()(1), 2.0, 1e-12);
  expect_kkt(p, qp, s);
}

TEST(DualActiveSetQp, RandomProblemsSatisfyTheKktCertificate) {
  std::mt19937_64 gen(7);
  codex::DualActiveSetQp<8> qp8;
  codex::DualActiveSetQp<23> qp23;
  for (int trial = 0; trial < 200; ++trial) {
    const bool bounds = trial % 2 == 0;
    auto p = random_qp<8>(4 + trial % 20, gen, bounds);
    const auto s = qp8.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
    expect_kkt(p, qp8, s);
    if (trial % 4 == 0) {
      // The synthesis problem's shape: 23 variables, ~30 rows, every variable bounded.
      auto q = random_qp<23>(30, gen, true);
      const auto t = qp23.solve(q.G, q.a, q.C, q.b, q.lo, q.hi);
      expect_kkt(q, qp23, t, 1e-7);
    }
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
}

TEST(DualActiveSetQp, RedundantAndDegenerateRows) {
  // The same row three times and a row implied by two others: multipliers split, x is unique.
  codex::DualActiveSetQp<2> qp;
  Qp<2> p;
  p.G.setIdentity();
  p.a = Eigen::Vector2d(2, 2);  // unconstrained minimum (-2, -2)
  p.C.resize(5, 2);
  p.C << 1, 0, 1, 0, 1, 0, 0, 1, 1, 1;
  p.b = Eigen::Matrix<double, 5, 1>(0, 0, 0, 0, 0);
  p.lo.setConstant(-kInf);
  p.hi.setConstant(kInf);
  const auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
  expect_kkt(p, qp, s);
  EXPECT_LT(s.x.norm(), 1e-12);
}

TEST(DualActiveSetQp, InfeasibleConstraintsAreReported) {
  codex::DualActiveSetQp<2> qp;
  Qp<2> p;
  p.G.setIdentity();
  p.a.setZero();
  p.C.resize(2, 2);
  p.C << 1, 1, -1, -1;  // x + y >= 1 and x + y <= -1
  p.b = Eigen::Vector2d(1, 1);
  p.lo.setConstant(-kInf);
  p.hi.setConstant(kInf);
  EXPECT_EQ(qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi).status, codex::QpStatus::kInfeasible);
  // A row against the bounds: x + y >= 3 with both in [0, 1].
  p.C.resize(1, 2);
  p.C << 1, 1;
  p.b = Eigen::VectorXd::Constant(1, 3.0);
  p.lo.setZero();
  p.hi.setOnes();
  EXPECT_EQ(qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi).status, codex::QpStatus::kInfeasible);
}

TEST(DualActiveSetQp, IndefiniteHessianIsRefused) {
  codex::DualActiveSetQp<2> qp;
  Qp<2> p;
  p.G << 1, 0, 0, -1;
  p.a.setZero();
  p.C.resize(0, 2);
  p.b.resize(0);
  p.lo.setConstant(-kInf);
  p.hi.setConstant(kInf);
  EXPECT_EQ(qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi).status,
            codex::QpStatus::kNotPositiveDefinite);
}

// raise_diagonal: the closed form of a pinned coordinate (min 1/2 |x|^2 + a'x with x_1 held by
// a bound), where raising G_11 by D moves the bound's multiplier by D x_1 while x stays.
TEST(DualActiveSetQp, RaisingAPinnedDiagonalEntryShiftsOnlyTheMultipliers) {
  codex::DualActiveSetQp<2> qp;
  Qp<2> p;
  p.G.setIdentity();
  p.a = Eigen::Vector2d(-1, 2);  // unconstrained minimum (1, -2)
  p.C.resize(0, 2);
  p.b.resize(0);
  p.lo = Eigen::Vector2d(-kInf, -1);  // x_1 >= -1 holds x_1 at -1 with multiplier G x + a = 1
  p.hi.setConstant(kInf);
  auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
  ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
  EXPECT_NEAR(qp.lower_multipliers()(1), 1.0, 1e-12);
  // Coordinate 0 is free: its curvature moves x, so there is no shortcut and nothing changes.
  EXPECT_FALSE(qp.raise_diagonal(0, 3.0, s));
  EXPECT_NEAR(qp.lower_multipliers()(1), 1.0, 1e-12);
  // Raising G_11 by 0.5: the multiplier becomes 1 + 0.5 * (-1) and x stays (1, -1).
  const double before = s.objective;
  ASSERT_TRUE(qp.raise_diagonal(1, 0.5, s));
  EXPECT_NEAR(qp.lower_multipliers()(1), 0.5, 1e-12);
  EXPECT_NEAR(s.objective, before + 0.5 * 0.5 * 1.0, 1e-12);
  EXPECT_NEAR(s.x(0), 1.0, 1e-12);
  EXPECT_NEAR(s.x(1), -1.0, 1e-12);
  // Raising it by 2 more would turn the multiplier negative: the minimiser of the changed
  // problem leaves the bound (x_1 = -2/3.5), so raise_diagonal refuses and changes nothing.
  EXPECT_FALSE(qp.raise_diagonal(1, 2.0, s));
  EXPECT_NEAR(qp.lower_multipliers()(1), 0.5, 1e-12);
  // A bad index or a negative increase is refused.
  EXPECT_FALSE(qp.raise_diagonal(2, 1.0, s));
  EXPECT_FALSE(qp.raise_diagonal(-1, 1.0, s));
  EXPECT_FALSE(qp.raise_diagonal(1, -1.0, s));
}

// On random problems (vertex solutions made common by a large linear term and tight bounds),
// whenever raise_diagonal accepts, a fresh solve of the changed problem gives the same x,
// multipliers and objective; and it accepts and refuses both often enough to mean something.
TEST(DualActiveSetQp, RaisedDiagonalMatchesAFreshSolve) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  codex::DualActiveSetQp<6> qp, fresh;
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    auto p = random_qp<6>(3 + trial % 6, gen, true);
    p.a *= 10;
    auto s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
    ASSERT_EQ(s.status, codex::QpStatus::kOptimal);
    const int k = trial % 6;
    const double increase = 10 * unit(gen);
    const Eigen::VectorXd rows_before = qp.row_multipliers();
    if (!qp.raise_diagonal(k, increase, s)) {
      ++refused;
      EXPECT_EQ(qp.row_multipliers(), rows_before) << "trial " << trial;
      continue;
    }
    ++accepted;
    Qp<6> q = p;
    q.G(k, k) += increase;
    const auto t = fresh.solve(q.G, q.a, q.C, q.b, q.lo, q.hi);
    ASSERT_EQ(t.status, codex::QpStatus::kOptimal);
    EXPECT_LT((t.x - s.x).norm(), 1e-9 * (1 + t.x.norm())) << "trial " << trial;
    EXPECT_NEAR(t.objective, s.objective, 1e-9 * (1 + std::abs(t.objective)));
    EXPECT_LT((fresh.row_multipliers() - qp.row_multipliers()).norm(), 1e-8) << "trial " << trial;
    EXPECT_LT((fresh.lower_multipliers() - qp.lower_multipliers()).norm(), 1e-8);
    EXPECT_LT((fresh.upper_multipliers() - qp.upper_multipliers()).norm(), 1e-8);
    expect_kkt(q, qp, s);
    if (HasFailure()) return;
  }
  EXPECT_GT(accepted, 40);
  EXPECT_GT(refused, 40);
}

TEST(DualActiveSetQp, SolvingAgainAllocatesNothing) {
  std::mt19937_64 gen(3);
  auto p = random_qp<23>(30, gen, true);
  codex::DualActiveSetQp<23> qp;
  qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);  // sizes the multiplier vector
  typename codex::DualActiveSetQp<23>::Solution s;
  const long n = codex::testing::count_allocations([&] {
    s = qp.solve(p.G, p.a, p.C, p.b, p.lo, p.hi);
    qp.raise_diagonal(0, 1.0, s);
  });
  EXPECT_EQ(n, 0);
  expect_kkt(p, qp, s, 1e-7);
}

}  // namespace
