// A kinematic test double of the Simulator concept (tests only): the palm and joints reach their
// targets exactly after advance(); the object stays put until the fingers have closed (the mean
// joint target reaches attach_fraction of the way to q_cand) and then moves rigidly with the palm;
// the mechanism's displacement is how far the acting fingertip has moved along d_act since
// attachment, and the fingertip force is a spring on that displacement. A template on the hand
// (BasicKinematicSim<Hand>); KinematicSim is the LEAP hand's.
#pragma once

#include <codex/env/backend.hpp>

namespace codex::testing {

template <HandModel Hand>
class BasicKinematicSim {
 public:
  using Finger = typename Hand::Finger;
  BasicKinematicSim(const Hand& hand, Eigen::VectorXd q_grasp, std::optional<Finger> finger,
                    Vector3 d_act_object, double stiffness_n_per_m = 500.0)
      : hand_(&hand),
        q_grasp_(std::move(q_grasp)),
        finger_(finger),
        d_act_object_(d_act_object),
        k_(stiffness_n_per_m) {}

  void reset(const Pose& T_world_object, std::uint64_t) {
    T_world_object_ = T_world_object;
    T_world_palm_ =
        make_pose<double>(Matrix3::Identity(), T_world_object.translation() + Vector3(0, 0, 0.3));
    q_ = Eigen::VectorXd::Zero(Hand::kNumJoints);
    attached_ = false;
    press_ = 0;
    time_ = 0;
  }
  void command(const Pose& T_world_palm, const Eigen::VectorXd& q) {
    T_cmd_ = T_world_palm;
    q_cmd_ = q;
    ++commands;
  }
  void advance(double dt) {
    time_ += dt;
    T_world_palm_ = T_cmd_;
    q_ = q_cmd_;
    if (!attached_ && q_grasp_.norm() > 0 && q_.dot(q_grasp_) >= 0.95 * q_grasp_.squaredNorm()) {
      attached_ = true;
      T_palm_object_ = inverse(T_world_palm_) * T_world_object_;
      tip_at_attach_ = tip();
    }
    if (attached_) {
      T_world_object_ = T_world_palm_ * T_palm_object_;
      if (finger_)
        press_ =
            std::max(0.0, (tip() - tip_at_attach_).dot(T_palm_object_.linear() * d_act_object_));
    }
  }
  Pose palm_pose() const { return T_world_palm_; }
  Eigen::VectorXd joint_positions() const { return q_; }
  Pose object_pose() const { return T_world_object_; }
  double mechanism_displacement() const { return press_; }
  Vector3 fingertip_force(Finger f) const {
    if (!finger_ || f != *finger_) return Vector3::Zero();
    return k_ * press_ * (T_world_object_.linear() * d_act_object_);
  }
  double time() const { return time_; }
  int commands = 0;

 private:
  // The acting fingertip in the palm frame.
  Vector3 tip() const {
    auto s = hand_->tree().make_state();
    hand_->tree().forward_kinematics(hand_->tree().clamp_to_limits(q_), Pose::Identity(), s);
    return fingertip_position(*hand_, s, *finger_);
  }
  const Hand* hand_;
  Eigen::VectorXd q_grasp_;
  std::optional<Finger> finger_;
  Vector3 d_act_object_;
  double k_;
  Pose T_world_object_ = Pose::Identity(), T_world_palm_ = Pose::Identity(),
       T_cmd_ = Pose::Identity(), T_palm_object_ = Pose::Identity();
  Eigen::VectorXd q_ = Eigen::VectorXd::Zero(Hand::kNumJoints),
                  q_cmd_ = Eigen::VectorXd::Zero(Hand::kNumJoints);
  Vector3 tip_at_attach_ = Vector3::Zero();
  bool attached_ = false;
  double press_ = 0, time_ = 0;
};
using KinematicSim = BasicKinematicSim<LeapHand>;

}  // namespace codex::testing
