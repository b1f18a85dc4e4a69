// Distance and penetration queries between hand link geometry and objects or the table, through
// FCL.
//
// signed_distance(a, b): positive separation (metres) with the closest points when apart; when the
// shapes overlap, minus the deepest penetration depth FCL reports among the contacts (with the
// contact point), so one call answers both "how far" and "how deep" as the grasp optimiser needs.
// Shapes are codex's analytic shapes or triangle meshes (as FCL OBBRSS hierarchies); the table is a
// large thin box whose top face is at the table height.
#pragma once

#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/triangle_mesh.hpp>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <memory>
#include <vector>

namespace codex {

using CollisionGeometryPtr = std::shared_ptr<const fcl::CollisionGeometryd>;

inline CollisionGeometryPtr make_collision_geometry(const Sphere& s) {
  return std::make_shared<fcl::Sphered>(s.radius());
}
inline CollisionGeometryPtr make_collision_geometry(const Box& b) {
  return std::make_shared<fcl::Boxd>(2.0 * b.half_extents());
}
inline CollisionGeometryPtr make_collision_geometry(const Cylinder& c) {
  return std::make_shared<fcl::Cylinderd>(c.radius(), 2.0 * c.half_height());
}
// A posed collision shape: an obstacle of the arm planner (world frame).
struct SceneShape {
  CollisionGeometryPtr geometry;
  Pose T_world_shape = Pose::Identity();
};

inline CollisionGeometryPtr make_capsule_geometry(double radius, double length) {
  return std::make_shared<fcl::Capsuled>(radius, length);
}
inline CollisionGeometryPtr make_collision_geometry(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    tris.emplace_back(static_cast<std::size_t>(t(0)), static_cast<std::size_t>(t(1)),
                      static_cast<std::size_t>(t(2)));
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, tris);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

// A table: a 2 m x 2 m, 5 cm thick box whose top is at z = height in the world.
struct Table {
  CollisionGeometryPtr geometry = std::make_shared<fcl::Boxd>(2.0, 2.0, 0.05);
  Pose T_world_table = Pose::Identity();
  explicit Table(double height = 0.0) {
    T_world_table.translation() = Vector3(0, 0, height - 0.025);
  }
};

struct DistanceQuery {
  double signed_distance = 0.0;  // > 0 apart, < 0 penetrating (minus the depth)
  Vector3 point_a_world = Vector3::Zero(), point_b_world = Vector3::Zero();
};

inline DistanceQuery signed_distance(const fcl::CollisionGeometryd& a, const Pose& T_world_a,
                                     const fcl::CollisionGeometryd& b, const Pose& T_world_b) {
  fcl::DistanceRequestd request(true, false);
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::DistanceResultd result;
  fcl::distance(&a, T_world_a, &b, T_world_b, request, result);
  DistanceQuery q;
  if (result.min_distance > 0) {
    q.signed_distance = result.min_distance;
    q.point_a_world = result.nearest_points[0];
    q.point_b_world = result.nearest_points[1];
    return q;
  }
  fcl::CollisionRequestd creq(64, true);
  fcl::CollisionResultd cres;
  fcl::collide(&a, T_world_a, &b, T_world_b, creq, cres);
  double depth = 0.0;
  for (std::size_t i = 0; i < cres.numContacts(); ++i) {
    const auto& c = cres.getContact(i);
    if (c.penetration_depth >= depth) {
      depth = c.penetration_depth;
      q.point_a_world = q.point_b_world = c.pos;
    }
  }
  q.signed_distance = -depth;
  return q;
}

}  // namespace codex
