// A functional-manipulation task for the MuJoCo adapter, read from a JSON task file.
//
// The object is written as primitive parts (boxes, cylinders, spheres, capsules) in its own frame:
// a rigid body plus one moving mechanism part (a trigger on a sprung hinge, a button on a sprung
// slide). The same parts give the MJCF the simulator loads and the signed-distance field that grasp
// synthesis and the goal-pose scorer use, so the two can never disagree.
//
// Task file fields (units: metres, kilograms, degrees where the name says _deg; "rpy_deg" is the
// URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)):
//   name, description                                 strings
//   object.mass_kg                                    the rigid body's mass
//   object.parts[]                                    {shape, size, pos, rpy_deg?, rgba?}
//       shape box (size = half extents x, y, z) | cylinder (radius, half height, along z)
//             sphere (radius) | capsule (radius, half length of the axis, along z)
//   object.mechanism                                  the moving part
//       joint        the MJCF joint's name ("trigger")
//       type         hinge (rad) | slide (m)
//       pos, axis    joint position and axis (object frame); pressing moves it positive
//       range        [lower, upper] travel; rest is 0
//       stiffness, damping, mass_kg, parts[]          spring (N·m/rad or N/m), damper, moving parts
//   actuation: p_act, d_act (inward normal, the pressing direction), threshold (travel that counts
//              as actuated, in the joint's unit), fingers ["index", ...]; optional press_depth_m
//              (the acting fingertip's travel along d_act, default 0.012) and press_start_fraction
//              (when in the move the press begins, in [0, 1), default 0: all through the move)
//              and exclude_from_force_closure (true: grasps must hold without the acting finger,
//              for buttons pressed along the axis the object is held by; default false)
//   function:  p_fnc, d_fnc                           where and which way the function acts
//   target:    name, p_tgt (world), parts[] (world frame, static scenery)
//   start:     pos (object origin, world), yaw_deg, position_noise_m, yaw_noise_deg
//   success:   goal_position_tolerance_m, goal_angle_tolerance_deg
//   goal_search (optional): standoff_min_m, standoff_max_m
//   reward (optional): w_stability, w_lifting, w_alignment, w_force (the shaped terms' weights),
//              alignment_scale_m (how far from p_act the alignment term still pays),
//              required_force_n (the force along d_act that earns the whole force term)
//   simulation (optional): physics overrides, see SceneOptions
// The table top is the plane z = 0.
#pragma once

#include <codex/geometry/signed_distance.hpp>
#include <codex/io/run_files.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/primitive/reward.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace codex::mujoco {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule };

struct ShapePart {
  ShapeKind kind = ShapeKind::kBox;
  Vector3 size = Vector3::Constant(0.01);  // see the file comment; unused entries are 0
  Pose T_frame_part = Pose::Identity();    // in the object frame (or the world for scenery)
  std::array<double, 4> rgba{0.7, 0.7, 0.7, 1.0};
};

struct MechanismSpec {
  std::string joint_name = "mechanism";
  bool slide = false;  // hinge otherwise
  Vector3 position = Vector3::Zero(), axis = Vector3::UnitY();
  double lower = 0.0, upper = 0.5;
  double stiffness = 0.1, damping = 0.01, mass_kg = 0.01;
  std::vector<ShapePart> parts;
};

// Physics of the generated scene; a task file may override any of them under "simulation".
struct SceneOptions {
  double timestep_s = 0.002;
  double kp = 4.0;           // N·m/rad
  double kv = 0.08;          // N·m·s/rad
  double max_torque = 0.95;  // N·m, the LEAP servos' effort limit
  double joint_damping = 0.02, joint_armature = 0.002;
  double fingertip_friction = 1.0, object_friction = 0.8, table_friction = 0.8;
  double torsional_friction = 0.02;
  double weld_time_constant_s = 0.01;  // how stiffly the palm follows its mocap target
  int nconmax = 400, njmax = 2000;
  int offscreen_width = 640, offscreen_height = 480;
};

