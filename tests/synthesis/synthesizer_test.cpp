#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/hand_collision.hpp>
#include <codex/synthesis/synthesizer.hpp>

#include <gtest/gtest.h>

#include "../support/callback_recorder.hpp"
#include "../support/meshes.hpp"
#include "../support/tool_objects.hpp"

namespace {

using codex::Vector3;

// Re-checks a candidate from scratch: FK, SDF, normals, l*, FCL collisions, limits, actuation.
template <typename Hand = codex::LeapHand, typename Object>
void recheck(const codex::BasicGraspCandidate<typename Hand::Finger>& c, const Object& object,
             const std::vector<std::pair<codex::CollisionGeometryPtr, codex::Pose>>& fcl_parts,
             const codex::SynthesisOptions& o,
             const std::optional<codex::BasicActuationSpec<typename Hand::Finger>>& act,
             const std::string& what, double slack = 1e-6) {
  using Finger = typename Hand::Finger;
  const Hand hand;
  auto s = hand.tree().make_state();
  hand.tree().forward_kinematics(c.q, c.T_object_palm, s);
  const auto& p = o.problem;
  EXPECT_TRUE(hand.tree().within_limits(c.q, 1e-12)) << what;
  ASSERT_EQ(c.contacts.size(), std::size_t(Hand::kNumFingers));
  for (int f = 0; f < Hand::kNumFingers; ++f) {
    const Vector3 tip = hand.fingertip_position(s, static_cast<Finger>(f));
    EXPECT_NEAR((tip - c.contacts[f].p_object).norm(), 0.0, 1e-12) << what;
    EXPECT_LE(std::abs(object.distance(tip)), p.contact_tolerance_m + slack)
        << what << " finger " << f;
    EXPECT_NEAR((c.contacts[f].n_object + object.gradient(tip).normalized()).norm(), 0.0, 1e-9)
        << what;
  }
  codex::MinWeightMetric metric(p.friction);
  // Force closure over the four fingertips, or over the three that hold when the actuation finger
  // is excluded.
  std::vector<codex::Contact> holding;
  for (int f = 0; f < Hand::kNumFingers; ++f)
    if (!(act && act->exclude_from_force_closure && c.actuation_finger &&
          static_cast<int>(*c.actuation_finger) == f))
      holding.push_back(c.contacts[static_cast<std::size_t>(f)]);
  EXPECT_EQ(holding.size(), std::size_t(Hand::kNumFingers) -
                                (act && act->exclude_from_force_closure ? 1 : 0))
      << what;
  const auto sol = metric.evaluate(holding);
  EXPECT_TRUE(sol.in_force_closure) << what;
  EXPECT_GE(sol.l_bar, p.l_bar_min - slack) << what;
  EXPECT_NEAR(sol.l_bar, c.l_bar, 1e-12) << what;
  // Collisions with the exact FCL distance. The optimiser samples each capsule axis at 5 points,
  // which can overestimate the distance by at most half the sample spacing (documented); allow
  // that.
  const codex::HandCollisionModel model(hand);
  for (std::size_t k = 0; k < model.size(); ++k) {
    const auto& cap = model.capsule(k);
    bool tip = false;
    for (int f = 0; f < Hand::kNumFingers; ++f)
      tip = tip || cap.link == hand.fingertip_link(static_cast<Finger>(f));
    const double required = tip ? -p.fingertip_penetration_m : p.collision_margin_m;
    const double sampling = 0.5 * (cap.b_link - cap.a_link).norm() / (p.capsule_samples - 1);
    double d = 1e9;
    for (const auto& [geom, T] : fcl_parts) {
      std::vector<codex::DistanceQuery> q;
      model.distances(s, *geom, T, q);
      d = std::min(d, q[k].signed_distance);
    }
    EXPECT_GE(d, required - sampling - 1e-4) << what << " capsule " << k;
  }
  // No two fingers' distal capsules overlap: brute force over 41 points per axis, which can only
  // overestimate the segments' distance (by at most half a sample spacing, < 1 mm here).
  if (p.finger_collision) {
    for (std::size_t a = 0; a < model.size(); ++a)
      for (std::size_t b = a + 1; b < model.size(); ++b) {
        const auto& ca = model.capsule(a);
        const auto& cb = model.capsule(b);
        int fa = -1, fb = -1;
        for (int f = 0; f < Hand::kNumFingers; ++f) {
          const auto& links = hand.finger_links(static_cast<Finger>(f));
          if (std::find(links.begin() + 1, links.end(), ca.link) != links.end()) fa = f;
          if (std::find(links.begin() + 1, links.end(), cb.link) != links.end()) fb = f;
        }
        if (fa < 0 || fb < 0 || fa == fb) continue;
        const auto& Ta = s.T_world_link[static_cast<std::size_t>(ca.link)];
        const auto& Tb = s.T_world_link[static_cast<std::size_t>(cb.link)];
        double d = 1e9;
        for (int i = 0; i <= 40; ++i)
          for (int j = 0; j <= 40; ++j)
            d = std::min(d, ((Ta * (ca.a_link + (ca.b_link - ca.a_link) * (i / 40.0))) -
                             (Tb * (cb.a_link + (cb.b_link - cb.a_link) * (j / 40.0))))
                                .norm());
        EXPECT_GE(d - ca.radius - cb.radius, p.finger_collision_margin_m - 1e-3)
            << what << ": fingers " << fa << " and " << fb << " overlap";
      }
  }
  if (act) {
    ASSERT_TRUE(c.actuation_finger.has_value());
    const auto f = *c.actuation_finger;
    EXPECT_TRUE(std::find(act->allowed_fingers.begin(), act->allowed_fingers.end(), f) !=
                act->allowed_fingers.end());
    EXPECT_LE((hand.fingertip_position(s, f) - act->p_act_object).norm(),
              p.actuation_distance_m + slack)
        << what;
    EXPECT_GE(hand.pad_normal_world(s, f).dot(act->d_act_object.normalized()),
              std::cos(p.actuation_angle_rad) - slack)
        << what;
  }
}

template <typename Hand = codex::LeapHand, typename Object>
void synthesize_and_check(
    const Object& object, const Eigen::AlignedBox3d& bounds,
    const std::vector<std::pair<codex::CollisionGeometryPtr, codex::Pose>>& fcl_parts,
    std::optional<codex::BasicActuationSpec<typename Hand::Finger>> act, const std::string& what,
    std::uint64_t seed, bool finger_collision = false,
    codex::SynthesisSolver solver = codex::SynthesisSolver::kNloptSlsqp,
    int sqp_nonmonotone_memory = 1, bool sqp_step_regularisation = false,
    double l_star_smoothing = 0.0, int sqp_regularisation_resets = 1,
    int sqp_polish_evaluations = 0) {
  const Hand hand;
  codex::SynthesisOptions o;
  o.sqp_regularisation_resets = sqp_regularisation_resets;
  o.sqp_polish_evaluations = sqp_polish_evaluations;
  o.solver = solver;
  o.problem.l_star_smoothing = l_star_smoothing;
  o.sqp_nonmonotone_memory = sqp_nonmonotone_memory;
  o.sqp_step_regularisation = sqp_step_regularisation;
  o.problem.finger_collision = finger_collision;
  o.candidates_wanted = 3;
  o.max_attempts = 120;
  o.num_threads = 2;
  o.seed = seed;
  codex::FunctionalGraspSynthesizer<Object, Hand> synth(hand, object, bounds, act, o);
  const auto result = synth.run();
  ASSERT_EQ(result.candidates.size(), 3u) << what << ": " << result.reason;
  for (std::size_t i = 1; i < result.candidates.size(); ++i)
    EXPECT_GE(result.candidates[i - 1].l_bar, result.candidates[i].l_bar);
  for (const auto& c : result.candidates) {
    EXPECT_EQ(c.q.size(), Hand::kNumJoints);
    recheck<Hand>(c, object, fcl_parts, o, act, what);
  }
}

std::vector<std::pair<codex::CollisionGeometryPtr, codex::Pose>> one(
    codex::CollisionGeometryPtr g) {
  return {{g, codex::Pose::Identity()}};
}

TEST(Synthesizer, SphereCandidatesPassAnIndependentCheck) {
  const codex::Sphere s(0.045);
  synthesize_and_check(s, Eigen::AlignedBox3d(Vector3::Constant(-0.045), Vector3::Constant(0.045)),
                       one(codex::make_collision_geometry(s)), std::nullopt, "sphere", 1);
}
// The same synthesis and the same independent check on the second hand model.
TEST(Synthesizer, AllegroSphereCandidatesPassAnIndependentCheck) {
  const codex::Sphere s(0.04);
  synthesize_and_check<codex::AllegroHand>(
      s, Eigen::AlignedBox3d(Vector3::Constant(-0.04), Vector3::Constant(0.04)),
      one(codex::make_collision_geometry(s)), std::nullopt, "allegro sphere", 1, true);
}
TEST(Synthesizer, AllegroCylinderWithActuationPassesAnIndependentCheck) {
  const codex::Cylinder cyl(0.03, 0.07);
  codex::BasicActuationSpec<codex::AllegroFinger> act;
  act.p_act_object = Vector3(0.03, 0, 0.02);
  act.d_act_object = Vector3(-1, 0, 0);
  act.allowed_fingers = {codex::AllegroFinger::kIndex, codex::AllegroFinger::kMiddle};
  synthesize_and_check<codex::AllegroHand>(
      cyl, Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.07), Vector3(0.03, 0.03, 0.07)),
      one(codex::make_collision_geometry(cyl)), act, "allegro cylinder", 2, true);
}

