// The MuJoCo adapter against the Simulator concept's properties, and every shipped task file.
#include "offscreen_renderer.hpp"
#include "pipeline.hpp"
#include "training_plot.hpp"
#ifdef CODEX_HAS_VIDEO
#include "trial_video.hpp"
#endif

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "../support/kinematic_sim.hpp"
#include "../support/simulator_conformance.hpp"

namespace {

using namespace codex;
using namespace codex::mujoco;

std::vector<std::filesystem::path> json_files_in(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}
// The development tasks, and the held-out suite, which the tests only check as files
// (they load, their scene compiles, their mechanism moves when pushed): nothing here runs the
// method on them.
std::vector<std::filesystem::path> task_files() { return json_files_in(CODEX_MUJOCO_TASKS_DIR); }
std::vector<std::filesystem::path> held_out_task_files() {
  return json_files_in(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "held_out");
}
// The second held-out suite: checked as files only, like the first, and kept unseen by
// the method until its pre-registered run.
std::vector<std::filesystem::path> held_out_2_task_files() {
  return json_files_in(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "held_out_2");
}
// Every suite's files: the development tasks, then the first and the second held-out suites.
std::vector<std::filesystem::path> every_task_file() {
  auto files = task_files();
  for (const auto& suite : {held_out_task_files(), held_out_2_task_files()})
    files.insert(files.end(), suite.begin(), suite.end());
  return files;
}

struct Scene {
  TaskSpec task;
  LeapHand hand;
  std::shared_ptr<const MujocoModel> model;
  explicit Scene(const std::filesystem::path& file, SceneRobot robot = SceneRobot::kFloatingHand)
      : task(load_task(file)) {
    model = MujocoModel::from_string(scene_mjcf(hand, task, robot), task.mechanism.joint_name);
  }
};

}  // namespace
// The simulator with the hand on the Panda, as its own type for the conformance suite.
struct MujocoPandaSim : codex::mujoco::MujocoSim {
  using MujocoSim::MujocoSim;
};
namespace {

// An offscreen renderer, or null with the reason (a machine without EGL skips the render tests).
std::unique_ptr<OffscreenRenderer> make_renderer(const Scene& s, std::string& why) {
  try {
    return std::make_unique<OffscreenRenderer>(s.model->get());
  } catch (const Error& e) {
    why = e.what();
    return nullptr;
  }
}

// The task's simulator options without domain randomisation: the nominal physics, for tests that
// check it against closed forms.
MujocoSimOptions nominal_options(const TaskSpec& task) {
  MujocoSimOptions o = make_sim_options(task);
  o.randomisation = DomainRandomisation::none();
  return o;
}

std::filesystem::path spray_file() {
  return std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "spray_plant.json";
}

// A task file's scene compiles with the hand's 16 actuators, its name is its file's, and it leaves
// the method's choices (which finger presses, whether the grasp holds without it) to the
// pipeline. Returns the file's JSON for further checks.
nlohmann::json expect_loads_and_leaves_the_grasp_to_the_pipeline(const std::filesystem::path& f,
                                                                  const Scene& s) {
  EXPECT_EQ(s.model->get()->nu, 16);
  EXPECT_EQ(f.stem().string(), s.task.name);
  std::ifstream in(f);
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j.at("actuation").contains("fingers"));
  EXPECT_FALSE(j.at("actuation").contains("exclude_from_force_closure"));
  EXPECT_EQ(s.task.actuation.allowed_fingers, all_fingers<LeapHand>());
  EXPECT_EQ(s.task.force_closure_options, (std::vector<bool>{false, true}));
  return j;
}

TEST(MujocoTasks, SixTaskFilesLoadAndCompile) {
  const auto files = task_files();
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Scene s(f);
    // Not the development tasks' choice either.
    expect_loads_and_leaves_the_grasp_to_the_pipeline(f, s);
  }
}

// A held-out file describes the tool and the task, not the method's settings: which
// fingers act, whether force closure leaves the acting finger out and the reward's weights are the
// pipeline's to choose.
TEST(MujocoTasks, HeldOutTaskFilesLoadCompileAndDescribeOnlyTheTool) {
  const auto files = held_out_task_files();
  ASSERT_GE(files.size(), 6u);
  int meshes = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Scene s(f);
    const auto j = expect_loads_and_leaves_the_grasp_to_the_pipeline(f, s);
    EXPECT_FALSE(j.contains("reward"));
    bool has_mesh = false;
    for (const auto& part : j.at("object").at("parts"))
      has_mesh = has_mesh || part.at("shape") == "mesh";
    meshes += has_mesh;
  }
  EXPECT_GE(meshes, 2);
}

// The second suite describes the tool and the task only, as the first, and starts as the
// development tasks do: uniformly over 20 x 20 cm and +-45 degrees, with the default physics
// randomisation (no "randomisation" field, so +-20 % of mass, friction, spring and servo gains).
TEST(MujocoTasks, SecondHeldOutSuiteDescribesOnlyTheToolAndStartsAsTheDevelopmentTasks) {
  const auto files = held_out_2_task_files();
  ASSERT_EQ(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Scene s(f);
    const auto j = expect_loads_and_leaves_the_grasp_to_the_pipeline(f, s);
    EXPECT_FALSE(j.contains("reward"));
    EXPECT_FALSE(j.contains("randomisation"));
    EXPECT_DOUBLE_EQ(s.task.start_region_m.x(), 0.2);
    EXPECT_DOUBLE_EQ(s.task.start_region_m.y(), 0.2);
    EXPECT_NEAR(s.task.start_yaw_range_rad, std::numbers::pi / 4, 1e-12);
    EXPECT_TRUE(s.task.randomisation.any());
  }
}

// Every tool stands where its file puts it: untouched for 2 s (the hand at its home pose, the
// nominal physics) it moves less than 5 mm and tips less than 2 degrees. (A narrower grip of
// squirt_boat toppled by 65 degrees; it was widened before the suite was committed.)
TEST(MujocoTasks, EveryToolRestsUntouchedOnTheTable) {
  for (const auto& f : every_task_file()) {
    SCOPED_TRACE(f.string());
    Scene s(f);
    MujocoSim sim(s.model, nominal_options(s.task));
    sim.reset(s.task.T_world_object_start, 0);
    for (int k = 0; k < 40; ++k) sim.advance(0.05);
    const Pose T = sim.object_pose();
    EXPECT_LT((T.translation() - s.task.T_world_object_start.translation()).norm(), 0.005);
    const Vector3 up0 = s.task.T_world_object_start.linear().col(2), up = T.linear().col(2);
    EXPECT_LT(std::atan2(up0.cross(up).norm(), up0.dot(up)), 2.0 * std::numbers::pi / 180);
  }
}

// Pushing the mechanism's actuation point along d_act (and the object's body the other way, so the
// object stays put) with 1.25 times the force the task says it needs holds it past its threshold,
// with 0.8 times that force short of it, and without a push it stays at rest: the spring derived
// from actuation.force_n (or given as a stiffness) is the one the scene has.
TEST(MujocoTasks, EachMechanismNeedsItsForceAtTheActuationPoint) {
  for (const auto& f : every_task_file()) {
    SCOPED_TRACE(f.string());
    Scene s(f);
    const double needed = mechanism_force_at_threshold(s.task);
    ASSERT_GT(needed, 0.0);
    ASSERT_TRUE(std::isfinite(needed));
    if (s.task.actuation_force_n) {
      EXPECT_DOUBLE_EQ(needed, *s.task.actuation_force_n);
    }
    for (double fraction : {0.0, 0.8, 1.25}) {
      SCOPED_TRACE(fraction);
      MujocoSimOptions options = make_sim_options(s.task);
      options.randomisation = DomainRandomisation::none();
      MujocoSim sim(s.model, options);
      sim.reset(s.task.T_world_object_start, 1);
      mjData* d = sim.data();
      for (int step = 0; step < 1500; ++step) {
        mju_zero(d->qfrc_applied, sim.m()->nv);
        if (fraction > 0) {
          const Pose T = sim.object_pose();
          // At p_act as it is at rest in the object's frame: the moment arm the spring was
          // derived with.
          const int mb = sim.model().mechanism_body;
          Vector3 force = fraction * needed * (T.linear() * s.task.actuation.d_act_object),
                  torque = Vector3::Zero(), point = T * s.task.actuation.p_act_object;
          mj_applyFT(sim.m(), d, force.data(), torque.data(), point.data(), mb, d->qfrc_applied);
          force = -force;
          mj_applyFT(sim.m(), d, force.data(), torque.data(), point.data(),
                     sim.model().object_body, d->qfrc_applied);
        }
        mj_step(sim.m(), d);
      }
      const double x = sim.mechanism_displacement(), thr = s.task.reward.actuation_threshold;
      if (fraction == 0.0) {
        EXPECT_LT(std::abs(x), 0.2 * thr);
      } else if (fraction < 1.0) {
        EXPECT_LT(x, thr);
      } else {
        EXPECT_GT(x, thr);
      }
      EXPECT_EQ(sim.unstable_steps(), 0);
    }
  }
}

// The error parsing a task file's JSON gives, or "" when it parses.
std::string task_error(const nlohmann::json& j) {
  try {
    parse_task(j.dump(), "t.json");
  } catch (const Error& e) {
    return std::string(e.what());
  }
  return std::string();
}

