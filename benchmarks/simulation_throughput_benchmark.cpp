// Simulation throughput of the MuJoCo adapter (issue 19, item 6): grasp-move-actuate episodes per
// second and physics steps per second on spray_plant, with the floating hand (panda:0) and with
// the hand on the Franka Panda (panda:1), on one and two threads (one simulator per thread, as
// training runs them). Each episode resets to a new start and runs the whole primitive with a
// top-down candidate above the bottle carried 15 cm up; "faults" counts episodes the arm ended
// early (an early end would flatter episodes/s, so it must read 0).
#include "pipeline.hpp"

#include <benchmark/benchmark.h>

#include <random>

namespace {

using namespace codex;
using namespace codex::mujoco;

struct Setup {
  TaskSpec task;
  LeapHand hand;
  std::shared_ptr<const MujocoModel> floating, panda;
  BasicPrimitiveCandidate<LeapHand> candidate;
  PrimitiveTask primitive_task;
  Setup() : task(load_task(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "spray_plant.json")) {
    floating = MujocoModel::from_string(scene_mjcf(hand, task), task.mechanism.joint_name);
    panda = MujocoModel::from_string(scene_mjcf(hand, task, SceneRobot::kPanda),
                                     task.mechanism.joint_name);
    candidate.T_object_palm =
        make_pose<double>(Matrix3::Identity(), Vector3(0.0, 0.0, 0.28));  // palm down, above
    candidate.q = Eigen::VectorXd::Constant(16, 0.3);
    candidate.actuation_finger = LeapFinger::kIndex;
    Pose goal = task.T_world_object_start;
    goal.translation().z() += 0.15;
    primitive_task = make_primitive_task(task, goal);
  }
};
const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_PrimitiveEpisodes(benchmark::State& state) {
  const Setup& s = setup();
  const bool arm = state.range(0) != 0;
  MujocoSim sim(arm ? s.panda : s.floating, make_sim_options(s.task));
  const auto primitive = make_primitive(s.hand, s.task);
  StartPoseSampler starts(s.task.T_world_object_start, s.task.start_position_noise_m,
                          s.task.start_yaw_noise_rad);
  std::mt19937_64 gen(1234 + static_cast<std::uint64_t>(state.thread_index()));
  double episodes = 0, steps = 0, faults = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    sim.reset(starts(gen), seed++);
    const auto r = execute_primitive(sim, primitive, s.candidate,
                                     BasicPrimitiveParameters<LeapHand>{}, s.primitive_task);
    benchmark::DoNotOptimize(r.reward.reward);
    episodes += 1;
    steps += std::round(sim.time() / sim.model().timestep());
    faults += r.reward.robot_fault != RobotFault::kNone;
  }
  state.counters["episodes_per_s"] = benchmark::Counter(episodes, benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["faults"] = faults;
}
BENCHMARK(BM_PrimitiveEpisodes)
    ->ArgName("panda")
    ->Arg(0)
    ->Arg(1)
    ->Threads(1)
    ->Threads(2)
    ->UseRealTime()
    ->MinTime(3.0)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
