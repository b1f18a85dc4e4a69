// What a backend must offer to run the grasp-move-actuate primitive: the Simulator concept (MuJoCo
// and others) and the Hardware concept (Franka + LEAP), which share target following and state
// reads. All three are templates on the hand, defaulting to the LEAP hand: Simulator<S> is
// Simulator<S, LeapHand>; a backend for another hand satisfies Simulator<S, ThatHand>.
//
// Every pose is in the world frame; joints are the hand's (Hand::kNumJoints, in the hand's order,
// radians); forces in newtons.
//
// Each requirement is written once, as a named concept in backend_requirements; the concepts are
// their conjunctions, and check_simulator<S, Hand>() / check_hardware<H, Hand>() assert them one at
// a time, so a backend that misses a member gets one message naming it (codex's own templates call
// the checks in their bodies, so that is the message a user sees).
#pragma once

#include <codex/geometry/scene_box.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/primitive/reward.hpp>

#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace codex {

// Whether the backend's arm can take the palm along a path of poses (world frame): some
// configuration at the first from which continuous IK, as the arm follows commanded targets, takes
// each of the others in turn (one pose: whether the arm takes it at all); `why`, when given, gets
// the reason it cannot. A backend with an arm offers one for the per-start grasp choice
// (codex/eval/grasp_reach.hpp); an arm-free one (the floating hand) takes every path.
using PalmReachCheck = std::function<bool(std::span<const Pose> palm_path, std::string* why)>;

// A free motion of the primitive, for a backend that plans its arm's motion (PlansArmMotion): stage
// 1's approach to the pre-grasp pose, or stage 4's move to the goal. The next times_s.size()
// commands are the motion's targets; their palm poses between its start and T_world_palm_end are
// the primitive's straight interpolation, which such a backend replaces by its planned motion.
struct ArmFreeMotion {
  std::vector<double> times_s;  // the motion's targets' times from its start
  Pose T_world_palm_end = Pose::Identity();
  std::vector<Pose> then_palm;  // the palm targets that follow the motion, followed as commanded
  std::vector<Pose> palm_path;  // the motion's own palm targets, one per time
  double lift_m = 0.0;          // the palm first rises straight up by this (the carry)
  std::vector<SceneBox> carried_palm;  // the tool in the hand (palm frame); empty: none
  Eigen::VectorXd q_hand;              // the hand's joints during the motion
  // More obstacles of this motion alone (world frame): the object on the table, for the motion to
  // the pre-grasp, which must not sweep it over before the hand reaches it. A backend plans
  // around them where the motion's end is clear of them, and without them where it is not (the
  // pre-grasp close to the object).
  std::vector<SceneBox> obstacles_world;
};

struct ReadyStatus {
  bool ok = false;
  std::string why;  // which device is not ready, and why
};

namespace backend_requirements {

// command() sets the targets (palm pose, one target per hand joint) the backend follows until the
// next command; advance(dt) lets dt seconds pass while following them; the reads return the
// current state. Backends are used from one thread at a time.
template <typename B>
concept HasCommand = requires(B& b, const Pose& T, const Eigen::VectorXd& q) { b.command(T, q); };
template <typename B>
concept HasAdvance = requires(B& b, double dt) { b.advance(dt); };
template <typename B>
concept HasPalmPose = requires(const B& b) {
  { b.palm_pose() } -> std::convertible_to<Pose>;
};
template <typename B>
concept HasJointPositions = requires(const B& b) {
  { b.joint_positions() } -> std::convertible_to<Eigen::VectorXd>;
};
template <typename B>
concept HasObjectPose = requires(const B& b) {
  { b.object_pose() } -> std::convertible_to<Pose>;
};
template <typename B>
concept HasMechanismDisplacement = requires(const B& b) {
  { b.mechanism_displacement() } -> std::convertible_to<double>;  // the actuator's travel (m, rad)
};
template <typename B, typename Hand>
concept HasFingertipForce = requires(const B& b, typename Hand::Finger f) {
  { b.fingertip_force(f) } -> std::convertible_to<Vector3>;  // force the fingertip exerts, world
};
// Simulators reset to an initial object pose with a seed (for their own randomisation).
template <typename S>
concept HasReset = requires(S& s, const Pose& T, std::uint64_t seed) { s.reset(T, seed); };
// Optional, for a backend whose robot can fail on its own (an arm: a target out of reach, no IK
// solution, the arm touching the table): the first such fault since reset, kind kNone while there
// is none. The executor ends the episode at a fault, a failure with its reason (RobotFault).
template <typename B>
concept ReportsRobotFault = requires(const B& b) {
  { b.robot_fault() } -> std::convertible_to<RobotFaultReport>;
};
// Optional, for a backend whose hand rides on an arm it plans for: plan_free_motion(m) is called
// before the motion's first target is commanded. A motion it cannot plan is a robot fault
// (ReportsRobotFault), reported before the arm moves.
template <typename B>
concept PlansArmMotion = requires(B& b, const ArmFreeMotion& m) { b.plan_free_motion(m); };
// Real robots: a ready check, a stop that always works, and the joint limits targets are clipped
// to. Their errors throw HardwareError naming the device.
template <typename H>
concept HasReady = requires(const H& h) {
  { h.ready() } -> std::convertible_to<ReadyStatus>;
};
template <typename H>
concept HasNoexceptStop = requires(H& h) {
  { h.stop() } noexcept;
};
template <typename H>
concept HasJointLimits = requires(const H& h) {
  { h.joint_lower_limits() } -> std::convertible_to<Eigen::VectorXd>;
  { h.joint_upper_limits() } -> std::convertible_to<Eigen::VectorXd>;
};

}  // namespace backend_requirements

