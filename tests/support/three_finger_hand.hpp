// A test double of the HandModel concept (tests only): a three-finger gripper of 3 joints per
// finger (9 joints), so that sizes which merely coincide for the LEAP and Allegro hands (16 joints,
// 4 fingers) differ here. Palm frame: z out of the palm, the fingers on a circle of 4 cm radius at
// 0, 120 and 240 degrees about z, each flexing inwards about a tangential axis; links 4 cm long,
// the fingertip's contact point at the end of the last link, the pad facing the palm axis.
#pragma once

#include <codex/kinematics/hand_model.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

namespace codex::testing {

enum class ThreeFinger { kA = 0, kB = 1, kC = 2 };

class ThreeFingerHand {
 public:
  using Finger = ThreeFinger;
  static constexpr int kNumJoints = 9;
  static constexpr int kNumFingers = 3;
  static constexpr const char* kName = "three_finger_test";
  static constexpr double kLink = 0.04, kRadius = 0.008;

  ThreeFingerHand() : tree_("palm") {
    for (int f = 0; f < kNumFingers; ++f) {
      const double phi = 2.0 * std::numbers::pi * f / kNumFingers;
      // The finger's base frame: x towards the palm axis (inwards), z out of the palm.
      const Matrix3 R = Eigen::AngleAxisd(phi + std::numbers::pi, Vector3::UnitZ()).toRotationMatrix();
      const Vector3 base = 0.04 * Vector3(std::cos(phi), std::sin(phi), 0);
      int parent = 0;
      for (int k = 0; k < 3; ++k) {
        JointSpec j;
        j.name = "joint_" + std::to_string(3 * f + k);
        j.parent_link = parent;
        j.T_parent_joint = k == 0 ? make_pose<double>(R, base)
                                  : make_pose<double>(Matrix3::Identity(), Vector3(0, 0, kLink));
        j.axis = Vector3::UnitY();  // positive flexes the finger towards +x (inwards)
        j.lower = k == 0 ? -0.3 : 0.0;
        j.upper = 1.4;
        j.coordinate = 3 * f + k;
        parent = tree_.add_joint(j, "link_" + std::to_string(3 * f + k));
        chain_[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)] = parent;
        capsules_.push_back({parent, Vector3::Zero(), Vector3(0, 0, kLink), kRadius});
      }
    }
  }

  const KinematicTree& tree() const { return tree_; }
  int fingertip_link(Finger f) const { return chain_[index(f)][2]; }
  static Vector3 fingertip_point(Finger) { return Vector3(kRadius, 0, kLink); }
  static Vector3 pad_normal(Finger) { return Vector3::UnitX(); }
  const std::array<int, 3>& finger_links(Finger f) const { return chain_[index(f)]; }
  const std::vector<LinkCapsule>& collision_capsules() const { return capsules_; }
  Eigen::VectorXd reference_posture() const { return posture_at_fraction(tree_, 0.3, {}); }
  static std::string_view finger_name(Finger f) {
    static constexpr std::string_view kNames[] = {"a", "b", "c"};
    return kNames[index(f)];
  }
  static std::optional<Finger> finger_from_name(std::string_view name) {
    for (int f = 0; f < kNumFingers; ++f)
      if (name == finger_name(static_cast<Finger>(f))) return static_cast<Finger>(f);
    return std::nullopt;
  }

 private:
  static std::size_t index(Finger f) { return static_cast<std::size_t>(f); }
  KinematicTree tree_;
  std::array<std::array<int, 3>, 3> chain_{};
  std::vector<LinkCapsule> capsules_;
};

static_assert(check_hand_model<ThreeFingerHand>());

}  // namespace codex::testing