// With the finger-finger constraint on, every pair of fingers is apart in the re-check.
TEST(Synthesizer, CandidatesKeepTheirFingersApartWhenAsked) {
  const codex::Box box(Vector3(0.03, 0.04, 0.06));
  synthesize_and_check(box, Eigen::AlignedBox3d(-box.half_extents(), box.half_extents()),
                       one(codex::make_collision_geometry(box)), std::nullopt, "box, fingers apart",
                       4, true);
}

TEST(Synthesizer, BoxCandidatesPassAnIndependentCheck) {
  const codex::Box b(Vector3(0.03, 0.04, 0.06));
  synthesize_and_check(b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()),
                       one(codex::make_collision_geometry(b)), std::nullopt, "box", 2);
}
// A side button on a 3 x 8 cm cylinder, pressed by the index or the middle finger.
void check_cylinder_side_button(const std::string& what, std::uint64_t seed,
                                codex::SynthesisSolver solver) {
  const codex::Cylinder cyl(0.03, 0.08);
  codex::ActuationSpec act;
  act.p_act_object = Vector3(0.03, 0, 0.04);
  act.d_act_object = Vector3(-1, 0, 0);
  act.allowed_fingers = {codex::LeapFinger::kIndex, codex::LeapFinger::kMiddle};
  synthesize_and_check(cyl,
                       Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)),
                       one(codex::make_collision_geometry(cyl)), act, what, seed, false, solver);
}
TEST(Synthesizer, CylinderWithActuationPassesAnIndependentCheck) {
  check_cylinder_side_button("cylinder", 3, codex::SynthesisSolver::kNloptSlsqp);
}
// A top button pressed along the cylinder's axis: the three other fingertips alone must hold.
TEST(Synthesizer, TopButtonGraspsHoldWithoutTheActuationFinger) {
  const codex::Cylinder cyl(0.03, 0.08);
  codex::ActuationSpec act;
  act.p_act_object = Vector3(0, 0, 0.08);
  act.d_act_object = Vector3(0, 0, -1);
  act.allowed_fingers = {codex::LeapFinger::kIndex, codex::LeapFinger::kThumb};
  act.exclude_from_force_closure = true;
  synthesize_and_check(cyl,
                       Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)),
                       one(codex::make_collision_geometry(cyl)), act, "cylinder top button", 6);
}
// The spray bottle's parts as FCL shapes, for the independent collision check.
std::vector<std::pair<codex::CollisionGeometryPtr, codex::Pose>> spray_bottle_fcl_parts() {
  return {{codex::make_collision_geometry(codex::Cylinder(0.035, 0.08)), codex::Pose::Identity()},
          {codex::make_collision_geometry(codex::Box(Vector3(0.03, 0.02, 0.02))),
           codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.01, 0, 0.10))},
          {codex::make_collision_geometry(codex::Box(Vector3(0.006, 0.01, 0.02))),
           codex::make_pose<double>(codex::Matrix3::Identity(), Vector3(0.045, 0, 0.065))}};
}
codex::ActuationSpec spray_bottle_trigger() {
  codex::ActuationSpec act;
  act.p_act_object = codex::testing::spray_bottle_p_act();
  act.d_act_object = codex::testing::spray_bottle_d_act();
  act.allowed_fingers = {codex::LeapFinger::kIndex};
  return act;
}
TEST(Synthesizer, SprayBottleTriggerIsPressedByTheIndexFinger) {
  synthesize_and_check(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(),
                       spray_bottle_fcl_parts(), spray_bottle_trigger(), "spray bottle", 4);
}
// codex's own SQP solver in place of NLopt's SLSQP: its candidates pass the same independent
// check, on both hands, with and without an actuator.
TEST(Synthesizer, CodexSqpCandidatesPassTheSameIndependentCheck) {
  const auto sqp = codex::SynthesisSolver::kCodexSqp;
  const codex::Box b(Vector3(0.03, 0.04, 0.06));
  synthesize_and_check(b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()),
                       one(codex::make_collision_geometry(b)), std::nullopt, "box, codex sqp", 2,
                       true, sqp);
  check_cylinder_side_button("cylinder, codex sqp", 3, sqp);
  const codex::Sphere sphere(0.04);
  synthesize_and_check<codex::AllegroHand>(
      sphere, Eigen::AlignedBox3d(Vector3::Constant(-0.04), Vector3::Constant(0.04)),
      one(codex::make_collision_geometry(sphere)), std::nullopt, "allegro sphere, codex sqp", 1,
      true, sqp);
}

