// The Franka Emika Panda in the MJCF scene (--robot panda): the seven links as nested
// bodies whose frames are codex's PandaArm frames (modified DH; they are also MuJoCo Menagerie's
// franka_emika_panda body frames), each with its joint, its inertia and capsule collision
// geometry, the flange body "panda_link8", and the seven torque actuators the adapter drives with
// joint impedance (codex/kinematics/arm_motion.hpp), as libfranka's torque interface is driven.
//
// Figures: link masses, centres of mass and inertia tensors, and the joints' damping (1 N·m·s/rad)
// and armature (0.1 kg·m²) are MuJoCo Menagerie's (google-deepmind/mujoco_menagerie,
// franka_emika_panda/panda.xml, commit 1b428b08bb26ca6024e7b21e8ff21a59f847eb87, derived from
// Franka's franka_description URDF); joint and torque limits are PandaLimits (the datasheet).
// Collision geometry is codex's (codex/kinematics/panda_collision.hpp): Menagerie collides the
// links' meshes; here each link is one or two capsules along the link's axes.
//
// Names the adapter relies on: bodies "panda_link0".."panda_link8", joints "panda_joint1".."7",
// actuators "panda_a1".."7". Arm geoms are class "arm": they touch scenery and the object, never
// the hand (contype 8, conaffinity 5); panda_link0 stands on the table and has no collision geom.
#pragma once

#include <codex/kinematics/arm_motion.hpp>
#include <codex/kinematics/panda_collision.hpp>

#include <array>
#include <sstream>
#include <string>