// actuation.force_n sets the spring (k = F x moment arm / threshold for the trigger's hinge) and
// the press's commanded force; giving both a force and a stiffness, or neither, is refused by name.
TEST(TaskFile, AMechanismIsGivenByItsForceOrItsStiffnessNotBoth) {
  std::ifstream in(spray_file());
  const nlohmann::json base = nlohmann::json::parse(in);
  const TaskSpec t = parse_task(base.dump(), "spray");
  ASSERT_TRUE(t.actuation_force_n.has_value());
  // The trigger: p_act - hinge = (0.006, 0, -0.02), d_act = -x, axis y: moment arm 0.02 m.
  EXPECT_NEAR(t.mechanism.stiffness, *t.actuation_force_n * 0.02 / 0.12, 1e-12);
  EXPECT_DOUBLE_EQ(t.reward.required_force_n, *t.actuation_force_n);
  EXPECT_DOUBLE_EQ(t.geometry.press_force_n, kPressForceMargin * *t.actuation_force_n);
  EXPECT_DOUBLE_EQ(t.geometry.servo_stiffness_nm_per_rad, t.simulation.kp);
  nlohmann::json both = base;
  both["object"]["mechanism"]["stiffness"] = 0.1;
  EXPECT_NE(task_error(both).find("object.mechanism.stiffness"), std::string::npos) << task_error(both);
  nlohmann::json neither = base;
  neither["actuation"].erase("force_n");
  EXPECT_NE(task_error(neither).find("actuation.force_n"), std::string::npos) << task_error(neither);
  nlohmann::json by_stiffness = neither;
  by_stiffness["object"]["mechanism"]["stiffness"] = 0.08;
  const TaskSpec k = parse_task(by_stiffness.dump(), "k");
  EXPECT_FALSE(k.actuation_force_n.has_value());
  EXPECT_NEAR(mechanism_force_at_threshold(k), 0.08 * 0.12 / 0.02, 1e-12);
  // A press that cannot turn the hinge (along its axis) cannot set the spring.
  nlohmann::json sideways = base;
  sideways["actuation"]["d_act"] = {0, 1, 0};
  EXPECT_NE(task_error(sideways).find("actuation.force_n"), std::string::npos) << task_error(sideways);
  nlohmann::json negative = base;
  negative["actuation"]["force_n"] = -1;
  EXPECT_NE(task_error(negative).find("actuation.force_n"), std::string::npos);
}

// start.region_m and yaw_range_deg are read into the task's start distribution; bad values are
// named; randomisation fractions too.
TEST(TaskFile, TheStartRegionAndTheRandomisationAreReadAndChecked) {
  std::ifstream in(spray_file());
  const nlohmann::json base = nlohmann::json::parse(in);
  const TaskSpec t = parse_task(base.dump(), "spray");
  EXPECT_EQ(t.start_region_m, Eigen::Vector2d(0.2, 0.2));
  EXPECT_NEAR(t.start_yaw_range_rad, M_PI / 4, 1e-15);
  EXPECT_EQ(t.start_distribution().region_m, t.start_region_m);
  EXPECT_DOUBLE_EQ(t.randomisation.object_mass, 0.2);
  const auto env = make_env_config(t, Pose::Identity());
  EXPECT_EQ(env.start_region_m, t.start_region_m);
  EXPECT_EQ(env.start_yaw_range_rad, t.start_yaw_range_rad);
  nlohmann::json j = base;
  j["start"]["region_m"] = {0.2, -0.1};
  EXPECT_NE(task_error(j).find("start.region_m"), std::string::npos);
  j = base;
  j["start"]["region_m"] = {0.2};
  EXPECT_NE(task_error(j).find("start.region_m"), std::string::npos);
  j = base;
  j["start"]["yaw_range_deg"] = 200;
  EXPECT_NE(task_error(j).find("start.yaw_range_deg"), std::string::npos);
  j = base;
  j["randomisation"] = {{"servo_gains", 1.5}};
  EXPECT_NE(task_error(j).find("randomisation.servo_gains"), std::string::npos);
  j = base;
  j["randomisation"] = {{"gravity", 0.1}};
  EXPECT_NE(task_error(j).find("randomisation.gravity"), std::string::npos);
  j = base;
  j["randomisation"] = {{"friction", 0}};
  EXPECT_EQ(parse_task(j.dump(), "t").randomisation.friction, 0.0);
  // A threshold far inside the mechanism's travel (a touch would count as a press).
  j = base;
  j["actuation"]["threshold"] = 1e-300;
  EXPECT_NE(task_error(j).find("'actuation.threshold' must be at least 10 % of the mechanism's "
                               "upper travel 0.4 (got 1e-300)"),
            std::string::npos)
      << task_error(j);
  j["actuation"]["threshold"] = 0.1 * base["object"]["mechanism"]["range"][1].get<double>();
  EXPECT_NO_THROW(parse_task(j.dump(), "t"));
}

// Each reset draws the episode's physics from its seed: the tool's mass and inertia, the hand's
// friction (its geoms only), the mechanism's spring and the hand servos' gains are the nominal
// model's times the factors; the same seed gives the same physics, and without randomisation the
// simulator steps the shared model itself.
TEST(MujocoSim, DomainRandomisationScalesTheEpisodesPhysicsFromItsSeed) {
  Scene s(spray_file());
  const mjModel* n = s.model->get();
  MujocoSimOptions options = make_sim_options(s.task);
  ASSERT_TRUE(options.randomisation.any());
  MujocoSim sim(s.model, options);
  EXPECT_NE(sim.m(), n);
  const MujocoModel& mm = sim.model();
  for (std::uint64_t seed : {3u, 4u}) {
    sim.reset(s.task.T_world_object_start, seed);
    const DomainScales k = draw_domain_scales(options.randomisation, seed);
    EXPECT_EQ(sim.domain_scales().object_mass, k.object_mass);
    const mjModel* r = sim.m();
    EXPECT_DOUBLE_EQ(r->body_mass[mm.object_body], n->body_mass[mm.object_body] * k.object_mass);
    EXPECT_DOUBLE_EQ(r->body_inertia[3 * mm.object_body + 2],
                     n->body_inertia[3 * mm.object_body + 2] * k.object_mass);
    EXPECT_DOUBLE_EQ(r->jnt_stiffness[mm.mechanism_joint],
                     n->jnt_stiffness[mm.mechanism_joint] * k.mechanism_stiffness);
    const int a = mm.actuator[5];
    EXPECT_DOUBLE_EQ(r->actuator_gainprm[mjNGAIN * a], n->actuator_gainprm[mjNGAIN * a] * k.servo_gains);
    EXPECT_DOUBLE_EQ(r->actuator_biasprm[mjNBIAS * a + 1],
                     n->actuator_biasprm[mjNBIAS * a + 1] * k.servo_gains);
    EXPECT_DOUBLE_EQ(r->actuator_biasprm[mjNBIAS * a + 2],
                     n->actuator_biasprm[mjNBIAS * a + 2] * k.servo_gains);
    int hand = 0, other = 0;
    for (int g = 0; g < n->ngeom; ++g) {
      bool on_hand = false;
      for (int b = n->geom_bodyid[g]; b > 0; b = n->body_parentid[b]) on_hand |= b == mm.palm_body;
      if (on_hand) {
        ++hand;
        EXPECT_DOUBLE_EQ(r->geom_friction[3 * g], n->geom_friction[3 * g] * k.friction);
      } else {
        ++other;
        EXPECT_EQ(r->geom_friction[3 * g], n->geom_friction[3 * g]);
      }
    }
    EXPECT_GT(hand, 10);
    EXPECT_GT(other, 3);
  }
  sim.reset(s.task.T_world_object_start, 3);
  const double mass3 = sim.m()->body_mass[mm.object_body];
  sim.reset(s.task.T_world_object_start, 4);
  EXPECT_NE(sim.m()->body_mass[mm.object_body], mass3);
  sim.reset(s.task.T_world_object_start, 3);
  EXPECT_EQ(sim.m()->body_mass[mm.object_body], mass3);
  // The shared model is never changed.
  EXPECT_NEAR(n->body_mass[mm.object_body], s.task.object_mass_kg, 1e-9);
  options.randomisation = DomainRandomisation::none();
  const MujocoSim plain(s.model, options);
  EXPECT_EQ(plain.m(), n);
}

TEST(MujocoSim, ResetIsDeterministicForASeed) {
  Scene s(spray_file());
  const auto run = [&](std::uint64_t seed) {
    MujocoSim sim(s.model, make_sim_options(s.task));
    sim.reset(s.task.T_world_object_start, seed);
    sim.command(sim.palm_pose(), Eigen::VectorXd::Constant(16, 0.3));
    sim.advance(0.3);
    return std::vector<double>(sim.data()->qpos, sim.data()->qpos + sim.m()->nq);
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));  // the seed perturbs the hand's start joints
}

