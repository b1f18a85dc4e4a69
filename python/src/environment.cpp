// codex._core.PrimitiveEnv: the grasp-move-actuate primitive of a MuJoCo task (PrimitiveEnv<MujocoSim>,
// as codex-demo trains it) in the Gymnasium style, for a user's own RL library. The Python class
// codex.mujoco.PrimitiveEnv wraps it with observation_space / action_space.
//
// Every episode is one action (the primitive's parameters): step() runs a whole episode and
// returns terminated = True. One environment (num_envs = 1): observations are (obs,) arrays and
// actions (38,) arrays, and after a step the next episode is already drawn, so reset() without a
// seed returns its observation. Several environments: (num_envs, obs) and (num_envs, 38), stepped
// in parallel without the GIL, with Gymnasium's same-step autoreset: step() returns the next
// episodes' observations and info["final_observation"] the finished ones'.
#include "arrays.hpp"
#include "solver_argument.hpp"

#include <codex/env/primitive_env.hpp>
#include <codex/eval/grasp_selection.hpp>
#include <codex/run/run_files.hpp>
#include <codex/task/goal_search.hpp>
#include <codex/task/task_grasps.hpp>

#include "mjcf_scene.hpp"
#include "pipeline.hpp"
#include "task_spec.hpp"

#include <pybind11/stl.h>

#include <filesystem>
#include <memory>

namespace codex::python {
namespace {

using mujoco::MujocoSim;
using Env = PrimitiveEnv<MujocoSim>;


class PythonPrimitiveEnv {
 public:
  PythonPrimitiveEnv(const std::string& task_name, const py::object& goal,
                     const py::object& candidates, int num_envs, int num_candidates,
                     long long seed, int threads, const std::string& synthesis_solver)
      : task_(mujoco::load_task(
            mujoco::resolve_task(task_name, std::filesystem::path(CODEX_MUJOCO_TASKS_DIR)))) {
    if (num_envs < 1) throw py::value_error("num_envs must be >= 1");
    if (num_candidates < 1) throw py::value_error("num_candidates must be >= 1");
    if (seed < 0) throw py::value_error("seed must be >= 0");
    if (threads < 0) throw py::value_error("threads must be >= 0 (0 = every core)");
    // Refused by name even when candidates are given, where it does not apply.
    const SynthesisSolver solver = synthesis_solver_argument(synthesis_solver, "synthesis_solver");
    // The goal pose: given, read from a goal file, or searched (the geometric scorer, as codex-demo).
    if (goal.is_none()) {
      GoalSearchSettings gs;
      gs.seed = static_cast<std::uint64_t>(seed);
      py::gil_scoped_release release;
      T_goal_ = search_goal_pose(task_, gs).T_world_object_goal;
    } else if (py::isinstance<py::str>(goal) || py::hasattr(goal, "__fspath__")) {
      // A run's goal.json records its task: another task's (or version's) is refused.
      const run::RunFileReader file(std::filesystem::path(py::str(goal).cast<std::string>()));
      run::check_recorded_task(file, {task_.name, task_.fingerprint});
      T_goal_ = run::read_goal_file(file).T_world_object_goal;
    } else {
      T_goal_ = pose_from_array(goal, "goal");
    }
    model_ = mujoco::MujocoModel::from_string(mujoco::scene_mjcf(hand_, task_),
                                              task_.mechanism.joint_name);
    primitive_ = std::make_unique<GraspMoveActuatePrimitive>(make_primitive(hand_, task_));
    // The candidates: read from a candidates file (codex-demo's or codex-synthesize's), or
    // synthesised for the task at the goal pose for each force-closure option and screened as
    // codex-demo does, in rounds until one holds (codex/eval/grasp_selection.hpp), keeping the
    // best num_candidates. Either way squeezed past the synthesised contacts, as codex-demo
    // executes them (the Analytical baseline is the zero action; the policy's residual is on top).
    std::vector<PrimitiveCandidate> cands;
    if (candidates.is_none()) {
      GraspSelectionSettings s;
      s.synthesis.candidates_wanted = num_candidates;
      s.synthesis.solver = solver;
      s.synthesis.num_threads = threads;
      s.synthesis.seed = static_cast<std::uint64_t>(seed);
      s.screening.keep = static_cast<std::size_t>(num_candidates);
      s.screening.seed = static_cast<std::uint64_t>(seed) + kScreeningSeedOffset;
      s.screening.num_threads = threads;
      py::gil_scoped_release release;
      const GraspSelection selection = select_grasps(mujoco::simulator_factory(model_, task_),
                                                     task_, hand_, *primitive_, T_goal_, s);
      if (selection.grasps.empty()) {
        py::gil_scoped_acquire acquire;
        throw py::value_error("task " + task_.name + ": no grasp candidates: " + selection.reason);
      }
      std::vector<PrimitiveCandidate> kept;
      for (std::size_t k : selection.screening.kept)
        kept.push_back(to_primitive_candidate(selection.grasps[k]));
      cands = with_squeeze(task_, *primitive_, std::move(kept));
    } else {
      const run::RunFileReader file(std::filesystem::path(py::str(candidates).cast<std::string>()));
      run::check_recorded_task(file, {task_.name, task_.fingerprint});
      cands = with_squeeze(task_, *primitive_, run::read_candidates_file(file, hand_).candidates);
    }
    candidates_ = cands;
    PrimitiveEnvConfig ec = make_env_config(task_, T_goal_, threads);
    ec.T_world_robot_base = mujoco::robot_base_pose(*model_);
    std::vector<MujocoSim> sims;
    for (int i = 0; i < num_envs; ++i) sims.emplace_back(model_, mujoco::make_sim_options(task_));
    env_ = std::make_unique<Env>(*primitive_, std::move(sims), std::move(cands), ec);
  }