// The same with the SQP's non-monotone line search (SynthesisOptions::sqp_nonmonotone_memory).
TEST(Synthesizer, NonmonotoneCodexSqpCandidatesPassTheSameIndependentCheck) {
  const codex::Box b(Vector3(0.03, 0.04, 0.06));
  synthesize_and_check(b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()),
                       one(codex::make_collision_geometry(b)), std::nullopt,
                       "box, non-monotone codex sqp", 2, true, codex::SynthesisSolver::kCodexSqp, 5);
}

// The same with the SQP's step regularisation (SynthesisOptions::sqp_step_regularisation), on the
// box and on the spray bottle (with its trigger).
TEST(Synthesizer, RegularisedCodexSqpCandidatesPassTheSameIndependentCheck) {
  const codex::Box b(Vector3(0.03, 0.04, 0.06));
  synthesize_and_check(b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()),
                       one(codex::make_collision_geometry(b)), std::nullopt,
                       "box, regularised codex sqp", 2, true, codex::SynthesisSolver::kCodexSqp, 1,
                       true);
  synthesize_and_check(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(),
                       spray_bottle_fcl_parts(), spray_bottle_trigger(),
                       "spray bottle, regularised codex sqp", 3, false,
                       codex::SynthesisSolver::kCodexSqp, 1, true);
}

