// The library's evaluation over any Simulator (here the kinematic test double): summaries in closed
// form, the oracle's tie rule, thread-count independence, the grasp choice, and bad input.
#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_reach.hpp>
#include <codex/eval/grasp_screening.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>

#include "../support/kinematic_sim.hpp"

namespace {

using codex::Pose;
using codex::Vector3;

codex::EpisodeResult episode(bool success, bool dropped, double reward) {
  codex::EpisodeResult e;
  e.reward.success = e.reward.correct_movement = e.reward.correct_actuation = success;
  e.reward.grasped = true;
  e.reward.dropped = dropped;
  e.reward.stable = !dropped;
  e.reward.reward = reward;
  return e;
}

TEST(Evaluation, WilsonIntervalsMatchTheirClosedForm) {
  // 0 of 10: [0, z^2 / (n + z^2)]; 5 of 10: symmetric about 1/2 (both from the formula by hand).
  const auto zero = codex::wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(zero.low, 0.0);
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_NEAR(zero.high, z2 / (10 + z2), 1e-12);
  const auto half = codex::wilson_interval(5, 10);
  EXPECT_NEAR(half.low + half.high, 1.0, 1e-12);
  EXPECT_NEAR(half.low, 0.2365931, 1e-6);
  const auto all = codex::wilson_interval(50, 50);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  EXPECT_NEAR(all.low, 50 / (50 + z2), 1e-12);
  // More trials, narrower; no trials, no information.
  EXPECT_LT(codex::wilson_interval(50, 100).high - codex::wilson_interval(50, 100).low,
            half.high - half.low);
  EXPECT_DOUBLE_EQ(codex::wilson_interval(0, 0).high, 1.0);
  EXPECT_DOUBLE_EQ(codex::quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(codex::quantile({1, 2}, 0.9), 1.9);
  EXPECT_DOUBLE_EQ(codex::quantile({}, 0.5), 0.0);
}

TEST(Evaluation, SummariesSeparateFunctionGoalPoseAndPartialSuccesses) {
  std::vector<codex::EpisodeResult> e(4);
  e[0].reward.correct_movement = true;  // movement only
  e[0].reward.reached_goal_pose = true;
  e[1].reward.correct_actuation = true;  // actuation only
  e[2].reward.correct_movement = e[2].reward.correct_actuation = true;
  e[3].reward.reached_goal_pose = true;  // reached T*, function not achieved
  for (int i = 0; i < 4; ++i) e[static_cast<std::size_t>(i)].reward.slip_m = 0.001 * (i + 1);
  const auto s = codex::summarise(e);
  EXPECT_DOUBLE_EQ(s.correct_movement, 0.5);
  EXPECT_DOUBLE_EQ(s.reached_goal_pose, 0.5);
  EXPECT_DOUBLE_EQ(s.movement_only, 0.25);
  EXPECT_DOUBLE_EQ(s.actuation_only, 0.25);
  EXPECT_DOUBLE_EQ(s.slip_median_m, 0.0025);
  EXPECT_NEAR(s.correct_movement_ci.low, codex::wilson_interval(2, 4).low, 1e-15);
}

TEST(Evaluation, SummariesAreTheFractionsOfTheirEpisodes) {
  const std::vector<codex::EpisodeResult> e = {episode(true, false, 4.0), episode(false, true, 0.0),
                                               episode(false, false, 1.0),
                                               episode(true, false, 3.0)};
  const auto s = codex::summarise(e);
  EXPECT_EQ(s.trials, 4);
  EXPECT_DOUBLE_EQ(s.success, 0.5);
  EXPECT_DOUBLE_EQ(s.grasp_stability, 0.75);
  EXPECT_DOUBLE_EQ(s.dropped, 0.25);
  EXPECT_DOUBLE_EQ(s.mean_reward, 2.0);
  const auto per = codex::summarise_per_candidate(e, 2);
  ASSERT_EQ(per.size(), 2u);
  EXPECT_DOUBLE_EQ(per[0].success, 0.5);
  EXPECT_DOUBLE_EQ(per[1].mean_reward, 2.0);
  EXPECT_THROW(codex::summarise_per_candidate(e, 3), codex::Error);
  EXPECT_THROW(codex::summarise_per_candidate(e, 0), codex::Error);
  EXPECT_EQ(codex::summarise({}).trials, 0);
}

// Each failed trial has one reason, the first that applies: a robot fault before a drop, a drop
// before a missing actuation, which comes before a function not achieved; the counts add up to
// the trials, successes under kNone.
TEST(Evaluation, EachFailedTrialHasTheFirstReasonThatApplies) {
  using codex::RobotFault;
  using codex::TrialFailure;
  const auto reward = [](bool grasped, bool dropped, bool actuated, bool success, RobotFault f) {
    codex::RewardBreakdown r;
    r.grasped = grasped;
    r.dropped = dropped;
    r.correct_actuation = actuated;
    r.success = success;
    r.robot_fault = f;
    return r;
  };
  EXPECT_EQ(codex::trial_failure(reward(true, false, true, true, RobotFault::kNone)),
            TrialFailure::kNone);
  EXPECT_EQ(codex::trial_failure(reward(false, true, false, false, RobotFault::kCollision)),
            TrialFailure::kCollision);
  EXPECT_EQ(codex::trial_failure(reward(true, false, true, false, RobotFault::kUnreachable)),
            TrialFailure::kUnreachable);
  EXPECT_EQ(codex::trial_failure(reward(true, false, false, false, RobotFault::kIk)),
            TrialFailure::kIk);
  EXPECT_EQ(codex::trial_failure(reward(false, false, true, false, RobotFault::kNone)),
            TrialFailure::kDrop);
  EXPECT_EQ(codex::trial_failure(reward(true, true, true, false, RobotFault::kNone)),
            TrialFailure::kDrop);
  EXPECT_EQ(codex::trial_failure(reward(true, false, false, false, RobotFault::kNone)),
            TrialFailure::kNoActuation);
  EXPECT_EQ(codex::trial_failure(reward(true, false, true, false, RobotFault::kNone)),
            TrialFailure::kGoal);
  std::vector<codex::EpisodeResult> e(5);
  e[0].reward = reward(true, false, true, true, RobotFault::kNone);
  e[1].reward = reward(true, false, true, false, RobotFault::kIk);
  e[2].reward = reward(true, false, true, false, RobotFault::kIk);
  e[3].reward = reward(true, true, false, false, RobotFault::kNone);
  e[4].reward = reward(true, false, false, false, RobotFault::kNone);
  const auto s = codex::summarise(e);
  EXPECT_EQ(s.failed(TrialFailure::kNone), 1);
  EXPECT_EQ(s.failed(TrialFailure::kIk), 2);
  EXPECT_EQ(s.failed(TrialFailure::kDrop), 1);
  EXPECT_EQ(s.failed(TrialFailure::kNoActuation), 1);
  EXPECT_EQ(s.failed(TrialFailure::kGoal), 0);
  int total = 0;
  for (int n : s.failures) total += n;
  EXPECT_EQ(total, s.trials);
  EXPECT_STREQ(codex::trial_failure_name(TrialFailure::kNoActuation), "no_actuation");
}

// A robot fault makes the episode a failure that earns 0, whatever else was measured.
TEST(Evaluation, ARobotFaultIsAFailureThatEarnsNothing) {
  codex::EpisodeMeasurements m;
  m.mechanism_displacement = 1.0;
  m.passed_threshold = true;
  m.max_height_gain_m = 0.2;
  const codex::RewardParams p;
  const auto fine = codex::primitive_reward(m, p);
  EXPECT_GT(fine.reward, 0.0);
  m.robot_fault = {codex::RobotFault::kCollision, "collision: panda_link5 touched table"};
  const auto faulted = codex::primitive_reward(m, p);
  EXPECT_EQ(faulted.reward, 0.0);
  EXPECT_FALSE(faulted.success);
  EXPECT_EQ(faulted.robot_fault, codex::RobotFault::kCollision);
  EXPECT_EQ(codex::trial_failure(faulted), codex::TrialFailure::kCollision);
}

// Only trials that failed by a robot fault are counted by cause; the cause is the stage and the
// detail up to its first ':', or the fault's name when the backend gave no detail.
TEST(Evaluation, CountsRobotFaultFailuresByStageAndKind) {
  std::vector<codex::EpisodeResult> e(5);
  const auto fault = [&](std::size_t i, codex::RobotFault kind, const char* stage,
                         const char* detail) {
    e[i].measurements.robot_fault = {kind, detail};
    e[i].measurements.robot_fault_stage = stage;
    e[i].reward.robot_fault = kind;
  };
  fault(0, codex::RobotFault::kIk, "pre-contact", "planned motion, ik: no configuration at (1, 2)");
  fault(1, codex::RobotFault::kIk, "pre-contact", "planned motion, ik: no configuration at (3, 4)");
  fault(2, codex::RobotFault::kCollision, "approach", "");
  fault(3, codex::RobotFault::kUnreachable, "", "unreachable: 0.95 m from the shoulder");
  e[4].reward.grasped = e[4].reward.dropped = true;  // a drop: not a robot fault
  const auto s = codex::summarise(e);
  const std::map<std::string, int> expected{{"pre-contact: planned motion, ik", 2},
                                            {"approach: collision", 1},
                                            {"?: unreachable", 1}};
  EXPECT_EQ(s.robot_fault_causes, expected);
  EXPECT_EQ(s.failed(codex::TrialFailure::kDrop), 1);
}

// A trial the arm stopped before lifting (an IK failure) slipped nothing, so it is stable; it is
// not held, since the carry never tested the grasp. Held counts lifted and stable trials only.
TEST(Evaluation, HeldIsLiftedWithTheGraspStableNotStabilityAlone) {
  std::vector<codex::EpisodeResult> e(4);
  e[0].reward.grasped = e[0].reward.stable = true;  // stopped by IK before the lift
  e[0].reward.robot_fault = codex::RobotFault::kIk;
  e[1].reward.grasped = e[1].reward.stable = e[1].reward.lifted = true;   // carried and kept
  e[2].reward.grasped = e[2].reward.lifted = e[2].reward.dropped = true;  // lifted, then dropped
  e[3].reward.grasped = e[3].reward.stable = true;                        // never lifted
  const auto s = codex::summarise(e);
  EXPECT_DOUBLE_EQ(s.grasp_stability, 0.75);
  EXPECT_DOUBLE_EQ(s.lifted, 0.5);
  EXPECT_DOUBLE_EQ(s.held, 0.25);
  // So a candidate the arm cannot lift does not outrank one that is carried and kept.
  std::vector<codex::EvaluationSummary> per(2);
  per[0].grasp_stability = 1.0, per[0].held = 0.0;  // every trial stopped by IK
  per[1].grasp_stability = 0.6, per[1].held = 0.6, per[1].mean_reward = 0.4;
  EXPECT_EQ(codex::best_candidate(per), 1u);
}

TEST(Evaluation, TheOracleTakesSuccessThenHeldThenRewardAndTheFirstOnATie) {
  std::vector<codex::EvaluationSummary> s(4);
  s[0].success = 0.5, s[0].held = 0.5, s[0].mean_reward = 1.0;
  s[1].success = 0.5, s[1].held = 0.5, s[1].mean_reward = 2.0;
  s[2].success = 0.5, s[2].held = 0.5, s[2].mean_reward = 2.0;
  s[3].success = 0.25, s[3].held = 1.0, s[3].mean_reward = 9.0;
  EXPECT_EQ(codex::best_candidate(s), 1u);
  // Held before reward: a candidate that holds more wins over one that earns more.
  s[2].held = 0.6;
  s[2].mean_reward = 0.1;
  EXPECT_EQ(codex::best_candidate(s), 2u);
}

// When no candidate succeeds (a new tool), the graded order still chooses by what differs: the
// candidate held most often, then the highest reward among those held equally; all equal, the
// first.
TEST(Evaluation, WithSuccessZeroEverywhereTheChoiceIsTheCandidateHeldMost) {
  std::vector<codex::EvaluationSummary> s(5);
  const double held[5] = {0.04, 0.5, 0.82, 1.0, 1.0};
  const double reward[5] = {3.0, 2.0, 1.0, 0.5, 0.7};
  for (int c = 0; c < 5; ++c) s[c].held = held[c], s[c].mean_reward = reward[c];
  EXPECT_EQ(codex::best_candidate(s), 4u);
  s[4].mean_reward = 0.5;  // an exact tie with candidate 3: the lower index
  EXPECT_EQ(codex::best_candidate(s), 3u);
  std::vector<codex::EvaluationSummary> same(3);
  EXPECT_EQ(codex::best_candidate(same), 0u);
  EXPECT_FALSE(codex::graded_better(same[1], same[0]));
  // A success outranks any holding or reward.
  s[0].success = 0.02;
  EXPECT_EQ(codex::best_candidate(s), 0u);
}

struct EvalSetup {
  codex::LeapHand hand;
  codex::GraspMoveActuatePrimitive primitive{hand};
  codex::FunctionalTask task;
  std::vector<codex::PrimitiveCandidate> candidates;
  EvalSetup() {
    task.T_world_object_start =
        codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0, 0.05));
    task.start_position_noise_m = 0.02;
    task.start_yaw_noise_rad = 0.2;
    task.actuation.d_act_object = -Vector3::UnitX();
    // Candidate 0 closes to the posture the simulator attaches at; candidate 1 stays open, so it
    // never lifts the object.
    codex::PrimitiveCandidate c;
    c.T_object_palm = codex::make_pose<double>(
        codex::Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY())), Vector3(-0.08, 0, 0.05));
    c.q = hand.reference_posture();
    c.actuation_finger = codex::LeapFinger::kIndex;
    candidates = {c, c};
    candidates[1].q.setZero();
  }
  auto factory() const {
    return [this] {
      return codex::testing::KinematicSim(hand, hand.reference_posture(), codex::LeapFinger::kIndex,
                                          -Vector3::UnitX());
    };
  }
  Pose goal() const {
    return codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0.1, 0.3));
  }
};

