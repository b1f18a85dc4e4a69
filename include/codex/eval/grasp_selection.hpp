// The pipeline's grasp candidates for a task: synthesis (codex/task/task_grasps.hpp) and the short
// physical check (codex/eval/grasp_screening.hpp), in rounds until some candidate holds.
//
// Synthesis proves a grasp in the quasi-static model (force closure with friction μ, the hand's
// kinematics, no penetration); the simulator then closes the hand on the tool with contact
// dynamics the model leaves out, and for some tools most proven grasps let it slip. When every
// candidate of a round drops the tool in every screening start, neither the screening's choice
// nor the policy's residual has a grasp to start from (measured: cut_box and sanitize_hands with
// seed 2, 0 %). So the selection synthesises another round with fresh restarts (round r's seed is
// the run's seed plus r * kGraspRoundSeed), screens the new candidates from the same screening
// starts, and stops when `holding_wanted` candidates over all rounds hold the tool in at least
// `hold_fraction` of their screening starts, or after `max_rounds`. It then keeps the best
// `screening.keep` of every round's candidates, by the screening's score (best first; a tie keeps
// the earlier).
//
// A round that does not run changes nothing: when round 0 already has a candidate that holds, the
// candidates, their scores and the choice are those of synthesis and screening run once.
#pragma once

#include <codex/eval/grasp_screening.hpp>
#include <codex/seed_offsets.hpp>
#include <codex/task/task_grasps.hpp>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

namespace codex {

struct GraspSelectionSettings {
  GraspSettings synthesis;           // per round; its seed is round 0's
  GraspScreeningSettings screening;  // the same screening starts in every round
  int max_rounds = 4;                // synthesis rounds at most
  std::size_t holding_wanted = 1;    // stop once this many candidates hold
  // A candidate holds when it kept the tool in at least this fraction of its screening starts.
  double hold_fraction = 0.5;
};

// Whether a candidate's screening summary counts as holding the tool.
inline bool holds_in_screening(const EvaluationSummary& s, double hold_fraction) {
  return s.trials > 0 && 1.0 - s.dropped >= hold_fraction - 1e-12;
}

template <HandModel Hand>
struct BasicGraspSelection {
  // Every screened candidate, round after round, as synthesised (the squeeze is the executor's).
  std::vector<BasicGraspCandidate<typename Hand::Finger>> grasps;
  std::vector<int> round_of;  // per grasp: the round that synthesised it
  // Per grasp, the screening's score and summary; kept: indices into grasps, best first.
  GraspScreening screening;
  std::vector<BasicGraspOutcome<Hand>> rounds;  // what synthesis gave, round by round
  std::vector<bool> held;    // per grasp: whether it held (holds_in_screening)
  std::size_t holding = 0;   // how many held, over every round
  std::string reason;        // why there are no grasps, if there are none

  // Synthesis's counts summed over the rounds.
  SynthesisStats stats() const {
    SynthesisStats s;
    for (const auto& r : rounds) s += r.stats;
    return s;
  }
  int rejected_at_goal() const {
    int n = 0;
    for (const auto& r : rounds) n += r.rejected_at_goal;
    return n;
  }
};
using GraspSelection = BasicGraspSelection<LeapHand>;

inline void validate(const GraspSelectionSettings& s) {
  if (s.max_rounds < 1)
    detail::throw_bad_argument("GraspSelectionSettings::max_rounds", std::to_string(s.max_rounds),
                               "must be >= 1 (1: synthesise and screen once)");
  if (s.screening.keep < 1)
    detail::throw_bad_argument("GraspSelectionSettings::screening.keep",
                               std::to_string(s.screening.keep), "must be >= 1");
  if (s.holding_wanted < 1)
    detail::throw_bad_argument("GraspSelectionSettings::holding_wanted",
                               std::to_string(s.holding_wanted), "must be >= 1");
  if (!(s.hold_fraction > 0.0 && s.hold_fraction <= 1.0))
    detail::throw_bad_argument("GraspSelectionSettings::hold_fraction",
                               std::to_string(s.hold_fraction),
                               "must be in (0, 1]: the fraction of screening starts a candidate "
                               "must keep the tool in");
}

// Synthesis and screening in rounds, as described above. make_simulator builds the screening's
// simulators (a SimulatorFactory); progress(round, found, wanted) follows synthesis in each round.
template <SimulatorFactory MakeSimulator, HandModel Hand,
          typename Progress = std::function<void(int, int, int)>>
BasicGraspSelection<Hand> select_grasps(
    MakeSimulator&& make_simulator, const BasicFunctionalTask<Hand>& task, const Hand& hand,
    const BasicGraspMoveActuatePrimitive<Hand>& primitive, const Pose& T_world_object_goal,
    const GraspSelectionSettings& s, Progress&& progress = [](int, int, int) {}) {
  validate(s);
  BasicGraspSelection<Hand> out;
  for (int round = 0; round < s.max_rounds; ++round) {
    GraspSettings gs = s.synthesis;
    gs.seed = s.synthesis.seed + kGraspRoundSeed * static_cast<std::uint64_t>(round);
    auto synthesised = synthesize_grasps(task, hand, T_world_object_goal, gs,
                                         [&](int found, int wanted) {
                                           progress(round, found, wanted);
                                         });
    if (!synthesised.grasps.empty()) {
      std::vector<BasicPrimitiveCandidate<Hand>> candidates;
      for (const auto& g : synthesised.grasps)
        candidates.push_back(to_primitive_candidate<Hand>(g));
      GraspScreeningSettings ss = s.screening;
      ss.keep = candidates.size();  // the choice is made over every round below
      const GraspScreening screened =
          screen_grasps(make_simulator, task, primitive,
                        with_squeeze(task, primitive, std::move(candidates)), T_world_object_goal,
                        ss);
      for (std::size_t i = 0; i < synthesised.grasps.size(); ++i) {
        out.grasps.push_back(synthesised.grasps[i]);
        out.round_of.push_back(round);
        out.screening.score.push_back(screened.score[i]);
        out.screening.reach_fraction.push_back(screened.reach_fraction[i]);
        out.screening.per_candidate.push_back(screened.per_candidate[i]);
        out.held.push_back(holds_in_screening(screened.per_candidate[i], s.hold_fraction));
        out.holding += out.held.back();
      }
    } else {
      out.reason += std::string(out.reason.empty() ? "" : "; ") + "round " +
                    std::to_string(round) + ": " + synthesised.reason;
    }
    out.rounds.push_back(std::move(synthesised));
    if (out.holding >= s.holding_wanted) break;
  }
  if (out.grasps.empty()) return out;
  out.reason.clear();
  std::vector<std::size_t> order(out.grasps.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.screening.score[a] > out.screening.score[b];
  });
  order.resize(std::min(order.size(), s.screening.keep));
  out.screening.kept = std::move(order);
  return out;
}

}  // namespace codex
