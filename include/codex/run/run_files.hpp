// The run files codex's programs write into a task's run folder and read back: goal.json (the goal
// pose T*), candidates.json (the grasp candidates), policy.json (the trained policy: its network,
// its action per candidate from the nominal start, and its chosen grasp) and training.json (the
// training record). One validated reader per file, shared by every program, so that nothing read
// back reaches a simulator or a robot unchecked:
//   - sizes are checked against the hand model (joints) and the primitive's action layout;
//   - every number must be finite, every joint angle within the hand's limits, every quaternion a
//     unit quaternion (to 1e-6, as written), every finger a finger the hand has;
//   - every error is a codex::Error naming the file and the field ("candidates[1].q_motor_order");
//   - each file records which task it was made for (name and content fingerprint), and
//     check_run_provenance() refuses a file made for another task or another version of it.
//
// Needs nlohmann/json (Debian nlohmann-json3-dev); CMake users link codex::io.
//
// Pose format: {"position": [x, y, z], "quaternion_wxyz": [w, x, y, z]}.
// Candidate format (codex-demo and codex-synthesize write it):
//   {"T_object_palm": pose, "q_motor_order": [16 angles], "actuation_finger": "index"|...|"none",
//    optional "holds_without_actuation_finger": true|false (the grasp was synthesised to hold
//    without the acting finger; default false), optional extra fields (l_star, l_bar, contacts,
//    ...) that readers ignore}
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>
#include <codex/kinematics/hand_list.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/primitive/action.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/rl/policy_snapshot.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace codex::run {

using Json = nlohmann::json;

// ---- Task provenance ----

// Which task a run file was made for, and by which run: every file one run writes carries the
// same run id (new_run_id(), kept by --resume), so that a folder holding the files of two runs
// (goal and candidates of one seed, the policy of another) is refused (check_one_run) instead of
// executed as a mixture. The run id and the seed are empty in files from before they were recorded.
struct RunProvenance {
  RunProvenance() = default;
  RunProvenance(std::string name, std::string fingerprint, std::string id = {},
                std::optional<std::uint64_t> run_seed = std::nullopt)
      : task_name(std::move(name)),
        task_fingerprint(std::move(fingerprint)),
        run_id(std::move(id)),
        seed(run_seed) {}
  std::string task_name;
  std::string task_fingerprint;  // task_fingerprint() of the task file
  std::string run_id;            // 16 hexadecimal digits; empty: not recorded
  std::optional<std::uint64_t> seed;
};

inline Json provenance_json(const RunProvenance& p) {
  Json j = {{"name", p.task_name}, {"fingerprint", p.task_fingerprint}};
  if (!p.run_id.empty()) j["run_id"] = p.run_id;
  if (p.seed) j["seed"] = *p.seed;
  return j;
}

// A fresh run's id: 64 random bits (std::random_device) as 16 hexadecimal digits.
inline std::string new_run_id() {
  std::random_device device;
  const std::uint64_t bits = (std::uint64_t{device()} << 32) ^ std::uint64_t{device()};
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(bits));
  return text;
}

// ---- Reading with errors that name the file and the field ----

class RunFileReader {
 public:
  // Reads and parses `path`; throws Error naming it when it cannot be read or is not JSON.
  explicit RunFileReader(std::filesystem::path path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error("cannot read '" + path_.string() + "'");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    try {
      root_ = Json::parse(bytes.str());
    } catch (const Json::exception& e) {
      throw Error("'" + path_.string() + "' is not valid JSON: " + e.what());
    }
  }
  // Parses bytes already read (for tests); `name` stands in for the file name in errors.
  RunFileReader(std::filesystem::path name, const std::string& bytes) : path_(std::move(name)) {
    try {
      root_ = Json::parse(bytes);
    } catch (const Json::exception& e) {
      throw Error("'" + path_.string() + "' is not valid JSON: " + e.what());
    }
  }

