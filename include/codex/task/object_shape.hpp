// An object (or a piece of scenery) written as primitive parts: boxes, cylinders, spheres and
// capsules, each with its pose in the object's frame. The same parts give a simulator its geometry
// and grasp synthesis and the goal-pose scorer their signed-distance field, so the two can never
// disagree.
//
//   box       size = half extents (x, y, z)
//   cylinder  size = (radius, half height), along z
//   sphere    size = (radius)
//   capsule   size = (radius, half length of the axis), along z
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/signed_distance.hpp>

#include <Eigen/Geometry>

#include <array>
#include <vector>

namespace codex {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule };

struct ShapePart {
  ShapeKind kind = ShapeKind::kBox;
  Vector3 size = Vector3::Constant(0.01);  // see the file comment; unused entries are 0
  Pose T_frame_part = Pose::Identity();    // in the object frame (or the world for scenery)
  std::array<double, 4> rgba{0.7, 0.7, 0.7, 1.0};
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
  }
  throw Error("unknown shape kind");
}

// The parts as one signed-distance field, in the frame they are given in.
inline Composite parts_sdf(const std::vector<ShapePart>& parts) {
  Composite c;
  for (const auto& p : parts) c.add(to_sdf_shape(p), p.T_frame_part);
  return c;
}

// The half extents of a part's own bounding box (centred on the part, in its frame).
inline Vector3 part_half_extents(const ShapePart& p) {
  switch (p.kind) {
    case ShapeKind::kBox:
      return p.size;
    case ShapeKind::kCylinder:
      return Vector3(p.size.x(), p.size.x(), p.size.y());
    case ShapeKind::kSphere:
      return Vector3::Constant(p.size.x());
    case ShapeKind::kCapsule:
      return Vector3(p.size.x(), p.size.x(), p.size.y() + p.size.x());
  }
  throw Error("unknown shape kind");
}

// The corners of each part's bounding box, in the frame the parts are given in.
inline std::vector<Vector3> part_corners(const std::vector<ShapePart>& parts) {
  std::vector<Vector3> out;
  for (const auto& p : parts) {
    const Vector3 h = part_half_extents(p);
    for (int k = 0; k < 8; ++k)
      out.push_back(p.T_frame_part * Vector3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                             (k & 4) ? h.z() : -h.z()));
  }
  return out;
}

inline Eigen::AlignedBox3d bounds_of(const std::vector<Vector3>& points) {
  Eigen::AlignedBox3d b;
  for (const auto& p : points) b.extend(p);
  return b;
}

}  // namespace codex
