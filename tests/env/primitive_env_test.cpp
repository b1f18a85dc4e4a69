#include <codex/env/primitive_env.hpp>
#include <codex/eval/evaluation.hpp>
#include <codex/rl/ppo.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "../support/kinematic_sim.hpp"

namespace {

using codex::Pose;
using codex::Vector3;
using Env = codex::PrimitiveEnv<codex::testing::KinematicSim>;

static_assert(codex::Simulator<codex::testing::KinematicSim>);
static_assert(codex::VectorEnvironment<Env>);
static_assert(!codex::Hardware<codex::testing::KinematicSim>, "a simulator has no stop()/ready()");

struct Fixture {
  codex::LeapHand hand;
  codex::GraspMoveActuatePrimitive primitive{hand};
  codex::PrimitiveCandidate candidate;
  codex::PrimitiveEnvConfig config;
  Fixture() {
    candidate.T_object_palm = codex::make_pose<double>(
        codex::Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY())), Vector3(-0.08, 0, 0.05));
    candidate.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
    candidate.actuation_finger = codex::LeapFinger::kIndex;
    config.T_world_object_start =
        codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0, 0.1));
    config.task.T_world_object_goal =
        codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.5, 0.1, 0.3));
    // The actuation point at the candidate's index contact (the kinematic double's mechanism
    // moves with that tip along d_act, and the press aims at p_act).
    auto st = hand.tree().make_state();
    hand.tree().forward_kinematics(candidate.q, candidate.T_object_palm, st);
    config.task.p_act_object = hand.fingertip_position(st, codex::LeapFinger::kIndex);
    config.task.d_act_object = Vector3(-1, 0, 0);
  }
  Env make(int n, int threads) {
    std::vector<codex::testing::KinematicSim> sims;
    for (int i = 0; i < n; ++i)
      sims.emplace_back(hand, candidate.q, candidate.actuation_finger, config.task.d_act_object);
    codex::PrimitiveEnvConfig c = config;
    c.num_threads = threads;
    return Env(primitive, std::move(sims), {candidate}, c);
  }
};

TEST(PrimitiveEnv, OneActionPerEpisodeWithObservationsFromTheCandidateAndTheStart) {
  Fixture f;
  // The robot's base 0.55 m behind the world origin, turned a quarter about z: the observed start
  // is the object's pose in that frame.
  f.config.T_world_robot_base = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ())), Vector3(-0.55, 0, 0));
  f.config.start_region_m = Eigen::Vector2d(0.2, 0.2);
  f.config.start_yaw_range_rad = 0.5;
  Env env = f.make(4, 2);
  const Eigen::MatrixXd obs = env.reset(7);
  ASSERT_EQ(obs.rows(), codex::policy_observation_size<codex::LeapHand>);
  ASSERT_EQ(obs.rows(), codex::kPrimitiveObservationSize + 9);
  EXPECT_EQ(obs.col(0).head(codex::kPrimitiveObservationSize),
            codex::primitive_observation(f.candidate));
  EXPECT_EQ(obs(25, 0), 1.0);  // index finger one-hot
  for (int i = 0; i < 4; ++i) {
    const Pose start = env.simulators()[static_cast<std::size_t>(i)].object_pose();
    const Pose seen = codex::inverse(f.config.T_world_robot_base) * start;
    EXPECT_TRUE(obs.col(i).segment<3>(29).isApprox(seen.translation(), 1e-9)) << i;
    EXPECT_TRUE(obs.col(i).segment<3>(32).isApprox(seen.linear().col(0), 1e-9)) << i;
    EXPECT_TRUE(obs.col(i).segment<3>(35).isApprox(seen.linear().col(1), 1e-9)) << i;
    // In the base frame the world's x axis is the base's -y: x = 0.5 +- 0.1 is y = -(0.5 + 0.55).
    EXPECT_NEAR(seen.translation().y(), -(start.translation().x() + 0.55), 1e-9);
  }
  // Different starts, different observations.
  EXPECT_NE(obs.col(0), obs.col(1));
  const auto step = env.step(Eigen::MatrixXd::Zero(38, 4));
  EXPECT_TRUE(step.terminated.all());
  EXPECT_FALSE(step.truncated.any());
  // The finished episodes' observations are the ones they began with.
  EXPECT_EQ(step.final_observations, obs);
  for (int i = 0; i < 4; ++i) {
    const auto& r = env.last_episodes()[i].reward;
    EXPECT_TRUE(r.success && r.lifted && r.at_goal && r.actuated && r.grasped) << i;
    EXPECT_EQ(step.rewards(i), r.reward);
    EXPECT_GE(r.reward, codex::max_primitive_reward(f.config.reward) - 1.0);  // all bonuses earned
  }
  EXPECT_THROW(env.step(Eigen::MatrixXd::Zero(37, 4)), codex::Error);
}