// The polishing solve (SynthesisOptions::sqp_polish_evaluations): its candidates pass the same
// independent check, on the spray bottle with its trigger and l* smoothed, as in the fast setting.
TEST(Synthesizer, PolishedCodexSqpCandidatesPassTheSameIndependentCheck) {
  synthesize_and_check(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(),
                       spray_bottle_fcl_parts(), spray_bottle_trigger(),
                       "spray bottle, polished codex sqp", 3, false,
                       codex::SynthesisSolver::kCodexSqp, 1, true, 3e-3, 0, 75);
}

// The polishing solve starts at the first solve's feasible end and keeps the best feasible point
// it evaluates, so on the exact l* objective (no smoothing) a polished restart's l* is never below
// the same restart's unpolished l*, and the same restarts end feasible (it runs only on feasible
// ends). It must also do something: on some restarts l* rises. Box, attempts 0-39.
TEST(Synthesizer, PolishingNeverLowersARestartsLStarAndRaisesSome) {
  const codex::LeapHand hand;
  const codex::Box box(Vector3(0.03, 0.04, 0.06));
  const Eigen::AlignedBox3d bounds(-box.half_extents(), box.half_extents());
  codex::SynthesisOptions o;
  o.solver = codex::SynthesisSolver::kCodexSqp;
  o.sqp_step_regularisation = true;
  o.sqp_regularisation_resets = 0;
  o.seed = 7;
  codex::SynthesisOptions polished = o;
  polished.sqp_polish_evaluations = 100;
  const codex::FunctionalGraspSynthesizer<codex::Box> plain_synth(hand, box, bounds, std::nullopt,
                                                                  o);
  const codex::FunctionalGraspSynthesizer<codex::Box> polished_synth(hand, box, bounds,
                                                                     std::nullopt, polished);
  int feasible = 0, raised = 0;
  for (int i = 0; i < 40; ++i) {
    bool converged = false;
    const auto plain = plain_synth.attempt(i, converged);
    const auto better = polished_synth.attempt(i, converged);
    ASSERT_EQ(plain.has_value(), better.has_value()) << "attempt " << i;
    if (!plain) continue;
    ++feasible;
    EXPECT_GE(better->l_star, plain->l_star - 1e-9) << "attempt " << i;
    raised += better->l_star > plain->l_star + 1e-6;
  }
  EXPECT_GE(feasible, 5);
  EXPECT_GE(raised, 1) << "of " << feasible << " feasible restarts";
}

