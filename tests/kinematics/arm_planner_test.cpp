// Planned arm motion (OMPL's RRT-Connect with FCL checks): a path around an obstacle that the
// straight joint-space move would hit, every state of it checked again here with FCL distances;
// goals refused with their reason before anything moves; the trajectory's timing in closed form
// and within the joint limits.
#include <codex/env/planned_arm_motion.hpp>
#include <codex/kinematics/arm_planner.hpp>
#include <codex/task/scenery_shapes.hpp>

#include <gtest/gtest.h>

namespace {

using namespace codex;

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

// A capsule's frame in the world (centred, its axis along z) and its segment's length.
std::pair<Pose, double> capsule_frame(const LinkCapsule& c, const KinematicState& st) {
  const Vector3 a = st.T_world_link[static_cast<std::size_t>(c.link)] * c.a_link;
  const Vector3 b = st.T_world_link[static_cast<std::size_t>(c.link)] * c.b_link;
  Pose T = Pose::Identity();
  T.translation() = 0.5 * (a + b);
  const double length = (b - a).norm();
  if (length > 1e-12)
    T.linear() =
        Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), (b - a) / length).toRotationMatrix();
  return {T, length};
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
    const auto [T, length] = capsule_frame(c, st);
    const fcl::Capsuled capsule(c.radius, length);
    const fcl::Sphered sphere(c.radius);
    const fcl::Boxd obstacle(2.0 * box.half_extents_m);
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

TEST(ArmPlanner, APlanDependsOnItsInputsAloneNotOnThePlansBeforeIt) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const ArmPlan first = planner.plan(swung(-1.2), swung(1.2));
  const ArmPlan other = planner.plan(swung(-1.1), swung(1.25));  // draws from OMPL in between
  const ArmPlan again = ArmPlanner(PalmIk{}, scene_with_a_block()).plan(swung(-1.2), swung(1.2));
  ASSERT_TRUE(first.ok() && other.ok() && again.ok());
  ASSERT_EQ(first.waypoints.size(), again.waypoints.size());
  for (std::size_t k = 0; k < first.waypoints.size(); ++k)
    EXPECT_EQ(first.waypoints[k], again.waypoints[k]) << k;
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

TEST(ArmPlanner, AReachCheckAgreesWithThePlannersOwnSearchAndSaysWhyNot) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const Vector7 start = swung(-1.2);
  Pose below = planner.ik().palm_pose(start);
  below.translation() = Vector3(-0.1, -0.3, -0.2);
  const Pose poses[] = {planner.ik().palm_pose(swung(1.2)), planner.ik().palm_pose(start),
                        at(1.5, 0, 0.3), below};
  for (const Pose& T : poses) {
    ArmPlan failed;
    const bool searched = planner.palm_goal(start, T, &failed).has_value();
    std::string why;
    EXPECT_EQ(planner.reaches_palm(start, T, &why), searched) << T.translation().transpose();
    EXPECT_EQ(why.empty(), searched) << why;
    if (!searched) {
      EXPECT_EQ(why, failed.why);
    }
  }
  EXPECT_TRUE(planner.reaches_palm(start, poses[0]));
  std::string why;
  EXPECT_FALSE(planner.reaches_palm(start, at(1.5, 0, 0.3), &why));
  EXPECT_NE(why.find("the arm reaches"), std::string::npos) << why;
  EXPECT_FALSE(planner.reaches_palm(start, below, &why));
  EXPECT_NE(why.find("no valid IK solution"), std::string::npos) << why;
}

TEST(ArmPlanner, APathCheckAsksThatContinuousIkTakesTheRestOfThePathFromTheFirstPose) {
  const ArmPlanner planner(PalmIk{}, scene_with_a_block());
  const Vector7 start = swung(-1.2);
  const Pose first = planner.ik().palm_pose(swung(1.2));
  // Five 1 cm steps straight down from a reachable pose: taken, as a path of one is reaches_palm.
  std::vector<Pose> path = {first};
  for (int k = 1; k <= 5; ++k) {
    Pose p = first;
    p.translation().z() -= 0.01 * k;
    path.push_back(p);
  }
  std::string why;
  EXPECT_TRUE(planner.reaches_palm_path(start, path, &why)) << why;
  EXPECT_EQ(planner.reaches_palm_path(start, std::span<const Pose>(&first, 1)),
            planner.reaches_palm(start, first));
  // The same first pose, but a later pose past the arm's reach: every configuration at the first
  // is refused, although the first alone is taken.
  path[2] = at(1.5, 0, 0.3);
  EXPECT_TRUE(planner.reaches_palm(start, first));
  EXPECT_FALSE(planner.reaches_palm_path(start, path, &why));
  EXPECT_NE(why.find("that takes the 5 poses after it"), std::string::npos) << why;
  EXPECT_NE(why.find("did not take pose "), std::string::npos) << why;
  EXPECT_THROW(planner.reaches_palm_path(start, std::span<const Pose>{}), Error);
  Pose skewed = first;
  skewed.linear()(0, 0) = 2.0;
  path[2] = skewed;
  EXPECT_THROW(planner.reaches_palm_path(start, path), Error);
}

