// The min-weight force-closure metric of a grasp, l*(contacts), with exact gradients with respect
// to every contact position and normal, ready to be chained with fingertip Jacobians.
//
// Gradients. dl*/dW = y alpha' (min_weight_lp.hpp). For contact i with pyramid edges
// f_ij = R_i(n_i) e_j and torques p_i x f_ij / s (s = torque_scale):
//   dl*/dp_i = F_i x y_tau / s,                    F_i = sum_j alpha_ij f_ij
//   dl*/df_ij = alpha_ij h_i,                       h_i = y_f + (y_tau x p_i) / s
//   dl*/dn_i = P_i sum_j alpha_ij (df_ij/dn)' h_i   (through the contact frame's dependence on n)
// with y = [y_f; y_tau]. The normal enters as the direction n / |n| (P_i = I - n n' at |n| = 1), so
// the normal gradient is tangent to the unit sphere: a caller with n = -grad sdf / |grad sdf|
// chains it through dn/dq directly. The contact frame's tangent t_x is the projection of a fixed
// axis a (the contact's tangent, or the default axis of contact_frame), t_x = (a - (a.n) n) / |a -
// (a.n) n|; its derivative is part of dl*/dn. The default axis switches from x to y where |n_x|
// crosses 0.9, so l* jumps there for contacts without an explicit tangent; give one to avoid it. At
// degenerate LP vertices these are the gradients of the smooth piece the solver ended on.
#pragma once

#include <codex/grasp/min_weight_lp.hpp>
#include <codex/grasp/smoothed_min_weight.hpp>
#include <codex/grasp/wrench_matrix.hpp>

#include <vector>

namespace codex {

// Gradient of l* with respect to each contact's position and (unit) normal, object frame.
struct ContactGradient {
  Vector3 dl_dp = Vector3::Zero();
  Vector3 dl_dn = Vector3::Zero();
};

// Evaluates l* of grasps; holds the wrench matrix and LP workspace so that repeated evaluations of
// grasps with the same contact count do not allocate. One evaluator per thread.
class MinWeightMetric {
 public:
  MinWeightMetric() : MinWeightMetric(FrictionModel{}) {}
  explicit MinWeightMetric(FrictionModel model, MinWeightSolver::Options lp_options = {})
      : model_(model), solver_(lp_options) {
    detail::validate_friction_model(model_);
    friction_pyramid_edges(model_.mu, model_.num_edges, edges_);
  }

  const FrictionModel& model() const { return model_; }

  // l* of the grasp. Throws codex::Error on bad contacts (named by index and field).
  const MinWeightSolution& evaluate(std::span<const Contact> contacts) {
    primitive_wrench_matrix(contacts, model_, edges_, W_);
    return solver_.solve(W_);
  }

  // l* and its gradient: gradients must have one entry per contact (resized if not).
  const MinWeightSolution& evaluate_with_gradient(std::span<const Contact> contacts,
                                                  std::vector<ContactGradient>& gradients) {
    evaluate(contacts);
    return gradient_of_last_evaluation(contacts, gradients);
  }

  // The gradient of the last evaluate()'s l*, without solving the LP again (for a caller that
  // asks for the value first and decides later whether it needs the gradient there). contacts
  // must be the ones that evaluate() was given, unchanged; the solution is returned again.
  const MinWeightSolution& gradient_of_last_evaluation(std::span<const Contact> contacts,
                                                       std::vector<ContactGradient>& gradients) {
    check_last_evaluation(contacts, "gradient_of_last_evaluation");
    const MinWeightSolution& sol = solver_.solution();
    gradients.resize(contacts.size());
    if (sol.status != LpStatus::kOptimal) {
      for (auto& g : gradients) g = ContactGradient{};
      return sol;
    }
    contact_gradients(contacts, solver_.dual(), solver_.alpha(), gradients);
    return sol;
  }

  // The barrier-smoothed l*, V (smoothed_min_weight.hpp, tau = kappa / m), of the grasp of the last
  // evaluate(), started from that evaluation's LP optimum, and V's gradient with respect to every
  // contact's position and normal (chained as l*'s is). contacts must be the ones evaluate() was
  // given, unchanged. When the last LP was not optimal, or Newton's method did not converge, the
  // solution says so (converged = false) and the gradients are zero.
  const SmoothedMinWeightSolution& smoothed_of_last_evaluation(
      double kappa, std::span<const Contact> contacts, std::vector<ContactGradient>& gradients) {
    check_last_evaluation(contacts, "smoothed_of_last_evaluation");
    gradients.resize(contacts.size());
    const MinWeightSolution& sol = solver_.solution();
    if (sol.status != LpStatus::kOptimal) {
      smoothed_failed_ = SmoothedMinWeightSolution{};
      for (auto& g : gradients) g = ContactGradient{};
      return smoothed_failed_;
    }
    // The LP's bound multipliers mu_j = z - w_j'y start Newton's method near the central path.
    mu_.resize(W_.cols());
    mu_.noalias() = W_.transpose() * solver_.dual();
    mu_ = solver_.dual_offset() - mu_.array();
    const SmoothedMinWeightSolution& smooth =
        smoothed_.solve(W_, solver_.alpha(), sol.l_star, kappa, &mu_);
    if (!smooth.converged) {
      for (auto& g : gradients) g = ContactGradient{};
      return smooth;
    }
    contact_gradients(contacts, smoothed_.dual(), smoothed_.alpha(), gradients);
    return smooth;
  }

