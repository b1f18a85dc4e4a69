// Stage 1 of a task run with a vision-language scorer: the goal pose T* by VLM-CEM (the paper's
// Algorithm 1), candidate poses rendered in MuJoCo and scored (with the "vlm" proposer, also
// proposed) by any OpenAI-compatible server. goal.json is written as the geometric stage writes it
// (codex/run/goal_stage.hpp), with the model, the endpoint and every pose asked.
#pragma once

#include "mujoco_imager.hpp"

#include <codex/io/progress_bar.hpp>
#include <codex/io/utf8.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/task_report.hpp>
#include <codex/run/task_run.hpp>
#include <codex/task/goal_search.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace codex::vlm {

using Json = nlohmann::json;

struct VlmGoalSettings {
  std::string url, model;         // empty: CODEX_VLM_URL / CODEX_VLM_MODEL from the environment
  double timeout_s = 60;          // per request attempt
  std::filesystem::path prompts;  // score_pose.txt, propose_poses.txt
  std::string proposer = "cem";   // cem (VLM-CEM's Gaussian CEM), pivot, vlm
  std::uint64_t seed = 1;
  double cem_covariance_momentum = 0.5;
  const std::atomic<bool>* cancel = nullptr;  // set: the requests in flight are aborted
};

namespace detail {

// The client's options: the environment's, overridden by the settings.
inline ChatOptions vlm_chat_options(const VlmGoalSettings& s) {
  ChatOptions co = ChatOptions::from_environment();
  if (!s.url.empty()) co.base_url = s.url;
  if (!s.model.empty()) co.model = s.model;
  co.seed = static_cast<int>(s.seed % 2147483647);
  co.timeout = std::chrono::milliseconds(std::lround(1000 * s.timeout_s));
  co.cancel = s.cancel;
  return co;
}

// Refused with the reason when the client's server does not answer.
inline void require_reachable(const ChatClient& client) {
  const auto wait = std::min(client.options().timeout, std::chrono::milliseconds(10000));
  if (const auto why = client.unreachable(wait))
    throw Error("--scorer vlm: " + *why +
                " (start the server first, or give --vlm-url; see README.md)");
}

// Why a pose is not sent to the VLM: the object's lowest point below the table.
inline std::optional<std::string> below_table(const GeometricTaskScorer& geometry, const Pose& T) {
  const double below = geometry.terms(T).height_m - geometry.params().min_height_m;
  if (below > 0)
    return "the object's lowest point is " + run::three_digits(1000 * below) +
           " mm below the table";
  return std::nullopt;
}

// The search itself, with the settings' proposer (the paper's N = 6 rounds of K = 10).
inline SearchResult<Pose> search_with_vlm(ChatClient& client, VlmPoseScorer& scorer,
                                          const mujoco::TaskSpec& task, const VlmGoalSettings& s,
                                          const VlmTaskText& text) {
  const auto t0 = std::chrono::steady_clock::now();
  GoalSearchSettings gs;
  gs.seed = s.seed;
  gs.rounds = 6;
  gs.proposals_per_round = 10;
  gs.cem_covariance_momentum = s.cem_covariance_momentum;
  const Pose anchor = goal_anchor(task, gs);
  io::ProgressBar bar("goal pose (VLM)    ", gs.rounds);
  const auto progress = [&](int round, int) { bar.show(round, ""); };
  SearchResult<Pose> result;
  if (s.proposer == "vlm") {
    VlmPoseProposer proposer(client, text, read_prompt(s.prompts / "propose_poses.txt"),
                             0.5 * (task.T_world_object_start.translation() + task.p_tgt_world));
    result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
  } else if (s.proposer == "pivot") {
    auto proposer = make_pivot_goal_proposer(anchor, gs);
    result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
  } else {
    Se3GaussianProposer proposer = make_goal_proposer(anchor, gs);
    result = search_goal_pose_with(anchor, proposer, scorer, gs, progress);
  }
  int failures = 0;
  for (const auto& h : result.history) failures += !h.ok();
  bar.finish((result.found_valid ? "best score " + run::three_digits(result.best.score.value)
                                 : "no valid score") +
             ", " + std::to_string(failures) + " failed of " +
             std::to_string(result.history.size()) + ", " +
             run::three_digits(run::seconds_since(t0)) + " s");
  return result;
}

// goal.json's record of a VLM search.
inline Json vlm_goal_record(const SearchResult<Pose>& result, const Pose& T_goal,
                            const Json& task_record, const VlmGoalSettings& s,
                            const ChatClient& client, double seconds) {
  Json warnings = Json::array(), history = Json::array();
  if (!result.found_valid)
    warnings.push_back(
        "the VLM scored no pose validly: the goal is the anchor pose, not a searched one");
  int failures = 0;
  for (const auto& h : result.history) {
    failures += !h.ok();
    history.push_back({{"round", h.round},
                       {"pose", run::pose_json(h.candidate)},
                       {"score", h.ok() ? Json(h.score.value) : Json(nullptr)},
                       {"failure", io::sanitize_utf8(h.score.failure)}});
  }
  return {{"T_world_object_goal", run::pose_json(T_goal)},
          {"task", task_record},
          {"scorer", "vlm"},
          {"proposer", s.proposer},
          {"model", client.options().model},
          {"endpoint", client.endpoint()},
          {"score", result.found_valid ? Json(result.best.score.value) : Json(nullptr)},
          {"failures", failures},
          {"evaluations", result.history.size()},
          {"history", history},
          {"warnings", warnings},
          {"fallback_to_anchor", !result.found_valid},
          {"seconds", seconds}};
}

}  // namespace detail

// The goal pose of `task` in `model`'s scene, written to goal_file; warnings go to `observe`. An
// interrupted search saves nothing; with no pose scored validly the goal is the search's anchor
// (goal.json says so), which must not put the object into the table either.
inline Pose run_vlm_goal_stage(std::shared_ptr<const mujoco::MujocoModel> model,
                               const mujoco::TaskSpec& task, const Json& task_record,
                               const VlmGoalSettings& s, const std::filesystem::path& goal_file,
                               run::RunObserver& observe) {
  const auto t0 = std::chrono::steady_clock::now();
  ChatClient client(detail::vlm_chat_options(s));
  detail::require_reachable(client);
  MujocoPoseImager imager(std::move(model), task);
  const VlmTaskText text{task.description, task.target_name, task.p_tgt_world};
  VlmPoseScorer scorer(client, text, std::ref(imager), read_prompt(s.prompts / "score_pose.txt"));
  const GeometricTaskScorer geometry = make_geometric_scorer(task);
  scorer.set_pose_check([&](const Pose& T) { return detail::below_table(geometry, T); });
  const SearchResult<Pose> result = detail::search_with_vlm(client, scorer, task, s, text);
  if (s.cancel && *s.cancel)
    throw Error("interrupted during the VLM goal-pose search: nothing of it was saved (" +
                std::to_string(result.history.size()) + " poses asked); run again to redo it");
  const Pose T_goal = result.best.candidate;
  if (!result.found_valid) {
    if (const auto why = detail::below_table(geometry, T_goal))
      throw Error("the VLM scored no pose validly and the anchor pose is unusable: " + *why);
    observe.warning("the VLM scored no pose validly (see goal.json); the goal is the anchor pose");
  }
  run::write_json_file(goal_file, detail::vlm_goal_record(result, T_goal, task_record, s, client,
                                                          run::seconds_since(t0)));
  return T_goal;
}

}  // namespace codex::vlm