TEST(ArmPlanner, BadSettingsAreRefusedByName) {
  ArmPlanningScene scene = scene_with_a_block();
  scene.clearance_m = -1;
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene), Error);
  scene = scene_with_a_block();
  scene.obstacles[0].half_extents_m.x() = 0;
  try {
    ArmPlanner p(PalmIk{}, scene);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[0].half_extents_m"), std::string::npos);
  }
  scene = scene_with_a_block();
  scene.q_hand = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene), Error);
  ArmPlannerOptions o;
  o.time_limit_s = 0;
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene_with_a_block(), o), Error);
}

// A free motion whose end pose the arm's own IK branch takes, but from which the poses that follow
// (a turn of the palm about its approach axis past joint 7's limit) cannot be followed: the
// planner picks another configuration at the end pose, from which continuous IK takes them all.
TEST(ArmPlanner, AFreeMotionEndsWhereContinuousIkTakesTheTargetsAfterIt) {
  ArmPlanningScene scene;
  scene.q_hand = LeapHand().reference_posture();
  ArmPlannerOptions options;
  options.ik_seeds = 32;
  const ArmPlanner planner(PalmIk{}, scene, options);
  const PalmIk& ik = planner.ik();
  const Vector7 start = ready_pose();
  Vector7 end_q = ready_pose();
  end_q(6) = PandaLimits::kQMax[6] - 0.05;  // joint 7 near its upper limit at the motion's end
  FreeMotionRequest r;
  for (int k = 1; k <= 20; ++k) r.times_s.push_back(0.05 * k);
  r.T_world_palm_end = ik.palm_pose(end_q);
  // Then the palm turns on about its approach axis (the flange's), 2.5 rad in 25 steps: beyond
  // what joint 7 and the arm's redundancy give from end_q, so another configuration at the end
  // pose must start the turn (joint 7 far from its limit).
  for (int k = 1; k <= 25; ++k) {
    const Eigen::AngleAxisd turn(-0.1 * k, r.T_world_palm_end.linear() * Vector3::UnitZ());
    Pose p = r.T_world_palm_end;
    p.linear() = turn.toRotationMatrix() * p.linear();
    r.then_palm.push_back(p);
  }
  // From end_q itself the follow-through fails (the test's premise).
  bool own_branch_follows = true;
  Vector7 q = end_q;
  for (const Pose& p : r.then_palm) {
    const PalmIkSolution next = ik.solve(p, q);
    if (!next.ok()) {
      own_branch_follows = false;
      break;
    }
    q = next.q;
  }
  ASSERT_FALSE(own_branch_follows);

  const FreeMotionPlan plan = planner.plan_free_motion(start, r);
  ASSERT_TRUE(plan.ok()) << plan.why;
  ASSERT_EQ(plan.joint_targets.size(), r.times_s.size());
  EXPECT_EQ(plan.joint_targets.back(), plan.q_end);
  const Pose reached = ik.palm_pose(plan.q_end);
  EXPECT_LT((reached.translation() - r.T_world_palm_end.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * r.T_world_palm_end.linear()).angle(),
            1e-2);
  q = plan.q_end;
  for (const Pose& p : r.then_palm) {
    const PalmIkSolution next = ik.solve(p, q);
    ASSERT_TRUE(next.ok()) << next.message;
    q = next.q;
  }
  for (const Vector7& t : plan.joint_targets) EXPECT_TRUE(planner.is_valid(t));
}

TEST(ArmPlanner, AFreeMotionWithALiftRaisesThePalmStraightUpFirst) {
  ArmPlanningScene scene;
  const ArmPlanner planner(PalmIk{}, scene);
  const PalmIk& ik = planner.ik();
  const Vector7 start = ready_pose();
  const Pose palm0 = ik.palm_pose(start);
  FreeMotionRequest r;
  for (int k = 1; k <= 40; ++k) r.times_s.push_back(0.05 * k);
  r.T_world_palm_end = ik.palm_pose(swung(0.6));
  r.lift_m = 0.05;
  const FreeMotionPlan plan = planner.plan_free_motion(start, r);
  ASSERT_TRUE(plan.ok()) << plan.why;
  // The lift's targets (the first quarter of the time): straight up, the orientation kept, ending
  // 5 cm above the start.
  const std::size_t n_lift = 10;
  for (std::size_t k = 0; k < n_lift; ++k) {
    const Pose p = ik.palm_pose(plan.joint_targets[k]);
    EXPECT_LT((p.translation().head<2>() - palm0.translation().head<2>()).norm(), 1e-3) << k;
    EXPECT_LT(Eigen::AngleAxisd(p.linear().transpose() * palm0.linear()).angle(), 1e-2) << k;
  }
  EXPECT_NEAR(ik.palm_pose(plan.joint_targets[n_lift - 1]).translation().z(),
              palm0.translation().z() + 0.05, 1e-3);
  EXPECT_LT((ik.palm_pose(plan.q_end).translation() - r.T_world_palm_end.translation()).norm(),
            1e-3);
}

