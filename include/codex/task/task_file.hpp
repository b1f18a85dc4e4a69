// Task files: a functional-manipulation task as JSON, read into BasicFunctionalTask<Hand> with
// every value checked (an error names the file and the field). A simulator adapter reads its own
// fields from the same JSON with the same TaskFileReader (see examples/mujoco/task_spec.hpp).
// Needs nlohmann-json (the codex::io target).
//
// Fields (units: metres, kilograms, degrees where the name says _deg; "rpy_deg" is the URDF
// convention R = Rz(yaw) Ry(pitch) Rx(roll)):
//   name, description                                 strings; the name is one word (a folder name)
//   object.parts[]                                    {shape, size, pos, rpy_deg?, rgba?}
//       shape box (size = half extents x, y, z) | cylinder (radius, half height, along z)
//             sphere (radius) | capsule (radius, half length of the axis, along z)
//             mesh: {shape: "mesh", file, scale?, up_axis? ("z" or "y"), pos, rpy_deg?, rgba?}
//             instead of size: a mesh file (any format assimp reads; the path relative to the
//             task file) whose coordinates times scale (default 1) are the part in its frame; it
//             is repaired and signed as MeshObject does. Needs codex::assimp. Object parts only:
//             a target's parts are primitives.
//   object.mechanism.parts[]                          the moving part's shapes, at rest
//   object.friction (optional)                        hand-tool Coulomb friction, default 0.5: the
//              mu of synthesis's force closure and of the simulator's hand contacts
//   actuation: p_act, d_act (inward normal, the pressing direction), threshold (travel that counts
//              as actuated, in the mechanism joint's unit); optional force_n (the force along d_act
//              at p_act that takes the mechanism to its threshold, N: a simulator derives the
//              mechanism's spring from it, and the reward's force term pays in full at it);
//              optional fingers ["index", ...]
//              (the hand's finger names; default every finger: the pipeline tries each and keeps
//              what works, so a file needs it only to rule a finger out), press_depth_m (how far past
//              p_act along d_act the acting fingertip presses; default 0.012, or in the MuJoCo
//              adapter the mechanism's whole travel at p_act where longer),
//              press_start_fraction (when in the move the press begins, in [0, 1], default 1:
//              after the move, during the hold at T*), press_hold_s (that hold, s, default 0.5) and
//              exclude_from_force_closure (true: grasps must hold without the acting finger;
//              false: with it; default: the pipeline tries both, see force_closure_options)
//   function:  p_fnc, d_fnc                           where and which way the function acts
//   target:    name, p_tgt (world), parts[] (world frame, static scenery)
//   start:     pos (object origin, world), yaw_deg, position_noise_m, yaw_noise_deg (Gaussian
//              standard deviations), optional region_m [x, y] (a rectangle of the table, full
//              sides along world x and y, centred on pos, that start positions are drawn from
//              uniformly) and yaw_range_deg (start yaws drawn uniformly within +- it); the two
//              parts add up (StartPoseDistribution)
//   success:   goal_position_tolerance_m, goal_angle_tolerance_deg (the allowances of the success
//              criteria: the aim's angle, and the standoff range widened by the position
//              tolerance; also the "reached T*" check); optional max_tilt_deg (the object must be
//              upright within it when its function acts; default: not asked)
//   randomisation (optional): object_mass, friction, mechanism_stiffness, servo_gains: each
//              episode's physics factor is drawn uniformly within +- that fraction of nominal
//              (DomainRandomisation; default 0.2 each, 0 turns one off)
//   goal_search (optional): standoff_min_m, standoff_max_m, min_height_m
//   reward (optional): w_stability, w_lifting, w_alignment, w_force (the shaped terms' weights),
//              alignment_scale_m (how far from p_act the alignment term still pays),
//              required_force_n (the force along d_act that earns the whole force term)
// The object must rest on the table (z = 0) at its start pose.
//
// A simulator's fields (task_file_keys() lists them with the rest; the MuJoCo adapter reads them):
//   object.mass_kg; object.mechanism: joint, type, pos, axis, range, stiffness or actuation.force_n,
//   damping, mass_kg; simulation (optional): timestep_s, kp, kv, max_torque, object_friction,
//   table_friction, torsional_friction, impratio, weld_time_constant_s.
// Any other key is refused, with the nearest known one when one is close ("did you mean ...?"):
// a misspelt optional field would otherwise be silently left at its default.
#pragma once

