#include <codex/grasp/min_weight.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "../support/surface_grasps.hpp"
#include "certificate.hpp"

namespace {

using codex::Contact;
using codex::FrictionModel;
using codex::Matrix3;
using codex::MinWeightMetric;
using codex::Vector3;
using codex::testing::Shape;

// Contacts at the vertices of a regular tetrahedron on a sphere of radius r, normals inward.
std::vector<Contact> tetrahedral_grasp(double r) {
  std::vector<Contact> out;
  for (const Vector3& v :
       {Vector3(1, 1, 1), Vector3(1, -1, -1), Vector3(-1, 1, -1), Vector3(-1, -1, 1)}) {
    Contact c;
    c.p_object = r * v.normalized();
    c.n_object = -v.normalized();
    out.push_back(c);
  }
  return out;
}

TEST(MinWeightMetric, TetrahedralGraspOnASphereIsInForceClosure) {
  for (double mu : {0.2, 0.5, 1.0})
    for (int ns : {3, 4, 8}) {
      MinWeightMetric metric({mu, ns, 1.0});
      const auto& sol = metric.evaluate(tetrahedral_grasp(0.05));
      EXPECT_TRUE(sol.in_force_closure) << "mu " << mu << " ns " << ns;
      EXPECT_GT(sol.l_bar, 0.0);
      EXPECT_LE(sol.l_star, 1.0 / (4 * ns) + 1e-15);
    }
}

TEST(MinWeightMetric, TwoAntipodalContactsAreNotInForceClosure) {
  std::vector<Contact> grasp(2);
  grasp[0].p_object = Vector3(0.03, 0, 0);
  grasp[0].n_object = Vector3(-1, 0, 0);
  grasp[1].p_object = Vector3(-0.03, 0, 0);
  grasp[1].n_object = Vector3(1, 0, 0);
  MinWeightMetric metric({0.5, 8, 1.0});
  const auto& sol = metric.evaluate(grasp);
  EXPECT_FALSE(sol.in_force_closure);
  EXPECT_FALSE(sol.full_rank);  // no torque about the x axis
}

TEST(MinWeightMetric, NormalsInOneHalfSpaceAreNotInForceClosure) {
  std::mt19937_64 gen(41);
  MinWeightMetric metric({0.5, 4, 1.0});
  int tested = 0;
  for (int k = 0; k < 2000 && tested < 200; ++k) {
    // Every contact on the sphere's bottom cap, normals within 60 degrees of +z: with mu = 0.5
    // (cone half-angle 26.6 degrees) every pyramid edge pushes upwards, so nothing can pull the
    // object down.
    auto grasp = codex::testing::random_surface_grasp(Shape::kSphere, 5, gen);
    bool in_cap = true;
    for (const auto& c : grasp) in_cap = in_cap && c.n_object.z() > 0.5;
    if (!in_cap) {
      for (auto& c : grasp) {
        if (c.n_object.z() < 0) {
          c.p_object.z() = -c.p_object.z();
          c.n_object.z() = -c.n_object.z();
        }
        if (c.n_object.z() <= 0.5) {
          c.n_object = Vector3(0.3 * c.n_object.x(), 0.3 * c.n_object.y(), 1.0).normalized();
          c.p_object = -0.04 * c.n_object;
        }
      }
    }
    EXPECT_FALSE(metric.evaluate(grasp).in_force_closure);
    ++tested;
  }
}

TEST(MinWeightMetric, CoincidentContactsAreValidButNotForceClosure) {
  std::vector<Contact> grasp(3);
  for (auto& c : grasp) {
    c.p_object = Vector3(0, 0, 0.02);
    c.n_object = Vector3(0, 0, -1);
  }
  MinWeightMetric metric;
  EXPECT_NO_THROW({
    const auto& sol = metric.evaluate(grasp);
    EXPECT_FALSE(sol.in_force_closure);
  });
}

TEST(MinWeightMetric, BoundedByOneOverMForRandomGrasps) {
  std::mt19937_64 gen(42);
  MinWeightMetric metric;
  for (int k = 0; k < 500; ++k) {
    const int nc = 2 + k % 5;
    const auto& sol = metric.evaluate(codex::testing::random_surface_grasp(Shape::kBox, nc, gen));
    if (sol.status == codex::LpStatus::kOptimal) {
      EXPECT_LE(sol.l_bar, 1.0 + 1e-12);
    }
  }
}

// Explicit tangents move with the contacts, so a rigid motion of the whole grasp is a rigid motion
// of every pyramid, and l* must not change.
std::vector<Contact> with_explicit_tangents(std::vector<Contact> grasp) {
  for (auto& c : grasp) c.tangent_object = codex::contact_frame(c.n_object).col(0);
  return grasp;
}

TEST(MinWeightMetric, InvariantUnderRigidMotionScalingAndPermutation) {
  std::mt19937_64 gen(43);
  MinWeightMetric metric;
  for (auto shape : {Shape::kSphere, Shape::kBox, Shape::kCylinder}) {
    for (int k = 0; k < 100; ++k) {
      const auto grasp =
          with_explicit_tangents(codex::testing::random_surface_grasp(shape, 4, gen));
      const auto s0 = metric.evaluate(grasp);
      if (s0.status != codex::LpStatus::kOptimal) continue;
      const Matrix3 R = codex::random_rotation(gen);
      const Vector3 t = 0.3 * codex::random_normal3(gen);
      auto moved = grasp, scaled = grasp, shuffled = grasp;
      for (auto& c : moved) {
        c.p_object = R * c.p_object + t;
        c.n_object = R * c.n_object;
        c.tangent_object = R * *c.tangent_object;
      }
      for (auto& c : scaled) c.p_object *= 7.5;
      std::shuffle(shuffled.begin(), shuffled.end(), gen);
      EXPECT_NEAR(metric.evaluate(moved).l_star, s0.l_star, 1e-12);
      EXPECT_NEAR(metric.evaluate(scaled).l_star, s0.l_star, 1e-12);
      EXPECT_NEAR(metric.evaluate(shuffled).l_star, s0.l_star, 1e-12);
      // The torque scale only rescales rows of W.
      MinWeightMetric scaled_torque({0.5, 4, 0.07});
      EXPECT_NEAR(scaled_torque.evaluate(grasp).l_star, s0.l_star, 1e-12);
    }
  }
}

TEST(MinWeightMetric, PyramidOrientationMatters) {
  // Rotating every pyramid about its normal changes l* in general: the tangent is part of the
  // input.
  std::mt19937_64 gen(44);
  MinWeightMetric metric;
  int changed = 0;
  for (int k = 0; k < 50; ++k) {
    auto grasp =
        with_explicit_tangents(codex::testing::random_surface_grasp(Shape::kSphere, 4, gen));
    const double l0 = metric.evaluate(grasp).l_star;
    for (auto& c : grasp) c.tangent_object = Eigen::AngleAxisd(0.3, c.n_object) * *c.tangent_object;
    changed += std::abs(metric.evaluate(grasp).l_star - l0) > 1e-9;
  }
  EXPECT_GT(changed, 25);
}

TEST(MinWeightMetric, PerContactFrictionOverridesTheModel) {
  auto grasp = tetrahedral_grasp(0.04);
  MinWeightMetric low({0.2, 4, 1.0}), high({0.8, 4, 1.0});
  const double l_low = low.evaluate(grasp).l_star;
  for (auto& c : grasp) c.mu = 0.2;
  EXPECT_NEAR(high.evaluate(grasp).l_star, l_low, 1e-14);
}

// l* along a direction of one contact's position (kind 0) or of its renormalised normal (kind 1).
double l_along(MinWeightMetric& metric, const std::vector<Contact>& grasp, int i, int kind,
               const Vector3& v, double t) {
  auto moved = grasp;
  if (kind == 0)
    moved[i].p_object += t * v;
  else
    moved[i].n_object = (grasp[i].n_object + t * v).normalized();
  return metric.evaluate(moved).l_star;
}

// Gradients against central differences. l* is piecewise smooth; a grasp is compared only where it
// is smooth in every probed direction, judged by its forward and backward differences agreeing
// (with ns = 4 opposite pyramid edges are linearly dependent, which makes LP vertices degenerate
// without making the contact gradient ambiguous, so the LP's own degeneracy is not the right
// filter).
void check_gradients(Shape shape, int ns, bool explicit_tangent, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  const FrictionModel model{0.5, ns, 1.0};
  MinWeightMetric metric(model), probe(model);
  auto grasps = codex::testing::random_force_closure_grasps(shape, 4, model, 40, gen, 0.1);
  int checked = 0;
  const double h = 1e-6;
  for (auto grasp : grasps) {
    if (explicit_tangent) grasp = with_explicit_tangents(grasp);
    std::vector<codex::ContactGradient> grad;
    const double l0 = metric.evaluate_with_gradient(grasp, grad).l_star;
    struct Probe {
      double analytic, central;
      std::string what;
    };
    std::vector<Probe> probes;
    bool smooth = true;
    for (int i = 0; i < 4 && smooth; ++i) {
      const Matrix3 frame = codex::contact_frame(grasp[i].n_object);
      for (int kind = 0; kind < 2 && smooth; ++kind) {
        for (int k = 0; k < (kind == 0 ? 3 : 2); ++k) {
          const Vector3 v = kind == 0 ? Vector3(Vector3::Unit(k)) : Vector3(frame.col(k));
          const double lp = l_along(probe, grasp, i, kind, v, h);
          const double lm = l_along(probe, grasp, i, kind, v, -h);
          const double forward = (lp - l0) / h, backward = (l0 - lm) / h;
          const double scale = std::max({std::abs(forward), std::abs(backward), 1e-3});
          if (std::abs(forward - backward) > 1e-3 * scale) {
            smooth = false;
            break;
          }
          const double analytic = kind == 0 ? grad[i].dl_dp.dot(v) : grad[i].dl_dn.dot(v);
          probes.push_back(
              {analytic, (lp - lm) / (2 * h),
               "contact " + std::to_string(i) + (kind == 0 ? " dp" : " dn") + std::to_string(k)});
        }
      }
      EXPECT_NEAR(grad[i].dl_dn.dot(grasp[i].n_object), 0.0, 1e-12);
    }
    if (!smooth) continue;
    double grad_scale = 0.0;
    for (const auto& g : grad) grad_scale = std::max({grad_scale, g.dl_dp.norm(), g.dl_dn.norm()});
    for (const auto& p : probes)
      EXPECT_NEAR(p.analytic, p.central, 1e-5 * grad_scale)
          << codex::testing::shape_name(shape) << " ns " << ns << " " << p.what;
    ++checked;
  }
  EXPECT_GE(checked, 20) << codex::testing::shape_name(shape) << " ns " << ns;
}

// The gradient taken after a value-only evaluate() is evaluate_with_gradient's, exactly, and it
// refuses contacts of another count than the evaluated ones.
TEST(MinWeightMetric, GradientOfTheLastEvaluationIsEvaluateWithGradients) {
  std::mt19937_64 gen(47);
  const FrictionModel model{0.5, 4, 1.0};
  MinWeightMetric a(model), b(model);
  const auto grasps = codex::testing::random_force_closure_grasps(Shape::kBox, 4, model, 10, gen, 0.1);
  for (const auto& grasp : grasps) {
    std::vector<codex::ContactGradient> ga, gb;
    const double la = a.evaluate_with_gradient(grasp, ga).l_star;
    const double value_only = b.evaluate(grasp).l_star;
    const double lb = b.gradient_of_last_evaluation(grasp, gb).l_star;
    EXPECT_EQ(la, value_only);
    EXPECT_EQ(la, lb);
    ASSERT_EQ(ga.size(), gb.size());
    for (std::size_t i = 0; i < ga.size(); ++i) {
      EXPECT_EQ(ga[i].dl_dp, gb[i].dl_dp) << "contact " << i;
      EXPECT_EQ(ga[i].dl_dn, gb[i].dl_dn) << "contact " << i;
    }
  }
  std::vector<codex::ContactGradient> g;
  const std::vector<codex::Contact> three(grasps.front().begin(), grasps.front().begin() + 3);
  try {
    b.gradient_of_last_evaluation(three, g);
    FAIL() << "3 contacts accepted after evaluating 4";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("gradient_of_last_evaluation"), std::string::npos)
        << e.what();
  }
  MinWeightMetric fresh(model);
  EXPECT_THROW(fresh.gradient_of_last_evaluation(grasps.front(), g), codex::Error);
}

