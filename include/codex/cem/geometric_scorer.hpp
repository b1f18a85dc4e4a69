// The geometric task scorer: codex's embedded default for the global constraint where no VLM is
// available. It scores an object goal pose T_world_object by five costs (each reported):
//   aim          angle between the function direction and the direction from p_fnc to p_tgt (rad)
//   standoff     how far |p_tgt - p_fnc| lies outside [standoff_min_m, standoff_max_m] (m)
//   height       how far the object's lowest hull point is below table_height_m + min_height_m (m)
//   clearance    how far any hull point comes closer than min_clearance_m to a scene box (m)
//   displacement translation from the start pose (m) plus rotation_length_m x rotation angle (rad)
// score = -(sum of weight_i * cost_i), so 0 is a pose that violates nothing and has not moved.
// The object is represented by hull points in its own frame (e.g. bounding-box corners or mesh
// vertices): height and clearance are exact for those points and approximate for the shape between.
#pragma once

#include <codex/cem/anchor.hpp>
#include <codex/cem/search.hpp>
#include <codex/geometry/scene_box.hpp>

#include <span>
#include <vector>

namespace codex {

struct GeometricTask {
  FunctionalFrame frame;
  Vector3 p_tgt_world = Vector3::Zero();
  Pose T_world_object_start = Pose::Identity();
  double table_height_m = 0.0;
  std::vector<Vector3> hull_points_object;  // at least one
  std::vector<SceneBox> scene_boxes;        // world frame: the target object, other clutter
};

struct GeometricScorerParams {
  double standoff_min_m = 0.10, standoff_max_m = 0.25;
  double min_height_m = 0.02;      // wanted clearance of the lowest hull point above the table
  double min_clearance_m = 0.02;   // wanted clearance of every hull point from every scene box
  double rotation_length_m = 0.1;  // converts displacement rotation to metres
  // Weights of the costs (per radian for aim, per metre for the others).
  double w_aim = 1.0, w_standoff = 10.0, w_height = 20.0, w_clearance = 20.0, w_displacement = 0.5;
};

struct GeometricScoreTerms {
  double aim_rad = 0.0, standoff_m = 0.0, height_m = 0.0, clearance_m = 0.0, displacement_m = 0.0;
  double score = 0.0;
};

// Signed distance from a point to a box (negative inside), world frame.
inline double signed_distance_to_box(const SceneBox& box, const Vector3& p_world) {
  const Vector3 q = (inverse(box.T_frame_box) * p_world).cwiseAbs() - box.half_extents_m;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

class GeometricTaskScorer {
 public:
  GeometricTaskScorer(GeometricTask task, GeometricScorerParams params = {})
      : task_(std::move(task)), params_(params) {
    require_rigid("GeometricTask::T_world_object_start", task_.T_world_object_start);
    detail::require_unit("GeometricTask::frame.d_fnc_object", task_.frame.d_fnc_object);
    detail::require_finite("GeometricTask::frame.p_fnc_object", task_.frame.p_fnc_object);
    detail::require_finite("GeometricTask::p_tgt_world", task_.p_tgt_world);
    detail::require_finite("GeometricTask::table_height_m", task_.table_height_m);
    if (task_.hull_points_object.empty())
      throw Error("GeometricTask::hull_points_object must hold at least one point");
    for (std::size_t i = 0; i < task_.hull_points_object.size(); ++i)
      detail::require_finite("GeometricTask::hull_points_object[" + std::to_string(i) + "]",
                             task_.hull_points_object[i]);
    for (std::size_t i = 0; i < task_.scene_boxes.size(); ++i)
      require_rigid("GeometricTask::scene_boxes[" + std::to_string(i) + "].T_frame_box",
                    task_.scene_boxes[i].T_frame_box);
    if (!(params_.standoff_min_m >= 0.0 && params_.standoff_max_m >= params_.standoff_min_m))
      throw Error("GeometricScorerParams: need 0 <= standoff_min_m <= standoff_max_m");
  }

  // Every cost term and the score of one goal pose.
  GeometricScoreTerms terms(const Pose& T_world_object) const {
    GeometricScoreTerms t;
    const Vector3 p_fnc = T_world_object * task_.frame.p_fnc_object;
    const Vector3 d_fnc = T_world_object.linear() * task_.frame.d_fnc_object;
    const Vector3 to_target = task_.p_tgt_world - p_fnc;
    const double distance = to_target.norm();
    t.aim_rad =
        distance > 1e-12 ? std::acos(std::clamp(d_fnc.dot(to_target) / distance, -1.0, 1.0)) : 0.0;
    t.standoff_m =
        std::max({0.0, params_.standoff_min_m - distance, distance - params_.standoff_max_m});
    double lowest = std::numeric_limits<double>::infinity();
    double closest = std::numeric_limits<double>::infinity();
    for (const Vector3& p_object : task_.hull_points_object) {
      const Vector3 p = T_world_object * p_object;
      lowest = std::min(lowest, p.z() - task_.table_height_m);
      for (const auto& box : task_.scene_boxes)
        closest = std::min(closest, signed_distance_to_box(box, p));
    }
    t.height_m = std::max(0.0, params_.min_height_m - lowest);
    t.clearance_m =
        task_.scene_boxes.empty() ? 0.0 : std::max(0.0, params_.min_clearance_m - closest);
    const PoseDistance moved = pose_distance(task_.T_world_object_start, T_world_object);
    t.displacement_m = moved.translation + params_.rotation_length_m * moved.angle;
    t.score = -(params_.w_aim * t.aim_rad + params_.w_standoff * t.standoff_m +
                params_.w_height * t.height_m + params_.w_clearance * t.clearance_m +
                params_.w_displacement * t.displacement_m);
    return t;
  }

  std::vector<Score> score(std::span<const Pose> batch) const {
    std::vector<Score> out;
    out.reserve(batch.size());
    for (const Pose& T : batch) {
      if (!T.matrix().allFinite()) {
        out.push_back(Score::failed("goal pose is not finite"));
        continue;
      }
      out.push_back(Score::of(terms(T).score));
    }
    return out;
  }
  bool concurrent() const { return true; }  // pure function of its arguments

  const GeometricTask& task() const { return task_; }
  const GeometricScorerParams& params() const { return params_; }

 private:
  GeometricTask task_;
  GeometricScorerParams params_;
};

}  // namespace codex
