// An object (or a piece of scenery) written as parts: boxes, cylinders, spheres, capsules and
// triangle meshes, each with its pose in the object's frame. The same parts give a simulator its
// geometry and grasp synthesis and the goal-pose scorer their signed-distance field, so the two can
// never disagree.
//
//   box       size = half extents (x, y, z)
//   cylinder  size = (radius, half height), along z
//   sphere    size = (radius)
//   capsule   size = (radius, half length of the axis), along z
//   mesh      mesh = the repaired, signed mesh in the part's frame (MeshObject; its GridSdf, when
//             it has one, is the field synthesis and scoring use), mesh_source = where it came
//             from; size is unused. A simulator collides it as a convex decomposition
//             (convex_decomposition.hpp).
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/scene_box.hpp>
#include <codex/geometry/signed_distance.hpp>

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace codex {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule, kMesh };

struct ShapePart {
  ShapeKind kind = ShapeKind::kBox;
  Vector3 size = Vector3::Constant(0.01);  // see the file comment; unused entries are 0
  Pose T_frame_part = Pose::Identity();    // in the object frame (or the world for scenery)
  std::array<double, 4> rgba{0.7, 0.7, 0.7, 1.0};
  std::shared_ptr<const MeshObject> mesh;  // kMesh
  std::string mesh_source;                 // kMesh: the file, for messages and reports
};

// The field a mesh part contributes: its grid when it has one, else the exact MeshSdf.
class MeshPartField {
 public:
  explicit MeshPartField(std::shared_ptr<const MeshObject> mesh) : mesh_(std::move(mesh)) {
    if (!mesh_) throw Error("MeshPartField: no mesh");
  }
  double distance(const Vector3& p) const {
    return mesh_->grid() ? mesh_->grid()->distance(p) : mesh_->exact().distance(p);
  }
  Vector3 gradient(const Vector3& p) const {
    return mesh_->grid() ? mesh_->grid()->gradient(p) : mesh_->exact().gradient(p);
  }
  Matrix3 hessian(const Vector3& p) const {
    return mesh_->grid() ? mesh_->grid()->hessian(p) : mesh_->exact().hessian(p);
  }

 private:
  std::shared_ptr<const MeshObject> mesh_;
};

inline Composite::Part to_sdf_shape(const ShapePart& p) {
  switch (p.kind) {
    case ShapeKind::kBox:
      return Box(p.size);
    case ShapeKind::kCylinder:
      return Cylinder(p.size.x(), p.size.y());
    case ShapeKind::kSphere:
      return Sphere(p.size.x());
    case ShapeKind::kCapsule:
      return Capsule(p.size.x(), p.size.y());
    case ShapeKind::kMesh:
      return SharedField(std::make_shared<const MeshPartField>(p.mesh));
  }
  throw Error("unknown shape kind");
}

// The parts as one signed-distance field, in the frame they are given in.
inline Composite parts_sdf(const std::vector<ShapePart>& parts) {
  Composite c;
  for (const auto& p : parts) c.add(to_sdf_shape(p), p.T_frame_part);
  return c;
}

// A part's own bounding box, in its frame (centred on the part for primitives).
inline Eigen::AlignedBox3d part_local_box(const ShapePart& p) {
  Vector3 h;
  switch (p.kind) {
    case ShapeKind::kBox:
      h = p.size;
      break;
    case ShapeKind::kCylinder:
      h = Vector3(p.size.x(), p.size.x(), p.size.y());
      break;
    case ShapeKind::kSphere:
      h = Vector3::Constant(p.size.x());
      break;
    case ShapeKind::kCapsule:
      h = Vector3(p.size.x(), p.size.x(), p.size.y() + p.size.x());
      break;
    case ShapeKind::kMesh:
      if (!p.mesh) throw Error("mesh part without a mesh");
      return p.mesh->bounds();
    default:
      throw Error("unknown shape kind");
  }
  return Eigen::AlignedBox3d(-h, h);
}

// The half extents of a primitive part's own bounding box (centred on the part, in its frame).
inline Vector3 part_half_extents(const ShapePart& p) {
  if (p.kind == ShapeKind::kMesh)
    throw Error("part_half_extents: a mesh part's box is not centred on it; use part_local_box");
  return part_local_box(p).max();
}

// Each part's bounding box as a scene box, in the frame the parts are given in (the goal search's
// obstacles, the arm planner's scenery and carried tool).
inline std::vector<SceneBox> part_boxes(const std::vector<ShapePart>& parts) {
  std::vector<SceneBox> out;
  for (const auto& p : parts) {
    const Eigen::AlignedBox3d box = part_local_box(p);
    SceneBox b;
    b.T_frame_box = p.T_frame_part * Eigen::Translation3d(box.center());
    b.half_extents_m = 0.5 * box.sizes();
    out.push_back(b);
  }
  return out;
}

// The corners of each part's bounding box, in the frame the parts are given in.
inline std::vector<Vector3> part_corners(const std::vector<ShapePart>& parts) {
  std::vector<Vector3> out;
  for (const auto& p : parts) {
    const Eigen::AlignedBox3d box = part_local_box(p);
    for (int k = 0; k < 8; ++k)
      out.push_back(p.T_frame_part *
                    box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  return out;
}

inline Eigen::AlignedBox3d bounds_of(const std::vector<Vector3>& points) {
  Eigen::AlignedBox3d b;
  for (const auto& p : points) b.extend(p);
  return b;
}

}  // namespace codex