TEST(MujocoSim, FollowsPalmAndJointTargets) {
  Scene s(spray_file());
  MujocoSim sim(s.model, make_sim_options(s.task));
  Pose away = s.task.T_world_object_start;  // the object out of the hand's way: free-space motion
  away.translation().x() += 0.3;
  sim.reset(away, 1);
  Pose target = sim.palm_pose();
  target.translation() += Vector3(0.05, -0.03, 0.02);
  target.linear() =
      Eigen::AngleAxisd(0.4, Vector3(0, 1, 1).normalized()).toRotationMatrix() * target.linear();
  Eigen::VectorXd q = 0.5 * (s.hand.tree().lower_limits() + s.hand.tree().upper_limits());
  for (int k = 1; k <= 20; ++k) {  // a 1 s ramp at 20 Hz, then hold for 0.5 s
    sim.command(interpolate(sim.palm_pose(), target, 1.0 / (21 - k)), q);
    sim.advance(0.05);
  }
  sim.command(target, q);
  sim.advance(0.5);
  const PoseDistance e = pose_distance(sim.palm_pose(), target);
  EXPECT_LT(e.translation, 0.005);
  EXPECT_LT(e.angle, 0.03);
  EXPECT_LT((sim.joint_positions() - q).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_THROW(sim.command(target, Eigen::VectorXd::Zero(15)), Error);
  EXPECT_THROW(sim.advance(-1), Error);
}

TEST(MujocoSim, PlacePosesTheSceneAndHoldsIt) {
  Scene s(spray_file());
  MujocoSim sim(s.model, make_sim_options(s.task));
  const Pose object = s.task.T_world_object_start;
  Pose palm = make_sim_options(s.task).T_world_palm_home;
  palm.translation() += Vector3(0.03, 0.02, 0.05);  // clear of the object
  palm.linear() = Eigen::AngleAxisd(0.3, Vector3::UnitX()).toRotationMatrix() * palm.linear();
  Eigen::VectorXd q = 0.3 * s.hand.tree().lower_limits() + 0.7 * s.hand.tree().upper_limits();
  sim.place(object, palm, q);
  EXPECT_LT(pose_distance(sim.palm_pose(), palm).translation, 1e-12);
  EXPECT_LT(pose_distance(sim.palm_pose(), palm).angle, 1e-9);
  EXPECT_LT(pose_distance(sim.object_pose(), object).translation, 1e-12);
  EXPECT_LT((sim.joint_positions() - q).cwiseAbs().maxCoeff(), 1e-12);
  sim.advance(0.2);  // the targets are the placed pose: it stays
  EXPECT_LT(pose_distance(sim.palm_pose(), palm).translation, 0.005);
  EXPECT_LT((sim.joint_positions() - q).cwiseAbs().maxCoeff(), 0.03);
  Eigen::VectorXd beyond = q;
  beyond(0) = s.hand.tree().upper_limits()(0) + 1.0;
  sim.place(object, palm, beyond);
  EXPECT_EQ(sim.joint_positions()(0), s.hand.tree().upper_limits()(0));
  EXPECT_THROW(sim.place(object, palm, Eigen::VectorXd::Zero(15)), Error);
}

TEST(MujocoSim, ContactForcesOfARestingObjectBalanceItsWeight) {
  Scene s(spray_file());
  MujocoSim sim(s.model, nominal_options(s.task));
  sim.reset(s.task.T_world_object_start, 1);
  sim.advance(0.5);
  const double weight = (s.task.object_mass_kg + s.task.mechanism.mass_kg) * 9.81;
  const Vector3 table_on_object = sim.contact_force_between(0, sim.model().object_body);
  EXPECT_NEAR(table_on_object.z(), weight, 0.02 * weight);
  EXPECT_LT(table_on_object.head<2>().norm(), 0.01 * weight);
  EXPECT_EQ(sim.contact_force_between(sim.model().object_body, 0), -table_on_object);
  for (int f = 0; f < 4; ++f)  // the hand is far above: no fingertip touches anything
    EXPECT_EQ(sim.fingertip_force(static_cast<LeapFinger>(f)), Vector3::Zero());
  // At rest on the table it stays where it was put.
  EXPECT_LT(pose_distance(sim.object_pose(), s.task.T_world_object_start).translation, 1e-3);
}

// Friction sticks as force closure assumes: the scene's impratio is MuJoCo Menagerie's LEAP value
// unless the task file sets simulation.impratio.
TEST(MujocoTasks, TheSceneUsesTheTasksImpratio) {
  Scene s(spray_file());
  EXPECT_EQ(s.model->get()->opt.impratio, 10.0);
  EXPECT_EQ(s.model->get()->opt.cone, mjCONE_ELLIPTIC);
  auto json = nlohmann::json::parse(io::read_text_file(spray_file(), "task file"));
  json["simulation"] = {{"impratio", 2.5}};
  const TaskSpec t = parse_task(json.dump(), "edited");
  EXPECT_EQ(MujocoModel::from_string(scene_mjcf(s.hand, t), t.mechanism.joint_name)->get()->opt.impratio,
            2.5);
  json["simulation"] = {{"impratio", 0}};
  EXPECT_THROW(parse_task(json.dump(), "edited"), Error);
}

// One friction coefficient: every contact of the hand with the tool has exactly the
// task's contact_friction, which is also the mu of synthesis's force-closure cones; a task file's
// object.friction sets both, and the old simulator-only key is refused with the reason.
TEST(MujocoTasks, TheHandsContactsUseTheFrictionSynthesisAssumes) {
  auto json = nlohmann::json::parse(io::read_text_file(spray_file(), "task file"));
  for (const double mu : {0.5, 0.8}) {
    if (mu != 0.5) json["object"]["friction"] = mu;
    const TaskSpec t = parse_task(json.dump(), "edited");
    EXPECT_EQ(t.contact_friction, mu);
    EXPECT_EQ(grasp_synthesis_options(t, GraspSettings{}).problem.friction.mu, mu);
    // The settings' solver reaches synthesis: codex's in its fast setting (use_fast_codex_sqp).
    GraspSettings fast;
    fast.solver = SynthesisSolver::kCodexSqp;
    const SynthesisOptions so = grasp_synthesis_options(t, fast);
    EXPECT_EQ(so.solver, SynthesisSolver::kCodexSqp);
    EXPECT_TRUE(so.sqp_step_regularisation);
    EXPECT_EQ(so.problem.l_star_smoothing, 3e-3);
    EXPECT_EQ(so.sqp_polish_evaluations, 75);
    EXPECT_EQ(so.problem.friction.mu, mu);
    EXPECT_EQ(grasp_synthesis_options(t, GraspSettings{}).solver, SynthesisSolver::kNloptSlsqp);
    const LeapHand hand;
    const auto model = MujocoModel::from_string(scene_mjcf(hand, t), t.mechanism.joint_name);
    MujocoSim sim(model, nominal_options(t));
    // The hand closed around the bottle at its start: the palm at the bottle's side, fingers
    // curled, so that fingertips and links overlap the body and the trigger.
    const Pose T_obj = t.T_world_object_start;
    int hand_object_contacts = 0;
    const mjModel* m = model->get();
    for (double dz : {0.0, 0.02, 0.04, 0.06, 0.08}) {
      Eigen::VectorXd q = Eigen::VectorXd::Constant(16, 0.6);
      const Pose T_palm = T_obj * make_pose<double>(Matrix3::Identity(), Vector3(-0.02, 0, dz));
      sim.place(T_obj, T_palm, q);
      const mjData* d = sim.data();
      for (int i = 0; i < d->ncon; ++i) {
        const mjContact& c = d->contact[i];
        const int b1 = m->body_rootid[m->geom_bodyid[c.geom1]],
                  b2 = m->body_rootid[m->geom_bodyid[c.geom2]];
        const int hand_root = m->body_rootid[model->palm_body];
        const int object_root = m->body_rootid[model->object_body];
        const bool hand1 = b1 == hand_root, hand2 = b2 == hand_root;
        if (hand1 == hand2) continue;  // not a hand contact
        const int other = hand1 ? b2 : b1;
        if (other == object_root) ++hand_object_contacts;
        EXPECT_DOUBLE_EQ(c.friction[0], mu) << "contact " << i << " at palm height " << dz;
        EXPECT_DOUBLE_EQ(c.friction[1], mu);
      }
    }
    EXPECT_GT(hand_object_contacts, 0) << "the test placed no hand on the bottle";
  }
  json["simulation"] = {{"fingertip_friction", 1.0}};
  try {
    parse_task(json.dump(), "edited");
    ADD_FAILURE() << "accepted simulation.fingertip_friction";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("object.friction"), std::string::npos) << e.what();
  }
  json = nlohmann::json::parse(io::read_text_file(spray_file(), "task file"));
  json["object"]["friction"] = 0;
  EXPECT_THROW(parse_task(json.dump(), "edited"), Error);
}

// The arm's scene: every task's scene with --robot panda has the seven Panda joints (the Panda's
// limits) and the sixteen LEAP joints, all actuated; the model's base and mount are the ones asked
// for; and the model's kinematics are the library's: the simulated palm is where PandaArm's forward
// kinematics puts it, for random arm configurations.
TEST(MujocoArm, EveryTasksSceneHasTheSevenPandaAndSixteenLeapJointsActuated) {
  const LeapHand hand;
  for (const auto& file : every_task_file()) {
    const TaskSpec t = load_task(file);
    const auto model =
        MujocoModel::from_string(scene_mjcf(hand, t, SceneRobot::kPanda), t.mechanism.joint_name);
    const mjModel* m = model->get();
    ASSERT_TRUE(model->has_arm) << file;
    EXPECT_EQ(m->nu, 7 + 16) << file;
    for (int i = 0; i < 7; ++i) {
      const int j = model->id(mjOBJ_JOINT, "panda_joint" + std::to_string(i + 1));
      EXPECT_EQ(m->jnt_type[j], mjJNT_HINGE);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], PandaLimits::kQMin[static_cast<std::size_t>(i)]);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], PandaLimits::kQMax[static_cast<std::size_t>(i)]);
      EXPECT_EQ(m->actuator_trnid[2 * model->arm_actuator[static_cast<std::size_t>(i)]], j);
    }
    for (int k = 0; k < 16; ++k)
      EXPECT_EQ(m->actuator_trnid[2 * model->actuator[static_cast<std::size_t>(k)]],
                model->id(mjOBJ_JOINT, "leap_j" + std::to_string(k)));
    EXPECT_LT(pose_distance(model->arm_mount.T_world_base, PalmIkOptions{}.T_world_base).translation,
              1e-9);
    EXPECT_LT(pose_distance(model->arm_mount.T_flange_palm, leap_palm_on_panda_flange()).angle,
              1e-9);
    // The floating scene of the same task has no arm.
    EXPECT_FALSE(MujocoModel::from_string(scene_mjcf(hand, t), t.mechanism.joint_name)->has_arm);
  }
  // MuJoCo's kinematics of the generated arm equal PandaArm's.
  Scene s(spray_file(), SceneRobot::kPanda);
  MujocoSim sim(s.model, make_sim_options(s.task));
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(0, 1);
  mjData* d = sim.data();
  for (int trial = 0; trial < 5; ++trial) {
    Vector7 q;
    for (int i = 0; i < 7; ++i)
      q(i) = PandaLimits::kQMin[static_cast<std::size_t>(i)] +
             u(gen) * (PandaLimits::kQMax[static_cast<std::size_t>(i)] -
                       PandaLimits::kQMin[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 7; ++i) d->qpos[s.model->arm_qpos[static_cast<std::size_t>(i)]] = q(i);
    mj_forward(s.model->get(), d);
    const PoseDistance e = pose_distance(sim.palm_pose(), sim.arm_ik().palm_pose(q));
    EXPECT_LT(e.translation, 1e-9) << trial;
    EXPECT_LT(e.angle, 1e-9) << trial;
  }
}