TEST(PrimitiveEnv, ThreadCountDoesNotChangeResults) {
  Fixture f;
  Env a = f.make(6, 1), b = f.make(6, 2);
  a.reset(3);
  b.reset(3);
  const Eigen::MatrixXd actions = Eigen::MatrixXd::Random(38, 6);
  for (int k = 0; k < 3; ++k) {
    const auto sa = a.step(actions), sb = b.step(actions);
    EXPECT_EQ(sa.rewards, sb.rewards);
    EXPECT_EQ(sa.observations, sb.observations);
  }
}

TEST(PrimitiveEnv, TrainsWithThePpoCore) {
  Fixture f;
  Env env = f.make(4, 2);
  codex::PpoConfig c;
  c.num_steps = 4;
  c.num_minibatches = 2;
  c.update_epochs = 2;
  c.gamma = 0.0;
  c.actor_hidden = c.critic_hidden = {32};
  codex::Ppo<float, Env> ppo(env, c);
  const auto stats = ppo.iterate(1);
  EXPECT_EQ(stats.finished_episode_returns.size(), 16u);  // every step ends an episode
  EXPECT_TRUE(std::isfinite(stats.mean_value_loss));
}

TEST(PrimitiveEnv, ACheckpointedRunResumesBitForBit) {
  Fixture f;
  codex::PpoConfig c;
  c.num_steps = 2;
  c.num_minibatches = 2;
  c.update_epochs = 2;
  c.gamma = 0.0;
  c.actor_hidden = c.critic_hidden = {16};
  const auto path = std::filesystem::temp_directory_path() / "codex_primitive_env_resume.bin";
  Env straight_env = f.make(3, 2), first_env = f.make(3, 2), resumed_env = f.make(3, 1);
  codex::Ppo<double, Env> straight(straight_env, c), first(first_env, c), resumed(resumed_env, c);
  straight.iterate(4);
  straight.iterate(4);
  const auto expected = straight.iterate(4);
  first.iterate(4);
  first.iterate(4);
  first.save_checkpoint(path);
  resumed.load_checkpoint(path);
  const auto got = resumed.iterate(4);
  EXPECT_EQ(got.finished_episode_returns, expected.finished_episode_returns);
  EXPECT_EQ(got.mean_policy_loss, expected.mean_policy_loss);
  std::filesystem::remove(path);

  std::stringstream bad("codex-primitive-env 1 5\n");
  EXPECT_THROW(resumed_env.load_state(bad), codex::Error);  // saved with 5 environments, not 3
}

TEST(PrimitiveEnv, ItsSavedStateKeepsTheRewardsDropCredit) {
  Fixture f;
  Env a = f.make(2, 1), b = f.make(2, 1);
  a.reset(4);
  b.reset(9);
  codex::RewardParams credited = a.reward_params();
  credited.drop_credit = 0.2;
  a.set_reward_params(credited);
  std::stringstream state;
  a.save_state(state);
  b.load_state(state);
  EXPECT_EQ(b.reward_params().drop_credit, 0.2);
  // A version-1 state (saved before the credit existed) loads as the paper's reward.
  std::stringstream v2;
  a.save_state(v2);
  std::string text = v2.str();
  const auto header_end = text.find('\n');
  text = "codex-primitive-env 1 2" + text.substr(header_end);
  std::stringstream v1(text);
  b.load_state(v1);
  EXPECT_EQ(b.reward_params().drop_credit, 0.0);
  // A credit that could outrank a held episode is refused, in a state and in the setter alike.
  std::stringstream too_much("codex-primitive-env 2 2 0.9\n");
  EXPECT_THROW(b.load_state(too_much), codex::Error);
  credited.drop_credit = 0.9;
  EXPECT_THROW(b.set_reward_params(credited), codex::Error);
}