// A free motion given less time than its planned transit takes at the planner's limits: the plan
// says how much longer its commands must take (time_scale, the timing margin included), and a
// motion given ample time is not slowed.
TEST(ArmPlanner, AFreeMotionTooShortForTheArmsLimitsSaysHowMuchLongerItNeeds) {
  ArmPlanningScene scene;
  ArmPlannerOptions options;
  const ArmPlanner planner(PalmIk{}, scene, options);
  const PalmIk& ik = planner.ik();
  FreeMotionRequest r;
  for (int k = 1; k <= 10; ++k) r.times_s.push_back(0.05 * k);  // 0.5 s for a 1.2 rad swing
  r.T_world_palm_end = ik.palm_pose(swung(1.2));
  const FreeMotionPlan fast = planner.plan_free_motion(ready_pose(), r);
  ASSERT_TRUE(fast.ok()) << fast.why;
  ASSERT_GT(fast.transit_duration_s, fast.transit_time_s);
  EXPECT_NEAR(fast.time_scale,
              options.timing_margin * fast.transit_duration_s / fast.transit_time_s, 1e-9);
  r.times_s.clear();
  for (int k = 1; k <= 100; ++k) r.times_s.push_back(0.05 * k);  // 5 s
  const FreeMotionPlan slow = planner.plan_free_motion(ready_pose(), r);
  ASSERT_TRUE(slow.ok()) << slow.why;
  EXPECT_LT(options.timing_margin * slow.transit_duration_s, slow.transit_time_s);
  EXPECT_EQ(slow.time_scale, 1.0);
  options.timing_margin = 0.9;
  EXPECT_THROW(ArmPlanner(PalmIk{}, scene, options), Error);
}

TEST(ArmPlanner, AFreeMotionToAPoseNoConfigurationTakesIsRefusedWithItsReason) {
  const ArmPlanner planner(PalmIk{}, ArmPlanningScene{});
  FreeMotionRequest r;
  r.times_s = {0.5, 1.0};
  r.T_world_palm_end = at(0.0, 0.0, -0.1);  // under the table top, within reach
  const FreeMotionPlan plan = planner.plan_free_motion(ready_pose(), r);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.failure, ArmPlanFailure::kNoIkSolution);
  EXPECT_NE(plan.why.find("no configuration at the palm pose"), std::string::npos) << plan.why;
  EXPECT_TRUE(plan.joint_targets.empty());
  r.T_world_palm_end = at(3.0, 0.0, 0.3);
  EXPECT_EQ(planner.plan_free_motion(ready_pose(), r).failure, ArmPlanFailure::kUnreachable);
  r.times_s = {1.0, 0.5};
  EXPECT_THROW(planner.plan_free_motion(ready_pose(), r), Error);
}

