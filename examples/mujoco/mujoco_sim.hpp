// codex's Simulator over MuJoCo 2.2: one shared, immutable MujocoModel (loaded once: mj_loadXML is
// serialised by a global lock), and one MujocoSim (its own mjData) per environment, so environments
// step in parallel without locks.
//
// MuJoCo errors throw codex::Error instead of exiting the process; warnings are counted per thread
// instead of being written to MUJOCO_LOG.TXT. A simulation that goes unstable is reset by MuJoCo
// itself (mjWARN_BADQACC); MujocoSim counts that and reports it through unstable_steps().
//
// Following targets: command(T, q) sets a new palm pose and joint targets; advance(dt) steps for dt
// seconds while the hand's servo targets move linearly from the previous command to the new one,
// so that the 20 Hz target stream of the primitive does not jerk the 500 Hz simulation. The palm:
//   floating hand  the mocap pose moves linearly from the previous palm target to the new one
//   Panda          the palm target goes through the arm's motion path, as on the real arm
//                  (codex/kinematics/arm_motion.hpp): PalmIk (continuous IK from the previous
//                  solution) -> JointMotionShaper (the Panda's velocity, acceleration and jerk
//                  limits, x0.5; each target one of a stream, due when the next advance() ends,
//                  its speed fed forward) -> JointImpedance (libfranka's example gains) plus the
//                  gravity and Coriolis compensation the robot does itself, computed every physics
//                  step (the real loop runs at 1 kHz, this one at the physics rate). A target the
//                  arm cannot meet, or an arm link touching the table or the scenery, is a
//                  RobotFault: the arm stops, robot_fault() reports it, and the executor ends the
//                  episode there.
//                  The primitive's free motions (stage 1 to the pre-grasp pose; the carry's move to
//                  the goal) are planned (plan_free_motion, PlansArmMotion): the end configuration
//                  chosen so that continuous IK takes the targets after it, the path by OMPL among
//                  the table and the task's scenery (the carried tool as its part boxes, lifted
//                  kCarryLiftM first), and its joint targets replace IK of the primitive's straight
//                  palm interpolation for those commands, each command taking the plan's
//                  time_scale times its time when the arm needs longer. A motion that cannot be
//                  planned is a fault before the arm moves: no configuration, or none reached in
//                  the motion's time within the palm's speed bound (ik), out of reach
//                  (unreachable), no collision-free path (collision).
#pragma once

#include "mjcf_scene.hpp"

#include <codex/env/backend.hpp>
#include <codex/env/domain_randomisation.hpp>
#include <codex/env/planned_arm_motion.hpp>

#include <mujoco/mujoco.h>

#include <functional>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

namespace codex::mujoco {

namespace detail {

inline thread_local int warning_count = 0;
inline thread_local std::string last_warning;

[[noreturn]] inline void throw_mujoco_error(const char* message) {
  throw Error(std::string("MuJoCo: ") + message);
}
inline void record_mujoco_warning(const char* message) {
  ++warning_count;
  last_warning = message;
}

// Installs the throwing error handler and the counting warning handler, once per process.
inline void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &throw_mujoco_error;
    mju_user_warning = &record_mujoco_warning;
  });
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

inline mjModel* load_checked(const char* filename, const mjVFS* vfs, const std::string& what) {
  install_mujoco_handlers();
  char error[1000] = "";
  mjModel* m = mj_loadXML(filename, vfs, error, sizeof(error));
  if (!m) throw Error("MuJoCo could not load " + what + ": " + error);
  return m;
}

}  // namespace detail

