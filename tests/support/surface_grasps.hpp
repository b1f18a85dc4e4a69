// Random contacts on the surfaces of analytic shapes (sphere, box, cylinder), for tests and
// benchmarks of the force-closure metrics. Normals point into the object.
#pragma once

#include <codex/geometry/so3_sampling.hpp>
#include <codex/grasp/contact.hpp>
#include <codex/grasp/min_weight.hpp>

#include <random>
#include <vector>

namespace codex::testing {

enum class Shape { kSphere, kBox, kCylinder };

inline const char* shape_name(Shape s) {
  return s == Shape::kSphere ? "sphere" : s == Shape::kBox ? "box" : "cylinder";
}

// One point uniformly on the surface: sphere radius 0.04 m, box half-extents (0.05, 0.03, 0.02) m,
// cylinder radius 0.03 m and half-height 0.06 m.
template <typename Generator>
Contact random_surface_contact(Shape shape, Generator& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Contact c;
  switch (shape) {
    case Shape::kSphere: {
      const Vector3 dir = random_normal3(gen).normalized();
      c.p_object = 0.04 * dir;
      c.n_object = -dir;
      break;
    }
    case Shape::kBox: {
      const Vector3 h(0.05, 0.03, 0.02);
      const Vector3 area(h.y() * h.z(), h.x() * h.z(), h.x() * h.y());
      double pick = u01(gen) * area.sum();
      int axis = 0;
      while (axis < 2 && pick > area(axis)) pick -= area(axis++);
      const double sign = u01(gen) < 0.5 ? -1.0 : 1.0;
      for (int k = 0; k < 3; ++k) c.p_object(k) = h(k) * u(gen);
      c.p_object(axis) = sign * h(axis);
      c.n_object = Vector3::Zero();
      c.n_object(axis) = -sign;
      break;
    }
    case Shape::kCylinder: {
      const double r = 0.03, hh = 0.06;
      const double side = 2.0 * r * hh * 2.0, caps = 2.0 * r * r;  // areas / pi
      const double angle = std::acos(-1.0) * u(gen);
      if (u01(gen) * (side + caps) < side) {
        c.p_object = Vector3(r * std::cos(angle), r * std::sin(angle), hh * u(gen));
        c.n_object = -Vector3(std::cos(angle), std::sin(angle), 0.0);
      } else {
        const double rad = r * std::sqrt(u01(gen));
        const double sign = u01(gen) < 0.5 ? -1.0 : 1.0;
        c.p_object = Vector3(rad * std::cos(angle), rad * std::sin(angle), sign * hh);
        c.n_object = Vector3(0, 0, -sign);
      }
      break;
    }
  }
  return c;
}

template <typename Generator>
std::vector<Contact> random_surface_grasp(Shape shape, int num_contacts, Generator& gen) {
  std::vector<Contact> grasp;
  for (int i = 0; i < num_contacts; ++i) grasp.push_back(random_surface_contact(shape, gen));
  return grasp;
}

// Rejection-samples grasps until `count` are in force closure with l_bar >= min_l_bar.
template <typename Generator>
std::vector<std::vector<Contact>> random_force_closure_grasps(Shape shape, int num_contacts,
                                                              const FrictionModel& model, int count,
                                                              Generator& gen,
                                                              double min_l_bar = 0.05) {
  MinWeightMetric metric(model);
  std::vector<std::vector<Contact>> out;
  for (int attempt = 0; static_cast<int>(out.size()) < count && attempt < 1000000; ++attempt) {
    auto grasp = random_surface_grasp(shape, num_contacts, gen);
    const auto& sol = metric.evaluate(grasp);
    if (sol.in_force_closure && sol.l_bar >= min_l_bar) out.push_back(std::move(grasp));
  }
  return out;
}

}  // namespace codex::testing
