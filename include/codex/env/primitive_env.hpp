// PrimitiveEnv: the grasp-move-actuate primitive as a vectorised environment for the PPO core. One
// action per episode (every step terminates), observations from the grasp candidates, N simulators
// stepped in parallel on worker threads.
//
// Each episode draws a candidate (uniformly; among those the arm reaches from the start when
// PrimitiveEnvConfig::candidate_reachable is set) and a start pose (the task's nominal start perturbed
// as StartPoseDistribution says: Gaussian noise, a uniform region and yaw range) from the environment's
// own generator, resets its simulator there, and observes policy_observation(candidate, start pose
// in the robot's base frame).
#pragma once

#include <codex/env/executor.hpp>
#include <codex/parallel.hpp>
#include <codex/random_unit.hpp>
#include <codex/rl/vector_env.hpp>

#include <cstdint>
#include <functional>
#include <istream>
#include <numbers>
#include <ostream>
#include <random>

namespace codex {

// Randomised start poses, in two parts that add up (either may be zero):
//   Gaussian  the nominal pose shifted in the table plane by Gaussian noise of position_noise_m per
//             axis and turned about the world z axis by Gaussian noise of yaw_noise_rad;
//   uniform   a shift drawn uniformly over a region_m.x() x region_m.y() rectangle of the table
//             centred on the nominal position (world axes), and a turn drawn uniformly in
//             [-yaw_range_rad, +yaw_range_rad] (the paper's trials: objects anywhere in a region).
// One sampler draws a sequence from one standard-normal distribution (which caches the second value
// of each pair, so a fresh sampler per pose and one sampler for many give different sequences). The
// draws are made in a fixed order, y then x then yaw (Gaussian, as the earlier inline code got from
// GCC), then uniform x, y, yaw only when the uniform part is not zero, each from one 64-bit draw
// (53 bits, computed here, so every standard library gives the same poses for a generator state).
struct StartPoseDistribution {
  double position_noise_m = 0.01, yaw_noise_rad = 0.0;  // Gaussian standard deviations
  Eigen::Vector2d region_m = Eigen::Vector2d::Zero();  // uniform: the rectangle's full sides
  double yaw_range_rad = 0.0;                           // uniform: the half range of the turn
  bool has_uniform_part() const { return region_m.x() > 0 || region_m.y() > 0 || yaw_range_rad > 0; }
};

inline void validate(const StartPoseDistribution& d) {
  const auto check = [](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0))
      detail::throw_bad_argument(name, detail::format_value(v), "must be finite and >= 0");
  };
  check("StartPoseDistribution::position_noise_m", d.position_noise_m);
  check("StartPoseDistribution::yaw_noise_rad", d.yaw_noise_rad);
  check("StartPoseDistribution::region_m.x", d.region_m.x());
  check("StartPoseDistribution::region_m.y", d.region_m.y());
  check("StartPoseDistribution::yaw_range_rad", d.yaw_range_rad);
  if (d.yaw_range_rad > std::numbers::pi)
    detail::throw_bad_argument("StartPoseDistribution::yaw_range_rad",
                               detail::format_value(d.yaw_range_rad),
                               "must be at most pi (a half turn either way covers every yaw)");
}

class StartPoseSampler {
 public:
  StartPoseSampler(const Pose& nominal, const StartPoseDistribution& distribution)
      : nominal_(nominal), d_(distribution) {
    require_rigid("StartPoseSampler nominal pose", nominal);
    validate(d_);
  }
  // The Gaussian part alone.
  StartPoseSampler(const Pose& nominal, double position_noise_m, double yaw_noise_rad)
      : StartPoseSampler(nominal, StartPoseDistribution{position_noise_m, yaw_noise_rad}) {}

  template <class Generator>
  Pose operator()(Generator& gen) {
    const double dy = normal_(gen);
    const double dx = normal_(gen);
    const double yaw = normal_(gen);
    Vector3 shift = d_.position_noise_m * Vector3(dx, dy, 0.0);
    double turn = d_.yaw_noise_rad * yaw;
    if (d_.has_uniform_part()) {
      const double ux = symmetric_unit(gen), uy = symmetric_unit(gen), uyaw = symmetric_unit(gen);
      shift += Vector3(0.5 * d_.region_m.x() * ux, 0.5 * d_.region_m.y() * uy, 0.0);
      turn += d_.yaw_range_rad * uyaw;
    }
    Pose p = nominal_;
    p.translation() += shift;
    p.linear() = Eigen::AngleAxisd(turn, Vector3::UnitZ()).toRotationMatrix() * p.linear();
    return p;
  }

