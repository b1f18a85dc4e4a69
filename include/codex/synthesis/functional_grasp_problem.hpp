// The functional grasp problem, Eq. 1 of the CoDex paper on FRoGGeR's formulation, for any hand
// (a HandModel: LeapHand by default, AllegroHand, ...) on a floating palm around an object given by
// its signed distance field (object frame):
//
//   maximise l*(q)
//   s.t.  |sdf(p_i(q))| <= contact_tolerance                 every fingertip i touches the surface
//         d_j(q) >= collision_margin                          every non-fingertip capsule vs object
//         d_j(q) >= -fingertip_penetration                    fingertip capsules vs object
//         d_j(q) >= table_margin                              every capsule vs the table plane
//         lower <= q <= upper                                 joint limits (bounds)
//         l_bar(q) >= l_bar_min                               (FRoGGeR's cutoff, 0.3)
//         D_fg(q) >= finger_collision_margin                  finger f vs finger g, every pair
//         |p_{i_act}(q) - p_act| <= actuation_distance        the actuation finger on the actuator
//         n_pad(q, i_act) . d_act >= cos(actuation_angle)     pressing along d_act
//
// l* is the min-weight metric over the fingertip contacts (all Hand::kNumFingers), or over all but
// the actuation finger's when ActuationSpec::exclude_from_force_closure is set. With
// FunctionalGraspOptions::l_star_smoothing = kappa > 0 the objective is l*'s barrier-smoothed
// value V instead (smoothed_min_weight.hpp), a codex addition; the constraint keeps l*.
//
// Variables x (6 + Hand::kNumJoints): palm position t (3, m) and rotation vector r (3, rad) of
// T_object_palm = (exp(r), t), then the hand's joints in its own order. Constraints are written
// c(x) <= 0 for NLopt, and every one has an analytic gradient: fingertip and capsule points
// through the floating-base Jacobian (rotation columns times the SO(3) left Jacobian of r), l*
// through dl*/dp and dl*/dn of the force-closure module with dn/dp = -(I - n n') H / |grad sdf|
// from the field's Hessian.
//
// Conventions. n_pad here is the pad's outward normal (Hand::pad_normal, pointing from the
// finger into what it touches), so "pressing along the inward surface normal d_act" reads n_pad .
// d_act >= cos; the paper writes the same with its pad normal pointing into the finger, n .
// (-d_act) >= cos. The fingertip capsules may penetrate the object by fingertip_penetration (soft
// pads; FRoGGeR allows 3-5 mm) but other links must keep collision_margin. Capsule distances are
// the SDF at `capsule_samples` points along the axis minus the radius
// (HandCollisionModel::sdf_distances): non-smooth where the closest sample changes, smooth
// elsewhere. D_fg is the least distance between the capsules of the distal three links (pip, dip,
// fingertip) of fingers f and g, segment-to-segment minus both radii (Ericson's closest points): one
// constraint per finger pair, non-smooth only where the closest capsule pair changes. Eq. 1's
// collision term covers the hand against the object and the table; fingers passing through each
// other are a codex addition (FunctionalGraspOptions::finger_collision; off by default for now).
// Pyramid tangents are fixed per solve (set_contact_tangents) so that l* is smooth in q
// within a solve.
#pragma once

#include <codex/geometry/segment_distance.hpp>
#include <codex/geometry/signed_distance.hpp>
#include <codex/grasp/min_weight.hpp>
#include <codex/kinematics/hand_collision.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace codex {

// Which fingers of a hand (Finger = Hand::Finger) may press where; ActuationSpec is LEAP's.
template <typename Finger>
struct BasicActuationSpec {
  Vector3 p_act_object = Vector3::Zero();   // actuation point on the surface (m)
  Vector3 d_act_object = Vector3::UnitZ();  // inward surface normal there: the pressing direction
  std::vector<Finger> allowed_fingers = {static_cast<Finger>(0)};
  // The paper's Eq. 1 takes force closure over all four fingertips, the actuation finger's among
  // them. When true, l* is taken over the other three only: the grasp must hold the object without
  // the actuation finger, so that the finger can press (and the mechanism give way under it) without
  // breaking the grasp. A codex option for actuators pressed along the axis the hand holds the
  // object by (a top button); the actuation finger must still touch p_act.
  bool exclude_from_force_closure = false;
};
using ActuationSpec = BasicActuationSpec<LeapFinger>;