// A hardware double: records stop(), can refuse readiness, clips.
struct FakeHardware : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  bool is_ready = true, stopped = false;
  int throw_after = -1;
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(16, -0.1), hi = Eigen::VectorXd::Constant(16, 0.1);
  Eigen::VectorXd max_seen = Eigen::VectorXd::Constant(16, -1e9);
  codex::ReadyStatus ready() const {
    return {is_ready, is_ready ? "" : "LEAP hand: servo 7 not responding"};
  }
  void stop() noexcept { stopped = true; }
  Eigen::VectorXd joint_lower_limits() const { return lo; }
  Eigen::VectorXd joint_upper_limits() const { return hi; }
  void command(const Pose& T, const Eigen::VectorXd& q) {
    if (throw_after >= 0 && commands >= throw_after)
      throw codex::HardwareError("franka", "reflex: joint 4 velocity limit");
    max_seen = max_seen.cwiseMax(q);
    BasicKinematicSim::command(T, q);
  }
};
static_assert(codex::Hardware<FakeHardware>);

// The draws are y, x, yaw from one standard normal, whatever the compiler's argument order.
TEST(StartPoseSampler, DrawsInAFixedOrderAboutTheNominalPose) {
  const Pose nominal = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(0.4, Vector3(1, 2, 3).normalized())),
      Vector3(0.1, -0.2, 0.3));
  codex::StartPoseSampler sample(nominal, 0.01, 0.2);
  std::mt19937_64 gen(42), reference(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 5; ++i) {
    const Pose p = sample(gen);
    const double dy = normal(reference), dx = normal(reference), yaw = normal(reference);
    EXPECT_NEAR((p.translation() - nominal.translation() - 0.01 * Vector3(dx, dy, 0)).norm(), 0,
                1e-15);
    const codex::Matrix3 turn = p.linear() * nominal.linear().transpose();
    EXPECT_NEAR((turn - codex::Matrix3(Eigen::AngleAxisd(0.2 * yaw, Vector3::UnitZ()))).norm(), 0,
                1e-14);
  }
}

TEST(StartPoseSampler, NoiseHasTheRequestedSpreadAndNoneGivesTheNominalPose) {
  const Pose nominal = codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0, 0, 0.02));
  std::mt19937_64 gen(7);
  codex::StartPoseSampler still(nominal, 0.0, 0.0);
  EXPECT_EQ((still(gen).matrix() - nominal.matrix()).norm(), 0.0);
  codex::StartPoseSampler sample(nominal, 0.01, 0.1);
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Pose p = sample(gen);
    EXPECT_DOUBLE_EQ(p.translation().z(), 0.02);  // stays on the table
    EXPECT_NEAR(p.linear()(2, 2), 1.0, 1e-12);    // turned about z only
    const Eigen::Vector3d v(p.translation().x(), p.translation().y(),
                            std::atan2(p.linear()(1, 0), p.linear()(0, 0)));
    sum += v;
    sq += v.cwiseProduct(v);
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d sd = (sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  const Eigen::Vector3d sigma(0.01, 0.01, 0.1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(mean(k), 0.0, 5 * sigma(k) / std::sqrt(double(n))) << k;
    EXPECT_NEAR(sd(k), sigma(k), 0.03 * sigma(k)) << k;
  }
}