namespace codex::mujoco {

// Which robot carries the hand in the scene.
enum class SceneRobot {
  kFloatingHand,  // the palm welded to a mocap target (fast; no reach, joint limits or arm)
  kPanda,         // the hand on a Franka Panda, at PandaMount's base pose and flange mount
};
inline const char* scene_robot_name(SceneRobot r) {
  return r == SceneRobot::kPanda ? "panda" : "floating";
}

namespace detail {

struct PandaLinkFigures {
  double mass;
  std::array<double, 3> com;
  std::array<double, 6> inertia;  // MuJoCo's fullinertia: Ixx Iyy Izz Ixy Ixz Iyz
};

// Link 0 (the base) to link 7; Menagerie's inertial figures (the capsules are the library's,
// panda_link_capsules()).
inline const std::array<PandaLinkFigures, 8>& panda_links() {
  static const std::array<PandaLinkFigures, 8> links = {{
      {0.629769,
       {-0.041018, -0.00014, 0.049974},
       {0.00315, 0.00388, 0.004285, 8.2904e-7, 0.00015, 8.2299e-6}},
      {4.970684,
       {0.003875, 0.002081, -0.04762},
       {0.70337, 0.70661, 0.0091170, -0.00013900, 0.0067720, 0.019169}},
      {0.646926,
       {-0.003141, -0.02872, 0.003495},
       {0.0079620, 2.8110e-2, 2.5995e-2, -3.925e-3, 1.0254e-2, 7.04e-4}},
      {3.228604,
       {2.7518e-2, 3.9252e-2, -6.6502e-2},
       {3.7242e-2, 3.6155e-2, 1.083e-2, -4.761e-3, -1.1396e-2, -1.2805e-2}},
      {3.587895,
       {-5.317e-2, 1.04419e-1, 2.7454e-2},
       {2.5853e-2, 1.9552e-2, 2.8323e-2, 7.796e-3, -1.332e-3, 8.641e-3}},
      {1.225946,
       {-1.1953e-2, 4.1065e-2, -3.8437e-2},
       {3.5549e-2, 2.9474e-2, 8.627e-3, -2.117e-3, -4.037e-3, 2.29e-4}},
      {1.666555,
       {6.0149e-2, -1.4117e-2, -1.0517e-2},
       {1.964e-3, 4.354e-3, 5.433e-3, 1.09e-4, -1.158e-3, 3.41e-4}},
      {0.735522,
       {1.0517e-2, -4.252e-3, 6.1597e-2},
       {1.2516e-2, 1.0027e-2, 4.815e-3, -4.28e-4, -1.196e-3, -7.41e-4}},
  }};
  return links;
}

inline std::string pose_attributes(const Pose& T) {
  std::ostringstream o;
  o.precision(9);
  const Eigen::Quaterniond q(T.linear());
  o << "pos=\"" << T.translation().x() << " " << T.translation().y() << " " << T.translation().z()
    << "\" quat=\"" << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << "\"";
  return o.str();
}

}  // namespace detail

// The arm's bodies down to the flange, with `inside_flange` (the hand's bodies, already indented
// by `indent + 18` spaces) placed in panda_link8 at T_flange_palm.
inline std::string panda_arm_xml(const PalmIkOptions& mount, const std::string& inside_flange,
                                 int indent = 4) {
  const PandaArm arm(mount.T_flange_palm);
  const auto& tree = arm.tree();
  const auto& links = detail::panda_links();
  std::ostringstream x;
  x.precision(9);
  const auto inertial = [&](const detail::PandaLinkFigures& l) {
    std::ostringstream o;
    o.precision(9);
    o << "<inertial mass=\"" << l.mass << "\" pos=\"" << l.com[0] << " " << l.com[1] << " "
      << l.com[2] << "\" fullinertia=\"";
    for (int k = 0; k < 6; ++k) o << (k ? " " : "") << l.inertia[static_cast<std::size_t>(k)];
    o << "\"/>";
    return o.str();
  };
  std::string pad(static_cast<std::size_t>(indent), ' ');
  x << pad << "<body name=\"panda_link0\" " << detail::pose_attributes(mount.T_world_base) << ">\n"
    << pad << "  " << inertial(links[0]) << "\n";
  for (int i = 1; i <= 7; ++i) {
    const JointSpec& j = tree.joint(i - 1);
    pad = std::string(static_cast<std::size_t>(indent + 2 * i), ' ');
    x << pad << "<body name=\"panda_link" << i << "\" " << detail::pose_attributes(j.T_parent_joint)
      << ">\n"
      << pad << "  " << inertial(links[static_cast<std::size_t>(i)]) << "\n"
      << pad << "  <joint name=\"panda_joint" << i << "\" type=\"hinge\" axis=\"0 0 1\" "
      << "limited=\"true\" range=\"" << PandaLimits::kQMin[static_cast<std::size_t>(i - 1)] << " "
      << PandaLimits::kQMax[static_cast<std::size_t>(i - 1)]
      << "\" damping=\"1\" armature=\"0.1\"/>\n";
    for (const LinkCapsule& c : panda_link_capsules()) {
      if (c.link != i) continue;
      x << pad << "  <geom class=\"arm\" type=\"capsule\" size=\"" << c.radius << "\" fromto=\""
        << c.a_link.x() << " " << c.a_link.y() << " " << c.a_link.z() << " " << c.b_link.x() << " "
        << c.b_link.y() << " " << c.b_link.z() << "\"/>\n";
    }
  }
  pad = std::string(static_cast<std::size_t>(indent + 16), ' ');
  x << pad << "<body name=\"panda_link8\" pos=\"0 0 0.107\">\n"
    << inside_flange << pad << "</body>\n";
  for (int i = 7; i >= 0; --i)
    x << std::string(static_cast<std::size_t>(indent + 2 * i), ' ') << "</body>\n";
  return x.str();
}

// The arm's torque actuators: ctrl is the joint torque (N·m) within the Panda's limits.
inline std::string panda_actuators_xml() {
  std::ostringstream x;
  for (int i = 1; i <= 7; ++i) {
    const double t = PandaLimits::kTauMax[static_cast<std::size_t>(i - 1)];
    x << "    <motor name=\"panda_a" << i << "\" joint=\"panda_joint" << i
      << "\" ctrllimited=\"true\" ctrlrange=\"" << -t << " " << t << "\"/>\n";
  }
  return x.str();
}

}  // namespace codex::mujoco