struct FunctionalGraspOptions {
  FrictionModel friction{0.5, 4, 1.0};    // the paper's mu = 0.5
  double contact_tolerance_m = 5e-4;      // paper: 0.5 mm
  double collision_margin_m = 1e-3;       // FRoGGeR: 1 mm
  double fingertip_penetration_m = 4e-3;  // fingertip capsules may press in (FRoGGeR: 3-5 mm)
  double table_height_m = -1e9;           // object-frame z of the table top; default: no table
  double table_margin_m = 2e-3;
  double l_bar_min = 0.3;              // FRoGGeR's feasibility cutoff
  double actuation_distance_m = 0.01;  // codex default (the paper gives no value)
  double actuation_angle_rad = 30.0 * std::numbers::pi / 180.0;  // codex default
  int capsule_samples = 5;
  double palm_range_m = 0.3;  // palm position bounds: object box grown by this
  // Fingers may not pass through each other (a codex addition to Eq. 1). Off by default for now:
  // turning it on changes the candidates of all six example tasks, and their end-to-end table has
  // not been re-measured with it yet (benchmarks/README.md).
  bool finger_collision = false;
  double finger_collision_margin_m = 0.0;  // least distance between two fingers' capsules
  // kappa of a barrier-smoothed objective (grasp/smoothed_min_weight.hpp): maximise V, smooth in
  // q and within kappa of l* (l_tau in [l* - kappa, l*]), instead of l*, whose kinks a quasi-Newton
  // method stalls on. The force-closure constraint l_bar >= l_bar_min stays exact, and candidates
  // report the exact l*. 0: the exact l* (FRoGGeR's objective). A codex addition.
  double l_star_smoothing = 0.0;
};

// Every constraint's value at a configuration (each <= 0 when satisfied), for reporting and checks.
struct ConstraintValues {
  std::vector<double> contact;           // |sdf(p_i)| - tolerance, per finger
  std::vector<double> object_collision;  // (required distance) - d_j, per capsule
  std::vector<double> table_collision;   // table_margin - d_j, per capsule (empty without table)
  double force_closure = 0;              // l_bar_min - l_bar
  double actuation_distance = 0;         // |p_act_tip - p_act| - delta (0 when no actuation)
  double actuation_angle = 0;            // cos(delta_angle) - n_pad . d_act
  double joint_limits = 0;               // max violation of the joint limits
  std::vector<double> finger_collision;  // margin - D_fg, per finger pair (empty when off)
  double worst() const {
    double w = std::max({force_closure, actuation_distance, actuation_angle, joint_limits});
    for (double c : finger_collision) w = std::max(w, c);
    for (double c : contact) w = std::max(w, c);
    for (double c : object_collision) w = std::max(w, c);
    for (double c : table_collision) w = std::max(w, c);
    return w;
  }
};

template <typename Object, typename Hand = LeapHand>
class FunctionalGraspProblem {
  static_assert(check_signed_distance_field<Object>());
  static_assert(check_hand_model<Hand>());

 public:
  using Finger = typename Hand::Finger;
  using Actuation = BasicActuationSpec<Finger>;
  static constexpr int kNumJoints = Hand::kNumJoints;
  static constexpr int kNumFingers = Hand::kNumFingers;
  static constexpr int kNumVariables = 6 + kNumJoints;
  static constexpr Finger finger(int i) { return static_cast<Finger>(i); }

