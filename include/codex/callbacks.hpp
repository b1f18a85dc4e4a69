// One callback protocol for codex's long-running loops, in the style of ensmallen's callbacks:
// grasp synthesis (FunctionalGraspSynthesizer::run, one step per batch of restarts), the goal-pose
// search (cross_entropy_search, one step per round) and PPO training (Ppo::train, one step per
// update). Each loop takes any number of callbacks and calls every one, in order, after each step
// with the loop and that step's event:
//
//   loop   the object doing the work: the synthesizer, the search's result so far, the Ppo (so a
//          callback can ask it for more, e.g. Ppo::save_checkpoint)
//   event  SynthesisProgress, SearchProgress<Candidate>, PpoUpdateStats; each has
//          progress() -> StepProgress {done, planned}
//
// A callback is either
//   - a callable taking the event, returning bool (true: stop after this step) or void; or
//   - an object with any of
//       void on_begin(const Loop&)             before the first step
//       bool on_step(Loop&, const Event&)      after each step; true stops after it (or void)
//       void on_end(Loop&)                     after the last step, also after a stop
// Every callback sees every step, even when an earlier one asked to stop.
//
// Ready-made: StopWhen (a flag, e.g. set by a SIGINT handler: stop-on-signal), StopAfterSteps,
// OnProgress (a function of StepProgress, e.g. a progress bar), CheckpointEvery (calls
// loop.save_checkpoint(path) every n steps and at the end).
#pragma once

#include <atomic>
#include <cstddef>
#include <concepts>
#include <filesystem>
#include <functional>
#include <type_traits>
#include <utility>

namespace codex {

// How far a loop is: `done` steps (batches, rounds, updates) or items of `planned`; planned is 0
// when the loop does not know its length.
struct StepProgress {
  long done = 0, planned = 0;
};

namespace detail {

template <typename C>
inline constexpr bool kAlwaysFalse = false;

template <typename C, typename Loop, typename Event>
bool callback_step(C& c, Loop& loop, const Event& e) {
  if constexpr (requires { c.on_step(loop, e); }) {
    if constexpr (std::is_void_v<decltype(c.on_step(loop, e))>) {
      c.on_step(loop, e);
      return false;
    } else {
      return static_cast<bool>(c.on_step(loop, e));
    }
  } else if constexpr (std::invocable<C&, const Event&>) {
    if constexpr (std::is_void_v<std::invoke_result_t<C&, const Event&>>) {
      c(e);
      return false;
    } else {
      return static_cast<bool>(c(e));
    }
  } else if constexpr (requires { c.on_begin(loop); } || requires { c.on_end(loop); }) {
    return false;  // a callback with only begin/end hooks
  } else {
    static_assert(kAlwaysFalse<C>,
                  "codex callback: needs `bool on_step(Loop&, const Event&)` (or on_begin/on_end), "
                  "or to be callable with the loop's event (see codex/callbacks.hpp)");
    return false;
  }
}

template <typename C, typename Loop>
void callback_begin(C& c, const Loop& loop) {
  if constexpr (requires { c.on_begin(loop); }) c.on_begin(loop);
}
template <typename C, typename Loop>
void callback_end(C& c, Loop& loop) {
  if constexpr (requires { c.on_end(loop); }) c.on_end(loop);
}

template <typename Loop, typename... Callbacks>
void callbacks_begin(const Loop& loop, Callbacks&... callbacks) {
  (callback_begin(callbacks, loop), ...);
}
// True when any callback asks to stop; every callback is called.
template <typename Loop, typename Event, typename... Callbacks>
bool callbacks_step(Loop& loop, const Event& event, Callbacks&... callbacks) {
  bool stop = false;
  ((stop = callback_step(callbacks, loop, event) || stop), ...);
  return stop;
}
template <typename Loop, typename... Callbacks>
void callbacks_end(Loop& loop, Callbacks&... callbacks) {
  (callback_end(callbacks, loop), ...);
}

}  // namespace detail

// Stops after the step during which the flag became true (a SIGINT handler sets it: the loop ends
// cleanly, and a CheckpointEvery after it still saves).
class StopWhen {
 public:
  explicit StopWhen(const std::atomic<bool>& flag) : flag_(&flag) {}
  template <typename Loop, typename Event>
  bool on_step(Loop&, const Event&) const {
    return flag_->load();
  }

 private:
  const std::atomic<bool>* flag_;
};

// Stops after n steps of this run.
class StopAfterSteps {
 public:
  explicit StopAfterSteps(long n) : left_(n) {}
  template <typename Loop, typename Event>
  bool on_step(Loop&, const Event&) {
    return --left_ <= 0;
  }

 private:
  long left_;
};

// Calls f(StepProgress) after each step (a progress bar, a log line).
template <typename F>
class OnProgress {
 public:
  explicit OnProgress(F f) : f_(std::move(f)) {}
  template <typename Loop, typename Event>
  void on_step(Loop&, const Event& e) {
    f_(e.progress());
  }

 private:
  F f_;
};

// Saves the loop's checkpoint (loop.save_checkpoint(path)) every `every` steps and at the end, then
// calls after_save(loop) if given (e.g. to write a record beside it).
template <typename AfterSave = std::nullptr_t>
class CheckpointEvery {
 public:
  explicit CheckpointEvery(std::filesystem::path path, long every = 1, AfterSave after_save = {})
      : path_(std::move(path)), every_(every < 1 ? 1 : every), after_save_(std::move(after_save)) {}
  template <typename Loop, typename Event>
  void on_step(Loop& loop, const Event&) {
    if (++steps_ % every_ == 0) save(loop);
  }
  template <typename Loop>
  void on_end(Loop& loop) {
    if (steps_ % every_ != 0) save(loop);
  }
  long saves() const { return saves_; }

 private:
  template <typename Loop>
  void save(Loop& loop) {
    static_assert(requires { loop.save_checkpoint(path_); },
                  "CheckpointEvery: the loop has no save_checkpoint(path)");
    loop.save_checkpoint(path_);
    ++saves_;
    if constexpr (!std::is_same_v<AfterSave, std::nullptr_t>) after_save_(loop);
  }
  std::filesystem::path path_;
  long every_, steps_ = 0, saves_ = 0;
  AfterSave after_save_;
};

}  // namespace codex