  const Json& root() const { return root_; }
  const std::filesystem::path& path() const { return path_; }

  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw Error("'" + path_.string() + "': " +
                (field.empty() ? std::string("the file") : "field '" + field + "'") + " " + why);
  }

  const Json& member(const Json& parent, const std::string& parent_field,
                     const std::string& key) const {
    if (!parent.is_object())
      fail(parent_field, "must be a JSON object (it is " + type_name(parent) + ")");
    const auto it = parent.find(key);
    if (it == parent.end()) fail(join(parent_field, key), "is missing");
    return *it;
  }
  bool has(const Json& parent, const std::string& key) const {
    return parent.is_object() && parent.contains(key);
  }

  double number(const Json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "must be a number (it is " + type_name(v) + ")");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "must be finite");
    return x;
  }
  long long integer(const Json& v, const std::string& field, long long lo, long long hi) const {
    if (!v.is_number_integer())
      fail(field, "must be an integer (it is " +
                      (v.is_number() ? "a non-integer number "
                                       "(" +
                                           v.dump() + ")"
                                     : type_name(v)) +
                      ")");
    long long x = 0;
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) fail(field, out_of(lo, hi, v.dump()));
      x = static_cast<long long>(u);
    } else {
      x = v.get<long long>();
    }
    if (x < lo || x > hi) fail(field, out_of(lo, hi, v.dump()));
    return x;
  }
  bool boolean(const Json& v, const std::string& field) const {
    if (!v.is_boolean()) fail(field, "must be true or false (it is " + type_name(v) + ")");
    return v.get<bool>();
  }
  std::string string(const Json& v, const std::string& field) const {
    if (!v.is_string()) fail(field, "must be a string (it is " + type_name(v) + ")");
    return v.get<std::string>();
  }
  // An array of exactly `size` finite numbers.
  Eigen::VectorXd vector(const Json& v, const std::string& field, Eigen::Index size) const {
    if (!v.is_array()) fail(field, "must be an array of " + std::to_string(size) + " numbers");
    if (static_cast<Eigen::Index>(v.size()) != size)
      fail(field, "must have " + std::to_string(size) + " values (it has " +
                      std::to_string(v.size()) + ")");
    Eigen::VectorXd out(size);
    for (Eigen::Index i = 0; i < size; ++i)
      out(i) = number(v[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    return out;
  }
  // {"position": [3], "quaternion_wxyz": [4]} with a unit quaternion (to 1e-6).
  Pose pose(const Json& v, const std::string& field) const {
    const Eigen::VectorXd p = vector(member(v, field, "position"), field + ".position", 3);
    const Eigen::VectorXd q =
        vector(member(v, field, "quaternion_wxyz"), field + ".quaternion_wxyz", 4);
    if (std::abs(q.norm() - 1.0) > 1e-6)
      fail(field + ".quaternion_wxyz",
           "must be a unit quaternion (its norm is " + detail::format_value(q.norm()) + ")");
    const Eigen::Quaterniond quat = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
    return make_pose<double>(quat.toRotationMatrix(), Vector3(p(0), p(1), p(2)));
  }
  // A finger of Hand by its name (Hand::finger_name), or "none" (allowed only when `allow_none`).
  template <typename Hand>
  std::optional<typename Hand::Finger> finger(const Json& v, const std::string& field,
                                              bool allow_none) const {
    const std::string name = string(v, field);
    if (allow_none && name == "none") return std::nullopt;
    const auto f = Hand::finger_from_name(name);
    if (!f)
      fail(field, "names no finger of the " + std::string(Hand::kName) + " hand: '" + name +
                      "' (" + finger_names<Hand>() + (allow_none ? ", or none)" : ")"));
    return f;
  }
  RunProvenance provenance() const {
    const Json& t = member(root_, "", "task");
    RunProvenance p{string(member(t, "task", "name"), "task.name"),
                    string(member(t, "task", "fingerprint"), "task.fingerprint")};
    if (has(t, "run_id")) {
      p.run_id = string(t["run_id"], "task.run_id");
      const bool hex =
          p.run_id.size() == 16 && std::all_of(p.run_id.begin(), p.run_id.end(), [](char c) {
            return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
          });
      if (!hex) fail("task.run_id", "must be 16 hexadecimal digits (it is '" + p.run_id + "')");
    }
    if (has(t, "seed"))
      p.seed = static_cast<std::uint64_t>(
          integer(t["seed"], "task.seed", 0, std::numeric_limits<long long>::max()));
    return p;
  }

 private:
  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }
  static std::string type_name(const Json& v) {
    if (v.is_null()) return "null";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    if (v.is_array()) return "an array";
    return "an object";
  }
  static std::string out_of(long long lo, long long hi, const std::string& got) {
    return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (it is " + got +
           ")";
  }

  std::filesystem::path path_;
  Json root_;
};

// Refuses a run file made for another task, or for another version of this task's file.
inline void check_run_provenance(const RunFileReader& file, const RunProvenance& expected) {
  if (!file.has(file.root(), "task"))
    file.fail("task", "is missing: the file records no task, so it cannot be checked against '" +
                          expected.task_name +
                          "' (it predates task fingerprints; make the run again "
                          "for this task)");
  const RunProvenance got = file.provenance();
  if (got.task_name != expected.task_name)
    file.fail("task.name", "is '" + got.task_name +
                               "': this run folder was made for another task "
                               "than '" +
                               expected.task_name + "'");
  if (got.task_fingerprint != expected.task_fingerprint)
    file.fail("task.fingerprint",
              "is " + got.task_fingerprint + " but task '" + expected.task_name + "' is now " +
                  expected.task_fingerprint +
                  ": the task file changed after this run was made; make the run again with this "
                  "task file");
}

// A run file given from elsewhere (a goal or candidates file): one that records a task must record
// this one (check_run_provenance); one that records none (codex-synthesize's) passes.
inline void check_recorded_task(const RunFileReader& file, const RunProvenance& expected) {
  if (file.has(file.root(), "task")) check_run_provenance(file, expected);
}

// Refuses a folder whose files were written by different runs: every two of `files` that record
// a run id must record the same one (files from before run ids were recorded pass).
inline void check_one_run(const std::vector<const RunFileReader*>& files) {
  const RunFileReader* first = nullptr;
  RunProvenance first_p;
  for (const RunFileReader* f : files) {
    if (!f->has(f->root(), "task")) continue;
    const RunProvenance p = f->provenance();
    if (p.run_id.empty()) continue;
    if (!first) {
      first = f, first_p = p;
      continue;
    }
    if (p.run_id == first_p.run_id) continue;
    const auto seed = [](const RunProvenance& q) {
      return q.seed ? " (seed " + std::to_string(*q.seed) + ")" : std::string();
    };
    throw Error("'" + first->path().string() + "' was written by run " + first_p.run_id +
                seed(first_p) + " and '" + f->path().string() + "' by run " + p.run_id + seed(p) +
                ": the folder mixes the files of two runs; make the run again into an empty "
                "folder (or with --overwrite)");
  }
}

// ---- Writing ----

// A JSON run file, written atomically (pretty-printed, one trailing newline).
inline void write_json_file(const std::filesystem::path& path, const Json& j) {
  write_file_atomically(path, j.dump(2) + "\n");
}

inline Json pose_json(const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{"position", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

// The fields every program reads of a candidate; writers add their own (l_star, contacts, ...).
template <typename Hand>
Json candidate_json(const BasicPrimitiveCandidate<Hand>& c) {
  return {{"T_object_palm", pose_json(c.T_object_palm)},
          {"q_motor_order", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
          {"actuation_finger",
           c.actuation_finger ? std::string(Hand::finger_name(*c.actuation_finger)) : "none"},
          {"holds_without_actuation_finger", c.holds_without_actuation_finger}};
}

// ---- The files ----

struct GoalFile {
  Pose T_world_object_goal = Pose::Identity();
  std::optional<RunProvenance> provenance;  // absent in files from before provenance was recorded
};

inline GoalFile read_goal_file(const RunFileReader& f) {
  GoalFile out;
  out.T_world_object_goal =
      f.pose(f.member(f.root(), "", "T_world_object_goal"), "T_world_object_goal");
  if (f.has(f.root(), "task")) out.provenance = f.provenance();
  return out;
}
inline GoalFile read_goal_file(const std::filesystem::path& path) {
  return read_goal_file(RunFileReader(path));
}

// One candidate (at `field` in the file) checked against the hand: joint count, finite angles
// within the joint limits (to 1e-6 rad), a known actuation finger or "none".
template <typename Hand>
BasicPrimitiveCandidate<Hand> read_candidate(const RunFileReader& f, const Json& c,
                                             const std::string& field, const Hand& hand) {
  BasicPrimitiveCandidate<Hand> pc;
  pc.T_object_palm = f.pose(f.member(c, field, "T_object_palm"), field + ".T_object_palm");
  const int n = hand.tree().num_dofs();
  pc.q = f.vector(f.member(c, field, "q_motor_order"), field + ".q_motor_order", n);
  const Eigen::VectorXd& lo = hand.tree().lower_limits();
  const Eigen::VectorXd& hi = hand.tree().upper_limits();
  for (int j = 0; j < n; ++j)
    if (pc.q(j) < lo(j) - 1e-6 || pc.q(j) > hi(j) + 1e-6)
      f.fail(field + ".q_motor_order[" + std::to_string(j) + "]",
             "= " + detail::format_value(pc.q(j)) + " rad is outside the joint's limits [" +
                 detail::format_value(lo(j)) + ", " + detail::format_value(hi(j)) + "]");
  pc.actuation_finger =
      f.finger<Hand>(f.member(c, field, "actuation_finger"), field + ".actuation_finger", true);
  // Absent in files from before the pipeline chose the force-closure option (and in
  // codex-synthesize's without hold_without_actuation_finger): the acting finger is in the grasp.
  if (f.has(c, "holds_without_actuation_finger"))
    pc.holds_without_actuation_finger =
        f.boolean(c["holds_without_actuation_finger"], field + ".holds_without_actuation_finger");
  return pc;
}

template <typename Hand>
struct BasicCandidatesFile {
  std::vector<BasicPrimitiveCandidate<Hand>> candidates;  // at least one
  std::optional<RunProvenance> provenance;
};
using CandidatesFile = BasicCandidatesFile<LeapHand>;

// The candidates for `hand`: a file that names its hand (codex-synthesize's does) must name this
// one (Hand::kName).
template <typename Hand>
BasicCandidatesFile<Hand> read_candidates_file(const RunFileReader& f, const Hand& hand) {
  BasicCandidatesFile<Hand> out;
  if (f.has(f.root(), "hand") && f.string(f.root()["hand"], "hand") != Hand::kName)
    f.fail("hand", "is '" + f.root()["hand"].get<std::string>() +
                       "': these candidates are for another hand than this run's (" +
                       Hand::kName + ")");
  const Json& list = f.member(f.root(), "", "candidates");
  if (!list.is_array()) f.fail("candidates", "must be an array of candidates");
  if (list.empty()) f.fail("candidates", "is empty: the file holds no grasp candidate");
  for (std::size_t i = 0; i < list.size(); ++i)
    out.candidates.push_back(
        read_candidate(f, list[i], "candidates[" + std::to_string(i) + "]", hand));
  if (f.has(f.root(), "task")) out.provenance = f.provenance();
  return out;
}
template <typename Hand>
BasicCandidatesFile<Hand> read_candidates_file(const std::filesystem::path& path,
                                               const Hand& hand) {
  return read_candidates_file(RunFileReader(path), hand);
}

// A deterministic policy network (PolicySnapshot) as JSON:
//   {"sizes": [observations, hidden..., actions], "activation": "tanh"|"relu",
//    "parameters": [the actor's, Mlp layout], "normalizer": null | {"mean": [...], "var": [...],
//    "clip": c}}
// Parameters are written as doubles with every digit, so a float network reads back exactly.
template <typename Scalar>
Json policy_network_json(const PolicySnapshot<Scalar>& p) {
  std::vector<double> params(static_cast<std::size_t>(p.params().size()));
  for (Eigen::Index i = 0; i < p.params().size(); ++i)
    params[static_cast<std::size_t>(i)] = static_cast<double>(p.params()(i));
  Json normalizer = nullptr;
  if (p.normalizes())
    normalizer = {{"mean", std::vector<double>(p.mean().data(), p.mean().data() + p.mean().size())},
                  {"var", std::vector<double>(p.var().data(), p.var().data() + p.var().size())},
                  {"clip", p.clip()}};
  return {{"sizes", p.actor().sizes()},
          {"activation", p.actor().activation() == Activation::kTanh ? "tanh" : "relu"},
          {"parameters", params},
          {"normalizer", normalizer}};
}

// Reads a network written by policy_network_json; it must map `observations` inputs to `actions`
// outputs (the primitive's policy_observation_size and action layout).
template <typename Scalar = float>
PolicySnapshot<Scalar> read_policy_network(const RunFileReader& f, const Json& j,
                                           const std::string& field, int observations,
                                           int actions) {
  const Json& sizes_json = f.member(j, field, "sizes");
  if (!sizes_json.is_array() || sizes_json.size() < 2 || sizes_json.size() > 16)
    f.fail(field + ".sizes", "must be an array of 2 to 16 layer sizes");
  std::vector<int> sizes;
  for (std::size_t k = 0; k < sizes_json.size(); ++k)
    sizes.push_back(static_cast<int>(
        f.integer(sizes_json[k], field + ".sizes[" + std::to_string(k) + "]", 1, 1 << 16)));
  if (sizes.front() != observations || sizes.back() != actions)
    f.fail(field + ".sizes", "maps " + std::to_string(sizes.front()) + " observations to " +
                                 std::to_string(sizes.back()) +
                                 " actions; this program's policy "
                                 "has " +
                                 std::to_string(observations) + " and " + std::to_string(actions) +
                                 " (a run of another codex version?)");
  const std::string activation = f.string(f.member(j, field, "activation"), field + ".activation");
  if (activation != "tanh" && activation != "relu")
    f.fail(field + ".activation", "must be tanh or relu (it is '" + activation + "')");
  const Mlp<Scalar> shape(sizes, Activation::kTanh);
  const Eigen::VectorXd params =
      f.vector(f.member(j, field, "parameters"), field + ".parameters", shape.num_params());
  const Json& n = f.member(j, field, "normalizer");
  Eigen::VectorXd mean, var;
  double clip = 10.0;
  if (!n.is_null()) {
    mean = f.vector(f.member(n, field + ".normalizer", "mean"), field + ".normalizer.mean",
                    observations);
    var = f.vector(f.member(n, field + ".normalizer", "var"), field + ".normalizer.var",
                   observations);
    if ((var.array() < 0).any()) f.fail(field + ".normalizer.var", "must be >= 0");
    clip = f.number(f.member(n, field + ".normalizer", "clip"), field + ".normalizer.clip");
    if (!(clip > 0)) f.fail(field + ".normalizer.clip", "must be > 0");
  }
  return PolicySnapshot<Scalar>(sizes, activation == "tanh" ? Activation::kTanh : Activation::kRelu,
                                params.template cast<Scalar>(), !n.is_null(), mean, var, clip);
}

struct PolicyFile {
  std::vector<Eigen::VectorXd> actions;  // one per candidate, PrimitiveActionLayout::kSize each
  std::optional<std::size_t> chosen_candidate;  // absent in files from before the grasp choice
  // The grasp choice's order of the candidates (chosen_candidate first), and whether the run
  // chose the grasp per start from it (codex/eval/grasp_reach.hpp); empty and false in files from
  // before.
  std::vector<std::size_t> candidate_order;
  bool grasp_per_start = false;
  std::optional<RunProvenance> provenance;
  // The policy itself, when it observes where the object starts (policy_observation): the actions
  // above are then its actions from the task's nominal start. With it, the robot's base in the
  // world as the policy was trained to observe from (T_world_robot_base).
  std::optional<PolicySnapshot<float>> network;
  Pose T_world_robot_base = Pose::Identity();
};

// `candidates`: how many candidates the run has; the file must hold one action for each, in order.
// Hand: the run's hand, whose joint count sizes the network's observation.
template <typename Hand>
PolicyFile read_policy_file(const RunFileReader& f, std::size_t candidates) {
  PolicyFile out;
  const Json& list = f.member(f.root(), "", "actions");
  if (!list.is_array()) f.fail("actions", "must be an array");
  if (list.size() != candidates)
    f.fail("actions", "has " + std::to_string(list.size()) + " entries but the run has " +
                          std::to_string(candidates) +
                          " candidates: policy.json and candidates.json are not from one run");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = "actions[" + std::to_string(i) + "]";
    if (f.has(list[i], "candidate") && f.integer(list[i]["candidate"], field + ".candidate", 0,
                                                 1LL << 40) != static_cast<long long>(i))
      f.fail(field + ".candidate", "must be " + std::to_string(i) + " (entries are in order)");
    out.actions.push_back(f.vector(f.member(list[i], field, "action"), field + ".action",
                                   PrimitiveActionLayout::kSize));
  }
  if (f.has(f.root(), "chosen_candidate"))
    out.chosen_candidate =
        static_cast<std::size_t>(f.integer(f.root()["chosen_candidate"], "chosen_candidate", 0,
                                           static_cast<long long>(candidates) - 1));
  if (f.has(f.root(), "candidate_order")) {
    const Json& order = f.root()["candidate_order"];
    if (!order.is_array() || order.size() != candidates)
      f.fail("candidate_order",
             "must list each of the run's " + std::to_string(candidates) + " candidates once");
    std::vector<bool> seen(candidates, false);
    for (std::size_t i = 0; i < order.size(); ++i) {
      const auto c =
          static_cast<std::size_t>(f.integer(order[i], "candidate_order[" + std::to_string(i) + "]",
                                             0, static_cast<long long>(candidates) - 1));
      if (seen[c]) f.fail("candidate_order", "names candidate " + std::to_string(c) + " twice");
      seen[c] = true;
      out.candidate_order.push_back(c);
    }
    if (out.chosen_candidate && out.candidate_order.front() != *out.chosen_candidate)
      f.fail("candidate_order",
             "must begin with chosen_candidate (" + std::to_string(*out.chosen_candidate) + ")");
  }
  if (f.has(f.root(), "grasp_per_start")) {
    out.grasp_per_start = f.boolean(f.root()["grasp_per_start"], "grasp_per_start");
    if (out.grasp_per_start && out.candidate_order.empty())
      f.fail("grasp_per_start", "needs candidate_order, the order the grasp is chosen in");
  }
  if (f.has(f.root(), "network") && !f.root()["network"].is_null()) {
    out.network =
        read_policy_network<float>(f, f.root()["network"], "network",
                                   policy_observation_size<Hand>, PrimitiveActionLayout::kSize);
    out.T_world_robot_base = f.pose(f.member(f.root(), "", "robot_base"), "robot_base");
  }
  if (f.has(f.root(), "task")) out.provenance = f.provenance();
  return out;
}
template <typename Hand>
PolicyFile read_policy_file(const std::filesystem::path& path, std::size_t candidates) {
  return read_policy_file<Hand>(RunFileReader(path), candidates);
}

struct TrainingRecord {
  double training_seconds = 0;
  long long episodes = 0, updates = 0;
  // After which update dropped episodes began to earn a credit (codex/env/learning_signal.hpp);
  // nothing when they never did.
  std::optional<long> drop_credit_after_update;
  std::optional<RunProvenance> provenance;
};

inline TrainingRecord read_training_file(const RunFileReader& f) {
  TrainingRecord out;
  out.training_seconds = f.number(f.member(f.root(), "", "training_seconds"), "training_seconds");
  if (out.training_seconds < 0) f.fail("training_seconds", "must be >= 0");
  if (f.has(f.root(), "episodes"))
    out.episodes = f.integer(f.root()["episodes"], "episodes", 0, 1LL << 50);
  if (f.has(f.root(), "updates"))
    out.updates = f.integer(f.root()["updates"], "updates", 0, 1LL << 50);
  if (f.has(f.root(), "drop_credit_after_update") &&
      !f.root()["drop_credit_after_update"].is_null())
    out.drop_credit_after_update = static_cast<long>(
        f.integer(f.root()["drop_credit_after_update"], "drop_credit_after_update", 1, 1LL << 50));
  if (f.has(f.root(), "task")) out.provenance = f.provenance();
  return out;
}
inline TrainingRecord read_training_file(const std::filesystem::path& path) {
  return read_training_file(RunFileReader(path));
}

}  // namespace codex::run