// The uniform part: positions fill the region's rectangle and yaws the range, each side reached
// and never passed; with it zero, the sampler draws exactly the Gaussian sequence.
TEST(StartPoseSampler, AUniformRegionAndYawRangeAreCoveredAndNeverLeft) {
  const Pose nominal = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitZ())), Vector3(0.1, -0.05, 0.02));
  codex::StartPoseDistribution d;
  d.position_noise_m = 0;
  d.region_m = Eigen::Vector2d(0.2, 0.1);
  d.yaw_range_rad = M_PI / 4;
  codex::StartPoseSampler sample(nominal, d);
  std::mt19937_64 gen(11);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo, sum = Eigen::Vector3d::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Pose p = sample(gen);
    const codex::Matrix3 turn = p.linear() * nominal.linear().transpose();
    const Eigen::Vector3d v(p.translation().x() - 0.1, p.translation().y() + 0.05,
                            std::atan2(turn(1, 0), turn(0, 0)));
    EXPECT_DOUBLE_EQ(p.translation().z(), 0.02);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    sum += v;
  }
  const Eigen::Vector3d half(0.1, 0.05, M_PI / 4);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(hi(k), half(k) + 1e-12) << k;
    EXPECT_GE(lo(k), -half(k) - 1e-12) << k;
    EXPECT_GT(hi(k), 0.99 * half(k)) << k;
    EXPECT_LT(lo(k), -0.99 * half(k)) << k;
    // Uniform on [-h, h]: the mean's standard error is h / sqrt(3 n).
    EXPECT_NEAR(sum(k) / n, 0.0, 5 * half(k) / std::sqrt(3.0 * n)) << k;
  }
  codex::StartPoseSampler gaussian(nominal, 0.01, 0.2);
  codex::StartPoseSampler same(nominal, codex::StartPoseDistribution{0.01, 0.2});
  std::mt19937_64 g1(5), g2(5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(gaussian(g1).matrix(), same(g2).matrix());
  d.yaw_range_rad = 4.0;
  EXPECT_THROW(codex::StartPoseSampler(nominal, d), codex::Error);
  d.yaw_range_rad = 0.1;
  d.region_m.x() = -0.1;
  EXPECT_THROW(codex::StartPoseSampler(nominal, d), codex::Error);
}

TEST(StartPoseSampler, RefusesNegativeOrNonFiniteNoise) {
  EXPECT_THROW(codex::StartPoseSampler(Pose::Identity(), -0.01, 0.1), codex::Error);
  EXPECT_THROW(codex::StartPoseSampler(Pose::Identity(), 0.01, std::nan("")), codex::Error);
}

TEST(Executor, HardwareIsCheckedClippedAndStoppedOnErrors) {
  Fixture f;
  FakeHardware hw(f.hand, f.candidate.q, f.candidate.actuation_finger, f.config.task.d_act_object);
  hw.reset(f.config.T_world_object_start, 1);
  codex::execute_primitive(hw, f.primitive, f.candidate, {}, f.config.task);
  EXPECT_LE(hw.max_seen.maxCoeff(), 0.1);  // every joint target clipped
  hw.is_ready = false;
  try {
    codex::execute_primitive(hw, f.primitive, f.candidate, {}, f.config.task);
    FAIL() << "ran on hardware that is not ready";
  } catch (const codex::HardwareError& e) {
    EXPECT_NE(std::string(e.what()).find("servo 7"), std::string::npos);
  }
  hw.is_ready = true;
  hw.throw_after = hw.commands + 5;
  EXPECT_THROW(codex::execute_primitive(hw, f.primitive, f.candidate, {}, f.config.task),
               codex::HardwareError);
  EXPECT_TRUE(hw.stopped);
}