  FunctionalGraspProblem(const Hand& hand, const Object& object, FunctionalGraspOptions options,
                         std::optional<Actuation> actuation, Finger actuation_finger)
      : hand_(&hand),
        object_(&object),
        options_(options),
        actuation_(std::move(actuation)),
        act_finger_(actuation_finger),
        collision_{&hand.collision_capsules()},
        metric_(options.friction),
        state_(hand.tree().make_state()) {
    if (!(options_.l_star_smoothing >= 0) || !std::isfinite(options_.l_star_smoothing))
      throw Error("FunctionalGraspOptions::l_star_smoothing = " +
                  std::to_string(options_.l_star_smoothing) +
                  ": it must be a finite number >= 0 (0 for the exact l*)");
    if (actuation_) {
      detail::require_finite("ActuationSpec::p_act_object", actuation_->p_act_object);
      detail::require_unit("ActuationSpec::d_act_object", actuation_->d_act_object);
    }
    contacts_.resize(kNumFingers);
    for (int i = 0; i < kNumFingers; ++i)
      if (!(actuation_ && actuation_->exclude_from_force_closure && finger(i) == act_finger_))
        holding_.push_back(i);
    holding_contacts_.resize(holding_.size());
    tangent_refs_.fill(Vector3::UnitX());
    for (std::size_t c = 0; c < collision_.size(); ++c) {
      const int link = collision_.capsule(c).link;
      bool tip = false;
      for (int f = 0; f < kNumFingers; ++f) tip = tip || link == hand.fingertip_link(finger(f));
      fingertip_capsule_.push_back(tip);
    }
    if (options_.finger_collision) {
      // The capsules of each finger's distal three links.
      std::array<std::vector<std::size_t>, kNumFingers> distal;
      for (std::size_t c = 0; c < collision_.size(); ++c)
        for (int f = 0; f < kNumFingers; ++f) {
          const auto& links = hand.finger_links(finger(f));
          if (std::find(std::next(std::begin(links)), std::end(links),
                        collision_.capsule(c).link) != std::end(links))
            distal[static_cast<std::size_t>(f)].push_back(c);
        }
      for (std::size_t f = 0; f < kNumFingers; ++f)
        for (std::size_t g = f + 1; g < kNumFingers; ++g) {
          std::vector<std::pair<std::size_t, std::size_t>> pairs;
          for (std::size_t a : distal[f])
            for (std::size_t b : distal[g]) pairs.emplace_back(a, b);
          finger_pairs_.push_back(std::move(pairs));
        }
    }
    capsule_distance_.resize(collision_.size());
    finger_pair_clearance_.resize(finger_pairs_.size());
  }

  // Number of inequality constraints c(x) <= 0.
  int num_constraints() const {
    return 2 * kNumFingers + static_cast<int>(collision_.size()) * (has_table() ? 2 : 1) + 1 +
           (actuation_ ? 2 : 0) + static_cast<int>(finger_pairs_.size());
  }
  bool has_table() const { return options_.table_height_m > -1e8; }
  const FunctionalGraspOptions& options() const { return options_; }
  Finger actuation_finger() const { return act_finger_; }

  static Pose palm_pose(const double* x) {
    return make_pose<double>(so3_exp(Vector3(x[3], x[4], x[5])), Vector3(x[0], x[1], x[2]));
  }
  static Eigen::VectorXd joints(const double* x) {
    return Eigen::Map<const Eigen::VectorXd>(x + 6, kNumJoints);
  }

  // Fixes each contact's friction-pyramid reference axis: the coordinate axis most orthogonal to
  // the contact's current normal.
  void set_contact_tangents(const double* x) {
    update(x);
    for (int i = 0; i < kNumFingers; ++i) {
      const Vector3 n = contact_normal(i);
      Eigen::Index k;
      n.cwiseAbs().minCoeff(&k);
      tangent_refs_[static_cast<std::size_t>(i)] = Vector3::Unit(k);
    }
    have_x_ = false;  // rebuild the contacts with the new references
    update(x);
  }

