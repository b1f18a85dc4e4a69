// codex-run-policy: runs a trained grasp-move-actuate primitive (what codex-demo saved for a task)
// on a Franka Panda with a LEAP hand, or logs every command without moving anything (--dry-run).
//
//   codex-run-policy --task FILE.json --run DIR [--candidate K] [--dry-run]
//                    [--hand-device /dev/ttyUSB0] [--baud 4000000] [--goal-current MA]
//                    [--robot-ip IP] [--base X,Y,Z] [--object X,Y,Z,YAW_DEG] [--log FILE]
//
// DIR is codex-demo's output folder for the task (goal.json, candidates.json, policy.json); without
// --candidate the grasp codex-demo chose for the policy runs. The
// object's start pose defaults to the task's nominal start; give the measured one with --object.
// Without libfranka compiled in, the arm always runs dry; the hand is real unless --dry-run.
#include "../mujoco/run_files.hpp"
#include "../mujoco/task_spec.hpp"
#include "franka_leap_robot.hpp"
#include "leap_hand_driver.hpp"
#ifdef CODEX_HAS_LIBFRANKA
#include "franka_arm.hpp"
#endif

#include <codex/env/executor.hpp>
#include <codex/geometry/triangle_mesh.hpp>

#include <iostream>
#include <memory>

namespace {

using namespace codex;
using json = nlohmann::json;
using mujoco::pose_from_json;

[[noreturn]] void usage(const std::string& m) {
  std::cerr << "codex-run-policy: " << m
            << "\nusage: codex-run-policy --task FILE.json --run DIR [--candidate K] [--dry-run]\n"
               "       [--hand-device DEV] [--baud B] [--goal-current MA] [--robot-ip IP]\n"
               "       [--base X,Y,Z] [--object X,Y,Z,YAW_DEG] [--log FILE]\n";
  std::exit(2);
}

std::vector<double> numbers(const std::string& s, std::size_t n, const std::string& what) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    double v = 0;
    if (!codex::detail::parse_number(item, v)) usage(what + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.size() != n) usage(what + " needs " + std::to_string(n) + " comma-separated numbers");
  return out;
}

