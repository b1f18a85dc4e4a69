// Renders a candidate goal pose of a task's object in its MuJoCo scene from several views, as PNG
// bytes for the VLM: the object placed at the pose (the hand out of the way at its home pose).
#pragma once

#include "offscreen_renderer.hpp"
#include "pipeline.hpp"
#include "vlm_search.hpp"

namespace codex::vlm {

class MujocoPoseImager {
 public:
  MujocoPoseImager(std::shared_ptr<const mujoco::MujocoModel> model, const mujoco::TaskSpec& task)
      : model_(std::move(model)),
        sim_(model_, mujoco::make_sim_options(task)),
        renderer_(model_->get()) {
    const Vector3 centre =
        0.5 * (task.T_world_object_start.translation() + task.p_tgt_world) + Vector3(0, 0, 0.08);
    views = {{centre, 0.8, 135, -25}, {centre, 0.8, 45, -25}, {centre, 0.9, 90, -70}};
  }

  std::vector<mujoco::CameraView> views;

  std::vector<std::string> operator()(const Pose& T_world_object) {
    sim_.reset(T_world_object, 0);
    std::vector<std::string> out;
    for (const auto& v : views) out.push_back(renderer_.render_png(sim_.data(), v));
    return out;
  }

 private:
  std::shared_ptr<const mujoco::MujocoModel> model_;
  mujoco::MujocoSim sim_;
  mujoco::OffscreenRenderer renderer_;
};

}  // namespace codex::vlm
