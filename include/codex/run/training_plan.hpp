// Under several ranks (mpirun), what the other ranks need to train with rank 0: the task file and
// rank 0's goal.json and candidates.json as it read them back. Rank 0 runs the pipeline and sends
// the plan when it reaches training; the other ranks wait for it (Communicator::broadcast_idle,
// which does not spin while rank 0 searches, synthesises and evaluates), train, and wait for the
// next task's. An empty plan tells them the run is over. Nothing is sent by a single process.
#pragma once

#include <codex/distributed/communicator.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/run/run_files.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace codex::run {

template <typename Hand>
struct TrainingPlan {
  std::filesystem::path task_file;  // the same path on every machine
  Pose T_world_object_goal = Pose::Identity();
  std::vector<BasicPrimitiveCandidate<Hand>> candidates;  // as read, before the squeeze
};

// Rank 0: the plan of the task whose report holds "goal" and "candidates" (the run files' JSON).
inline void send_training_plan(Communicator& ranks, const std::filesystem::path& task_file,
                               const Json& report) {
  if (!ranks.distributed()) return;
  std::string plan = Json{{"task_file", task_file.string()},
                          {"goal", report.at("goal")},
                          {"candidates", report.at("candidates")}}
                         .dump();
  ranks.broadcast_idle(plan);
}

// Rank 0: no more tasks.
inline void send_end_of_run(Communicator& ranks) {
  if (!ranks.distributed()) return;
  std::string none;
  ranks.broadcast_idle(none);
}

// The other ranks: the next task's plan, validated by the run-file readers as rank 0's files
// are, or nothing when the run is over.
template <typename Hand>
std::optional<TrainingPlan<Hand>> receive_training_plan(Communicator& ranks, const Hand& hand) {
  std::string message;
  ranks.broadcast_idle(message);
  if (message.empty()) return std::nullopt;
  const RunFileReader plan("the training plan (from rank 0)", message);
  TrainingPlan<Hand> out;
  out.task_file = plan.string(plan.member(plan.root(), "", "task_file"), "task_file");
  out.T_world_object_goal =
      read_goal_file(RunFileReader("goal.json (from rank 0)", plan.root().at("goal").dump()))
          .T_world_object_goal;
  out.candidates =
      read_candidates_file(
          RunFileReader("candidates.json (from rank 0)", plan.root().at("candidates").dump()), hand)
          .candidates;
  return out;
}

}  // namespace codex::run