TEST(Executor, MeasuresTheGraspCentreWhereTheFingertipsAreAtTheEndOfClosing) {
  Fixture f;
  codex::testing::KinematicSim sim(f.hand, f.candidate.q, f.candidate.actuation_finger,
                                   f.config.task.d_act_object);
  sim.reset(f.config.T_world_object_start, 1);
  const auto result = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
  // This backend reports no fingertip force while closing, so the centre is that of every
  // fingertip at the last closing target (which it reaches exactly).
  const codex::PrimitiveTarget* last_close = nullptr;
  for (const auto& t : result.targets)
    if (t.stage == codex::PrimitiveStage::kClose) last_close = &t;
  ASSERT_NE(last_close, nullptr);
  auto s = f.hand.tree().make_state();
  f.hand.tree().forward_kinematics(f.hand.tree().clamp_to_limits(last_close->q_target),
                                   Pose::Identity(), s);
  Vector3 centre = Vector3::Zero();
  for (int k = 0; k < codex::LeapHand::kNumFingers; ++k)
    centre += codex::fingertip_position(f.hand, s, codex::finger_at<codex::LeapHand>(k));
  centre /= codex::LeapHand::kNumFingers;
  ASSERT_TRUE(result.measurements.grasp_centre_palm.has_value());
  EXPECT_LT((*result.measurements.grasp_centre_palm - centre).norm(), 1e-12);
  // The object rides rigidly in this backend's hand: no slip.
  EXPECT_LT(result.reward.slip_m, 1e-9);
}

// A backend whose object falls out of the hand (20 cm down) from a given time on.
struct LetsGoAt : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  double let_go_s = 1e9;
  Pose object_pose() const {
    Pose p = BasicKinematicSim::object_pose();
    if (time() >= let_go_s) p.translation().z() -= 0.2;
    return p;
  }
};

// A backend whose arm faults (no IK solution) once its command count reaches `fault_after`.
struct FaultsAfter : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  int fault_after = 1 << 30;
  codex::RobotFaultReport robot_fault() const {
    if (commands < fault_after) return {};
    return {codex::RobotFault::kIk, "ik branch switch: joint 4 jumps 0.9 rad"};
  }
};

// The stage a fault ends the episode in is recorded, and the evaluation counts the failure by
// that stage and the head of the fault's detail.
TEST(Executor, RecordsTheStageInWhichTheRobotFaulted) {
  Fixture f;
  FaultsAfter sim(f.hand, f.candidate.q, f.candidate.actuation_finger, f.config.task.d_act_object);
  sim.reset(f.config.T_world_object_start, 1);
  const auto clean = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
  EXPECT_TRUE(clean.measurements.robot_fault_stage.empty());
  // The stage of each target, in the order commanded: fault after the k-th.
  for (std::size_t k : {std::size_t{1}, clean.targets.size() / 2, clean.targets.size() - 1}) {
    sim.reset(f.config.T_world_object_start, 1);
    sim.fault_after = sim.commands + static_cast<int>(k);  // the count runs on across resets
    const auto r = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
    EXPECT_EQ(r.targets.size(), k) << "commanded no further than the fault";
    EXPECT_EQ(r.measurements.robot_fault_stage,
              codex::primitive_stage_name(clean.targets[k - 1].stage))
        << k;
    EXPECT_EQ(r.reward.robot_fault, codex::RobotFault::kIk);
    const auto s = codex::summarise({r, clean});
    ASSERT_EQ(s.robot_fault_causes.size(), 1u);
    EXPECT_EQ(s.robot_fault_causes.begin()->first,
              r.measurements.robot_fault_stage + ": ik branch switch");
    EXPECT_EQ(s.robot_fault_causes.begin()->second, 1);
  }
}

// A mechanism pushed past any threshold once a given number of commands has been sent.
struct ActuatesAfter : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  int actuate_after = 1 << 30;
  double mechanism_displacement() const { return commands < actuate_after ? 0.0 : 1e3; }
};

