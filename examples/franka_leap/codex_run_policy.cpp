// codex-run-policy: runs a trained grasp-move-actuate primitive (what codex-demo saved for a task)
// on a Franka Panda with a LEAP hand, or logs every command without moving anything (--dry-run).
//
//   codex-run-policy --task FILE.json --run DIR [--candidate K] [--dry-run]
//                    [--hand-device /dev/ttyUSB0] [--baud 4000000] [--goal-current MA]
//                    [--robot-ip IP] [--base X,Y,Z] [--object X,Y,Z,YAW_DEG] [--log FILE]
//
// DIR is codex-demo's output folder for the task (goal.json, candidates.json, policy.json); without
// --candidate the grasp codex-demo chose for the policy runs (for a run that chose the grasp per
// start, the first in its order the arm reaches from the object's pose, as codex-demo tested). The
// object's start pose defaults to the task's nominal start; give the measured one with --object.
// Before anything is connected, the object's start and goal poses must lie in the arm's workspace
// (codex/kinematics/arm_workspace.hpp) and the whole run is executed once on the dry-run arm and
// hand (the preflight), every target through the IK and the workspace checks; the robot moves only
// when every target passed.
// Without libfranka compiled in, the arm always runs dry; the hand is real unless --dry-run.
#include "franka_leap_robot.hpp"
#include "leap_hand_driver.hpp"
#ifdef CODEX_HAS_LIBFRANKA
#include "franka_arm.hpp"
#endif

#include <codex/atomic_file.hpp>
#include <codex/env/executor.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/command_line.hpp>
#include <codex/run/run_files.hpp>
#include <codex/task/task_file.hpp>
#include <codex/task/task_squeeze.hpp>
#ifdef CODEX_HAS_OMPL
#include <codex/eval/grasp_reach.hpp>
#include <codex/kinematics/arm_planner.hpp>
#include <codex/task/scenery_shapes.hpp>
#endif

#include <cstring>
#include <iostream>
#include <memory>