// The programs' --synthesis-solver names: "nlopt" and "codex" (use_fast_codex_sqp), anything else
// refused by name; the fast setting's candidates pass the same independent check, their l_bar the
// exact LP's although the solver saw the smoothed l*.
TEST(Synthesizer, SolverNamesSelectNloptOrTheFastCodexSetting) {
  EXPECT_EQ(codex::parse_synthesis_solver("nlopt"), codex::SynthesisSolver::kNloptSlsqp);
  EXPECT_EQ(codex::parse_synthesis_solver("codex"), codex::SynthesisSolver::kCodexSqp);
  for (const char* bad : {"", "NLopt", "codex_sqp", "slsqp", "codex "}) {
    try {
      codex::parse_synthesis_solver(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("synthesis solver '" + std::string(bad) +
                                           "' is not one of nlopt"),
                std::string::npos)
          << e.what();
    }
  }
  for (const auto s : {codex::SynthesisSolver::kNloptSlsqp, codex::SynthesisSolver::kCodexSqp})
    EXPECT_EQ(codex::parse_synthesis_solver(codex::synthesis_solver_name(s)), s);
  codex::SynthesisOptions o;
  codex::use_synthesis_solver(o, codex::SynthesisSolver::kCodexSqp);
  EXPECT_EQ(o.solver, codex::SynthesisSolver::kCodexSqp);
  EXPECT_TRUE(o.sqp_step_regularisation);
  EXPECT_EQ(o.sqp_regularisation_resets, 0);
  EXPECT_EQ(o.problem.l_star_smoothing, 3e-3);
  EXPECT_EQ(o.sqp_polish_evaluations, 75);
  EXPECT_EQ(o.sqp_polish_regularisation_resets, 1);
  codex::SynthesisOptions n;
  codex::use_synthesis_solver(n, codex::SynthesisSolver::kNloptSlsqp);
  EXPECT_EQ(n.solver, codex::SynthesisSolver::kNloptSlsqp);
  EXPECT_EQ(n.problem.l_star_smoothing, 0.0);
  synthesize_and_check(codex::testing::spray_bottle(), codex::testing::spray_bottle_bounds(),
                       spray_bottle_fcl_parts(), spray_bottle_trigger(),
                       "spray bottle, fast codex sqp", 3, false, o.solver, 1,
                       o.sqp_step_regularisation, o.problem.l_star_smoothing);
}

TEST(Synthesizer, MeshCandidatesPassAnIndependentCheck) {
  const auto mesh = codex::testing::uv_sphere(0.045, 24, 48);
  const codex::MeshSdf sdf(mesh);
  synthesize_and_check(sdf, mesh.bounds(), one(codex::make_collision_geometry(mesh)), std::nullopt,
                       "mesh", 5);
}

// A large mesh solved on its grid (MeshObject) and checked on the exact MeshSdf: every candidate
// passes the independent check on the exact mesh, to the exact check's slack.
TEST(Synthesizer, GridSolvedCandidatesHoldOnTheExactMesh) {
  const auto mesh = codex::testing::uv_sphere(0.045, 40, 80);  // 6,240 triangles
  codex::MeshObjectOptions mo;
  mo.threads = 2;
  const codex::MeshObject object(mesh, "sphere mesh", mo);
  ASSERT_NE(object.grid(), nullptr);
  const codex::LeapHand hand;
  codex::SynthesisOptions o;
  o.candidates_wanted = 3;
  o.max_attempts = 120;
  o.num_threads = 2;
  o.seed = 21;
  codex::FunctionalGraspSynthesizer<codex::GridSdf, codex::LeapHand, codex::MeshSdf> synth(
      hand, *object.grid(), object.bounds(), std::nullopt, o, &object.exact());
  const auto result = synth.run();
  ASSERT_EQ(result.candidates.size(), 3u) << result.reason;
  for (const auto& c : result.candidates)
    recheck(c, object.exact(), one(codex::make_collision_geometry(mesh)), o, std::nullopt,
            "grid-solved mesh", o.exact_check_slack);
  std::printf("grid-solved: %d feasible, %d refused by the exact check, of %d attempts\n",
              result.stats.feasible, result.stats.failed_exact_check, result.stats.attempts);
}

