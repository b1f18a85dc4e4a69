// The Allegro right hand (Wonik Robotics; 16 DoF, 4 fingers), a second HandModel beside LeapHand.
//
// Source of the facts: Drake's manipulation/models/allegro_hand_description/sdf/
// allegro_hand_description_right.sdf (RobotLocomotion/drake), itself converted from the
// allegro_hand_description_right xacro of the allegro-hand-ros package. That file gives every link's
// pose in the model frame at q = 0 and every joint axis in the model frame
// (use_parent_model_frame); the numbers below are those, and the constructor turns them into
// URDF-style origins (T_parent_joint = T_model_parent^-1 T_model_child, axis in the child frame).
// Joint limits are the file's (effort 0.7 N m on every joint). Root link "hand_root" = the model
// frame: z runs along the fingers, +x is the palm side (the fingers close towards +x).
//
// Joint order: q(i) is joint_i of the file, the order the Allegro driver and ROS use:
//   index 0 abduction, 1, 2, 3 flexion;  middle 4..7 and ring 8..11 likewise;
//   thumb 12 (rotation towards opposition), 13, 14, 15.
//
// Fingertips: the file's tip collision sphere, radius 12 mm, at z = 26.7 mm of link_3 / 7 / 11 and
// z = 42.3 mm of link_15. The contact point is that sphere's surface point on the pad side, and the
// pad normal (outward) is +x of the fingertip frames: the direction the sphere's centre moves under
// distal flexion (the last joint's axis is +y of the tip frame, and y x z = x).
//
// Collision geometry (the project's approximation of the file's boxes 19.6 x 27.5 x L mm): a capsule
// of radius 11 mm along each finger link's z from its joint to the next; the fingertip's runs from
// the link's origin to the tip sphere's centre with the sphere's radius, so the contact point lies
// on its surface (one contact model for synthesis and simulation); the thumb's base
// (link_12) box as one capsule of radius 17 mm; link_13 has none (the file removes it, as it
// "frequently causes unnecessary collisions"); the palm box (40.8 x 113 x 95 mm) as three capsules
// of radius 19.5 mm across it.
#pragma once

#include <codex/kinematics/hand_model.hpp>

#include <array>
#include <optional>
#include <string_view>

namespace codex {

enum class AllegroFinger { kIndex = 0, kMiddle = 1, kRing = 2, kThumb = 3 };

class AllegroHand {
 public:
  using Finger = AllegroFinger;
  static constexpr int kNumJoints = 16;
  static constexpr int kNumFingers = 4;
  static constexpr const char* kName = "allegro";
  // Every joint's effort limit (N·m), the file's.
  static constexpr double kJointTorqueLimitNm = 0.7;
  static constexpr double kTipRadius = 0.012;

  AllegroHand() : tree_("hand_root") {
    // One finger: four links with their model-frame poses at q = 0 and model-frame axes.
    struct LinkData {
      Vector3 xyz, rpy, axis_model;
      double lower, upper;
    };
    const auto add_chain = [&](int finger, const std::array<LinkData, 4>& links) {
      int parent = 0;
      Pose T_model_parent = Pose::Identity();
      for (int k = 0; k < 4; ++k) {
        const LinkData& d = links[static_cast<std::size_t>(k)];
        const Pose T_model_child = urdf_origin(d.xyz, d.rpy);
        JointSpec j;
        j.name = "joint_" + std::to_string(4 * finger + k);
        j.parent_link = parent;
        j.T_parent_joint = inverse(T_model_parent) * T_model_child;
        j.axis = (T_model_child.linear().transpose() * d.axis_model).normalized();
        j.lower = d.lower;
        j.upper = d.upper;
        j.coordinate = 4 * finger + k;
        parent = tree_.add_joint(j, "link_" + std::to_string(4 * finger + k));
        chain_[static_cast<std::size_t>(finger)][static_cast<std::size_t>(k)] = parent;
        T_model_parent = T_model_child;
      }
    };
    const double a = 0.087267;                   // the side fingers' 5 degree splay (rad)
    const Vector3 side_axis(0, 0.996195, 0.087156);  // flexion axes of the ring finger
    // Index (+y side, rolled by -5 degrees), middle, ring (-y side, +5 degrees).
    add_chain(0, {{{Vector3(0, 0.0435, 0.093458), Vector3(-a, 0, 0), Vector3(0, 0.087156, 0.996195),
                    -0.47, 0.47},
                   {Vector3(0, 0.044929, 0.109796), Vector3(-a, 0, 0),
                    Vector3(0, 0.996195, -0.087156), -0.196, 1.61},
                   {Vector3(0, 0.049636, 0.16359), Vector3(-a, 0, 0),
                    Vector3(0, 0.996195, -0.087156), -0.174, 1.709},
                   {Vector3(0, 0.052983, 0.201844), Vector3(-a, 0, 0),
                    Vector3(0, 0.996195, -0.087156), -0.227, 1.618}}});
    add_chain(1, {{{Vector3(0, 0, 0.0957), Vector3::Zero(), Vector3::UnitZ(), -0.47, 0.47},
                   {Vector3(0, 0, 0.1121), Vector3::Zero(), Vector3::UnitY(), -0.196, 1.61},
                   {Vector3(0, 0, 0.1661), Vector3::Zero(), Vector3::UnitY(), -0.174, 1.709},
                   {Vector3(0, 0, 0.2045), Vector3::Zero(), Vector3::UnitY(), -0.227, 1.618}}});
    add_chain(2, {{{Vector3(0, -0.0435, 0.093458), Vector3(a, 0, 0),
                    Vector3(0, -0.087156, 0.996195), -0.47, 0.47},
                   {Vector3(0, -0.044929, 0.109796), Vector3(a, 0, 0), side_axis, -0.196, 1.61},
                   {Vector3(0, -0.049636, 0.16359), Vector3(a, 0, 0), side_axis, -0.174, 1.709},
                   {Vector3(0, -0.052983, 0.201844), Vector3(a, 0, 0), side_axis, -0.227,
                    1.618}}});
    // Thumb: every link frame at rpy (3.14159, -1.48353, 1.5708) in the model frame.
    const Vector3 thumb_rpy(3.14159, -1.48353, 1.5708);
    add_chain(3, {{{Vector3(-0.0182, 0.019333, 0.049013), thumb_rpy,
                    Vector3(0, -0.087156, -0.996195), 0.263, 1.396},
                   {Vector3(-0.0132, 0.056728, 0.018638), thumb_rpy,
                    Vector3(0, 0.996195, -0.087156), -0.105, 1.163},
                   {Vector3(-0.0132, 0.074361, 0.017096), thumb_rpy, Vector3::UnitX(), -0.189,
                    1.644},
                   {Vector3(-0.0132, 0.125565, 0.012616), thumb_rpy, Vector3::UnitX(), -0.162,
                    1.719}}});
    build_collision_geometry();
  }