TEST(Evaluation, ResultsDoNotDependOnTheThreadCountAndFollowTheTrials) {
  EvalSetup s;
  std::vector<codex::Trial> trials;
  for (const Pose& p : codex::trial_start_poses(s.task, 5, 9))
    for (std::size_t c = 0; c < 2; ++c) trials.push_back({p, c});
  const auto one =
      codex::evaluate(s.factory(), s.task, s.primitive, s.candidates, s.goal(), trials, 1);
  int calls = 0;
  const auto two = codex::evaluate(s.factory(), s.task, s.primitive, s.candidates, s.goal(), trials,
                                   2, [&](int n) { calls = std::max(calls, n); });
  ASSERT_EQ(one.size(), trials.size());
  EXPECT_EQ(calls, static_cast<int>(trials.size()));
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(one[i].measurements.T_world_object_end.matrix(),
              two[i].measurements.T_world_object_end.matrix());
    EXPECT_EQ(one[i].measurements.T_world_object_start.matrix(),
              trials[i].T_world_object_start.matrix());
    // Candidate 0 carries the object to the goal; candidate 1 never picks it up.
    EXPECT_EQ(one[i].reward.at_goal, trials[i].candidate == 0) << i;
  }
  trials.push_back({s.task.T_world_object_start, 2});
  EXPECT_THROW(codex::evaluate(s.factory(), s.task, s.primitive, s.candidates, s.goal(), trials, 1),
               codex::Error);
}

