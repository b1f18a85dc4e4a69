// Kinematic trees: links connected by revolute, prismatic and fixed joints, forward kinematics of
// every link, and Jacobians of points and frames on any link, with an optional floating base.
//
// A joint's origin T_parent_joint is given in its parent link's frame (as a URDF <origin>); the
// child link's frame is the joint frame moved by the joint: T_parent_child = T_parent_joint *
// Rot(axis, q) (revolute) or * Trans(axis q) (prismatic); axes are unit vectors in the joint frame.
// Joints must be added parent-first (link 0 is the root). Generalised coordinates q are the movable
// joints in the order they were added.
//
// Jacobians are 6 x n with rows [linear velocity; angular velocity], in the world frame unless the
// local variant is asked for. With a floating base, six more leading columns describe a world-frame
// twist of the base about its origin: base perturbation T_world_root <- (exp(dw) R, t + dv).
// After construction nothing allocates: FK writes into a KinematicState made once per thread.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <random>
#include <string>
#include <vector>

namespace codex {

enum class JointType { kRevolute, kPrismatic, kFixed };

struct JointSpec {
  std::string name;
  JointType type = JointType::kRevolute;
  int parent_link = 0;
  Pose T_parent_joint = Pose::Identity();
  Vector3 axis = Vector3::UnitZ();
  double lower = -1e300, upper = 1e300;  // joint limits (rad or m); ignored for fixed joints
  // Index of this joint in q; -1 = the next free index. Explicit indices let a model use its
  // hardware's order (the LEAP hand's motor ids) whatever the order the tree is built in.
  int coordinate = -1;
};

// The world poses of every link and, for every movable joint, its world axis and origin.
struct KinematicState {
  std::vector<Pose> T_world_link;
  std::vector<Vector3> joint_axis_world, joint_origin_world;  // per movable joint (dof index)
  Pose T_world_root = Pose::Identity();
};

class KinematicTree {
 public:
  using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

  explicit KinematicTree(std::string root_link_name = "root") {
    link_names_.push_back(std::move(root_link_name));
    parents_.push_back(-1);
  }

  // Adds a joint and its child link; returns the child link's index.
  int add_joint(JointSpec joint, std::string child_link_name) {
    if (joint.parent_link < 0 || joint.parent_link >= num_links())
      detail::throw_bad_argument("JointSpec::parent_link (" + joint.name + ")",
                                 std::to_string(joint.parent_link), "must name an existing link");
    require_rigid("JointSpec::T_parent_joint (" + joint.name + ")", joint.T_parent_joint);
    if (joint.type != JointType::kFixed) {
      detail::require_unit("JointSpec::axis (" + joint.name + ")", joint.axis);
      if (!(joint.lower <= joint.upper))
        throw Error("joint '" + joint.name + "': lower limit " + detail::format_value(joint.lower) +
                    " exceeds upper limit " + detail::format_value(joint.upper));
    }
    int dof = -1;
    if (joint.type != JointType::kFixed) {
      dof = joint.coordinate >= 0 ? joint.coordinate : next_free_coordinate();
      if (static_cast<std::size_t>(dof) < joint_of_dof_.size() &&
          joint_of_dof_[static_cast<std::size_t>(dof)] >= 0)
        throw Error("joint '" + joint.name + "': coordinate " + std::to_string(dof) +
                    " is already used");
      if (dof >= num_dofs_) {
        joint_of_dof_.resize(static_cast<std::size_t>(dof) + 1, -1);
        lower_.conservativeResize(dof + 1);
        upper_.conservativeResize(dof + 1);
        num_dofs_ = dof + 1;
      }
      joint_of_dof_[static_cast<std::size_t>(dof)] = static_cast<int>(joints_.size());
      lower_(dof) = joint.lower;
      upper_(dof) = joint.upper;
    }
    const int child = num_links();
    link_names_.push_back(std::move(child_link_name));
    parents_.push_back(joint.parent_link);
    joint_of_link_.resize(static_cast<std::size_t>(child) + 1, -1);
    joint_of_link_[static_cast<std::size_t>(child)] = static_cast<int>(joints_.size());
    dof_of_joint_.push_back(dof);
    axis_hat_.push_back(dof >= 0 ? hat(joint.axis) : Matrix3::Zero());
    child_link_.push_back(child);
    joints_.push_back(std::move(joint));
    // Movable ancestors of the new link (its joint and those above), for Jacobians.
    std::vector<int> chain = parent_dofs_of(joints_.back().parent_link);
    if (dof >= 0) chain.push_back(dof);
    ancestor_dofs_.push_back(std::move(chain));
    return child;
  }