  // -l*(x) and its gradient (grad may be null).
  double objective(const double* x, double* grad) {
    update(x);
    const MinWeightSolution& sol = force_closure(grad != nullptr);
    if (options_.l_star_smoothing > 0 && sol.status == LpStatus::kOptimal) {
      if (const auto* smooth = smoothed_objective(grad != nullptr)) {
        if (grad) {
          Eigen::Map<Eigen::Matrix<double, 1, kNumVariables>> g(grad);
          g = -smoothed_gradient_;
        }
        return -smooth->value;
      }
      // Newton's method did not converge (a rank-deficient grasp): the exact l* at this x.
    }
    const double l =
        sol.status == LpStatus::kOptimal ? sol.l_star : -1.0 / num_wrench_edges();
    if (grad) {
      Eigen::Map<Eigen::Matrix<double, 1, kNumVariables>> g(grad);
      g.setZero();
      if (sol.status == LpStatus::kOptimal) g = -lp_gradient_;
    }
    return -l;
  }

  // All constraints c(x) <= 0; jac (row-major m x kNumVariables) may be null.
  void constraints(const double* x, double* c, double* jac) {
    update(x);
    const int m = num_constraints();
    if (jac) std::fill(jac, jac + m * kNumVariables, 0.0);
    const auto J_row = [jac](int r) {
      return Eigen::Map<Eigen::Matrix<double, 1, kNumVariables>>(jac + r * kNumVariables);
    };
    // The SDF queries (tips, capsule samples) and the finger-pair search, once per x: the
    // solver's gradient call at a point follows its value call there.
    if (!geometry_valid_) measure_geometry();
    int row = 0;
    // Contacts: sdf - tol <= 0 and -sdf - tol <= 0.
    for (int i = 0; i < kNumFingers; ++i) {
      const Vector3 p = tip_position(i);
      const double d = tip_distance_[static_cast<std::size_t>(i)];
      c[row] = d - options_.contact_tolerance_m;
      c[row + 1] = -d - options_.contact_tolerance_m;
      if (jac) {
        const Eigen::Matrix<double, 1, kNumVariables> g =
            object_->gradient(p).transpose() * tip_jacobian(i);
        J_row(row) = g;
        J_row(row + 1) = -g;
      }
      row += 2;
    }
    // Capsules against the object and the table (gradient rows g' dp/dx formed directly).
    for (std::size_t k = 0; k < collision_.size(); ++k) {
      const int link = collision_.capsule(k).link;
      const auto [d, point] = capsule_distance_[k];
      const double required =
          fingertip_capsule_[k] ? -options_.fingertip_penetration_m : options_.collision_margin_m;
      c[row] = required - d;
      if (jac) add_point_gradient(link, point, -object_->gradient(point), J_row(row));
      ++row;
      if (has_table()) {
        const auto [a, b] = capsule_ends(k);
        const auto [dt, low] = capsule_table_distance(k, a, b);
        c[row] = options_.table_margin_m - dt;
        if (jac) add_point_gradient(link, low, -Vector3::UnitZ(), J_row(row));
        ++row;
      }
    }
    // Force closure: l_bar_min - m l* <= 0.
    {
      const MinWeightSolution& sol = force_closure(jac != nullptr);
      const double m_edges = num_wrench_edges();
      const double l_bar = sol.status == LpStatus::kOptimal ? sol.l_bar : -1.0;
      c[row] = options_.l_bar_min - l_bar;
      if (jac && sol.status == LpStatus::kOptimal) J_row(row) = -m_edges * lp_gradient_;
      ++row;
    }
    if (actuation_) {
      const int f = static_cast<int>(act_finger_);
      const Vector3 diff = tip_position(f) - actuation_->p_act_object;
      // Squared form keeps the gradient defined at the target.
      const double delta = options_.actuation_distance_m;
      c[row] = (diff.squaredNorm() - delta * delta) / (2 * delta);
      if (jac) J_row(row) = (diff.transpose() * tip_jacobian(f)) / delta;
      ++row;
      const Vector3 n = pad_normal(f);
      c[row] = std::cos(options_.actuation_angle_rad) - n.dot(actuation_->d_act_object);
      if (jac) {
        // dn = w x n for the link's angular velocity w: d(n . d)/dx = (n x d) . w = -(d x n) . w.
        const Eigen::Matrix<double, 3, kNumVariables> Jw =
            link_angular_jacobian(hand_->fingertip_link(finger(f)));
        J_row(row) = -(n.cross(actuation_->d_act_object)).transpose() * Jw;
      }
      ++row;
    }
    // Fingers against each other: margin - D_fg <= 0, at the closest capsule pair.
    for (const FingerPairClearance& pair : finger_pair_clearance_) {
      const auto& [best, best_a, best_b, best_points] = pair;
      c[row] = options_.finger_collision_margin_m - best;
      if (jac && best_points.distance > 1e-12) {
        // d(distance)/dx = u . (J_a(point on a) - J_b(point on b)): the closest points' own motion
        // along the segments does not change the distance to first order.
        const auto& ca = collision_.capsule(best_a);
        const auto& cb = collision_.capsule(best_b);
        const Vector3 u =
            (best_points.on_first - best_points.on_second) / best_points.distance;
        add_point_gradient(ca.link, best_points.on_first, -u, J_row(row));
        add_point_gradient(cb.link, best_points.on_second, u, J_row(row));
      }
      ++row;
    }
  }

