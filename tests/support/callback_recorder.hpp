// A callback (codex/callbacks.hpp) that counts every hook it gets and may ask to stop at a given
// step: the protocol's tests on each long loop use it.
#pragma once

#include <codex/callbacks.hpp>

#include <vector>

namespace codex::testing {

struct CallbackRecorder {
  int begins = 0, steps = 0, ends = 0;
  long stop_at = -1;
  std::vector<codex::StepProgress> seen;
  template <typename Loop>
  void on_begin(const Loop&) {
    ++begins;
  }
  template <typename Loop, typename Event>
  bool on_step(Loop&, const Event& e) {
    ++steps;
    seen.push_back(e.progress());
    return steps == stop_at;
  }
  template <typename Loop>
  void on_end(Loop&) {
    ++ends;
  }
};

}  // namespace codex::testing
