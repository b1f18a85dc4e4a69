// The Franka Emika Panda arm from its modified (Craig) DH parameters, joint limits from the
// datasheet, a configurable flange-to-hand mount, and damped least-squares inverse kinematics.
//
// Joint i's origin in link i-1 is RotX(alpha_{i-1}) TransX(a_{i-1}) TransZ(d_i); the joint turns
// about its z axis. The flange is fixed at d = 0.107 m beyond joint 7; the hand (e.g. a LEAP palm)
// is the flange composed with T_flange_hand.
#pragma once

#include <codex/kinematics/kinematic_tree.hpp>

#include <Eigen/Cholesky>

#include <array>
#include <numbers>
#include <random>

namespace codex {

struct PandaLimits {
  static constexpr std::array<double, 7> kQMax = {2.8973, 1.7628, 2.8973, -0.0698,
                                                  2.8973, 3.7525, 2.8973};
  static constexpr std::array<double, 7> kQMin = {-2.8973, -1.7628, -2.8973, -3.0718,
                                                  -2.8973, -0.0175, -2.8973};
  static constexpr std::array<double, 7> kDqMax = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  static constexpr std::array<double, 7> kDdqMax = {15, 7.5, 10, 12.5, 15, 20, 20};
  static constexpr std::array<double, 7> kJerkMax = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  static constexpr std::array<double, 7> kTauMax = {87, 87, 87, 87, 12, 12, 12};
  static constexpr double kDtauMax = 1000;
};

struct IkOptions {
  int max_iterations = 200;
  double damping = 0.05;  // lambda of J'(J J' + lambda^2 I)^-1
  double position_tolerance_m = 1e-4;
  double rotation_tolerance_rad = 1e-3;
  double max_step_rad = 0.2;  // per-iteration joint step cap
  int restarts = 8;           // random restarts (within limits) after a failed start
};

struct IkResult {
  Eigen::VectorXd q;
  bool success = false;  // both tolerances met within the limits
  double position_error_m = 0, rotation_error_rad = 0;
  int iterations = 0, restarts_used = 0;
};

class PandaArm {
 public:
  static constexpr int kNumJoints = 7;

  explicit PandaArm(Pose T_flange_hand = Pose::Identity())
      : tree_("panda_link0"), T_flange_hand_(T_flange_hand) {
    require_rigid("T_flange_hand", T_flange_hand);
    const double h = std::numbers::pi / 2;
    // (a_{i-1}, d_i, alpha_{i-1}) for joints 1..7.
    const std::array<std::array<double, 3>, 7> dh = {{{0, 0.333, 0},
                                                      {0, 0, -h},
                                                      {0, 0.316, h},
                                                      {0.0825, 0, h},
                                                      {-0.0825, 0.384, -h},
                                                      {0, 0, h},
                                                      {0.088, 0, h}}};
    int link = 0;
    for (int i = 0; i < 7; ++i) {
      JointSpec j;
      j.name = "panda_joint" + std::to_string(i + 1);
      j.parent_link = link;
      j.T_parent_joint = dh_origin(dh[i][0], dh[i][1], dh[i][2]);
      j.axis = Vector3::UnitZ();
      j.lower = PandaLimits::kQMin[i];
      j.upper = PandaLimits::kQMax[i];
      link = tree_.add_joint(j, "panda_link" + std::to_string(i + 1));
    }
    JointSpec flange;
    flange.name = "panda_joint8";
    flange.type = JointType::kFixed;
    flange.parent_link = link;
    flange.T_parent_joint = dh_origin(0, 0.107, 0);
    flange_link_ = tree_.add_joint(flange, "panda_link8");
  }

  // RotX(alpha) TransX(a) TransZ(d).
  static Pose dh_origin(double a, double d, double alpha) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(alpha, Vector3::UnitX()).toRotationMatrix();
    T.translation() = Vector3(a, 0, 0) + T.linear() * Vector3(0, 0, d);
    return T;
  }

  const KinematicTree& tree() const { return tree_; }
  int flange_link() const { return flange_link_; }
  const Pose& T_flange_hand() const { return T_flange_hand_; }

  Pose flange_pose(const Eigen::VectorXd& q, const Pose& T_world_base = Pose::Identity()) const {
    KinematicState s = tree_.make_state();
    tree_.forward_kinematics(q, T_world_base, s);
    return s.T_world_link[static_cast<std::size_t>(flange_link_)];
  }
  Pose hand_pose(const Eigen::VectorXd& q, const Pose& T_world_base = Pose::Identity()) const {
    return flange_pose(q, T_world_base) * T_flange_hand_;
  }

  // Damped least squares for T_base_hand_target (the hand pose in the arm's base frame), starting
  // at q_start, then from random configurations within the limits. Joints are clamped to their
  // limits every step, so a returned q is always within them; success says whether the target was
  // met.
  template <typename Generator>
  IkResult inverse_kinematics(const Pose& T_base_hand_target, const Eigen::VectorXd& q_start,
                              Generator& gen, const IkOptions& options = {}) const {
    require_rigid("T_base_hand_target", T_base_hand_target);
    tree_.check_configuration(q_start);
    IkResult best;
    best.position_error_m = best.rotation_error_rad = std::numeric_limits<double>::infinity();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int attempt = 0; attempt <= options.restarts; ++attempt) {
      Eigen::VectorXd q(7);
      if (attempt == 0) {
        q = tree_.clamp_to_limits(q_start);
      } else {
        for (int i = 0; i < 7; ++i)
          q(i) = tree_.lower_limits()(i) +
                 u(gen) * (tree_.upper_limits()(i) - tree_.lower_limits()(i));
      }
      IkResult r = solve_from(T_base_hand_target, q, options);
      r.restarts_used = attempt;
      if (r.success) return r;
      if (r.position_error_m + 0.1 * r.rotation_error_rad <
          best.position_error_m + 0.1 * best.rotation_error_rad)
        best = r;
    }
    return best;
  }

 private:
  IkResult solve_from(const Pose& target, Eigen::VectorXd q, const IkOptions& o) const {
    KinematicState s = tree_.make_state();
    KinematicTree::Jacobian J(6, 7);
    IkResult r;
    const Vector3 p_hand_in_flange = T_flange_hand_.translation();
    for (int it = 0;; ++it) {
      tree_.forward_kinematics(q, Pose::Identity(), s);
      const Pose T = s.T_world_link[static_cast<std::size_t>(flange_link_)] * T_flange_hand_;
      Vector6 e;
      e.head<3>() = target.translation() - T.translation();
      e.tail<3>() =
          so3_log(Matrix3(target.linear() * T.linear().transpose()));  // world-frame rotation error
      r.position_error_m = e.head<3>().norm();
      r.rotation_error_rad = e.tail<3>().norm();
      r.iterations = it;
      if (r.position_error_m < o.position_tolerance_m &&
          r.rotation_error_rad < o.rotation_tolerance_rad) {
        r.success = true;
        break;
      }
      if (it >= o.max_iterations) break;
      tree_.point_jacobian(s, flange_link_, p_hand_in_flange, J);
      const Matrix6 JJt = J * J.transpose() + o.damping * o.damping * Matrix6::Identity();
      Eigen::VectorXd dq = J.transpose() * JJt.ldlt().solve(e);
      const double biggest = dq.cwiseAbs().maxCoeff();
      if (biggest > o.max_step_rad) dq *= o.max_step_rad / biggest;
      q = tree_.clamp_to_limits(q + dq);
    }
    r.q = q;
    return r;
  }

  KinematicTree tree_;
  Pose T_flange_hand_;
  int flange_link_ = 0;
};

}  // namespace codex
