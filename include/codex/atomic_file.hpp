// Writing a file so that a reader never sees it half-written, shared by every module that saves
// results (PPO checkpoints, run files, the examples' reports and renders).
#pragma once

#include <codex/error.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

namespace codex {

namespace detail {

inline const char* file_kind(const std::filesystem::file_status& s) {
  switch (s.type()) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

}  // namespace detail

// Writes bytes to path atomically: a temporary file beside it (path + ".tmp"), written in full,
// flushed to the disk, closed, then renamed over path. Every step is checked: a failure (a full
// disk, a size limit, a missing folder) throws an Error naming the file and the system's reason,
// removes the temporary file and leaves path as it was. path must be a regular file or absent: a
// directory, device, FIFO or socket there is refused before anything is written (a rename over
// /dev/full would replace the device node).
inline void write_file_atomically(const std::filesystem::path& path, const std::string& bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw Error("cannot write '" + path.string() + "': it is " + detail::file_kind(status) +
                ", not a regular file");
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error("cannot write '" + tmp.string() + "' (for '" + path.string() +
                "'): " + std::strerror(errno));
  const auto fail = [&](const char* step, int err, bool open) {
    if (open) ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(std::string(step) + " '" + tmp.string() + "' (for '" + path.string() +
                "') failed: " + std::strerror(err) + "; '" + path.string() +
                "' was left as it was");
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("writing", n < 0 ? errno : EIO, true);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("flushing", errno, true);
  if (::close(fd) != 0) fail("closing", errno, false);
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    throw Error("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
  }
}

}  // namespace codex