 private:
  // Uniform in [-1, 1) from one draw of a 64-bit generator.
  template <class Generator>
  static double symmetric_unit(Generator& gen) {
    return 2.0 * unit_interval_53(gen) - 1.0;
  }

  Pose nominal_;
  StartPoseDistribution d_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

struct PrimitiveEnvConfig {
  PrimitiveTask task;
  Pose T_world_object_start = Pose::Identity();
  double start_position_noise_m = 0.01;
  double start_yaw_noise_rad = 0.1;
  // The uniform part of the start distribution (StartPoseDistribution): zero = none.
  Eigen::Vector2d start_region_m = Eigen::Vector2d::Zero();
  double start_yaw_range_rad = 0.0;
  StartPoseDistribution start_distribution() const {
    return {start_position_noise_m, start_yaw_noise_rad, start_region_m, start_yaw_range_rad};
  }
  PrimitiveActionScales scales;
  RewardParams reward;
  int num_threads = 0;  // 0 = all cores
  // The robot's base in the world: the frame the policy observes the object's start pose in
  // (policy_observation).
  Pose T_world_robot_base = Pose::Identity();
  // Optional: whether the arm can take candidate c's grasp when the object starts at a pose
  // (codex/eval/grasp_reach.hpp, reach_predicate). When set, an episode whose drawn candidate the
  // arm cannot take from its start draws again, uniformly among the candidates it can (and keeps
  // the first draw when it can take none), so training sees the pairs the per-start grasp choice
  // tests. Called from the environment's worker threads.
  std::function<bool(std::size_t candidate, const Pose& T_world_object_start)> candidate_reachable;
};

// Sim must satisfy Simulator<Sim, Hand>; the check below names any member it lacks. The
// primitive (and with it the hand) must outlive the environment.
template <typename Sim, typename Hand = LeapHand>
class PrimitiveEnv {
  static_assert(check_hand_model<Hand>());
  static_assert(check_simulator<Sim, Hand>(),
                "PrimitiveEnv<Sim, Hand>: Sim is not a codex Simulator for this hand (see above)");

 public:
  using Candidate = BasicPrimitiveCandidate<Hand>;
  using Primitive = BasicGraspMoveActuatePrimitive<Hand>;
  using ActionLayout = BasicPrimitiveActionLayout<Hand>;

  PrimitiveEnv(const Primitive& primitive, std::vector<Sim> sims,
               std::vector<Candidate> candidates, PrimitiveEnvConfig config)
      : primitive_(&primitive),
        sims_(std::move(sims)),
        candidates_(std::move(candidates)),
        config_(std::move(config)) {
    if (sims_.empty()) throw Error("PrimitiveEnv needs at least one simulator");
    if (candidates_.empty()) throw Error("PrimitiveEnv needs at least one grasp candidate");
    validate(config_.reward);
    validate(config_.start_distribution());
    require_rigid("PrimitiveEnvConfig::T_world_object_start", config_.T_world_object_start);
    require_rigid("PrimitiveEnvConfig::T_world_robot_base", config_.T_world_robot_base);
    gens_.resize(sims_.size());
    current_.assign(sims_.size(), 0);
    seeds_.assign(sims_.size(), 0);
    starts_.assign(sims_.size(), Pose::Identity());
    last_.resize(sims_.size());
  }

  int num_envs() const { return static_cast<int>(sims_.size()); }
  int observation_size() const { return policy_observation_size<Hand>; }
  int action_size() const { return ActionLayout::kSize; }
  // The outcome of each environment's most recent episode.
  const std::vector<EpisodeResult>& last_episodes() const { return last_; }
  const std::vector<Sim>& simulators() const { return sims_; }
  // The reward every episode from now on is scored with (CreditDropsWhenReturnsAreZero changes
  // its drop_credit during training; the checkpoint keeps it).
  const RewardParams& reward_params() const { return config_.reward; }
  void set_reward_params(const RewardParams& reward) {
    validate(reward);
    config_.reward = reward;
  }