  int num_envs() const { return env_->num_envs(); }
  int observation_size() const { return env_->observation_size(); }
  int action_size() const { return env_->action_size(); }
  const std::string& task_name() const { return task_.name; }
  py::array_t<double> goal() const { return pose_array(T_goal_); }
  int num_candidates() const { return static_cast<int>(candidates_.size()); }
  py::list candidates() const {
    py::list out;
    for (const auto& c : candidates_) {
      py::dict d;
      d["T_object_palm"] = pose_array(c.T_object_palm);
      py::array_t<double> q(c.q.size());
      std::copy(c.q.data(), c.q.data() + c.q.size(), q.mutable_data());
      d["q_motor_order"] = q;
      d["actuation_finger"] =
          c.actuation_finger ? std::string(leap_finger_name(*c.actuation_finger)) : "none";
      out.append(d);
    }
    return out;
  }

  py::tuple reset(const py::object& seed) {
    if (seed.is_none() && pending_) {
      return py::make_tuple(observations(pending_obs_), py::dict());
    }
    const long long s = seed.is_none() ? static_cast<long long>(std::random_device{}() >> 1)
                                       : seed.cast<long long>();
    if (s < 0) throw py::value_error("seed must be >= 0");
    {
      py::gil_scoped_release release;
      pending_obs_ = env_->reset(static_cast<std::uint64_t>(s));
    }
    pending_ = true;
    return py::make_tuple(observations(pending_obs_), py::dict());
  }

  py::tuple step(const py::handle& action) {
    if (!pending_) throw py::value_error("call reset() before the first step()");
    const int n = num_envs(), a = action_size();
    Eigen::MatrixXd actions(a, n);
    if (n == 1) {
      const DoubleArray v = real_array(action, "action", {a}, "(38,)");
      for (int k = 0; k < a; ++k) actions(k, 0) = v.at(k);
    } else {
      const DoubleArray v = real_array(action, "action", {n, a}, "(num_envs, 38)");
      const auto m = v.unchecked<2>();
      for (int i = 0; i < n; ++i)
        for (int k = 0; k < a; ++k) actions(k, i) = m(i, k);
    }
    VectorStep out;
    {
      py::gil_scoped_release release;
      out = env_->step(actions);
    }
    pending_obs_ = out.observations;
    const auto& episodes = env_->last_episodes();
    py::dict info;
    if (n == 1) {
      info = episode_info(episodes[0]);
      // Gymnasium's single-environment contract: the finished episode's observation; reset()
      // then returns the next one (already drawn).
      return py::make_tuple(column(out.final_observations, 0), out.rewards(0), true, false, info);
    }
    py::array_t<double> rewards(n);
    py::array_t<bool> terminated(n), truncated(n);
    for (int i = 0; i < n; ++i) {
      rewards.mutable_at(i) = out.rewards(i);
      terminated.mutable_at(i) = true;
      truncated.mutable_at(i) = false;
    }
    std::vector<py::dict> per_episode;
    for (const auto& e : episodes) per_episode.push_back(episode_info(e));
    for (const char* key : kInfoKeys) {
      py::list values;
      for (const auto& d : per_episode) values.append(d[key]);
      info[key] = py::module_::import("numpy").attr("asarray")(values);
    }
    info["final_observation"] = observations(out.final_observations);
    return py::make_tuple(observations(out.observations), rewards, terminated, truncated, info);
  }

