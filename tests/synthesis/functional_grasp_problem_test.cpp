#include <codex/geometry/so3_sampling.hpp>
#include <codex/synthesis/functional_grasp_problem.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace {

using codex::Vector3;

// A random configuration: the palm at distance from center in a random orientation, every joint
// within the middle 60 % of its range.
std::array<double, 22> random_configuration(const codex::LeapHand& hand, const Vector3& center,
                                            double distance, std::mt19937_64& gen) {
  std::array<double, 22> x{};
  const codex::Pose palm = codex::make_pose<double>(
      codex::random_rotation(gen), center + distance * codex::random_normal3(gen).normalized());
  const Vector3 r = codex::so3_log(palm.linear());
  for (int k = 0; k < 3; ++k) {
    x[k] = palm.translation()(k);
    x[3 + k] = r(k);
  }
  for (int j = 0; j < 16; ++j)
    x[6 + j] = hand.tree().lower_limits()(j) +
               std::uniform_real_distribution<double>(0.2, 0.8)(gen) *
                   (hand.tree().upper_limits()(j) - hand.tree().lower_limits()(j));
  return x;
}

template <typename Object>
void check_gradients(const Object& object, const Eigen::AlignedBox3d& bounds, bool with_table,
                     std::uint64_t seed, bool exclude_actuation_finger = false,
                     double l_star_smoothing = 0) {
  const codex::LeapHand hand;
  codex::FunctionalGraspOptions o;
  o.l_star_smoothing = l_star_smoothing;
  o.finger_collision = true;  // its rows' gradients are checked too
  if (with_table) o.table_height_m = bounds.min().z();
  codex::ActuationSpec act;
  act.p_act_object = Vector3(bounds.max().x(), 0, 0);
  act.d_act_object = Vector3(-1, 0, 0);
  act.exclude_from_force_closure = exclude_actuation_finger;
  codex::FunctionalGraspProblem<Object> problem(hand, object, o, act, codex::LeapFinger::kIndex);
  const int m = problem.num_constraints();
  std::mt19937_64 gen(seed);
  int compared = 0, objective_compared = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::array<double, 22> x = random_configuration(hand, bounds.center(), 0.12, gen);
    problem.set_contact_tangents(x.data());
    std::vector<double> c(m), jac(m * 22), cp(m), cm(m), c0(m);
    problem.constraints(x.data(), c.data(), jac.data());
    std::array<double, 22> g;
    problem.objective(x.data(), g.data());
    const double h = 1e-7;
    for (int k = 0; k < 22; ++k) {
      auto xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      problem.constraints(xp.data(), cp.data(), nullptr);
      problem.constraints(xm.data(), cm.data(), nullptr);
      problem.constraints(x.data(), c0.data(), nullptr);
      for (int i = 0; i < m; ++i) {
        const double fwd = (cp[i] - c0[i]) / h, bwd = (c0[i] - cm[i]) / h;
        if (std::abs(fwd - bwd) > 1e-3 * std::max({std::abs(fwd), std::abs(bwd), 1e-2}))
          continue;  // a kink (sample switch)
        EXPECT_NEAR(jac[i * 22 + k], (cp[i] - cm[i]) / (2 * h),
                    1e-5 * std::max(1.0, std::abs(jac[i * 22 + k])))
            << "constraint " << i << " variable " << k << " trial " << trial;
        ++compared;
      }
      const double fp = problem.objective(xp.data(), nullptr),
                   fm = problem.objective(xm.data(), nullptr),
                   f0 = problem.objective(x.data(), nullptr);
      // A step J in the value between x and one neighbour moves the central difference by J / 2h
      // and shows as fp + fm - 2 f0 = J (a smooth value gives f'' h^2, ~1e-14 here). Only a step
      // below 2h times the tolerance leaves the comparison meaningful; a larger one is a kink at
      // this scale (the smoothed V's Newton path changes with the LP's basis, which moves V by
      // ~1e-10) and the point is skipped.
      const double tolerance = 1e-5 * std::max(1.0, std::abs(g[k]));
      if (std::abs((fp - f0) - (f0 - fm)) < 2 * h * tolerance) {
        EXPECT_NEAR(g[k], (fp - fm) / (2 * h), tolerance)
            << "objective variable " << k << " trial " << trial;
        ++objective_compared;
      }
    }
    // The SQP's order at an accepted point: a value call, then the gradient call at the same x,
    // which reuses the value call's SDF queries. Both agree exactly with the first evaluation
    // here (made before any other x was visited).
    std::vector<double> c_again(m), jac_again(m * 22);
    problem.constraints(x.data(), c0.data(), nullptr);
    problem.constraints(x.data(), c_again.data(), jac_again.data());
    EXPECT_EQ(c0, c) << "trial " << trial;
    EXPECT_EQ(c_again, c) << "trial " << trial;
    EXPECT_EQ(jac_again, jac) << "trial " << trial;
  }
  EXPECT_GT(compared, 6 * 22 * m / 2);
  EXPECT_GT(objective_compared, 6 * 22 / 2);
}

