// The run layer's stages over a simulator that is not MuJoCo (the kinematic test double): the
// Analytical baseline's oracle and per-candidate rows, training that writes and resumes its files,
// the deployed policy's file read back by the hardware program's reader, and the run folder's
// refusals (a trained policy is not replaced; a file of another task version is not reused).
#include <codex/run/analytic_stage.hpp>
#include <codex/run/policy_stage.hpp>
#include <codex/run/task_run.hpp>
#include <codex/run/training_stage.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>

#include "../support/kinematic_sim.hpp"

namespace {

using codex::Pose;
using codex::Vector3;
using Sim = codex::testing::KinematicSim;
using KinematicRun = codex::run::TaskRun<Sim, codex::LeapHand>;

// A fresh folder under the system's temporary directory, removed at the end.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("codex_task_run_test_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

// Two candidates on a task the kinematic simulator runs: candidate 0 closes to the posture the
// simulator attaches at, so it carries the object; candidate 1 stays open and never lifts it.
KinematicRun make_run(const std::filesystem::path& dir) {
  KinematicRun r;
  r.task.name = "kinematic_task";
  r.task.fingerprint = "0123456789abcdef";
  r.task.T_world_object_start =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0, 0.05));
  r.task.start_position_noise_m = 0.02;
  r.task.start_yaw_noise_rad = 0.2;
  r.task.actuation.d_act_object = -Vector3::UnitX();
  r.task.actuation.allowed_fingers = {codex::LeapFinger::kIndex};
  // The simulators point to their hand: one that outlives them, shared by the factory's copies.
  const auto hand = std::make_shared<const codex::LeapHand>();
  r.simulation.make = [hand] {
    return Sim(*hand, hand->reference_posture(), codex::LeapFinger::kIndex, -Vector3::UnitX());
  };
  r.simulation.T_world_robot_base =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(-0.4, 0, 0));
  r.dir = dir;
  r.threads = r.training_threads = 2;
  r.settings.environments = 2;
  r.settings.budget = 16;  // two updates of 2 environments x 4 steps
  r.settings.fixed_budget = true;
  r.settings.validation_starts = 2;
  r.task_record = codex::run::provenance_json({r.task.name, r.task.fingerprint});
  return r;
}

std::vector<codex::PrimitiveCandidate> candidates(const codex::LeapHand& hand) {
  codex::PrimitiveCandidate c;
  c.T_object_palm = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY())), Vector3(-0.08, 0, 0.05));
  c.q = hand.reference_posture();
  c.actuation_finger = codex::LeapFinger::kIndex;
  std::vector<codex::PrimitiveCandidate> out = {c, c};
  out[1].q.setZero();
  return out;
}

Pose goal() { return codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0.1, 0.3)); }

TEST(TaskRun, TheAnalyticalStageRanksTheCandidateThatCarriesTheObjectFirst) {
  TempDir tmp("analytic");
  KinematicRun r = make_run(tmp.path);
  const codex::GraspMoveActuatePrimitive primitive(r.hand);
  const auto cands = candidates(r.hand);
  const auto starts = codex::trial_start_poses(r.task, 4, 11);
  codex::run::TaskReport out;
  codex::run::run_analytic_stage(r, primitive, cands, goal(), starts, out);
  // The rows are evaluate()'s over the same trials, candidate by candidate.
  std::vector<codex::Trial> trials;
  for (std::size_t c = 0; c < 2; ++c)
    for (const Pose& s : starts)
      trials.push_back({s, c, Eigen::VectorXd::Zero(codex::PrimitiveActionLayout::kSize)});
  const auto per = codex::summarise_per_candidate(
      codex::evaluate(r.simulation.make, r.task, primitive, cands, goal(), trials, 1), 2);
  ASSERT_EQ(out.analytic_per_candidate.size(), 2u);
  EXPECT_EQ(out.oracle_candidate, codex::best_candidate(per));
  EXPECT_GT(out.analytic_per_candidate[0].lifted, out.analytic_per_candidate[1].lifted);
  EXPECT_EQ(out.oracle_candidate, 0u);
  EXPECT_DOUBLE_EQ(out.analytic_oracle.mean_reward, per[0].mean_reward);
  EXPECT_EQ(out.oracle_trials.size(), starts.size());
  EXPECT_FALSE(out.grasp_per_start);  // no arm
  const auto& json = r.report.at("analytic");
  ASSERT_EQ(json.at("per_candidate").size(), 2u);
  EXPECT_EQ(json.at("per_candidate")[1].at("trials").get<int>(), 4);
  EXPECT_DOUBLE_EQ(json.at("average").at("mean_reward").get<double>(),
                   out.analytic_average.mean_reward);
}