  const MinWeightSolver& solver() const { return solver_; }
  const SmoothedMinWeightSolver& smoothed_solver() const { return smoothed_; }
  const WrenchMatrix& wrench_matrix() const { return W_; }

 private:
  void check_last_evaluation(std::span<const Contact> contacts, const char* what) const {
    if (static_cast<Eigen::Index>(contacts.size()) * model_.num_edges != W_.cols())
      throw Error(std::string("MinWeightMetric::") + what + ": " +
                  std::to_string(contacts.size()) + " contacts, but the last evaluate() had " +
                  std::to_string(W_.cols() / model_.num_edges) +
                  " (pass the contacts that were evaluated)");
  }
  // dV/dp_i and dV/dn_i of a value V with dV/dW = y alpha' (l*, or its smoothed form).
  void contact_gradients(std::span<const Contact> contacts, const Eigen::Matrix<double, 6, 1>& y,
                         const Eigen::VectorXd& alpha,
                         std::vector<ContactGradient>& gradients) const {
    const Vector3 y_f = y.head<3>();
    const Vector3 y_tau = y.tail<3>() / model_.torque_scale;
    const int ns = model_.num_edges;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const Contact& c = contacts[i];
      const double mu = c.mu.value_or(model_.mu);
      // Weighted sums of the pyramid edge coordinates: F_i = R_i e_bar.
      const auto alpha_i = alpha.segment(static_cast<Eigen::Index>(i) * ns, ns);
      Vector3 e_bar = Vector3::Zero();
      if (c.mu && *c.mu != model_.mu) {
        for (int j = 0; j < ns; ++j) e_bar += alpha_i(j) * friction_pyramid_edge(mu, ns, j);
      } else {
        for (int j = 0; j < ns; ++j) e_bar += alpha_i(j) * edges_.col(j);
      }
      const Vector3& n = c.n_object;
      const Vector3 a = c.tangent_object ? *c.tangent_object : default_tangent_reference(n);
      const double a_n = a.dot(n);
      const Vector3 u = a - a_n * n;
      const double u_norm = u.norm();
      const Vector3 tx = u / u_norm;
      const Vector3 ty = n.cross(tx);
      const Vector3 F = e_bar.x() * tx + e_bar.y() * ty + e_bar.z() * n;
      const Vector3 h = y_f + y_tau.cross(c.p_object);
      // g_n = (dtx/dn)' h ex + (dty/dn)' h ey + h ez with dty/dn = -hat(tx) + hat(n) dtx/dn, so
      // g_n = (dtx/dn)' (ex h + ey h x n) + ey tx x h + ez h, and (dtx/dn)' v = du/dn' P v / |u|
      // with P = I - tx tx' and du/dn = -(a.n) I - n a' (u = a - (a.n) n at fixed a).
      const Vector3 v = e_bar.x() * h + e_bar.y() * h.cross(n);
      const Vector3 pv = v - tx.dot(v) * tx;
      const Vector3 dtx_t_v = (-a_n * pv - n.dot(pv) * a) / u_norm;
      const Vector3 g_n = dtx_t_v + e_bar.y() * tx.cross(h) + e_bar.z() * h;
      gradients[i].dl_dp = F.cross(y_tau);
      gradients[i].dl_dn = g_n - n.dot(g_n) * n;
    }
  }

  FrictionModel model_;
  MinWeightSolver solver_;
  SmoothedMinWeightSolver smoothed_;
  SmoothedMinWeightSolution smoothed_failed_;
  Eigen::VectorXd mu_;  // the LP's bound multipliers (smoothed_of_last_evaluation)
  PyramidEdges edges_;
  WrenchMatrix W_;
};

// Everything about one grasp's l*, by value (allocates; for casual use and tools).
struct MinWeightReport {
  MinWeightSolution solution;
  Eigen::VectorXd alpha;
  std::vector<int> basis;
  std::vector<ContactGradient> gradients;
};

inline MinWeightReport min_weight_report(std::span<const Contact> contacts,
                                         const FrictionModel& model = {}) {
  MinWeightMetric metric(model);
  MinWeightReport report;
  report.solution = metric.evaluate_with_gradient(contacts, report.gradients);
  report.alpha = metric.solver().alpha();
  for (int j : metric.solver().basis())
    if (j >= 0) report.basis.push_back(j);
  return report;
}

}  // namespace codex