// The model and the ids MujocoSim needs, looked up once by name (see mjcf_scene.hpp).
class MujocoModel {
 public:
  static std::shared_ptr<const MujocoModel> from_file(const std::string& path,
                                                      const std::string& mechanism_joint) {
    return std::shared_ptr<const MujocoModel>(new MujocoModel(
        detail::load_checked(path.c_str(), nullptr, "'" + path + "'"), mechanism_joint));
  }
  // MuJoCo 2.2 has no string loader: the text goes into a virtual file system as "model.xml".
  static std::shared_ptr<const MujocoModel> from_string(const std::string& xml,
                                                        const std::string& mechanism_joint) {
    detail::install_mujoco_handlers();
    auto vfs = std::make_unique<mjVFS>();  // ~2 MB: never on the stack
    mj_defaultVFS(vfs.get());
    const char* name = "model.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
      throw Error("MuJoCo VFS: cannot make room for the model text");
    const int i = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[i], xml.data(), xml.size());
    mjModel* m = nullptr;
    try {
      m = detail::load_checked(name, vfs.get(), "the model text");
    } catch (...) {
      mj_deleteVFS(vfs.get());
      throw;
    }
    mj_deleteVFS(vfs.get());
    return std::shared_ptr<const MujocoModel>(new MujocoModel(m, mechanism_joint));
  }

  const mjModel* get() const { return model_.get(); }
  double timestep() const { return model_->opt.timestep; }

  int id(mjtObj type, const std::string& name) const {
    const int i = mj_name2id(model_.get(), type, name.c_str());
    if (i < 0) throw Error("MuJoCo model has no " + std::string(kind(type)) + " '" + name + "'");
    return i;
  }

  int palm_body = -1, palm_qpos = -1, palm_dof = -1, mocap = -1;  // qpos, dof, mocap: floating
  // The Panda, when the scene has one (panda_scene.hpp): its joints, actuators and link bodies, and
  // its base pose and flange mount as the model has them (what the IK must use).
  bool has_arm = false;
  std::array<int, 7> arm_qpos{}, arm_dof{}, arm_actuator{};
  std::array<int, 9> arm_body{};  // panda_link0 .. panda_link8
  PalmIkOptions arm_mount;
  bool is_arm_body(int b) const {
    return has_arm && b >= arm_body[0] && b <= arm_body[8];
  }
  int object_body = -1, mechanism_body = -1, object_qpos = -1, object_dof = -1;
  int mechanism_joint = -1, mechanism_qpos = -1, mechanism_dof = -1;
  std::array<int, 16> joint_qpos{}, joint_dof{}, actuator{};
  std::array<int, 4> fingertip_body{};

 private:
  MujocoModel(mjModel* m, const std::string& mechanism_joint_name) : model_(m) {
    palm_body = id(mjOBJ_BODY, "palm_lower");
    has_arm = mj_name2id(model_.get(), mjOBJ_JOINT, "panda_joint1") >= 0;
    if (has_arm) {
      for (int i = 0; i < 7; ++i) {
        const int j = id(mjOBJ_JOINT, "panda_joint" + std::to_string(i + 1));
        arm_qpos[i] = model_->jnt_qposadr[j];
        arm_dof[i] = model_->jnt_dofadr[j];
        arm_actuator[i] = id(mjOBJ_ACTUATOR, "panda_a" + std::to_string(i + 1));
      }
      for (int i = 0; i < 9; ++i) {
        arm_body[i] = id(mjOBJ_BODY, "panda_link" + std::to_string(i));
        // The arm's bodies are one nested chain, so their ids are consecutive (is_arm_body).
        if (i > 0 && arm_body[i] != arm_body[i - 1] + 1)
          throw Error("MuJoCo model: the Panda's links are not one nested chain");
      }
      const auto body_pose = [&](int b) {
        const mjtNum* p = model_->body_pos + 3 * b;
        const mjtNum* q = model_->body_quat + 4 * b;
        return make_pose<double>(
            Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix(),
            Vector3(p[0], p[1], p[2]));
      };
      if (model_->body_parentid[arm_body[0]] != 0 ||
          model_->body_parentid[palm_body] != arm_body[8])
        throw Error("MuJoCo model: the Panda's base must be in the world, the palm in panda_link8");
      arm_mount.T_world_base = body_pose(arm_body[0]);
      arm_mount.T_flange_palm = body_pose(palm_body);
    } else {
      const int palm_joint = id(mjOBJ_JOINT, "palm_free");
      palm_qpos = model_->jnt_qposadr[palm_joint];
      palm_dof = model_->jnt_dofadr[palm_joint];
      const int mocap_body = id(mjOBJ_BODY, "palm_target");
      mocap = model_->body_mocapid[mocap_body];
      if (mocap < 0) throw Error("MuJoCo model: body 'palm_target' must be a mocap body");
    }
    object_body = id(mjOBJ_BODY, "object");
    mechanism_body = id(mjOBJ_BODY, "mechanism");
    const int object_joint = id(mjOBJ_JOINT, "object_free");
    object_qpos = model_->jnt_qposadr[object_joint];
    object_dof = model_->jnt_dofadr[object_joint];
    const int mech = id(mjOBJ_JOINT, mechanism_joint_name);
    mechanism_joint = mech;
    mechanism_qpos = model_->jnt_qposadr[mech];
    mechanism_dof = model_->jnt_dofadr[mech];
    for (int k = 0; k < 16; ++k) {
      const int j = id(mjOBJ_JOINT, "leap_j" + std::to_string(k));
      joint_qpos[k] = model_->jnt_qposadr[j];
      joint_dof[k] = model_->jnt_dofadr[j];
      actuator[k] = id(mjOBJ_ACTUATOR, "leap_a" + std::to_string(k));
    }
    const std::array<const char*, 4> tips = {"fingertip", "fingertip_2", "fingertip_3",
                                             "thumb_fingertip"};
    for (int f = 0; f < 4; ++f) fingertip_body[f] = id(mjOBJ_BODY, tips[f]);
  }
  static const char* kind(mjtObj t) {
    switch (t) {
      case mjOBJ_BODY:
        return "body";
      case mjOBJ_JOINT:
        return "joint";
      case mjOBJ_ACTUATOR:
        return "actuator";
      case mjOBJ_GEOM:
        return "geom";
      case mjOBJ_SITE:
        return "site";
      default:
        return "object";
    }
  }
  std::unique_ptr<mjModel, detail::ModelDeleter> model_;
};