// The arm holds still at home (impedance plus the gravity compensation the Panda does itself), and
// a palm path streamed at 20 Hz is followed through IK and the jerk-limited motion: the palm ends
// at the last target, the arm within its limits, with no fault.
TEST(MujocoArm, FollowsAPalmPathThroughTheArmsMotionPath) {
  Scene s(spray_file(), SceneRobot::kPanda);
  MujocoSim sim(s.model, make_sim_options(s.task));
  sim.reset(s.task.T_world_object_start, 1);
  const Pose home = sim.palm_pose();
  EXPECT_LT(pose_distance(home, make_sim_options(s.task).T_world_palm_home).translation, 1e-3);
  const Eigen::VectorXd q_hand = sim.joint_positions();
  for (int k = 0; k < 20; ++k) {
    sim.command(home, q_hand);
    sim.advance(0.05);
  }
  EXPECT_LT(pose_distance(sim.palm_pose(), home).translation, 2e-3);
  Pose goal = home;
  goal.translation() += Vector3(0.08, -0.10, -0.06);
  goal.linear() = Eigen::AngleAxisd(0.5, Vector3::UnitZ()).toRotationMatrix() * home.linear();
  for (int k = 1; k <= 40; ++k) {
    sim.command(interpolate(home, goal, std::min(1.0, k / 30.0)), q_hand);
    sim.advance(0.05);
  }
  // The wrist's joint impedance (50 N·m/rad, 15 N·m·s/rad) settles with a 0.3 s time constant.
  for (int k = 0; k < 20; ++k) {
    sim.command(goal, q_hand);
    sim.advance(0.05);
  }
  EXPECT_FALSE(sim.robot_fault().any()) << sim.robot_fault().detail;
  EXPECT_LT(pose_distance(sim.palm_pose(), goal).translation, 5e-3);
  EXPECT_LT(pose_distance(sim.palm_pose(), goal).angle, 0.03);
  const Vector7 q = sim.arm_joint_positions();
  for (int i = 0; i < 7; ++i) {
    EXPECT_GE(q(i), PandaLimits::kQMin[static_cast<std::size_t>(i)] - 1e-3);
    EXPECT_LE(q(i), PandaLimits::kQMax[static_cast<std::size_t>(i)] + 1e-3);
  }
  EXPECT_EQ(sim.unstable_steps(), 0);
}

// A target beyond the arm's reach, and the arm driven into the table, each end the episode as a
// robot fault with its reason; reset clears it; the executor stops commanding at the fault and the
// episode is a failure that earns 0.
TEST(MujocoArm, UnreachableTargetsAndTableCollisionsAreFaultsWithTheirReason) {
  Scene s(spray_file(), SceneRobot::kPanda);
  MujocoSim sim(s.model, make_sim_options(s.task));
  sim.reset(s.task.T_world_object_start, 1);
  const Eigen::VectorXd q_hand = sim.joint_positions();
  Pose far = sim.palm_pose();
  far.translation() += Vector3(1.5, 0, 0);
  sim.command(far, q_hand);
  sim.advance(0.05);
  EXPECT_EQ(sim.robot_fault().kind, RobotFault::kUnreachable);
  EXPECT_NE(sim.robot_fault().detail.find("reaches"), std::string::npos) << sim.robot_fault().detail;

  sim.reset(s.task.T_world_object_start, 1);
  EXPECT_FALSE(sim.robot_fault().any());
  // An arm configuration with a link in the table (the first of a seeded search): the next step
  // reports the collision, naming the link and the table.
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(0, 1);
  const mjModel* m = s.model->get();
  mjData* d = sim.data();
  bool found = false;
  for (int trial = 0; trial < 2000 && !found; ++trial) {
    for (int i = 0; i < 7; ++i) {
      const auto k = static_cast<std::size_t>(i);
      d->qpos[s.model->arm_qpos[k]] =
          PandaLimits::kQMin[k] + u(gen) * (PandaLimits::kQMax[k] - PandaLimits::kQMin[k]);
    }
    mj_forward(m, d);
    for (int c = 0; c < d->ncon && !found; ++c) {
      const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
      found = (s.model->is_arm_body(b1) && b2 == 0) || (s.model->is_arm_body(b2) && b1 == 0);
    }
  }
  ASSERT_TRUE(found);
  EXPECT_FALSE(sim.robot_fault().any());
  sim.advance(0.002);
  ASSERT_EQ(sim.robot_fault().kind, RobotFault::kCollision) << sim.robot_fault().detail;
  EXPECT_NE(sim.robot_fault().detail.find("panda_link"), std::string::npos)
      << sim.robot_fault().detail;
  EXPECT_NE(sim.robot_fault().detail.find("table"), std::string::npos) << sim.robot_fault().detail;
  // The hand on the table is not a fault: the palm lowered until the fingers rest on it.
  sim.reset(s.task.T_world_object_start, 1);
  const Pose above = sim.palm_pose();
  Pose beside = above;
  beside.translation() += Vector3(0, -0.15, -0.27);  // fingertips 2-3 cm into the table
  const Eigen::VectorXd q_open = sim.joint_positions();
  for (int k = 1; k <= 50; ++k) {
    sim.command(interpolate(above, beside, std::min(1.0, k / 40.0)), q_open);
    sim.advance(0.05);
  }
  EXPECT_FALSE(sim.robot_fault().any()) << sim.robot_fault().detail;
  EXPECT_LT(sim.palm_pose().translation().z(), 0.06);

  // An episode whose goal is out of reach: the executor stops at the fault.
  const LeapHand hand;
  const auto primitive = make_primitive(hand, s.task);
  PrimitiveCandidate c;
  c.T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.25));
  c.q = Eigen::VectorXd::Zero(16);
  PrimitiveTask task;
  task.T_world_object_goal = make_pose<double>(Matrix3::Identity(), Vector3(1.5, 0, 0.3));
  sim.reset(s.task.T_world_object_start, 1);
  const auto planned = primitive.plan(c, PrimitiveParameters{}, s.task.T_world_object_start,
                                      sim.palm_pose(), sim.joint_positions());
  const EpisodeResult r = execute_primitive(sim, primitive, c, PrimitiveParameters{}, task);
  // Towards the edge of the workspace the stretched arm's IK fails first (near the singularity),
  // or the target leaves the reach: either is the episode's reason.
  EXPECT_TRUE(r.reward.robot_fault == RobotFault::kUnreachable ||
              r.reward.robot_fault == RobotFault::kIk)
      << robot_fault_name(r.reward.robot_fault) << ": " << r.measurements.robot_fault.detail;
  EXPECT_EQ(r.reward.robot_fault, r.measurements.robot_fault.kind);
  EXPECT_FALSE(r.reward.success);
  EXPECT_EQ(r.reward.reward, 0.0);
  EXPECT_GE(r.targets.size(), planned.size());  // the grasp ran; the carry stopped at the fault
  EXPECT_LT(r.targets.size(), planned.size() + 40);
  // The floating hand goes anywhere: no fault, whatever the target.
  Scene floating(spray_file());
  MujocoSim free_sim(floating.model, make_sim_options(floating.task));
  free_sim.reset(floating.task.T_world_object_start, 1);
  free_sim.command(far, q_hand);
  free_sim.advance(0.05);
  EXPECT_FALSE(free_sim.robot_fault().any());
}

// A task whose bottle is a mesh file: the scene collides it as the convex pieces of its
// decomposition (mesh geoms; the lathed bottle is convex, so one piece), and the object rests on
// the table on them, its weight balanced by the table, where it was put.
TEST(MujocoTasks, AMeshObjectRestsOnItsConvexPieces) {
  Scene s(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "spray_plant_mesh.json");
  ASSERT_EQ(s.task.body_parts.front().kind, ShapeKind::kMesh);
  int mesh_geoms = 0;
  const mjModel* m = s.model->get();
  for (int g = 0; g < m->ngeom; ++g) mesh_geoms += m->geom_type[g] == mjGEOM_MESH;
  EXPECT_GE(mesh_geoms, 1);
  EXPECT_EQ(m->nmesh, mesh_geoms);
  MujocoSim sim(s.model, nominal_options(s.task));
  sim.reset(s.task.T_world_object_start, 1);
  sim.advance(0.5);
  const double weight = (s.task.object_mass_kg + s.task.mechanism.mass_kg) * 9.81;
  EXPECT_NEAR(sim.contact_force_between(0, sim.model().object_body).z(), weight, 0.02 * weight);
  EXPECT_LT(pose_distance(sim.object_pose(), s.task.T_world_object_start).translation, 2e-3);
  EXPECT_EQ(sim.unstable_steps(), 0);
}

