// The Simulator conformance suite (tests only): properties every codex Simulator must have, as a
// typed GoogleTest suite that each adapter instantiates. An adapter provides a fixture traits
// class and instantiates the suite:
//
//   template <> struct codex::testing::SimulatorTraits<MySim> {
//     using Hand = ...;                       // the hand it simulates
//     static const Hand& hand();
//     static MySim make();                     // a fresh simulator
//     static Pose start_pose();                // an object start pose on its table
//   };
//   INSTANTIATE_TYPED_TEST_SUITE_P(MyAdapter, SimulatorConformance, ::testing::Types<MySim>);
//
// The properties: the concept holds (checked member by member); reset() puts the object where it
// is asked and the reads are finite and sized for the hand; an untouched object stays at rest; the
// palm reaches a commanded pose and the joints their targets in free space; and a reset with the
// same seed replays the same episode exactly.
#pragma once

#include <codex/env/backend.hpp>
#include <codex/geometry/se3.hpp>

#include <gtest/gtest.h>

namespace codex::testing {

template <typename Sim>
struct SimulatorTraits;  // specialised by each adapter's test

template <typename Sim>
class SimulatorConformance : public ::testing::Test {
 protected:
  using Traits = SimulatorTraits<Sim>;
  using Hand = typename Traits::Hand;
  static_assert(check_simulator<Sim, Hand>());

  // A palm pose 25 cm above the start, palm level, with the joints at the middle of their ranges.
  static Pose palm_above(const Pose& start) {
    return make_pose<double>(Matrix3::Identity(), start.translation() + Vector3(0, 0, 0.25));
  }
  static Eigen::VectorXd mid_range() {
    const auto& t = Traits::hand().tree();
    return 0.5 * (t.lower_limits() + t.upper_limits());
  }
  // Follows palm and joint targets for `seconds` in steps of 50 ms, as the primitive does.
  static void hold(Sim& sim, const Pose& palm, const Eigen::VectorXd& q, double seconds) {
    for (double t = 0; t < seconds - 1e-9; t += 0.05) {
      sim.command(palm, q);
      sim.advance(0.05);
    }
  }
};

TYPED_TEST_SUITE_P(SimulatorConformance);

TYPED_TEST_P(SimulatorConformance, ResetPlacesTheObjectAndTheReadsAreSizedAndFinite) {
  using Traits = typename TestFixture::Traits;
  using Hand = typename TestFixture::Hand;
  TypeParam sim = Traits::make();
  const Pose start = Traits::start_pose();
  sim.reset(start, 3);
  const PoseDistance d = pose_distance(sim.object_pose(), start);
  EXPECT_LT(d.translation, 2e-3);
  EXPECT_LT(d.angle, 0.02);
  const Eigen::VectorXd q = sim.joint_positions();
  ASSERT_EQ(q.size(), Hand::kNumJoints);
  EXPECT_TRUE(q.allFinite());
  EXPECT_TRUE(sim.palm_pose().matrix().allFinite());
  EXPECT_TRUE(std::isfinite(sim.mechanism_displacement()));
  for (int f = 0; f < Hand::kNumFingers; ++f)
    EXPECT_TRUE(sim.fingertip_force(finger_at<Hand>(f)).allFinite()) << f;
}

TYPED_TEST_P(SimulatorConformance, AnUntouchedObjectStaysAtRest) {
  using Traits = typename TestFixture::Traits;
  TypeParam sim = Traits::make();
  const Pose start = Traits::start_pose();
  sim.reset(start, 4);
  TestFixture::hold(sim, TestFixture::palm_above(start), sim.joint_positions(), 0.5);
  const PoseDistance d = pose_distance(sim.object_pose(), start);
  EXPECT_LT(d.translation, 5e-3);
  EXPECT_LT(d.angle, 0.05);
  EXPECT_LT(std::abs(sim.mechanism_displacement()), 0.01);
}

TYPED_TEST_P(SimulatorConformance, ThePalmAndTheJointsReachTheirTargetsInFreeSpace) {
  using Traits = typename TestFixture::Traits;
  TypeParam sim = Traits::make();
  const Pose start = Traits::start_pose();
  sim.reset(start, 5);
  Pose target = TestFixture::palm_above(start);
  target.translation() += Vector3(0.03, -0.02, 0.02);
  const Eigen::VectorXd q = TestFixture::mid_range();
  TestFixture::hold(sim, target, q, 1.0);
  EXPECT_LT(pose_distance(sim.palm_pose(), target).translation, 0.01);
  EXPECT_LT(pose_distance(sim.palm_pose(), target).angle, 0.05);
  EXPECT_LT((sim.joint_positions() - q).cwiseAbs().maxCoeff(), 0.2);
}

TYPED_TEST_P(SimulatorConformance, TheSameSeedReplaysTheSameEpisode) {
  using Traits = typename TestFixture::Traits;
  const Pose start = Traits::start_pose();
  const auto run = [&](TypeParam& sim) {
    sim.reset(start, 11);
    Pose palm = TestFixture::palm_above(start);
    TestFixture::hold(sim, palm, TestFixture::mid_range(), 0.3);
    palm.translation().z() -= 0.05;
    TestFixture::hold(sim, palm, sim.joint_positions(), 0.3);
    return std::make_pair(sim.palm_pose().matrix().eval(), sim.object_pose().matrix().eval());
  };
  TypeParam a = Traits::make(), b = Traits::make();
  const auto first = run(a), again = run(a), other = run(b);
  EXPECT_EQ(first.first, again.first);
  EXPECT_EQ(first.second, again.second);
  EXPECT_EQ(first.first, other.first);
  EXPECT_EQ(first.second, other.second);
}

REGISTER_TYPED_TEST_SUITE_P(SimulatorConformance,
                            ResetPlacesTheObjectAndTheReadsAreSizedAndFinite,
                            AnUntouchedObjectStaysAtRest,
                            ThePalmAndTheJointsReachTheirTargetsInFreeSpace,
                            TheSameSeedReplaysTheSameEpisode);

}  // namespace codex::testing