// The exact check refuses what only the solver's field allows: solved on a 4.5 cm sphere and
// checked on a 4.3 cm one, no contact is within tolerance and nothing is kept.
TEST(Synthesizer, TheExactCheckRefusesCandidatesOffTheExactSurface) {
  const codex::LeapHand hand;
  const codex::Sphere solver_field(0.045), exact(0.043);
  codex::SynthesisOptions o;
  o.candidates_wanted = 2;
  o.max_attempts = 16;
  o.num_threads = 2;
  codex::FunctionalGraspSynthesizer<codex::Sphere> synth(
      hand, solver_field, {Vector3::Constant(-0.045), Vector3::Constant(0.045)}, std::nullopt, o,
      &exact);
  const auto result = synth.run();
  EXPECT_TRUE(result.candidates.empty());
  EXPECT_GT(result.stats.failed_exact_check, 0);
  EXPECT_EQ(result.stats.feasible, 0);
}

TEST(Synthesizer, SameSeedAndThreadsGiveTheSameCandidates) {
  const codex::LeapHand hand;
  const codex::Box b(Vector3(0.03, 0.04, 0.06));
  codex::SynthesisOptions o;
  o.num_threads = 2;
  o.seed = 77;
  o.candidates_wanted = 3;
  codex::FunctionalGraspSynthesizer<codex::Box> s1(
      hand, b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()), std::nullopt, o);
  codex::FunctionalGraspSynthesizer<codex::Box> s2(
      hand, b, Eigen::AlignedBox3d(-b.half_extents(), b.half_extents()), std::nullopt, o);
  const auto r1 = s1.run(), r2 = s2.run();
  ASSERT_EQ(r1.candidates.size(), r2.candidates.size());
  for (std::size_t i = 0; i < r1.candidates.size(); ++i) {
    EXPECT_EQ(r1.candidates[i].q, r2.candidates[i].q);
    EXPECT_EQ(r1.candidates[i].attempt, r2.candidates[i].attempt);
  }
}

