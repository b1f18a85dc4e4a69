// A synthesis request by name (hand, object text, actuation fingers by name) run to the JSON that
// codex-synthesize writes and the Python codex.synthesize() returns, so that both give the same
// fields for the same request:
//
//   {"object": TEXT, "hand": "leap"|"allegro",
//    "candidates": [{"T_object_palm": {"position", "quaternion_wxyz"}, "q_motor_order": [...],
//                    "actuation_finger": NAME|"none", "holds_without_actuation_finger": BOOL,
//                    "contacts": [{"finger", "p", "n"}, ...],
//                    "l_star", "l_bar", "worst_constraint", "solve_time_s", "attempt"}, ...],
//    "stats": {"attempts", "solver_converged", "feasible", "duplicates", "failed_exact_check",
//              "total_time_s"},
//    "synthesis": {"solver": "nlopt_slsqp"|"codex_sqp", "step_regularisation", "l_star_smoothing"},
//    "object_model": {"kind", and for a mesh "triangles", "repair": {counts, "closed"},
//                     "sign": "pseudonormal"|"winding number", "grid_spacing_m"},
//    "reason": why there are no candidates (empty otherwise)}
//
// q_motor_order is in the hand's own joint order (LEAP: motor ids). Needs codex::io.
#pragma once

#include <codex/io/utf8.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/hand_list.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/run/run_files.hpp>
#include <codex/synthesis/object_spec.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/synthesis/synthesizer_instances.hpp>

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace codex::run {

struct SynthesisRequest {
  std::string hand = LeapHand::kName;  // a hand of KnownHands (kinematics/hand_list.hpp), by name
  // With an actuation point: the candidates press p_act along d_act (the inward surface normal,
  // object frame) with one of `fingers`; hold_without_actuation_finger takes force closure (and
  // l*, l_bar) over the other fingertips.
  std::optional<Vector3> p_act, d_act;
  std::vector<std::string> fingers = {"index"};
  bool hold_without_actuation_finger = false;
  SynthesisOptions options;
  MeshObjectOptions mesh;  // how a mesh object is prepared (threads 0: options.num_threads)
};

// Checks what does not depend on the object: the hand's name (one of Hands), p_act and d_act
// together, the fingers' names (the named hand's). Throws codex::Error naming the field.
template <typename Hands = KnownHands>
void validate_synthesis_request(const SynthesisRequest& r) {
  if (!Hands::contains(r.hand))
    throw Error("hand must be one of " + Hands::names() + " (got '" + io::sanitize_utf8(r.hand) +
                "')");
  if (r.p_act.has_value() != r.d_act.has_value())
    throw Error("p_act and d_act go together: give both or neither");
  if (r.hold_without_actuation_finger && !r.p_act)
    throw Error("hold_without_actuation_finger needs p_act and d_act");
  if (r.p_act && r.fingers.empty()) throw Error("fingers: give at least one finger");
  Hands::with_hand_named(r.hand, [&](const auto& hand) {
    using Hand = std::decay_t<decltype(hand)>;
    for (const auto& f : r.fingers)
      if (!Hand::finger_from_name(f))
        throw Error("unknown finger '" + io::sanitize_utf8(f) + "' of the " +
                    std::string(Hand::kName) + " hand (" + finger_names<Hand>() + ")");
  });
}

template <HandModel Hand>
Json synthesis_candidate_json(const BasicGraspCandidate<typename Hand::Finger>& c) {
  const auto vec = [](const Vector3& v) { return Json{v.x(), v.y(), v.z()}; };
  Json j = {{"T_object_palm", pose_json(c.T_object_palm)},
            {"q_motor_order", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
            {"actuation_finger",
             c.actuation_finger ? std::string(Hand::finger_name(*c.actuation_finger)) : "none"},
            {"holds_without_actuation_finger", c.holds_without_actuation_finger}};
  Json contacts = Json::array();
  for (std::size_t k = 0; k < c.contacts.size(); ++k)
    contacts.push_back(
        {{"finger", std::string(Hand::finger_name(static_cast<typename Hand::Finger>(k)))},
         {"p", vec(c.contacts[k].p_object)},
         {"n", vec(c.contacts[k].n_object)}});
  j["contacts"] = contacts;
  j["l_star"] = c.l_star;
  j["l_bar"] = c.l_bar;
  j["worst_constraint"] = c.constraints.worst();
  j["solve_time_s"] = c.solve_time_s;
  j["attempt"] = c.attempt;
  return j;
}

inline Json object_model_json(const ObjectModel& m) {
  Json j = {{"kind", m.kind}};
  if (m.kind == "mesh") {
    j["triangles"] = m.triangles;
    j["repair"] = {{"welded_vertices", m.repair.welded_vertices},
                   {"degenerate_faces", m.repair.degenerate_faces},
                   {"duplicate_faces", m.repair.duplicate_faces},
                   {"flipped_faces", m.repair.flipped_faces},
                   {"unused_vertices", m.repair.unused_vertices},
                   {"components", m.repair.components},
                   {"boundary_edges", m.repair.boundary_edges},
                   {"non_manifold_edges", m.repair.non_manifold_edges},
                   {"closed", m.repair.closed}};
    j["sign"] = to_string(m.sdf.sign_method);
    if (!m.sdf.why_not_pseudonormal.empty())
      j["why_not_pseudonormal"] = io::sanitize_utf8(m.sdf.why_not_pseudonormal);
    j["grid_spacing_m"] = m.grid_spacing_m;
  }
  return j;
}

// Synthesis with Hand on an object (any SDF); `exact`, when not null, is the field candidates are
// checked and reported on (the object is then an approximation of it, e.g. a GridSdf); callbacks
// as FunctionalGraspSynthesizer::run takes.
template <HandModel Hand, typename Object, typename... Callbacks>
Json synthesize_json(const Object& object, const Eigen::AlignedBox3d& bounds, const MeshSdf* exact,
                     const SynthesisRequest& request, const std::string& object_text,
                     Callbacks&&... callbacks) {
  validate_synthesis_request(request);
  const Hand hand;
  using Synthesizer = FunctionalGraspSynthesizer<Object, Hand, MeshSdf>;
  std::optional<typename Synthesizer::Actuation> act;
  if (request.p_act) {
    typename Synthesizer::Actuation a;
    a.p_act_object = *request.p_act;
    a.d_act_object = *request.d_act;
    a.allowed_fingers.clear();
    for (const auto& name : request.fingers) {
      const auto f = Hand::finger_from_name(name);
      if (!f) throw Error("the " + std::string(Hand::kName) + " hand has no finger '" + name + "'");
      a.allowed_fingers.push_back(*f);
    }
    a.exclude_from_force_closure = request.hold_without_actuation_finger;
    act = a;
  }
  Synthesizer synth(hand, object, bounds, act, request.options, exact);
  const auto result = synth.run(std::forward<Callbacks>(callbacks)...);
  Json list = Json::array();
  for (const auto& c : result.candidates) list.push_back(synthesis_candidate_json<Hand>(c));
  return {{"object", io::sanitize_utf8(object_text)},
          {"hand", Hand::kName},
          {"candidates", list},
          {"stats",
           {{"attempts", result.stats.attempts},
            {"solver_converged", result.stats.solver_converged},
            {"feasible", result.stats.feasible},
            {"duplicates", result.stats.duplicates},
            {"failed_exact_check", result.stats.failed_exact_check},
            {"total_time_s", result.stats.total_time_s}}},
          {"synthesis",
           {{"solver", to_string(request.options.solver)},
            {"step_regularisation", request.options.solver == SynthesisSolver::kCodexSqp &&
                                        request.options.sqp_step_regularisation},
            {"l_star_smoothing", request.options.problem.l_star_smoothing}}},
          {"reason", io::sanitize_utf8(result.reason)}};
}

template <HandModel Hand, typename Object, typename... Callbacks>
Json synthesize_json(const Object& object, const Eigen::AlignedBox3d& bounds,
                     const SynthesisRequest& request, const std::string& object_text,
                     Callbacks&&... callbacks) {
  return synthesize_json<Hand>(object, bounds, static_cast<const MeshSdf*>(nullptr), request,
                               object_text, std::forward<Callbacks>(callbacks)...);
}

// The same with the hand of KnownHands that request.hand names.
template <typename Object, typename... Callbacks>
Json synthesize_json_for_hand(const Object& object, const Eigen::AlignedBox3d& bounds,
                              const MeshSdf* exact, const SynthesisRequest& request,
                              const std::string& object_text, Callbacks&&... callbacks) {
  validate_synthesis_request(request);
  return KnownHands::with_hand_named(request.hand, [&](const auto& hand) {
    using Hand = std::decay_t<decltype(hand)>;
    return synthesize_json<Hand>(object, bounds, exact, request, object_text, callbacks...);
  });
}
template <typename Object, typename... Callbacks>
Json synthesize_json_for_hand(const Object& object, const Eigen::AlignedBox3d& bounds,
                              const SynthesisRequest& request, const std::string& object_text,
                              Callbacks&&... callbacks) {
  return synthesize_json_for_hand(object, bounds, static_cast<const MeshSdf*>(nullptr), request,
                                  object_text, std::forward<Callbacks>(callbacks)...);
}

// A prepared mesh (mesh_object.hpp): solved on its grid if it has one, checked on its exact field.
template <typename... Callbacks>
Json synthesize_json(const MeshObject& object, const SynthesisRequest& request,
                     const std::string& object_text, Callbacks&&... callbacks) {
  Json json =
      object.visit([&](const auto& field, const Eigen::AlignedBox3d& bounds, const MeshSdf* exact) {
        return synthesize_json_for_hand(field, bounds, exact, request, object_text, callbacks...);
      });
  json["object_model"] = object_model_json(describe(object));
  return json;
}

// The object given as text (object_spec.hpp); request.mesh says how a mesh is prepared.
template <typename... Callbacks>
Json synthesize_json(const ObjectSpec& spec, const SynthesisRequest& request,
                     Callbacks&&... callbacks) {
  validate_synthesis_request(request);
  MeshObjectOptions mesh_options = request.mesh;
  if (mesh_options.threads == 0) mesh_options.threads = request.options.num_threads;
  ObjectModel model;
  Json json = visit_object(
      spec,
      [&](const auto& object, const Eigen::AlignedBox3d& bounds, const MeshSdf* exact) {
        return synthesize_json_for_hand(object, bounds, exact, request, spec.text, callbacks...);
      },
      mesh_options, &model);
  json["object_model"] = object_model_json(model);
  return json;
}

}  // namespace codex::run