  // Every constraint's value, computed from scratch (for candidates and independent checks).
  ConstraintValues evaluate_constraints(const double* x) {
    std::vector<double> c(static_cast<std::size_t>(num_constraints()));
    constraints(x, c.data(), nullptr);
    ConstraintValues v;
    int row = 0;
    for (int i = 0; i < kNumFingers; ++i, row += 2) v.contact.push_back(std::max(c[row], c[row + 1]));
    for (std::size_t k = 0; k < collision_.size(); ++k) {
      v.object_collision.push_back(c[row++]);
      if (has_table()) v.table_collision.push_back(c[row++]);
    }
    v.force_closure = c[row++];
    if (actuation_) {
      v.actuation_distance = c[row++];
      v.actuation_angle = c[row++];
    }
    for (std::size_t k = 0; k < finger_pairs_.size(); ++k) v.finger_collision.push_back(c[row++]);
    const Eigen::VectorXd q = joints(x);
    v.joint_limits = std::max((hand_->tree().lower_limits() - q).maxCoeff(),
                              (q - hand_->tree().upper_limits()).maxCoeff());
    return v;
  }

  // After update(x): fingertip positions and inward normals (object frame).
  Vector3 tip_position(int f) const {
    return codex::fingertip_position(*hand_, state_, finger(f));
  }
  Vector3 pad_normal(int f) const {
    return codex::pad_normal_world(*hand_, state_, finger(f));
  }
  Vector3 contact_normal(int i) const { return -object_->gradient(tip_position(i)).normalized(); }
  // Every fingertip contact, and the ones force closure is taken over (all, or all but the
  // actuation finger's with ActuationSpec::exclude_from_force_closure).
  const std::vector<Contact>& contacts() const { return contacts_; }
  const std::vector<Contact>& force_closure_contacts() const { return holding_contacts_; }
  // Number of friction-pyramid edges over the force-closure contacts (the m of l_bar = m l*).
  double num_wrench_edges() const {
    return static_cast<double>(holding_.size()) * options_.friction.num_edges;
  }
  const KinematicState& state() const { return state_; }

