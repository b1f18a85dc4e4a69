// A run folder written by one program at a time: RunFolderLock takes an exclusive advisory lock
// (POSIX flock) on a lock file in the folder for as long as it lives, and refuses at once, naming
// the folder, when another process holds it. The lock goes with the process (a killed run leaves
// no stale lock); the file itself stays, holding the process id of the last codex run that took
// it, which the refusal names.
#pragma once

#include <codex/error.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace codex::run {

class RunFolderLock {
 public:
  static constexpr const char* kFileName = ".codex-run.lock";

  explicit RunFolderLock(const std::filesystem::path& folder) : path_(folder / kFileName) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw Error("cannot open the run folder's lock file '" + path_.string() +
                  "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char holder[32] = {};
      const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
      ::close(fd_);
      fd_ = -1;
      if (err == EWOULDBLOCK)
        throw Error(
            "another run is writing '" + folder.string() + "'" +
            (n > 0 ? std::string(" (its lock file names process ") + holder + ")" : std::string()) +
            "; wait for it to finish or write to another folder");
      throw Error("cannot lock '" + path_.string() + "': " + std::strerror(err));
    }
    const std::string pid = std::to_string(::getpid());
    if (::ftruncate(fd_, 0) != 0 ||
        ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      throw Error("cannot write '" + path_.string() + "': " + std::strerror(err));
    }
  }
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;
  RunFolderLock(RunFolderLock&& o) noexcept : path_(std::move(o.path_)), fd_(o.fd_) { o.fd_ = -1; }
  RunFolderLock& operator=(RunFolderLock&&) = delete;
  ~RunFolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the lock
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace codex::run
