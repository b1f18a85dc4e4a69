// Planned arm motion (OMPL's RRT-Connect with FCL checks): a path around an obstacle that the
// straight joint-space move would hit, every state of it checked again here with FCL distances;
// goals refused with their reason before anything moves; the trajectory's timing in closed form
// and within the joint limits.
#include <codex/kinematics/arm_planner.hpp>

#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

namespace {

using namespace codex;

// OMPL's sampling seeded once, before any plan (its seed can be set only before the first random
// number), so the suite plans the same paths every run.
const bool kOmplSeeded = [] {
  ompl::RNG::setSeed(7);
  return true;
}();

Vector7 ready_pose() {
  Vector7 q;
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

Pose at(double x, double y, double z) {
  return make_pose<double>(Matrix3::Identity(), Vector3(x, y, z));
}

// A 16 cm cube where the hand is at the ready pose: swinging the first joint from one side to
// the other with the rest of the arm as it is takes the hand through it.
ArmPlanningScene scene_with_a_block() {
  ArmPlanningScene scene;
  const PalmIk ik;
  const Vector3 palm = ik.palm_pose(ready_pose()).translation();
  scene.obstacles.push_back({at(palm.x(), palm.y(), palm.z()), Vector3(0.08, 0.08, 0.08)});
  scene.q_hand = LeapHand().reference_posture();
  return scene;
}

Vector7 swung(double joint1) {
  Vector7 q = ready_pose();
  q(0) = joint1;
  return q;
}

// The test's own check of a configuration: the FCL signed distance of every arm capsule and hand
// capsule (at their true radii) to every obstacle is at least the clearance, and the lowest points
// are above the table as the workspace asks.
void expect_clear(const ArmPlanner& planner, const Vector7& q) {
  const PalmIk& ik = planner.ik();
  const ArmPlanningScene& scene = planner.scene();
  for (int i = 0; i < 7; ++i) {
    ASSERT_GE(q(i), PandaLimits::kQMin[i]);
    ASSERT_LE(q(i), PandaLimits::kQMax[i]);
  }
  KinematicState s = ik.arm().tree().make_state();
  ik.arm().tree().forward_kinematics(q, ik.options().T_world_base, s);
  const LeapHand hand;
  KinematicState hs = hand.tree().make_state();
  hand.tree().forward_kinematics(scene.q_hand, ik.palm_pose(q), hs);
  const auto distance = [&](const LinkCapsule& c, const KinematicState& st, const SceneBox& box) {
    const Vector3 a = st.T_world_link[static_cast<std::size_t>(c.link)] * c.a_link;
    const Vector3 b = st.T_world_link[static_cast<std::size_t>(c.link)] * c.b_link;
    Pose T = Pose::Identity();
    T.translation() = 0.5 * (a + b);
    const double length = (b - a).norm();
    if (length > 1e-12)
      T.linear() =
          Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), (b - a) / length).toRotationMatrix();
    const fcl::Capsuled capsule(c.radius, length);
    const fcl::Sphered sphere(c.radius);
    const fcl::Boxd obstacle(2.0 * box.half_extents);
    return length > 1e-12 ? signed_distance(capsule, T, obstacle, box.T_frame_box).signed_distance
                          : signed_distance(sphere, T, obstacle, box.T_frame_box).signed_distance;
  };
  for (const auto& box : scene.obstacles) {
    for (const auto& c : panda_link_capsules())
      ASSERT_GE(distance(c, s, box), scene.clearance_m - 1e-6) << "arm link " << c.link;
    for (const auto& c : hand.collision_capsules())
      ASSERT_GE(distance(c, hs, box), scene.clearance_m - 1e-6) << "hand link " << c.link;
  }
  ASSERT_TRUE(check_arm_configuration(scene.workspace, ik, q, &hand, scene.q_hand).ok());
}

TEST(ArmPlanner, PlansAroundAnObstacleBetweenStartAndGoalAndEveryStateIsClear) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const Vector7 start = swung(-1.2), goal = swung(1.2);
  ASSERT_TRUE(planner.is_valid(start));
  ASSERT_TRUE(planner.is_valid(goal));
  std::string why;
  // The straight move hits the block.
  ASSERT_FALSE(planner.path_is_valid({start, goal}, &why));
  EXPECT_NE(why.find("obstacle 0"), std::string::npos) << why;
  EXPECT_FALSE(planner.is_valid(ready_pose()));

  const ArmPlan plan = planner.plan(start, goal);
  ASSERT_TRUE(plan.ok()) << plan.why;
  ASSERT_GE(plan.waypoints.size(), 3u);
  EXPECT_EQ(plan.waypoints.front(), start);
  EXPECT_EQ(plan.waypoints.back(), goal);
  // Every state along the timed trajectory, every 2 ms, checked with the test's own distances.
  for (double t = 0; t <= plan.duration_s(); t += 2e-3) expect_clear(planner, plan.position(t));
  // ... and every waypoint segment at 5 mrad.
  for (std::size_t k = 0; k + 1 < plan.waypoints.size(); ++k) {
    const Vector7 a = plan.waypoints[k], b = plan.waypoints[k + 1];
    const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.005)) + 1;
    for (int j = 0; j <= n; ++j) expect_clear(planner, a + (double(j) / n) * (b - a));
  }
}

