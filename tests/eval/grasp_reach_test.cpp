// The per-start grasp choice (codex/eval/grasp_reach.hpp): the palm poses a grasp asks of the arm,
// the graded order the choice walks, the first reachable candidate per start, the training
// environment's draw among reachable candidates, and refused input.
#include <codex/env/primitive_env.hpp>
#include <codex/eval/grasp_reach.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <string>
#include <vector>

#include "../support/kinematic_sim.hpp"

namespace {

using codex::Matrix3;
using codex::Pose;
using codex::Vector3;

struct Fixture {
  codex::LeapHand hand;
  codex::GraspMoveActuatePrimitive primitive{hand};
  std::vector<codex::PrimitiveCandidate> candidates;
  Pose T_goal = codex::make_pose<double>(Matrix3::Identity(), Vector3(0.5, 0.1, 0.3));
  Pose T_home = codex::make_pose<double>(Matrix3::Identity(), Vector3(0.5, 0, 0.4));
  Fixture() {
    // Three grasps: from -x (palm behind the object), from +y and from above, each 8 cm out.
    const Vector3 offsets[] = {Vector3(-0.08, 0, 0.05), Vector3(0, 0.08, 0.05),
                               Vector3(0, 0, 0.12)};
    const Matrix3 turns[] = {Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY())),
                             Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitX())),
                             Matrix3(Eigen::AngleAxisd(M_PI, Vector3::UnitX()))};
    for (int k = 0; k < 3; ++k) {
      codex::PrimitiveCandidate c;
      c.T_object_palm = codex::make_pose<double>(turns[k], offsets[k]);
      c.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
      c.actuation_finger = codex::LeapFinger::kIndex;
      candidates.push_back(c);
    }
  }
  Pose start(double x, double y, double yaw) const {
    return codex::make_pose<double>(Matrix3(Eigen::AngleAxisd(yaw, Vector3::UnitZ())),
                                    Vector3(x, y, 0.1));
  }
};

// A reach check that takes every palm path with x below a bound, and counts its calls.
struct ReachBelowX {
  double x_max;
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  codex::PalmReachCheck check() const {
    return [x = x_max, calls = calls](std::span<const Pose> path, std::string* why) {
      ++*calls;
      for (const Pose& T : path)
        if (T.translation().x() > x) {
          if (why) *why = "x = " + std::to_string(T.translation().x()) + " past the bound";
          return false;
        }
      return true;
    };
  }
};

bool all_below(const std::vector<Pose>& poses, double x_max) {
  return std::all_of(poses.begin(), poses.end(),
                     [&](const Pose& T) { return T.translation().x() <= x_max; });
}

TEST(GraspPalmPoses, AreTheCandidatesGraspAtTheStartBackedOffAndAtTheGoal) {
  Fixture f;
  const auto& c = f.candidates[0];
  const Pose s = f.start(0.45, -0.05, 0.3);
  const codex::GraspPalmPoses p = codex::grasp_palm_poses(f.primitive, c, s, f.T_goal, f.T_home);
  EXPECT_TRUE(p.grasp.isApprox(s * c.T_object_palm, 1e-12));
  EXPECT_TRUE(p.at_goal.isApprox(f.T_goal * c.T_object_palm, 1e-12));
  // The pre-grasp is the grasp moved back along the approach by the primitive's backoff, with the
  // same orientation.
  EXPECT_TRUE(p.pre_grasp.linear().isApprox(p.grasp.linear(), 1e-12));
  EXPECT_NEAR((p.pre_grasp.translation() - p.grasp.translation()).norm(),
              codex::PrimitiveGeometry{}.backoff_m, 1e-9);
  // The approach is the plan's palm targets after the pre-grasp, in order: they close in on the
  // grasp and pass through it.
  std::vector<Pose> after;
  for (const codex::PrimitiveTarget& t :
       f.primitive.plan(c, {}, s, f.T_home, Eigen::VectorXd::Zero(codex::LeapHand::kNumJoints)))
    if (t.stage != codex::PrimitiveStage::kPreContact) after.push_back(t.T_world_palm);
  ASSERT_EQ(p.approach.size(), after.size());
  ASSERT_GE(p.approach.size(), 2u);
  for (std::size_t k = 0; k < after.size(); ++k)
    EXPECT_TRUE(p.approach[k].isApprox(after[k], 1e-12)) << k;
  EXPECT_TRUE(std::any_of(p.approach.begin(), p.approach.end(),
                          [&](const Pose& T) { return T.isApprox(p.grasp, 1e-12); }));
  EXPECT_LT((p.approach.front().translation() - p.grasp.translation()).norm(),
            (p.pre_grasp.translation() - p.grasp.translation()).norm());
}

