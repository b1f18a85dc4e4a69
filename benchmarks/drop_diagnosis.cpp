// Where and why the tool drops: runs the Analytical execution (zero residual) of every candidate of
// a codex-demo run folder from randomised starts (drawn as the evaluation draws them, physics
// randomisation included), once with the hand on the simulated Panda and once with the floating
// hand, the same starts and physics draws for both, and records for every trial:
//   - where the grasp was lost: during the close (the object moved in the hand past the drop
//     threshold before the carry), or in the carry, by when (the lift at its start, the transit,
//     the press at the goal), from the in-hand shift measured at every physics step;
//   - how the palm moved: how far it moved while the fingers closed (it should stand still), and
//     the palm's largest speed and acceleration in the carry before the drop (finite differences
//     over 10 ms), which the floating hand's mocap and the arm's impedance give differently.
//   - where the close left the acting fingertip, from the actuation point (along d_act and across),
//     and how far the object had moved in the hand when the press began (the press aims where the
//     close left the actuation point in the hand);
//   - when the mechanism first passed its actuation threshold, in which stage, and which bodies
//     touched the mechanism at that step: an early actuation (before the press) names the hand's
//     link that pushed it.
// Not a timing benchmark; it is how issue 56's drops and early actuations are measured.
//
//   drop_diagnosis TASK_FILE RUN_DIR [TRIALS] [--arm-only] [--point-to-point] [--policy]
// --policy: the run's policy (policy.json: its network's action for each start, or its fixed
// actions) with its chosen candidate only, instead of every candidate's zero residual.
// --without=palm|joints|pregrasp (with --policy): that part of the policy's action set to the
// zero action's (the palm's pose residual, the joint offsets of the close, the pre-grasp closure),
// to see which part does what.
// --squeeze-depth=M: the close squeezes M past the surface (SqueezeOptions::depth_m, 0.01).
// --point-to-point: the arm's motion shaper takes each palm target point-to-point, as before the
// stream's speed was fed forward (MujocoSimOptions::arm_streamed_targets off; the planned motions'
// time scale stays).
#include "pipeline.hpp"

#include <codex/run/run_files.hpp>
#include <codex/task/task_squeeze.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <string>
#include <vector>

using namespace codex;
using namespace codex::mujoco;