TEST(Evaluation, TheGraspChoiceIsTheBestCandidateOnValidationStarts) {
  EvalSetup s;
  std::swap(s.candidates[0], s.candidates[1]);  // the good one is now candidate 1
  const std::vector<Eigen::VectorXd> actions(2, Eigen::VectorXd::Zero(38));
  const auto choice = codex::choose_candidate(s.factory(), s.task, s.primitive, s.candidates,
                                              actions, s.goal(), 3, 17, 2);
  EXPECT_EQ(choice.chosen, 1u);
  ASSERT_EQ(choice.validation.size(), 2u);
  EXPECT_EQ(choice.validation[0].trials, 3);
  EXPECT_GT(choice.validation[1].mean_reward, choice.validation[0].mean_reward);
  EXPECT_THROW(codex::choose_candidate(s.factory(), s.task, s.primitive, s.candidates, {actions[0]},
                                       s.goal(), 3, 17, 2),
               codex::Error);
  EXPECT_THROW(codex::choose_candidate(s.factory(), s.task, s.primitive, s.candidates, actions,
                                       s.goal(), 0, 17, 2),
               codex::Error);
}

// A policy that observes the start: its action is the network's on policy_observation(candidate,
// start in the base frame); trials and the grasp choice use it per start; a network of other
// sizes is refused.
TEST(Evaluation, AnObservingPolicyActsOnTheCandidateAndWhereTheObjectStarts) {
  EvalSetup s;
  const std::vector<int> sizes = {codex::policy_observation_size<codex::LeapHand>, 6,
                                  codex::PrimitiveActionLayout::kSize};
  const codex::Mlp<float> shape(sizes, codex::Activation::kTanh);
  Eigen::VectorXf params = 0.01f * Eigen::VectorXf::Random(shape.num_params());
  const codex::PolicySnapshot<float> net(sizes, codex::Activation::kTanh, params, false, {}, {},
                                         10.0);
  const Pose base = codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(-0.55, 0, 0));
  const codex::TrialPolicy policy = codex::observing_policy(net, s.candidates, base);
  const auto starts = codex::trial_start_poses(s.task, 4, 3);
  for (std::size_t c = 0; c < 2; ++c)
    for (const Pose& p : starts)
      EXPECT_EQ(policy(c, p),
                net.act_one(codex::policy_observation(s.candidates[c], codex::inverse(base) * p)));
  EXPECT_NE(policy(0, starts[0]), policy(0, starts[1]));
  EXPECT_THROW(policy(2, starts[0]), codex::Error);
  const auto trials = codex::policy_trials(policy, starts, [](std::size_t i) { return i % 2; });
  ASSERT_EQ(trials.size(), 4u);
  EXPECT_EQ(trials[3].candidate, 1u);
  EXPECT_EQ(trials[3].action, policy(1, starts[3]));
  // A fixed action per candidate is the same choice as before.
  const std::vector<Eigen::VectorXd> zeros(2, Eigen::VectorXd::Zero(38));
  std::swap(s.candidates[0], s.candidates[1]);
  EXPECT_EQ(codex::choose_candidate(s.factory(), s.task, s.primitive, s.candidates,
                                    codex::fixed_actions(zeros), s.goal(), 3, 17, 2)
                .chosen,
            1u);
  const codex::PolicySnapshot<float> blind(
      {29, 6, 38}, codex::Activation::kTanh,
      Eigen::VectorXf::Zero(codex::Mlp<float>({29, 6, 38}, codex::Activation::kTanh).num_params()),
      false, {}, {}, 10.0);
  EXPECT_THROW(codex::observing_policy(blind, s.candidates, base), codex::Error);
}