TEST(GraspPalmPoses, MoveWithTheStartAndNotWithTheHome) {
  Fixture f;
  const auto& c = f.candidates[1];
  const Pose s = f.start(0.5, 0, 0.2);
  const auto a = codex::grasp_palm_poses(f.primitive, c, s, f.T_goal, f.T_home);
  // The object moved on the table: the grasp and the pre-grasp move rigidly with it.
  const Pose shift = codex::make_pose<double>(Matrix3(Eigen::AngleAxisd(0.4, Vector3::UnitZ())),
                                              Vector3(0.03, -0.07, 0));
  const auto b = codex::grasp_palm_poses(f.primitive, c, shift * s, f.T_goal, f.T_home);
  EXPECT_TRUE(b.grasp.isApprox(shift * a.grasp, 1e-9));
  EXPECT_TRUE(b.pre_grasp.isApprox(shift * a.pre_grasp, 1e-9));
  EXPECT_TRUE(b.at_goal.isApprox(a.at_goal, 1e-12));
  // Where the palm waits does not change where it must go.
  const Pose other_home = codex::make_pose<double>(Matrix3::Identity(), Vector3(0.2, 0.3, 0.6));
  const auto h = codex::grasp_palm_poses(f.primitive, c, s, f.T_goal, other_home);
  EXPECT_TRUE(h.pre_grasp.isApprox(a.pre_grasp, 1e-12));
  EXPECT_TRUE(h.grasp.isApprox(a.grasp, 1e-12));
}

TEST(GraspReach, ChecksThePreGraspWithItsApproachThenTheGoalAndStopsAtTheFirstRefused) {
  codex::GraspPalmPoses p;
  p.pre_grasp = codex::make_pose<double>(Matrix3::Identity(), Vector3(0.1, 0, 0));
  p.approach = {codex::make_pose<double>(Matrix3::Identity(), Vector3(0.2, 0, 0)),
                codex::make_pose<double>(Matrix3::Identity(), Vector3(0.3, 0, 0))};
  p.grasp = p.approach.back();
  p.at_goal = codex::make_pose<double>(Matrix3::Identity(), Vector3(0.5, 0, 0));
  ReachBelowX all{1.0}, two{0.4}, first{0.15}, none{0.0};
  EXPECT_TRUE(codex::check_grasp_reach(p, all.check()).ok());
  EXPECT_EQ(*all.calls, 2);
  const auto r = codex::check_grasp_reach(p, two.check());
  EXPECT_TRUE(r.approach && !r.at_goal && !r.ok());
  EXPECT_NE(r.why.find("the palm at the goal: x = 0.5"), std::string::npos) << r.why;
  // The pre-grasp alone is taken; the approach from it is not, so the candidate is refused there.
  const auto a = codex::check_grasp_reach(p, first.check());
  EXPECT_FALSE(a.approach || a.at_goal);
  EXPECT_EQ(*first.calls, 1);
  EXPECT_NE(a.why.find("the pre-grasp and the approach from it: x = 0.2"), std::string::npos)
      << a.why;
  const auto n = codex::check_grasp_reach(p, none.check());
  EXPECT_FALSE(n.approach || n.at_goal);
  EXPECT_EQ(*none.calls, 1);
  EXPECT_NE(n.why.find("the pre-grasp and the approach from it: x = 0.1"), std::string::npos)
      << n.why;
  EXPECT_THROW(codex::check_grasp_reach(p, codex::PalmReachCheck{}), codex::Error);
}

