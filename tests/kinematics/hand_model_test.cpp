// One typed property fixture that every HandModel instantiates (LEAP and Allegro today): the
// hand's sizes agree with its tree, Jacobians match finite differences of forward kinematics, the
// pad normal is the way the contact point moves under distal flexion, limits are respected by the
// reference posture, the finger names round-trip, and the collision capsules sit on real links.
// A new hand is added to the type list and passes the same checks.
#include <codex/geometry/so3_sampling.hpp>
#include <codex/geometry/segment_distance.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/hand_collision.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace {

using codex::Vector3;

template <typename Hand>
class HandModelProperties : public ::testing::Test {
 protected:
  Hand hand;
  std::mt19937_64 gen{42};

  Eigen::VectorXd random_q() {
    const auto& t = hand.tree();
    Eigen::VectorXd q(Hand::kNumJoints);
    for (int j = 0; j < Hand::kNumJoints; ++j)
      q(j) = t.lower_limits()(j) + std::uniform_real_distribution<double>(0.05, 0.95)(gen) *
                                       (t.upper_limits()(j) - t.lower_limits()(j));
    return q;
  }
};

using Hands = ::testing::Types<codex::LeapHand, codex::AllegroHand>;
TYPED_TEST_SUITE(HandModelProperties, Hands);

TYPED_TEST(HandModelProperties, IsAHandModelWhoseSizesMatchItsTree) {
  using Hand = TypeParam;
  static_assert(codex::HandModel<Hand>);
  const auto& tree = this->hand.tree();
  EXPECT_EQ(tree.num_dofs(), Hand::kNumJoints);
  EXPECT_TRUE(tree.complete());
  EXPECT_EQ(this->hand.reference_posture().size(), Hand::kNumJoints);
  EXPECT_TRUE(tree.within_limits(this->hand.reference_posture(), 0.0));
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const auto finger = codex::finger_at<Hand>(f);
    const auto& links = this->hand.finger_links(finger);
    ASSERT_FALSE(links.empty());
    EXPECT_EQ(*std::prev(links.end()), this->hand.fingertip_link(finger));  // chain ends at the tip
    EXPECT_NEAR(this->hand.pad_normal(finger).norm(), 1.0, 1e-12);
    EXPECT_EQ(Hand::finger_from_name(Hand::finger_name(finger)), finger);
  }
  EXPECT_FALSE(Hand::finger_from_name("pinky").has_value());
  for (const auto& c : this->hand.collision_capsules()) {
    EXPECT_GE(c.link, 0);
    EXPECT_LT(c.link, tree.num_links());
    EXPECT_GT(c.radius, 0.0);
  }
}

// Every fingertip's contact-point Jacobian (floating base included) against central differences.
TYPED_TEST(HandModelProperties, JacobiansMatchFiniteDifferences) {
  using Hand = TypeParam;
  const auto& tree = this->hand.tree();
  auto s = tree.make_state();
  codex::KinematicTree::Jacobian J(6, 6 + Hand::kNumJoints);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = this->random_q();
    const codex::Pose base = codex::make_pose<double>(codex::random_rotation(this->gen),
                                                      codex::random_normal3(this->gen) * 0.1);
    tree.forward_kinematics(q, base, s);
    for (int f = 0; f < Hand::kNumFingers; ++f) {
      const auto finger = codex::finger_at<Hand>(f);
      const int link = this->hand.fingertip_link(finger);
      const Vector3 p_link = this->hand.fingertip_point(finger);
      tree.floating_point_jacobian(s, link, p_link, J);
      const double h = 1e-6;
      for (int j = 0; j < Hand::kNumJoints; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp(j) += h;
        qm(j) -= h;
        auto sp = tree.make_state(), sm = tree.make_state();
        tree.forward_kinematics(qp, base, sp);
        tree.forward_kinematics(qm, base, sm);
        const Vector3 fd = (sp.T_world_link[static_cast<std::size_t>(link)] * p_link -
                            sm.T_world_link[static_cast<std::size_t>(link)] * p_link) /
                           (2 * h);
        EXPECT_LT((J.block<3, 1>(0, 6 + j) - fd).norm(), 1e-7)
            << Hand::kName << " finger " << f << " joint " << j;
      }
    }
  }
}

// The outward pad normal points the way the contact point moves when the finger's last joint flexes
// (towards what the finger closes on), to within 30 degrees: exactly for LEAP, whose normal is
// defined so; for Allegro it is the motion of the tip sphere's centre, 24 degrees off the motion of
// the contact point on the sphere's surface.
TYPED_TEST(HandModelProperties, PadNormalIsTheWayTheTipClosesUnderDistalFlexion) {
  using Hand = TypeParam;
  const auto& tree = this->hand.tree();
  const Eigen::VectorXd q = this->hand.reference_posture();
  auto s = tree.make_state();
  tree.forward_kinematics(q, codex::Pose::Identity(), s);
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const auto finger = codex::finger_at<Hand>(f);
    const auto& links = this->hand.finger_links(finger);
    const int tip_link = *std::prev(links.end());
    const int dof = tree.dof_of_joint(tree.joint_of_link(tip_link));
    Eigen::VectorXd qp = q;
    qp(dof) += 1e-6;
    auto sp = tree.make_state();
    tree.forward_kinematics(qp, codex::Pose::Identity(), sp);
    const Vector3 motion = (codex::fingertip_position(this->hand, sp, finger) -
                            codex::fingertip_position(this->hand, s, finger))
                               .normalized();
    EXPECT_GT(motion.dot(codex::pad_normal_world(this->hand, s, finger)), std::cos(M_PI / 6))
        << Hand::kName << " finger " << f;
  }
}

