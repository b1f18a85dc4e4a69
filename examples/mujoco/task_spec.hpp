// A functional-manipulation task for the MuJoCo adapter: the library's FunctionalTask (the tool's
// shape, actuation, function, target, start, reward and success; read by codex/task/task_file.hpp)
// plus what only the simulator needs, read from the same JSON task file:
//   object.mass_kg                                    the rigid body's mass
//   object.mechanism                                  the moving part's joint
//       joint        the MJCF joint's name ("trigger")
//       type         hinge (rad) | slide (m)
//       pos, axis    joint position and axis (object frame); pressing moves it positive
//       range        [lower, upper] travel; rest is 0 (actuation.threshold must lie below upper)
//       stiffness    the spring (N·m/rad or N/m), or instead actuation.force_n: the force at
//                    p_act along d_act that takes the mechanism to actuation.threshold, from which
//                    the spring is derived (mechanism_stiffness_for_force); exactly one of the two
//       damping, mass_kg                              damper, moving mass
//   simulation (optional): physics overrides, see SceneOptions
#pragma once

#include <codex/task/functional_task.hpp>
#include <codex/task/task_file.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

namespace codex::mujoco {

struct MechanismSpec {
  std::string joint_name = "mechanism";
  bool slide = false;  // hinge otherwise
  Vector3 position = Vector3::Zero(), axis = Vector3::UnitY();
  double lower = 0.0, upper = 0.5;
  double stiffness = 0.1, damping = 0.01, mass_kg = 0.01;  // its shapes: mechanism_parts
};

// Physics of the generated scene; a task file may override any of them under "simulation".
struct SceneOptions {
  double timestep_s = 0.002;
  double kp = 4.0;           // N·m/rad
  double kv = 0.08;          // N·m·s/rad
  double max_torque = 0.95;  // N·m, the LEAP servos' effort limit
  double joint_damping = 0.02, joint_armature = 0.002;
  // The hand's contacts use the task's contact_friction (object.friction: synthesis's mu too);
  // these two are the object's and the table's own, which meet in object-table contacts (MuJoCo
  // takes the larger of a pair's coefficients).
  double object_friction = 0.8, table_friction = 0.8;
  double torsional_friction = 0.02;
  // MuJoCo's ratio of frictional to normal constraint impedance (elliptic cones). At its default
  // of 1 a held object creeps down through the fingertips under a sustained load (spray_plant's
  // bottle slid 16 mm in the best candidate's grasp during the carry); force closure assumes
  // Coulomb friction, which sticks. 10 is the value of MuJoCo Menagerie's LEAP hand ("impratio=10
  // and cone=elliptic for better noslip", google-deepmind/mujoco_menagerie leap_hand/README.md).
  double impratio = 10.0;
  double weld_time_constant_s = 0.01;  // how stiffly the palm follows its mocap target
  int nconmax = 400, njmax = 2000;
  int offscreen_width = 640, offscreen_height = 480;
};

struct TaskSpec : FunctionalTask {
  double object_mass_kg = 0.2;
  MechanismSpec mechanism;
  SceneOptions simulation;
};

// How far the actuation point p_act moves over the mechanism's whole travel (0 to its upper
// limit): the slide's travel, or the hinge's angle times p_act's distance from the hinge axis.
inline double mechanism_travel_at_actuation_point(const TaskSpec& t) {
  if (t.mechanism.slide) return t.mechanism.upper;
  const Vector3 r = t.actuation.p_act_object - t.mechanism.position;
  return t.mechanism.upper * t.mechanism.axis.normalized().cross(r).norm();
}

// The generalised force on the mechanism's joint per newton pressed at p_act along d_act: the
// moment arm (r x d_act) . axis for a hinge (m), d_act . axis for a slide. Positive when the press
// moves the joint the way it actuates.
inline double mechanism_gain_per_newton(const MechanismSpec& m, const Vector3& p_act,
                                        const Vector3& d_act) {
  const Vector3 axis = m.axis.normalized();
  return m.slide ? d_act.normalized().dot(axis)
                 : (p_act - m.position).cross(d_act.normalized()).dot(axis);
}

// The spring stiffness (joint units) at which pressing force_n at p_act along d_act holds the
// mechanism at `threshold` (the spring rests at 0): k = force_n * gain / threshold.
inline double mechanism_stiffness_for_force(const MechanismSpec& m, const Vector3& p_act,
                                            const Vector3& d_act, double threshold,
                                            double force_n) {
  const double gain = mechanism_gain_per_newton(m, p_act, d_act);
  if (!(gain > 1e-4))
    throw Error("the press at p_act along d_act " +
                std::string(m.slide ? "does not move the slide along its axis"
                                    : "has no moment about the hinge axis that opens it") +
                " (" + std::string(m.slide ? "d_act . axis" : "moment arm") + " " +
                codex::detail::format_value(gain) + (m.slide ? "" : " m") +
                "): the force cannot set its spring");
  return force_n * gain / threshold;
}

// The force at p_act along d_act that holds the mechanism at `threshold` (the inverse of
// mechanism_stiffness_for_force): what a file giving the stiffness asks of a finger.
inline double mechanism_force_at_threshold(const TaskSpec& t) {
  const double gain =
      mechanism_gain_per_newton(t.mechanism, t.actuation.p_act_object, t.actuation.d_act_object);
  return gain > 0 ? t.mechanism.stiffness * t.reward.actuation_threshold / gain
                  : std::numeric_limits<double>::infinity();
}

// How much more than the mechanism's force at its threshold the press commands: the randomised
// spring is up to 20 % stiffer (DomainRandomisation), and the mechanism's damping and the
// finger's own friction take some of the force.
inline constexpr double kPressForceMargin = 1.5;
// The smallest actuation threshold, as a fraction of the mechanism's upper travel (the shipped
// tasks use 0.3-0.67).
inline constexpr double kMinThresholdFraction = 0.1;

// Parses a task from JSON text; `source` names it in error messages.
inline TaskSpec parse_task(const std::string& json_text, const std::string& source) {
  const nlohmann::json root = io::parse_task_json(json_text, source);
  const io::TaskFileReader r(source);
  TaskSpec t;
  t.source = source;
  io::read_functional_task(root, r, t);
  const auto& object = r.at(root, "", "object");
  t.object_mass_kg = r.positive(object, "object", "mass_kg");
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
  const bool by_stiffness = r.has(mech, "stiffness");
  if (by_stiffness == t.actuation_force_n.has_value())
    r.fail(by_stiffness ? "object.mechanism.stiffness" : "actuation.force_n",
           by_stiffness ? "is given with actuation.force_n: give one (the force needed at p_act, "
                          "or the spring in joint units)"
                        : "is missing: give the force at p_act that takes the mechanism to its "
                          "threshold (actuation.force_n, N), or object.mechanism.stiffness");
  if (by_stiffness) t.mechanism.stiffness = r.positive(mech, m, "stiffness");
  t.mechanism.damping = r.non_negative(mech, m, "damping", 0.0);
  t.mechanism.mass_kg = r.positive(mech, m, "mass_kg");

  if (t.reward.actuation_threshold >= t.mechanism.upper)
    r.fail("actuation.threshold", "must be below the mechanism's upper travel " +
                                      codex::detail::format_value(t.mechanism.upper));
  // A threshold far inside the travel counts a touch (or the solver's contact give) as a press.
  if (t.reward.actuation_threshold < kMinThresholdFraction * t.mechanism.upper)
    r.fail("actuation.threshold", "must be at least " +
                                      std::to_string(std::lround(100 * kMinThresholdFraction)) +
                                      " % of the mechanism's upper travel " +
                                      codex::detail::format_value(t.mechanism.upper, 4) + " (got " +
                                      codex::detail::format_value(t.reward.actuation_threshold, 4) +
                                      "): a smaller one counts a touch as a press");
  if (!by_stiffness) {
    try {
      t.mechanism.stiffness = mechanism_stiffness_for_force(
          t.mechanism, t.actuation.p_act_object, t.actuation.d_act_object,
          t.reward.actuation_threshold, *t.actuation_force_n);
    } catch (const Error& e) {
      r.fail("actuation.force_n", std::string("cannot be met: ") + e.what());
    }
  }
  // The press goes as far as the mechanism travels at p_act (a file's press_depth_m decides).
  if (!r.has(r.at(root, "", "actuation"), "press_depth_m"))
    t.geometry.press_depth_m = press_depth_for_travel(mechanism_travel_at_actuation_point(t));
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
    if (r.has(j, "fingertip_friction"))
      r.fail("simulation.fingertip_friction",
             "is no longer read: the hand's friction is object.friction, which synthesis's force "
             "closure uses too (one coefficient for both)");
    optional_positive("object_friction", o.object_friction);
    optional_positive("table_friction", o.table_friction);
    optional_positive("torsional_friction", o.torsional_friction);
    optional_positive("impratio", o.impratio);
    optional_positive("weld_time_constant_s", o.weld_time_constant_s);
    if (o.weld_time_constant_s < 2 * o.timestep_s)
      r.fail("simulation.weld_time_constant_s", "must be at least twice simulation.timestep_s");
  }
  // The press commands the force the mechanism needs, with a margin for the randomised spring and
  // the mechanism's damping, through the servos' stiffness (PrimitiveGeometry::press_force_n).
  // (None when no press along d_act moves the mechanism: its force is then not defined.)
  const double needed = mechanism_force_at_threshold(t);
  t.geometry.press_force_n = std::isfinite(needed) ? kPressForceMargin * needed : 0.0;
  t.geometry.servo_stiffness_nm_per_rad = t.simulation.kp;
  return t;
}

inline TaskSpec load_task(const std::filesystem::path& path) {
  return parse_task(io::read_text_file(path, "task file"), path.string());
}

// A task given by name or path: a path when it names a file (or ends in .json); otherwise
// tasks_dir/NAME.json. A folder of that name (say, an earlier run's output) never shadows the task.
inline std::filesystem::path resolve_task(const std::string& name,
                                          const std::filesystem::path& tasks_dir) {
  const std::filesystem::path direct(name);
  if (direct.extension() == ".json" || std::filesystem::is_regular_file(direct)) return direct;
  const auto in_dir = tasks_dir / (name + ".json");
  if (!std::filesystem::exists(in_dir))
    throw Error("no task '" + name + "': looked for '" + in_dir.string() +
                "' (give a task file, or another tasks folder)");
  return in_dir;
}

// Every task file (*.json) of a folder, sorted by name; refused when there is none.
inline std::vector<std::filesystem::path> task_files_in(const std::filesystem::path& tasks_dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(tasks_dir, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error("no task files in '" + tasks_dir.string() + "'");
  return files;
}

}  // namespace codex::mujoco