// The success test on scripted states: the object placed where the task's function acts (the
// anchor: p_fnc aimed at p_tgt, mid-range) with its mechanism pressed passes; unpressed, or
// pressed while turned away from the target, does not, however close it is to the searched T*.
TEST(MujocoSim, SuccessTestOnScriptedStates) {
  Scene s(spray_file());
  const Pose aimed = goal_anchor(s.task, GoalSearchSettings{});
  ASSERT_TRUE(check_function(functional_success(s.task), aimed).achieved);
  Pose turned = aimed;
  turned.linear() = Eigen::AngleAxisd(1.0, Vector3::UnitZ()).toRotationMatrix() * aimed.linear();
  ASSERT_FALSE(check_function(functional_success(s.task), turned).achieved);
  const Pose goal = aimed;  // the searched T*, for the secondary column
  const RewardParams rp = make_reward_params(s.task, goal);
  const auto judge = [&](const Pose& where, double mechanism) {
    MujocoSim sim(s.model, make_sim_options(s.task));
    sim.reset(where, 0);
    sim.data()->qpos[sim.model().mechanism_qpos] = mechanism;
    mj_forward(sim.m(), sim.data());
    EpisodeMeasurements m;
    m.T_world_object_goal = goal;
    m.T_world_object_end = m.T_world_object_at_actuation = sim.object_pose();
    m.mechanism_displacement = sim.mechanism_displacement();
    m.passed_threshold = m.mechanism_displacement >= rp.actuation_threshold;
    return primitive_reward(m, rp);
  };
  const double pressed = 1.5 * s.task.reward.actuation_threshold;
  EXPECT_TRUE(judge(aimed, pressed).success);
  EXPECT_FALSE(judge(aimed, 0.0).success);
  EXPECT_TRUE(judge(aimed, 0.0).correct_movement);
  const auto away = judge(turned, pressed);
  EXPECT_FALSE(away.success);
  EXPECT_FALSE(away.correct_movement);
  EXPECT_TRUE(away.correct_actuation);
  EXPECT_FALSE(away.reached_goal_pose);
}

TEST(MujocoModel, ErrorsThrowInsteadOfExiting) {
  EXPECT_THROW(MujocoModel::from_string("<mujoco><worldbody><geom type=\"nonsense\"/>", "x"),
               Error);
  EXPECT_THROW(MujocoModel::from_file("/nonexistent/model.xml", "x"), Error);
  // A valid model without the adapter's names is refused by name.
  try {
    MujocoModel::from_string("<mujoco><worldbody><geom size=\"0.1\"/></worldbody></mujoco>", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("palm_lower"), std::string::npos) << e.what();
  }
}

TEST(TaskFile, ErrorsNameTheField) {
  std::ifstream in(spray_file());
  std::stringstream buffer;
  buffer << in.rdbuf();
  const auto good = nlohmann::json::parse(buffer.str());
  const auto expect_field = [&](nlohmann::json j, const std::string& field) {
    try {
      parse_task(j.dump(), "edited.json");
      FAIL() << "accepted a bad " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + field + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("edited.json"), std::string::npos) << e.what();
    }
  };
  auto j = good;
  j["object"]["mechanism"].erase("joint");
  expect_field(j, "object.mechanism.joint");
  j = good;
  j["object"]["parts"][1]["shape"] = "torus";
  expect_field(j, "object.parts[1].shape");
  j = good;
  j["actuation"]["d_act"] = {0, 0, 0};
  expect_field(j, "actuation.d_act");
  j = good;
  j["actuation"]["fingers"] = {"index", "pinky"};
  expect_field(j, "actuation.fingers[1]");
  j = good;
  j["start"]["pos"] = {0, 0, 0.05};  // floating above the table
  expect_field(j, "start.pos");
  j = good;
  j["object"]["mass_kg"] = -1;
  expect_field(j, "object.mass_kg");
  j = good;
  j["actuation"]["press_start_fraction"] = 1.5;
  expect_field(j, "actuation.press_start_fraction");
  j = good;
  j["actuation"]["press_depth_m"] = 0.0;
  expect_field(j, "actuation.press_depth_m");
  j = good;
  j["actuation"]["exclude_from_force_closure"] = "yes";
  expect_field(j, "actuation.exclude_from_force_closure");
  j = good;
  j["reward"] = {{"w_force", -1.0}};
  expect_field(j, "reward.w_force");
  j = good;
  j["reward"] = {{"alignment_scale_m", "wide"}};
  expect_field(j, "reward.alignment_scale_m");
  // A name becomes a folder under --out: nothing that could leave it.
  for (const char* name : {"..", ".", "a/b", "", "spray plant", "..\\x"}) {
    j = good;
    j["name"] = name;
    expect_field(j, "name");
  }
  EXPECT_THROW(parse_task("{\"name\": ", "broken.json"), Error);
}

// The task's fingerprint sees every value and ignores formatting, so a run folder can be tied to
// one version of its task file.
TEST(TaskFile, FingerprintFollowsTheContent) {
  std::ifstream in(spray_file());
  std::stringstream buffer;
  buffer << in.rdbuf();
  const auto good = nlohmann::json::parse(buffer.str());
  const TaskSpec a = parse_task(good.dump(), "a.json"), b = parse_task(good.dump(4), "b.json");
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  auto j = good;
  j["start"]["yaw_deg"] = 3;
  EXPECT_NE(parse_task(j.dump(), "c.json").fingerprint, a.fingerprint);
}

TEST(Png, EncodesAnImageLibpngReadsBackExactly) {
  const int w = 5, h = 3;
  std::vector<unsigned char> rgb(w * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<unsigned char>(i * 7);
  const std::string png = encode_png(rgb, w, h);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const RgbImage back = decode_png(png);
  EXPECT_EQ(back.width, w);
  EXPECT_EQ(back.height, h);
  EXPECT_EQ(back.rgb, rgb);  // lossless, top row first
  EXPECT_THROW(encode_png(rgb, w + 1, h), Error);
  EXPECT_THROW(decode_png("not a png"), Error);
  EXPECT_THROW(decode_png(png.substr(0, png.size() / 2)), Error);
}

TEST(OffscreenRenderer, RendersTheSceneHeadless) {
  Scene s(spray_file());
  std::string no_egl;
  const auto renderer = make_renderer(s, no_egl);
  if (!renderer) GTEST_SKIP() << "no EGL on this machine: " << no_egl;
  MujocoSim sim(s.model, make_sim_options(s.task));
  sim.reset(s.task.T_world_object_start, 0);
  const auto image = renderer->render(sim.data(), {});
  ASSERT_EQ(image.size(), std::size_t(640 * 480 * 3));
  // Not one flat colour: the table, the object and the background all show.
  std::set<int> colours;
  for (std::size_t i = 0; i < image.size(); i += 3 * 97)
    colours.insert(image[i] << 16 | image[i + 1] << 8 | image[i + 2]);
  EXPECT_GT(colours.size(), 20u);
  // The sky (top row) is darker than the lit table (bottom row).
  const auto brightness = [&](int row) {
    double sum = 0;
    for (int x = 0; x < 640 * 3; ++x) sum += image[row * 640 * 3 + x];
    return sum;
  };
  EXPECT_LT(brightness(0), brightness(479));
}

TEST(Pipeline, GoalPoseAimsTheFunctionAtTheTarget) {
  const TaskSpec task = load_task(spray_file());
  GoalSearchSettings gs;
  const auto goal = search_goal_pose(task, gs);
  EXPECT_GT(goal.terms.score, goal.anchor_terms.score - 1e-12);
  EXPECT_LT(goal.terms.aim_rad, 0.3);
  EXPECT_EQ(goal.terms.height_m, 0.0);  // the object is held clear of the table
  EXPECT_EQ(goal.terms.standoff_m, 0.0);
}

TEST(Pipeline, EvaluationDoesNotDependOnTheThreadCount) {
  Scene s(spray_file());
  const GraspMoveActuatePrimitive primitive(s.hand);
  PrimitiveCandidate c;
  c.T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(-0.1, 0, 0.1));
  const auto starts = trial_start_poses(s.task, 3, 4);
  std::vector<Trial> trials;
  for (const auto& p : starts) trials.push_back({p, 0, Eigen::VectorXd::Zero(38)});
  const Pose goal = s.task.T_world_object_start;
  const auto a = evaluate(simulator_factory(s.model, s.task), s.task, primitive, {c}, goal, trials, 1);
  const auto b = evaluate(simulator_factory(s.model, s.task), s.task, primitive, {c}, goal, trials, 2);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(a[i].measurements.T_world_object_end.matrix(),
              b[i].measurements.T_world_object_end.matrix());
}

