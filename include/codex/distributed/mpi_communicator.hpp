// The Communicator (codex/distributed/communicator.hpp) over MPI, and the process's MPI session.
// Needs <mpi.h> (Debian: libopenmpi-dev; CMake target codex::mpi, built when MPI is found).
//
//   int main(int argc, char** argv) {
//     codex::MpiSession mpi(argc, argv);          // MPI_Init only when started by mpirun
//     std::unique_ptr<codex::Communicator> comm = mpi.communicator();
//     codex::Ppo<float, Env> ppo(env, config, comm.get());   // rank r runs its own environments
//   }
//
// Every MPI error is returned (MPI_ERRORS_RETURN on a duplicate of the world communicator) and
// thrown as codex::Error naming the call; an exception on one rank leaves the others waiting in
// their next collective, so a program should end with MpiSession::abort(1) when it catches one.
#pragma once

#include <codex/distributed/communicator.hpp>

// The C API only: MPI's C++ bindings were removed in MPI-3 (Open MPI still ships them, and they do
// not compile warning-free).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <cstdlib>
#include <limits>
#include <memory>
#include <thread>

namespace codex {

namespace detail {
inline void check_mpi(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw Error(std::string("MPI: ") + call + " failed: " + std::string(text, std::size_t(length)));
}
inline int mpi_count(std::size_t n, const char* call) {
  if (n > std::size_t(std::numeric_limits<int>::max()))
    throw Error(std::string("MPI: ") + call + ": " + std::to_string(n) +
                " elements exceed MPI's int count; split the message");
  return static_cast<int>(n);
}
}  // namespace detail

class MpiCommunicator final : public Communicator {
 public:
  // A duplicate of `comm` (MPI_COMM_WORLD by default), so codex's messages never mix with the
  // program's own. MPI must be initialised.
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD) {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised)
      throw Error("MpiCommunicator: MPI is not initialised (create a codex::MpiSession first)");
    detail::check_mpi(MPI_Comm_dup(comm, &comm_), "MPI_Comm_dup");
    MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiCommunicator() override {
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (!finalised && comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  }
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  MPI_Comm handle() const { return comm_; }

 protected:
  void sum_impl(double* data, std::size_t n) override {
    detail::check_mpi(MPI_Allreduce(MPI_IN_PLACE, data, detail::mpi_count(n, "MPI_Allreduce"),
                                    MPI_DOUBLE, MPI_SUM, comm_),
                      "MPI_Allreduce");
  }
  void sum_impl(float* data, std::size_t n) override {
    detail::check_mpi(MPI_Allreduce(MPI_IN_PLACE, data, detail::mpi_count(n, "MPI_Allreduce"),
                                    MPI_FLOAT, MPI_SUM, comm_),
                      "MPI_Allreduce");
  }
  void broadcast_impl(void* data, std::size_t bytes, int root) override {
    detail::check_mpi(
        MPI_Bcast(data, detail::mpi_count(bytes, "MPI_Bcast"), MPI_BYTE, root, comm_),
        "MPI_Bcast");
  }
  void broadcast_idle_impl(void* data, std::size_t bytes, int root) override {
    MPI_Request request;
    detail::check_mpi(
        MPI_Ibcast(data, detail::mpi_count(bytes, "MPI_Ibcast"), MPI_BYTE, root, comm_, &request),
        "MPI_Ibcast");
    for (;;) {
      int done = 0;
      detail::check_mpi(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      if (done) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::vector<std::string> all_gather_impl(const std::string& bytes) override {
    const int mine = detail::mpi_count(bytes.size(), "MPI_Allgatherv");
    std::vector<int> counts(static_cast<std::size_t>(size_)),
        offsets(static_cast<std::size_t>(size_));
    detail::check_mpi(MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_),
                      "MPI_Allgather");
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[std::size_t(r)] = detail::mpi_count(total, "MPI_Allgatherv");
      total += std::size_t(counts[std::size_t(r)]);
    }
    std::string all(total, '\0');
    detail::check_mpi(MPI_Allgatherv(bytes.data(), mine, MPI_BYTE, all.data(), counts.data(),
                                     offsets.data(), MPI_BYTE, comm_),
                      "MPI_Allgatherv");
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(std::size_t(offsets[std::size_t(r)]),
                               std::size_t(counts[std::size_t(r)])));
    return out;
  }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
};

// MPI for the life of a program. MPI is initialised only when the process was started by an MPI
// launcher (mpirun / mpiexec / srun set the rank variables), so the same program run plainly is a
// single process and never touches MPI. Finalised on destruction.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
    if (!launched_by_mpi()) return;
    int provided = 0;
    detail::check_mpi(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided),
                      "MPI_Init_thread");
    active_ = true;
  }
  ~MpiSession() {
    if (!active_) return;
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (!finalised) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // Whether MPI was initialised (the program runs under an MPI launcher).
  bool active() const { return active_; }
  // The world's communicator under MPI, else a SingleProcess.
  std::unique_ptr<Communicator> communicator() const {
    if (active_) return std::make_unique<MpiCommunicator>();
    return std::make_unique<SingleProcess>();
  }
  // Ends every rank of the job (after an error on one rank, which would otherwise leave the others
  // waiting); a plain exit when MPI is not active.
  [[noreturn]] void abort(int code) const {
    if (active_) MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
  }

  // True when an MPI launcher started this process (Open MPI, MPICH/PMI, PMIx, Slurm).
  static bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
      if (std::getenv(v) != nullptr) return true;
    return false;
  }
  // Ranks of this job on this machine (1 when not under a launcher or when it does not say), so a
  // program can divide the machine's cores between them.
  static int ranks_on_this_host() {
    for (const char* v : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"})
      if (const char* s = std::getenv(v)) {
        const int n = std::atoi(s);
        if (n > 0) return n;
      }
    return 1;
  }

 private:
  bool active_ = false;
};

}  // namespace codex
