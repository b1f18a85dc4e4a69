// The collective operations data-parallel training needs (PPO over several processes, codex/rl/
// ppo.hpp), behind one small interface, so the library itself never includes <mpi.h>:
//   - rank() / size(): this process's index and the number of processes;
//   - sum(data, n): element-wise sum over all ranks, in place, every rank receives it (allreduce);
//   - broadcast(data, bytes, root): root's bytes to every rank;
//   - all_gather(bytes): every rank's byte string, in rank order, on every rank.
// Every operation is collective: all ranks call it, in the same order, or the program hangs.
// SingleProcess is the one-rank communicator (every call returns at once; what Ppo uses when it is
// given none); MpiCommunicator (codex/distributed/mpi_communicator.hpp) runs over MPI. Each
// communicator counts its traffic (calls, bytes, seconds) so a run can say what communication cost.
#pragma once

#include <codex/error.hpp>

#include <Eigen/Core>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace codex {

// What a communicator has sent so far: collective calls, bytes contributed by this rank, and the
// wall time spent inside the calls (waiting for slower ranks included).
struct CommunicationStats {
  long calls = 0;
  std::uint64_t bytes = 0;
  double seconds = 0;

  CommunicationStats operator-(const CommunicationStats& before) const {
    return {calls - before.calls, bytes - before.bytes, seconds - before.seconds};
  }
  CommunicationStats& operator+=(const CommunicationStats& more) {
    calls += more.calls;
    bytes += more.bytes;
    seconds += more.seconds;
    return *this;
  }
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool is_root() const { return rank() == 0; }
  bool distributed() const { return size() > 1; }

  // Element-wise sum over the ranks, in place; every rank receives the sum.
  void sum(double* data, std::size_t n) { timed(n * sizeof(double), [&] { sum_impl(data, n); }); }
  void sum(float* data, std::size_t n) { timed(n * sizeof(float), [&] { sum_impl(data, n); }); }
  template <typename Derived>
  void sum(Eigen::PlainObjectBase<Derived>& m) {
    sum(m.data(), static_cast<std::size_t>(m.size()));
  }
  // Root's `bytes` bytes at data to every rank.
  void broadcast(void* data, std::size_t bytes, int root = 0) {
    check_root(root, "broadcast");
    timed(bytes, [&] { broadcast_impl(data, bytes, root); });
  }
  // Root's string to every rank (its length first).
  void broadcast(std::string& s, int root = 0) {
    std::uint64_t n = s.size();
    broadcast(&n, sizeof(n), root);
    s.resize(static_cast<std::size_t>(n));
    if (n > 0) broadcast(s.data(), s.size(), root);
  }
  // broadcast(s, root) for a message the other ranks may wait long for (while rank 0 does work
  // they take no part in): they wait without spinning a core (MPI: polling every 10 ms).
  void broadcast_idle(std::string& s, int root = 0) {
    check_root(root, "broadcast_idle");
    std::uint64_t n = s.size();
    timed(sizeof(n), [&] { broadcast_idle_impl(&n, sizeof(n), root); });
    s.resize(static_cast<std::size_t>(n));
    if (n > 0) broadcast(s.data(), s.size(), root);
  }
  // Every rank's string, in rank order, on every rank.
  std::vector<std::string> all_gather(const std::string& bytes) {
    std::vector<std::string> out;
    timed(bytes.size(), [&] { out = all_gather_impl(bytes); });
    return out;
  }
  // Every rank's values concatenated in rank order, on every rank.
  std::vector<double> all_gather(const std::vector<double>& values) {
    const std::string mine(reinterpret_cast<const char*>(values.data()),
                           values.size() * sizeof(double));
    std::vector<double> out;
    for (const std::string& part : all_gather(mine)) {
      const std::size_t k = part.size() / sizeof(double), at = out.size();
      out.resize(at + k);
      if (k > 0) std::memcpy(out.data() + at, part.data(), k * sizeof(double));
    }
    return out;
  }
  // True on every rank when `flag` is true on any rank (a decision every rank must share, such as
  // stopping a training loop).
  bool any(bool flag) {
    double v = flag ? 1.0 : 0.0;
    sum(&v, 1);
    return v > 0;
  }

  const CommunicationStats& statistics() const { return stats_; }

 protected:
  virtual void sum_impl(double* data, std::size_t n) = 0;
  virtual void sum_impl(float* data, std::size_t n) = 0;
  virtual void broadcast_impl(void* data, std::size_t bytes, int root) = 0;
  virtual std::vector<std::string> all_gather_impl(const std::string& bytes) = 0;
  // Defaults to the plain broadcast.
  virtual void broadcast_idle_impl(void* data, std::size_t bytes, int root) {
    broadcast_impl(data, bytes, root);
  }

 private:
  template <typename F>
  void timed(std::size_t bytes, F&& f) {
    const auto t = std::chrono::steady_clock::now();
    f();
    stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    stats_.bytes += bytes;
    ++stats_.calls;
  }
  void check_root(int root, const char* what) const {
    if (root < 0 || root >= size())
      detail::throw_bad_argument(std::string("Communicator::") + what + " root",
                                 std::to_string(root),
                                 "must be a rank in [0, " + std::to_string(size()) + ")");
  }
  CommunicationStats stats_;
};

// One process: rank 0 of 1.
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }

 protected:
  void sum_impl(double*, std::size_t) override {}
  void sum_impl(float*, std::size_t) override {}
  void broadcast_impl(void*, std::size_t, int) override {}
  std::vector<std::string> all_gather_impl(const std::string& bytes) override { return {bytes}; }
};

// The seed of rank `rank`'s generators in a run seeded with `seed`: the seed itself on rank 0 (so a
// one-rank run is the single-process run), and a seed_seq mix of (seed, rank) on the others.
inline std::uint64_t rank_seed(std::uint64_t seed, int rank) {
  if (rank < 0) detail::throw_bad_argument("rank_seed rank", std::to_string(rank), "must be >= 0");
  if (rank == 0) return seed;
  std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(rank),
                    0x636f6465u /* "code" */};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  return (std::uint64_t(words[0]) << 32) | words[1];
}

}  // namespace codex