// A trial run with a step observer (how videos are filmed) ends exactly as the same trial without.
TEST(MujocoSim, AStepObserverSeesEveryPhysicsStepAndChangesNothing) {
  Scene s(spray_file());
  const GraspMoveActuatePrimitive primitive(s.hand);
  PrimitiveCandidate c;
  c.T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(-0.1, 0, 0.1));
  c.q = Eigen::VectorXd::Constant(16, 0.3);
  const Pose start = trial_start_poses(s.task, 1, 9)[0];
  const auto run = [&](bool observe, long& calls, double& last_t) {
    MujocoSim sim(s.model, make_sim_options(s.task));
    sim.reset(start, 1000);
    if (observe)
      sim.set_step_observer([&](double t) {
        EXPECT_GT(t, last_t);
        last_t = t;
        ++calls;
      });
    const auto r = execute_primitive(sim, primitive, c, {}, make_primitive_task(s.task, start),
                                     make_reward_params(s.task, start));
    EXPECT_NEAR(last_t, observe ? sim.time() : 0.0, 1e-9);
    return r;
  };
  long calls_a = 0, calls_b = 0;
  double last_a = 0, last_b = 0;
  const auto a = run(false, calls_a, last_a), b = run(true, calls_b, last_b);
  EXPECT_EQ(a.measurements.T_world_object_end.matrix(), b.measurements.T_world_object_end.matrix());
  EXPECT_EQ(a.reward.reward, b.reward.reward);
  EXPECT_EQ(calls_b, std::lround(last_b / s.model->timestep()));
}

TEST(TrainingPlot, DrawsTheCurvesOfATrainingLog) {
  Scene s(spray_file());
  std::string no_egl;
  const auto renderer = make_renderer(s, no_egl);
  if (!renderer) GTEST_SKIP() << "no EGL on this machine: " << no_egl;
  TrainingLog log;
  EXPECT_THROW(training_curves_png(*renderer, log), Error);
  for (long u = 1; u <= 30; ++u) {
    TrainingLogRow r;
    r.update = u;
    r.episodes = 64 * u;
    r.mean_return = std::sqrt(double(u));
    r.entropy = 10 - 0.1 * u;
    r.approx_kl = 0.01;
    if (u % 5 == 0) r.validation_success = u / 30.0;
    log.add(r);
  }
  const RgbImage png = decode_png(training_curves_png(*renderer, log));
  EXPECT_EQ(png.width, renderer->width());
  EXPECT_EQ(png.height, renderer->height());
  // Lines in each panel's own colour: blue (return), green (success), orange, red.
  const auto count = [&](auto&& is) {
    long n = 0;
    for (std::size_t i = 0; i < png.rgb.size(); i += 3)
      if (is(png.rgb[i], png.rgb[i + 1], png.rgb[i + 2])) ++n;
    return n;
  };
  EXPECT_GT(count([](int r, int g, int b) { return b > 150 && r < 80 && g < 140; }), 100);
  EXPECT_GT(count([](int r, int g, int b) { return g > 120 && r < 80 && b < 100; }), 100);
  EXPECT_GT(count([](int r, int g, int b) { return r > 200 && g > 80 && g < 150 && b < 60; }), 100);
}

#ifdef CODEX_HAS_VIDEO
// A filmed trial decodes to the frames it wrote, at the renderer's size, with one chapter per
// stage and the result, and ends as the same trial unfilmed.
TEST(TrialVideo, AFilmedTrialDecodesToItsFramesAndChaptersAndMatchesTheTrial) {
  Scene s(spray_file());
  std::string no_egl;
  const auto renderer = make_renderer(s, no_egl);
  if (!renderer) GTEST_SKIP() << "no EGL on this machine: " << no_egl;
  const GraspMoveActuatePrimitive primitive(s.hand);
  PrimitiveCandidate c;
  c.T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(-0.1, 0, 0.1));
  c.q = Eigen::VectorXd::Constant(16, 0.3);
  const Pose start = trial_start_poses(s.task, 1, 9)[0];
  MujocoSim plain(s.model, make_sim_options(s.task)), filmed(s.model, make_sim_options(s.task));
  plain.reset(start, 1000);
  filmed.reset(start, 1000);
  const auto task = make_primitive_task(s.task, start);
  const auto reward = make_reward_params(s.task, start);
  const auto a = execute_primitive(plain, primitive, c, {}, task, reward);
  const auto dir = std::filesystem::temp_directory_path() / "codex_trial_video_test";
  std::filesystem::create_directories(dir);
  const auto f = film_trial(*renderer, filmed, CameraView{}, dir / "trial.mp4", "test", primitive,
                            c, {}, task, reward, 15);
  EXPECT_EQ(a.measurements.T_world_object_end.matrix(),
            f.episode.measurements.T_world_object_end.matrix());
  const Mp4Info info = read_mp4_info(dir / "trial.mp4");
  EXPECT_EQ(info.frames, f.frames);
  EXPECT_EQ(info.width, renderer->width());
  EXPECT_EQ(info.height, renderer->height());
  EXPECT_NEAR(info.fps, 15, 1e-9);
  // One frame at the start, one per 1/15 s of the primitive, 15 holding the verdict.
  const double duration = a.targets.back().time_s;
  EXPECT_NEAR(double(f.frames), 1 + duration * 15 + 15, 2);
  ASSERT_EQ(info.chapters.size(), 5u);
  EXPECT_EQ(info.chapters[0].title, "1 pre-contact");
  EXPECT_EQ(info.chapters[3].title, "4 move + actuate");
  EXPECT_EQ(info.chapters[4].title, "result");
  for (std::size_t k = 1; k < info.chapters.size(); ++k)
    EXPECT_GT(info.chapters[k].start_s, info.chapters[k - 1].start_s);
  const auto timing = primitive.timing();
  EXPECT_NEAR(info.chapters[1].start_s, timing.pre_contact_s, 2.0 / 15);
  EXPECT_NEAR(info.chapters[4].start_s, duration, 2.0 / 15);
  std::filesystem::remove_all(dir);
}
#endif

TEST(Pipeline, TheTasksPressAndRewardSettingsAreUsed) {
  std::ifstream in(spray_file());
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto j = nlohmann::json::parse(buffer.str());
  j["actuation"]["press_start_fraction"] = 0.4;
  j["actuation"]["press_depth_m"] = 0.02;
  j["reward"] = {{"w_force", 2.5}, {"alignment_scale_m", 0.03}};
  const TaskSpec task = parse_task(j.dump(), "edited.json");
  const RewardParams reward = make_reward_params(task, task.T_world_object_start);
  EXPECT_EQ(reward.w_force, 2.5);
  EXPECT_EQ(reward.alignment_scale_m, 0.03);
  EXPECT_EQ(reward.w_alignment, RewardParams{}.w_alignment);
  EXPECT_EQ(reward.actuation_threshold, task.reward.actuation_threshold);
  const LeapHand hand;
  EXPECT_EQ(make_primitive(hand, task).geometry().press_force_n,
            kPressForceMargin * *task.actuation_force_n);
  // The press's depth without its force's offset (tested in primitive_test).
  TaskSpec depth_only = task;
  depth_only.geometry.press_force_n = 0;
  const GraspMoveActuatePrimitive primitive = make_primitive(hand, depth_only);
  EXPECT_EQ(primitive.timing().press_start_fraction, 0.4);
  // The acting fingertip's targets travel the task's press depth by the end of the move.
  PrimitiveCandidate c;
  c.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
  c.actuation_finger = LeapFinger::kIndex;
  const Pose object = Pose::Identity();
  auto st = hand.tree().make_state();
  hand.tree().forward_kinematics(c.q, Pose::Identity(), st);
  const Vector3 tip0 = hand.fingertip_position(st, LeapFinger::kIndex);
  const auto carry = primitive.carry(c, PrimitiveParameters{}, object, object, object, tip0,
                                     Vector3::UnitX(), 0.0);
  hand.tree().forward_kinematics(carry.back().q_target, Pose::Identity(), st);
  EXPECT_NEAR((hand.fingertip_position(st, LeapFinger::kIndex) - tip0).x(), 0.02, 1e-3);
  // A task file without them keeps the primitive's defaults (the press after the move), and the
  // press depth is the default or the mechanism's whole travel at p_act where that is longer.
  const TaskSpec plain = load_task(spray_file());
  EXPECT_EQ(plain.geometry.press_depth_m, PrimitiveGeometry{}.press_depth_m);
  EXPECT_EQ(make_primitive(hand, plain).timing().press_start_fraction, 1.0);
  EXPECT_EQ(make_primitive(hand, plain).timing().press_hold_s, 0.5);
}

// Synthesis makes candidates for both force-closure options of a task that leaves them open: those
// marked as holding without the acting finger have l_bar over the other three fingertips, which
// alone are in force closure; the others over all four. A file that sets the option gets only it.
TEST(Pipeline, SynthesisMakesCandidatesForEachForceClosureOption) {
  const auto file = std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "pump_soap.json";
  const TaskSpec task = load_task(file);
  ASSERT_EQ(task.force_closure_options, (std::vector<bool>{false, true}));
  const LeapHand hand;
  GraspSettings settings;
  settings.candidates_wanted = 2;
  settings.num_threads = 2;
  const Pose goal = task.T_world_object_start;
  const GraspOutcome out = synthesize_grasps(task, hand, goal, settings);
  ASSERT_EQ(out.options.size(), 2u);
  EXPECT_FALSE(out.options[0].exclude_from_force_closure);
  EXPECT_TRUE(out.options[1].exclude_from_force_closure);
  int without = 0, with = 0;
  MinWeightMetric metric(FunctionalGraspOptions{}.friction);
  for (const auto& g : out.grasps) {
    ASSERT_TRUE(g.actuation_finger.has_value());
    std::vector<Contact> holding;
    for (int f = 0; f < 4; ++f)
      if (!g.holds_without_actuation_finger || f != static_cast<int>(*g.actuation_finger))
        holding.push_back(g.contacts[static_cast<std::size_t>(f)]);
    const auto sol = metric.evaluate(holding);
    EXPECT_TRUE(sol.in_force_closure);
    EXPECT_NEAR(sol.l_bar, g.l_bar, 1e-12);
    (g.holds_without_actuation_finger ? without : with) += 1;
    // The primitive's candidate keeps the option, and with it whether the squeeze holds the
    // acting finger off the mechanism.
    EXPECT_EQ(to_primitive_candidate(g).holds_without_actuation_finger,
              g.holds_without_actuation_finger);
  }
  EXPECT_EQ(with, out.options[0].kept);
  EXPECT_EQ(without, out.options[1].kept);
  ASSERT_GT(without, 0) << out.options[1].reason;
  auto j = nlohmann::json::parse(std::ifstream(file));
  j["actuation"]["exclude_from_force_closure"] = true;
  const auto one = io::parse_functional_task<LeapHand>(j.dump(), "pump_soap_set.json");
  EXPECT_EQ(one.force_closure_options, (std::vector<bool>{true}));
}