  // What a resumed run needs (the PPO checkpoint calls these): each environment's generator, its
  // current candidate, and the start pose and seed its simulator was reset with, so that loading
  // resets every simulator to exactly where its pending episode began; and the reward's drop
  // credit (version 2; a version-1 state has none, which loads as 0).
  void save_state(std::ostream& out) const {
    out.precision(17);
    out << "codex-primitive-env 2 " << sims_.size() << ' ' << config_.reward.drop_credit << '\n';
    for (std::size_t i = 0; i < sims_.size(); ++i) {
      out << gens_[i] << '\n' << current_[i] << ' ' << seeds_[i];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) out << ' ' << starts_[i].matrix()(r, c);
      out << '\n';
    }
  }
  void load_state(std::istream& in) {
    std::string magic;
    int version = 0;
    std::size_t n = 0;
    double drop_credit = 0;
    in >> magic >> version >> n;
    if (!in || magic != "codex-primitive-env" || (version != 1 && version != 2))
      throw Error("PrimitiveEnv state: not a version-1 or version-2 PrimitiveEnv state");
    if (version == 2) in >> drop_credit;
    RewardParams reward = config_.reward;
    reward.drop_credit = drop_credit;
    if (!in) throw Error("PrimitiveEnv state: the header is unreadable");
    validate(reward);  // names the drop credit when it is out of range
    if (n != sims_.size())
      throw Error("PrimitiveEnv state: saved with " + std::to_string(n) +
                  " environments, this one has " + std::to_string(sims_.size()));
    for (std::size_t i = 0; i < n; ++i) {
      Pose start = Pose::Identity();
      in >> gens_[i] >> current_[i] >> seeds_[i];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) in >> start.matrix()(r, c);
      if (!in || current_[i] >= candidates_.size())
        throw Error("PrimitiveEnv state: environment " + std::to_string(i) + " is unreadable");
      starts_[i] = start;
      sims_[i].reset(start, seeds_[i]);
    }
    config_.reward = reward;
  }

  Eigen::MatrixXd reset(std::uint64_t seed) {
    Eigen::MatrixXd obs(observation_size(), num_envs());
    for (int i = 0; i < num_envs(); ++i) {
      std::seed_seq seq{seed, static_cast<std::uint64_t>(i)};
      gens_[static_cast<std::size_t>(i)].seed(seq);
      obs.col(i) = begin_episode(static_cast<std::size_t>(i));
    }
    return obs;
  }

  VectorStep step(const Eigen::MatrixXd& actions) {
    if (actions.rows() != action_size() || actions.cols() != num_envs())
      detail::throw_bad_argument(
          "actions", std::to_string(actions.rows()) + "x" + std::to_string(actions.cols()),
          "must be " + std::to_string(action_size()) + " x " + std::to_string(num_envs()));
    VectorStep out;
    out.observations.resize(observation_size(), num_envs());
    out.final_observations.resize(observation_size(), num_envs());
    out.rewards.resize(num_envs());
    out.terminated = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(num_envs(), true);
    out.truncated = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(num_envs(), false);
    parallel_for_chunks(sims_.size(), config_.num_threads, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t i = b; i < e; ++i) {
        const Eigen::Index c = static_cast<Eigen::Index>(i);
        const Candidate& cand = candidates_[current_[i]];
        out.final_observations.col(c) = observe(i);
        const auto params = decode_action<Hand>(actions.col(c), config_.scales);
        last_[i] =
            execute_primitive(sims_[i], *primitive_, cand, params, config_.task, config_.reward);
        out.rewards(c) = last_[i].reward.reward;
        out.observations.col(c) = begin_episode(i);
      }
    });
    return out;
  }

 private:
  Eigen::VectorXd begin_episode(std::size_t i) {
    auto& gen = gens_[i];
    current_[i] = std::uniform_int_distribution<std::size_t>(0, candidates_.size() - 1)(gen);
    const Pose start =
        StartPoseSampler(config_.T_world_object_start, config_.start_distribution())(gen);
    starts_[i] = start;
    if (config_.candidate_reachable && !config_.candidate_reachable(current_[i], start)) {
      std::vector<std::size_t> reachable;
      for (std::size_t c = 0; c < candidates_.size(); ++c)
        if (c != current_[i] && config_.candidate_reachable(c, start)) reachable.push_back(c);
      if (!reachable.empty())
        current_[i] =
            reachable[std::uniform_int_distribution<std::size_t>(0, reachable.size() - 1)(gen)];
    }
    seeds_[i] = gen();
    sims_[i].reset(start, seeds_[i]);
    return observe(i);
  }
  // The observation of environment i's current episode: its candidate and where the object
  // started, in the robot's base frame.
  Eigen::VectorXd observe(std::size_t i) const {
    return policy_observation(candidates_[current_[i]],
                              inverse(config_.T_world_robot_base) * starts_[i]);
  }

  const Primitive* primitive_;
  std::vector<Sim> sims_;
  std::vector<Candidate> candidates_;
  PrimitiveEnvConfig config_;
  std::vector<std::mt19937_64> gens_;
  std::vector<std::size_t> current_;
  std::vector<std::uint64_t> seeds_;
  std::vector<Pose> starts_;
  std::vector<EpisodeResult> last_;
};

}  // namespace codex
