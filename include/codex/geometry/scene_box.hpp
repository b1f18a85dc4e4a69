// A box in a scene: an obstacle of the goal search's geometric scorer and of the arm planner
// (world frame), or a part of a tool the hand carries (palm frame).
#pragma once

#include <codex/geometry/se3.hpp>

namespace codex {

struct SceneBox {
  Pose T_frame_box = Pose::Identity();  // the box's centre and axes in its frame
  Vector3 half_extents_m = Vector3::Constant(0.05);
};

}  // namespace codex