TEST(FunctionalGraspProblem, GradientsOnABoxWithATable) {
  const codex::Box box(Vector3(0.04, 0.03, 0.06));
  check_gradients(box, Eigen::AlignedBox3d(-box.half_extents(), box.half_extents()), true, 901);
}
TEST(FunctionalGraspProblem, GradientsOnASphere) {
  const codex::Sphere sphere(0.05);
  check_gradients(sphere, Eigen::AlignedBox3d(Vector3::Constant(-0.05), Vector3::Constant(0.05)),
                  false, 902);
}
TEST(FunctionalGraspProblem, GradientsOnACylinder) {
  const codex::Cylinder cyl(0.03, 0.08);
  check_gradients(cyl, Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)),
                  true, 903);
}

// With the barrier-smoothed objective (l_star_smoothing > 0) the objective's gradient is V's,
// chained through the same contact Jacobians; the constraints keep the exact l*.
TEST(FunctionalGraspProblem, GradientsWithTheSmoothedObjective) {
  const codex::Box box(Vector3(0.04, 0.03, 0.06));
  check_gradients(box, Eigen::AlignedBox3d(-box.half_extents(), box.half_extents()), true, 905,
                  false, 3e-3);
  const codex::Cylinder cyl(0.03, 0.08);
  check_gradients(cyl, Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)),
                  false, 906, false, 1e-2);
}

// The smoothed objective is -V, within kappa (and the barrier's log term) of -l*, and never above
// the exact objective's -l* by more than that; the force-closure constraint row is the exact one.
TEST(FunctionalGraspProblem, SmoothedObjectiveIsCloseToLStarAndLeavesTheConstraintExact) {
  const codex::LeapHand hand;
  const codex::Sphere sphere(0.045);
  codex::FunctionalGraspOptions exact_options, smooth_options;
  smooth_options.l_star_smoothing = 1e-3;
  codex::FunctionalGraspProblem<codex::Sphere> exact(hand, sphere, exact_options, std::nullopt,
                                                     codex::LeapFinger::kIndex);
  codex::FunctionalGraspProblem<codex::Sphere> smooth(hand, sphere, smooth_options, std::nullopt,
                                                      codex::LeapFinger::kIndex);
  std::mt19937_64 gen(907);
  int optimal = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::array<double, 22> x = random_configuration(hand, Vector3::Zero(), 0.1, gen);
    exact.set_contact_tangents(x.data());
    smooth.set_contact_tangents(x.data());
    const double f_exact = exact.objective(x.data(), nullptr);
    const double f_smooth = smooth.objective(x.data(), nullptr);
    const auto ce = exact.evaluate_constraints(x.data());
    const auto cs = smooth.evaluate_constraints(x.data());
    EXPECT_EQ(ce.force_closure, cs.force_closure) << "trial " << trial;
    if (ce.force_closure >= 0.3 + 1.0) continue;  // LP not optimal: both report the same floor
    ++optimal;
    // l_tau in [l* - kappa, l*], and V = l_tau + tau sum log(gap) with gaps in (tau-ish, 1 + kappa]
    // when l* > 0: V <= l* + kappa^2 and l* - V <= kappa (1 + |log(kappa / m)|)-ish.
    const double kappa = 1e-3;
    EXPECT_LE(std::abs(f_smooth - f_exact), kappa * (1 + std::abs(std::log(kappa / 16))))
        << "trial " << trial;
    if (f_exact < 0) {
      EXPECT_GE(f_smooth, f_exact - kappa * kappa - 1e-12) << "trial " << trial;
    }
  }
  EXPECT_GT(optimal, 20);
}

