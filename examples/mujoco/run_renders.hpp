// What a person sees of a task run in MuJoCo: renders of the goal pose, the chosen grasp and the
// first test trial's end, the training curves, and MP4 videos of test trials (successes and
// failures of the policy and of the best Analytical candidate). Rendered after training and
// evaluation, so filming never slows either; a machine without EGL still gets its report (the
// error is recorded instead of the images).
#pragma once

#include "offscreen_renderer.hpp"
#include "pipeline.hpp"
#include "png.hpp"
#include "training_plot.hpp"
#ifdef CODEX_HAS_VIDEO
#include "trial_video.hpp"
#endif

#include <codex/rl/training_log.hpp>
#include <codex/run/run_observer.hpp>
#include <codex/run/task_report.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace codex::mujoco {

// One run's renders: what was run and where its files go.
struct RunRenders {
  const TaskSpec& task;
  std::shared_ptr<const MujocoModel> model;
  std::filesystem::path dir;  // the run folder
  const GraspMoveActuatePrimitive& primitive;
  const std::vector<PrimitiveCandidate>& candidates;
  Pose T_goal;
  const std::vector<Trial>& trials;  // the policy's test trials
  const std::vector<Pose>& starts;   // the test starts
  const run::TaskReport& out;
  const TrainingLog& training_log;
  int videos = 1;  // successes and failures filmed per kind (policy, best Analytical)
  run::RunObserver& observe;
};

inline constexpr int kVideoFps = 30;