TEST(TaskRun, TrainingWritesItsFilesAndTheDeployedPolicyReadsBack) {
  TempDir tmp("training");
  KinematicRun r = make_run(tmp.path);
  codex::run::open_run_folder(r, false);
  const codex::GraspMoveActuatePrimitive primitive(r.hand);
  const auto cands = candidates(r.hand);
  codex::run::TaskReport out;
  const auto policy = codex::run::run_training_stage(r, primitive, cands, goal(), out);
  ASSERT_TRUE(policy.has_value());
  for (const char* f : {"checkpoint.bin", "training.json", "training.csv", "best_validation.json"})
    EXPECT_TRUE(std::filesystem::exists(tmp.path / f)) << f;
  EXPECT_EQ(out.training_updates, 2);
  EXPECT_EQ(out.training_episodes, 16);
  EXPECT_EQ(out.budget_outcome, "fixed");
  EXPECT_GE(out.best_validation_update, 0);
  EXPECT_EQ(codex::run::read_training_file(tmp.path / "training.json").episodes, 16);

  const auto starts = codex::trial_start_poses(r.task, 3, 5);
  // The policy is reported beside the Analytical rows, so its stage needs them first.
  EXPECT_THROW(codex::run::run_policy_stage(r, primitive, cands, *policy, goal(), starts, out),
               codex::Error);
  codex::run::run_analytic_stage(r, primitive, cands, goal(), starts, out);
  const auto trials =
      codex::run::run_policy_stage(r, primitive, cands, *policy, goal(), starts, out);
  EXPECT_EQ(trials.size(), starts.size());
  EXPECT_LT(out.chosen_candidate, 2u);
  EXPECT_EQ(out.policy.trials, 3);
  const auto file = codex::run::read_policy_file<codex::LeapHand>(tmp.path / "policy.json", cands.size());
  EXPECT_EQ(file.chosen_candidate, std::optional<std::size_t>(out.chosen_candidate));
  EXPECT_EQ(file.network.has_value(), !out.zero_action_tested);
  EXPECT_TRUE(r.report.contains("q3"));
  EXPECT_EQ(r.report.at("training").at("episodes").get<long>(), 16);

  // Resumed with the budget spent, training continues the checkpoint and trains no further.
  r.lock.reset();
  KinematicRun again = make_run(tmp.path);
  again.resume = true;
  codex::run::open_run_folder(again, false);
  codex::run::TaskReport resumed;
  ASSERT_TRUE(codex::run::run_training_stage(again, primitive, cands, goal(), resumed));
  EXPECT_EQ(resumed.training_episodes, 16);
  EXPECT_EQ(resumed.best_validation_update, out.best_validation_update);
}