struct MujocoSimOptions {
  Pose T_world_palm_home = make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.3));
  Eigen::VectorXd q_home = Eigen::VectorXd::Zero(16);
  double home_joint_noise_rad = 0.01;  // reset(T, seed) perturbs the hand's start joints by this
  // Each episode's physics drawn around the nominal (codex/env/domain_randomisation.hpp), from its
  // reset seed; none by default (make_sim_options gives the task's `randomisation`). With any, the simulator keeps its own copy of the model to change.
  DomainRandomisation randomisation = DomainRandomisation::none();
  // The Panda (scenes that have one): how its joints move and are held.
  MotionLimits arm_limits = MotionLimits::panda(0.5);
  JointImpedance arm_gains = JointImpedance::panda();
  // Whether the arm's motion shaper takes each palm target as a target of a stream, due when the
  // next advance() ends, its speed fed forward (JointMotionShaper::follow), as codex-run-policy
  // drives the real arm; off: each target point-to-point (set_target), which lags the stream.
  bool arm_streamed_targets = true;
  // Whether the arm's free motions are planned (plan_free_motion); off: every palm target goes
  // through continuous IK, with no planned path around the table and the tool.
  bool plan_arm_motion = true;
  ArmPlannerOptions arm_planner;
  ArmWorkspace arm_workspace;
  std::vector<SceneShape> arm_obstacles;  // world frame: the task's scenery (make_sim_options)
};