// Where the mechanism first passed its threshold is recorded with the stage (in stage 4, the move
// or the goal), and the evaluation counts the early ones (before the press) by it.
TEST(Executor, RecordsTheStageInWhichTheMechanismFirstPassedItsThreshold) {
  Fixture f;
  ActuatesAfter sim(f.hand, f.candidate.q, f.candidate.actuation_finger,
                    f.config.task.d_act_object);
  sim.reset(f.config.T_world_object_start, 1);
  const auto clean = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
  EXPECT_TRUE(clean.measurements.actuation_stage.empty());
  EXPECT_FALSE(clean.measurements.passed_threshold);
  // Stage 4 starts where the close ends; its move takes the primitive's move time.
  const double carry_start_s = clean.measurements.press_start_time_s - f.primitive.press_start_s();
  const double move_end_s = carry_start_s + f.primitive.timing().move_s + 1e-9;
  int counted = 0;
  std::vector<codex::EpisodeResult> episodes;
  for (std::size_t k = 1; k <= clean.targets.size(); k += 7) {
    sim.reset(f.config.T_world_object_start, 1);
    sim.actuate_after = sim.commands + static_cast<int>(k);  // the count runs on across resets
    const auto r = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
    const codex::PrimitiveTarget& t = clean.targets[k - 1];
    std::string want = codex::primitive_stage_name(t.stage);
    if (t.stage == codex::PrimitiveStage::kMoveAndActuate)
      want += t.time_s <= move_end_s ? ": the move" : ": at the goal";
    ASSERT_TRUE(r.measurements.passed_threshold) << k;
    EXPECT_EQ(r.measurements.actuation_stage, want) << k;
    EXPECT_DOUBLE_EQ(r.measurements.actuation_time_s, t.time_s) << k;
    counted += r.reward.early_actuation;
    EXPECT_EQ(r.reward.early_actuation, t.time_s < r.measurements.press_start_time_s) << k;
    episodes.push_back(r);
  }
  const auto s = codex::summarise(episodes);
  int in_map = 0;
  for (const auto& [stage, n] : s.early_actuation_stages) {
    in_map += n;
    EXPECT_NE(stage, "?");
  }
  EXPECT_EQ(in_map, counted);
  EXPECT_GT(counted, 0);
  EXPECT_GE(s.early_actuation_stages.size(), 3u);  // pre-contact, approach or close, the move
}

// A backend that plans its arm's motion: records the free motions it is asked to plan.
struct RecordsFreeMotions : codex::testing::KinematicSim {
  using BasicKinematicSim::BasicKinematicSim;
  std::vector<codex::ArmFreeMotion> motions;
  void plan_free_motion(const codex::ArmFreeMotion& m) { motions.push_back(m); }
};
static_assert(codex::backend_requirements::PlansArmMotion<RecordsFreeMotions>);

// The motion to the pre-grasp is given the object where it stands, as obstacles; the carry, which
// holds the object, is not.
TEST(Executor, GivesTheMotionToThePreGraspTheObjectAsObstacles) {
  Fixture f;
  const codex::Matrix3 I = codex::Matrix3::Identity();
  f.config.task.object_boxes = {
      {codex::make_pose<double>(I, Vector3(0, 0, 0.05)), Vector3(0.02, 0.03, 0.05)},
      {codex::make_pose<double>(I, Vector3(0.04, 0, 0.1)), Vector3(0.01, 0.01, 0.01)}};
  RecordsFreeMotions sim(f.hand, f.candidate.q, f.candidate.actuation_finger,
                         f.config.task.d_act_object);
  const Pose start = codex::make_pose<double>(
      codex::Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitZ())), Vector3(0.45, -0.05, 0.1));
  sim.reset(start, 1);
  codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
  ASSERT_EQ(sim.motions.size(), 2u);
  const auto& to_pregrasp = sim.motions[0].obstacles_world;
  ASSERT_EQ(to_pregrasp.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(to_pregrasp[k].T_frame_box.isApprox(
        start * f.config.task.object_boxes[k].T_frame_box, 1e-12))
        << k;
    EXPECT_EQ(to_pregrasp[k].half_extents_m, f.config.task.object_boxes[k].half_extents_m);
  }
  EXPECT_TRUE(sim.motions[0].carried_palm.empty());
  EXPECT_TRUE(sim.motions[1].obstacles_world.empty());
  EXPECT_EQ(sim.motions[1].carried_palm.size(), 2u);
}

