// Which code codex-demo was built from, for its reports: the git commit of the source tree and
// whether tracked files differed from it. Declared here, defined by a file CMake writes at every
// build (cmake/CodexSourceCommit.cmake, the codex_source_commit target in this folder's
// CMakeLists.txt), so that a new commit recompiles one line, not the program.
#pragma once

#include <string>

namespace codex {

struct SourceCommit {
  const char* commit = "unknown";  // 40 hexadecimal digits, or "unknown" outside a git checkout
  bool modified = false;           // tracked files differed from the commit when it was built
};

SourceCommit source_commit();

// "3e8afda…" with " (modified)" when tracked files differed.
inline std::string describe(const SourceCommit& c) {
  return std::string(c.commit) + (c.modified ? " (modified)" : "");
}

}  // namespace codex
