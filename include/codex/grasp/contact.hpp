// Contacts and the friction model for force-closure metrics.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <optional>
#include <span>
#include <string>

namespace codex {

// One point contact of a hard finger with friction, in the object frame.
struct Contact {
  Vector3 p_object = Vector3::Zero();   // contact point (metres)
  Vector3 n_object = Vector3::UnitZ();  // inward unit surface normal (points into the object)
  // Direction the first friction-pyramid edge leans towards (edge j at angle 2 pi j / ns from it,
  // about the normal). Projected on the tangent plane. Without it, contact_frame(n_object) picks
  // the default: the object-frame x axis projected on the tangent plane (the y axis when |n_x| >
  // 0.9).
  std::optional<Vector3> tangent_object;
  // Friction coefficient of this contact; without it, FrictionModel::mu applies.
  std::optional<double> mu;
};

// What is shared by all contacts of a grasp.
struct FrictionModel {
  double mu = 0.5;    // Coulomb friction coefficient (the paper's experiments use 0.5)
  int num_edges = 4;  // ns, edges of the linearised friction cone (any ns >= 3)
  // Torques are divided by this length (metres) before entering the wrench matrix. The min-weight
  // metric l* is exactly invariant to it (it only rescales rows of W); the Ferrari–Canny epsilon is
  // not, and GraspIt! uses the object's largest radius here. 1 = no scaling, as FRoGGeR.
  double torque_scale = 1.0;
};

namespace detail {

inline void validate_friction_model(const FrictionModel& model) {
  require_positive("FrictionModel::mu", model.mu);
  if (model.num_edges < 3)
    throw_bad_argument("FrictionModel::num_edges", std::to_string(model.num_edges), "must be >= 3");
  require_positive("FrictionModel::torque_scale", model.torque_scale);
}

// Checks every contact; the error names the contact by index and field. The happy path builds no
// strings (it runs on every metric evaluation).
inline void validate_contacts(std::span<const Contact> contacts) {
  if (contacts.empty()) throw_bad_argument("contacts", "{}", "must hold at least one contact");
  const auto name = [](std::size_t i, const char* field) {
    return "contacts[" + std::to_string(i) + "]." + field;
  };
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (!c.p_object.allFinite()) require_finite(name(i, "p_object"), c.p_object);
    const double n2 = c.n_object.squaredNorm();
    if (!(std::abs(n2 - 1.0) <= kUnitTolerance)) require_unit(name(i, "n_object"), c.n_object);
    if (c.tangent_object && !c.tangent_object->allFinite())
      require_finite(name(i, "tangent_object"), *c.tangent_object);
    if (c.mu && !(*c.mu > 0.0 && std::isfinite(*c.mu))) require_positive(name(i, "mu"), *c.mu);
  }
}

}  // namespace detail
}  // namespace codex
