// The offsets that derive each random stream of a run from the run's one seed, in one place, so
// that two streams never coincide by accident and every program (codex-demo, the Python
// environment, the benchmarks) draws the same starts for the same seed. Each is added to the
// run's seed (the grasp rounds' and force-closure options' are multiplied by the round or option
// index first). Distinct primes, far apart.
#pragma once

#include <cstdint>

namespace codex {

// The test start poses of the evaluation (trial_start_poses).
inline constexpr std::uint64_t kTestStartSeedOffset = 7919;
// The validation start poses: the best-validated policy during training and the grasp choice,
// never the test starts.
inline constexpr std::uint64_t kValidationStartSeedOffset = 104729;
// The grasp screening's start poses (eval/grasp_screening.hpp).
inline constexpr std::uint64_t kScreeningSeedOffset = 15485863;
// Synthesis round r of the grasp selection: the run's seed plus r times this (round 0 keeps the
// run's seed; eval/grasp_selection.hpp).
inline constexpr std::uint64_t kGraspRoundSeed = 104395301;
// Force-closure option k within a round: the round's seed plus k times this
// (task/task_grasps.hpp).
inline constexpr std::uint64_t kForceClosureOptionSeed = 1000003;

}  // namespace codex
