// One run per folder: a second lock on a folder is refused while the first is held, naming the
// folder and the holder, and granted once it is released.
#include <codex/run/run_folder_lock.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>

namespace {

std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("codex_lock_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(RunFolderLock, ASecondRunIsRefusedWhileTheFirstHoldsTheFolder) {
  const auto dir = fresh_folder("second");
  std::optional<codex::run::RunFolderLock> first(dir);
  try {
    codex::run::RunFolderLock second(dir);
    FAIL() << "a second lock on the same folder was granted";
  } catch (const codex::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("another run is writing '" + dir.string() + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("(its lock file names process " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << m;
  }
  first.reset();
  EXPECT_NO_THROW(codex::run::RunFolderLock again(dir));
  std::filesystem::remove_all(dir);
}

TEST(RunFolderLock, OtherFoldersAreIndependentAndAMissingFolderIsNamed) {
  const auto a = fresh_folder("a"), b = fresh_folder("b");
  codex::run::RunFolderLock la(a);
  EXPECT_NO_THROW(codex::run::RunFolderLock lb(b));
  try {
    codex::run::RunFolderLock missing(a / "does_not_exist");
    FAIL();
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist"), std::string::npos);
  }
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

}  // namespace