// The pipeline's physical check keeps the candidates that do best as the baseline executes them,
// best first, and no more than asked.
TEST(GraspScreening, KeepsTheBestCandidatesBestFirst) {
  EvalSetup s;
  const std::vector<codex::PrimitiveCandidate> three = {s.candidates[1], s.candidates[0],
                                                        s.candidates[1]};
  codex::GraspScreeningSettings settings;
  settings.starts = 3;
  settings.keep = 2;
  settings.num_threads = 2;
  const auto out =
      codex::screen_grasps(s.factory(), s.task, s.primitive, three, s.goal(), settings);
  ASSERT_EQ(out.score.size(), 3u);
  ASSERT_EQ(out.per_candidate.size(), 3u);
  EXPECT_EQ(out.per_candidate[1].trials, 3);
  EXPECT_GT(out.score[1], out.score[0]);
  EXPECT_EQ(out.score[0], out.score[2]);                  // the same candidate from the same starts
  EXPECT_EQ(out.kept, (std::vector<std::size_t>{1, 0}));  // a tie keeps synthesis order
  settings.keep = 5;
  EXPECT_EQ(codex::screen_grasps(s.factory(), s.task, s.primitive, three, s.goal(), settings).kept,
            (std::vector<std::size_t>{1, 0, 2}));
  settings.starts = 0;
  EXPECT_THROW(codex::screen_grasps(s.factory(), s.task, s.primitive, three, s.goal(), settings),
               codex::Error);
  settings.starts = 2;
  settings.drop_credit = 1.0;  // could outrank a held episode
  EXPECT_THROW(codex::screen_grasps(s.factory(), s.task, s.primitive, three, s.goal(), settings),
               codex::Error);
  settings.drop_credit = 0.2;
  EXPECT_THROW(codex::screen_grasps(s.factory(), s.task, s.primitive, {}, s.goal(), settings),
               codex::Error);
}

