// The MJCF scene of a task, written by codex from the same facts as its kinematic models: the LEAP
// right hand (from LeapHand: the URDF joint tree, limits and masses, and the project's capsule
// collision geometry), on a floating palm that a mocap body drags through a weld constraint, or
// (SceneRobot::kPanda) at the flange of a Franka Panda (panda_scene.hpp); the task's object (a
// free body with its sprung mechanism; a mesh part as the convex pieces of its decomposition); the
// target scenery; and a table (the plane z = 0).
//
// Names the adapter relies on (SceneNames): the palm body "palm_lower" with (floating) free joint
// "palm_free" and the mocap body "palm_target", or (Panda) the arm's names (panda_scene.hpp); hand
// joints "leap_j<id>" and actuators "leap_a<id>" for motor id 0..15, the fingertip bodies of
// LeapHand, the object body "object" with free joint "object_free", the mechanism body "mechanism"
// with the task's joint.
//
// Hand actuators are PD position servos: torque = kp (q_target - q) - kv dq, clipped to the LEAP
// servos' 0.95 N·m (MuJoCo 2.2 form: <general gainprm="kp" biastype="affine" biasprm="0 -kp -kv">).
// Friction: the hand's geoms carry the task's contact_friction (the mu synthesis's force closure
// uses) at contact priority 1, so every contact of the hand has exactly that coefficient (MuJoCo
// takes the higher-priority geom's friction; between equals, the larger).
// Contact filtering: bit 1 = scenery (table, target), bit 2 = hand, bit 4 = object; the hand
// touches object and scenery, the object touches hand and scenery, and neither collides with
// itself.
#pragma once

#include "panda_scene.hpp"
#include "task_spec.hpp"

#include <codex/geometry/convex_decomposition.hpp>

#include <functional>
#include <iomanip>
#include <map>
#include <numbers>

namespace codex::mujoco {

namespace detail {

inline std::string xml_numbers(std::initializer_list<double> values) {
  std::ostringstream o;
  o << std::setprecision(9);
  bool first = true;
  for (double v : values) {
    o << (first ? "" : " ") << v;
    first = false;
  }
  return o.str();
}
inline std::string xml_vec(const Vector3& v) { return xml_numbers({v.x(), v.y(), v.z()}); }
inline std::string xml_quat(const Matrix3& R) {
  const Eigen::Quaterniond q(R);
  return xml_numbers({q.w(), q.x(), q.y(), q.z()});
}
inline std::string xml_pose(const Pose& T) {
  return "pos=\"" + xml_vec(T.translation()) + "\" quat=\"" + xml_quat(T.linear()) + "\"";
}

inline std::string geom_xml(const ShapePart& p, const Pose& T_body_frame, const std::string& cls,
                            const std::string& extra) {
  const Pose T = T_body_frame * p.T_frame_part;
  std::string type, size;
  switch (p.kind) {
    case ShapeKind::kBox:
      type = "box";
      size = xml_vec(p.size);
      break;
    case ShapeKind::kCylinder:
      type = "cylinder";
      size = xml_numbers({p.size.x(), p.size.y()});
      break;
    case ShapeKind::kSphere:
      type = "sphere";
      size = xml_numbers({p.size.x()});
      break;
    case ShapeKind::kCapsule:
      type = "capsule";
      size = xml_numbers({p.size.x(), p.size.y()});
      break;
    case ShapeKind::kMesh:
      throw Error("geom_xml: a mesh part is written by part_geoms_xml");
  }
  return "<geom class=\"" + cls + "\" type=\"" + type + "\" size=\"" + size + "\" " + xml_pose(T) +
         " rgba=\"" + xml_numbers({p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]}) + "\" " + extra +
         "/>\n";
}

// A mesh part's collision geometry: its convex decomposition (convex_decomposition.hpp), one
// <mesh> asset of points per piece, which MuJoCo collides (and draws) as their convex hull.
struct MeshAssets {
  std::string xml;  // the <mesh> elements
  std::map<const ShapePart*, std::vector<std::string>> names;
};
inline void add_mesh_assets(const std::vector<ShapePart>& parts, const std::string& prefix,
                            MeshAssets& out) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const ShapePart& p = parts[i];
    if (p.kind != ShapeKind::kMesh) continue;
    const MeshPartField field(p.mesh);
    const auto pieces = convex_decomposition(field, p.mesh->bounds());
    auto& names = out.names[&p];
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      const std::string name = prefix + std::to_string(i) + "_piece" + std::to_string(k);
      std::ostringstream v;
      v << std::setprecision(9);
      for (std::size_t j = 0; j < pieces[k].points.size(); ++j)
        v << (j ? " " : "") << pieces[k].points[j].x() << " " << pieces[k].points[j].y() << " "
          << pieces[k].points[j].z();
      out.xml += "    <mesh name=\"" + name + "\" vertex=\"" + v.str() + "\"/>\n";
      names.push_back(name);
    }
  }
}

