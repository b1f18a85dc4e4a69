// What a backend must offer to run the grasp-move-actuate primitive: the Simulator concept (MuJoCo
// and others) and the Hardware concept (Franka + LEAP), which share target following and state
// reads.
//
// Every pose is in the world frame; joints are the LEAP hand's 16 in motor-id order (radians);
// forces in newtons. check_simulator<T>() / check_hardware<T>() give one static_assert per missing
// member, naming it, where the concept alone would only say "not satisfied".
#pragma once

#include <codex/kinematics/leap_hand.hpp>

#include <concepts>
#include <cstdint>
#include <string>

namespace codex {

// Shared by both: command() sets the targets (palm pose, 16 joint targets) the backend follows
// until the next command; advance(dt) lets dt seconds pass while following them; the reads return
// the current state. Backends are used from one thread at a time.
template <typename B>
concept PrimitiveBackend = requires(B& b, const B& cb, const Pose& T, const Eigen::VectorXd& q,
                                    double dt, LeapFinger f) {
  {b.command(T, q)};
  {b.advance(dt)};
  { cb.palm_pose() } -> std::convertible_to<Pose>;
  { cb.joint_positions() } -> std::convertible_to<Eigen::VectorXd>;
  { cb.object_pose() } -> std::convertible_to<Pose>;
  {
    cb.mechanism_displacement()
    } -> std::convertible_to<double>;                         // the actuator's travel (m or rad)
  { cb.fingertip_force(f) } -> std::convertible_to<Vector3>;  // force the fingertip exerts, world
};

// A simulator additionally resets to an initial object pose with a seed (for its own
// randomisation).
template <typename S>
concept Simulator = PrimitiveBackend<S> && requires(S& s, const Pose& T, std::uint64_t seed) {
  {s.reset(T, seed)};
};

struct ReadyStatus {
  bool ok = false;
  std::string why;  // which device is not ready, and why
};

// Real robots additionally: a ready check, a stop that always works (noexcept), and the joint
// limits targets are clipped to. Their errors throw HardwareError naming the device.
template <typename H>
concept Hardware = PrimitiveBackend<H> && requires(H& h, const H& ch) {
  { ch.ready() } -> std::convertible_to<ReadyStatus>;
  { h.stop() }
  noexcept;
  { ch.joint_lower_limits() } -> std::convertible_to<Eigen::VectorXd>;
  { ch.joint_upper_limits() } -> std::convertible_to<Eigen::VectorXd>;
};

class HardwareError : public Error {
 public:
  HardwareError(std::string device, const std::string& what)
      : Error(device + ": " + what), device_(std::move(device)) {}
  const std::string& device() const { return device_; }

 private:
  std::string device_;
};

template <typename B>
consteval bool check_primitive_backend() {
  static_assert(
      requires(B & b, const Pose& T, const Eigen::VectorXd& q) { b.command(T, q); },
      "backend needs command(const Pose& T_world_palm, const Eigen::VectorXd& q_target)");
  static_assert(
      requires(B & b, double dt) { b.advance(dt); }, "backend needs advance(double seconds)");
  static_assert(
      requires(const B& b) {
        { b.palm_pose() } -> std::convertible_to<Pose>;
      },
      "backend needs palm_pose() const -> Pose (world)");
  static_assert(
      requires(const B& b) {
        { b.joint_positions() } -> std::convertible_to<Eigen::VectorXd>;
      },
      "backend needs joint_positions() const -> Eigen::VectorXd (16, motor order)");
  static_assert(
      requires(const B& b) {
        { b.object_pose() } -> std::convertible_to<Pose>;
      },
      "backend needs object_pose() const -> Pose (world)");
  static_assert(
      requires(const B& b) {
        { b.mechanism_displacement() } -> std::convertible_to<double>;
      },
      "backend needs mechanism_displacement() const -> double");
  static_assert(
      requires(const B& b, LeapFinger f) {
        { b.fingertip_force(f) } -> std::convertible_to<Vector3>;
      },
      "backend needs fingertip_force(LeapFinger) const -> Vector3 (world, N)");
  return true;
}

template <typename S>
consteval bool check_simulator() {
  check_primitive_backend<S>();
  static_assert(
      requires(S & s, const Pose& T, std::uint64_t seed) { s.reset(T, seed); },
      "Simulator needs reset(const Pose& T_world_object, std::uint64_t seed)");
  return true;
}

template <typename H>
consteval bool check_hardware() {
  check_primitive_backend<H>();
  static_assert(
      requires(const H& h) {
        { h.ready() } -> std::convertible_to<ReadyStatus>;
      },
      "Hardware needs ready() const -> ReadyStatus");
  static_assert(
      requires(H & h) {
        { h.stop() }
        noexcept;
      },
      "Hardware needs stop() noexcept");
  static_assert(
      requires(const H& h) {
        { h.joint_lower_limits() } -> std::convertible_to<Eigen::VectorXd>;
      },
      "Hardware needs joint_lower_limits() const -> Eigen::VectorXd");
  static_assert(
      requires(const H& h) {
        { h.joint_upper_limits() } -> std::convertible_to<Eigen::VectorXd>;
      },
      "Hardware needs joint_upper_limits() const -> Eigen::VectorXd");
  return true;
}

}  // namespace codex
