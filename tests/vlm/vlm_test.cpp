// The VLM adapter against a scripted OpenAI-compatible server on loopback: the request's shape, and
// the search's behaviour on good, malformed, slow and failing replies; and the reply parser under
// random input.
#include "mujoco_imager.hpp"
#include "scripted_chat_server.hpp"

#include <codex/cem/cem_proposer.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

namespace {

using namespace codex;
using namespace codex::vlm;
using codex::testing::ScriptedChatServer;
using codex::testing::ScriptedReply;
using namespace std::chrono_literals;

std::string base64_decode(const std::string& in) {
  std::string out;
  int bits = 0, value = 0;
  for (char c : in) {
    int d = 0;
    if (c >= 'A' && c <= 'Z')
      d = c - 'A';
    else if (c >= 'a' && c <= 'z')
      d = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      d = c - '0' + 52;
    else if (c == '+')
      d = 62;
    else if (c == '/')
      d = 63;
    else
      break;
    value = value << 6 | d;
    if ((bits += 6) >= 8) out.push_back(static_cast<char>((value >> (bits -= 8)) & 0xFF));
  }
  return out;
}

ChatOptions options_for(const ScriptedChatServer& s) {
  ChatOptions o;
  o.base_url = s.url();
  o.model = "test-vlm";
  o.seed = 42;
  o.timeout = 2000ms;
  o.backoff = 10ms;
  o.max_attempts = 3;
  return o;
}

VlmTaskText spray_text() { return {"Spray the plant", "plant", Vector3(0.05, 0.36, 0.16)}; }

// A tiny PNG imager for the tests that do not need MuJoCo.
std::vector<std::string> tiny_png(const Pose&) {
  return {mujoco::encode_png(std::vector<unsigned char>(4 * 3 * 3, 128), 4, 3)};
}

TEST(Base64, MatchesKnownVectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

TEST(VlmScorer, RequestCarriesModelTemperatureSeedAndRenderedViews) {
  ScriptedChatServer server([](const nlohmann::json&, int) {
    return ScriptedReply{200, R"({"score": 7.5, "reason": "aimed"})"};
  });
  ChatClient client(options_for(server));
  const auto task =
      mujoco::load_task(std::filesystem::path(CODEX_MUJOCO_TASKS_DIR) / "spray_plant.json");
  const LeapHand hand;
  const auto model =
      mujoco::MujocoModel::from_string(mujoco::scene_mjcf(hand, task), task.mechanism.joint_name);
  std::unique_ptr<MujocoPoseImager> imager;
  try {
    imager = std::make_unique<MujocoPoseImager>(model, task);
  } catch (const Error& e) {
    GTEST_SKIP() << "no EGL here: " << e.what();
  }
  VlmPoseScorer scorer(
      client, spray_text(), std::ref(*imager),
      read_prompt(std::filesystem::path(CODEX_VLM_PROMPTS_DIR) / "score_pose.txt"));
  const std::vector<Pose> batch = {task.T_world_object_start};
  const auto scores = scorer.score(batch);
  ASSERT_EQ(scores.size(), 1u);
  EXPECT_TRUE(scores[0].ok()) << scores[0].failure;
  EXPECT_EQ(scores[0].value, 7.5);

  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(server.paths()[0], "/v1/chat/completions");
  const auto& r = requests[0];
  EXPECT_EQ(r["model"], "test-vlm");
  EXPECT_EQ(r["temperature"], 0.0);
  EXPECT_EQ(r["seed"], 42);
  EXPECT_EQ(r["response_format"]["type"], "json_object");
  const auto& content = r["messages"][0]["content"];
  ASSERT_EQ(content.size(), 1u + imager->views.size());
  EXPECT_EQ(content[0]["type"], "text");
  const std::string text = content[0]["text"];
  EXPECT_NE(text.find("Spray the plant"), std::string::npos);
  EXPECT_EQ(text.find("{pose}"), std::string::npos);  // every placeholder filled
  for (std::size_t i = 1; i < content.size(); ++i) {
    const std::string url = content[i]["image_url"]["url"];
    ASSERT_EQ(url.rfind("data:image/png;base64,", 0), 0u);
    const std::string png = base64_decode(url.substr(22));
    ASSERT_GE(png.size(), 24u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    const auto be32 = [&](std::size_t at) {
      return (static_cast<unsigned char>(png[at]) << 24) |
             (static_cast<unsigned char>(png[at + 1]) << 16) |
             (static_cast<unsigned char>(png[at + 2]) << 8) |
             static_cast<unsigned char>(png[at + 3]);
    };
    EXPECT_EQ(be32(16), 640u);  // IHDR width and height: the model's offscreen size
    EXPECT_EQ(be32(20), 480u);
  }
}

TEST(VlmScorer, MalformedAndOutOfRangeRepliesFailTheirCandidateWithAReason) {
  const std::vector<std::string> replies = {
      R"({"score": 6})",
      "I think this pose looks quite good!",
      R"({"score": 15})",
      R"({"reason": "no score here"})",
      "Sure! Here it is:\n```json\n{\"score\": 3, \"reason\": \"too low\"}\n```\nHope that helps.",
      R"({"score": "8/10"})",
      R"({"score": 4,)"};
  // Each candidate's x coordinate (printed first in {pose}: "position [3.000, ...") picks its
  // reply.
  ScriptedChatServer server([&](const nlohmann::json& request, int) {
    const std::string text = request["messages"][0]["content"][0]["text"];
    const int i = std::stoi(text.substr(text.find("position [") + 10));
    return ScriptedReply{200, replies[static_cast<std::size_t>(i)]};
  });
  ChatClient client(options_for(server));
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  std::vector<Pose> batch;
  for (std::size_t i = 0; i < replies.size(); ++i)
    batch.push_back(make_pose<double>(Matrix3::Identity(), Vector3(double(i), 0, 0)));
  const auto scores = scorer.score(batch);
  ASSERT_EQ(scores.size(), replies.size());
  EXPECT_EQ(scores[0].value, 6);
  EXPECT_NE(scores[1].failure.find("no JSON object"), std::string::npos) << scores[1].failure;
  EXPECT_NE(scores[2].failure.find("out of range"), std::string::npos) << scores[2].failure;
  EXPECT_NE(scores[3].failure.find("no \"score\""), std::string::npos) << scores[3].failure;
  EXPECT_EQ(scores[4].value, 3);
  EXPECT_EQ(scores[5].value, 8);
  EXPECT_NE(scores[6].failure.find("does not parse"), std::string::npos) << scores[6].failure;
}

TEST(ChatClient, RetriesServerErrorsWithBackoffAndGivesUpOnClientErrors) {
  ScriptedChatServer server([](const nlohmann::json&, int index) {
    if (index == 0) return ScriptedReply{500, "", "{\"error\": \"overloaded\"}"};
    if (index == 1) return ScriptedReply{429, "", "{\"error\": \"slow down\"}"};
    return ScriptedReply{200, R"({"score": 5})"};
  });
  ChatClient client(options_for(server));
  const ChatReply reply = client.complete(nlohmann::json::array({text_part("hi")}));
  EXPECT_EQ(reply.attempts, 3);
  EXPECT_EQ(reply.content, R"({"score": 5})");

  ScriptedChatServer refusing([](const nlohmann::json&, int) {
    return ScriptedReply{400, "", "{\"error\": \"bad model\"}"};
  });
  ChatClient c2(options_for(refusing));
  try {
    c2.complete(nlohmann::json::array({text_part("hi")}));
    FAIL();
  } catch (const VlmError& e) {
    EXPECT_EQ(e.http_status(), 400);
    EXPECT_NE(std::string(e.what()).find("bad model"), std::string::npos);
  }
  EXPECT_EQ(refusing.requests().size(), 1u);  // not retried

  ScriptedChatServer broken([](const nlohmann::json&, int) {
    return ScriptedReply{200, "", "<html>not json</html>"};
  });
  ChatClient c3(options_for(broken));
  EXPECT_THROW(c3.complete(nlohmann::json::array({text_part("hi")})), VlmError);
}

TEST(ChatClient, ASlowServerTimesOutWithinTheAttemptBudget) {
  ScriptedChatServer slow([](const nlohmann::json&, int) {
    return ScriptedReply{200, R"({"score": 5})", "", 1500ms};
  });
  ChatOptions o = options_for(slow);
  o.timeout = 200ms;
  o.max_attempts = 2;
  ChatClient client(o);
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Pose> batch = {Pose::Identity()};
  const auto scores = scorer.score(batch);
  const auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_FALSE(scores[0].ok());
  EXPECT_NE(scores[0].failure.find("after 2 attempts"), std::string::npos) << scores[0].failure;
  EXPECT_LT(took, 1200ms);  // two 200 ms attempts and a 10 ms backoff, not the server's 1.5 s
}

TEST(ChatClient, RespectsTheConcurrencyLimit) {
  ScriptedChatServer server([](const nlohmann::json&, int) {
    return ScriptedReply{200, R"({"score": 1})", "", 100ms};
  });
  ChatOptions o = options_for(server);
  o.max_concurrent = 2;
  ChatClient client(o);
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  const std::vector<Pose> batch(6, Pose::Identity());
  const auto scores = scorer.score(batch);
  for (const auto& s : scores) EXPECT_TRUE(s.ok()) << s.failure;
  EXPECT_EQ(server.peak_in_flight(), 2);
}

// The whole search with a VLM that answers well, badly and not at all in turn: it completes, every
// failure is in the history with its reason, and the best valid pose wins.
TEST(VlmSearch, GoesOnThroughFailuresAndKeepsTheirReasons) {
  ScriptedChatServer server([](const nlohmann::json& request, int index) {
    const std::string text = request["messages"][0]["content"][0]["text"];
    if (text.find("Propose") != std::string::npos)
      return ScriptedReply{
          200, index % 2 ? "no idea, sorry"
                         : R"({"poses": [{"position": [0.1, 0.2, 0.15], "rpy_deg": [0, 0, 90]},
                                                          {"position": [50, 0, 0], "rpy_deg": [0, 0, 0]}]})"};
    switch (index % 4) {
      case 0:
        return ScriptedReply{200, R"({"score": 4})"};
      case 1:
        return ScriptedReply{200, "the tool is pointing well"};
      case 2:
        return ScriptedReply{503, "", "busy"};
      default:
        return ScriptedReply{200, R"({"score": 9})"};
    }
  });
  ChatOptions o = options_for(server);
  o.max_attempts = 1;
  ChatClient client(o);
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  VlmPoseProposer proposer(
      client, spray_text(),
      read_prompt(std::filesystem::path(CODEX_VLM_PROMPTS_DIR) / "propose_poses.txt"),
      Vector3(0, 0.2, 0.1));
  SearchOptions search;
  search.rounds = 3;
  search.proposals_per_round = 4;
  Rng gen(1);
  const auto result = cross_entropy_search(Pose::Identity(), proposer, scorer, search, gen);
  EXPECT_EQ(result.history.size(), 1u + 3 * 4);
  int failures = 0;
  for (const auto& h : result.history)
    if (!h.ok()) {
      ++failures;
      EXPECT_FALSE(h.score.failure.empty());
    }
  EXPECT_GT(failures, 0);
  EXPECT_TRUE(result.found_valid);
  EXPECT_EQ(result.best.score.value, 9);
  EXPECT_GT(proposer.fallbacks(), 0);  // the unreadable proposals were replaced
  // The proposal 50 m away is refused by name, and the one beside it kept.
  const ParsedPoses parsed = parse_pose_proposals(
      R"({"poses": [{"position": [0.1, 0.2, 0.15], "rpy_deg": [0, 0, 90]},
                    {"position": [50, 0, 0], "rpy_deg": [0, 0, 0]}]})",
      Vector3(0, 0.2, 0.1), 1.0);
  EXPECT_EQ(parsed.poses.size(), 1u);
  ASSERT_EQ(parsed.failures.size(), 1u);
  EXPECT_NE(parsed.failures[0].find("from the scene"), std::string::npos) << parsed.failures[0];
}

bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = io::utf8_sequence_length(s.substr(i));
    if (n == 0) return false;
    i += n;
  }
  return true;
}

// Replies that used to make writing goal.json throw after the whole search: bytes that are not
// UTF-8, and non-ASCII text cut at 40 bytes. Every failure text is valid UTF-8 now.
TEST(VlmScorer, NonUtf8AndNonAsciiRepliesGiveFailureTextsThatCanBeSaved) {
  const std::vector<std::string> raw = {
      // a chat completion whose content has bytes that are not UTF-8
      "{\"choices\": [{\"message\": {\"content\": \"score \xff\xfe\xc3\"}}]}",
      // not JSON at all, binary
      std::string("\x89PNG\r\n\x1a\n\xff\xd8\x00\x01", 12),
  };
  const std::string accents = "\xC3\xA9";  // é
  std::string long_accents;
  for (int i = 0; i < 30; ++i) long_accents += accents;
  ScriptedChatServer server([&](const nlohmann::json& request, int) {
    const std::string text = request["messages"][0]["content"][0]["text"];
    const int i = std::stoi(text.substr(text.find("position [") + 10));
    if (i < 2) return ScriptedReply{200, "", raw[static_cast<std::size_t>(i)]};
    return ScriptedReply{200, "{\"score\": \"" + long_accents + "\"}"};
  });
  ChatOptions o = options_for(server);
  o.max_attempts = 1;
  ChatClient client(o);
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  std::vector<Pose> batch;
  for (int i = 0; i < 3; ++i)
    batch.push_back(make_pose<double>(Matrix3::Identity(), Vector3(double(i), 0, 0)));
  const auto scores = scorer.score(batch);
  ASSERT_EQ(scores.size(), 3u);
  for (const auto& s : scores) {
    EXPECT_FALSE(s.ok());
    EXPECT_FALSE(s.failure.empty());
    EXPECT_TRUE(valid_utf8(s.failure)) << s.failure;
    EXPECT_NO_THROW((void)nlohmann::json({{"failure", s.failure}}).dump());
  }
  EXPECT_NE(scores[2].failure.find("is not a number"), std::string::npos) << scores[2].failure;
}