// With a reach check the screening runs each candidate where the arm reaches it and scales its
// score by the share of the reach starts it reaches: a grasp the arm cannot take from most starts
// ranks below one it can, whatever either does physically.
TEST(GraspScreening, WithAReachCheckScoresTheShareOfTheStartRegionTheArmReaches) {
  EvalSetup s;
  s.task.start_region_m = Eigen::Vector2d(0.2, 0.2);  // starts x in [0.4, 0.6]
  codex::PrimitiveCandidate behind = s.candidates[0];  // palm 8 cm behind the object (-x)
  codex::PrimitiveCandidate beyond = behind;             // the same grasp from the far side
  beyond.T_object_palm =
      codex::make_pose<double>(codex::Matrix3(Eigen::AngleAxisd(M_PI, Vector3::UnitZ())),
                               Vector3::Zero()) *
      behind.T_object_palm;
  const std::vector<codex::PrimitiveCandidate> two = {beyond, behind};
  codex::GraspScreeningSettings settings;
  settings.starts = 3;
  settings.num_threads = 2;
  settings.reach_starts = 16;
  settings.T_world_palm_home =
      codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0, 0.4));
  const double x_max = 0.55;
  settings.reach = [x_max](std::span<const Pose> path, std::string*) {
    return std::all_of(path.begin(), path.end(),
                       [&](const Pose& T) { return T.translation().x() <= x_max; });
  };
  const auto out = codex::screen_grasps(s.factory(), s.task, s.primitive, two, s.goal(), settings);
  ASSERT_EQ(out.reach_fraction.size(), 2u);
  // The fractions by brute force over the same reach starts (the screening's seed).
  const auto pool = codex::trial_start_poses(s.task, 16, settings.seed);
  for (std::size_t c = 0; c < 2; ++c) {
    int n = 0;
    for (const Pose& start : pool)
      n += codex::check_grasp_reach(codex::grasp_palm_poses(s.primitive, two[c], start, s.goal(),
                                                            settings.T_world_palm_home),
                                    settings.reach)
               .ok();
    EXPECT_DOUBLE_EQ(out.reach_fraction[c], n / 16.0) << c;
    EXPECT_DOUBLE_EQ(out.score[c], out.per_candidate[c].mean_reward * out.reach_fraction[c]) << c;
    EXPECT_EQ(out.per_candidate[c].trials, 3) << c;
  }
  EXPECT_LT(out.reach_fraction[0], out.reach_fraction[1]);
  EXPECT_EQ(out.kept.front(), 1u);
  // Without the check: every fraction is 1 and the score is the mean reward, as before.
  codex::GraspScreeningSettings plain = settings;
  plain.reach = nullptr;
  const auto blind = codex::screen_grasps(s.factory(), s.task, s.primitive, two, s.goal(), plain);
  EXPECT_EQ(blind.reach_fraction, (std::vector<double>{1.0, 1.0}));
  for (std::size_t c = 0; c < 2; ++c)
    EXPECT_EQ(blind.score[c], blind.per_candidate[c].mean_reward);
  // An arm that reaches nothing: every score 0, and synthesis order.
  settings.reach = [](std::span<const Pose>, std::string*) { return false; };
  const auto none = codex::screen_grasps(s.factory(), s.task, s.primitive, two, s.goal(), settings);
  EXPECT_EQ(none.score, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(none.kept, (std::vector<std::size_t>{0, 1}));
  settings.reach_starts = 0;
  EXPECT_THROW(codex::screen_grasps(s.factory(), s.task, s.primitive, two, s.goal(), settings),
               codex::Error);
}

TEST(Evaluation, StartPosesFollowTheTasksDistributionAndTheirSeed) {
  EvalSetup s;
  const auto a = codex::trial_start_poses(s.task, 200, 4),
             b = codex::trial_start_poses(s.task, 200, 4);
  double sum_sq = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].matrix(), b[i].matrix());
    EXPECT_DOUBLE_EQ(a[i].translation().z(), s.task.T_world_object_start.translation().z());
    sum_sq += (a[i].translation() - s.task.T_world_object_start.translation()).squaredNorm();
  }
  // Two axes of 2 cm noise: E|d|^2 = 2 * 0.02^2.
  EXPECT_NEAR(sum_sq / 200, 2 * 0.02 * 0.02, 0.3 * 2 * 0.02 * 0.02);
  EXPECT_NE(codex::trial_start_poses(s.task, 1, 5)[0].matrix(), a[0].matrix());
}

}  // namespace