TEST(MinWeightMetric, GradientsMatchFiniteDifferencesOnSpheres) {
  check_gradients(Shape::kSphere, 4, false, 45);
  check_gradients(Shape::kSphere, 5, false, 145);
}
TEST(MinWeightMetric, GradientsMatchFiniteDifferencesOnBoxes) {
  check_gradients(Shape::kBox, 4, false, 46);
  check_gradients(Shape::kBox, 3, false, 146);
}
TEST(MinWeightMetric, GradientsMatchFiniteDifferencesOnCylinders) {
  check_gradients(Shape::kCylinder, 4, false, 47);
  check_gradients(Shape::kCylinder, 8, false, 147);
}
TEST(MinWeightMetric, GradientsMatchFiniteDifferencesWithExplicitTangents) {
  check_gradients(Shape::kSphere, 4, true, 48);
}

TEST(MinWeightMetric, ReportCollectsEverything) {
  const auto report = codex::min_weight_report(tetrahedral_grasp(0.05));
  EXPECT_TRUE(report.solution.in_force_closure);
  EXPECT_EQ(report.alpha.size(), 16);
  EXPECT_EQ(report.gradients.size(), 4u);
  EXPECT_LE(report.basis.size(), 6u);
  EXPECT_NEAR(report.alpha.sum(), 1.0, 1e-12);
}