TEST(GradedOrder, IsBestFirstInTheGradedOrderAndKeepsTheLowerIndexOnATie) {
  std::vector<codex::EvaluationSummary> s(5);
  s[0].success = 0.2;
  s[1].success = 0.6;
  s[2].success = 0.2, s[2].held = 0.9;
  s[3].success = 0.6;  // ties candidate 1
  s[4].success = 0.0, s[4].held = 1.0, s[4].mean_reward = 3;
  const auto order = codex::graded_order(s);
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 3, 2, 0, 4}));
  EXPECT_EQ(order.front(), codex::best_candidate(s));
  // Every pair in the order: none later is strictly better than one before it.
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b)
      EXPECT_FALSE(codex::graded_better(s[order[b]], s[order[a]])) << a << " " << b;
  EXPECT_TRUE(codex::graded_order({}).empty());
}

TEST(PerStartChoice, TakesTheFirstCandidateInTheOrderTheArmReachesFromEachStart) {
  Fixture f;
  // Starts spread along x: the farther the object, the fewer palm poses fall below the bound.
  std::vector<Pose> starts;
  for (double x : {0.30, 0.40, 0.50, 0.68, 0.90}) starts.push_back(f.start(x, 0, 0));
  const ReachBelowX reach{0.665};
  // Candidate 1's pre-grasp is 1.2 cm past the object's x, candidate 0's 2.2 cm short of it.
  const std::vector<std::size_t> order = {1, 0, 2};
  const auto choice = codex::choose_per_start(f.primitive, f.candidates, order, starts, f.T_goal,
                                              f.T_home, reach.check());
  ASSERT_EQ(choice.candidate.size(), starts.size());
  ASSERT_EQ(choice.reachable.size(), starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    // The expected choice, by brute force over the order.
    std::optional<std::size_t> want;
    for (std::size_t c : order) {
      const auto p =
          codex::grasp_palm_poses(f.primitive, f.candidates[c], starts[i], f.T_goal, f.T_home);
      if (p.pre_grasp.translation().x() <= 0.665 && all_below(p.approach, 0.665) &&
          p.at_goal.translation().x() <= 0.665) {
        want = c;
        break;
      }
    }
    EXPECT_EQ(choice.reachable[i], want.has_value()) << i;
    EXPECT_EQ(choice.candidate[i], want.value_or(order.front())) << i;
  }
  // The near starts take candidate 1, the first in the order; at 0.68 m its palm is past the
  // bound and candidate 0's poses are not; the farthest (0.9 m) reaches none and falls back to the
  // first.
  EXPECT_EQ(choice.candidate[0], 1u);
  EXPECT_TRUE(choice.reachable[0]);
  EXPECT_EQ(choice.candidate[3], 0u);
  EXPECT_TRUE(choice.reachable[3]);
  EXPECT_FALSE(choice.reachable[4]);
  EXPECT_EQ(choice.candidate[4], 1u);
  EXPECT_EQ(choice.unreachable_starts(),
            static_cast<std::size_t>(
                std::count(choice.reachable.begin(), choice.reachable.end(), false)));
  EXPECT_GE(choice.unreachable_starts(), 1u);
  EXPECT_EQ(choice.checks, static_cast<std::size_t>(reach.calls->load()));
}

TEST(PerStartChoice, FollowsTheOrderItIsGiven) {
  Fixture f;
  const std::vector<Pose> starts = {f.start(0.4, 0, 0), f.start(0.45, 0.05, 0.5)};
  const ReachBelowX all{10.0};
  for (const std::vector<std::size_t>& order :
       {std::vector<std::size_t>{2, 0, 1}, std::vector<std::size_t>{1}}) {
    const auto choice = codex::choose_per_start(f.primitive, f.candidates, order, starts, f.T_goal,
                                                f.T_home, all.check());
    for (std::size_t c : choice.candidate) EXPECT_EQ(c, order.front());
    EXPECT_EQ(choice.unreachable_starts(), 0u);
  }
}