#include <codex/task/functional_task.hpp>
#if defined(CODEX_HAS_ASSIMP)
#include <codex/geometry/mesh_loading.hpp>
#endif

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace codex::io {

// A fingerprint of a task file's content: FNV-1a (64 bit) of its JSON in canonical form (parsed and
// re-serialised, so whitespace and key order do not matter; any change of a value does). It
// detects a run folder made for another version of a task; it is not a cryptographic hash.
inline std::string task_fingerprint(const nlohmann::json& task) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : task.dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

// Reads typed, checked values out of a task file's JSON; every error names the file and the field.
class TaskFileReader {
 public:
  // Relative mesh paths are taken from the source's folder.
  explicit TaskFileReader(std::string source)
      : source_(std::move(source)), folder_(std::filesystem::path(source_).parent_path()) {}
  const std::string& source() const { return source_; }
  // The mesh files the parts read so far, in order (their bytes enter the task's fingerprint).
  const std::vector<std::filesystem::path>& mesh_files() const { return mesh_files_; }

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

  ShapePart part(const nlohmann::json& j, const std::string& field, bool allow_mesh = true) const {
    ShapePart p;
    const std::string shape = text(j, field, "shape");
    if (shape == "mesh") {
      if (!allow_mesh) fail(field + ".shape", "must be a primitive here (a mesh is for objects)");
      mesh_part(j, field, p);
    }
    const auto size = shape == "mesh" ? std::vector<double>{1.0}
                                      : numbers(at(j, field, "size"), field + ".size", 1, 3);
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
    } else if (shape != "mesh") {
      fail(field + ".shape",
           "must be box, cylinder, sphere, capsule or mesh (got '" + shape + "')");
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
                               bool allow_empty, bool allow_mesh = true) const {
    const std::string field = path + ".parts";
    const auto& j = at(parent, path, "parts");
    if (!j.is_array()) fail(field, "must be an array of parts");
    if (j.empty() && !allow_empty) fail(field, "must hold at least one part");
    std::vector<ShapePart> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(part(j[i], field + "[" + std::to_string(i) + "]", allow_mesh));
    return out;
  }

 private:
  void mesh_part(const nlohmann::json& j, const std::string& field, ShapePart& p) const {
    p.kind = ShapeKind::kMesh;
    p.size = Vector3::Zero();
    const std::string file = text(j, field, "file");
    const std::filesystem::path path =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : folder_ / file;
#if defined(CODEX_HAS_ASSIMP)
    MeshLoadOptions load;
    load.scale = has(j, "scale") ? positive(j, field, "scale") : 1.0;
    if (has(j, "up_axis")) {
      const std::string up = text(j, field, "up_axis");
      if (up != "z" && up != "y") fail(field + ".up_axis", "must be \"z\" or \"y\"");
      load.up_axis = up == "y" ? MeshLoadOptions::UpAxis::kY : MeshLoadOptions::UpAxis::kZ;
    }
    load.repair = false;  // MeshObject repairs
    try {
      p.mesh = std::make_shared<const MeshObject>(load_mesh_file(path, load).mesh, path.string());
    } catch (const Error& e) {
      fail(field + ".file", std::string("cannot be used: ") + e.what());
    }
    p.mesh_source = path.string();
    mesh_files_.push_back(path);
#else
    (void)path;
    fail(field + ".shape",
         "is a mesh, and this program was built without assimp to read it (install "
         "libassimp-dev and link codex::assimp)");
#endif
  }

  std::string source_;
  std::filesystem::path folder_;
  mutable std::vector<std::filesystem::path> mesh_files_;
};


// The keys a task file's objects may hold, by the object's path ("" the root, "object.parts[]"
// every element of that array): the fields above, the library's and a simulator's.
inline const std::map<std::string, std::set<std::string>>& task_file_keys() {
  static const std::set<std::string> part = {"shape", "size", "pos",  "rpy_deg",
                                             "rgba",  "file", "scale", "up_axis"};
  static const std::map<std::string, std::set<std::string>> keys = {
      {"",
       {"name", "description", "object", "actuation", "function", "target", "start", "success",
        "randomisation", "goal_search", "reward", "simulation"}},
      {"object", {"parts", "mechanism", "friction", "mass_kg"}},
      {"object.parts[]", part},
      {"object.mechanism",
       {"parts", "joint", "type", "pos", "axis", "range", "stiffness", "damping", "mass_kg"}},
      {"object.mechanism.parts[]", part},
      {"actuation",
       {"p_act", "d_act", "threshold", "force_n", "fingers", "exclude_from_force_closure",
        "press_depth_m", "press_start_fraction", "press_hold_s"}},
      {"function", {"p_fnc", "d_fnc"}},
      {"target", {"name", "p_tgt", "parts"}},
      {"target.parts[]", part},
      {"start",
       {"pos", "yaw_deg", "position_noise_m", "yaw_noise_deg", "region_m", "yaw_range_deg"}},
      {"success", {"goal_position_tolerance_m", "goal_angle_tolerance_deg", "max_tilt_deg"}},
      {"randomisation", {"object_mass", "friction", "mechanism_stiffness", "servo_gains"}},
      {"goal_search", {"standoff_min_m", "standoff_max_m", "min_height_m"}},
      {"reward",
       {"w_stability", "w_lifting", "w_alignment", "w_force", "alignment_scale_m",
        "required_force_n"}},
      // fingertip_friction is known so that the adapter can say why it is no longer read.
      {"simulation",
       {"timestep_s", "kp", "kv", "max_torque", "object_friction", "table_friction",
        "torsional_friction", "impratio", "weld_time_constant_s", "fingertip_friction"}}};
  return keys;
}

// The known key nearest `key`: one that is `key` with a unit suffix added or dropped ("yaw_range"
// for yaw_range_deg), else the nearest by edit distance (insertions, deletions, substitutions,
// and two neighbours swapped) when within a third of the key's length (at least 2); else empty.
inline std::string nearest_key(const std::string& key, const std::set<std::string>& known) {
  for (const std::string& k : known)
    if (k.starts_with(key + "_") || key.starts_with(k + "_")) return k;
  const auto distance = [](const std::string& a, const std::string& b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i)
      for (std::size_t j = 1; j <= m; ++j) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                            d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[n][m];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const std::string& k : known)
    if (const std::size_t dk = distance(key, k); dk < best_d) best = k, best_d = dk;
  return best;
}

