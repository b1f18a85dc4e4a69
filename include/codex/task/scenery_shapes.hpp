// A task's parts as posed collision shapes (FCL), for the arm planner's obstacles: boxes,
// spheres, cylinders and capsules as themselves, a mesh part as its bounding box. The frame is the
// parts' (the world, for a task's scenery).
#pragma once

#include <codex/geometry/collision.hpp>
#include <codex/task/object_shape.hpp>

#include <vector>

namespace codex {

inline std::vector<SceneShape> scenery_shapes(const std::vector<ShapePart>& parts) {
  std::vector<SceneShape> out;
  for (const ShapePart& p : parts) {
    SceneShape s;
    s.T_world_shape = p.T_frame_part;
    switch (p.kind) {
      case ShapeKind::kBox:
        s.geometry = std::make_shared<fcl::Boxd>(2.0 * p.size);
        break;
      case ShapeKind::kSphere:
        s.geometry = std::make_shared<fcl::Sphered>(p.size.x());
        break;
      case ShapeKind::kCylinder:
        s.geometry = std::make_shared<fcl::Cylinderd>(p.size.x(), 2.0 * p.size.y());
        break;
      case ShapeKind::kCapsule:
        s.geometry = make_capsule_geometry(p.size.x(), 2.0 * p.size.y());
        break;
      case ShapeKind::kMesh: {
        const Eigen::AlignedBox3d box = part_local_box(p);
        s.geometry = std::make_shared<fcl::Boxd>(box.sizes());
        s.T_world_shape = p.T_frame_part * Eigen::Translation3d(box.center());
        break;
      }
    }
    if (!s.geometry) throw Error("scenery_shapes: unknown shape kind");
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace codex
