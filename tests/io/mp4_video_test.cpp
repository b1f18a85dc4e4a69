// The MP4 writer's files decode again with the same FFmpeg libraries to the frames, size, rate and
// chapters written; bad input is refused and an unfinished video leaves nothing behind.
#include <codex/io/mp4_video.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using codex::Mp4Options;
using codex::Mp4Writer;
using codex::read_mp4_info;

std::filesystem::path temp_dir() {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("codex_mp4_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                    "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A grey frame with a white square that moves with the frame index.
std::vector<unsigned char> frame(int w, int h, int k) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3, 60);
  for (int y = 8; y < 24; ++y)
    for (int x = 0; x < 16; ++x) {
      const int xx = (x + 2 * k) % w;
      for (int c = 0; c < 3; ++c) rgb[(static_cast<std::size_t>(y) * w + xx) * 3 + c] = 250;
    }
  return rgb;
}

TEST(Mp4Video, DecodesToTheFramesSizeRateAndChaptersWritten) {
  const auto dir = temp_dir();
  const auto path = dir / "trial.mp4";
  Mp4Options o;
  o.chapter_titles = {"approach", "close", "move + actuate"};
  {
    Mp4Writer w(path, 96, 64, o);
    for (int k = 0; k < 45; ++k) {
      if (k == 15) w.begin_chapter(1);
      if (k == 30) w.begin_chapter(2);
      w.add_frame(frame(96, 64, k));
    }
    EXPECT_FALSE(std::filesystem::exists(path)) << "the file appears only when finished";
    w.finish();
    EXPECT_EQ(w.frames(), 45);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const auto info = read_mp4_info(path);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.width, 96);
  EXPECT_EQ(info.height, 64);
  EXPECT_EQ(info.frames, 45);
  EXPECT_NEAR(info.fps, 30.0, 1e-9);
  EXPECT_NEAR(info.duration_s, 1.5, 0.05);
  ASSERT_EQ(info.chapters.size(), 3u);
  EXPECT_EQ(info.chapters[0].title, "approach");
  EXPECT_EQ(info.chapters[2].title, "move + actuate");
  EXPECT_NEAR(info.chapters[0].start_s, 0.0, 1e-6);
  EXPECT_NEAR(info.chapters[1].start_s, 0.5, 1e-3);
  EXPECT_NEAR(info.chapters[2].start_s, 1.0, 1e-3);
  std::filesystem::remove_all(dir);
}

TEST(Mp4Video, ChaptersNeverBegunAreLeftOut) {
  const auto dir = temp_dir();
  Mp4Options o;
  o.fps = 10;
  o.chapter_titles = {"approach", "grasp", "close"};
  Mp4Writer w(dir / "v.mp4", 32, 32, o);
  for (int k = 0; k < 12; ++k) {
    if (k == 6) w.begin_chapter(2);
    w.add_frame(frame(32, 32, k));
  }
  w.finish();
  const auto info = read_mp4_info(dir / "v.mp4");
  EXPECT_EQ(info.frames, 12);
  EXPECT_NEAR(info.fps, 10.0, 1e-9);
  ASSERT_EQ(info.chapters.size(), 2u);
  EXPECT_EQ(info.chapters[0].title, "approach");
  EXPECT_EQ(info.chapters[1].title, "close");
  EXPECT_NEAR(info.chapters[1].start_s, 0.6, 1e-3);
  std::filesystem::remove_all(dir);
}

TEST(Mp4Video, AnUnfinishedVideoLeavesNothingBehind) {
  const auto dir = temp_dir();
  {
    Mp4Writer w(dir / "v.mp4", 32, 32);
    w.add_frame(frame(32, 32, 0));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

TEST(Mp4Video, BadInputIsRefusedWithAMessageNamingIt) {
  const auto dir = temp_dir();
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const codex::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { Mp4Writer(dir / "v.mp4", 33, 32); }).find("even width"),
            std::string::npos);
  Mp4Options slow;
  slow.fps = 0;
  EXPECT_NE(message([&] { Mp4Writer(dir / "v.mp4", 32, 32, slow); }).find("fps"),
            std::string::npos);
  Mp4Writer w(dir / "v.mp4", 32, 32);
  EXPECT_NE(message([&] { w.add_frame(std::vector<unsigned char>(10)); }).find("32 x 32 RGB"),
            std::string::npos);
  EXPECT_NE(message([&] { w.begin_chapter(0); }).find("chapter 0 of 0"), std::string::npos);
  EXPECT_NE(message([&] { read_mp4_info(dir / "absent.mp4"); }).find("no such file"),
            std::string::npos);
  std::ofstream(dir / "text.mp4") << "not a video";
  EXPECT_NE(message([&] { read_mp4_info(dir / "text.mp4"); }).find("text.mp4"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