namespace {

using namespace codex;

constexpr const char* kUsage =
    "usage: codex-run-policy --task FILE.json --run DIR [--candidate K] [--dry-run]\n"
    "       [--hand-device DEV] [--baud B] [--goal-current MA] [--robot-ip IP]\n"
    "       [--base X,Y,Z] [--object X,Y,Z,YAW_DEG] [--log FILE]\n"
    "\n"
    "Runs the policy codex-demo trained for a task (DIR = codex-demo's output folder for it) on a\n"
    "Franka Panda with a LEAP hand, or logs every command without moving anything (--dry-run).\n"
    "Every run file is validated first (sizes, finite values, joint limits, unit quaternions,\n"
    "fingers) and must have been made for this version of the task file; the object's start and\n"
    "goal poses must lie on or above the table within the arm's reach, and the whole run is first\n"
    "executed dry (the preflight) with every target checked: IK, the arm and hand above the "
    "table,\n"
    "the palm's speed. Nothing moves otherwise.\n"
    "  --candidate K     the grasp to run (default: the one codex-demo chose for the policy; for\n"
    "                    a run that chose one per start, the first in its order the arm reaches\n"
    "                    from the object's pose)\n"
    "  --hand-device     the LEAP hand's serial port (default /dev/ttyUSB0); --baud (4000000)\n"
    "  --goal-current    the servos' current limit in mA (default 350, at most 550)\n"
    "  --robot-ip        the Panda's address (needed unless --dry-run; needs libfranka)\n"
    "  --base X,Y,Z      the arm base in the world (table) frame, metres\n"
    "  --object X,Y,Z,YAW_DEG  the object's measured start pose (default: the task's nominal one)\n"
    "  --log FILE        where the commands are logged (default: standard output)\n";

[[noreturn]] void usage(const std::string& m) {
  io::exit_with_usage("codex-run-policy", m, kUsage);
}

template <typename Robot>
std::size_t run_primitive_on(Robot& robot, const FunctionalTask& task,
                             const PrimitiveCandidate& candidate, const Eigen::VectorXd& action,
                             const Pose& T_goal, const Pose& T_object) {
  robot.set_object_pose(T_object);
  const LeapHand hand;
  // The primitive exactly as codex-demo trained it (the task's press depth and timing).
  const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
  const PrimitiveTask pt = make_primitive_task(task, T_goal);
  // ... and the candidate squeezed as codex-demo executed it (the policy's residual is on top).
  const PrimitiveCandidate squeezed = with_squeeze(task, primitive, {candidate}).front();
  const auto result = execute_primitive(robot, primitive, squeezed, decode_action(action), pt);
  return result.targets.size();
}

// The object's start and goal poses in the arm's workspace (on or above the table, within reach,
// not tipped over), or an Error naming which and why.
void check_object_poses(const FunctionalTask& task, const franka_leap::RobotOptions& options,
                        const Pose& T_object, const char* start_source, const Pose& T_goal) {
  const PalmIk ik(options.ik);
  const auto corners = part_corners(task.all_object_parts());
  for (const auto& [what, T] :
       {std::pair{std::string("the object's start pose (") + start_source + ")", T_object},
        std::pair{std::string("the goal pose (goal.json)"), T_goal}}) {
    const WorkspaceCheck c = check_object_pose(options.workspace, ik, what, T, corners);
    if (!c.ok()) throw Error(c.why + "; nothing was sent to the robot");
  }
}

struct PreflightResult {
  std::size_t targets = 0;
  double peak_palm_speed_m_s = 0;
};

// The preflight: the whole run on the dry-run arm and hand, silent, with every check the real run
// makes; returns what it checked, or throws naming the first target that was refused.
PreflightResult preflight(const FunctionalTask& task, const franka_leap::RobotOptions& options,
                          const Vector7& q_start, const PrimitiveCandidate& candidate,
                          const Eigen::VectorXd& action, const Pose& T_goal, const Pose& T_object) {
  franka_leap::DryRunArm arm(q_start);
  franka_leap::DryRunHand hand;
  hand.start();
  franka_leap::FrankaLeapRobot robot(arm, hand, options);
  try {
    const std::size_t targets = run_primitive_on(robot, task, candidate, action, T_goal, T_object);
    return {targets, robot.peak_palm_speed_m_s()};
  } catch (const HardwareError& e) {
    throw Error(std::string("preflight (the run executed dry first): ") + e.what() +
                "; nothing was sent to the robot");
  }
}

// What is run, read from the run folder and validated before anything is connected.
struct ValidatedRun {
  Pose T_goal;
  PrimitiveCandidate candidate;
  Eigen::VectorXd action;
  std::size_t candidate_index = 0;
  // The policy's network, when it observes where the object starts (a policy.json with an
  // observation of the start), and the base frame it was trained to observe from.
  std::optional<PolicySnapshot<float>> network;
  Pose T_world_robot_base_trained = Pose::Identity();
  // Every candidate and its action, and the grasp choice's order, for the grasp per start.
  std::vector<PrimitiveCandidate> candidates;
  std::vector<Eigen::VectorXd> actions;
  std::vector<std::size_t> candidate_order;
  bool grasp_per_start = false;
  bool candidate_given = false;  // --candidate
  void use(std::size_t c) {
    candidate_index = c;
    candidate = candidates.at(c);
    action = actions.at(c);
  }
};

ValidatedRun load_run(const FunctionalTask& task, const std::filesystem::path& dir,
                      std::optional<long long> wanted) {
  const run::RunProvenance expected{task.name, task.fingerprint};
  const LeapHand hand;
  const run::RunFileReader goal_file(dir / "goal.json"), cand_file(dir / "candidates.json"),
      policy_file(dir / "policy.json");
  for (const auto* f : {&goal_file, &cand_file, &policy_file})
    run::check_run_provenance(*f, expected);
  run::check_one_run({&goal_file, &cand_file, &policy_file});
  ValidatedRun out;
  out.T_goal = run::read_goal_file(goal_file).T_world_object_goal;
  const auto candidates = run::read_candidates_file(cand_file, hand).candidates;
  const auto policy = run::read_policy_file<LeapHand>(policy_file, candidates.size());
  if (wanted) {
    if (*wanted < 0 || *wanted >= static_cast<long long>(candidates.size()))
      throw Error("--candidate " + std::to_string(*wanted) + ": the run has " +
                  std::to_string(candidates.size()) + " candidates (0 to " +
                  std::to_string(candidates.size() - 1) + ")");
    out.candidate_index = static_cast<std::size_t>(*wanted);
    out.candidate_given = true;
  } else if (policy.grasp_per_start) {
    // Chosen for the object's pose once it is known (grasp_for_start).
    out.candidate_index = policy.candidate_order.front();
  } else {
    // Without --candidate: the grasp codex-demo chose for the policy (older runs: the first).
    out.candidate_index = policy.chosen_candidate.value_or(0);
    std::cerr << "codex-run-policy: candidate " << out.candidate_index
              << (policy.chosen_candidate ? " (the policy's chosen grasp)\n" : " (the first)\n");
  }
  out.candidate = candidates[out.candidate_index];
  out.action = policy.actions[out.candidate_index];
  out.network = policy.network;
  out.T_world_robot_base_trained = policy.T_world_robot_base;
  out.candidates = candidates;
  out.actions = policy.actions;
  out.candidate_order = policy.candidate_order;
  out.grasp_per_start = policy.grasp_per_start;
  return out;
}

// The grasp for the object's pose, as codex-demo chose it in every test trial: the first
// candidate in the grasp choice's order whose pre-grasp, grasp and palm at the goal the arm
// reaches (codex/eval/grasp_reach.hpp), checked with the planner's own reach check among the table
// and the scenery from the ready configuration. With none reachable, the first in the order (the
// preflight then refuses it with the reason).
#ifdef CODEX_HAS_OMPL
std::size_t grasp_for_start(const FunctionalTask& task, const franka_leap::RobotOptions& options,
                            const ValidatedRun& run, const Pose& T_object, const Pose& T_goal,
                            const Vector7& q_ready) {
  const LeapHand hand;
  const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
  ArmPlanningScene scene;
  scene.workspace = options.workspace;
  scene.obstacle_shapes = options.obstacles;
  const BasicArmPlanner<LeapHand> planner(PalmIk(options.ik), std::move(scene), options.planner);
  const PalmReachCheck reaches = [&](std::span<const Pose> palm_path, std::string* why) {
    return planner.reaches_palm_path(q_ready, palm_path, why);
  };
  const PerStartChoice choice = choose_per_start(
      primitive, with_squeeze(task, primitive, run.candidates), run.candidate_order, {T_object},
      T_goal, planner.ik().palm_pose(q_ready), reaches);
  std::cerr << "codex-run-policy: candidate " << choice.candidate.front()
            << (choice.reachable.front()
                    ? " (the first in the grasp choice's order the arm reaches from the object's "
                      "pose)\n"
                    : " (the first in the grasp choice's order: the arm reaches none from the "
                      "object's pose)\n");
  return choice.candidate.front();
}
#endif

// The command line, checked (a bad argument exits 2 with the usage).
struct Arguments {
  std::string task_file, run_dir, device = "/dev/ttyUSB0", robot_ip, log_file;
  std::optional<long long> candidate_index;
  int baud = 4000000, goal_current = 350;
  bool dry_run = false;
  std::optional<Vector3> base;
  std::optional<std::vector<double>> object;  // x, y, z, yaw in degrees
};

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  std::optional<std::vector<double>> base;
  io::CommandLine cli;
  cli.text("--task", a.task_file)
      .text("--run", a.run_dir)
      .integer("--candidate", a.candidate_index, 0, 1 << 20)
      .flag("--dry-run", a.dry_run)
      .text("--hand-device", a.device)
      .integer("--baud", a.baud, 9600, 10'500'000)
      .integer("--goal-current", a.goal_current, 1, 550)
      .text("--robot-ip", a.robot_ip)
      .numbers("--base", base, 3)
      .numbers("--object", a.object, 4)
      .text("--log", a.log_file);
  io::parse_or_exit(cli, argc, argv, "codex-run-policy", kUsage);
  if (base) a.base = Vector3((*base)[0], (*base)[1], (*base)[2]);
  if (a.task_file.empty() || a.run_dir.empty()) usage("--task and --run are required");
  return a;
}