namespace {

struct TrialRecord {
  bool success = false, dropped = false, fault = false, actuated = false;
  std::string lost;  // "", "close", "lift", "transit", "press"
  double palm_move_in_close_m = 0, close_shift_m = 0, approach_shift_m = 0;
  double peak_speed = 0, peak_accel = 0;
  // How far the palm was from its commanded pose: the largest in the approach, and when the close
  // began (the arm lags its targets; the mocap does not).
  double approach_lag_m = 0, lag_at_close_m = 0;
  // The object's in-hand shift since the carry began, when the move ended and the press began
  // (the press aims where the close left the actuation point in the hand); -1: not reached.
  double shift_at_press_m = -1;
  // Where the acting fingertip was when the carry began, from the actuation point: along d_act
  // (> 0: past it, < 0: behind it) and across d_act (m); NaN without an acting finger.
  double tip_along_d_act_m = std::nan(""), tip_across_d_act_m = std::nan("");
  bool early_actuation = false;
  // Where the mechanism first passed its threshold ("" if never) and the bodies touching it then.
  std::string actuation_stage, actuation_touched_by;
};

struct Tally {
  int n = 0, success = 0, dropped = 0, fault = 0, actuated = 0, early = 0;
  int reached_press = 0, shifted_1cm_at_press = 0;  // trials whose carry reached the press
  double shift_at_press_m = 0;
  int tips = 0, tips_level_or_past = 0;  // acting tip level with p_act or past it after the close
  double tip_along_m = 0, tip_across_m = 0;
  std::map<std::string, int> lost;
  std::map<std::string, int> early_by;  // early actuations by stage and the bodies touching
  double palm_move_in_close_m = 0, close_shift_m = 0, approach_shift_m = 0, peak_accel = 0,
         peak_speed = 0, approach_lag_m = 0, lag_at_close_m = 0;
  void add(const TrialRecord& r) {
    ++n;
    success += r.success, dropped += r.dropped, fault += r.fault, actuated += r.actuated;
    if (!r.lost.empty()) ++lost[r.lost];
    if (std::isfinite(r.tip_along_d_act_m)) {
      ++tips;
      tip_along_m += r.tip_along_d_act_m, tip_across_m += r.tip_across_d_act_m;
      tips_level_or_past += r.tip_along_d_act_m > -0.002;
    }
    if (r.shift_at_press_m >= 0) {
      ++reached_press;
      shift_at_press_m += r.shift_at_press_m;
      shifted_1cm_at_press += r.shift_at_press_m > 0.01;
    }
    if (r.early_actuation) {
      ++early;
      ++early_by[r.actuation_stage + " (" + r.actuation_touched_by + ")"];
    }
    palm_move_in_close_m += r.palm_move_in_close_m, close_shift_m += r.close_shift_m;
    approach_shift_m += r.approach_shift_m, peak_accel += r.peak_accel;
    peak_speed += r.peak_speed;
    approach_lag_m += r.approach_lag_m, lag_at_close_m += r.lag_at_close_m;
  }
  void print(const char* robot) const {
    const double k = n > 0 ? 1.0 / n : 0.0;
    std::printf("  %-8s success %2d/%d, dropped %2d, arm faults %2d, actuated %2d | lost:", robot,
                success, n, dropped, fault, actuated);
    for (const char* where : {"close", "lift", "transit", "press"})
      std::printf(" %s %d", where, lost.count(where) ? lost.at(where) : 0);
    std::printf(" | mean: palm lag in approach %.1f mm, at close %.1f mm, palm moved in close "
                "%.1f mm, object shift in close %.1f mm, approach push %.1f mm, carry peak speed "
                "%.2f m/s, peak accel %.1f m/s^2\n",
                1e3 * k * approach_lag_m, 1e3 * k * lag_at_close_m,
                1e3 * k * palm_move_in_close_m, 1e3 * k * close_shift_m,
                1e3 * k * approach_shift_m, k * peak_speed, k * peak_accel);
    if (tips > 0)
      std::printf(
          "           after the close: the acting tip %.1f mm along d_act from p_act and "
          "%.1f mm across it on average; level with it or past it in %d of %d\n",
          1e3 * tip_along_m / tips, 1e3 * tip_across_m / tips, tips_level_or_past, tips);
    if (reached_press > 0)
      std::printf(
          "           at the press: in-hand shift since the carry began %.1f mm on "
          "average, over 1 cm in %d of the %d trials that got there\n",
          1e3 * shift_at_press_m / reached_press, shifted_1cm_at_press, reached_press);
    if (early > 0) {
      std::printf("           early actuations %d:", early);
      for (const auto& [where, count] : early_by) std::printf(" %d in %s;", count, where.c_str());
      std::printf("\n");
    }
  }
};

// The bodies in contact with the mechanism's body now, by name ("fingertip_2, palm").
std::string bodies_touching_mechanism(const MujocoSim& sim) {
  const mjModel* m = sim.m();
  const mjData* d = sim.data();
  const int mechanism = sim.model().mechanism_body;
  std::vector<std::string> names;
  for (int i = 0; i < d->ncon; ++i) {
    const int b1 = m->geom_bodyid[d->contact[i].geom1], b2 = m->geom_bodyid[d->contact[i].geom2];
    if (b1 != mechanism && b2 != mechanism) continue;
    const char* name = mj_id2name(m, mjOBJ_BODY, b1 == mechanism ? b2 : b1);
    const std::string n = name ? name : "?";
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "nothing" : out;
}

template <typename Candidate>
TrialRecord run_trial(MujocoSim& sim, const GraspMoveActuatePrimitive& primitive,
                      const Candidate& candidate, const BasicPrimitiveParameters<LeapHand>& params,
                      const PrimitiveTask& ptask, const RewardParams& reward, const Pose& start,
                      std::uint64_t seed) {
  sim.reset(start, seed);
  TrialRecord rec;
  PrimitiveStage stage = PrimitiveStage::kPreContact;
  Pose palm_at_close = Pose::Identity(), T_palm_object_carry = Pose::Identity();
  bool closing = false, carrying = false, lost = false;
  double carry_start_s = 0;
  const double move_s = primitive.timing().move_s;
  std::deque<std::pair<double, Vector3>> palm_history;  // (time, position), the last 10 ms
  Vector3 last_velocity = Vector3::Zero();
  double last_velocity_t = -1;
  sim.set_step_observer([&](double t) {
    if (rec.actuation_stage.empty() && sim.mechanism_displacement() >= reward.actuation_threshold) {
      rec.actuation_stage = primitive_stage_name(stage);
      rec.actuation_touched_by = bodies_touching_mechanism(sim);
    }
    const Pose palm = sim.palm_pose();
    if (stage == PrimitiveStage::kClose) {
      if (!closing) closing = true, palm_at_close = palm;
      rec.palm_move_in_close_m = std::max(
          rec.palm_move_in_close_m, (palm.translation() - palm_at_close.translation()).norm());
    }
    if (stage != PrimitiveStage::kMoveAndActuate || lost) return;
    const Pose o = sim.object_pose();
    if (!carrying) {
      carrying = true;
      carry_start_s = t;
      T_palm_object_carry = inverse(palm) * o;
      // Where the close left the acting fingertip, from the actuation point: along d_act (> 0:
      // past it) and across it.
      if (candidate.actuation_finger) {
        auto state = primitive.hand().tree().make_state();
        primitive.hand().tree().forward_kinematics(sim.joint_positions(), palm, state);
        const Vector3 tip =
            fingertip_position(primitive.hand(), state, *candidate.actuation_finger);
        const Vector3 from = tip - o * ptask.p_act_object;
        const Vector3 d = (o.linear() * ptask.d_act_object).normalized();
        rec.tip_along_d_act_m = from.dot(d);
        rec.tip_across_d_act_m = (from - from.dot(d) * d).norm();
      }
    }
    palm_history.emplace_back(t, palm.translation());
    while (palm_history.size() > 1 && t - palm_history.front().first > 0.0101)
      palm_history.pop_front();
    if (palm_history.size() > 1 && t - palm_history.front().first > 0.0099) {
      const Vector3 v = (palm_history.back().second - palm_history.front().second) /
                        (t - palm_history.front().first);
      rec.peak_speed = std::max(rec.peak_speed, v.norm());
      if (last_velocity_t >= 0 && t - last_velocity_t >= 0.0099) {
        rec.peak_accel =
            std::max(rec.peak_accel, (v - last_velocity).norm() / (t - last_velocity_t));
        last_velocity = v, last_velocity_t = t;
      } else if (last_velocity_t < 0) {
        last_velocity = v, last_velocity_t = t;
      }
    }
    const double shift =
        in_hand_shift(T_palm_object_carry, inverse(palm) * o, reward.rotation_length_m);
    if (rec.shift_at_press_m < 0 && t - carry_start_s >= move_s) rec.shift_at_press_m = shift;
    if (shift > reward.drop_shift_m) {
      lost = true;
      const double f = (t - carry_start_s) / move_s;
      rec.lost = f < 0.25 ? "lift" : f <= 1.0 ? "transit" : "press";
    }
  });
  // Called before the backend advances to t: the palm is where the previous target left it.
  Pose commanded = Pose::Identity();
  bool have_commanded = false;
  const auto on_target = [&](const PrimitiveTarget& t) {
    if (have_commanded && !sim.robot_fault().any()) {
      const double lag = (sim.palm_pose().translation() - commanded.translation()).norm();
      if (t.stage == PrimitiveStage::kApproach || (stage == PrimitiveStage::kApproach &&
                                                   t.stage == PrimitiveStage::kClose))
        rec.approach_lag_m = std::max(rec.approach_lag_m, lag);
      if (stage == PrimitiveStage::kApproach && t.stage == PrimitiveStage::kClose)
        rec.lag_at_close_m = lag;
    }
    if (std::getenv("CODEX_DIAGNOSIS_TRACE"))
      std::printf("      t %.2f stage %d palm lag %.1f mm, joint error %.3f rad, palm z %.3f\n",
                  t.time_s, static_cast<int>(t.stage),
                  1e3 * (sim.palm_pose().translation() - commanded.translation()).norm(),
                  (sim.arm_target() - sim.arm_joint_positions()).cwiseAbs().maxCoeff(),
                  sim.palm_pose().translation().z());
    stage = t.stage;
    commanded = t.T_world_palm;
    have_commanded = true;
  };
  const auto r = execute_primitive(sim, primitive, candidate, params, ptask, reward, on_target);
  sim.set_step_observer({});
  rec.success = r.reward.success;
  rec.dropped = r.reward.dropped;
  rec.fault = sim.robot_fault().any();
  rec.actuated = r.reward.actuated;
  rec.early_actuation = r.reward.early_actuation;
  rec.close_shift_m = r.measurements.grasp_shift_during_close_m;
  rec.approach_shift_m = r.measurements.approach_shift_m;
  if (rec.close_shift_m > reward.drop_shift_m) rec.lost = "close";
  return rec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) == "--help") {
    std::cout << "usage: drop_diagnosis TASK_FILE RUN_DIR [TRIALS] [--arm-only] "
                 "[--point-to-point] [--policy [--without=palm|joints|pregrasp]] "
                 "[--squeeze-depth=M]\n"
                 "Runs every candidate of RUN_DIR (goal.json, candidates.json) with the zero\n"
                 "residual from TRIALS randomised starts (default 20), on the simulated Panda and\n"
                 "on the floating hand, and tells where each trial lost the tool (close, lift,\n"
                 "transit, press), how the palm moved, and what pushed the mechanism when it\n"
                 "fired before the press. --policy: the run's policy (policy.json) with its\n"
                 "chosen candidate instead, --without one part of its action. --point-to-point:\n"
                 "the arm takes each palm target point-to-point instead of as a stream.\n";
    return argc < 3 ? 1 : 0;
  }
  try {
    const TaskSpec task = load_task(argv[1]);
    const std::filesystem::path dir = argv[2];
    int trials = 20;
    if (argc > 3) {
      char* end = nullptr;
      const long n = std::strtol(argv[3], &end, 10);
      if (*argv[3] == '\0' || *end != '\0' || n < 1 || n > 100000)
        throw std::invalid_argument(std::string("TRIALS '") + argv[3] +
                                    "': give a whole number of starts from 1 to 100000");
      trials = static_cast<int>(n);
    }
    bool arm_only = false, point_to_point = false, policy_mode = false;
    std::string without;  // --without: the part of the policy's action left out
    SqueezeOptions squeeze;
    for (int a = 4; a < argc; ++a) {
      const std::string flag = argv[a];
      if (flag == "--arm-only")
        arm_only = true;
      else if (flag == "--point-to-point")
        point_to_point = true;
      else if (flag == "--policy")
        policy_mode = true;
      else if (flag.rfind("--without=", 0) == 0) {
        without = flag.substr(10);
        if (without != "palm" && without != "joints" && without != "pregrasp")
          throw std::invalid_argument("--without='" + without + "': give palm, joints or pregrasp");
      } else if (flag.rfind("--squeeze-depth=", 0) == 0) {
        const std::string value = flag.substr(16);
        char* end = nullptr;
        squeeze.depth_m = std::strtod(value.c_str(), &end);
        if (value.empty() || *end != '\0' || !(squeeze.depth_m >= 0.0 && squeeze.depth_m < 0.1))
          throw std::invalid_argument("--squeeze-depth='" + value +
                                      "': give metres in [0, 0.1), e.g. --squeeze-depth=0.02");
      } else
        throw std::invalid_argument("unknown option '" + flag + "' (see --help)");
    }
    const LeapHand hand;
    const Pose T_goal = run::read_goal_file(dir / "goal.json").T_world_object_goal;
    const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
    const auto candidates = with_squeeze(
        task, primitive, run::read_candidates_file(dir / "candidates.json", hand).candidates,
        squeeze);
    // What acts: every candidate's zero residual, or the run's policy with its chosen grasp.
    std::vector<std::size_t> run_candidates;
    TrialPolicy policy = fixed_actions(std::vector<Eigen::VectorXd>(
        candidates.size(), Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize)));
    if (policy_mode) {
      const auto file = run::read_policy_file<LeapHand>(dir / "policy.json", candidates.size());
      policy = file.network ? observing_policy(*file.network, candidates, file.T_world_robot_base)
                            : fixed_actions(file.actions);
      run_candidates.push_back(file.chosen_candidate.value_or(0));
    } else {
      for (std::size_t c = 0; c < candidates.size(); ++c) run_candidates.push_back(c);
    }
    if (!without.empty() && !policy_mode)
      throw std::invalid_argument(
          "--without needs --policy (the zero action has nothing to "
          "leave out)");
    const auto act = [&](std::size_t c, const Pose& start) {
      BasicPrimitiveParameters<LeapHand> p = decode_action<LeapHand>(policy(c, start));
      const BasicPrimitiveParameters<LeapHand> zero =
          decode_action<LeapHand>(Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize));
      if (without == "palm") {
        p.delta_T_hand = zero.delta_T_hand;
        p.delta_translation = zero.delta_translation;
        p.delta_rotation = zero.delta_rotation;
      } else if (without == "joints") {
        p.delta_j_grasp = zero.delta_j_grasp;
      } else if (without == "pregrasp") {
        p.p_pregrasp = zero.p_pregrasp;
      }
      return p;
    };
    const PrimitiveTask ptask = make_primitive_task(task, T_goal);
    const RewardParams reward = make_reward_params(task, T_goal);
    const auto starts = trial_start_poses(task, trials, 20261222);
    std::vector<SceneRobot> robots{SceneRobot::kPanda};
    if (!arm_only) robots.push_back(SceneRobot::kFloatingHand);
    std::map<SceneRobot, Tally> totals;
    std::map<SceneRobot, std::unique_ptr<MujocoSim>> sims;
    for (SceneRobot robot : robots) {
      const auto model = MujocoModel::from_string(scene_mjcf(hand, task, robot),
                                                  task.mechanism.joint_name);
      MujocoSimOptions options = make_sim_options(task);
      options.arm_streamed_targets = !point_to_point;
      sims[robot] = std::make_unique<MujocoSim>(model, options);
    }
    for (std::size_t c : run_candidates) {
      std::printf("candidate %zu%s%s\n", c, policy_mode ? ", the policy's" : "",
                  without.empty() ? "" : (" without its " + without + " residual").c_str());
      for (SceneRobot robot : robots) {
        Tally tally;
        for (int k = 0; k < trials; ++k) {
          const Pose& start = starts[static_cast<std::size_t>(k)];
          const TrialRecord r =
              run_trial(*sims[robot], primitive, candidates[c], act(c, start), ptask, reward, start,
                        1000 + static_cast<std::uint64_t>(k));
          if (std::getenv("CODEX_DIAGNOSIS_VERBOSE"))
            std::printf(
                "    [%s %d] lost %s, palm in close %.1f mm, shift in close %.1f mm, "
                "peak accel %.1f, mechanism fired %s%s%s\n",
                scene_robot_name(robot), k, r.lost.empty() ? "-" : r.lost.c_str(),
                1e3 * r.palm_move_in_close_m, 1e3 * r.close_shift_m, r.peak_accel,
                r.actuation_stage.empty() ? "never" : ("in " + r.actuation_stage).c_str(),
                r.actuation_stage.empty() ? "" : ", touched by ", r.actuation_touched_by.c_str());
          tally.add(r);
          totals[robot].add(r);
        }
        tally.print(scene_robot_name(robot));
      }
    }
    std::printf("all candidates\n");
    for (SceneRobot robot : robots) totals[robot].print(scene_robot_name(robot));
  } catch (const std::exception& e) {
    std::cerr << "drop_diagnosis: " << message_for_program(e) << "\n";
    return 1;
  }
}