struct TaskSpec {
  std::string name, description, source;  // source: the file it was read from
  std::string fingerprint;  // io::task_fingerprint() of the file's JSON: which version of the task
  double object_mass_kg = 0.2;
  std::vector<ShapePart> body_parts;
  MechanismSpec mechanism;
  Vector3 p_act = Vector3::Zero(), d_act = -Vector3::UnitX();
  double actuation_threshold = 0.1;
  std::vector<LeapFinger> actuation_fingers{LeapFinger::kIndex};
  double press_depth_m = PrimitiveGeometry{}.press_depth_m;
  double press_start_fraction = PrimitiveTiming{}.press_start_fraction;
  // Synthesis takes force closure without the actuation finger (ActuationSpec's option).
  bool actuation_finger_excluded_from_force_closure = false;
  Vector3 p_fnc = Vector3::Zero(), d_fnc = Vector3::UnitX();
  std::string target_name = "target";
  Vector3 p_tgt_world = Vector3::Zero();
  std::vector<ShapePart> target_parts;
  Pose T_world_object_start = Pose::Identity();
  double start_position_noise_m = 0.01, start_yaw_noise_rad = 0.0;
  double goal_position_tolerance_m = 0.03, goal_angle_tolerance_rad = 0.35;
  double standoff_min_m = 0.10, standoff_max_m = 0.25;
  double goal_min_height_m = 0.05;  // the object's lowest point at T* is at least this high
  SceneOptions simulation;
  RewardParams reward;  // only the fields under "reward" are the task's; the rest are defaults

  // Every part of the object at rest (body and mechanism), object frame.
  std::vector<ShapePart> all_object_parts() const {
    std::vector<ShapePart> out = body_parts;
    out.insert(out.end(), mechanism.parts.begin(), mechanism.parts.end());
    return out;
  }
};

inline Composite::Part to_sdf_shape(const ShapePart& p) {
  switch (p.kind) {
    case ShapeKind::kBox:
      return Box(p.size);
    case ShapeKind::kCylinder:
      return Cylinder(p.size.x(), p.size.y());
    case ShapeKind::kSphere:
      return Sphere(p.size.x());
    case ShapeKind::kCapsule:
      return Capsule(p.size.x(), p.size.y());
  }
  throw Error("unknown shape kind");
}

// The object at rest as one signed-distance field (object frame).
inline Composite object_sdf(const TaskSpec& task) {
  Composite c;
  for (const auto& p : task.all_object_parts()) c.add(to_sdf_shape(p), p.T_frame_part);
  return c;
}

// The corners of each part's bounding box, in the frame the parts are given in.
inline std::vector<Vector3> part_corners(const std::vector<ShapePart>& parts) {
  std::vector<Vector3> out;
  for (const auto& p : parts) {
    Vector3 h = Vector3::Zero();
    switch (p.kind) {
      case ShapeKind::kBox:
        h = p.size;
        break;
      case ShapeKind::kCylinder:
        h = Vector3(p.size.x(), p.size.x(), p.size.y());
        break;
      case ShapeKind::kSphere:
        h = Vector3::Constant(p.size.x());
        break;
      case ShapeKind::kCapsule:
        h = Vector3(p.size.x(), p.size.x(), p.size.y() + p.size.x());
        break;
    }
    for (int k = 0; k < 8; ++k)
      out.push_back(p.T_frame_part * Vector3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                             (k & 4) ? h.z() : -h.z()));
  }
  return out;
}

inline Eigen::AlignedBox3d bounds_of(const std::vector<Vector3>& points) {
  Eigen::AlignedBox3d b;
  for (const auto& p : points) b.extend(p);
  return b;
}

// ---- JSON reading: every error names the file and the field. ----