  // True when every coordinate 0..num_dofs-1 belongs to a joint (explicit indices leave no gaps).
  bool complete() const {
    for (int j : joint_of_dof_)
      if (j < 0) return false;
    return true;
  }

  int num_links() const { return static_cast<int>(link_names_.size()); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int num_dofs() const { return num_dofs_; }
  const std::string& link_name(int link) const {
    return link_names_.at(static_cast<std::size_t>(link));
  }
  int link_index(const std::string& name) const {
    for (int i = 0; i < num_links(); ++i)
      if (link_names_[static_cast<std::size_t>(i)] == name) return i;
    throw Error("no link named '" + name + "'");
  }
  const JointSpec& joint(int j) const { return joints_.at(static_cast<std::size_t>(j)); }
  // The joint whose child is `link` (-1 for the root).
  int joint_of_link(int link) const {
    return link == 0 ? -1 : joint_of_link_.at(static_cast<std::size_t>(link));
  }
  int dof_of_joint(int j) const { return dof_of_joint_.at(static_cast<std::size_t>(j)); }
  // The joint index of movable coordinate `dof`.
  int joint_of_dof(int dof) const { return joint_of_dof_.at(static_cast<std::size_t>(dof)); }
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }
  // Movable coordinates that move `link` (ascending).
  const std::vector<int>& ancestor_dofs(int link) const {
    static const std::vector<int> none;
    return link == 0 ? none
                     : ancestor_dofs_[static_cast<std::size_t>(
                           joint_of_link_[static_cast<std::size_t>(link)])];
  }

  KinematicState make_state() const {
    KinematicState s;
    s.T_world_link.assign(static_cast<std::size_t>(num_links()), Pose::Identity());
    s.joint_axis_world.assign(static_cast<std::size_t>(num_dofs_), Vector3::Zero());
    s.joint_origin_world.assign(static_cast<std::size_t>(num_dofs_), Vector3::Zero());
    return s;
  }

  void check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    if (q.size() != num_dofs_)
      detail::throw_bad_argument("q", std::to_string(q.size()) + " values",
                                 "must have " + std::to_string(num_dofs_));
    detail::require_finite("q", q);
  }