TEST(ArmPlanner, TheTrajectoryRestsAtWaypointsAndKeepsWithinTheJointLimits) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const ArmPlan plan = planner.plan(swung(-1.2), swung(1.2));
  ASSERT_TRUE(plan.ok()) << plan.why;
  const double dt = 1e-4;
  for (std::size_t k = 0; k + 1 < plan.times_s.size(); ++k)
    ASSERT_GT(plan.times_s[k + 1], plan.times_s[k]);
  for (double t = dt; t + dt <= plan.duration_s(); t += 1e-3) {
    const Vector7 v = (plan.position(t + dt) - plan.position(t - dt)) / (2 * dt);
    for (int i = 0; i < 7; ++i) ASSERT_LE(std::abs(v(i)), plan.limits.velocity(i) * 1.001) << t;
  }
  for (std::size_t k = 0; k < plan.times_s.size(); ++k) {
    const double t = plan.times_s[k];
    EXPECT_LT((plan.position(t) - plan.waypoints[k]).norm(), 1e-9);
    // At rest there: the motion just before and after is a second-order (accelerating) start.
    if (t > dt && t + dt < plan.duration_s()) {
      const Vector7 v = (plan.position(t + dt) - plan.position(t - dt)) / (2 * dt);
      EXPECT_LT(v.cwiseAbs().maxCoeff(), 2 * plan.limits.acceleration.maxCoeff() * dt);
    }
  }
}

TEST(ArmPlanner, ASegmentsDurationIsTheTrapezoidOfItsSlowestJoint) {
  const MotionLimits m = MotionLimits::panda(0.5);
  Vector7 a = ready_pose(), b = a;
  // Joint 1 over 1 rad at v = 1.0875 rad/s, a = 7.5 rad/s^2: 1/v + v/a.
  b(0) += 1.0;
  EXPECT_NEAR(ArmPlan::segment_duration(a, b, m),
              1.0 / m.velocity(0) + m.velocity(0) / m.acceleration(0), 1e-12);
  // A short move never reaches the cruise speed: 2 sqrt(d / a).
  b = a;
  b(1) += 0.01;
  EXPECT_NEAR(ArmPlan::segment_duration(a, b, m), 2 * std::sqrt(0.01 / m.acceleration(1)), 1e-12);
  // Two joints: the one that needs longer sets the time, and both arrive together.
  b = a;
  b(0) += 1.0;
  b(4) += 0.2;
  ArmPlan plan;
  plan.waypoints = {a, b};
  plan.times_s = {0.0, ArmPlan::segment_duration(a, b, m)};
  plan.limits = m;
  const Vector7 mid = plan.position(0.5 * plan.duration_s());
  EXPECT_NEAR(mid(0), a(0) + 0.5, 1e-9);
  EXPECT_NEAR(mid(4), a(4) + 0.1, 1e-9);
  EXPECT_EQ(plan.position(plan.duration_s() + 1), b);
}

TEST(ArmPlanner, AnUnreachableGoalIsRefusedWithItsReasonBeforeAnyPlanning) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const Vector7 start = swung(-1.2);
  // Two metres away: beyond the arm's reach.
  ArmPlan far = planner.plan_to_palm(start, at(1.5, 0, 0.3));
  EXPECT_EQ(far.failure, ArmPlanFailure::kUnreachable);
  EXPECT_NE(far.why.find("the arm reaches"), std::string::npos) << far.why;
  EXPECT_TRUE(far.waypoints.empty());
  // Within reach but under the table top: every IK solution is refused by the workspace.
  Pose below = planner.ik().palm_pose(start);
  below.translation() = Vector3(-0.1, -0.3, -0.2);
  const ArmPlan under = planner.plan_to_palm(start, below);
  EXPECT_EQ(under.failure, ArmPlanFailure::kNoIkSolution);
  EXPECT_NE(under.why.find("no valid IK solution"), std::string::npos) << under.why;
  EXPECT_TRUE(under.waypoints.empty());
  // A goal configuration inside the obstacle, and a start reaching into the table.
  const ArmPlan blocked = planner.plan(start, ready_pose());
  EXPECT_EQ(blocked.failure, ArmPlanFailure::kInvalidGoal);
  EXPECT_NE(blocked.why.find("obstacle 0"), std::string::npos) << blocked.why;
  Vector7 down = ready_pose();
  down(1) = 1.5;
  down(3) = -1.0;
  down(5) = 1.5;
  const ArmPlan from_table = planner.plan(down, start);
  EXPECT_EQ(from_table.failure, ArmPlanFailure::kInvalidStart);
  EXPECT_NE(from_table.why.find("table top"), std::string::npos) << from_table.why;
}

TEST(ArmPlanner, APalmGoalIsPlannedToAValidIkSolution) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const Vector7 start = swung(-1.2);
  // The palm as at swung(+1.2): reachable, on the other side of the block.
  const Pose goal = planner.ik().palm_pose(swung(1.2));
  const ArmPlan plan = planner.plan_to_palm(start, goal);
  ASSERT_TRUE(plan.ok()) << plan.why;
  const Pose reached = planner.ik().palm_pose(plan.waypoints.back());
  EXPECT_LT((reached.translation() - goal.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * goal.linear()).angle(), 1e-2);
  expect_clear(planner, plan.waypoints.back());
}

TEST(ArmPlanner, BadSettingsAreRefusedByName) {
  ArmPlanningScene scene = scene_with_a_block();
  scene.clearance_m = -1;
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene), Error);
  scene = scene_with_a_block();
  scene.obstacles[0].half_extents.x() = 0;
  try {
    ArmPlanner p(PalmIk{}, scene);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[0].half_extents"), std::string::npos);
  }
  scene = scene_with_a_block();
  scene.q_hand = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene), Error);
  ArmPlannerOptions o;
  o.time_limit_s = 0;
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene_with_a_block(), o), Error);
}

}  // namespace
