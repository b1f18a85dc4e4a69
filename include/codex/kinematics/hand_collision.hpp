// A hand's collision capsules (any HandModel; a capsule of zero length is a sphere) as FCL
// geometry, posed from a kinematic state, with distance and collision queries against objects and
// the table (geometry/collision.hpp).
#pragma once

#include <codex/geometry/collision.hpp>
#include <codex/geometry/frames.hpp>
#include <codex/kinematics/leap_hand.hpp>

namespace codex {

class HandCollisionModel {
 public:
  template <typename Hand>
  explicit HandCollisionModel(const Hand& hand) : capsules_(hand.collision_capsules()) {
    static_assert(check_hand_model<Hand>());
    for (const auto& c : capsules_) {
      const double length = (c.b_link - c.a_link).norm();
      // A capsule of zero length is a sphere, and FCL's sphere is exact where its penetration depth
      // of a near-degenerate capsule is not (libccd's on a box: 6.8 mm for a 4.1 mm overlap).
      geometry_.push_back(c.is_sphere() ? make_collision_geometry(Sphere(c.radius))
                                        : make_capsule_geometry(c.radius, length));
      // FCL capsules lie along their local z, centred: a pose taking z to the segment's direction.
      const Vector3 dir =
          c.is_sphere() ? Vector3::UnitZ() : Vector3((c.b_link - c.a_link) / length);
      T_link_capsule_.push_back(
          make_pose<double>(rotation_between(Vector3::UnitZ(), dir), 0.5 * (c.a_link + c.b_link)));
    }
  }

  std::size_t size() const { return capsules_.size(); }
  const LinkCapsule& capsule(std::size_t i) const { return capsules_[i]; }
  Pose capsule_pose(const KinematicState& s, std::size_t i) const {
    return s.T_world_link[static_cast<std::size_t>(capsules_[i].link)] * T_link_capsule_[i];
  }

  // Signed distance of every capsule to an object (geometry posed at T_world_object).
  void distances(const KinematicState& s, const fcl::CollisionGeometryd& object,
                 const Pose& T_world_object, std::vector<DistanceQuery>& out) const {
    out.resize(capsules_.size());
    for (std::size_t i = 0; i < capsules_.size(); ++i)
      out[i] = signed_distance(*geometry_[i], capsule_pose(s, i), object, T_world_object);
  }

  // Fast alternative to FCL for objects given as a signed distance field (e.g. a GridSdf of a
  // mesh): capsule i's distance is min over `samples` evenly spaced points of its axis of
  // sdf(point) - radius. The SDF is 1-Lipschitz, so this overestimates the true capsule distance by
  // at most half the sample spacing (plus the field's own error); with the grid field a whole hand
  // takes microseconds.
  template <SignedDistanceField F>
  void sdf_distances(const KinematicState& s, const F& sdf, const Pose& T_world_object, int samples,
                     std::vector<double>& out) const {
    if (samples < 2) detail::throw_bad_argument("samples", std::to_string(samples), "must be >= 2");
    out.resize(capsules_.size());
    const Pose T_object_world = inverse(T_world_object);
    for (std::size_t i = 0; i < capsules_.size(); ++i) {
      const auto& c = capsules_[i];
      const Pose T = T_object_world * s.T_world_link[static_cast<std::size_t>(c.link)];
      const Vector3 a = T * c.a_link, b = T * c.b_link;
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < samples; ++k)
        best = std::min(best, sdf.distance(a + (b - a) * (double(k) / (samples - 1))));
      out[i] = best - c.radius;
    }
  }

  // True when any capsule is closer than `margin` to the object (negative margin: allowed
  // penetration).
  bool in_collision(const KinematicState& s, const fcl::CollisionGeometryd& object,
                    const Pose& T_world_object, double margin = 0.0) const {
    for (std::size_t i = 0; i < capsules_.size(); ++i)
      if (signed_distance(*geometry_[i], capsule_pose(s, i), object, T_world_object)
              .signed_distance < margin)
        return true;
    return false;
  }

 private:
  std::vector<LinkCapsule> capsules_;
  std::vector<CollisionGeometryPtr> geometry_;
  std::vector<Pose> T_link_capsule_;
};

}  // namespace codex