  bool within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance = 0.0) const {
    return ((q - lower_).array() >= -tolerance).all() && ((upper_ - q).array() >= -tolerance).all();
  }
  Eigen::VectorXd clamp_to_limits(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    return q.cwiseMax(lower_).cwiseMin(upper_);
  }
  // A configuration drawn uniformly within the limits (which must be finite).
  template <typename Generator>
  Eigen::VectorXd random_configuration(Generator& gen) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::VectorXd q(num_dofs_);
    for (int i = 0; i < num_dofs_; ++i) {
      if (!std::isfinite(upper_(i) - lower_(i)))
        throw Error("random_configuration: coordinate " + std::to_string(i) +
                    " has unbounded limits");
      q(i) = lower_(i) + u(gen) * (upper_(i) - lower_(i));
    }
    return q;
  }

  // Forward kinematics of all links for configuration q and root pose T_world_root.
  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, const Pose& T_world_root,
                          KinematicState& state) const {
    check_configuration(q);
    if (!complete()) throw Error("kinematic tree: some coordinates below num_dofs have no joint");
    if (static_cast<int>(state.T_world_link.size()) != num_links() ||
        static_cast<int>(state.joint_axis_world.size()) != num_dofs_)
      state = make_state();
    state.T_world_root = T_world_root;
    state.T_world_link[0] = T_world_root;
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const JointSpec& J = joints_[j];
      const Pose T_world_joint =
          state.T_world_link[static_cast<std::size_t>(J.parent_link)] * J.T_parent_joint;
      Pose& T_child = state.T_world_link[static_cast<std::size_t>(child_link_[j])];
      const int dof = dof_of_joint_[j];
      if (dof < 0) {
        T_child = T_world_joint;
        continue;
      }
      const double qi = q(dof);
      state.joint_axis_world[static_cast<std::size_t>(dof)] = T_world_joint.linear() * J.axis;
      state.joint_origin_world[static_cast<std::size_t>(dof)] = T_world_joint.translation();
      if (J.type == JointType::kRevolute) {
        const Matrix3& A = axis_hat_[j];
        const Matrix3 R = Matrix3::Identity() + std::sin(qi) * A + (1.0 - std::cos(qi)) * (A * A);
        T_child.linear().noalias() = T_world_joint.linear() * R;
        T_child.translation() = T_world_joint.translation();
      } else {
        T_child.linear() = T_world_joint.linear();
        T_child.translation() =
            T_world_joint.translation() + T_world_joint.linear() * (J.axis * qi);
      }
    }
  }

  // World-frame Jacobian (6 x num_dofs) of the point p_link fixed on `link`: rows [v; w]. Columns
  // of joints that do not move the link are zero. J must be 6 x num_dofs.
  void point_jacobian(const KinematicState& state, int link, const Vector3& p_link,
                      Eigen::Ref<Jacobian> J) const {
    const Vector3 p = state.T_world_link[static_cast<std::size_t>(link)] * p_link;
    J.setZero();
    for (int dof : ancestor_dofs(link)) {
      const Vector3& z = state.joint_axis_world[static_cast<std::size_t>(dof)];
      const int j = joint_of_dof_[static_cast<std::size_t>(dof)];
      if (joints_[static_cast<std::size_t>(j)].type == JointType::kRevolute) {
        J.col(dof).head<3>() = z.cross(p - state.joint_origin_world[static_cast<std::size_t>(dof)]);
        J.col(dof).tail<3>() = z;
      } else {
        J.col(dof).head<3>() = z;
      }
    }
  }

  // g' dp/dq for the point p_world fixed on `link` (world frame, after forward_kinematics), added
  // into the first num_dofs entries of row: g . (z x (p - o)) for a revolute ancestor with world
  // axis z through o, g . z for a prismatic one; other entries are left as they are. What
  // point_jacobian's top rows give as g' J, without forming J (a scalar constraint's gradient on a
  // hot path: no allocation, a few flops per ancestor).
  template <typename Row>
  void add_point_gradient(const KinematicState& state, int link, const Vector3& p_world,
                          const Vector3& g, Row&& row) const {
    for (int dof : ancestor_dofs(link)) {
      const auto k = static_cast<std::size_t>(dof);
      const Vector3& z = state.joint_axis_world[k];
      if (joints_[static_cast<std::size_t>(joint_of_dof_[k])].type == JointType::kRevolute)
        row(dof) += (p_world - state.joint_origin_world[k]).cross(g).dot(z);
      else
        row(dof) += g.dot(z);
    }
  }

  // As point_jacobian, with rows expressed in the link's own frame.
  void point_jacobian_local(const KinematicState& state, int link, const Vector3& p_link,
                            Eigen::Ref<Jacobian> J) const {
    point_jacobian(state, link, p_link, J);
    const Matrix3 Rt = state.T_world_link[static_cast<std::size_t>(link)].linear().transpose();
    J.topRows<3>() = Rt * J.topRows<3>();
    J.bottomRows<3>() = Rt * J.bottomRows<3>();
  }

  // Floating-base Jacobian, 6 x (6 + num_dofs): leading columns for a world twist [dv; dw] of the
  // root about its origin, then the joints.
  void floating_point_jacobian(const KinematicState& state, int link, const Vector3& p_link,
                               Eigen::Ref<Jacobian> J) const {
    const Vector3 p = state.T_world_link[static_cast<std::size_t>(link)] * p_link;
    J.leftCols<6>().setZero();
    J.block<3, 3>(0, 0).setIdentity();
    J.block<3, 3>(0, 3) = -hat(Vector3(p - state.T_world_root.translation()));
    J.block<3, 3>(3, 3).setIdentity();
    point_jacobian(state, link, p_link, J.rightCols(num_dofs_));
  }

 private:
  int next_free_coordinate() const {
    for (std::size_t i = 0; i < joint_of_dof_.size(); ++i)
      if (joint_of_dof_[i] < 0) return static_cast<int>(i);
    return num_dofs_;
  }
  std::vector<int> parent_dofs_of(int link) const {
    if (link == 0) return {};
    return ancestor_dofs_[static_cast<std::size_t>(joint_of_link_[static_cast<std::size_t>(link)])];
  }

  std::vector<std::string> link_names_;
  std::vector<int> parents_;
  std::vector<JointSpec> joints_;
  std::vector<int> child_link_, dof_of_joint_, joint_of_link_{-1};
  std::vector<Matrix3> axis_hat_;
  std::vector<std::vector<int>> ancestor_dofs_;
  std::vector<int> joint_of_dof_;
  Eigen::VectorXd lower_, upper_;
  int num_dofs_ = 0;
};

}  // namespace codex
