// Writing a file so that a reader never sees it half-written, shared by every module that saves
// results (PPO checkpoints, the examples' reports and renders).
#pragma once

#include <codex/error.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace codex {

// Writes bytes to path atomically: a temporary file beside it, flushed, then renamed over it.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write '" + tmp.string() + "'");
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) throw Error("writing '" + tmp.string() + "' failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw Error("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
}

}  // namespace codex
