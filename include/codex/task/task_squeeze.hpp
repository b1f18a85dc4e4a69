// The task's candidates as the Analytical baseline executes them, apart from synthesis so that a
// program that only runs candidates (codex-run-policy) does not compile the synthesizer.
#pragma once

#include <codex/primitive/squeeze.hpp>
#include <codex/task/functional_task.hpp>

#include <utility>
#include <vector>

namespace codex {

// The candidates as the Analytical baseline executes them (and the policy starts from): each with
// its squeeze on the task's object (squeeze.hpp). The acting finger is held press_clearance_m off
// the mechanism only when the candidate's grasp holds without it
// (BasicPrimitiveCandidate::holds_without_actuation_finger); otherwise it is part of the grasp's
// force closure and rests at its contact until the press.
template <HandModel Hand>
std::vector<BasicPrimitiveCandidate<Hand>> with_squeeze(
    const BasicFunctionalTask<Hand>& task, const BasicGraspMoveActuatePrimitive<Hand>& primitive,
    std::vector<BasicPrimitiveCandidate<Hand>> candidates, const SqueezeOptions& options = {}) {
  const Composite sdf = object_sdf(task);
  for (auto& c : candidates) {
    SqueezeOptions own = options;
    if (!c.holds_without_actuation_finger) own.press_clearance_m = 0.0;
    c = with_squeeze(primitive, sdf, std::move(c), own);
  }
  return candidates;
}

}  // namespace codex