// Refuses a key task_file_keys() does not list for its object, naming the field and the nearest
// known key, or the object's keys when none is near. Arrays of parts are checked element-wise;
// a value of the wrong type is the typed readers' to refuse.
inline void refuse_unknown_keys(const nlohmann::json& root, const TaskFileReader& r) {
  const auto& keys = task_file_keys();
  const auto check = [&](const auto& self, const nlohmann::json& j, const std::string& path,
                         const std::string& field) -> void {
    if (!j.is_object()) return;
    const auto known = keys.find(path);
    if (known == keys.end()) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string name = field.empty() ? it.key() : field + "." + it.key();
      if (!known->second.contains(it.key())) {
        const std::string near = nearest_key(it.key(), known->second);
        std::string listed;
        for (const std::string& k : known->second) listed += (listed.empty() ? "" : ", ") + k;
        const std::string where = path.empty() ? std::string("a task file") : "'" + path + "'";
        r.fail(name, "is not a field of " + where +
                         (near.empty() ? " (its fields: " + listed + ")"
                                       : " (did you mean '" + near + "'?)"));
      }
      const std::string child = path.empty() ? it.key() : path + "." + it.key();
      if (it->is_array()) {
        for (std::size_t i = 0; i < it->size(); ++i)
          self(self, (*it)[i], child + "[]", name + "[" + std::to_string(i) + "]");
      } else {
        self(self, *it, child, name);
      }
    }
  };
  check(check, root, "", "");
}

// The parsed JSON of a task file; `source` names it in error messages.
inline nlohmann::json parse_task_json(const std::string& json_text, const std::string& source) {
  try {
    return nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("task file '" + source + "' is not valid JSON: " + e.what());
  }
}