// Where the commands are logged: standard output, or --log's file, which never replaces an input
// of the run, nor anything but a regular file.
std::ostream* open_log(const Arguments& a, std::ofstream& file) {
  if (a.log_file.empty()) return &std::cout;
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(a.log_file, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw Error("--log '" + a.log_file + "': it is " + codex::detail::file_kind(status) +
                ", not a regular file");
  if (fs::exists(status))
    for (const fs::path& input :
         {fs::path(a.task_file), fs::path(a.run_dir) / "goal.json",
          fs::path(a.run_dir) / "candidates.json", fs::path(a.run_dir) / "policy.json"})
      if (fs::exists(input) && fs::equivalent(input, a.log_file, ec))
        throw Error("--log '" + a.log_file + "' is an input of the run (" + input.string() +
                    "); log somewhere else");
  file.open(a.log_file);
  if (!file) throw Error("cannot write '" + a.log_file + "': " + std::strerror(errno));
  return &file;
}

// The action the robot runs: the policy's for where the object is, seen from the arm's base
// (policy_observation), or the run's fixed one (an older run, or the zero action it tested).
Eigen::VectorXd action_for(const ValidatedRun& run, const franka_leap::RobotOptions& options,
                           const Pose& T_object, bool measured) {
  if (!run.network) return run.action;
  const Eigen::VectorXd action = run.network->act_one(
      policy_observation(run.candidate, inverse(options.ik.T_world_base) * T_object));
  std::cerr << "codex-run-policy: the policy's action for the object at "
            << codex::detail::format_value(Vector3(T_object.translation()))
            << (measured ? " (--object)" : " (the task's nominal start)") << "\n";
  const double offset =
      (options.ik.T_world_base.translation() - run.T_world_robot_base_trained.translation()).norm();
  if (offset > 0.01)
    std::cerr << "codex-run-policy: warning: the arm's base is "
              << codex::detail::format_value(offset)
              << " m from where the policy was trained to see it from; where the object "
                 "stands relative to the arm is then outside what it was trained on\n";
  return action;
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments args = parse_arguments(argc, argv);
  const auto& [task_file, run_dir, device, robot_ip, log_file, candidate_index, baud, goal_current,
               dry_run, base, object] = args;
  try {
    const FunctionalTask task = io::load_functional_task(task_file);
    ValidatedRun run_files = load_run(task, run_dir, candidate_index);
    const Pose& T_goal = run_files.T_goal;
    Pose T_object = task.T_world_object_start;
    if (object)
      T_object = make_pose<double>(
          Eigen::AngleAxisd((*object)[3] * std::numbers::pi / 180, Vector3::UnitZ())
              .toRotationMatrix(),
          Vector3((*object)[0], (*object)[1], (*object)[2]));

    std::ofstream log_stream;
    std::ostream* log = open_log(args, log_stream);
    // Every line of the log reached it, or the run says it did not.
    const auto check_log = [&](int rc) {
      if (log_stream.is_open()) {
        log_stream.close();
        if (!log_stream) {
          std::cerr << "codex-run-policy: writing the log '" << log_file << "' failed\n";
          return 1;
        }
      }
      return rc;
    };
    franka_leap::RobotOptions options;
    if (base) options.ik.T_world_base.translation() = *base;
    // A comfortable start: elbow up, the palm above the table.
    Vector7 q_ready;
    q_ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
#ifdef CODEX_HAS_OMPL
    options.obstacles = scenery_shapes(task.target_parts);  // the scenery the planned motions avoid
#endif
    // The grasp for where the object is, when the run chose one per start; the object's poses are
    // checked first, so the reach check sees only poses in the workspace.
    check_object_poses(task, options, T_object, object ? "--object" : "the task's nominal start",
                       T_goal);
    if (run_files.grasp_per_start && !run_files.candidate_given) {
#ifdef CODEX_HAS_OMPL
      run_files.use(grasp_for_start(task, options, run_files, T_object, T_goal, q_ready));
#else
      std::cerr << "codex-run-policy: built without OMPL, so without the arm's reach check: "
                   "candidate "
                << run_files.candidate_index
                << " (the first in the grasp choice's order) runs from every pose\n";
#endif
    }
    const PrimitiveCandidate& candidate = run_files.candidate;
    const Eigen::VectorXd action = action_for(run_files, options, T_object, object.has_value());
    // Nothing is connected until the object's poses pass (above), and the hand is not started
    // nor the arm sent a target until the preflight from the arm's measured joints has passed.

    const auto report = [&](auto& robot, std::size_t targets) {
      std::cerr << "codex-run-policy: " << targets << " targets followed; palm ended at "
                << robot.palm_pose().translation().transpose() << "\n";
      return 0;
    };
    const auto with_hand = [&](auto& arm) -> int {
      const PreflightResult checked =
          preflight(task, options, arm.joint_positions(), candidate, action, T_goal, T_object);
      std::cerr << "codex-run-policy: preflight: " << checked.targets
                << " targets checked (IK, the arm and hand above the table, palm speed: at most "
                << codex::detail::format_value(checked.peak_palm_speed_m_s, 3) << " m/s)\n";
      if (dry_run) {
        franka_leap::DryRunHand hand(log);
        hand.start();
        franka_leap::FrankaLeapRobot robot(arm, hand, options);
        return report(robot, run_primitive_on(robot, task, candidate, action, T_goal, T_object));
      }
      dynamixel::SerialPort port(device, baud);
      dynamixel::DynamixelBus bus(port);
      dynamixel::LeapHandDriverOptions ho;
      ho.goal_current_ma = goal_current;
      dynamixel::LeapHandDriver hand(bus, ho);
      hand.start();
      franka_leap::FrankaLeapRobot robot(arm, hand, options);
      return report(robot, run_primitive_on(robot, task, candidate, action, T_goal, T_object));
    };
#ifdef CODEX_HAS_LIBFRANKA
    if (!dry_run) {
      if (robot_ip.empty()) usage("--robot-ip is required unless --dry-run");
      franka_leap::FrankaArm arm(robot_ip);
      return check_log(with_hand(arm));
    }
#else
    if (!dry_run)
      std::cerr
          << "codex-run-policy: built without libfranka: the arm runs dry (logged, not moved)\n";
#endif
    franka_leap::DryRunArm arm(q_ready, log);
    return check_log(with_hand(arm));
  } catch (const std::exception& e) {
    std::cerr << "codex-run-policy: " << message_for_program(e) << "\n";
    return 1;
  }
}
