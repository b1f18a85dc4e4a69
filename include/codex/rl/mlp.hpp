// A batched multilayer perceptron whose parameters live in caller-provided storage (so one flat
// vector can hold several networks for a single optimiser, gradient clipping and checkpointing).
//
// Inputs are matrices with one sample per column (features x batch); every layer is one matrix
// product over the whole minibatch. Hidden layers use tanh or ReLU, the output layer is linear.
// Parameters of layer k are W_k (out x in, column-major) then b_k (out), consecutively.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>
#include <Eigen/QR>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace codex {

enum class Activation { kTanh, kRelu };

template <typename Scalar>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  // Activations of one forward pass, kept for backward. Reused between calls of the same batch
  // size.
  struct Cache {
    std::vector<Matrix> activations;  // activations[0] = input, activations[k] = output of layer k
    Matrix scratch;                   // backward's second buffer
  };

  Mlp() = default;
  // sizes = {inputs, hidden..., outputs}, at least two entries, all positive.
  Mlp(std::vector<int> sizes, Activation activation)
      : sizes_(std::move(sizes)), activation_(activation) {
    if (sizes_.size() < 2) throw Error("Mlp: sizes needs at least an input and an output size");
    for (std::size_t k = 0; k < sizes_.size(); ++k)
      if (sizes_[k] < 1)
        detail::throw_bad_argument("sizes[" + std::to_string(k) + "]", std::to_string(sizes_[k]),
                                   "must be >= 1");
    Eigen::Index offset = 0;
    for (std::size_t k = 0; k + 1 < sizes_.size(); ++k) {
      weight_offsets_.push_back(offset);
      offset += Eigen::Index(sizes_[k + 1]) * sizes_[k];
      bias_offsets_.push_back(offset);
      offset += sizes_[k + 1];
    }
    num_params_ = offset;
  }

  Eigen::Index num_params() const { return num_params_; }
  int inputs() const { return sizes_.front(); }
  int outputs() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  const std::vector<int>& sizes() const { return sizes_; }
  Activation activation() const { return activation_; }

  Eigen::Map<const Matrix> weight(const Scalar* params, int layer) const {
    return {params + weight_offsets_[layer], sizes_[layer + 1], sizes_[layer]};
  }
  Eigen::Map<const Vector> bias(const Scalar* params, int layer) const {
    return {params + bias_offsets_[layer], sizes_[layer + 1]};
  }

  // Orthogonal initialisation (Saxe et al., as torch.nn.init.orthogonal_): each weight matrix is
  // the orthogonal factor of a Gaussian matrix (sign-corrected so the distribution is uniform),
  // times hidden_gain for hidden layers and output_gain for the last; biases zero.
  template <typename Generator>
  void initialize(Scalar* params, Generator& gen, double hidden_gain, double output_gain) const {
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int k = 0; k < num_layers(); ++k) {
      const int rows = sizes_[k + 1], cols = sizes_[k];
      const int big = std::max(rows, cols), small = std::min(rows, cols);
      Eigen::MatrixXd g(big, small);
      for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(gen);
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
      Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(big, small);
      const Eigen::VectorXd d = qr.matrixQR().diagonal();
      for (int j = 0; j < small; ++j)
        if (d(j) < 0) q.col(j) = -q.col(j);
      const Eigen::MatrixXd w = rows >= cols ? q : Eigen::MatrixXd(q.transpose());
      const double gain = k + 1 == num_layers() ? output_gain : hidden_gain;
      Eigen::Map<Matrix>(params + weight_offsets_[k], rows, cols) =
          (gain * w).template cast<Scalar>();
      Eigen::Map<Vector>(params + bias_offsets_[k], rows).setZero();
    }
  }

  // Forward pass on a batch (inputs x B); returns a reference to the output (outputs x B) in cache.
  const Matrix& forward(const Scalar* params, const Eigen::Ref<const Matrix>& input,
                        Cache& cache) const {
    if (input.rows() != inputs())
      detail::throw_bad_argument("input", std::to_string(input.rows()) + " rows",
                                 "must have " + std::to_string(inputs()) + " rows");
    cache.activations.resize(static_cast<std::size_t>(num_layers()) + 1);
    cache.activations[0] = input;
    for (int k = 0; k < num_layers(); ++k) {
      Matrix& out = cache.activations[k + 1];
      out.noalias() = weight(params, k) * cache.activations[k];
      out.colwise() += bias(params, k);
      if (k + 1 < num_layers()) {
        if (activation_ == Activation::kTanh)
          out = out.array().tanh();
        else
          out = out.array().max(Scalar(0));
      }
    }
    return cache.activations.back();
  }

  // Backward pass: adds dL/dparams into grads given dL/doutput (outputs x B) of the forward pass
  // that filled `cache`. `delta` is overwritten (it is the working buffer).
  void backward(const Scalar* params, Scalar* grads, Cache& cache, Matrix& delta) const {
    for (int k = num_layers() - 1; k >= 0; --k) {
      const Matrix& in = cache.activations[k];
      Eigen::Map<Matrix>(grads + weight_offsets_[k], sizes_[k + 1], sizes_[k]).noalias() +=
          delta * in.transpose();
      Eigen::Map<Vector>(grads + bias_offsets_[k], sizes_[k + 1]).noalias() +=
          delta.rowwise().sum();
      if (k == 0) break;
      Matrix& next = cache.scratch;
      next.noalias() = weight(params, k).transpose() * delta;
      // in = act(pre): tanh' = 1 - tanh^2, relu' = [in > 0]
      if (activation_ == Activation::kTanh)
        next.array() *= (Scalar(1) - in.array().square());
      else
        next.array() *= (in.array() > Scalar(0)).template cast<Scalar>();
      delta.swap(next);
    }
  }

 private:
  std::vector<int> sizes_;
  Activation activation_ = Activation::kTanh;
  std::vector<Eigen::Index> weight_offsets_, bias_offsets_;
  Eigen::Index num_params_ = 0;
};

}  // namespace codex