TEST(Synthesizer, StoppedRunsResumeWithTheSameRestarts) {
  const codex::LeapHand hand;
  const codex::Sphere s(0.045);
  const Eigen::AlignedBox3d box(Vector3::Constant(-0.045), Vector3::Constant(0.045));
  codex::SynthesisOptions o;
  o.num_threads = 2;
  o.candidates_wanted = 100;
  o.max_attempts = 8;
  o.min_palm_separation_m = 0;
  codex::FunctionalGraspSynthesizer<codex::Sphere> whole(hand, s, box, std::nullopt, o);
  const auto all = whole.run();
  // Stop after the first batch (attempts 0 and 1), then resume from attempt 2.
  codex::FunctionalGraspSynthesizer<codex::Sphere> first(hand, s, box, std::nullopt, o);
  const auto a = first.run(codex::StopAfterSteps(1));
  EXPECT_EQ(a.stats.attempts, 2);
  o.first_attempt = 2;
  o.max_attempts = 6;
  codex::FunctionalGraspSynthesizer<codex::Sphere> rest(hand, s, box, std::nullopt, o);
  const auto b = rest.run();
  std::vector<int> merged;
  for (const auto& c : a.candidates) merged.push_back(c.attempt);
  for (const auto& c : b.candidates) merged.push_back(c.attempt);
  std::vector<int> expected;
  for (const auto& c : all.candidates) expected.push_back(c.attempt);
  std::sort(merged.begin(), merged.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(merged, expected);
}

TEST(Synthesizer, BadOrInfeasibleRequestsAreReported) {
  const codex::LeapHand hand;
  const codex::Sphere s(0.04);
  const Eigen::AlignedBox3d box(Vector3::Constant(-0.04), Vector3::Constant(0.04));
  codex::SynthesisOptions o;
  codex::ActuationSpec act;
  act.d_act_object = Vector3::Zero();
  EXPECT_THROW((codex::FunctionalGraspSynthesizer<codex::Sphere>(hand, s, box, act, o)),
               codex::Error);
  act.d_act_object = Vector3(std::nan(""), 0, 0);
  EXPECT_THROW((codex::FunctionalGraspSynthesizer<codex::Sphere>(hand, s, box, act, o)),
               codex::Error);
  act.d_act_object = Vector3(-1, 0, 0);
  act.allowed_fingers.clear();
  EXPECT_THROW((codex::FunctionalGraspSynthesizer<codex::Sphere>(hand, s, box, act, o)),
               codex::Error);
  act.allowed_fingers = {static_cast<codex::LeapFinger>(7)};
  EXPECT_THROW((codex::FunctionalGraspSynthesizer<codex::Sphere>(hand, s, box, act, o)),
               codex::Error);
  act.allowed_fingers = {codex::LeapFinger::kIndex};
  act.p_act_object = Vector3(0.5, 0, 0);  // far off the surface
  codex::FunctionalGraspSynthesizer<codex::Sphere> far(hand, s, box, act, o);
  const auto r = far.run();
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_NE(r.reason.find("from the surface"), std::string::npos) << r.reason;
  o.candidates_wanted = 0;
  EXPECT_THROW((codex::FunctionalGraspSynthesizer<codex::Sphere>(hand, s, box, std::nullopt, o)),
               codex::Error);
  o.candidates_wanted = 1;
  // Options a synthesizer refuses, with the field named in the error.
  const auto expect_refused = [&](const codex::SynthesisOptions& bad_options,
                                  const std::string& accepted, const std::string& named) {
    try {
      codex::FunctionalGraspSynthesizer<codex::Sphere> bad(hand, s, box, std::nullopt,
                                                           bad_options);
      FAIL() << accepted << " was accepted";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  o.sqp_nonmonotone_memory = 0;
  expect_refused(o, "sqp_nonmonotone_memory 0", "sqp_nonmonotone_memory");
  o.sqp_nonmonotone_memory = 1;
  o.sqp_regularisation_resets = -2;
  expect_refused(o, "sqp_regularisation_resets -2", "sqp_regularisation_resets");
  o.sqp_regularisation_resets = 1;
  o.sqp_polish_regularisation_resets = -2;
  expect_refused(o, "sqp_polish_regularisation_resets -2", "sqp_polish_regularisation_resets");
  o.sqp_polish_regularisation_resets = 1;
  o.sqp_polish_evaluations = -1;
  expect_refused(o, "sqp_polish_evaluations -1", "SynthesisOptions::sqp_polish_evaluations");
  o.sqp_polish_evaluations = 0;
  // A speck (a mesh in millimetres read as metres and scaled down by 1e-6, say) is refused by size.
  o.candidates_wanted = 1;
  const codex::Sphere speck(4e-8);
  const Eigen::AlignedBox3d speck_box(Vector3::Constant(-4e-8), Vector3::Constant(4e-8));
  try {
    codex::FunctionalGraspSynthesizer<codex::Sphere> tiny(hand, speck, speck_box, std::nullopt, o);
    FAIL() << "a 80 nm object was accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("min_object_size_m"), std::string::npos) << e.what();
  }
}

// The one callback protocol (codex/callbacks.hpp) on synthesis: found of wanted, stop after a batch.
TEST(SynthesizerCallbacks, ReportsFoundOfWantedAndStopsAfterTheBatch) {
  const codex::LeapHand hand;
  const codex::Sphere ball(0.04);
  const Eigen::AlignedBox3d box(codex::Vector3::Constant(-0.04), codex::Vector3::Constant(0.04));
  codex::SynthesisOptions o;
  o.candidates_wanted = 50;
  o.max_attempts = 6;
  o.num_threads = 2;
  codex::FunctionalGraspSynthesizer<codex::Sphere> synth(hand, ball, box, std::nullopt, o);
  codex::testing::CallbackRecorder r;
  r.stop_at = 2;
  const auto result = synth.run(r);
  EXPECT_EQ(result.stats.attempts, 4);  // two batches of two restarts
  EXPECT_EQ(r.begins, 1);
  EXPECT_EQ(r.ends, 1);
  ASSERT_EQ(r.seen.size(), 2u);
  EXPECT_EQ(r.seen.back().planned, 50);
  EXPECT_LE(r.seen.front().done, r.seen.back().done);
}

}  // namespace
