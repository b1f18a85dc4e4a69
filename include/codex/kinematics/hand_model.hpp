// The HandModel concept: what codex's hand-generic templates (functional grasp synthesis, the
// collision model) need of a multi-fingered hand. LeapHand and AllegroHand are its models; a new
// hand is a class with these members (see allegro_hand.hpp for a complete one, written from a
// public model description).
//
//   using Finger = <enum class>          the fingers, with values 0 .. kNumFingers - 1
//   static constexpr int kNumJoints      actuated joints = the hand tree's coordinates
//   static constexpr int kNumFingers     fingers that make fingertip contacts
//   static constexpr const char* kName   the hand's name in files and on command lines ("leap")
//   tree()                               KinematicTree rooted at the palm frame, kNumJoints dofs
//   fingertip_link(f)                    the link index of finger f's fingertip
//   fingertip_point(f)                   f's contact point in its fingertip link frame (m)
//   pad_normal(f)                        f's outward pad normal in that frame (unit; pointing from
//                                        the finger into what it touches)
//   finger_links(f)                      the link indices of f's chain, palm side first
//   collision_capsules()                 const std::vector<LinkCapsule>&: the hand's collision
//                                        geometry, every capsule on one link (a = b: a sphere).
//                                        Each contact point must lie on the surface of a
//                                        capsule of its fingertip link with the pad normal as
//                                        the outward normal there (one contact model: the
//                                        HandModelProperties tests check it)
//   reference_posture()                  a half-closed joint vector (kNumJoints) that grasp
//                                        synthesis starts its restarts from
//   finger_name(f), finger_from_name(s)  the fingers' names ("index") and back (std::optional)
//
// Each requirement below is written once, as a named concept; check_hand_model<H>() asserts them
// one at a time, so a class that misses one gets a message naming what is missing instead of a
// wall of template errors. Hand-generic classes call it in their bodies.
#pragma once

#include <codex/kinematics/kinematic_tree.hpp>

#include <concepts>
#include <initializer_list>
#include <optional>
#include <ranges>
#include <string_view>
#include <type_traits>
#include <vector>

namespace codex {

// URDF origin rotation: R = Rz(yaw) Ry(pitch) Rx(roll).
inline Matrix3 rpy_to_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
      .toRotationMatrix();
}

inline Pose urdf_origin(const Vector3& xyz, const Vector3& rpy) {
  return make_pose<double>(rpy_to_rotation(rpy.x(), rpy.y(), rpy.z()), xyz);
}

// A capsule on a link: the segment from a to b (link frame) swept by a sphere of the given radius;
// a = b is a sphere.
struct LinkCapsule {
  int link = 0;
  Vector3 a_link = Vector3::Zero(), b_link = Vector3::Zero();
  double radius = 0.0;
  bool is_sphere() const { return (b_link - a_link).norm() <= 1e-12; }
};

struct LinkSphere {
  int link = 0;
  Vector3 center_link = Vector3::Zero();
  double radius = 0.0;
};

namespace hand_requirements {

template <typename H>
concept HasFingerEnum = requires { typename H::Finger; } && std::is_enum_v<typename H::Finger>;

template <typename H>
concept HasSizes = requires {
  { H::kNumJoints } -> std::convertible_to<int>;
  { H::kNumFingers } -> std::convertible_to<int>;
  { H::kName } -> std::convertible_to<std::string_view>;
} && (H::kNumJoints > 0) && (H::kNumFingers >= 2);

template <typename H>
concept HasTree = requires(const H& h) {
  { h.tree() } -> std::same_as<const KinematicTree&>;
};

template <typename H>
concept HasFingertips = HasFingerEnum<H> && requires(const H& h, typename H::Finger f) {
  { h.fingertip_link(f) } -> std::convertible_to<int>;
  { h.fingertip_point(f) } -> std::convertible_to<Vector3>;
  { h.pad_normal(f) } -> std::convertible_to<Vector3>;
  { h.finger_links(f) } -> std::ranges::range;
};

template <typename H>
concept HasCollisionCapsules = requires(const H& h) {
  { h.collision_capsules() } -> std::convertible_to<const std::vector<LinkCapsule>&>;
};

template <typename H>
concept HasReferencePosture = requires(const H& h) {
  { h.reference_posture() } -> std::convertible_to<Eigen::VectorXd>;
};

template <typename H>
concept HasFingerNames = HasFingerEnum<H> && requires(typename H::Finger f, std::string_view s) {
  { H::finger_name(f) } -> std::convertible_to<std::string_view>;
  { H::finger_from_name(s) } -> std::same_as<std::optional<typename H::Finger>>;
};

}  // namespace hand_requirements

