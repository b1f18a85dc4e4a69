// Atomic file writes: the bytes arrive whole or the old file stays; what is not a regular file is
// refused before anything is written; a failed write names the file and the system's reason and
// leaves no temporary file.
#include <codex/atomic_file.hpp>

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

fs::path fresh_folder(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("codex_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  const fs::path dir = fresh_folder("write");
  const fs::path f = dir / "out.json";
  codex::write_file_atomically(f, "first");
  EXPECT_EQ(read(f), "first");
  const std::string big(1 << 20, 'x');
  codex::write_file_atomically(f, big);
  EXPECT_EQ(read(f), big);
  EXPECT_FALSE(fs::exists(dir / "out.json.tmp"));
  fs::remove_all(dir);
}

TEST(AtomicFile, RefusesWhatIsNotARegularFileBeforeWriting) {
  const fs::path dir = fresh_folder("kinds");
  try {
    codex::write_file_atomically(dir, "x");
    FAIL() << "wrote over a directory";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("it is a directory, not a regular file"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_directory(dir));
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    codex::write_file_atomically(fifo, "x");
    FAIL() << "wrote over a FIFO";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("it is a FIFO"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
  EXPECT_FALSE(fs::exists(dir / "pipe.tmp"));
  // A folder that does not exist is named.
  try {
    codex::write_file_atomically(dir / "missing" / "f.json", "x");
    FAIL();
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// A write that fails part way (here the process's file size limit, as a full disk would) names the
// file and the reason, removes the temporary file and leaves the old file as it was. In a child
// process, so that the limit binds nothing else.
TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = fresh_folder("fail");
  const fs::path f = dir / "policy.json";
  codex::write_file_atomically(f, "the trained policy");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    try {
      codex::write_file_atomically(f, std::string(1 << 20, 'y'));
      ::_exit(11);  // the write should have failed
    } catch (const codex::Error& e) {
      const std::string m = e.what();
      if (m.find("writing '" + f.string() + ".tmp'") == std::string::npos) ::_exit(12);
      if (m.find("File too large") == std::string::npos) ::_exit(13);
      if (m.find("was left as it was") == std::string::npos) ::_exit(14);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(read(f), "the trained policy");
  EXPECT_FALSE(fs::exists(dir / "policy.json.tmp"));
  fs::remove_all(dir);
}

}  // namespace