TEST(FunctionalGraspProblem, RejectsBadSmoothing) {
  const codex::LeapHand hand;
  const codex::Sphere sphere(0.05);
  for (double bad : {-1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    codex::FunctionalGraspOptions o;
    o.l_star_smoothing = bad;
    try {
      codex::FunctionalGraspProblem<codex::Sphere> p(hand, sphere, o, std::nullopt,
                                                     codex::LeapFinger::kIndex);
      FAIL() << "accepted l_star_smoothing = " << bad;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find("FunctionalGraspOptions::l_star_smoothing"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(FunctionalGraspProblem, GradientsWithoutTheActuationFingerInForceClosure) {
  const codex::Cylinder cyl(0.03, 0.08);
  check_gradients(cyl, Eigen::AlignedBox3d(Vector3(-0.03, -0.03, -0.08), Vector3(0.03, 0.03, 0.08)),
                  true, 904, true);
}

// With exclude_from_force_closure, l* (objective and constraint) is the metric over the three
// other fingertips; without it, over all four.
TEST(FunctionalGraspProblem, ForceClosureLeavesOutTheActuationFingerWhenAsked) {
  const codex::LeapHand hand;
  const codex::Sphere sphere(0.04);
  codex::FunctionalGraspOptions o;
  codex::ActuationSpec act;
  act.p_act_object = Vector3(0.04, 0, 0);
  act.d_act_object = Vector3(-1, 0, 0);
  std::array<double, 22> x{};
  x[0] = -0.05;
  x[2] = 0.09;
  for (int j = 0; j < 16; ++j)
    x[6 + j] = 0.5 * (hand.tree().lower_limits()(j) + hand.tree().upper_limits()(j));
  codex::MinWeightMetric metric(o.friction);
  for (const auto finger : {codex::LeapFinger::kMiddle, codex::LeapFinger::kThumb}) {
    for (const bool exclude : {false, true}) {
      act.exclude_from_force_closure = exclude;
      codex::FunctionalGraspProblem<codex::Sphere> problem(hand, sphere, o, act, finger);
      problem.set_contact_tangents(x.data());
      const auto& all = problem.contacts();
      const auto& held = problem.force_closure_contacts();
      ASSERT_EQ(all.size(), 4u);
      ASSERT_EQ(held.size(), exclude ? 3u : 4u);
      std::vector<codex::Contact> expected;
      for (int i = 0; i < 4; ++i)
        if (!exclude || codex::FunctionalGraspProblem<codex::Sphere>::finger(i) != finger)
          expected.push_back(all[static_cast<std::size_t>(i)]);
      for (std::size_t k = 0; k < held.size(); ++k)
        EXPECT_EQ((held[k].p_object - expected[k].p_object).norm(), 0.0) << k;
      EXPECT_DOUBLE_EQ(problem.num_wrench_edges(), double(held.size()) * o.friction.num_edges);
      // A grasp that is not in force closure gives the LP's infeasible fallback; one that is
      // gives -l*. Either way the objective must match an independent evaluation.
      const auto sol = metric.evaluate(expected);
      const double f = problem.objective(x.data(), nullptr);
      if (sol.status == codex::LpStatus::kOptimal)
        EXPECT_NEAR(f, -sol.l_star, 1e-12);
      else
        EXPECT_NEAR(f, 1.0 / problem.num_wrench_edges(), 1e-12);
      const auto values = problem.evaluate_constraints(x.data());
      const double l_bar = sol.status == codex::LpStatus::kOptimal ? sol.l_bar : -1.0;
      EXPECT_NEAR(values.force_closure, o.l_bar_min - l_bar, 1e-12);
    }
  }
}

// The finger-finger rows: satisfied with the fingers straight and apart, violated by centimetres
// when the index and middle fingers are spread into each other, and absent when switched off (the
// default for now).
TEST(FunctionalGraspProblem, FingersMayNotPassThroughEachOther) {
  const codex::LeapHand hand;
  const codex::Sphere sphere(0.04);
  codex::FunctionalGraspOptions o;
  o.finger_collision = true;
  codex::FunctionalGraspProblem<codex::Sphere> problem(hand, sphere, o, std::nullopt,
                                                       codex::LeapFinger::kIndex);
  const int m = problem.num_constraints();
  std::array<double, 22> x{};
  x[2] = 0.3;  // palm well away from the object
  std::vector<double> c(static_cast<std::size_t>(m));
  problem.constraints(x.data(), c.data(), nullptr);
  const auto apart = problem.evaluate_constraints(x.data());
  ASSERT_EQ(apart.finger_collision.size(), 6u);
  for (double v : apart.finger_collision) EXPECT_LT(v, 0) << "straight fingers collide";
  // Motor 0 and motor 4 spread the index and middle fingers sideways; towards each other for one
  // of the two signs.
  double worst_overlap = -1;
  for (double sign : {-1.0, 1.0}) {
    auto xs = x;
    xs[6 + 0] = sign * 1.0;
    xs[6 + 4] = -sign * 1.0;
    worst_overlap =
        std::max(worst_overlap, problem.evaluate_constraints(xs.data()).finger_collision[0]);
  }
  EXPECT_GT(worst_overlap, 0.01);  // index into middle by more than a centimetre
  EXPECT_GE(problem.evaluate_constraints(x.data()).worst(), apart.worst());

  codex::FunctionalGraspProblem<codex::Sphere> without(hand, sphere, codex::FunctionalGraspOptions{},
                                                       std::nullopt,
                                                       codex::LeapFinger::kIndex);
  EXPECT_EQ(without.num_constraints(), m - 6);
  EXPECT_TRUE(without.evaluate_constraints(x.data()).finger_collision.empty());
}

TEST(FunctionalGraspProblem, RejectsBadActuation) {
  const codex::LeapHand hand;
  const codex::Sphere sphere(0.05);
  codex::ActuationSpec act;
  act.d_act_object = Vector3(0, 0, 0);
  EXPECT_THROW((codex::FunctionalGraspProblem<codex::Sphere>(hand, sphere, {}, act,
                                                             codex::LeapFinger::kIndex)),
               codex::Error);
  act.d_act_object = Vector3(0, 0, 1);
  act.p_act_object = Vector3(std::nan(""), 0, 0);
  EXPECT_THROW((codex::FunctionalGraspProblem<codex::Sphere>(hand, sphere, {}, act,
                                                             codex::LeapFinger::kIndex)),
               codex::Error);
}

}  // namespace
