// Static-partition parallel loops over std::thread, shared by the modules that evaluate batches
// (grasp metrics, environments). Exceptions thrown by the body are rethrown on the calling thread.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace codex {

// The number of worker threads to use when the caller says 0: all hardware threads.
inline int default_thread_count() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

// Calls body(begin, end, worker) on num_threads contiguous chunks of [0, n); worker is in
// [0, num_threads). Chunk boundaries depend only on n and num_threads, so results written by index
// are identical for any scheduling.
template <typename Body>
void parallel_for_chunks(std::size_t n, int num_threads, Body&& body) {
  if (num_threads <= 0) num_threads = default_thread_count();
  const std::size_t workers = std::max<std::size_t>(1, std::min<std::size_t>(n, num_threads));
  if (workers <= 1) {
    body(std::size_t{0}, n, 0);
    return;
  }
  std::vector<std::exception_ptr> errors(workers);
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  const auto run = [&](std::size_t w) {
    const std::size_t begin = n * w / workers, end = n * (w + 1) / workers;
    try {
      body(begin, end, static_cast<int>(w));
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(run, w);
  run(0);
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace codex