// A part's geoms: one primitive, or a mesh part's pieces sharing its mass.
inline std::string part_geoms_xml(const ShapePart& p, const Pose& T_body_frame,
                                  const std::string& cls, double mass, const MeshAssets& meshes,
                                  const std::string& pad) {
  if (p.kind != ShapeKind::kMesh)
    return pad + geom_xml(p, T_body_frame, cls, "mass=\"" + xml_numbers({mass}) + "\"");
  const auto& names = meshes.names.at(&p);
  const Pose T = T_body_frame * p.T_frame_part;
  std::string out;
  for (const auto& name : names)
    out += pad + "<geom class=\"" + cls + "\" type=\"mesh\" mesh=\"" + name + "\" " +
           xml_pose(T) + " rgba=\"" + xml_numbers({p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]}) +
           "\" mass=\"" + xml_numbers({mass / static_cast<double>(names.size())}) + "\"/>\n";
  return out;
}

// Link masses of the LEAP hand (leap_hand.md), by link name.
inline double leap_link_mass(const std::string& link) {
  if (link == "palm_lower") return 0.237;
  if (link.rfind("mcp_joint", 0) == 0) return 0.044;
  if (link == "pip_4") return 0.032;
  if (link.rfind("pip", 0) == 0) return 0.032;
  if (link.rfind("dip", 0) == 0) return 0.037;
  if (link.rfind("fingertip", 0) == 0) return 0.016;
  if (link == "thumb_pip") return 0.003;
  if (link == "thumb_dip") return 0.038;
  if (link == "thumb_fingertip") return 0.049;
  throw Error("no LEAP mass for link '" + link + "'");
}

}  // namespace detail