TEST(MinWeightMetric, BadInputIsRejectedByName) {
  const auto expect_error = [](std::vector<Contact> grasp, FrictionModel model,
                               const std::string& name) {
    try {
      MinWeightMetric metric(model);
      metric.evaluate(grasp);
      FAIL() << "accepted bad " << name;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  const auto good = tetrahedral_grasp(0.05);
  expect_error({}, {}, "contacts");
  auto bad = good;
  bad[2].p_object.x() = std::nan("");
  expect_error(bad, {}, "contacts[2].p_object");
  bad = good;
  bad[1].n_object = Vector3(0, 0, 0);
  expect_error(bad, {}, "contacts[1].n_object");
  bad = good;
  bad[3].n_object = Vector3(0, 0, 1.5);
  expect_error(bad, {}, "contacts[3].n_object");
  bad = good;
  bad[0].p_object.y() = INFINITY;
  expect_error(bad, {}, "contacts[0].p_object");
  bad = good;
  bad[0].mu = -0.1;
  expect_error(bad, {}, "contacts[0].mu");
  expect_error(good, {0.0, 4, 1.0}, "FrictionModel::mu");
  expect_error(good, {-1.0, 4, 1.0}, "FrictionModel::mu");
  expect_error(good, {0.5, 2, 1.0}, "FrictionModel::num_edges");
  expect_error(good, {0.5, 4, 0.0}, "FrictionModel::torque_scale");
}

}  // namespace
