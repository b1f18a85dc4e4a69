#include <codex/kinematics/hand_collision.hpp>

#include <gtest/gtest.h>

#include "../support/meshes.hpp"

namespace {

using codex::Pose;
using codex::Vector3;

TEST(Collision, SphereDistancesAndPenetrationDepthsAreClosedForm) {
  const auto a = codex::make_collision_geometry(codex::Sphere(0.1));
  const auto b = codex::make_collision_geometry(codex::Sphere(0.2));
  Pose Tb = Pose::Identity();
  Tb.translation() = Vector3(0.5, 0, 0);
  EXPECT_NEAR(codex::signed_distance(*a, Pose::Identity(), *b, Tb).signed_distance, 0.2, 1e-6);
  Tb.translation() = Vector3(0.25, 0, 0);
  EXPECT_NEAR(codex::signed_distance(*a, Pose::Identity(), *b, Tb).signed_distance, -0.05, 1e-4);
}

TEST(Collision, MeshAndPrimitiveAgree) {
  const auto box = codex::make_collision_geometry(codex::Box(Vector3(0.05, 0.03, 0.02)));
  const auto mesh =
      codex::make_collision_geometry(codex::testing::box_mesh(Vector3(0.05, 0.03, 0.02), 2));
  const auto probe = codex::make_collision_geometry(codex::Sphere(0.01));
  for (double x : {0.08, 0.07, 0.065}) {
    Pose T = Pose::Identity();
    T.translation() = Vector3(x, 0.01, 0.0);
    const double d_box = codex::signed_distance(*probe, T, *box, Pose::Identity()).signed_distance;
    const double d_mesh =
        codex::signed_distance(*probe, T, *mesh, Pose::Identity()).signed_distance;
    EXPECT_NEAR(d_box, x - 0.05 - 0.01, 1e-6);
    EXPECT_NEAR(d_mesh, d_box, 1e-6);
  }
}

TEST(HandCollision, OpenHandAboveTheTableIsFreeAndSinkingItCollides) {
  const codex::LeapHand hand;
  const codex::HandCollisionModel model(hand);
  EXPECT_EQ(model.size(), hand.collision_capsules().size());
  auto s = hand.tree().make_state();
  const codex::Table table(0.0);
  Pose palm = Pose::Identity();
  palm.translation() = Vector3(0, 0, 0.3);
  hand.tree().forward_kinematics(Eigen::VectorXd::Zero(16), palm, s);
  EXPECT_FALSE(model.in_collision(s, *table.geometry, table.T_world_table, 0.01));
  palm.translation() = Vector3(0, 0, 0.0);
  hand.tree().forward_kinematics(Eigen::VectorXd::Zero(16), palm, s);
  EXPECT_TRUE(model.in_collision(s, *table.geometry, table.T_world_table));
  std::vector<codex::DistanceQuery> d;
  model.distances(s, *table.geometry, table.T_world_table, d);
  double lowest = 1e9;
  for (const auto& q : d) lowest = std::min(lowest, q.signed_distance);
  EXPECT_LT(lowest, 0.0);
  // Each capsule's distance matches its lowest point above the table top (capsules clear of it).
  palm.translation() = Vector3(0, 0, 0.3);
  hand.tree().forward_kinematics(Eigen::VectorXd::Zero(16), palm, s);
  model.distances(s, *table.geometry, table.T_world_table, d);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const auto& c = model.capsule(i);
    const Pose& T = s.T_world_link[c.link];
    const double low = std::min((T * c.a_link).z(), (T * c.b_link).z()) - c.radius;
    EXPECT_NEAR(d[i].signed_distance, low, 1e-5) << "capsule " << i;
  }
}

TEST(HandCollision, SdfDistancesAgreeWithFclWithinTheSamplingBound) {
  const codex::LeapHand hand;
  const codex::HandCollisionModel model(hand);
  const codex::Sphere ball(0.05);
  const auto fcl_ball = codex::make_collision_geometry(ball);
  auto s = hand.tree().make_state();
  const Pose palm = codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.03, 0.02, 0.11));
  hand.tree().forward_kinematics(Eigen::VectorXd::Constant(16, 0.4), palm, s);
  std::vector<codex::DistanceQuery> exact;
  std::vector<double> approx;
  model.distances(s, *fcl_ball, Pose::Identity(), exact);
  model.sdf_distances(s, ball, Pose::Identity(), 9, approx);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const auto& c = model.capsule(i);
    const double spacing = (c.b_link - c.a_link).norm() / 8;
    EXPECT_GE(approx[i], exact[i].signed_distance - 1e-5) << "capsule " << i;
    EXPECT_LE(approx[i], exact[i].signed_distance + spacing / 2 + 1e-5) << "capsule " << i;
  }
  EXPECT_THROW(model.sdf_distances(s, ball, Pose::Identity(), 1, approx), codex::Error);
}

}  // namespace