template <typename H>
concept HandModel =
    hand_requirements::HasFingerEnum<H> && hand_requirements::HasSizes<H> &&
    hand_requirements::HasTree<H> && hand_requirements::HasFingertips<H> &&
    hand_requirements::HasCollisionCapsules<H> && hand_requirements::HasReferencePosture<H> &&
    hand_requirements::HasFingerNames<H>;

// Asserts each requirement with a message that names it; true when H is a HandModel.
template <typename H>
consteval bool check_hand_model() {
  using namespace hand_requirements;
  static_assert(HasFingerEnum<H>,
                "codex HandModel: the hand needs `using Finger = <an enum class of its fingers, "
                "0 .. kNumFingers - 1>`");
  static_assert(HasSizes<H>,
                "codex HandModel: the hand needs `static constexpr int kNumJoints` (> 0), "
                "`static constexpr int kNumFingers` (>= 2) and `static constexpr const char* "
                "kName`");
  static_assert(HasTree<H>, "codex HandModel: the hand needs `const KinematicTree& tree() const`");
  static_assert(HasFingertips<H>,
                "codex HandModel: the hand needs fingertip_link(Finger) -> int, "
                "fingertip_point(Finger) -> Vector3 and pad_normal(Finger) -> Vector3 (both in "
                "the fingertip link's frame) and finger_links(Finger) -> a range of link indices");
  static_assert(HasCollisionCapsules<H>,
                "codex HandModel: the hand needs `const std::vector<LinkCapsule>& "
                "collision_capsules() const`");
  static_assert(HasReferencePosture<H>,
                "codex HandModel: the hand needs `Eigen::VectorXd reference_posture() const` (a "
                "half-closed posture, kNumJoints values)");
  static_assert(HasFingerNames<H>,
                "codex HandModel: the hand needs `static std::string_view finger_name(Finger)` and "
                "`static std::optional<Finger> finger_from_name(std::string_view)`");
  return HandModel<H>;
}

// A hand's half-closed posture: every joint at `fraction` of its range, the `at_zero` joints (the
// fingers' abduction) at 0.
inline Eigen::VectorXd posture_at_fraction(const KinematicTree& tree, double fraction,
                                           std::initializer_list<int> at_zero) {
  Eigen::VectorXd q = tree.lower_limits() + fraction * (tree.upper_limits() - tree.lower_limits());
  for (int j : at_zero) q(j) = 0.0;
  return q;
}

// The hand's fingers in order, as its Finger values.
template <typename H>
constexpr typename H::Finger finger_at(int i) {
  return static_cast<typename H::Finger>(i);
}

// Every finger of the hand, in order.
template <typename H>
std::vector<typename H::Finger> all_fingers() {
  std::vector<typename H::Finger> out;
  for (int i = 0; i < H::kNumFingers; ++i) out.push_back(finger_at<H>(i));
  return out;
}

// World position of finger f's contact point and its outward pad normal after forward kinematics.
template <typename H>
Vector3 fingertip_position(const H& hand, const KinematicState& s, typename H::Finger f) {
  return s.T_world_link[static_cast<std::size_t>(hand.fingertip_link(f))] *
         hand.fingertip_point(f);
}
template <typename H>
Vector3 pad_normal_world(const H& hand, const KinematicState& s, typename H::Finger f) {
  return s.T_world_link[static_cast<std::size_t>(hand.fingertip_link(f))].linear() *
         hand.pad_normal(f);
}

}  // namespace codex