// The selection synthesises again, with fresh restarts, while no candidate holds the tool in
// screening, up to max_rounds, and keeps the best over every round; when round 0 already holds it
// is synthesis and screening run once. The kinematic double decides what holds: with no grasp
// posture it never picks the tool up (every episode drops), with a tiny one it carries the tool
// from the first closing command (every episode holds).
TEST(Pipeline, GraspSelectionSynthesisesAgainUntilACandidateHolds) {
  const TaskSpec task = load_task(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "pump_soap.json");
  const LeapHand hand;
  const GraspMoveActuatePrimitive primitive = make_primitive(hand, task);
  // A goal 15 cm above the start: a tool left on the table shifts in the hand by that much.
  const Pose goal = make_pose<double>(task.T_world_object_start.linear(),
                                      task.T_world_object_start.translation() + Vector3(0, 0, 0.15));
  const auto dropping = [&] {
    return codex::testing::KinematicSim(hand, Eigen::VectorXd::Zero(16), LeapFinger::kIndex,
                                 task.actuation.d_act_object);
  };
  const auto holding = [&] {
    return codex::testing::KinematicSim(hand, Eigen::VectorXd::Constant(16, 1e-6), LeapFinger::kIndex,
                                 task.actuation.d_act_object);
  };
  GraspSelectionSettings s;
  s.synthesis.candidates_wanted = 1;
  s.synthesis.num_threads = 2;
  s.synthesis.seed = 3;
  s.screening.starts = 2;
  s.screening.keep = 3;
  s.screening.num_threads = 2;
  s.max_rounds = 3;

  const GraspSelection none = select_grasps(dropping, task, hand, primitive, goal, s);
  ASSERT_EQ(none.rounds.size(), 3u);
  EXPECT_EQ(none.holding, 0u);
  ASSERT_EQ(none.grasps.size(), none.round_of.size());
  ASSERT_EQ(none.screening.score.size(), none.grasps.size());
  ASSERT_EQ(none.held.size(), none.grasps.size());
  EXPECT_EQ(none.round_of.front(), 0);
  EXPECT_EQ(none.round_of.back(), 2);
  EXPECT_EQ(none.stats().attempts, none.rounds[0].stats.attempts + none.rounds[1].stats.attempts +
                                       none.rounds[2].stats.attempts);
  for (const auto& summary : none.screening.per_candidate) {
    EXPECT_EQ(summary.trials, 2);
    EXPECT_DOUBLE_EQ(summary.dropped, 1.0);
    EXPECT_FALSE(holds_in_screening(summary, s.hold_fraction));
  }
  // Fresh restarts: round 1's first candidate is not round 0's.
  const auto first_of = [&](int round) {
    return none.grasps[static_cast<std::size_t>(
        std::find(none.round_of.begin(), none.round_of.end(), round) - none.round_of.begin())];
  };
  EXPECT_GT((first_of(1).q - first_of(0).q).norm(), 1e-6);
  // The best three over every round, best first.
  ASSERT_EQ(none.screening.kept.size(), 3u);
  for (std::size_t i = 0; i < none.grasps.size(); ++i) {
    if (std::find(none.screening.kept.begin(), none.screening.kept.end(), i) ==
        none.screening.kept.end()) {
      EXPECT_LE(none.screening.score[i], none.screening.score[none.screening.kept.back()]);
    }
  }
  EXPECT_GE(none.screening.score[none.screening.kept[0]],
            none.screening.score[none.screening.kept[1]]);

  // Round 0 holds: one round, exactly synthesis and screening once.
  const GraspSelection once = select_grasps(holding, task, hand, primitive, goal, s);
  ASSERT_EQ(once.rounds.size(), 1u);
  EXPECT_EQ(once.holding, once.grasps.size());
  const GraspOutcome grasps = synthesize_grasps(task, hand, goal, s.synthesis);
  std::vector<PrimitiveCandidate> candidates;
  for (const auto& g : grasps.grasps) candidates.push_back(to_primitive_candidate(g));
  const GraspScreening screened = screen_grasps(
      holding, task, primitive, with_squeeze(task, primitive, candidates), goal, s.screening);
  EXPECT_EQ(once.screening.kept, screened.kept);
  EXPECT_EQ(once.screening.score, screened.score);
  ASSERT_EQ(once.grasps.size(), grasps.grasps.size());
  for (std::size_t i = 0; i < grasps.grasps.size(); ++i)
    EXPECT_EQ(once.grasps[i].q, grasps.grasps[i].q);
  // Wanting more holders than a round gives runs another round.
  s.holding_wanted = once.grasps.size() + 1;
  EXPECT_EQ(select_grasps(holding, task, hand, primitive, goal, s).rounds.size(), 2u);

  // The hold rule in closed form, and bad settings named.
  EvaluationSummary half;
  half.trials = 4;
  half.dropped = 0.5;
  EXPECT_TRUE(holds_in_screening(half, 0.5));
  EXPECT_FALSE(holds_in_screening(half, 0.75));
  EXPECT_FALSE(holds_in_screening(EvaluationSummary{}, 0.5));
  using Mutate = void (*)(GraspSelectionSettings&);
  for (Mutate bad : std::initializer_list<Mutate>{
           [](GraspSelectionSettings& b) { b.max_rounds = 0; },
           [](GraspSelectionSettings& b) { b.holding_wanted = 0; },
           [](GraspSelectionSettings& b) { b.hold_fraction = 0.0; },
           [](GraspSelectionSettings& b) { b.hold_fraction = 1.5; },
           [](GraspSelectionSettings& b) { b.screening.keep = 0; }}) {
    GraspSelectionSettings b;
    bad(b);
    EXPECT_THROW(select_grasps(holding, task, hand, primitive, goal, b), Error);
  }
}

TEST(Pipeline, TheChosenCandidateIsTheBestOnValidation) {
  Scene s(spray_file());
  const GraspMoveActuatePrimitive primitive(s.hand);
  std::vector<PrimitiveCandidate> candidates(2);
  candidates[0].T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(-0.1, 0, 0.1));
  candidates[1].T_object_palm = make_pose<double>(Matrix3::Identity(), Vector3(0.0, -0.12, 0.08));
  const std::vector<Eigen::VectorXd> actions(2, Eigen::VectorXd::Zero(38));
  const Pose goal = s.task.T_world_object_start;
  const auto choice =
      choose_candidate(simulator_factory(s.model, s.task), s.task, primitive, candidates, actions, goal, 2, 5, 2);
  ASSERT_EQ(choice.validation.size(), 2u);
  for (const auto& v : choice.validation) EXPECT_EQ(v.trials, 2);
  const auto key = [&](std::size_t c) {
    return std::make_pair(choice.validation[c].success, choice.validation[c].mean_reward);
  };
  EXPECT_GE(key(choice.chosen), key(1 - choice.chosen));
  // One action per candidate, and at least one validation start, or a clear error.
  EXPECT_THROW(choose_candidate(simulator_factory(s.model, s.task), s.task, primitive, candidates,
                                {Eigen::VectorXd::Zero(38)}, goal, 2, 5, 2),
               Error);
  EXPECT_THROW(
      choose_candidate(simulator_factory(s.model, s.task), s.task, primitive, candidates, actions, goal, 0, 5, 2),
      Error);
}

}  // namespace

// The MuJoCo adapter passes the library's Simulator conformance suite.
namespace codex::testing {
template <>
struct SimulatorTraits<mujoco::MujocoSim> {
  using Hand = LeapHand;
  static const LeapHand& hand() {
    static const LeapHand h;
    return h;
  }
  static const Scene& scene() {
    static const Scene s(spray_file());
    return s;
  }
  static mujoco::MujocoSim make() {
    return mujoco::MujocoSim(scene().model, mujoco::make_sim_options(scene().task));
  }
  static Pose start_pose() { return scene().task.T_world_object_start; }
};
INSTANTIATE_TYPED_TEST_SUITE_P(Mujoco, SimulatorConformance, ::testing::Types<mujoco::MujocoSim>);

// The hand on the Panda (--robot panda) passes it too.
template <>
struct SimulatorTraits<MujocoPandaSim> {
  using Hand = LeapHand;
  static const LeapHand& hand() { return SimulatorTraits<mujoco::MujocoSim>::hand(); }
  static const Scene& scene() {
    static const Scene s(spray_file(), mujoco::SceneRobot::kPanda);
    return s;
  }
  static MujocoPandaSim make() {
    return MujocoPandaSim(scene().model, mujoco::make_sim_options(scene().task));
  }
  static Pose start_pose() { return scene().task.T_world_object_start; }
};
INSTANTIATE_TYPED_TEST_SUITE_P(MujocoPanda, SimulatorConformance, ::testing::Types<MujocoPandaSim>);
}  // namespace codex::testing

