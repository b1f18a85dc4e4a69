// Session 25 microbenchmark (issue 22): the regularised QP factor chol(L L' + sigma I), N = 22, as f21cb27 replaced it
// (old_path: lower triangle of the product, Eigen LLT, copy) and as it builds it now (fused). Run under
// valgrind --tool=callgrind: ./fused 0 1000 (old) and ./fused 1 1000 (new); g++ -std=c++20 -O3 -DNDEBUG -isystem /usr/include/eigen3.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <random>
constexpr int N = 22;
using Matrix = Eigen::Matrix<double, N, N>;
using Vector = Eigen::Matrix<double, N, 1>;
__attribute__((noinline)) void old_path(const Matrix& L, double sigma, Matrix& R, Eigen::LLT<Matrix>& l) {
  R.setZero();
  for (int j = 0; j < N; ++j)
    for (int k = j; k < N; ++k) R.col(k).tail(N - k) += L(k, j) * L.col(j).tail(N - k);
  R.diagonal().array() += sigma;
  l.compute(R); R = l.matrixL();
}
__attribute__((noinline)) bool fused(const Matrix& L, double sigma, Matrix& F) {
  for (int j = 0; j < N; ++j) {
    Vector v = L(j, 0) * L.col(0);
    for (int i = 1; i <= j; ++i) v += L(j, i) * L.col(i);
    v(j) += sigma;
    for (int k = 0; k < j; ++k) v -= F(j, k) * F.col(k);
    const double p = v(j);
    if (!(p > 0)) return false;
    v *= 1.0 / std::sqrt(p);
    v.head(j).setZero();
    F.col(j) = v;
  }
  return true;
}
int main(int argc, char** argv) {
  const int which = std::atoi(argv[1]), reps = std::atoi(argv[2]);
  std::mt19937_64 gen(5);
  std::normal_distribution<double> g;
  Matrix M;
  for (int i = 0; i < N; ++i) for (int j = 0; j < N; ++j) M(i, j) = g(gen);
  Matrix B = M * M.transpose() + Matrix::Identity();
  Matrix L = B.llt().matrixL();
  Matrix R, F;
  Eigen::LLT<Matrix> l;
  double acc = 0;
  for (int r = 0; r < reps; ++r) {
    const double s = 0.1 + 1e-3 * r;
    if (which == 0) { old_path(L, s, R, l); acc += R(5, 3); } else { fused(L, s, F); acc += F(5, 3); }
  }
  old_path(L, 0.3, R, l); fused(L, 0.3, F);
  std::printf("acc %.6e |F0-F1| %.3e rel\n", acc, (R - F).norm() / R.norm());
}