namespace detail {

class TaskReader {
 public:
  explicit TaskReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw Error("task file '" + source_ + "': field '" + field + "' " + why);
  }
  const nlohmann::json& at(const nlohmann::json& j, const std::string& path,
                           const std::string& key) const {
    const std::string field = path.empty() ? key : path + "." + key;
    if (!j.is_object()) fail(path, "must be an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(field, "is missing");
    return *it;
  }
  bool has(const nlohmann::json& j, const std::string& key) const {
    return j.is_object() && j.contains(key);
  }
  bool boolean(const nlohmann::json& parent, const std::string& path, const std::string& key,
               bool fallback) const {
    if (!has(parent, key)) return fallback;
    const auto& v = parent[key];
    if (!v.is_boolean()) fail(path + "." + key, "must be true or false");
    return v.get<bool>();
  }
  double number(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }
  double number(const nlohmann::json& parent, const std::string& path,
                const std::string& key) const {
    return number(at(parent, path, key), path.empty() ? key : path + "." + key);
  }
  double positive(const nlohmann::json& parent, const std::string& path,
                  const std::string& key) const {
    const double v = number(parent, path, key);
    if (!(v > 0))
      fail(path + "." + key, "must be positive (got " + codex::detail::format_value(v) + ")");
    return v;
  }
  double non_negative(const nlohmann::json& parent, const std::string& path, const std::string& key,
                      double fallback) const {
    if (!has(parent, key)) return fallback;
    const double v = number(parent, path, key);
    if (v < 0) fail(path + "." + key, "must be >= 0 (got " + codex::detail::format_value(v) + ")");
    return v;
  }
  std::vector<double> numbers(const nlohmann::json& j, const std::string& field,
                              std::size_t min_count, std::size_t max_count) const {
    if (!j.is_array()) fail(field, "must be an array of numbers");
    if (j.size() < min_count || j.size() > max_count)
      fail(field, "must have " +
                      (min_count == max_count
                           ? std::to_string(min_count)
                           : std::to_string(min_count) + " to " + std::to_string(max_count)) +
                      " numbers (got " + std::to_string(j.size()) + ")");
    std::vector<double> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(number(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
  Vector3 vector3(const nlohmann::json& parent, const std::string& path,
                  const std::string& key) const {
    const std::string field = path.empty() ? key : path + "." + key;
    const auto v = numbers(at(parent, path, key), field, 3, 3);
    return {v[0], v[1], v[2]};
  }
  Vector3 unit3(const nlohmann::json& parent, const std::string& path,
                const std::string& key) const {
    const Vector3 v = vector3(parent, path, key);
    if (!(v.norm() > 1e-9)) fail(path + "." + key, "must be a non-zero direction");
    return v.normalized();
  }
  std::string text(const nlohmann::json& parent, const std::string& path,
                   const std::string& key) const {
    const auto& j = at(parent, path, key);
    if (!j.is_string()) fail(path.empty() ? key : path + "." + key, "must be a string");
    return j.get<std::string>();
  }

  ShapePart part(const nlohmann::json& j, const std::string& field) const {
    ShapePart p;
    const std::string shape = text(j, field, "shape");
    const auto size = numbers(at(j, field, "size"), field + ".size", 1, 3);
    const auto need = [&](std::size_t n) {
      if (size.size() != n)
        fail(field + ".size", "must have " + std::to_string(n) + " numbers for a " + shape);
      for (std::size_t i = 0; i < n; ++i)
        if (!(size[i] > 0)) fail(field + ".size", "must be positive");
    };
    if (shape == "box") {
      need(3);
      p.kind = ShapeKind::kBox;
      p.size = Vector3(size[0], size[1], size[2]);
    } else if (shape == "cylinder" || shape == "capsule") {
      need(2);
      p.kind = shape == "cylinder" ? ShapeKind::kCylinder : ShapeKind::kCapsule;
      p.size = Vector3(size[0], size[1], 0);
    } else if (shape == "sphere") {
      need(1);
      p.kind = ShapeKind::kSphere;
      p.size = Vector3(size[0], 0, 0);
    } else {
      fail(field + ".shape", "must be box, cylinder, sphere or capsule (got '" + shape + "')");
    }
    Vector3 rpy = Vector3::Zero();
    if (has(j, "rpy_deg")) rpy = vector3(j, field, "rpy_deg") * std::numbers::pi / 180.0;
    p.T_frame_part = urdf_origin(vector3(j, field, "pos"), rpy);
    if (has(j, "rgba")) {
      const auto c = numbers(j["rgba"], field + ".rgba", 4, 4);
      for (int k = 0; k < 4; ++k) {
        if (c[k] < 0 || c[k] > 1) fail(field + ".rgba", "entries must be in [0, 1]");
        p.rgba[k] = c[k];
      }
    }
    return p;
  }
  std::vector<ShapePart> parts(const nlohmann::json& parent, const std::string& path,
                               bool allow_empty) const {
    const std::string field = path + ".parts";
    const auto& j = at(parent, path, "parts");
    if (!j.is_array()) fail(field, "must be an array of parts");
    if (j.empty() && !allow_empty) fail(field, "must hold at least one part");
    std::vector<ShapePart> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(part(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

 private:
  std::string source_;
};

}  // namespace detail

// Parses a task from JSON text; `source` names it in error messages.
inline TaskSpec parse_task(const std::string& json_text, const std::string& source) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("task file '" + source + "' is not valid JSON: " + e.what());
  }
  const detail::TaskReader r(source);
  TaskSpec t;
  t.source = source;
  t.fingerprint = io::task_fingerprint(root);
  t.name = r.text(root, "", "name");
  // The name becomes a folder under --out: one word of letters, digits, '_', '-' and '.', and
  // not "." or "..", so that it can never point outside --out.
  const bool word = !t.name.empty() && t.name.size() <= 100 && t.name != "." && t.name != ".." &&
                    t.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                             "0123456789_-.") == std::string::npos;
  if (!word)
    r.fail("name", "must be one word of letters, digits, '_', '-' and '.' (at most 100), "
                   "not '.' or '..' (it is '" + t.name + "')");
  t.description = r.has(root, "description") ? r.text(root, "", "description") : t.name;

  const auto& object = r.at(root, "", "object");
  t.object_mass_kg = r.positive(object, "object", "mass_kg");
  t.body_parts = r.parts(object, "object", false);
  const auto& mech = r.at(object, "object", "mechanism");
  const std::string m = "object.mechanism";
  t.mechanism.joint_name = r.text(mech, m, "joint");
  const std::string type = r.text(mech, m, "type");
  if (type != "hinge" && type != "slide")
    r.fail(m + ".type", "must be hinge or slide (got '" + type + "')");
  t.mechanism.slide = type == "slide";
  t.mechanism.position = r.vector3(mech, m, "pos");
  t.mechanism.axis = r.unit3(mech, m, "axis");
  const auto range = r.numbers(r.at(mech, m, "range"), m + ".range", 2, 2);
  if (!(range[0] <= 0 && range[1] > 0))
    r.fail(m + ".range", "must be [lower <= 0, upper > 0] (rest is 0, pressing moves positive)");
  t.mechanism.lower = range[0];
  t.mechanism.upper = range[1];
  t.mechanism.stiffness = r.positive(mech, m, "stiffness");
  t.mechanism.damping = r.non_negative(mech, m, "damping", 0.0);
  t.mechanism.mass_kg = r.positive(mech, m, "mass_kg");
  t.mechanism.parts = r.parts(mech, m, false);

  const auto& act = r.at(root, "", "actuation");
  t.p_act = r.vector3(act, "actuation", "p_act");
  t.d_act = r.unit3(act, "actuation", "d_act");
  t.actuation_threshold = r.positive(act, "actuation", "threshold");
  if (t.actuation_threshold >= t.mechanism.upper)
    r.fail("actuation.threshold", "must be below the mechanism's upper travel " +
                                      codex::detail::format_value(t.mechanism.upper));
  if (r.has(act, "fingers")) {
    const auto& f = act["fingers"];
    if (!f.is_array() || f.empty()) r.fail("actuation.fingers", "must be a non-empty array");
    t.actuation_fingers.clear();
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string field = "actuation.fingers[" + std::to_string(i) + "]";
      if (!f[i].is_string()) r.fail(field, "must be a string");
      const std::string name = f[i].get<std::string>();
      static const std::array<std::string, 4> names = {"index", "middle", "ring", "thumb"};
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end())
        r.fail(field, "must be index, middle, ring or thumb (got '" + name + "')");
      t.actuation_fingers.push_back(static_cast<LeapFinger>(it - names.begin()));
    }
  }

  t.actuation_finger_excluded_from_force_closure = r.boolean(
      act, "actuation", "exclude_from_force_closure", t.actuation_finger_excluded_from_force_closure);
  if (r.has(act, "press_depth_m")) t.press_depth_m = r.positive(act, "actuation", "press_depth_m");
  t.press_start_fraction =
      r.non_negative(act, "actuation", "press_start_fraction", t.press_start_fraction);
  if (t.press_start_fraction >= 1.0)
    r.fail("actuation.press_start_fraction",
           "must be below 1 (got " + codex::detail::format_value(t.press_start_fraction) + ")");

  const auto& fn = r.at(root, "", "function");
  t.p_fnc = r.vector3(fn, "function", "p_fnc");
  t.d_fnc = r.unit3(fn, "function", "d_fnc");

  const auto& target = r.at(root, "", "target");
  t.target_name = r.text(target, "target", "name");
  t.p_tgt_world = r.vector3(target, "target", "p_tgt");
  t.target_parts = r.parts(target, "target", true);

  const auto& start = r.at(root, "", "start");
  const double yaw = r.number(start, "start", "yaw_deg") * std::numbers::pi / 180.0;
  t.T_world_object_start =
      make_pose<double>(Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix(),
                        r.vector3(start, "start", "pos"));
  t.start_position_noise_m = r.non_negative(start, "start", "position_noise_m", 0.01);
  t.start_yaw_noise_rad =
      r.non_negative(start, "start", "yaw_noise_deg", 0.0) * std::numbers::pi / 180.0;

  const auto& success = r.at(root, "", "success");
  t.goal_position_tolerance_m = r.positive(success, "success", "goal_position_tolerance_m");
  t.goal_angle_tolerance_rad =
      r.positive(success, "success", "goal_angle_tolerance_deg") * std::numbers::pi / 180.0;

  if (r.has(root, "goal_search")) {
    const auto& g = root["goal_search"];
    t.standoff_min_m = r.non_negative(g, "goal_search", "standoff_min_m", t.standoff_min_m);
    t.standoff_max_m = r.positive(g, "goal_search", "standoff_max_m");
    if (t.standoff_max_m < t.standoff_min_m)
      r.fail("goal_search.standoff_max_m", "must be >= standoff_min_m");
    t.goal_min_height_m = r.non_negative(g, "goal_search", "min_height_m", t.goal_min_height_m);
  }
  if (r.has(root, "reward")) {
    const auto& j = root["reward"];
    RewardParams& w = t.reward;
    w.w_stability = r.non_negative(j, "reward", "w_stability", w.w_stability);
    w.w_lifting = r.non_negative(j, "reward", "w_lifting", w.w_lifting);
    w.w_alignment = r.non_negative(j, "reward", "w_alignment", w.w_alignment);
    w.w_force = r.non_negative(j, "reward", "w_force", w.w_force);
    if (!(w.w_stability + w.w_lifting + w.w_alignment + w.w_force > 0))
      r.fail("reward", "needs at least one positive weight");
    if (r.has(j, "alignment_scale_m"))
      w.alignment_scale_m = r.positive(j, "reward", "alignment_scale_m");
    if (r.has(j, "required_force_n"))
      w.required_force_n = r.positive(j, "reward", "required_force_n");
  }
  if (r.has(root, "simulation")) {
    const auto& j = root["simulation"];
    SceneOptions& o = t.simulation;
    const auto optional_positive = [&](const char* key, double& v) {
      if (r.has(j, key)) v = r.positive(j, "simulation", key);
    };
    optional_positive("timestep_s", o.timestep_s);
    optional_positive("kp", o.kp);
    optional_positive("kv", o.kv);
    optional_positive("max_torque", o.max_torque);
    optional_positive("fingertip_friction", o.fingertip_friction);
    optional_positive("object_friction", o.object_friction);
    optional_positive("table_friction", o.table_friction);
    optional_positive("torsional_friction", o.torsional_friction);
    optional_positive("weld_time_constant_s", o.weld_time_constant_s);
    if (o.weld_time_constant_s < 2 * o.timestep_s)
      r.fail("simulation.weld_time_constant_s", "must be at least twice simulation.timestep_s");
  }
  // The object must rest on the table: its lowest point at the start pose is at z = 0 (within 2
  // mm).
  double lowest = 1e9;
  for (const auto& p : part_corners(t.all_object_parts()))
    lowest = std::min(lowest, (t.T_world_object_start * p).z());
  if (std::abs(lowest) > 2e-3)
    r.fail("start.pos",
           "puts the object's lowest point at z = " + codex::detail::format_value(lowest) +
               " m; it must rest on the table (z = 0)");
  return t;
}

inline TaskSpec load_task(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open task file '" + path.string() + "'");
  std::stringstream text;
  text << in.rdbuf();
  return parse_task(text.str(), path.string());
}

// The grasp-move-actuate primitive as this task runs it (its press depth and press timing); the
// trainer and the robot program must both build it this way.
inline GraspMoveActuatePrimitive make_primitive(const LeapHand& hand, const TaskSpec& task) {
  PrimitiveTiming timing;
  timing.press_start_fraction = task.press_start_fraction;
  PrimitiveGeometry geometry;
  geometry.press_depth_m = task.press_depth_m;
  return GraspMoveActuatePrimitive(hand, timing, geometry);
}

}  // namespace codex::mujoco