// With the hand straight (all joints at 0, or at the nearest limit) no two fingers' capsules meet,
// so the finger-finger constraint of synthesis starts satisfiable.
TYPED_TEST(HandModelProperties, StraightFingersDoNotTouchEachOther) {
  using Hand = TypeParam;
  const auto& tree = this->hand.tree();
  const Eigen::VectorXd q = tree.clamp_to_limits(Eigen::VectorXd::Zero(Hand::kNumJoints));
  auto s = tree.make_state();
  tree.forward_kinematics(q, codex::Pose::Identity(), s);
  const auto& caps = this->hand.collision_capsules();
  const auto finger_of = [&](int link) {
    for (int f = 0; f < Hand::kNumFingers; ++f) {
      const auto& links = this->hand.finger_links(codex::finger_at<Hand>(f));
      if (std::find(std::next(links.begin()), links.end(), link) != links.end()) return f;
    }
    return -1;
  };
  for (std::size_t a = 0; a < caps.size(); ++a)
    for (std::size_t b = a + 1; b < caps.size(); ++b) {
      const int fa = finger_of(caps[a].link), fb = finger_of(caps[b].link);
      if (fa < 0 || fb < 0 || fa == fb) continue;
      const auto& Ta = s.T_world_link[static_cast<std::size_t>(caps[a].link)];
      const auto& Tb = s.T_world_link[static_cast<std::size_t>(caps[b].link)];
      const auto cp = codex::closest_points_between_segments(
          Ta * caps[a].a_link, Ta * caps[a].b_link, Tb * caps[b].a_link, Tb * caps[b].b_link);
      EXPECT_GT(cp.distance - caps[a].radius - caps[b].radius, 0.0)
          << Hand::kName << ": fingers " << fa << " and " << fb;
    }
}

// One contact model: each contact point lies on the surface of its fingertip link's collision
// geometry (what the simulator collides with), with the pad normal as that surface's outward
// normal there, and inside no other capsule of the fingertip. Allegro's fingertip capsule is its
// tip sphere swept along the link; LEAP's is a tip sphere at the head point.
TYPED_TEST(HandModelProperties, EachContactPointLiesOnItsFingertipsCollisionSurface) {
  using Hand = TypeParam;
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const auto finger = codex::finger_at<Hand>(f);
    const Vector3 p = this->hand.fingertip_point(finger);
    double nearest = std::numeric_limits<double>::infinity();
    Vector3 normal = Vector3::Zero();
    for (const auto& c : this->hand.collision_capsules()) {
      if (c.link != this->hand.fingertip_link(finger)) continue;
      const Vector3 ab = c.b_link - c.a_link;
      const double t =
          c.is_sphere() ? 0.0 : std::clamp((p - c.a_link).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const Vector3 closest = c.a_link + t * ab;
      const double gap = (p - closest).norm() - c.radius;
      EXPECT_GT(gap, -1e-9) << Hand::kName << " finger " << f << ": inside a fingertip capsule";
      if (gap < nearest) {
        nearest = gap;
        normal = (p - closest).normalized();
      }
    }
    EXPECT_NEAR(nearest, 0.0, 1e-9) << Hand::kName << " finger " << f;
    EXPECT_NEAR(normal.dot(this->hand.pad_normal(finger)), 1.0, 1e-9)
        << Hand::kName << " finger " << f;
  }
}

TEST(AllegroHand, ZeroPoseReproducesTheSourceModelsLinkPoses) {
  const codex::AllegroHand hand;
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(Eigen::VectorXd::Zero(16), codex::Pose::Identity(), s);
  const auto at = [&](codex::AllegroFinger f, int k) {
    return s.T_world_link[static_cast<std::size_t>(hand.finger_links(f)[static_cast<std::size_t>(k)])];
  };
  using F = codex::AllegroFinger;
  EXPECT_LT((at(F::kIndex, 3).translation() - Vector3(0, 0.052983, 0.201844)).norm(), 1e-9);
  EXPECT_LT((at(F::kMiddle, 2).translation() - Vector3(0, 0, 0.1661)).norm(), 1e-9);
  EXPECT_LT((at(F::kRing, 1).translation() - Vector3(0, -0.044929, 0.109796)).norm(), 1e-9);
  EXPECT_LT((at(F::kThumb, 3).translation() - Vector3(-0.0132, 0.125565, 0.012616)).norm(), 1e-9);
  EXPECT_LT((at(F::kThumb, 3).linear() -
             codex::rpy_to_rotation(3.14159, -1.48353, 1.5708))
                .norm(),
            1e-9);
  // The middle fingertip's contact point: 26.7 mm up link_7, 12 mm towards the palm side.
  EXPECT_LT((hand.fingertip_position(s, F::kMiddle) - Vector3(0.012, 0, 0.2045 + 0.0267)).norm(),
            1e-9);
  // Flexing the middle finger's first flexion joint (joint 5) about +y swings its tip towards +x.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  q(5) = 0.5;
  hand.tree().forward_kinematics(q, codex::Pose::Identity(), s);
  EXPECT_GT(hand.fingertip_position(s, F::kMiddle).x(), 0.05);
  EXPECT_EQ(hand.tree().lower_limits()(12), 0.263);
  EXPECT_EQ(hand.tree().upper_limits()(15), 1.719);
}

}  // namespace
