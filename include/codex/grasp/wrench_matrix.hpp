// The friction pyramid and the primitive wrench matrix W = G (I ⊗ F) of a grasp.
//
// Column i*ns + j of W is the unit force along edge j of contact i's friction pyramid, stacked with
// its torque about the object-frame origin (divided by FrictionModel::torque_scale):
//   w_ij = [f_ij; p_i x f_ij / torque_scale],  f_ij = R_i e_j,  R_i = [t_x, t_y, n_i],
//   e_j = [mu cos(2 pi j / ns), mu sin(2 pi j / ns), 1] / sqrt(1 + mu^2)   (unit norm).
#pragma once

#include <codex/geometry/frames.hpp>
#include <codex/grasp/contact.hpp>

#include <cmath>
#include <numbers>

namespace codex {

using WrenchMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Pyramid edge j of ns in the contact frame (z = inward normal), unit norm.
inline Vector3 friction_pyramid_edge(double mu, int num_edges, int j) {
  const double angle = 2.0 * std::numbers::pi * j / num_edges;
  return Vector3(mu * std::cos(angle), mu * std::sin(angle), 1.0) / std::sqrt(1.0 + mu * mu);
}

// The contact frame [t_x, t_y, n] a contact's pyramid is built in.
inline Matrix3 contact_frame(const Contact& c) {
  return c.tangent_object ? contact_frame(c.n_object, *c.tangent_object)
                          : contact_frame(c.n_object);
}

// The ns pyramid edges of one friction coefficient, as the columns of a 3 x ns matrix.
using PyramidEdges = Eigen::Matrix<double, 3, Eigen::Dynamic>;

inline void friction_pyramid_edges(double mu, int num_edges, PyramidEdges& edges) {
  if (edges.cols() != num_edges) edges.resize(3, num_edges);
  for (int j = 0; j < num_edges; ++j) edges.col(j) = friction_pyramid_edge(mu, num_edges, j);
}

namespace detail {
// Fills W (already 6 x nc*ns) without validating; the public functions validate first. `edges` are
// the pyramid edges of model.mu (contacts with their own mu get theirs computed here).
inline void fill_wrench_matrix(std::span<const Contact> contacts, const FrictionModel& model,
                               const PyramidEdges& edges, Eigen::Ref<WrenchMatrix> W) {
  const int ns = model.num_edges;
  const double inv_scale = 1.0 / model.torque_scale;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    // Normals were validated by the caller; only an explicit tangent still needs its check.
    const Matrix3 R = c.tangent_object ? contact_frame(c.n_object, *c.tangent_object)
                                       : contact_frame_of_unit_normal(c.n_object);
    // [f; p x f / s] = G e with G = [R; hat(p) R / s]: one 6 x 3 map per contact.
    Eigen::Matrix<double, 6, 3> G;
    G.topRows<3>() = R;
    G.bottomRows<3>().noalias() = (inv_scale * hat(c.p_object)) * R;
    const Eigen::Index first = static_cast<Eigen::Index>(i) * ns;
    if (c.mu && *c.mu != model.mu) {
      for (int j = 0; j < ns; ++j)
        W.col(first + j).noalias() = G * friction_pyramid_edge(*c.mu, ns, j);
    } else {
      for (int j = 0; j < ns; ++j) W.col(first + j).noalias() = G * edges.col(j);
    }
  }
}
}  // namespace detail

// Writes the wrench matrix with pyramid edges precomputed for model.mu (see
// friction_pyramid_edges); W is resized only if its size differs, so reusing W and edges does not
// allocate.
inline void primitive_wrench_matrix(std::span<const Contact> contacts, const FrictionModel& model,
                                    const PyramidEdges& edges, WrenchMatrix& W) {
  detail::validate_friction_model(model);
  detail::validate_contacts(contacts);
  if (edges.cols() != model.num_edges)
    detail::throw_bad_argument("edges", std::to_string(edges.cols()) + " columns",
                               "must have FrictionModel::num_edges columns");
  const Eigen::Index m = static_cast<Eigen::Index>(contacts.size()) * model.num_edges;
  if (W.cols() != m) W.resize(6, m);
  detail::fill_wrench_matrix(contacts, model, edges, W);
}

// Writes the 6 x (nc*ns) primitive wrench matrix into W (resized only if its size differs, so a
// reused matrix does not allocate).
inline void primitive_wrench_matrix(std::span<const Contact> contacts, const FrictionModel& model,
                                    WrenchMatrix& W) {
  detail::validate_friction_model(model);
  PyramidEdges edges;
  friction_pyramid_edges(model.mu, model.num_edges, edges);
  primitive_wrench_matrix(contacts, model, edges, W);
}

inline WrenchMatrix primitive_wrench_matrix(std::span<const Contact> contacts,
                                            const FrictionModel& model) {
  WrenchMatrix W;
  primitive_wrench_matrix(contacts, model, W);
  return W;
}

}  // namespace codex