  // Jacobians w.r.t. x (3 x kNumVariables) after update(x): of a point fixed on a link, of a link's angular
  // velocity, of a fingertip's contact point.
  Eigen::Matrix<double, 3, kNumVariables> point_jacobian(int link, const Vector3& p_link) const {
    const Vector3 p = state_.T_world_link[static_cast<std::size_t>(link)] * p_link;
    Eigen::Matrix<double, 3, kNumVariables> J = Eigen::Matrix<double, 3, kNumVariables>::Zero();
    for (int r = 0; r < 3; ++r) add_point_gradient(link, p, Vector3::Unit(r), J.row(r));
    return J;
  }
  Eigen::Matrix<double, 3, kNumVariables> link_angular_jacobian(int link) {
    hand_->tree().floating_point_jacobian(state_, link, Vector3::Zero(), J6_);
    Eigen::Matrix<double, 3, kNumVariables> J;
    J.template leftCols<3>().setZero();
    J.template middleCols<3>(3) = J6_.block<3, 3>(3, 3) * left_jacobian_;
    J.template rightCols<kNumJoints>() = J6_.template block<3, kNumJoints>(3, 6);
    return J;
  }
  // g' dp/dx for the point p (object frame) fixed on `link`, added into row (1 x kNumVariables):
  // what g' point_jacobian(link, p_link) gives, without forming the Jacobian. The palm's rotation
  // columns are (p - t) x g through the SO(3) left Jacobian of r.
  template <typename Row>
  void add_point_gradient(int link, const Vector3& p, const Vector3& g, Row&& row) const {
    row.template head<3>() += g.transpose();
    row.template segment<3>(3) +=
        (p - state_.T_world_root.translation()).cross(g).transpose() * left_jacobian_;
    hand_->tree().add_point_gradient(state_, link, p, g, row.template tail<kNumJoints>());
  }

  // Computed once per x (the contact rows, the actuation rows and dl*/dx all use it).
  const Eigen::Matrix<double, 3, kNumVariables>& tip_jacobian(int f) {
    const auto k = static_cast<std::size_t>(f);
    if (!tip_jacobian_valid_[k]) {
      tip_jacobians_[k] =
          point_jacobian(hand_->fingertip_link(finger(f)), hand_->fingertip_point(finger(f)));
      tip_jacobian_valid_[k] = true;
    }
    return tip_jacobians_[k];
  }

  void update(const double* x) {
    if (have_x_ && std::equal(x, x + kNumVariables, x_.begin())) return;
    std::copy(x, x + kNumVariables, x_.begin());
    have_x_ = true;
    tip_jacobian_valid_.fill(false);
    normal_jacobian_valid_.fill(false);
    lp_solved_ = lp_has_gradient_ = geometry_valid_ = false;
    smoothed_solved_ = false;
    hand_->tree().forward_kinematics(joints(x), palm_pose(x), state_);
    left_jacobian_ = detail::so3_left_jacobian<double>(Vector3(x[3], x[4], x[5]));
    for (int i = 0; i < kNumFingers; ++i) {
      Contact& c = contacts_[static_cast<std::size_t>(i)];
      c.p_object = tip_position(i);
      c.n_object = contact_normal(i);
      // The fixed reference, unless the normal has turned almost parallel to it (a fingertip
      // crossing a box edge): then the default reference, accepting the jump in pyramid orientation
      // there.
      const Vector3& ref = tangent_refs_[static_cast<std::size_t>(i)];
      c.tangent_object =
          std::abs(ref.dot(c.n_object)) < 0.95 ? ref : default_tangent_reference(c.n_object);
    }
    for (std::size_t k = 0; k < holding_.size(); ++k)
      holding_contacts_[k] = contacts_[static_cast<std::size_t>(holding_[k])];
  }

 private:
  // After update(x): the object distance at each fingertip, each capsule's object distance and
  // its witness sample, and each finger pair's closest capsules (the constraints' SDF queries).
  void measure_geometry() {
    for (int i = 0; i < kNumFingers; ++i)
      tip_distance_[static_cast<std::size_t>(i)] = object_->distance(tip_position(i));
    for (std::size_t k = 0; k < collision_.size(); ++k) {
      const auto [a, b] = capsule_ends(k);
      capsule_distance_[k] = capsule_object_distance(k, a, b);
    }
    for (std::size_t p = 0; p < finger_pairs_.size(); ++p) {
      FingerPairClearance best{std::numeric_limits<double>::infinity(), 0, 0, {}};
      for (const auto& [a, b] : finger_pairs_[p]) {
        const auto& ca = collision_.capsule(a);
        const auto& cb = collision_.capsule(b);
        const Pose& Ta = state_.T_world_link[static_cast<std::size_t>(ca.link)];
        const Pose& Tb = state_.T_world_link[static_cast<std::size_t>(cb.link)];
        const SegmentClosestPoints cp = closest_points_between_segments(
            Ta * ca.a_link, Ta * ca.b_link, Tb * cb.a_link, Tb * cb.b_link);
        const double d = cp.distance - ca.radius - cb.radius;
        if (d < best.distance) best = {d, a, b, cp};
      }
      finger_pair_clearance_[p] = best;
    }
    geometry_valid_ = true;
  }