template <typename B, typename Hand = LeapHand>
concept PrimitiveBackend =
    backend_requirements::HasCommand<B> && backend_requirements::HasAdvance<B> &&
    backend_requirements::HasPalmPose<B> && backend_requirements::HasJointPositions<B> &&
    backend_requirements::HasObjectPose<B> && backend_requirements::HasMechanismDisplacement<B> &&
    backend_requirements::HasFingertipForce<B, Hand>;

template <typename S, typename Hand = LeapHand>
concept Simulator = PrimitiveBackend<S, Hand> && backend_requirements::HasReset<S>;

template <typename H, typename Hand = LeapHand>
concept Hardware = PrimitiveBackend<H, Hand> && backend_requirements::HasReady<H> &&
                   backend_requirements::HasNoexceptStop<H> &&
                   backend_requirements::HasJointLimits<H>;

class HardwareError : public Error {
 public:
  HardwareError(std::string device, const std::string& what)
      : Error(device + ": " + what), device_(std::move(device)) {}
  const std::string& device() const { return device_; }

 private:
  std::string device_;
};

template <typename B, typename Hand = LeapHand>
consteval bool check_primitive_backend() {
  using namespace backend_requirements;
  static_assert(HasCommand<B>,
                "codex backend: needs command(const Pose& T_world_palm, const Eigen::VectorXd& "
                "q_target)");
  static_assert(HasAdvance<B>, "codex backend: needs advance(double seconds)");
  static_assert(HasPalmPose<B>, "codex backend: needs palm_pose() const -> Pose (world)");
  static_assert(HasJointPositions<B>,
                "codex backend: needs joint_positions() const -> Eigen::VectorXd (one per hand "
                "joint, the hand's order)");
  static_assert(HasObjectPose<B>, "codex backend: needs object_pose() const -> Pose (world)");
  static_assert(HasMechanismDisplacement<B>,
                "codex backend: needs mechanism_displacement() const -> double");
  static_assert(HasFingertipForce<B, Hand>,
                "codex backend: needs fingertip_force(Hand::Finger) const -> Vector3 (world, N) "
                "for the hand it drives");
  return PrimitiveBackend<B, Hand>;
}

template <typename S, typename Hand = LeapHand>
consteval bool check_simulator() {
  check_primitive_backend<S, Hand>();
  static_assert(backend_requirements::HasReset<S>,
                "codex Simulator: needs reset(const Pose& T_world_object, std::uint64_t seed)");
  return Simulator<S, Hand>;
}

template <typename H, typename Hand = LeapHand>
consteval bool check_hardware() {
  using namespace backend_requirements;
  check_primitive_backend<H, Hand>();
  static_assert(HasReady<H>, "codex Hardware: needs ready() const -> ReadyStatus");
  static_assert(HasNoexceptStop<H>, "codex Hardware: needs stop() noexcept");
  static_assert(HasJointLimits<H>,
                "codex Hardware: needs joint_lower_limits() const and joint_upper_limits() const "
                "-> Eigen::VectorXd");
  return Hardware<H, Hand>;
}

}  // namespace codex