 private:
  static constexpr const char* kInfoKeys[] = {
      "success",   "dropped",  "grasped",  "lifted",   "at_goal",
      "actuated",  "correct_movement",     "correct_actuation",
      "stability", "lifting",  "alignment", "force",   "mechanism_displacement",
      "force_along_d_act_n"};

  static py::dict episode_info(const EpisodeResult& e) {
    const RewardBreakdown& r = e.reward;
    py::dict d;
    d["success"] = r.success;
    d["dropped"] = r.dropped;
    d["grasped"] = r.grasped;
    d["lifted"] = r.lifted;
    d["at_goal"] = r.at_goal;
    d["actuated"] = r.actuated;
    d["correct_movement"] = r.correct_movement;
    d["correct_actuation"] = r.correct_actuation;
    d["stability"] = r.stability;
    d["lifting"] = r.lifting;
    d["alignment"] = r.alignment;
    d["force"] = r.force;
    d["mechanism_displacement"] = e.measurements.mechanism_displacement;
    d["force_along_d_act_n"] = e.measurements.force_along_d_act_n;
    return d;
  }

  static py::array_t<double> column(const Eigen::MatrixXd& m, Eigen::Index c) {
    py::array_t<double> out(m.rows());
    for (Eigen::Index k = 0; k < m.rows(); ++k) out.mutable_at(k) = m(k, c);
    return out;
  }
  // (obs,) for one environment, (num_envs, obs) for several.
  py::array_t<double> observations(const Eigen::MatrixXd& m) const {
    if (m.cols() == 1) return column(m, 0);
    py::array_t<double> out({m.cols(), m.rows()});
    auto o = out.mutable_unchecked<2>();
    for (Eigen::Index i = 0; i < m.cols(); ++i)
      for (Eigen::Index k = 0; k < m.rows(); ++k) o(i, k) = m(k, i);
    return out;
  }

  mujoco::TaskSpec task_;
  LeapHand hand_;
  Pose T_goal_ = Pose::Identity();
  std::vector<PrimitiveCandidate> candidates_;
  std::shared_ptr<const mujoco::MujocoModel> model_;
  std::unique_ptr<GraspMoveActuatePrimitive> primitive_;
  std::unique_ptr<Env> env_;  // last: it refers to primitive_
  Eigen::MatrixXd pending_obs_;
  bool pending_ = false;
};

}  // namespace

void bind_environment(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<PythonPrimitiveEnv>(m, "PrimitiveEnvCore",
                                 "The MuJoCo primitive environment; use codex.mujoco.PrimitiveEnv")
      .def(py::init<const std::string&, const py::object&, const py::object&, int, int, long long,
                    int, const std::string&>(),
           "task"_a, "goal"_a = py::none(), "candidates"_a = py::none(), "num_envs"_a = 1,
           "num_candidates"_a = 2, "seed"_a = 1, "threads"_a = 0, "synthesis_solver"_a = "nlopt")
      .def("reset", &PythonPrimitiveEnv::reset, "seed"_a = py::none())
      .def("step", &PythonPrimitiveEnv::step, "action"_a)
      .def_property_readonly("num_envs", &PythonPrimitiveEnv::num_envs)
      .def_property_readonly("observation_size", &PythonPrimitiveEnv::observation_size)
      .def_property_readonly("action_size", &PythonPrimitiveEnv::action_size)
      .def_property_readonly("task_name", &PythonPrimitiveEnv::task_name)
      .def_property_readonly("goal", &PythonPrimitiveEnv::goal)
      .def_property_readonly("num_candidates", &PythonPrimitiveEnv::num_candidates)
      .def_property_readonly("candidates", &PythonPrimitiveEnv::candidates);
  m.attr("mujoco_tasks_dir") = std::string(CODEX_MUJOCO_TASKS_DIR);
}

}  // namespace codex::python