// The task's scenery parts are obstacles as their own shapes (scenery_shapes): the planner's
// verdict on a configuration agrees with the FCL distance of every arm and hand capsule to the
// exact sphere and cylinder, and differs from the verdict on their bounding boxes where the
// boxes' corners stick out.
TEST(ArmPlanner, TheScenerysPartsAreObstaclesAsTheirOwnShapes) {
  const PalmIk ik;
  const Vector3 palm = ik.palm_pose(ready_pose()).translation();
  std::vector<ShapePart> parts(2);
  parts[0].kind = ShapeKind::kSphere;
  parts[0].size = Vector3(0.08, 0, 0);
  parts[0].T_frame_part = at(palm.x() + 0.05, palm.y() + 0.12, palm.z());
  parts[1].kind = ShapeKind::kCylinder;
  parts[1].size = Vector3(0.05, 0.1, 0);
  parts[1].T_frame_part = at(palm.x() + 0.05, palm.y() - 0.15, palm.z() - 0.05);
  ArmPlanningScene exact;
  exact.q_hand = LeapHand().reference_posture();
  exact.obstacle_shapes = scenery_shapes(parts);
  ArmPlanningScene boxes = exact;
  boxes.obstacle_shapes.clear();
  boxes.obstacles = part_boxes(parts);
  const ArmPlanner with_shapes(ik, exact), with_boxes(ik, boxes);
  const fcl::Sphered sphere(0.08);
  const fcl::Cylinderd cylinder(0.05, 0.2);
  const LeapHand hand;
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  int valid = 0, invalid = 0, box_stricter = 0;
  for (int n = 0; n < 300; ++n) {
    Vector7 q = ready_pose();
    for (int i = 0; i < 7; ++i) q(i) += u(gen);
    bool inside_limits = true;
    for (int i = 0; i < 7; ++i)
      inside_limits = inside_limits && q(i) > PandaLimits::kQMin[i] && q(i) < PandaLimits::kQMax[i];
    if (!inside_limits ||
        !check_arm_configuration(exact.workspace, ik, q, &hand, exact.q_hand).ok())
      continue;
    KinematicState s = ik.arm().tree().make_state();
    ik.arm().tree().forward_kinematics(q, ik.options().T_world_base, s);
    KinematicState hs = hand.tree().make_state();
    hand.tree().forward_kinematics(exact.q_hand, ik.palm_pose(q), hs);
    double nearest = std::numeric_limits<double>::infinity();
    const auto measure = [&](const LinkCapsule& c, const KinematicState& st) {
      const auto [T, length] = capsule_frame(c, st);
      const fcl::Capsuled capsule(c.radius, std::max(length, 1e-9));
      nearest = std::min(
          {nearest, signed_distance(capsule, T, sphere, parts[0].T_frame_part).signed_distance,
           signed_distance(capsule, T, cylinder, parts[1].T_frame_part).signed_distance});
    };
    for (const auto& c : panda_link_capsules()) measure(c, s);
    for (const auto& c : hand.collision_capsules()) measure(c, hs);
    if (std::abs(nearest - exact.clearance_m) < 1e-4) continue;  // on the boundary
    const bool clear = nearest >= exact.clearance_m;
    EXPECT_EQ(with_shapes.is_valid(q), clear) << "distance " << nearest;
    valid += clear;
    invalid += !clear;
    box_stricter += clear && !with_boxes.is_valid(q);
  }
  EXPECT_GT(valid, 10);
  EXPECT_GT(invalid, 10);
  EXPECT_GT(box_stricter, 0);  // the boxes refuse configurations the shapes allow
}

// A backend's free motion with obstacles of its own (the object before the grasp): planned around
// them, every target clear of them, where the straight move would pass through; and planned
// without them when its end is inside one (a pre-grasp next to the object), as if none were given.
TEST(PlannedArmMotion, KeepsClearOfTheMotionsOwnObstaclesUnlessItsEndIsAmongThem) {
  const PalmIk ik;
  const ArmPlanningScene block = scene_with_a_block();
  ArmFreeMotion motion;
  for (int k = 1; k <= 60; ++k) motion.times_s.push_back(0.05 * k);
  motion.T_world_palm_end = ik.palm_pose(swung(1.2));
  motion.q_hand = block.q_hand;
  ArmWorkspace workspace;
  const ArmPlannerOptions options;
  const Vector7 start = swung(-1.2);
  // Without obstacles the transit is the straight joint-space move, through the block.
  const FreeMotionPlan straight =
      plan_arm_free_motion(ik, motion, start, workspace, {}, options);
  ASSERT_TRUE(straight.ok()) << straight.why;
  const ArmPlanner with_block(ik, block);
  int through = 0;
  for (const Vector7& q : straight.joint_targets) through += !with_block.is_valid(q);
  ASSERT_GT(through, 0) << "the test's premise: the straight move passes through the block";

  motion.obstacles_world = block.obstacles;
  const FreeMotionPlan around = plan_arm_free_motion(ik, motion, start, workspace, {}, options);
  ASSERT_TRUE(around.ok()) << around.why;
  EXPECT_TRUE(around.planned);
  for (const Vector7& q : around.joint_targets) expect_clear(with_block, q);
  const Pose reached = ik.palm_pose(around.q_end);
  EXPECT_LT((reached.translation() - motion.T_world_palm_end.translation()).norm(), 1e-3);

  // The end inside an obstacle of the motion: planned as without it.
  const Vector3 end = motion.T_world_palm_end.translation();
  motion.obstacles_world = {{at(end.x(), end.y(), end.z()), Vector3(0.05, 0.05, 0.05)}};
  const FreeMotionPlan fallback = plan_arm_free_motion(ik, motion, start, workspace, {}, options);
  ASSERT_TRUE(fallback.ok()) << fallback.why;
  ASSERT_EQ(fallback.joint_targets.size(), straight.joint_targets.size());
  for (std::size_t k = 0; k < straight.joint_targets.size(); ++k)
    EXPECT_EQ(fallback.joint_targets[k], straight.joint_targets[k]) << k;
}

}  // namespace