template <typename Robot>
int run(Robot& robot, const mujoco::TaskSpec& task, const PrimitiveCandidate& candidate,
        const Eigen::VectorXd& action, const Pose& T_goal, const Pose& T_object) {
  robot.set_object_pose(T_object);
  const LeapHand hand;
  // The primitive exactly as codex-demo trained it (the task's press depth and timing).
  const GraspMoveActuatePrimitive primitive = mujoco::make_primitive(hand, task);
  PrimitiveTask pt;
  pt.T_world_object_goal = T_goal;
  pt.p_act_object = task.p_act;
  pt.d_act_object = task.d_act;
  const auto result =
      execute_primitive(robot, hand, primitive, candidate, decode_action(action), pt);
  std::cerr << "codex-run-policy: " << result.targets.size() << " targets followed; palm ended at "
            << robot.palm_pose().translation().transpose() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string task_file, run_dir, device = "/dev/ttyUSB0", robot_ip, log_file;
  int candidate_index = -1, baud = 4000000, goal_current = 350;
  bool dry_run = false;
  std::optional<Vector3> base;
  std::optional<std::vector<double>> object;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--task")
      task_file = value();
    else if (a == "--run")
      run_dir = value();
    else if (a == "--candidate")
      candidate_index = static_cast<int>(numbers(value(), 1, a)[0]);
    else if (a == "--dry-run")
      dry_run = true;
    else if (a == "--hand-device")
      device = value();
    else if (a == "--baud")
      baud = static_cast<int>(numbers(value(), 1, a)[0]);
    else if (a == "--goal-current")
      goal_current = static_cast<int>(numbers(value(), 1, a)[0]);
    else if (a == "--robot-ip")
      robot_ip = value();
    else if (a == "--base") {
      const auto v = numbers(value(), 3, a);
      base = Vector3(v[0], v[1], v[2]);
    } else if (a == "--object")
      object = numbers(value(), 4, a);
    else if (a == "--log")
      log_file = value();
    else
      usage("unknown argument '" + a + "'");
  }
  if (task_file.empty() || run_dir.empty()) usage("--task and --run are required");
  try {
    const mujoco::TaskSpec task = mujoco::load_task(task_file);
    const std::filesystem::path dir(run_dir);
    const Pose T_goal =
        pose_from_json(mujoco::read_json(dir / "goal.json").at("T_world_object_goal"));
    const json candidates = mujoco::read_json(dir / "candidates.json").at("candidates");
    const json policy = mujoco::read_json(dir / "policy.json");
    const json& actions = policy.at("actions");
    // Without --candidate: the grasp codex-demo chose for the policy (older runs: the first).
    if (candidate_index < 0) {
      candidate_index = policy.value("chosen_candidate", 0);
      std::cerr << "codex-run-policy: candidate " << candidate_index
                << (policy.contains("chosen_candidate") ? " (the policy's chosen grasp)\n"
                                                        : " (the first)\n");
    }
    if (candidate_index < 0 || candidate_index >= static_cast<int>(candidates.size()))
      usage("--candidate must be in [0, " + std::to_string(candidates.size()) + ")");
    const json& c = candidates[static_cast<std::size_t>(candidate_index)];
    PrimitiveCandidate candidate;
    candidate.T_object_palm = pose_from_json(c.at("T_object_palm"));
    const auto q = c.at("q_motor_order").get<std::vector<double>>();
    candidate.q = Eigen::Map<const Eigen::VectorXd>(q.data(), 16);
    static const std::array<std::string, 4> fingers = {"index", "middle", "ring", "thumb"};
    for (int f = 0; f < 4; ++f)
      if (c.at("actuation_finger").get<std::string>() == fingers[f])
        candidate.actuation_finger = static_cast<LeapFinger>(f);
    const auto a = actions.at(static_cast<std::size_t>(candidate_index))
                       .at("action")
                       .get<std::vector<double>>();
    const Eigen::VectorXd action =
        Eigen::Map<const Eigen::VectorXd>(a.data(), static_cast<Eigen::Index>(a.size()));
    Pose T_object = task.T_world_object_start;
    if (object)
      T_object = make_pose<double>(
          Eigen::AngleAxisd((*object)[3] * std::numbers::pi / 180, Vector3::UnitZ())
              .toRotationMatrix(),
          Vector3((*object)[0], (*object)[1], (*object)[2]));

    std::ofstream log_stream;
    std::ostream* log = &std::cout;
    if (!log_file.empty()) {
      log_stream.open(log_file);
      if (!log_stream) throw Error("cannot write '" + log_file + "'");
      log = &log_stream;
    }
    franka_leap::RobotOptions options;
    if (base) options.ik.T_world_base.translation() = *base;
    // A comfortable start: elbow up, the palm above the table.
    franka_leap::Vector7 q_ready;
    q_ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;

    const auto with_hand = [&](auto& arm) -> int {
      if (dry_run) {
        franka_leap::DryRunHand hand(log);
        hand.start();
        franka_leap::FrankaLeapRobot robot(arm, hand, options);
        return run(robot, task, candidate, action, T_goal, T_object);
      }
      dynamixel::SerialPort port(device, baud);
      dynamixel::DynamixelBus bus(port);
      dynamixel::LeapHandDriverOptions ho;
      ho.goal_current_ma = goal_current;
      dynamixel::LeapHandDriver hand(bus, ho);
      hand.start();
      franka_leap::FrankaLeapRobot robot(arm, hand, options);
      return run(robot, task, candidate, action, T_goal, T_object);
    };
#ifdef CODEX_HAS_LIBFRANKA
    if (!dry_run) {
      if (robot_ip.empty()) usage("--robot-ip is required unless --dry-run");
      franka_leap::FrankaArm arm(robot_ip);
      return with_hand(arm);
    }
#else
    if (!dry_run)
      std::cerr
          << "codex-run-policy: built without libfranka: the arm runs dry (logged, not moved)\n";
#endif
    franka_leap::DryRunArm arm(q_ready, log);
    return with_hand(arm);
  } catch (const std::exception& e) {
    std::cerr << "codex-run-policy: " << e.what() << "\n";
    return 1;
  }
}