class MujocoSim {
 public:
  MujocoSim(std::shared_ptr<const MujocoModel> model, MujocoSimOptions options = {})
      : model_(std::move(model)), options_(std::move(options)) {
    if (!model_) throw Error("MujocoSim needs a model");
    require_rigid("MujocoSimOptions::T_world_palm_home", options_.T_world_palm_home);
    if (options_.q_home.size() != 16)
      codex::detail::throw_bad_argument("MujocoSimOptions::q_home",
                                        std::to_string(options_.q_home.size()) + " values",
                                        "must have 16");
    lower_.resize(16);
    upper_.resize(16);
    for (int k = 0; k < 16; ++k) {  // the servos' control range: the joint limits
      lower_(k) = m()->actuator_ctrlrange[2 * model_->actuator[k]];
      upper_(k) = m()->actuator_ctrlrange[2 * model_->actuator[k] + 1];
    }
    validate(options_.randomisation);
    if (options_.randomisation.any()) {
      own_model_.reset(mj_copyModel(nullptr, model_->get()));
      if (!own_model_) throw Error("MuJoCo could not copy the model for domain randomisation");
      // The hand's geoms: those on the palm's body and its descendants.
      const mjModel* mm = model_->get();
      for (int g = 0; g < mm->ngeom; ++g) {
        for (int b = mm->geom_bodyid[g]; b > 0; b = mm->body_parentid[b])
          if (b == model_->palm_body) {
            hand_geoms_.push_back(g);
            break;
          }
      }
    }
    data_.reset(mj_makeData(m()));
    if (!data_) throw Error("MuJoCo could not allocate mjData");
    if (model_->has_arm) {
      ik_ = PalmIk(model_->arm_mount);
      shaper_ = JointMotionShaper(options_.arm_limits);
      // The arm's home: the palm at its home pose, solved once from the Panda's ready pose.
      Vector7 ready;
      ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
      q_arm_home_ = solve_arm(options_.T_world_palm_home, ready, "the palm's home pose");
    }
    reset(Pose::Identity() * make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.1)), 0);
  }
  MujocoSim(MujocoSim&&) noexcept = default;
  MujocoSim& operator=(MujocoSim&&) noexcept = default;

  const MujocoModel& model() const { return *model_; }
  // The model this simulator steps: the shared one, or its own randomised copy.
  const mjModel* m() const { return own_model_ ? own_model_.get() : model_->get(); }
  // The physics factors of the episode since the last reset (all 1 without randomisation).
  const DomainScales& domain_scales() const { return scales_; }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }

  // Object at T_world_object (mechanism at rest, at rest velocities), hand at its home pose with
  // joints at q_home perturbed by the seed.
  void reset(const Pose& T_world_object, std::uint64_t seed) {
    require_rigid("T_world_object", T_world_object);
    if (own_model_) randomise(draw_domain_scales(options_.randomisation, seed));
    mjData* d = data_.get();
    mj_resetData(m(), d);
    if (model_->has_arm)
      set_arm(q_arm_home_);
    else
      set_free_pose(model_->palm_qpos, options_.T_world_palm_home);
    set_free_pose(model_->object_qpos, T_world_object);
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> u(-options_.home_joint_noise_rad,
                                             options_.home_joint_noise_rad);
    Eigen::VectorXd q = options_.q_home;
    for (int k = 0; k < 16; ++k) q(k) += u(gen);
    q = q.cwiseMax(lower()).cwiseMin(upper());
    for (int k = 0; k < 16; ++k) d->qpos[model_->joint_qpos[k]] = q(k);
    palm_from_ = palm_to_ = options_.T_world_palm_home;
    q_from_ = q_to_ = q;
    set_targets(palm_to_, q_to_);
    unstable_steps_ = 0;
    time_ = 0;
    fault_ = {};
    planned_.clear();
    planned_next_ = 0;
    mj_forward(m(), d);
  }

  // A posed scene, for renders and scripted states: reset(T_world_object, 0), then the palm at
  // T_world_palm and the joints at q (clamped to their limits), with the targets there too so that
  // stepping holds the pose. Contacts are not resolved: the hand may overlap the object.
  void place(const Pose& T_world_object, const Pose& T_world_palm, const Eigen::VectorXd& q) {
    require_rigid("T_world_palm", T_world_palm);
    if (q.size() != 16 || !q.allFinite())
      codex::detail::throw_bad_argument("q", codex::detail::format_value(q),
                                        "must be 16 finite joint positions");
    reset(T_world_object, 0);
    mjData* d = data_.get();
    if (model_->has_arm)
      set_arm(solve_arm(T_world_palm, q_arm_home_, "the palm pose to place"));
    else
      set_free_pose(model_->palm_qpos, T_world_palm);
    const Eigen::VectorXd q_clamped = q.cwiseMax(lower()).cwiseMin(upper());
    for (int k = 0; k < 16; ++k) d->qpos[model_->joint_qpos[k]] = q_clamped(k);
    palm_from_ = palm_to_ = T_world_palm;
    q_from_ = q_to_ = q_clamped;
    set_targets(palm_to_, q_to_);
    mj_forward(m(), d);
  }

  void command(const Pose& T_world_palm, const Eigen::VectorXd& q_target) {
    require_rigid("T_world_palm", T_world_palm);
    if (q_target.size() != 16 || !q_target.allFinite())
      codex::detail::throw_bad_argument("q_target", codex::detail::format_value(q_target),
                                        "must be 16 finite joint targets");
    palm_from_ = palm_to_;
    q_from_ = q_to_;
    palm_to_ = T_world_palm;
    q_to_ = q_target.cwiseMax(lower()).cwiseMin(upper());
    if (model_->has_arm && !fault_.any() && planned_next_ < planned_.size()) {
      arm_pending_ = planned_[planned_next_++];  // a planned free motion's target
      pending_time_scale_ = planned_time_scale_;
    } else if (model_->has_arm && !fault_.any()) {
      pending_time_scale_ = 1.0;
      const PalmIkSolution arm = ik_.solve(T_world_palm, arm_pending_.value_or(shaper_.target()));
      if (arm.ok()) {
        arm_pending_ = arm.q;
      } else {
        arm_pending_.reset();
        fault_ = {arm.failure == ArmTargetFailure::kUnreachable ? RobotFault::kUnreachable
                                                                : RobotFault::kIk,
                  std::string(arm_target_failure_name(arm.failure)) + ": " + arm.message};
        shaper_.set_target(shaper_.position());  // the arm stops where it is
      }
    }
  }

  // Plans the next motion.times_s.size() commands (PlansArmMotion); with an arm and planning on.
  void plan_free_motion(const ArmFreeMotion& motion) {
    if (!model_->has_arm || !options_.plan_arm_motion || fault_.any()) return;
    // From where the arm is (at the end of the close the commanded palm may be pressed past
    // where the object holds it).
    const FreeMotionPlan plan =
        plan_arm_free_motion(ik_, motion, arm_joint_positions(), options_.arm_workspace,
                             options_.arm_obstacles, options_.arm_planner);
    planned_.clear();
    planned_next_ = 0;
    if (!plan.ok()) {
      fault_ = free_motion_fault(plan);
      return;
    }
    planned_ = plan.joint_targets;
    planned_time_scale_ = plan.time_scale;
  }

  void advance(double dt) {
    if (!(dt >= 0) || !std::isfinite(dt))
      codex::detail::throw_bad_argument("dt", codex::detail::format_value(dt), "must be >= 0");
    // A planned motion's command takes as long as the arm needs (FreeMotionPlan::time_scale).
    const double scale = arm_pending_ ? pending_time_scale_ : 1.0;
    const int steps = static_cast<int>(std::lround(scale * dt / model_->timestep()));
    mjData* d = data_.get();
    // The arm's target commanded since the last advance, due when this one ends.
    if (arm_pending_) {
      if (options_.arm_streamed_targets)
        shaper_.follow(*arm_pending_, steps * model_->timestep());
      else
        shaper_.set_target(*arm_pending_);
      arm_pending_.reset();
    }
    for (int s = 1; s <= steps; ++s) {
      const double u = static_cast<double>(s) / steps;
      set_targets(interpolate(palm_from_, palm_to_, u), q_from_ + u * (q_to_ - q_from_));
      const int bad_before = d->warning[mjWARN_BADQACC].number;
      if (model_->has_arm) {
        mj_step1(m(), d);  // positions and velocities: the bias forces of the current state
        drive_arm(model_->timestep());
        mj_step2(m(), d);
        check_arm_contacts();
      } else {
        mj_step(m(), d);
      }
      if (d->warning[mjWARN_BADQACC].number != bad_before) ++unstable_steps_;
      if (step_observer_) step_observer_(time_ + s * model_->timestep());
    }
    palm_from_ = palm_to_;
    q_from_ = q_to_;
    time_ += steps * model_->timestep();
  }

  Pose palm_pose() const {
    if (!model_->has_arm) return free_pose(model_->palm_qpos);
    const int b = model_->palm_body;
    const mjtNum* p = data_->xpos + 3 * b;
    const mjtNum* q = data_->xquat + 4 * b;
    return make_pose<double>(
        Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix(),
        Vector3(p[0], p[1], p[2]));
  }
  bool has_arm() const { return model_->has_arm; }
  // The Panda's joint positions (zero without an arm) and the target its motion shaper follows.
  Vector7 arm_joint_positions() const {
    Vector7 q = Vector7::Zero();
    if (model_->has_arm)
      for (int i = 0; i < 7; ++i) q(i) = data_->qpos[model_->arm_qpos[i]];
    return q;
  }
  Vector7 arm_target() const { return model_->has_arm ? shaper_.target() : Vector7::Zero(); }
  // The first robot fault since reset (ReportsRobotFault): out of reach, no IK, a collision.
  const RobotFaultReport& robot_fault() const { return fault_; }
  const PalmIk& arm_ik() const { return ik_; }
  // The reach check of the per-start grasp choice (codex/eval/grasp_reach.hpp) in this scene:
  // some arm configuration takes the path's first palm pose, in the arm's workspace and clear of
  // the task's scenery, and the rest of it by continuous IK (the planner's own check, searched from
  // the arm's home configuration); every path without an arm. The check owns its planner, so it
  // outlives the simulator and may be called from several threads at once.
  PalmReachCheck palm_reach_check() const {
    if (!model_->has_arm) return [](std::span<const Pose>, std::string*) { return true; };
    ArmPlanningScene scene;
    scene.workspace = options_.arm_workspace;
    scene.obstacle_shapes = options_.arm_obstacles;
    const auto planner = std::make_shared<const BasicArmPlanner<LeapHand>>(ik_, std::move(scene),
                                                                          options_.arm_planner);
    return [planner, home = q_arm_home_](std::span<const Pose> palm_path, std::string* why) {
      return planner->reaches_palm_path(home, palm_path, why);
    };
  }
  Pose object_pose() const { return free_pose(model_->object_qpos); }
  Eigen::VectorXd joint_positions() const {
    Eigen::VectorXd q(16);
    for (int k = 0; k < 16; ++k) q(k) = data_->qpos[model_->joint_qpos[k]];
    return q;
  }
  double mechanism_displacement() const { return data_->qpos[model_->mechanism_qpos]; }

  // The force the fingertip exerts on the object (both its body and its mechanism), world frame.
  Vector3 fingertip_force(LeapFinger f) const {
    const int tip = model_->fingertip_body[static_cast<int>(f)];
    Vector3 total = Vector3::Zero();
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const int b1 = m()->geom_bodyid[c.geom1], b2 = m()->geom_bodyid[c.geom2];
      double sign = 0;
      if (b1 == tip && is_object_body(b2)) sign = 1;   // force on geom2 (the object) is +frame'f
      if (b2 == tip && is_object_body(b1)) sign = -1;  // the object is geom1
      if (sign == 0) continue;
      total += sign * contact_force_world(i);
    }
    return total;
  }

  // The total contact force body `a` exerts on body `b` (world frame), e.g. the object on the
  // table.
  Vector3 contact_force_between(int body_a, int body_b) const {
    Vector3 total = Vector3::Zero();
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const int b1 = m()->geom_bodyid[c.geom1], b2 = m()->geom_bodyid[c.geom2];
      if (b1 == body_a && b2 == body_b) total += contact_force_world(i);
      if (b1 == body_b && b2 == body_a) total -= contact_force_world(i);
    }
    return total;
  }

  double time() const { return time_; }

  // Called after every physics step with the simulated time (a video recorder renders from it);
  // it may read data() but must not change the simulation. Empty: none.
  void set_step_observer(std::function<void(double)> observer) {
    step_observer_ = std::move(observer);
  }
  int unstable_steps() const { return unstable_steps_; }

 private:
  bool is_object_body(int b) const {
    return b == model_->object_body || b == model_->mechanism_body;
  }
  // The episode's physics: the nominal model's values times the factors.
  void randomise(const DomainScales& s) {
    const mjModel* n = model_->get();
    mjModel* r = own_model_.get();
    const int ob = model_->object_body;
    r->body_mass[ob] = n->body_mass[ob] * s.object_mass;
    for (int k = 0; k < 3; ++k) r->body_inertia[3 * ob + k] = n->body_inertia[3 * ob + k] * s.object_mass;
    for (int g : hand_geoms_) r->geom_friction[3 * g] = n->geom_friction[3 * g] * s.friction;
    const int mj = model_->mechanism_joint;
    r->jnt_stiffness[mj] = n->jnt_stiffness[mj] * s.mechanism_stiffness;
    for (int k = 0; k < 16; ++k) {
      const int a = model_->actuator[k];
      r->actuator_gainprm[mjNGAIN * a] = n->actuator_gainprm[mjNGAIN * a] * s.servo_gains;
      for (int b = 1; b <= 2; ++b)
        r->actuator_biasprm[mjNBIAS * a + b] = n->actuator_biasprm[mjNBIAS * a + b] * s.servo_gains;
    }
    scales_ = s;
  }
  // The force on geom2 from geom1 of contact i, in the world frame (the contact frame's rows are
  // its axes, normal first, pointing from geom1 to geom2).
  Vector3 contact_force_world(int i) const {
    mjtNum f[6];
    mj_contactForce(m(), data_.get(), i, f);
    const mjtNum* R = data_->contact[i].frame;
    Vector3 out = Vector3::Zero();
    for (int k = 0; k < 3; ++k) out += f[k] * Vector3(R[3 * k], R[3 * k + 1], R[3 * k + 2]);
    return out;
  }
  // IK with random restarts (for the home and placed poses, not the target stream); throws naming
  // `what` when the arm cannot put the palm there.
  Vector7 solve_arm(const Pose& T_world_palm, const Vector7& seed, const std::string& what) const {
    std::mt19937_64 gen(7);
    IkOptions o;
    o.restarts = 16;
    const IkResult r = ik_.arm().inverse_kinematics(
        inverse(model_->arm_mount.T_world_base) * T_world_palm, seed, gen, o);
    if (!r.success)
      throw Error("the Panda cannot put the palm at " + what + " " +
                  codex::detail::format_value(Vector3(T_world_palm.translation())) +
                  " (IK position error " + codex::detail::format_value(r.position_error_m) +
                  " m): move it within the arm's reach");
    return r.q;
  }
  void set_arm(const Vector7& q) {
    for (int i = 0; i < 7; ++i) {
      data_->qpos[model_->arm_qpos[i]] = q(i);
      data_->qvel[model_->arm_dof[i]] = 0;
    }
    shaper_.reset(q);
    arm_pending_.reset();
  }
  // Joint impedance towards the shaped motion, plus the gravity and Coriolis compensation (the
  // Panda compensates gravity itself; libfranka's example adds the Coriolis torque).
  void drive_arm(double dt) {
    mjData* d = data_.get();
    Vector7 q, dq, bias;
    for (int i = 0; i < 7; ++i) {
      q(i) = d->qpos[model_->arm_qpos[i]];
      dq(i) = d->qvel[model_->arm_dof[i]];
      bias(i) = d->qfrc_bias[model_->arm_dof[i]];
    }
    const Vector7& q_d = shaper_.step(dt);
    const Vector7 tau = options_.arm_gains.torque(q_d, q, dq) + bias;
    for (int i = 0; i < 7; ++i) d->ctrl[model_->arm_actuator[i]] = tau(i);
  }
  // An arm link touching the table or the scenery (the world body's geoms) is a collision fault.
  void check_arm_contacts() {
    if (fault_.any()) return;
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const int b1 = m()->geom_bodyid[c.geom1], b2 = m()->geom_bodyid[c.geom2];
      const int arm_body = model_->is_arm_body(b1) ? b1 : model_->is_arm_body(b2) ? b2 : -1;
      const int other = arm_body == b1 ? b2 : b1;
      if (arm_body < 0 || other != 0 || c.dist > 0) continue;
      const char* link = mj_id2name(m(), mjOBJ_BODY, arm_body);
      const int g = arm_body == b1 ? c.geom2 : c.geom1;
      const char* what = mj_id2name(m(), mjOBJ_GEOM, g);
      fault_ = {RobotFault::kCollision,
                std::string("collision: ") + (link ? link : "an arm link") + " touched " +
                    (what ? what : "the scenery") + " at t = " +
                    codex::detail::format_value(time_) + " s"};
      shaper_.set_target(shaper_.position());
      arm_pending_.reset();
      return;
    }
  }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  void set_targets(const Pose& T_palm, const Eigen::VectorXd& q) {
    mjData* d = data_.get();
    if (!model_->has_arm) {
      const int mc = model_->mocap;
      for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mc + k] = T_palm.translation()(k);
      const Eigen::Quaterniond quat(T_palm.linear());
      d->mocap_quat[4 * mc] = quat.w();
      d->mocap_quat[4 * mc + 1] = quat.x();
      d->mocap_quat[4 * mc + 2] = quat.y();
      d->mocap_quat[4 * mc + 3] = quat.z();
    }
    for (int k = 0; k < 16; ++k) d->ctrl[model_->actuator[k]] = q(k);
  }
  void set_free_pose(int qpos, const Pose& T) {
    mjData* d = data_.get();
    for (int k = 0; k < 3; ++k) d->qpos[qpos + k] = T.translation()(k);
    const Eigen::Quaterniond quat(T.linear());
    d->qpos[qpos + 3] = quat.w();
    d->qpos[qpos + 4] = quat.x();
    d->qpos[qpos + 5] = quat.y();
    d->qpos[qpos + 6] = quat.z();
  }
  Pose free_pose(int qpos) const {
    const mjtNum* q = data_->qpos + qpos;
    const Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
    return make_pose<double>(quat.normalized().toRotationMatrix(), Vector3(q[0], q[1], q[2]));
  }

  std::shared_ptr<const MujocoModel> model_;
  MujocoSimOptions options_;
  std::unique_ptr<mjModel, detail::ModelDeleter> own_model_;  // randomised copy (or none)
  std::vector<int> hand_geoms_;
  DomainScales scales_;
  std::unique_ptr<mjData, detail::DataDeleter> data_;
  Eigen::VectorXd lower_, upper_;
  Pose palm_from_ = Pose::Identity(), palm_to_ = Pose::Identity();
  Eigen::VectorXd q_from_ = Eigen::VectorXd::Zero(16), q_to_ = Eigen::VectorXd::Zero(16);
  int unstable_steps_ = 0;
  double time_ = 0;
  std::function<void(double)> step_observer_;
  // The Panda's motion path (scenes with an arm).
  PalmIk ik_;
  JointMotionShaper shaper_;
  Vector7 q_arm_home_ = Vector7::Zero();
  std::optional<Vector7> arm_pending_;  // commanded, sent to the shaper by the next advance()
  double pending_time_scale_ = 1.0, planned_time_scale_ = 1.0;
  std::vector<Vector7> planned_;  // the joint targets of the planned free motion under way
  std::size_t planned_next_ = 0;
  RobotFaultReport fault_;
};

static_assert(check_simulator<MujocoSim>());
static_assert(backend_requirements::ReportsRobotFault<MujocoSim>);

}  // namespace codex::mujoco