  // The force-closure LP at the current x, solved once per x however many times the
  // objective and the constraints ask (with dl*/dx in lp_gradient_ when with_gradient).
  const MinWeightSolution& force_closure(bool with_gradient) {
    if (lp_solved_ && (lp_has_gradient_ || !with_gradient)) return lp_solution_;
    if (lp_solved_)  // solved at this x without the gradient: metric_'s last solve is this one
      lp_solution_ = metric_.gradient_of_last_evaluation(holding_contacts_, contact_grad_);
    else
      lp_solution_ = with_gradient ? metric_.evaluate_with_gradient(holding_contacts_, contact_grad_)
                                   : metric_.evaluate(holding_contacts_);
    lp_solved_ = true;
    lp_has_gradient_ = with_gradient;
    if (with_gradient && lp_solution_.status == LpStatus::kOptimal)
      lp_gradient_ = l_star_gradient(contact_grad_);
    return lp_solution_;
  }

  // The smoothed objective V at the current x, once per x (after force_closure found the LP
  // optimal), with dV/dx in smoothed_gradient_; null when Newton's method did not converge.
  const SmoothedMinWeightSolution* smoothed_objective(bool with_gradient) {
    if (!smoothed_solved_) {
      // metric_'s last evaluate() is this x's (force_closure ran first).
      smoothed_solution_ = metric_.smoothed_of_last_evaluation(
          options_.l_star_smoothing, holding_contacts_, smoothed_contact_grad_);
      smoothed_solved_ = true;
      smoothed_has_gradient_ = false;
    }
    if (!smoothed_solution_.converged) return nullptr;
    if (with_gradient && !smoothed_has_gradient_) {
      smoothed_gradient_ = l_star_gradient(smoothed_contact_grad_);
      smoothed_has_gradient_ = true;
    }
    return &smoothed_solution_;
  }

  // dl*/dx (or dV/dx) from the contact gradients of the last evaluation.
  Eigen::Matrix<double, 1, kNumVariables> l_star_gradient(
      const std::vector<ContactGradient>& contact_grad) {
    Eigen::Matrix<double, 1, kNumVariables> g = Eigen::Matrix<double, 1, kNumVariables>::Zero();
    for (std::size_t k = 0; k < holding_.size(); ++k) {
      const int i = holding_[k];
      const Matrix3& dn_dp = normal_jacobian(i);
      const Vector3 total = contact_grad[k].dl_dp + dn_dp.transpose() * contact_grad[k].dl_dn;
      g += total.transpose() * tip_jacobian(i);
    }
    return g;
  }

  // dn/dp of fingertip i's contact normal n = -grad sdf / |grad sdf| at its point, after update(x):
  // -(I - n n') H / |grad sdf| with H the field's Hessian; once per x (dl*/dx and dV/dx both
  // need it at an accepted point).
  const Matrix3& normal_jacobian(int i) {
    const auto k = static_cast<std::size_t>(i);
    if (!normal_jacobian_valid_[k]) {
      const Vector3 p = contacts_[k].p_object;
      const Vector3 grad = object_->gradient(p);
      const double gn = grad.norm();
      const Vector3 n = -grad / gn;
      normal_jacobians_[k] =
          -(Matrix3::Identity() - n * n.transpose()) * object_->hessian(p) / gn;
      normal_jacobian_valid_[k] = true;
    }
    return normal_jacobians_[k];
  }

