// Franka Panda + LEAP hand as one codex Hardware backend, so execute_primitive() runs a trained
// primitive on the robot exactly as in simulation.
//
//   command(T_world_palm, q)  palm pose -> Panda joint target (PalmIk, continuous), hand target q;
//                             the arm and the hand at that target must lie in the workspace
//                             (codex/kinematics/arm_workspace.hpp: above the table), or the target
//                             is refused and nothing is sent
//   plan_free_motion(m)       (with OMPL) the primitive's free motions planned as in simulation
//                             (BasicArmPlanner::plan_free_motion among the table and the task's
//                             scenery, from the measured joints); the motion's commands then take
//                             the plan's joint targets, each still checked as above; a motion that
//                             cannot be planned throws before anything is sent
//   advance(dt)               the palm's move to the new target over dt must keep under the
//                             workspace's palm speed; then the arm's target is sent, due when dt
//                             has passed (the arm's motion shaper follows the stream, its speed
//                             fed forward, on the arm's own 1 kHz loop), and dt passes: the hand is
//                             sent its (clipped, rate-limited) target and read back every hand
//                             period. A planned motion's command takes its plan's time_scale times
//                             dt, as long as the arm needs for it (the same rule as the simulator)
//   palm_pose()               forward kinematics of the measured arm joints
//   joint_positions()         the hand's measured joints
//   object_pose(), mechanism_displacement(), fingertip_force()
//                             from sensing the lab provides (callbacks); without it, the object
//                             pose is the one last given to set_object_pose() (the known start
//                             pose) and the other two read NaN ("not measured")
// Arm and Hand are parameters: FrankaArm (libfranka) or DryRunArm; LeapHandDriver or DryRunHand.
#pragma once

#include <codex/env/backend.hpp>
#include <codex/kinematics/arm_motion.hpp>
#include <codex/kinematics/arm_workspace.hpp>
#ifdef CODEX_HAS_OMPL
#include <codex/env/planned_arm_motion.hpp>
#endif

#include "leap_hand_driver.hpp"

#include <functional>
#include <optional>
#include <ostream>
#include <thread>

namespace codex::franka_leap {

// A stand-in arm for --dry-run: logs every target and follows it through the same motion shaper
// the real arm uses, on a simulated clock.
class DryRunArm {
 public:
  explicit DryRunArm(Vector7 q_start, std::ostream* log = nullptr) : log_(log) {
    shaper_.reset(q_start);
  }
  ReadyStatus ready() const { return {true, ""}; }
  void set_target(const Vector7& q, double arrive_in_s) {
    shaper_.follow(q, arrive_in_s);
    if (log_) *log_ << "arm target " << q.transpose() << "\n";
  }
  void wait(double dt) {
    for (int k = 0, n = static_cast<int>(std::lround(dt / 1e-3)); k < n; ++k) shaper_.step(1e-3);
  }
  Vector7 joint_positions() const { return shaper_.position(); }
  void stop() noexcept { stopped = true; }
  bool real_time() const { return false; }
  const JointMotionShaper& shaper() const { return shaper_; }
  bool stopped = false;

 private:
  JointMotionShaper shaper_;
  std::ostream* log_;
};

// A stand-in hand for --dry-run: logs, clips and rate-limits like the driver, reads back its
// targets.
class DryRunHand {
 public:
  explicit DryRunHand(std::ostream* log = nullptr, double max_speed_rad_s = 4.0)
      : log_(log), max_speed_(max_speed_rad_s) {
    const LeapHand hand;
    lower_ = hand.tree().lower_limits();
    upper_ = hand.tree().upper_limits();
    target_ = Eigen::VectorXd::Zero(16);
  }
  void start() { started_ = true; }
  bool started() const { return started_; }
  Eigen::VectorXd command(const Eigen::VectorXd& q, double dt) {
    target_ = dynamixel::clip_and_rate_limit(target_, q, lower_, upper_, max_speed_ * dt);
    if (log_) *log_ << "hand target " << target_.transpose() << "\n";
    return target_;
  }
  struct State {
    Eigen::VectorXd position_rad;
  };
  State read() const { return {target_}; }
  State last_state() const { return {target_}; }
  void stop() noexcept { started_ = false; }
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }

 private:
  std::ostream* log_;
  double max_speed_;
  Eigen::VectorXd lower_, upper_, target_;
  bool started_ = false;
};

struct RobotOptions {
  PalmIkOptions ik;
  ArmWorkspace workspace;           // what every target must keep to (the table, the palm's speed)
  double hand_period_s = 1.0 / 30;  // hand command + read rate (~30 Hz for all three quantities)
#ifdef CODEX_HAS_OMPL
  // The primitive's free motions planned (plan_free_motion) among the table and these obstacles
  // (world frame: the task's scenery); off, every palm target goes through continuous IK.
  bool plan_free_motions = true;
  std::vector<SceneShape> obstacles;
  ArmPlannerOptions planner;
#endif
};

template <typename Arm, typename Hand>
class FrankaLeapRobot {
 public:
  FrankaLeapRobot(Arm& arm, Hand& hand, RobotOptions options = {})
      : arm_(&arm), hand_(&hand), options_(options), ik_(options.ik) {
    validate(options_.workspace);
    q_arm_target_ = arm_->joint_positions();
    q_hand_target_ = Eigen::VectorXd::Zero(16);
    palm_target_ = ik_.palm_pose(q_arm_target_);
  }

  // Sensing the lab provides; defaults as in the file comment.
  std::function<Pose()> object_pose_source;
  std::function<double()> mechanism_source;
  std::function<Vector3(LeapFinger)> fingertip_force_source;
  void set_object_pose(const Pose& T) { object_pose_ = T; }