TEST(ChatClient, RefusesRepliesLargerThanTheCap) {
  const std::string huge(3u << 20, 'x');
  ScriptedChatServer server([&](const nlohmann::json&, int) {
    return ScriptedReply{200, "", huge};
  });
  ChatOptions o = options_for(server);
  o.max_response_bytes = 1u << 20;
  ChatClient client(o);
  try {
    client.complete(nlohmann::json::array({text_part("hi")}));
    FAIL() << "a 3 MiB reply was accepted under a 1 MiB cap";
  } catch (const VlmError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than 1048576 bytes"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(server.requests().size(), 1u);  // refused, not retried
}

TEST(ChatClient, ACancelAbortsTheRequestInFlightAndStartsNoOther) {
  ScriptedChatServer slow([](const nlohmann::json&, int) {
    return ScriptedReply{200, R"({"score": 5})", "", 3000ms};
  });
  std::atomic<bool> cancel{false};
  ChatOptions o = options_for(slow);
  o.timeout = 10000ms;
  o.max_attempts = 3;
  o.cancel = &cancel;
  ChatClient client(o);
  std::thread interrupt([&] {
    while (slow.requests().empty()) std::this_thread::sleep_for(5ms);
    cancel = true;
  });
  try {
    client.complete(nlohmann::json::array({text_part("hi")}));
    ADD_FAILURE() << "the cancelled request returned";
  } catch (const VlmError& e) {
    EXPECT_NE(std::string(e.what()).find("cancelled"), std::string::npos) << e.what();
  }
  interrupt.join();
  EXPECT_EQ(slow.requests().size(), 1u);  // no retry after the cancel
  // Once cancelled, nothing more is sent.
  EXPECT_THROW(client.complete(nlohmann::json::array({text_part("hi")})), VlmError);
  EXPECT_EQ(slow.requests().size(), 1u);
}

TEST(ChatClient, TellsWhetherAServerAnswersBeforeTheSearch) {
  ScriptedChatServer server([](const nlohmann::json&, int) {
    return ScriptedReply{404, "", "{\"error\": \"no such route\"}"};
  });
  EXPECT_FALSE(ChatClient(options_for(server)).unreachable(2000ms).has_value());
  EXPECT_EQ(server.paths().back(), "/v1/models");
  // A port with nothing listening: take one from a server that is gone.
  std::string url;
  {
    ScriptedChatServer gone([](const nlohmann::json&, int) { return ScriptedReply{200, "{}"}; });
    url = gone.url();
  }
  ChatOptions o;
  o.base_url = url;
  const auto why = ChatClient(o).unreachable(2000ms);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("no server answers at " + url + "/v1/models"), std::string::npos) << *why;
}