  // Capsule k's end points in the object frame.
  std::pair<Vector3, Vector3> capsule_ends(std::size_t k) const {
    const auto& cap = collision_.capsule(k);
    const Pose& T = state_.T_world_link[static_cast<std::size_t>(cap.link)];
    return {T * cap.a_link, T * cap.b_link};
  }
  // Object distance of capsule k (end points a, b in the object frame) and the sample point
  // (object frame) that attains it.
  std::pair<double, Vector3> capsule_object_distance(std::size_t k, const Vector3& a,
                                                     const Vector3& b) const {
    const int n = std::max(2, options_.capsule_samples);
    double best = std::numeric_limits<double>::infinity();
    Vector3 best_point = a;
    for (int s = 0; s < n; ++s) {
      const Vector3 p = a + (b - a) * (double(s) / (n - 1));
      const double d = object_->distance(p);
      if (d < best) {
        best = d;
        best_point = p;
      }
    }
    return {best - collision_.capsule(k).radius, best_point};
  }
  // Table clearance of capsule k and its lower end point (object frame).
  std::pair<double, Vector3> capsule_table_distance(std::size_t k, const Vector3& a,
                                                    const Vector3& b) const {
    const Vector3& low = a.z() <= b.z() ? a : b;
    return {low.z() - options_.table_height_m - collision_.capsule(k).radius, low};
  }

  const Hand* hand_;
  const Object* object_;
  FunctionalGraspOptions options_;
  std::optional<Actuation> actuation_;
  Finger act_finger_;
  // The hand's collision capsules (its own list; synthesis measures them against the object's SDF,
  // so no collision-library geometry is built per problem).
  struct Capsules {
    const std::vector<LinkCapsule>* list;
    std::size_t size() const { return list->size(); }
    const LinkCapsule& capsule(std::size_t i) const { return (*list)[i]; }
  } collision_;
  std::vector<bool> fingertip_capsule_;
  // Per finger pair (index-middle, index-ring, index-thumb, middle-ring, middle-thumb, ring-thumb):
  // the capsule index pairs whose least distance is D_fg.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> finger_pairs_;
  MinWeightMetric metric_;
  KinematicState state_;
  std::vector<Contact> contacts_;
  std::vector<int> holding_;  // finger indices of the force-closure contacts
  std::vector<Contact> holding_contacts_;
  std::vector<ContactGradient> contact_grad_;
  std::vector<ContactGradient> smoothed_contact_grad_;  // dV/dp, dV/dn (l_star_smoothing > 0)
  std::array<Vector3, kNumFingers> tangent_refs_;
  std::array<double, kNumVariables> x_{};
  bool have_x_ = false;
  Matrix3 left_jacobian_ = Matrix3::Identity();
  KinematicTree::Jacobian J6_ = KinematicTree::Jacobian(6, kNumVariables);
  std::array<Eigen::Matrix<double, 3, kNumVariables>, kNumFingers> tip_jacobians_;
  std::array<bool, kNumFingers> tip_jacobian_valid_{};
  std::array<Matrix3, kNumFingers> normal_jacobians_;
  std::array<bool, kNumFingers> normal_jacobian_valid_{};
  MinWeightSolution lp_solution_;
  Eigen::Matrix<double, 1, kNumVariables> lp_gradient_ = Eigen::Matrix<double, 1, kNumVariables>::Zero();
  bool lp_solved_ = false, lp_has_gradient_ = false;
  SmoothedMinWeightSolution smoothed_solution_;
  Eigen::Matrix<double, 1, kNumVariables> smoothed_gradient_ =
      Eigen::Matrix<double, 1, kNumVariables>::Zero();
  bool smoothed_solved_ = false, smoothed_has_gradient_ = false;
  // measure_geometry()'s results at x_ (sized once, in the constructor).
  struct FingerPairClearance {
    double distance;  // between the pair's closest capsules, radii subtracted
    std::size_t first, second;
    SegmentClosestPoints points;
  };
  std::array<double, kNumFingers> tip_distance_{};
  std::vector<std::pair<double, Vector3>> capsule_distance_;
  std::vector<FingerPairClearance> finger_pair_clearance_;
  bool geometry_valid_ = false;
};

}  // namespace codex
