#include <codex/rl/mlp.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

template <typename Scalar>
void check_gradients(codex::Activation act) {
  using M = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  codex::Mlp<Scalar> mlp({4, 7, 5, 3}, act);
  std::mt19937_64 gen(501);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> p(mlp.num_params());
  mlp.initialize(p.data(), gen, std::sqrt(2.0), 1.0);
  std::normal_distribution<double> n(0, 1);
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += Scalar(0.3 * n(gen));  // nonzero biases too
  M x(4, 6), w(3, 6);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = Scalar(n(gen));
  for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = Scalar(n(gen));
  // L = sum(w .* f(x)); dL/dout = w.
  typename codex::Mlp<Scalar>::Cache cache;
  mlp.forward(p.data(), x, cache);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> g =
      Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(p.size());
  M delta = w;
  mlp.backward(p.data(), g.data(), cache, delta);
  const auto loss = [&](const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& q) {
    typename codex::Mlp<Scalar>::Cache c;
    return double((mlp.forward(q.data(), x, c).array() * w.array()).sum());
  };
  const double h = std::is_same_v<Scalar, double> ? 1e-6 : 1e-2;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    auto pp = p, pm = p;
    pp(i) += Scalar(h);
    pm(i) -= Scalar(h);
    const double fd = (loss(pp) - loss(pm)) / (2 * h);
    EXPECT_NEAR(double(g(i)), fd,
                (std::is_same_v<Scalar, double> ? 1e-7 : 2e-2) * std::max(1.0, std::abs(fd)))
        << "param " << i;
  }
}

TEST(Mlp, TanhGradientsMatchFiniteDifferences) {
  check_gradients<double>(codex::Activation::kTanh);
}
TEST(Mlp, ReluGradientsMatchFiniteDifferences) {
  check_gradients<double>(codex::Activation::kRelu);
}
TEST(Mlp, FloatGradientsMatchFiniteDifferences) {
  check_gradients<float>(codex::Activation::kTanh);
}

TEST(Mlp, OrthogonalInitialisationWithGains) {
  codex::Mlp<double> mlp({64, 256, 256, 8}, codex::Activation::kTanh);
  std::mt19937_64 gen(502);
  Eigen::VectorXd p(mlp.num_params());
  mlp.initialize(p.data(), gen, std::sqrt(2.0), 0.01);
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd W = mlp.weight(p.data(), k);
    const double gain = k == 2 ? 0.01 : std::sqrt(2.0);
    // Orthonormal rows when out <= in, orthonormal columns otherwise (scaled by the gain).
    const Eigen::MatrixXd gram = W.rows() <= W.cols() ? Eigen::MatrixXd(W * W.transpose())
                                                      : Eigen::MatrixXd(W.transpose() * W);
    EXPECT_NEAR((gram / (gain * gain) - Eigen::MatrixXd::Identity(gram.rows(), gram.cols()))
                    .cwiseAbs()
                    .maxCoeff(),
                0.0, 1e-12)
        << "layer " << k;
    EXPECT_EQ(mlp.bias(p.data(), k).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Mlp, BatchForwardEqualsPerSampleForward) {
  codex::Mlp<double> mlp({3, 16, 2}, codex::Activation::kRelu);
  std::mt19937_64 gen(503);
  Eigen::VectorXd p(mlp.num_params());
  mlp.initialize(p.data(), gen, 1.0, 1.0);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(3, 9);
  codex::Mlp<double>::Cache cache;
  const Eigen::MatrixXd batch = mlp.forward(p.data(), x, cache);
  for (int j = 0; j < 9; ++j) {
    codex::Mlp<double>::Cache c;
    EXPECT_TRUE(mlp.forward(p.data(), x.col(j), c).isApprox(batch.col(j), 1e-14));
  }
  EXPECT_THROW(mlp.forward(p.data(), Eigen::MatrixXd::Zero(4, 2), cache), codex::Error);
  EXPECT_THROW(codex::Mlp<double>({3}, codex::Activation::kTanh), codex::Error);
  EXPECT_THROW(codex::Mlp<double>({3, 0, 1}, codex::Activation::kTanh), codex::Error);
}

}  // namespace