TEST(PerStartChoice, RefusesAnOrderThatIsNotOneOfTheCandidatesOnceAndAMissingCheck) {
  Fixture f;
  const std::vector<Pose> starts = {f.start(0.4, 0, 0)};
  const ReachBelowX all{10.0};
  const auto refuses = [&](const std::vector<std::size_t>& order, const std::string& needle) {
    try {
      codex::choose_per_start(f.primitive, f.candidates, order, starts, f.T_goal, f.T_home,
                              all.check());
      ADD_FAILURE() << "accepted " << needle;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refuses({}, "names no candidate");
  refuses({0, 3}, "candidate 3 of 3");
  refuses({1, 0, 1}, "candidate 1 twice");
  EXPECT_THROW(codex::choose_per_start(f.primitive, f.candidates, {0}, starts, f.T_goal, f.T_home,
                                       codex::PalmReachCheck{}),
               codex::Error);
  EXPECT_THROW(codex::reach_predicate(f.primitive, f.candidates, f.T_goal, f.T_home,
                                      codex::PalmReachCheck{}),
               codex::Error);
  const auto pred =
      codex::reach_predicate(f.primitive, f.candidates, f.T_goal, f.T_home, all.check());
  EXPECT_TRUE(pred(2, starts[0]));
  EXPECT_THROW(pred(3, starts[0]), codex::Error);
}

// The training environment with a reach predicate draws its episodes' candidates among those the
// arm reaches from each start.
struct EnvFixture : Fixture {
  codex::PrimitiveEnvConfig config;
  EnvFixture() {
    config.T_world_object_start = start(0.5, 0, 0);
    config.task.T_world_object_goal = T_goal;
    config.start_region_m = Eigen::Vector2d(0.2, 0.2);
    auto st = hand.tree().make_state();
    hand.tree().forward_kinematics(candidates[0].q, candidates[0].T_object_palm, st);
    config.task.p_act_object = hand.fingertip_position(st, codex::LeapFinger::kIndex);
    config.task.d_act_object = Vector3(-1, 0, 0);
  }
  codex::PrimitiveEnv<codex::testing::KinematicSim> make(int n) const {
    std::vector<codex::testing::KinematicSim> sims;
    for (int i = 0; i < n; ++i)
      sims.emplace_back(hand, candidates[0].q, candidates[0].actuation_finger,
                        config.task.d_act_object);
    codex::PrimitiveEnvConfig c = config;
    c.num_threads = 2;
    return {primitive, std::move(sims), candidates, c};
  }
};

// The candidate an observation names: its one-hot block is the candidate's actuation finger, so
// compare the whole candidate part of the observation instead.
std::size_t observed_candidate(const Eigen::VectorXd& obs,
                               const std::vector<codex::PrimitiveCandidate>& candidates) {
  for (std::size_t c = 0; c < candidates.size(); ++c)
    if (obs.head(codex::kPrimitiveObservationSize) == codex::primitive_observation(candidates[c]))
      return c;
  return candidates.size();
}

TEST(PrimitiveEnvReach, EpisodesDrawOnlyCandidatesTheArmReachesFromTheirStart) {
  EnvFixture f;
  // Only candidate 1 is reachable, and only from starts with y > 0; elsewhere none is.
  f.config.candidate_reachable = [](std::size_t c, const Pose& s) {
    return c == 1 && s.translation().y() > 0;
  };
  auto env = f.make(8);
  Eigen::MatrixXd obs = env.reset(11);
  int with_y_positive = 0, elsewhere_other = 0;
  for (int k = 0; k < 6; ++k) {
    for (int i = 0; i < env.num_envs(); ++i) {
      const double y =
          env.simulators()[static_cast<std::size_t>(i)].object_pose().translation().y();
      const std::size_t c = observed_candidate(obs.col(i), f.candidates);
      ASSERT_LT(c, f.candidates.size());
      if (y > 0) {
        EXPECT_EQ(c, 1u) << "episode " << k << " env " << i;
        ++with_y_positive;
      } else {
        elsewhere_other += c != 1;
      }
    }
    obs = env.step(Eigen::MatrixXd::Zero(38, env.num_envs())).observations;
  }
  EXPECT_GT(with_y_positive, 5);
  // Where none is reachable the first draw stands, so the other candidates still appear.
  EXPECT_GT(elsewhere_other, 0);
}

TEST(PrimitiveEnvReach, WithoutAPredicateTheDrawIsAsBefore) {
  EnvFixture f;
  auto a = f.make(4);
  f.config.candidate_reachable = [](std::size_t, const Pose&) { return true; };
  auto b = f.make(4);
  // A predicate that passes everything changes no draw.
  EXPECT_EQ(a.reset(5), b.reset(5));
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(38, 4);
  EXPECT_EQ(a.step(zero).observations, b.step(zero).observations);
}

}  // namespace
