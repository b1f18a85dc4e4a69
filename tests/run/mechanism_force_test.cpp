// report.json's mechanism record (codex/run/mechanism_force.hpp): each acting finger's limit is the
// fingertip force limit of its grasp along d_act, a candidate is short of the force exactly when
// its limit is below the need, a candidate without an acting finger has no limit, and a need that
// is not a force is refused.
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/run/mechanism_force.hpp>

#include <gtest/gtest.h>

namespace {

using namespace codex;

template <typename Hand>
std::vector<BasicPrimitiveCandidate<Hand>> two_candidates(const Hand& hand) {
  BasicPrimitiveCandidate<Hand> acting, holding;
  acting.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
  acting.T_object_palm =
      make_pose<double>(Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitZ())), Vector3(0.05, 0, 0.1));
  acting.actuation_finger = static_cast<typename Hand::Finger>(1);
  holding = acting;
  holding.actuation_finger.reset();
  return {acting, holding};
}

template <typename Hand>
void check_record() {
  const Hand hand;
  const auto candidates = two_candidates(hand);
  const Vector3 d_act(0, -1, 0);
  const Vector3 d_palm = candidates[0].T_object_palm.linear().transpose() * d_act;
  const double limit = fingertip_force_limit(hand, candidates[0].q, *candidates[0].actuation_finger,
                                             d_palm, Hand::kJointTorqueLimitNm);
  ASSERT_TRUE(std::isfinite(limit));
  for (const double need : {0.5 * limit, 2.0 * limit}) {
    const nlohmann::json r =
        run::mechanism_force_record(hand, candidates, d_act, {need, false, 120.0});
    EXPECT_DOUBLE_EQ(r.at("force_n").get<double>(), need);
    EXPECT_EQ(r.at("given_as"), "stiffness");
    EXPECT_DOUBLE_EQ(r.at("joint_torque_limit_nm").get<double>(), Hand::kJointTorqueLimitNm);
    EXPECT_EQ(r.at("candidates_short_of_force").get<int>(), need > limit ? 1 : 0);
    const nlohmann::json& per = r.at("finger_limits");
    ASSERT_EQ(per.size(), 2u);
    EXPECT_DOUBLE_EQ(per[0].at("limit_n").get<double>(), limit);
    EXPECT_EQ(per[0].at("finger"), std::string(Hand::finger_name(*candidates[0].actuation_finger)));
    EXPECT_TRUE(per[1].at("finger").is_null());
    EXPECT_TRUE(per[1].at("limit_n").is_null());
    const std::string line = run::mechanism_force_summary(r);
    EXPECT_NE(line.find("from its stiffness"), std::string::npos) << line;
    EXPECT_EQ(line.find("short of it") != std::string::npos, need > limit) << line;
  }
  EXPECT_EQ(run::mechanism_force_record(hand, candidates, d_act, {1.0, true, 0.0}).at("given_as"),
            "force_n");
  for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(run::mechanism_force_record(hand, candidates, d_act, {bad, false, 0.0}), Error);
}

TEST(MechanismForceRecord, GivesEachActingFingersLimitAndCountsTheCandidatesShortOfTheForce) {
  check_record<LeapHand>();
  check_record<AllegroHand>();
}

}  // namespace