TEST(Executor, MeasuresHowMuchOfTheMoveAndPressTheGraspHeld) {
  Fixture f;
  LetsGoAt sim(f.hand, f.candidate.q, f.candidate.actuation_finger, f.config.task.d_act_object);
  sim.reset(f.config.T_world_object_start, 1);
  const auto held = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
  EXPECT_EQ(held.measurements.held_fraction, 1.0);
  EXPECT_FALSE(held.reward.dropped);
  // Stage 4's span, from the targets.
  double carry_start = 0, carry_end = 0;
  for (const auto& t : held.targets)
    if (t.stage == codex::PrimitiveStage::kClose) carry_start = t.time_s;
  carry_end = held.targets.back().time_s;
  ASSERT_GT(carry_end, carry_start);
  for (double fraction : {0.25, 0.6}) {
    sim.reset(f.config.T_world_object_start, 1);
    sim.let_go_s = carry_start + fraction * (carry_end - carry_start);
    const auto r = codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task);
    EXPECT_TRUE(r.reward.dropped) << fraction;
    // The first target at or after the release: within one target's spacing of the fraction.
    double spacing = 0;
    for (std::size_t k = 1; k < r.targets.size(); ++k)
      if (r.targets[k].time_s > carry_start)
        spacing = std::max(spacing, r.targets[k].time_s - r.targets[k - 1].time_s);
    EXPECT_GE(r.measurements.held_fraction, fraction - 1e-12) << fraction;
    EXPECT_LE(r.measurements.held_fraction, fraction + spacing / (carry_end - carry_start) + 1e-12)
        << fraction;
    EXPECT_EQ(r.reward.reward, 0.0);  // the paper's reward
    codex::RewardParams credited;
    credited.drop_credit = 0.2;
    sim.reset(f.config.T_world_object_start, 1);
    const auto c =
        codex::execute_primitive(sim, f.primitive, f.candidate, {}, f.config.task, credited);
    EXPECT_NEAR(c.reward.reward,
                0.2 * 0.5 *
                    (std::exp(-c.measurements.grasp_shift_during_close_m / 0.03) +
                     c.measurements.held_fraction),
                1e-12);
  }
}

TEST(Executor, AnObserverSeesEveryTargetBeforeTheBackendAdvancesAndChangesNothing) {
  Fixture f;
  codex::testing::KinematicSim plain(f.hand, f.candidate.q, f.candidate.actuation_finger,
                                     f.config.task.d_act_object);
  codex::testing::KinematicSim observed = plain;
  plain.reset(f.config.T_world_object_start, 1);
  observed.reset(f.config.T_world_object_start, 1);
  const auto a = codex::execute_primitive(plain, f.primitive, f.candidate, {}, f.config.task);
  std::vector<codex::PrimitiveTarget> seen;
  std::vector<double> time_when_seen;
  const auto b = codex::execute_primitive(observed, f.primitive, f.candidate, {}, f.config.task, {},
                                          [&](const codex::PrimitiveTarget& t) {
                                            seen.push_back(t);
                                            time_when_seen.push_back(observed.time());
                                          });
  ASSERT_EQ(seen.size(), b.targets.size());
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].time_s, b.targets[k].time_s);
    EXPECT_EQ(seen[k].stage, b.targets[k].stage);
    // Called before the backend advances to the target: the backend is still at the previous one.
    EXPECT_DOUBLE_EQ(time_when_seen[k], k ? b.targets[k - 1].time_s : 0.0);
  }
  // Every stage is seen, in order.
  EXPECT_EQ(seen.front().stage, codex::PrimitiveStage::kPreContact);
  EXPECT_EQ(seen.back().stage, codex::PrimitiveStage::kMoveAndActuate);
  for (std::size_t k = 1; k < seen.size(); ++k)
    EXPECT_LE(static_cast<int>(seen[k - 1].stage), static_cast<int>(seen[k].stage));
  // Observing changes nothing.
  EXPECT_EQ(a.reward.reward, b.reward.reward);
  EXPECT_TRUE(a.measurements.T_world_object_end.isApprox(b.measurements.T_world_object_end, 0));
}

}  // namespace
