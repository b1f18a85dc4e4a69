// The Analytical baseline's squeeze (DexGraspNet's scheme): fingertips in contact get targets a
// fixed depth past the surface along the inward normal; the acting finger is held a clearance off
// the surface until its press; fingers out of contact keep theirs; bad options are refused by name.
#include <codex/primitive/squeeze.hpp>

#include <gtest/gtest.h>

namespace {

using codex::Pose;
using codex::Vector3;

// A sphere of radius r centred at c (object frame).
codex::Composite ball_at(const Vector3& c, double r) {
  codex::Composite b;
  b.add(codex::Sphere(r), codex::make_pose<double>(codex::Matrix3::Identity(), c));
  return b;
}

struct SqueezeScene {
  codex::LeapHand hand;
  codex::GraspMoveActuatePrimitive primitive{hand};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  Pose T_object_palm = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitX())), Vector3(0.01, -0.02, 0.03));
  SqueezeScene() {
    q = 0.4 * (hand.tree().lower_limits() + hand.tree().upper_limits());
    q(0) = q(4) = q(8) = 0.0;
  }
  Vector3 tip_object(const Eigen::VectorXd& qq, codex::LeapFinger f) const {
    auto s = hand.tree().make_state();
    hand.tree().forward_kinematics(qq, T_object_palm, s);
    return codex::fingertip_position(hand, s, f);
  }
};

TEST(Squeeze, AContactFingertipGoesItsDepthAlongTheInwardNormalAndNoOtherFingerMoves) {
  SqueezeScene s;
  const Vector3 tip = s.tip_object(s.q, codex::LeapFinger::kIndex);
  // A sphere the index fingertip touches from outside, 2 mm away: the inward normal at the tip
  // points at the centre.
  const Vector3 n_in = Vector3(0.3, -0.5, 0.8).normalized();
  const codex::Composite ball = ball_at(tip + (0.03 + 0.002) * n_in, 0.03);
  codex::SqueezeOptions o;
  o.depth_m = 0.008;
  const Eigen::VectorXd q2 =
      codex::squeeze_configuration(s.primitive, ball, s.T_object_palm, s.q, std::nullopt, o);
  const Vector3 moved = s.tip_object(q2, codex::LeapFinger::kIndex) - tip;
  EXPECT_NEAR((moved - 0.010 * n_in).norm(), 0.0, 5e-4) << moved.transpose();
  for (int j = 0; j < 16; ++j) {
    const bool index_joint = j < 4;  // LEAP motors 0-3 are the index finger
    if (!index_joint) {
      EXPECT_EQ(q2(j), s.q(j)) << "joint " << j;
    }
  }
  // The acting finger is held press_clearance_m off the surface along the outward normal (it
  // presses in stage 4); no other finger moves.
  o.press_clearance_m = 0.006;
  const Eigen::VectorXd q3 = codex::squeeze_configuration(s.primitive, ball, s.T_object_palm, s.q,
                                                          codex::LeapFinger::kIndex, o);
  const Vector3 held = s.tip_object(q3, codex::LeapFinger::kIndex) - tip;
  EXPECT_NEAR((held + 0.004 * n_in).norm(), 0.0, 5e-4) << held.transpose();
  EXPECT_NEAR(ball.distance(s.tip_object(q3, codex::LeapFinger::kIndex)), 0.006, 5e-4);
  EXPECT_EQ(q3.tail<12>(), s.q.tail<12>());
  // Without a clearance it keeps its targets.
  o.press_clearance_m = 0.0;
  EXPECT_EQ(codex::squeeze_configuration(s.primitive, ball, s.T_object_palm, s.q,
                                         codex::LeapFinger::kIndex, o),
            s.q);
  // Out of contact: left alone.
  const codex::Composite far = ball_at(tip + 0.1 * n_in, 0.03);
  EXPECT_EQ(codex::squeeze_configuration(s.primitive, far, s.T_object_palm, s.q, std::nullopt, o),
            s.q);
}

TEST(Squeeze, ThePrimitiveClosesToTheSqueezeAndTheResidualAddsOnTop) {
  SqueezeScene s;
  const codex::Composite ball =
      ball_at(s.tip_object(s.q, codex::LeapFinger::kThumb) + Vector3(0, 0, 0.03), 0.03);
  codex::PrimitiveCandidate c;
  c.T_object_palm = s.T_object_palm;
  c.q = s.q;
  const auto squeezed = codex::with_squeeze(s.primitive, ball, c);
  ASSERT_EQ(squeezed.q_squeeze.size(), 16);
  EXPECT_GT((squeezed.q_squeeze - c.q).norm(), 1e-3);
  codex::PrimitiveParameters params;
  params.delta_j_grasp = Eigen::VectorXd::Constant(16, 0.01);
  const auto close = s.primitive.plan(squeezed, params, Pose::Identity(), Pose::Identity(),
                                      Eigen::VectorXd::Zero(16));
  EXPECT_TRUE(close.back().q_target.isApprox(
      s.hand.tree().clamp_to_limits(squeezed.q_squeeze + params.delta_j_grasp), 1e-12));
  // Without a squeeze the close goes to q_cand + the residual, as before.
  EXPECT_TRUE(s.primitive.grasp_target(c, params)
                  .isApprox(s.hand.tree().clamp_to_limits(c.q + params.delta_j_grasp), 1e-12));
  auto bad = squeezed;
  bad.q_squeeze = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(s.primitive.grasp_target(bad, params), codex::Error);
}

TEST(Squeeze, BadOptionsAreRefusedByName) {
  SqueezeScene s;
  const codex::Composite ball = ball_at(Vector3::Zero(), 0.03);
  for (double depth : {-0.01, std::nan("")}) {
    codex::SqueezeOptions o;
    o.depth_m = depth;
    o.press_clearance_m = -depth;  // also refused when negative
    try {
      codex::squeeze_configuration(s.primitive, ball, s.T_object_palm, s.q, std::nullopt, o);
      ADD_FAILURE() << "accepted depth " << depth;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("SqueezeOptions"), std::string::npos) << e.what();
    }
  }
  codex::SqueezeOptions o;
  o.iterations = 0;
  EXPECT_THROW(
      codex::squeeze_configuration(s.primitive, ball, s.T_object_palm, s.q, std::nullopt, o),
      codex::Error);
}

}  // namespace
