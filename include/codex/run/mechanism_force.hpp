// What the mechanism asks of the hand, for report.json's "mechanism": the force at p_act along
// d_act that takes it to its threshold, and the most each candidate's acting finger can press that
// way at its grasp (the servos' torque limit over the finger's longest lever:
// codex/kinematics/fingertip_force.hpp). A candidate whose finger cannot give the force cannot
// actuate, whatever the policy learns.
#pragma once

#include <codex/kinematics/fingertip_force.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/run/task_report.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace codex::run {

// The force the mechanism needs, and how the task gave it.
struct MechanismForceNeed {
  double force_n = 0;           // at p_act along d_act, to the threshold
  bool given_as_force = false;  // the task file's force, not its stiffness times the threshold
  double stiffness = 0;         // the mechanism's spring (N/m or N m/rad), as the task has it
};

// report.json's "mechanism": the need, and per candidate its acting finger's limit (null without
// an acting finger, or where the finger has no lever along d_act).
template <HandModel Hand>
nlohmann::json mechanism_force_record(const Hand& hand,
                                      const std::vector<BasicPrimitiveCandidate<Hand>>& candidates,
                                      const Vector3& d_act_object, const MechanismForceNeed& need) {
  if (!(need.force_n >= 0) || !std::isfinite(need.force_n))
    detail::throw_bad_argument("MechanismForceNeed::force_n", detail::format_value(need.force_n),
                               "must be finite and >= 0");
  nlohmann::json per = nlohmann::json::array();
  int short_of = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const auto& cand = candidates[c];
    if (!cand.actuation_finger) {
      per.push_back({{"candidate", c}, {"finger", nullptr}, {"limit_n", nullptr}});
      continue;
    }
    const Vector3 d_palm = cand.T_object_palm.linear().transpose() * d_act_object;
    const double limit = fingertip_force_limit(hand, cand.q, *cand.actuation_finger, d_palm,
                                               Hand::kJointTorqueLimitNm);
    short_of += limit < need.force_n;
    per.push_back({{"candidate", c},
                   {"finger", std::string(Hand::finger_name(*cand.actuation_finger))},
                   {"limit_n", std::isfinite(limit) ? nlohmann::json(limit) : nlohmann::json()}});
  }
  return {{"force_n", need.force_n},
          {"given_as", need.given_as_force ? "force_n" : "stiffness"},
          {"stiffness", need.stiffness},
          {"joint_torque_limit_nm", Hand::kJointTorqueLimitNm},
          {"candidates_short_of_force", short_of},
          {"finger_limits", per}};
}

// The record in one line: "needs 4.2 N at p_act (from its stiffness); the acting fingers can press
// 3.1-9.8 N at their grasps, 1 candidate(s) short of it".
inline std::string mechanism_force_summary(const nlohmann::json& record) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const auto& f : record.at("finger_limits"))
    if (f.at("limit_n").is_number()) {
      lo = std::min(lo, f.at("limit_n").get<double>());
      hi = std::max(hi, f.at("limit_n").get<double>());
    }
  const int short_of = record.at("candidates_short_of_force").get<int>();
  std::string out =
      "needs " + three_digits(record.at("force_n").get<double>()) + " N at p_act (" +
      (record.at("given_as") == "force_n" ? "actuation.force_n" : "from its stiffness") + ")";
  if (hi > 0)
    out +=
        "; the acting fingers can press " + three_digits(lo) + "-" + three_digits(hi) +
        " N at their grasps" +
        (short_of ? ", " + std::to_string(short_of) + " candidate(s) short of it" : std::string());
  return out;
}

}  // namespace codex::run