inline std::string read_text_file(const std::filesystem::path& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open " + what + " '" + path.string() + "'");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Reads the simulator-agnostic part of a task file into `t` (the fields listed above).
template <HandModel Hand>
void read_functional_task(const nlohmann::json& root, const TaskFileReader& r,
                          BasicFunctionalTask<Hand>& t) {
  // First, so that a misspelt field is named as such rather than as a missing one.
  refuse_unknown_keys(root, r);
  t.fingerprint = task_fingerprint(root);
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
  t.body_parts = r.parts(object, "object", false);
  const auto& mech = r.at(object, "object", "mechanism");
  t.mechanism_parts = r.parts(mech, "object.mechanism", false);
  if (r.has(object, "friction")) t.contact_friction = r.positive(object, "object", "friction");

  const auto& act = r.at(root, "", "actuation");
  t.actuation.p_act_object = r.vector3(act, "actuation", "p_act");
  t.actuation.d_act_object = r.unit3(act, "actuation", "d_act");
  t.reward.actuation_threshold = r.positive(act, "actuation", "threshold");
  if (r.has(act, "force_n")) {
    t.actuation_force_n = r.positive(act, "actuation", "force_n");
    // The force term pays in full at the force the mechanism needs (a reward.required_force_n
    // below still decides).
    t.reward.required_force_n = *t.actuation_force_n;
  }
  if (r.has(act, "fingers")) {
    const auto& f = act["fingers"];
    if (!f.is_array() || f.empty()) r.fail("actuation.fingers", "must be a non-empty array");
    t.actuation.allowed_fingers.clear();
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string field = "actuation.fingers[" + std::to_string(i) + "]";
      if (!f[i].is_string()) r.fail(field, "must be a string");
      const std::string name = f[i].template get<std::string>();
      const auto finger = Hand::finger_from_name(name);
      if (!finger) {
        std::string names;
        for (int k = 0; k < Hand::kNumFingers; ++k)
          names += std::string(k == 0 ? "" : k + 1 == Hand::kNumFingers ? " or " : ", ") +
                   std::string(Hand::finger_name(finger_at<Hand>(k)));
        r.fail(field, "must be " + names + " (got '" + name + "')");
      }
      t.actuation.allowed_fingers.push_back(*finger);
    }
  }
  if (r.has(act, "exclude_from_force_closure")) {
    t.actuation.exclude_from_force_closure =
        r.boolean(act, "actuation", "exclude_from_force_closure", false);
    t.force_closure_options = {t.actuation.exclude_from_force_closure};
  }
  if (r.has(act, "press_depth_m"))
    t.geometry.press_depth_m = r.positive(act, "actuation", "press_depth_m");
  t.timing.press_start_fraction =
      r.non_negative(act, "actuation", "press_start_fraction", t.timing.press_start_fraction);
  if (t.timing.press_start_fraction > 1.0)
    r.fail("actuation.press_start_fraction",
           "must be at most 1 (got " + codex::detail::format_value(t.timing.press_start_fraction) +
               ")");
  t.timing.press_hold_s =
      r.non_negative(act, "actuation", "press_hold_s", t.timing.press_hold_s);
  if (t.timing.press_hold_s == 0.0 && t.timing.press_start_fraction == 1.0)
    r.fail("actuation.press_hold_s",
           "is 0 with press_start_fraction 1, which leaves no time to press: give a hold or "
           "start the press within the move");

  const auto& fn = r.at(root, "", "function");
  t.function.p_fnc_object = r.vector3(fn, "function", "p_fnc");
  t.function.d_fnc_object = r.unit3(fn, "function", "d_fnc");

  const auto& target = r.at(root, "", "target");
  t.target_name = r.text(target, "target", "name");
  t.p_tgt_world = r.vector3(target, "target", "p_tgt");
  t.target_parts = r.parts(target, "target", true, false);

  const auto& start = r.at(root, "", "start");
  const double yaw = r.number(start, "start", "yaw_deg") * std::numbers::pi / 180.0;
  t.T_world_object_start =
      make_pose<double>(Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix(),
                        r.vector3(start, "start", "pos"));
  t.start_position_noise_m = r.non_negative(start, "start", "position_noise_m", 0.01);
  t.start_yaw_noise_rad =
      r.non_negative(start, "start", "yaw_noise_deg", 0.0) * std::numbers::pi / 180.0;
  if (r.has(start, "region_m")) {
    const auto region = r.numbers(r.at(start, "start", "region_m"), "start.region_m", 2, 2);
    if (!(region[0] >= 0 && region[1] >= 0))
      r.fail("start.region_m", "must be two sides >= 0 (m), along world x and y");
    t.start_region_m = Eigen::Vector2d(region[0], region[1]);
  }
  t.start_yaw_range_rad =
      r.non_negative(start, "start", "yaw_range_deg", 0.0) * std::numbers::pi / 180.0;
  if (t.start_yaw_range_rad > std::numbers::pi)
    r.fail("start.yaw_range_deg", "must be at most 180 (a half turn either way covers every yaw)");

  const auto& success = r.at(root, "", "success");
  t.reward.goal_position_tolerance_m = r.positive(success, "success", "goal_position_tolerance_m");
  t.reward.goal_angle_tolerance_rad =
      r.positive(success, "success", "goal_angle_tolerance_deg") * std::numbers::pi / 180.0;
  if (r.has(success, "max_tilt_deg"))
    t.function_max_tilt_rad =
        r.positive(success, "success", "max_tilt_deg") * std::numbers::pi / 180.0;

  if (r.has(root, "randomisation")) {
    const auto& j = root["randomisation"];
    if (!j.is_object()) r.fail("randomisation", "must be an object");
    DomainRandomisation& d = t.randomisation;
    for (auto [key, value] : {std::pair<const char*, double*>{"object_mass", &d.object_mass},
                              {"friction", &d.friction},
                              {"mechanism_stiffness", &d.mechanism_stiffness},
                              {"servo_gains", &d.servo_gains}}) {
      *value = r.non_negative(j, "randomisation", key, *value);
      if (!(*value < 1))
        r.fail(std::string("randomisation.") + key,
               "must be a fraction below 1 (0.2: +-20 % of nominal)");
    }
  }
  if (r.has(root, "goal_search")) {
    const auto& g = root["goal_search"];
    GeometricScorerParams& s = t.goal_search;
    s.standoff_min_m = r.non_negative(g, "goal_search", "standoff_min_m", s.standoff_min_m);
    s.standoff_max_m = r.positive(g, "goal_search", "standoff_max_m");
    if (s.standoff_max_m < s.standoff_min_m)
      r.fail("goal_search.standoff_max_m", "must be >= standoff_min_m");
    s.min_height_m = r.non_negative(g, "goal_search", "min_height_m", s.min_height_m);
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
  // The object must rest on the table: its lowest point at the start pose is at z = 0 (within 2
  // mm).
  double lowest = 1e9;
  for (const auto& p : part_corners(t.all_object_parts()))
    lowest = std::min(lowest, (t.T_world_object_start * p).z());
  if (std::abs(lowest) > 2e-3)
    r.fail("start.pos",
           "puts the object's lowest point at z = " + codex::detail::format_value(lowest) +
               " m; it must rest on the table (z = 0)");
  // A mesh file is part of the task: its bytes enter the fingerprint, so that a run made with
  // another version of the mesh is told apart.
  if (!r.mesh_files().empty()) {
    nlohmann::json with_meshes = {{"task", root}, {"meshes", nlohmann::json::array()}};
    for (const auto& f : r.mesh_files())
      with_meshes["meshes"].push_back(task_fingerprint(read_text_file(f, "mesh file")));
    t.fingerprint = task_fingerprint(with_meshes);
  }
}

// A task from JSON text (`source` names it in errors), or from a file.
template <HandModel Hand = LeapHand>
BasicFunctionalTask<Hand> parse_functional_task(const std::string& json_text,
                                                const std::string& source) {
  BasicFunctionalTask<Hand> t;
  t.source = source;
  read_functional_task(parse_task_json(json_text, source), TaskFileReader(source), t);
  return t;
}
template <HandModel Hand = LeapHand>
BasicFunctionalTask<Hand> load_functional_task(const std::filesystem::path& path) {
  return parse_functional_task<Hand>(read_text_file(path, "task file"), path.string());
}

}  // namespace codex::io