// The whole scene as MJCF text: the hand on a floating palm, or on a Panda (panda_scene.hpp) whose
// base and flange mount are `mount`'s.
inline std::string scene_mjcf(const LeapHand& hand, const TaskSpec& task,
                              SceneRobot robot = SceneRobot::kFloatingHand,
                              const PalmIkOptions& mount = {}) {
  const bool arm = robot == SceneRobot::kPanda;
  const SceneOptions& o = task.simulation;
  using detail::xml_numbers;
  using detail::xml_vec;
  const KinematicTree& tree = hand.tree();
  detail::MeshAssets meshes;
  detail::add_mesh_assets(task.body_parts, "object_part", meshes);
  detail::add_mesh_assets(task.mechanism_parts, "mechanism_part", meshes);
  std::ostringstream x;
  x << std::setprecision(9);
  // inertiafromgeom auto: the hand's and the object's bodies take their inertia from their geoms'
  // masses; the arm's links have Menagerie's <inertial>.
  x << "<mujoco model=\"codex_" << task.name << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n"
    << "  <option timestep=\"" << o.timestep_s << "\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\""
    << o.impratio << "\"/>\n"
    << "  <size nconmax=\"" << o.nconmax << "\" njmax=\"" << o.njmax << "\"/>\n"
    << "  <visual><global offwidth=\"" << o.offscreen_width << "\" offheight=\""
    << o.offscreen_height << "\"/><quality shadowsize=\"2048\"/></visual>\n"
    << "  <default>\n"
    << "    <default class=\"hand\"><geom contype=\"2\" conaffinity=\"5\" condim=\"4\" "
       "priority=\"1\" friction=\""
    << xml_numbers({task.contact_friction, o.torsional_friction, 0.001})
    << "\" rgba=\"0.25 0.25 0.28 1\"/><joint damping=\"" << o.joint_damping << "\" armature=\""
    << o.joint_armature << "\"/></default>\n"
    << "    <default class=\"object\"><geom contype=\"4\" conaffinity=\"3\" condim=\"4\" "
       "friction=\""
    << xml_numbers({o.object_friction, o.torsional_friction, 0.001}) << "\"/></default>\n"
    << "    <default class=\"scene\"><geom contype=\"1\" conaffinity=\"6\" condim=\"3\" friction=\""
    << xml_numbers({o.table_friction, 0.005, 0.0001}) << "\"/></default>\n"
    << "    <default class=\"arm\"><geom contype=\"8\" conaffinity=\"5\" condim=\"3\" friction=\""
    << xml_numbers({o.table_friction, 0.005, 0.0001})
    << "\" rgba=\"0.92 0.92 0.92 1\"/></default>\n"
    << "  </default>\n"
    << "  <asset>\n"
    << "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.82 0.78 0.70\" "
       "rgb2=\"0.74 0.70 0.62\" width=\"256\" height=\"256\"/>\n"
    << "    <material name=\"table\" texture=\"grid\" texrepeat=\"8 8\"/>\n"
    << meshes.xml << "  </asset>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"0.3 -0.5 1.2\" dir=\"-0.2 0.4 -1\" diffuse=\"0.8 0.8 0.8\"/>\n"
    << "    <light pos=\"-0.5 0.5 1.0\" dir=\"0.4 -0.4 -1\" diffuse=\"0.4 0.4 0.4\" "
       "castshadow=\"false\"/>\n"
    << "    <geom name=\"table\" class=\"scene\" type=\"plane\" size=\"1 1 0.01\" "
       "material=\"table\"/>\n";
  for (std::size_t i = 0; i < task.target_parts.size(); ++i)
    x << "    "
      << detail::geom_xml(task.target_parts[i], Pose::Identity(), "scene",
                          "name=\"target_" + std::to_string(i) + "\"");
  x << "    <site name=\"p_tgt\" pos=\"" << xml_vec(task.p_tgt_world)
    << "\" size=\"0.006\" rgba=\"1 0.1 0.1 1\"/>\n";

  // Floating: the palm's mocap target and the hand, both at the world origin in the model so that
  // the weld's reference relative pose is the identity. Panda: the hand inside the flange body.
  if (!arm) x << "    <body name=\"palm_target\" mocap=\"true\"/>\n";
  std::ostringstream hand_xml;
  hand_xml << std::setprecision(9);
  const int hand_indent = arm ? 22 : 4;
  // Hand bodies, nested along the tree: children of each link in joint order.
  const std::function<void(int, int)> emit = [&](int link, int depth) {
    std::ostringstream& x = hand_xml;
    const std::string pad(static_cast<std::size_t>(hand_indent + 2 * depth), ' ');
    const std::string& name = tree.link_name(link);
    if (link == 0 && arm) {
      x << pad << "<body name=\"palm_lower\" " << detail::xml_pose(mount.T_flange_palm) << ">\n";
    } else if (link == 0) {
      x << pad << "<body name=\"palm_lower\">\n" << pad << "  <freejoint name=\"palm_free\"/>\n";
    } else {
      const JointSpec& j = tree.joint(tree.joint_of_link(link));
      x << pad << "<body name=\"" << name << "\" " << detail::xml_pose(j.T_parent_joint) << ">\n"
        << pad << "  <joint name=\"leap_j" << j.coordinate << "\" type=\"hinge\" axis=\""
        << xml_vec(j.axis) << "\" limited=\"true\" range=\"" << xml_numbers({j.lower, j.upper})
        << "\" class=\"hand\"/>\n";
    }
    // Collision capsules of this link share its mass in proportion to their volumes.
    std::vector<const LinkCapsule*> caps;
    const auto volume = [](const LinkCapsule& c) {
      return std::numbers::pi * c.radius * c.radius *
             ((c.b_link - c.a_link).norm() + 4.0 / 3.0 * c.radius);
    };
    double link_volume = 0;
    for (const auto& c : hand.collision_capsules())
      if (c.link == link) {
        caps.push_back(&c);
        link_volume += volume(c);
      }
    for (const auto* c : caps) {
      const double mass = detail::leap_link_mass(name) * volume(*c) / link_volume;
      if (c->is_sphere())  // MuJoCo refuses a capsule of zero length
        x << pad << "  <geom class=\"hand\" type=\"sphere\" size=\"" << c->radius << "\" pos=\""
          << xml_vec(c->a_link) << "\" mass=\"" << mass << "\"/>\n";
      else
        x << pad << "  <geom class=\"hand\" type=\"capsule\" size=\"" << c->radius
          << "\" fromto=\"" << xml_vec(c->a_link) << " " << xml_vec(c->b_link) << "\" mass=\""
          << mass << "\"/>\n";
    }
    for (int child = 1; child < tree.num_links(); ++child)
      if (tree.joint(tree.joint_of_link(child)).parent_link == link) emit(child, depth + 1);
    x << pad << "</body>\n";
  };
  emit(0, 0);
  x << (arm ? panda_arm_xml(mount, hand_xml.str()) : hand_xml.str());

  // The object: a free body whose parts share its mass, and the mechanism on its sprung joint.
  x << "    <body name=\"object\">\n      <freejoint name=\"object_free\"/>\n";
  const double part_mass = task.object_mass_kg / static_cast<double>(task.body_parts.size());
  for (const auto& p : task.body_parts)
    x << detail::part_geoms_xml(p, Pose::Identity(), "object", part_mass, meshes, "      ");
  const MechanismSpec& m = task.mechanism;
  x << "      <body name=\"mechanism\" pos=\"" << xml_vec(m.position) << "\">\n"
    << "        <joint name=\"" << m.joint_name << "\" type=\"" << (m.slide ? "slide" : "hinge")
    << "\" axis=\"" << xml_vec(m.axis) << "\" limited=\"true\" range=\""
    << xml_numbers({m.lower, m.upper}) << "\" stiffness=\"" << m.stiffness << "\" damping=\""
    << m.damping << "\" armature=\"0.0001\"/>\n";
  const Pose T_mech_object = make_pose<double>(Matrix3::Identity(), -m.position);
  const double mech_mass = m.mass_kg / static_cast<double>(task.mechanism_parts.size());
  for (const auto& p : task.mechanism_parts)
    x << detail::part_geoms_xml(p, T_mech_object, "object", mech_mass, meshes, "        ");
  x << "      </body>\n    </body>\n  </worldbody>\n";

  if (!arm)
    x << "  <equality>\n    <weld name=\"palm_follow\" body1=\"palm_target\" body2=\"palm_lower\" "
         "solref=\""
      << xml_numbers({o.weld_time_constant_s, 1.0}) << "\"/>\n  </equality>\n";
  x << "  <actuator>\n";
  if (arm) x << panda_actuators_xml();
  for (int id = 0; id < LeapHand::kNumJoints; ++id) {
    const int dof = id;  // LeapHand's coordinates are motor ids
    const double lo = tree.lower_limits()(dof), hi = tree.upper_limits()(dof);
    x << "    <general name=\"leap_a" << id << "\" joint=\"leap_j" << id
      << "\" ctrllimited=\"true\" ctrlrange=\"" << xml_numbers({lo, hi})
      << "\" forcelimited=\"true\" forcerange=\"" << xml_numbers({-o.max_torque, o.max_torque})
      << "\" gainprm=\"" << o.kp << "\" biastype=\"affine\" biasprm=\""
      << xml_numbers({0.0, -o.kp, -o.kv}) << "\"/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace codex::mujoco