  ReadyStatus ready() const {
    const ReadyStatus a = arm_->ready();
    if (!a.ok) return {false, "Franka: " + a.why};
    if (!hand_->started()) return {false, "LEAP hand: not started (start() configures the servos)"};
    return {true, ""};
  }

  void command(const Pose& T_world_palm, const Eigen::VectorXd& q) {
    require_rigid("T_world_palm", T_world_palm);
    if (q.size() != 16 || !q.allFinite())
      detail::throw_bad_argument("q_target", detail::format_value(q), "must be 16 finite angles");
    // The one motion path (codex/kinematics/arm_motion.hpp, shared with the simulated arm): a
    // target the arm cannot meet is refused with the reason and nothing is sent.
    PalmIkSolution arm;
    Pose palm = T_world_palm;
    double time_scale = 1.0;
    if (planned_next_ < planned_.size()) {  // a planned free motion's target
      arm.q = planned_[planned_next_++];
      palm = ik_.palm_pose(arm.q);
      time_scale = planned_time_scale_;
    } else {
      arm = ik_.solve(T_world_palm, pending_arm_target_.value_or(q_arm_target_));
    }
    if (!arm.ok()) throw HardwareError("franka", arm.message);
    // Within the hand's joint limits whatever the caller asks (the hand clips again as it sends).
    const Eigen::VectorXd q_hand =
        q.cwiseMax(hand_->lower_limits()).cwiseMin(hand_->upper_limits());
    const LeapHand leap;
    const WorkspaceCheck inside =
        check_arm_configuration(options_.workspace, ik_, arm.q, &leap, q_hand);
    if (!inside.ok()) throw HardwareError("workspace", inside.why);
    pending_palm_target_ = palm;
    pending_arm_target_ = arm.q;
    pending_time_scale_ = time_scale;
    q_hand_target_ = q_hand;
  }

#ifdef CODEX_HAS_OMPL
  // PlansArmMotion: plans the next motion.times_s.size() commands from the measured joints.
  void plan_free_motion(const ArmFreeMotion& motion) {
    planned_.clear();
    planned_next_ = 0;
    if (!options_.plan_free_motions) return;
    const FreeMotionPlan plan = plan_arm_free_motion(
        ik_, motion, arm_->joint_positions(), options_.workspace, options_.obstacles,
        options_.planner);
    if (!plan.ok())
      throw HardwareError("planner", std::string(arm_plan_failure_name(plan.failure)) + ": " +
                                         plan.why);
    planned_ = plan.joint_targets;
    planned_time_scale_ = plan.time_scale;
  }
#endif

  void advance(double dt) {
    if (!(dt >= 0)) detail::throw_bad_argument("dt", detail::format_value(dt), "must be >= 0");
    if (pending_arm_target_) {
      dt *= pending_time_scale_;
      const WorkspaceCheck speed =
          check_palm_speed(options_.workspace, palm_target_, pending_palm_target_, dt);
      if (!speed.ok()) {
        pending_arm_target_.reset();
        throw HardwareError("workspace", speed.why);
      }
      if (dt > 0)
        peak_palm_speed_m_s_ =
            std::max(peak_palm_speed_m_s_,
                     (pending_palm_target_.translation() - palm_target_.translation()).norm() / dt);
      q_arm_target_ = *pending_arm_target_;
      palm_target_ = pending_palm_target_;
      pending_arm_target_.reset();
      arm_->set_target(q_arm_target_, dt);
    }
    const auto start = std::chrono::steady_clock::now();
    double done = 0;
    while (done < dt - 1e-9) {
      const double step = std::min(options_.hand_period_s, dt - done);
      hand_->command(q_hand_target_, step);
      hand_->read();
      if (arm_->real_time())
        std::this_thread::sleep_until(start + std::chrono::duration<double>(done + step));
      else
        arm_->wait(step);
      done += step;
    }
  }

  Pose palm_pose() const { return ik_.palm_pose(arm_->joint_positions()); }
  Eigen::VectorXd joint_positions() const { return hand_->last_state().position_rad; }
  Pose object_pose() const { return object_pose_source ? object_pose_source() : object_pose_; }
  double mechanism_displacement() const {
    return mechanism_source ? mechanism_source() : std::numeric_limits<double>::quiet_NaN();
  }
  Vector3 fingertip_force(LeapFinger f) const {
    return fingertip_force_source ? fingertip_force_source(f)
                                  : Vector3::Constant(std::numeric_limits<double>::quiet_NaN());
  }

  void stop() noexcept {
    arm_->stop();
    hand_->stop();
  }
  Eigen::VectorXd joint_lower_limits() const { return hand_->lower_limits(); }
  Eigen::VectorXd joint_upper_limits() const { return hand_->upper_limits(); }

  const Vector7& arm_target() const { return q_arm_target_; }
  // The fastest the palm's targets have moved so far (m/s), between targets sent.
  double peak_palm_speed_m_s() const { return peak_palm_speed_m_s_; }

 private:
  Arm* arm_;
  Hand* hand_;
  RobotOptions options_;
  PalmIk ik_;
  Vector7 q_arm_target_;  // the arm's last target sent
  Pose palm_target_;      // the palm pose it holds
  // A target command() accepted, sent by the next advance() once the palm's speed to it is known.
  std::optional<Vector7> pending_arm_target_;
  Pose pending_palm_target_ = Pose::Identity();
  double pending_time_scale_ = 1.0, planned_time_scale_ = 1.0;
  double peak_palm_speed_m_s_ = 0;
  Eigen::VectorXd q_hand_target_;
  Pose object_pose_ = Pose::Identity();
  std::vector<Vector7> planned_;  // the joint targets of the planned free motion under way
  std::size_t planned_next_ = 0;
};

}  // namespace codex::franka_leap