TEST(TaskRun, AFreshRunDoesNotReplaceATrainedPolicyNorReuseAnotherVersionsFiles) {
  TempDir tmp("folder");
  KinematicRun r = make_run(tmp.path);
  codex::run::open_run_folder(r, false);
  codex::write_file_atomically(tmp.path / "policy.json", "{}\n");
  codex::run::write_json_file(
      tmp.path / "goal.json",
      {{"T_world_object_goal", codex::run::pose_json(goal())},
       {"task", codex::run::provenance_json({r.task.name, "ffffffffffffffff"})}});
  r.lock.reset();
  KinematicRun fresh = make_run(tmp.path);
  EXPECT_THROW(codex::run::open_run_folder(fresh, false), codex::Error);
  EXPECT_NO_THROW(codex::run::open_run_folder(fresh, true));
  fresh.lock.reset();
  // goal.json was made for another version of the task: resuming would recompute the trained
  // policy, which is refused without --overwrite, before anything is written.
  {
    KinematicRun refused = make_run(tmp.path);
    refused.resume = true;
    codex::run::open_run_folder(refused, false);
    try {
      codex::run::record_run_identity(refused, "kinematic_task.json", "floating");
      ADD_FAILURE() << "a resume over a trained policy of another task version was not refused";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("cannot resume: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
    }
    std::ifstream in(tmp.path / "policy.json");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{}\n");
  }
  KinematicRun resumed = make_run(tmp.path);
  resumed.resume = true;
  codex::run::open_run_folder(resumed, true);
  codex::run::record_run_identity(resumed, "kinematic_task.json", "floating");
  EXPECT_FALSE(resumed.resume);
  EXPECT_EQ(resumed.report.at("task").get<std::string>(), "kinematic_task");
  EXPECT_EQ(resumed.task_record.at("robot").get<std::string>(), "floating");
  EXPECT_EQ(resumed.task_record.at("seed").get<std::uint64_t>(), resumed.settings.seed);
  EXPECT_EQ(resumed.run_id.size(), 16u);
  EXPECT_EQ(resumed.task_record.at("run_id").get<std::string>(), resumed.run_id);
}

// The files of one run carry one run id, which a resume keeps; a folder whose files carry two is
// not resumed, and a resume with another seed is not either.
TEST(TaskRun, AResumeKeepsItsRunIdAndRefusesTheFilesOfTwoRunsOrAnotherSeed) {
  TempDir tmp("run_id");
  const auto write = [&](const char* name, const std::string& run_id, std::uint64_t seed) {
    codex::run::write_json_file(
        tmp.path / name, {{"T_world_object_goal", codex::run::pose_json(goal())},
                          {"task", codex::run::provenance_json(
                                       {"kinematic_task", "0123456789abcdef", run_id, seed})}});
  };
  const auto resume = [&](std::uint64_t seed) {
    KinematicRun r = make_run(tmp.path);
    r.settings.seed = seed;
    r.resume = true;
    codex::run::open_run_folder(r, true);
    codex::run::record_run_identity(r, "kinematic_task.json", "floating");
    return std::make_pair(r.resume, r.run_id);
  };
  std::filesystem::create_directories(tmp.path);
  write("goal.json", "00000000000000a1", 1);
  write("candidates.json", "00000000000000a1", 1);
  EXPECT_EQ(resume(1), std::make_pair(true, std::string("00000000000000a1")));
  const auto other_seed = resume(2);
  EXPECT_FALSE(other_seed.first);
  EXPECT_NE(other_seed.second, "00000000000000a1");
  write("candidates.json", "00000000000000b2", 1);
  const auto mixed = resume(1);
  EXPECT_FALSE(mixed.first);
  EXPECT_NE(mixed.second, "00000000000000a1");
  EXPECT_NE(mixed.second, "00000000000000b2");
  // Two runs' files with a file that records no run id between them are still two runs.
  codex::run::write_json_file(
      tmp.path / "candidates.json",
      {{"task", codex::run::provenance_json({"kinematic_task", "0123456789abcdef"})}});
  write("training.json", "00000000000000b2", 1);
  EXPECT_FALSE(resume(1).first);
  EXPECT_NE(codex::run::new_run_id(), codex::run::new_run_id());
}

}  // namespace