namespace {
// The simulator-agnostic reader (what codex-run-policy uses) and the adapter's reader agree on
// every example task.
TEST(MujocoTasks, TheLibrarysReaderAndTheAdaptersAgree) {
  for (const auto& f : task_files()) {
    SCOPED_TRACE(f.string());
    const TaskSpec mj = load_task(f);
    const FunctionalTask lib = io::load_functional_task(f);
    EXPECT_EQ(lib.fingerprint, mj.fingerprint);
    EXPECT_EQ(lib.name, mj.name);
    EXPECT_EQ(lib.actuation.p_act_object, mj.actuation.p_act_object);
    EXPECT_EQ(lib.actuation.allowed_fingers, mj.actuation.allowed_fingers);
    EXPECT_EQ(lib.reward.actuation_threshold, mj.reward.actuation_threshold);
    EXPECT_EQ(lib.T_world_object_start.matrix(), mj.T_world_object_start.matrix());
    EXPECT_EQ(lib.all_object_parts().size(), mj.all_object_parts().size());
  }
}
}  // namespace

namespace {
// One contact model: synthesis' contact point is a point of the geometry MuJoCo
// collides with. Each candidate of every task, placed in MuJoCo at its synthesised configuration,
// touches the object with every fingertip (the least distance between the finger's distal geoms
// and the object is at most 1 mm) and no fingertip geom presses in deeper than synthesis allows.
// Distances are MuJoCo's own: a copy of the model whose geoms all carry a 1 mm margin reports a
// contact, with its signed distance, for every geom pair less than 1 mm apart. For cylinders and
// meshes MuJoCo 2.2's depth is MPR's estimate, not the least penetration: on pump_soap's cylinder
// it read 6.2 mm where the exact depth of the tip sphere is 4.0 mm, synthesis' bound, and 9 mm on
// grind_salt's. A sphere against a cylinder is therefore measured exactly here
// (sphere_cylinder_distance); the 2.5 mm allowance on the penetration remains for meshes (the
// touch test, an intersection test, is exact).
// The exact signed distance between a sphere geom and a cylinder geom (MuJoCo's cylinder: radius
// size[0], half height size[1] along its frame's z), where MuJoCo's own is MPR's estimate.
double sphere_cylinder_distance(const mjModel* m, const mjData* d, int sphere, int cylinder) {
  const Eigen::Map<const Eigen::Vector3d> c(d->geom_xpos + 3 * sphere), p(d->geom_xpos + 3 * cylinder);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * cylinder);
  const Eigen::Vector3d local = R.transpose() * (c - p);
  const double radial = std::hypot(local.x(), local.y()) - m->geom_size[3 * cylinder];
  const double axial = std::abs(local.z()) - m->geom_size[3 * cylinder + 1];
  const double sdf = std::min(std::max(radial, axial), 0.0) +
                     std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return sdf - m->geom_size[3 * sphere];
}

TEST(MujocoTasks, EachCandidateTouchesWithEveryFingertipAtItsSynthesisedConfiguration) {
  const FunctionalGraspOptions problem;
  for (const auto& file : task_files()) {
    SCOPED_TRACE(file.filename().string());
    Scene s(file);
    GraspSettings settings;
    settings.candidates_wanted = 2;
    settings.num_threads = 2;
    const GraspOutcome out =
        synthesize_grasps(s.task, s.hand, s.task.T_world_object_start, settings);
    ASSERT_FALSE(out.grasps.empty()) << out.reason;

    std::unique_ptr<mjModel, void (*)(mjModel*)> m(mj_copyModel(nullptr, s.model->get()),
                                                   mj_deleteModel);
    for (int g = 0; g < m->ngeom; ++g) {
      m->geom_margin[g] = 1e-3;
      m->geom_gap[g] = 0.0;
    }
    std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
    const int object = s.model->id(mjOBJ_BODY, "object");
    const int mechanism = s.model->id(mjOBJ_BODY, "mechanism");
    for (std::size_t c = 0; c < out.grasps.size(); ++c) {
      SCOPED_TRACE("candidate " + std::to_string(c));
      const auto& grasp = out.grasps[c];
      MujocoSim sim(s.model, make_sim_options(s.task));
      sim.place(s.task.T_world_object_start, s.task.T_world_object_start * grasp.T_object_palm,
                grasp.q);
      mju_copy(d->qpos, sim.data()->qpos, m->nq);
      mj_forward(m.get(), d.get());
      ASSERT_LT(d->ncon, m->nconmax) << "contact buffer full: distances may be missing";
      for (int f = 0; f < LeapHand::kNumFingers; ++f) {
        const auto finger = static_cast<LeapFinger>(f);
        const int tip =
            s.model->id(mjOBJ_BODY, s.hand.tree().link_name(s.hand.fingertip_link(finger)));
        double nearest = std::numeric_limits<double>::infinity();
        std::string pair;  // the deepest contact's geoms, for the message
        for (int i = 0; i < d->ncon; ++i) {
          const mjContact& con = d->contact[i];
          const int b1 = m->body_weldid[m->geom_bodyid[con.geom1]];
          const int b2 = m->body_weldid[m->geom_bodyid[con.geom2]];
          const int other = b1 == tip ? b2 : b2 == tip ? b1 : -1;
          double dist = con.dist;
          if (m->geom_type[con.geom1] == mjGEOM_SPHERE && m->geom_type[con.geom2] == mjGEOM_CYLINDER)
            dist = sphere_cylinder_distance(m.get(), d.get(), con.geom1, con.geom2);
          if (m->geom_type[con.geom2] == mjGEOM_SPHERE && m->geom_type[con.geom1] == mjGEOM_CYLINDER)
            dist = sphere_cylinder_distance(m.get(), d.get(), con.geom2, con.geom1);
          if ((other == object || other == mechanism) && dist < nearest) {
            nearest = dist;
            const char* n1 = mj_id2name(m.get(), mjOBJ_GEOM, con.geom1);
            const char* n2 = mj_id2name(m.get(), mjOBJ_GEOM, con.geom2);
            pair = std::string(n1 ? n1 : "geom " + std::to_string(con.geom1)) + " / " +
                   (n2 ? n2 : "geom " + std::to_string(con.geom2)) + " (types " +
                   std::to_string(m->geom_type[con.geom1]) + ", " +
                   std::to_string(m->geom_type[con.geom2]) + ")";
          }
        }
        EXPECT_LE(nearest, 1e-3) << leap_finger_name(finger) << " does not touch";
        EXPECT_GE(nearest, -problem.fingertip_penetration_m - 2.5e-3)
            << leap_finger_name(finger) << " presses in too deep: " << pair;
      }
    }
  }
}
// The press depth a task gets without press_depth_m: the mechanism's whole travel at p_act where
// that exceeds the default. Closed forms: a slide travels its range; a hinge its angle times
// p_act's distance from the axis line (not from the joint's position).
TEST(Pipeline, ThePressDepthFollowsTheMechanismsTravelAtTheActuationPoint) {
  std::ifstream in(spray_file());
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto j = nlohmann::json::parse(buffer.str());
  j["object"]["mechanism"]["type"] = "slide";
  j["object"]["mechanism"]["axis"] = {-1.0, 0.0, 0.0};  // along d_act
  j["object"]["mechanism"]["range"] = {0.0, 0.02};
  j["actuation"]["threshold"] = 0.01;
  const TaskSpec slide = parse_task(j.dump(), "slide.json");
  EXPECT_DOUBLE_EQ(mechanism_travel_at_actuation_point(slide), 0.02);
  EXPECT_DOUBLE_EQ(slide.geometry.press_depth_m, 0.02);
  j["object"]["mechanism"]["range"] = {0.0, 0.006};
  j["actuation"]["threshold"] = 0.003;
  EXPECT_DOUBLE_EQ(parse_task(j.dump(), "short.json").geometry.press_depth_m,
                   PrimitiveGeometry{}.press_depth_m);
  j["actuation"]["press_depth_m"] = 0.009;  // the file decides
  EXPECT_DOUBLE_EQ(parse_task(j.dump(), "given.json").geometry.press_depth_m, 0.009);
  auto h = nlohmann::json::parse(buffer.str());
  h["object"]["mechanism"]["type"] = "hinge";
  h["object"]["mechanism"]["axis"] = {0.0, 0.0, 1.0};
  h["object"]["mechanism"]["pos"] = {0.0, 0.0, 0.0};
  h["object"]["mechanism"]["range"] = {0.0, 0.5};
  h["actuation"]["threshold"] = 0.2;
  h["actuation"]["p_act"] = {0.03, 0.04, 0.09};  // 5 cm from the axis, 9 cm up it
  const TaskSpec hinge = parse_task(h.dump(), "hinge.json");
  EXPECT_NEAR(mechanism_travel_at_actuation_point(hinge), 0.5 * 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(hinge.geometry.press_depth_m, 0.025);
  EXPECT_DOUBLE_EQ(press_depth_for_travel(0.004), PrimitiveGeometry{}.press_depth_m);
  EXPECT_THROW(press_depth_for_travel(-0.001), Error);
  EXPECT_THROW(press_depth_for_travel(0.01, 0.0), Error);
}

}  // namespace
