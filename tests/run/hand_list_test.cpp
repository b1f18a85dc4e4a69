// The hand list (codex/kinematics/hand_list.hpp): a third hand in a list is found by its name,
// accepted by the synthesis request's check, and read and written by the run-file readers, with
// no edit anywhere else.
#include <codex/kinematics/hand_list.hpp>
#include <codex/run/run_files.hpp>
#include <codex/run/synthesis_json.hpp>

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace {

using namespace codex;
using run::Json;

// A test-only third hand: the LEAP hand's model under another name, as a new hand's type would be
// (a unique kName, its own fingers' names).
struct RenamedLeapHand : LeapHand {
  static constexpr const char* kName = "renamed_leap";
};
using ThreeHands = HandList<LeapHand, AllegroHand, RenamedLeapHand>;

TEST(HandList, KnownHandsAreTheLeapAndAllegroHands) {
  EXPECT_EQ(KnownHands::size, 2u);
  EXPECT_TRUE(KnownHands::contains("leap"));
  EXPECT_TRUE(KnownHands::contains("allegro"));
  EXPECT_FALSE(KnownHands::contains("renamed_leap"));
  EXPECT_EQ(KnownHands::names(), "leap, allegro");
}

TEST(HandList, AThirdHandIsFoundByItsNameAndAnUnknownNameIsRefusedListingAll) {
  const auto type_of = [](std::string_view name) {
    return ThreeHands::with_hand_named(name, [](const auto& hand) -> std::string {
      using Hand = std::decay_t<decltype(hand)>;
      if constexpr (std::is_same_v<Hand, RenamedLeapHand>) return "RenamedLeapHand";
      if constexpr (std::is_same_v<Hand, AllegroHand>) return "AllegroHand";
      if constexpr (std::is_same_v<Hand, LeapHand>) return "LeapHand";
      return "?";
    });
  };
  EXPECT_EQ(type_of("leap"), "LeapHand");
  EXPECT_EQ(type_of("allegro"), "AllegroHand");
  EXPECT_EQ(type_of("renamed_leap"), "RenamedLeapHand");
  try {
    type_of("shadow");
    FAIL() << "an unknown hand was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no hand is called 'shadow'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("leap, allegro, renamed_leap"), std::string::npos);
  }
}

TEST(HandList, TheSynthesisRequestTakesEveryHandOfItsListByName) {
  run::SynthesisRequest r;
  r.hand = "renamed_leap";
  EXPECT_NO_THROW(run::validate_synthesis_request<ThreeHands>(r));
  EXPECT_THROW(run::validate_synthesis_request(r), Error);  // not in KnownHands
  r.hand = "shadow";
  try {
    run::validate_synthesis_request<ThreeHands>(r);
    FAIL() << "an unknown hand was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("leap, allegro, renamed_leap"), std::string::npos);
  }
  r.hand = "renamed_leap";
  r.p_act = Vector3(0.01, 0, 0);
  r.d_act = Vector3(-1, 0, 0);
  r.fingers = {"index", "pinky"};
  try {
    run::validate_synthesis_request<ThreeHands>(r);
    FAIL() << "an unknown finger was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'pinky' of the renamed_leap hand"), std::string::npos);
  }
}

TEST(HandList, TheRunFileReadersTakeAThirdHandAndRefuseAnotherHandsFile) {
  const RenamedLeapHand hand;
  BasicPrimitiveCandidate<RenamedLeapHand> c;
  c.T_object_palm = make_pose<double>(Matrix3(Eigen::AngleAxisd(0.4, Vector3::UnitZ())),
                                      Vector3(0.02, -0.01, 0.1));
  c.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
  c.actuation_finger = LeapFinger::kMiddle;
  const Json file = {{"hand", RenamedLeapHand::kName},
                     {"candidates", Json::array({run::candidate_json(c)})}};
  const auto read =
      run::read_candidates_file(run::RunFileReader("candidates.json", file.dump()), hand);
  static_assert(std::is_same_v<decltype(read.candidates)::value_type,
                               BasicPrimitiveCandidate<RenamedLeapHand>>);
  ASSERT_EQ(read.candidates.size(), 1u);
  EXPECT_EQ(read.candidates[0].actuation_finger, LeapFinger::kMiddle);
  EXPECT_LT((read.candidates[0].q - c.q).norm(), 1e-12);
  // The same file read for the LEAP hand names both hands.
  try {
    run::read_candidates_file(run::RunFileReader("candidates.json", file.dump()), LeapHand());
    FAIL() << "another hand's candidates were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'renamed_leap'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("(leap)"), std::string::npos);
  }
  // An unknown finger is named with the hand's own finger names.
  Json bad = file;
  bad["candidates"][0]["actuation_finger"] = "pinky";
  try {
    run::read_candidates_file(run::RunFileReader("candidates.json", bad.dump()), hand);
    FAIL() << "an unknown finger was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("renamed_leap hand: 'pinky' (index, middle, ring, thumb"),
              std::string::npos);
  }
}

}  // namespace