  const KinematicTree& tree() const { return tree_; }

  int fingertip_link(Finger f) const { return chain_[index(f)][3]; }
  // The tip sphere's centre, in the fingertip link frame.
  static Vector3 tip_center(Finger f) {
    return Vector3(0, 0, f == Finger::kThumb ? 0.0423 : 0.0267);
  }
  static Vector3 fingertip_point(Finger f) { return tip_center(f) + kTipRadius * Vector3::UnitX(); }
  static Vector3 pad_normal(Finger) { return Vector3::UnitX(); }
  const std::array<int, 4>& finger_links(Finger f) const { return chain_[index(f)]; }
  const std::vector<LinkCapsule>& collision_capsules() const { return capsules_; }

  // Abduction (joints 0, 4, 8) at 0, every other joint at 30 % of its range.
  Eigen::VectorXd reference_posture() const { return posture_at_fraction(tree_, 0.3, {0, 4, 8}); }

  static std::string_view finger_name(Finger f) {
    static constexpr std::string_view kNames[] = {"index", "middle", "ring", "thumb"};
    return kNames[index(f)];
  }
  static std::optional<Finger> finger_from_name(std::string_view name) {
    for (int f = 0; f < kNumFingers; ++f)
      if (name == finger_name(static_cast<Finger>(f))) return static_cast<Finger>(f);
    return std::nullopt;
  }

  Vector3 fingertip_position(const KinematicState& s, Finger f) const {
    return codex::fingertip_position(*this, s, f);
  }
  Vector3 pad_normal_world(const KinematicState& s, Finger f) const {
    return codex::pad_normal_world(*this, s, f);
  }

 private:
  static std::size_t index(Finger f) { return static_cast<std::size_t>(f); }

  void build_collision_geometry() {
    const double link_lengths[] = {0.0164, 0.054, 0.0384};  // links 0-2 of a finger (file's boxes)
    for (int f = 0; f < 3; ++f)
      for (int k = 0; k < 3; ++k)
        capsules_.push_back({chain_[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)],
                             Vector3::Zero(), Vector3(0, 0, link_lengths[k]), 0.011});
    // Thumb: base (link_12), none on link_13, link_14 (51.4 mm).
    capsules_.push_back({chain_[3][0], Vector3(-0.0179, 0.009, -0.008),
                         Vector3(-0.0179, 0.009, 0.037), 0.017});
    capsules_.push_back({chain_[3][2], Vector3::Zero(), Vector3(0, 0, 0.0514), 0.011});
    // Fingertips: up to the tip sphere, whose pad-side point is the contact point.
    for (int f = 0; f < 4; ++f) {
      const Finger finger = static_cast<Finger>(f);
      capsules_.push_back({fingertip_link(finger), Vector3::Zero(), tip_center(finger), kTipRadius});
    }
    // Palm box centred at (-0.0093, 0, 0.0475), 40.8 x 113 x 95 mm: three capsules along y.
    for (double z : {0.018, 0.0475, 0.077})
      capsules_.push_back({0, Vector3(-0.0093, -0.0375, z), Vector3(-0.0093, 0.0375, z), 0.0195});
  }

  KinematicTree tree_;
  std::array<std::array<int, 4>, 4> chain_{};
  std::vector<LinkCapsule> capsules_;
};

static_assert(check_hand_model<AllegroHand>());

}  // namespace codex