namespace detail {

// One camera over the carry, from where the object starts to the goal.
inline CameraView carry_view(const TaskSpec& task, const Pose& T_goal) {
  const Vector3 mid =
      0.5 * (task.T_world_object_start.translation() + T_goal.translation()) + Vector3(0, 0, 0.08);
  return {mid, 0.75, 135, -22};
}

// goal.png, grasp.png, final.png and training.png; their names in the returned JSON.
inline nlohmann::json render_stills(const RunRenders& s, OffscreenRenderer& renderer,
                                    MujocoSim& sim) {
  const TaskSpec& task = s.task;
  const auto& T_goal = s.T_goal;
  const auto& candidates = s.candidates;
  const auto& trials = s.trials;
  const auto& primitive = s.primitive;
  const auto& dir = s.dir;
  const auto& out = s.out;
  nlohmann::json renders;
  const CameraView view = carry_view(task, T_goal);
  const PrimitiveTask primitive_task = make_primitive_task(task, T_goal);
  const RewardParams reward = make_reward_params(task, T_goal);
  sim.place(T_goal, make_sim_options(task).T_world_palm_home,
            Eigen::VectorXd::Zero(LeapHand::kNumJoints));
  write_file_atomically(dir / "goal.png", renderer.render_png(sim.data(), view));
  const PrimitiveCandidate& shown = candidates[out.chosen_candidate];
  sim.place(task.T_world_object_start, task.T_world_object_start * shown.T_object_palm, shown.q);
  write_file_atomically(
      dir / "grasp.png",
      renderer.render_png(sim.data(), {task.T_world_object_start.translation() + Vector3(0, 0, 0.1),
                                       0.5, 135, -22}));
  sim.reset(trials[0].T_world_object_start, trial_reset_seed(0));
  execute_primitive(sim, primitive, candidates[trials[0].candidate],
                    decode_action(trials[0].action), primitive_task, reward);
  write_file_atomically(dir / "final.png", renderer.render_png(sim.data(), view));
  renders = {{"goal", "goal.png"}, {"grasp", "grasp.png"}, {"final", "final.png"}};
  if (!s.training_log.empty()) {
    write_file_atomically(dir / "training.png", training_curves_png(renderer, s.training_log));
    renders["training_curves"] = "training.png";
  }
  return renders;
}

#ifdef CODEX_HAS_VIDEO
// Up to s.videos successes and failures of each kind, the first in test order. A trial is filmed
// by running it again from the same start and reset seed as in evaluation, which is
// deterministic; the video's verdict is checked against the evaluation's.
inline nlohmann::json film_test_trials(const RunRenders& s, OffscreenRenderer& renderer,
                                       MujocoSim& sim) {
  using json = nlohmann::json;
  const auto& trials = s.trials;
  const auto& starts = s.starts;
  const auto& candidates = s.candidates;
  const auto& primitive = s.primitive;
  const CameraView view = carry_view(s.task, s.T_goal);
  const PrimitiveTask primitive_task = make_primitive_task(s.task, s.T_goal);
  const RewardParams reward = make_reward_params(s.task, s.T_goal);
  json videos = json::array();
  if (s.videos <= 0) return videos;
  std::filesystem::create_directories(s.dir / "videos");
  struct Kind {
    const char* name;
    std::string label;
    const std::vector<RewardBreakdown>* results;
    std::function<std::size_t(std::size_t)> candidate;   // of test trial i
    std::function<Eigen::VectorXd(std::size_t)> action;  // of test trial i
    std::size_t first_index;  // of the kind's trials in their evaluate() call
  };
  const std::vector<Kind> kinds = {
      {"policy", "CoDex policy", &s.out.policy_trials,
       [&](std::size_t i) { return trials[i].candidate; },
       [&](std::size_t i) { return trials[i].action; }, 0},
      {"analytical_best",
       "Analytical, best candidate (" + std::to_string(s.out.oracle_candidate) + ")",
       &s.out.oracle_trials, [&](std::size_t) { return s.out.oracle_candidate; },
       [](std::size_t) { return Eigen::VectorXd::Zero(PrimitiveActionLayout::kSize).eval(); },
       s.out.oracle_candidate * starts.size()}};
  s.observe.begin("trial videos", 4L * s.videos);
  long filmed = 0;
  for (const Kind& k : kinds) {
    for (const bool want_success : {true, false}) {
      int n = 0;
      for (std::size_t i = 0; i < k.results->size() && n < s.videos; ++i) {
        if ((*k.results)[i].success != want_success) continue;
        ++n;
        char name[96];
        std::snprintf(name, sizeof(name), "%s_%s_trial%02zu", k.name,
                      want_success ? "success" : "failure", i);
        const std::string file = std::string("videos/") + name + ".mp4";
        sim.reset(starts[i], trial_reset_seed(k.first_index + i));
        const std::size_t c = k.candidate(i);
        const std::string label = std::string(k.name) == "policy"
                                      ? k.label + ", candidate " + std::to_string(c)
                                      : k.label;
        const auto f =
            film_trial(renderer, sim, view, s.dir / file,
                       label + ", test trial " + std::to_string(i), primitive, candidates[c],
                       decode_action(k.action(i)), primitive_task, reward, kVideoFps);
        const std::string poster = std::string("videos/") + name + ".png";
        write_file_atomically(s.dir / poster,
                              encode_png(f.last_frame, renderer.width(), renderer.height()));
        const bool same = f.episode.reward.success == want_success;
        if (!same)
          s.observe.warning("warning: " + file + " ended differently from its evaluation trial");
        videos.push_back({{"file", file},
                          {"poster", poster},
                          {"kind", k.name},
                          {"label", label},
                          {"trial", i},
                          {"candidate", c},
                          {"success", f.episode.reward.success},
                          {"verdict", trial_verdict(f.episode.reward)},
                          {"matches_evaluation", same},
                          {"frames", f.frames},
                          {"fps", kVideoFps}});
        s.observe.show(++filmed, "");
      }
    }
  }
  s.observe.finish(std::to_string(filmed) + " videos in " + (s.dir / "videos").string());
  return videos;
}
#endif

}  // namespace detail

// Every render of the run (none when rendering fails: the error instead), as report.json's
// "renders" section holds them.
inline nlohmann::json render_run(const RunRenders& s) {
  nlohmann::json renders = nlohmann::json::object();
  try {
    OffscreenRenderer renderer(s.model->get());
    MujocoSim sim(s.model, make_sim_options(s.task));
    renders = detail::render_stills(s, renderer, sim);
#ifdef CODEX_HAS_VIDEO
    renders["videos"] = detail::film_test_trials(s, renderer, sim);
#else
    if (s.videos > 0)
      s.observe.warning(
          "no videos: this build has no FFmpeg (install libavcodec-dev "
          "libavformat-dev libswscale-dev and rebuild)");
#endif
  } catch (const Error& e) {
    s.observe.warning(std::string("no renders: ") + e.what());
    renders["error"] = e.what();
  }
  return renders;
}

}  // namespace codex::mujoco