TEST(VlmScorer, APoseTheCheckRefusesCostsNoRequestAndFailsWithTheReason) {
  ScriptedChatServer server([](const nlohmann::json&, int) {
    return ScriptedReply{200, R"({"score": 7})"};
  });
  ChatClient client(options_for(server));
  VlmPoseScorer scorer(client, spray_text(), tiny_png, "{pose}");
  scorer.set_pose_check([](const Pose& T) -> std::optional<std::string> {
    if (T.translation().z() < 0) return "below the table";
    return std::nullopt;
  });
  const std::vector<Pose> batch = {make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.2)),
                                   make_pose<double>(Matrix3::Identity(), Vector3(0, 0, -0.01)),
                                   make_pose<double>(Matrix3::Identity(), Vector3(0, 0, 0.1))};
  const auto scores = scorer.score(batch);
  EXPECT_EQ(scores[0].value, 7);
  EXPECT_FALSE(scores[1].ok());
  EXPECT_EQ(scores[1].failure, "below the table");
  EXPECT_EQ(scores[2].value, 7);
  EXPECT_EQ(server.requests().size(), 2u);
}

// Random bytes as the server's whole reply body: the client either returns valid UTF-8 text or
// throws VlmError with a valid UTF-8 message; nothing else.
TEST(ChatClient, RandomReplyBodiesGiveTextOrAVlmErrorThatCanBeSaved) {
  std::mt19937_64 gen(9);
  std::vector<std::string> bodies;
  for (int t = 0; t < 40; ++t) {
    std::string b(1 + gen() % 200, '\0');
    for (auto& c : b) c = static_cast<char>(gen() % 256);
    if (t % 3 == 0) b = "{\"choices\": [{\"message\": {\"content\": \"" + b + "\"}}]}";
    bodies.push_back(b);
  }
  ScriptedChatServer server([&](const nlohmann::json&, int index) {
    return ScriptedReply{200, "", bodies[static_cast<std::size_t>(index) % bodies.size()]};
  });
  ChatOptions o = options_for(server);
  o.max_attempts = 1;
  ChatClient client(o);
  for (std::size_t t = 0; t < bodies.size(); ++t) {
    try {
      const ChatReply r = client.complete(nlohmann::json::array({text_part("hi")}));
      EXPECT_TRUE(valid_utf8(r.content));
    } catch (const VlmError& e) {
      EXPECT_TRUE(valid_utf8(e.what())) << t;
      EXPECT_NO_THROW((void)nlohmann::json(std::string(e.what())).dump());
    }
  }
}

TEST(VlmReply, ParsersSurviveRandomInput) {
  std::mt19937_64 gen(5);
  const std::string alphabet = "{}[]\":,0123456789.-eE scorepositionrpy_deg\\\n";
  for (int t = 0; t < 20000; ++t) {
    std::string s;
    const std::size_t n = gen() % 80;
    for (std::size_t i = 0; i < n; ++i) s.push_back(alphabet[gen() % alphabet.size()]);
    if (t % 7 == 0) s = "{\"score\": " + s;
    const ParsedScore p = parse_score_reply(s);
    if (p.score) {
      EXPECT_GE(*p.score, 0.0);
      EXPECT_LE(*p.score, 10.0);
    } else {
      EXPECT_FALSE(p.failure.empty()) << s;
    }
    const ParsedPoses q = parse_pose_proposals(s, Vector3::Zero(), 1.0);
    for (const Pose& pose : q.poses) {
      EXPECT_TRUE(pose.matrix().allFinite());
      EXPECT_LE(pose.translation().norm(), 1.0);
    }
  }
}

}  // namespace
