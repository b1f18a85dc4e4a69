// l* of many grasps at once, on all cores: each worker owns a MinWeightMetric, so nothing is shared
// and nothing allocates after a worker's first grasp of each size.
#pragma once

#include <codex/grasp/min_weight.hpp>
#include <codex/parallel.hpp>

#include <span>
#include <vector>

namespace codex {

// results[k] = l* of grasps[k]; results is resized to grasps.size(). num_threads = 0 uses every
// core. A bad grasp throws codex::Error naming its index.
inline void evaluate_min_weight_batch(std::span<const std::vector<Contact>> grasps,
                                      const FrictionModel& model,
                                      std::vector<MinWeightSolution>& results,
                                      int num_threads = 0) {
  detail::validate_friction_model(model);
  results.resize(grasps.size());
  parallel_for_chunks(grasps.size(), num_threads, [&](std::size_t begin, std::size_t end, int) {
    MinWeightMetric metric(model);
    for (std::size_t k = begin; k < end; ++k) {
      try {
        results[k] = metric.evaluate(grasps[k]);
      } catch (const Error& e) {
        std::string what = e.what();
        if (what.rfind("codex: ", 0) == 0) what.erase(0, 7);
        throw Error("grasps[" + std::to_string(k) + "]: " + what);
      }
    }
  });
}

inline std::vector<MinWeightSolution> evaluate_min_weight_batch(
    std::span<const std::vector<Contact>> grasps, const FrictionModel& model, int num_threads = 0) {
  std::vector<MinWeightSolution> results;
  evaluate_min_weight_batch(grasps, model, results, num_threads);
  return results;
}

}  // namespace codex
