// The validated run-file readers and the strict argument parsers: every malformed input named in
// the error, nothing malformed ever returned, and a fuzzed file never escapes as anything but a
// codex::Error that names the file.
#include <codex/io/arguments.hpp>
#include <codex/run/run_files.hpp>
#include <codex/task/task_file.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace {

using namespace codex;
using run::Json;

// Runs f and returns the codex::Error's message; fails the test if f does not throw one.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-codex exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
}

#define EXPECT_ERROR_MENTIONS(expr, ...)                                            \
  do {                                                                              \
    const std::string message_ = error_of([&] { (void)(expr); });                   \
    for (const std::string& part_ : std::initializer_list<std::string>{__VA_ARGS__}) { \
      EXPECT_NE(message_.find(part_), std::string::npos)                              \
          << "'" << part_ << "' not in: " << message_;                                \
    }                                                                                 \
  } while (0)

TEST(ArgumentParsing, AcceptsOnlyWholeIntegersInRange) {
  EXPECT_EQ(io::parse_integer_argument("--count", "12", 1, 100), 12);
  EXPECT_EQ(io::parse_integer_argument("--count", "+3", 1, 100), 3);
  EXPECT_EQ(io::parse_integer_argument("--seed", "0", 0, 10), 0);
  for (const char* bad : {"", "2.9", "1e10", "12abc", " 4", "0x10", "--", "+"})
    EXPECT_ERROR_MENTIONS(io::parse_integer_argument("--count", bad, 1, 100), "--count",
                          std::string("'") + bad + "'");
  EXPECT_ERROR_MENTIONS(io::parse_integer_argument("--candidate", "-1", 0, 4), "--candidate",
                        "[0, 4]");
  EXPECT_ERROR_MENTIONS(io::parse_integer_argument("--candidate", "10000000000", 0, 4),
                        "[0, 4]");
  EXPECT_ERROR_MENTIONS(io::parse_integer_argument("--n", "99999999999999999999999", 0),
                        "--n");
}

TEST(ArgumentParsing, AcceptsOnlyFiniteNumbersAndListsOfTheRightLength) {
  EXPECT_DOUBLE_EQ(io::parse_number_argument("--mu", "0.5"), 0.5);
  EXPECT_DOUBLE_EQ(io::parse_number_argument("--mu", "1e-3"), 1e-3);
  for (const char* bad : {"", "nan", "inf", "-inf", "0.5x", "1,2"})
    EXPECT_ERROR_MENTIONS(io::parse_number_argument("--mu", bad), "--mu");
  EXPECT_ERROR_MENTIONS(io::parse_number_argument("--mu", "2", 0, 1), "[0, 1]");
  const auto v = io::parse_number_list_argument("--base", "0.1,-2,3", 3);
  EXPECT_EQ(v, (std::vector<double>{0.1, -2, 3}));
  EXPECT_ERROR_MENTIONS(io::parse_number_list_argument("--base", "0.1,2", 3), "3 comma-separated");
  EXPECT_ERROR_MENTIONS(io::parse_number_list_argument("--base", "0.1,,2", 3), "--base");
}

TEST(TaskFingerprint, IgnoresFormattingAndSeesEveryValue) {
  const Json a = Json::parse(R"({"name": "t", "x": [1, 2.5], "y": {"z": true}})");
  const Json b = Json::parse("{\"y\":{\"z\":true},\n  \"x\":[1,2.5],\"name\":\"t\"}");
  EXPECT_EQ(io::task_fingerprint(a), io::task_fingerprint(b));
  EXPECT_EQ(io::task_fingerprint(a).size(), 16u);
  Json c = a;
  c["x"][1] = 2.5000001;
  EXPECT_NE(io::task_fingerprint(a), io::task_fingerprint(c));
  c = a;
  c["y"]["z"] = false;
  EXPECT_NE(io::task_fingerprint(a), io::task_fingerprint(c));
}

// A valid candidates.json with two candidates, as codex-demo writes it.
Json valid_candidates() {
  const LeapHand hand;
  Json list = Json::array();
  for (int k = 0; k < 2; ++k) {
    PrimitiveCandidate c;
    c.T_object_palm = make_pose<double>(
        Matrix3(Eigen::AngleAxisd(0.3 + k, Vector3(1, 2, 3).normalized())), Vector3(0.1, -0.02, k));
    c.q = 0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits());
    c.actuation_finger = k == 0 ? std::optional<LeapFinger>(LeapFinger::kThumb) : std::nullopt;
    Json j = run::candidate_json(c);
    j["l_star"] = 0.4;  // extra fields are ignored
    list.push_back(j);
  }
  return {{"candidates", list}, {"task", run::provenance_json({"spray_plant", "0123456789abcdef"})}};
}

run::CandidatesFile read_candidates(const Json& j) {
  return run::read_candidates_file(run::RunFileReader("candidates.json", j.dump()), LeapHand());
}

TEST(CandidatesFile, ReadsBackWhatWasWritten) {
  const LeapHand hand;
  const Json j = valid_candidates();
  const auto file = read_candidates(j);
  ASSERT_EQ(file.candidates.size(), 2u);
  EXPECT_EQ(file.candidates[0].actuation_finger, LeapFinger::kThumb);
  EXPECT_FALSE(file.candidates[1].actuation_finger.has_value());
  EXPECT_LT((file.candidates[0].q -
             0.5 * (hand.tree().lower_limits() + hand.tree().upper_limits()))
                .norm(),
            1e-12);
  EXPECT_NEAR(file.candidates[1].T_object_palm.translation().z(), 1.0, 1e-12);
  // The force-closure option: absent (files from before it was recorded) means the acting finger
  // is part of the grasp; it survives writing and reading.
  EXPECT_FALSE(file.candidates[0].holds_without_actuation_finger);
  PrimitiveCandidate holding = file.candidates[0];
  holding.holds_without_actuation_finger = true;
  Json written = j;
  written["candidates"][0] = run::candidate_json(holding);
  EXPECT_TRUE(read_candidates(written).candidates[0].holds_without_actuation_finger);
  ASSERT_TRUE(file.provenance.has_value());
  EXPECT_EQ(file.provenance->task_name, "spray_plant");
  // The pose survives the round trip.
  const Json again = run::candidate_json(file.candidates[0]);
  EXPECT_LT((run::RunFileReader("x", again.dump()).pose(again["T_object_palm"], "p").matrix() -
             file.candidates[0].T_object_palm.matrix())
                .norm(),
            1e-12);
}

TEST(CandidatesFile, RefusesEachMalformedFieldByName) {
  const auto with = [](auto edit) {
    Json j = valid_candidates();
    edit(j);
    return j;
  };
  const auto& c1 = "candidates[1]";
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) {
                          j["candidates"][1]["q_motor_order"] = {0.1, 0.2};
                        })),
                        "candidates.json", std::string(c1) + ".q_motor_order",
                        "must have 16 values (it has 2)");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["q_motor_order"] = Json::array(); })),
      "candidates[0].q_motor_order", "(it has 0)");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["q_motor_order"][3] = "x"; })),
      "candidates[0].q_motor_order[3]", "must be a number");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["q_motor_order"][5] = nullptr; })),
      "q_motor_order[5]", "null");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["q_motor_order"][0] = 3.5; })),
      "q_motor_order[0]", "outside the joint's limits");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) {
                          j["candidates"][1]["T_object_palm"]["quaternion_wxyz"] = {0, 0, 0, 0};
                        })),
                        "candidates[1].T_object_palm.quaternion_wxyz", "unit quaternion");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) {
                          j["candidates"][1]["T_object_palm"]["quaternion_wxyz"] = {1, 0, 0, 0.1};
                        })),
                        "unit quaternion");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) {
                          j["candidates"][0]["T_object_palm"]["position"] = {1, 2};
                        })),
                        "T_object_palm.position", "3 values");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["actuation_finger"] = "pinky"; })),
      "candidates[0].actuation_finger", "'pinky'");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0]["actuation_finger"] = 2; })),
      "actuation_finger", "must be a string");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) {
                          j["candidates"][1]["holds_without_actuation_finger"] = "yes";
                        })),
                        "candidates[1].holds_without_actuation_finger", "true or false");
  EXPECT_ERROR_MENTIONS(
      read_candidates(with([](Json& j) { j["candidates"][0].erase("T_object_palm"); })),
      "candidates[0].T_object_palm", "is missing");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) { j["candidates"] = Json::array(); })),
                        "candidates", "holds no grasp candidate");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) { j["candidates"] = 3; })), "candidates",
                        "must be an array");
  EXPECT_ERROR_MENTIONS(read_candidates(with([](Json& j) { j["hand"] = "allegro"; })), "hand",
                        "'allegro'", "another hand");
  EXPECT_NO_THROW(read_candidates(with([](Json& j) { j["hand"] = "leap"; })));
  EXPECT_ERROR_MENTIONS(read_candidates(Json::array()), "candidates.json", "must be a JSON object");
  EXPECT_ERROR_MENTIONS(run::RunFileReader("candidates.json", "{\"candidates\": [1,"),
                        "candidates.json", "not valid JSON");
  EXPECT_ERROR_MENTIONS(run::RunFileReader("/no/such/dir/candidates.json"), "cannot read",
                        "/no/such/dir/candidates.json");
}

Json valid_policy(std::size_t candidates) {
  Json list = Json::array();
  for (std::size_t c = 0; c < candidates; ++c)
    list.push_back({{"candidate", c}, {"action", std::vector<double>(38, 0.1 * double(c))}});
  return {{"actions", list}, {"chosen_candidate", candidates - 1}};
}

run::PolicyFile read_policy(const Json& j, std::size_t candidates) {
  return run::read_policy_file<LeapHand>(run::RunFileReader("policy.json", j.dump()), candidates);
}

// A policy network (the primitive's observation and action sizes) with random parameters and a
// normaliser.
codex::PolicySnapshot<float> random_network(unsigned seed) {
  const std::vector<int> sizes = {codex::policy_observation_size<codex::LeapHand>, 8, 8,
                                  codex::PrimitiveActionLayout::kSize};
  const codex::Mlp<float> shape(sizes, codex::Activation::kTanh);
  std::mt19937 gen(seed);
  std::normal_distribution<float> n(0.0f, 0.3f);
  Eigen::VectorXf params(shape.num_params());
  for (Eigen::Index i = 0; i < params.size(); ++i) params(i) = n(gen);
  Eigen::VectorXd mean(sizes.front()), var(sizes.front());
  for (int i = 0; i < sizes.front(); ++i) {
    mean(i) = 0.01 * i;
    var(i) = 0.5 + 0.1 * i;
  }
  return codex::PolicySnapshot<float>(sizes, codex::Activation::kTanh, params, true, mean, var,
                                      5.0);
}

// The network goes through policy.json exactly: the same actions bit for bit after reading back.
TEST(PolicyFile, ANetworkReadsBackExactlyAndItsSizesAreChecked) {
  const auto net = random_network(3);
  Json j = valid_policy(2);
  j["network"] = run::policy_network_json(net);
  const codex::Pose base =
      codex::make_pose<double>(codex::Matrix3::Identity(), codex::Vector3(-0.55, 0, 0));
  j["robot_base"] = run::pose_json(base);
  const auto p = read_policy(j, 2);
  ASSERT_TRUE(p.network.has_value());
  EXPECT_TRUE(p.T_world_robot_base.isApprox(base, 1e-15));
  EXPECT_EQ(p.network->params(), net.params());
  const Eigen::MatrixXd obs =
      Eigen::MatrixXd::Random(codex::policy_observation_size<codex::LeapHand>, 4);
  EXPECT_EQ(p.network->act(obs), net.act(obs));
  // Files without a network (older runs) still read.
  EXPECT_FALSE(read_policy(valid_policy(2), 2).network.has_value());
  Json bad = j;
  bad["network"]["sizes"][0] = 29;  // an observation without the start pose
  EXPECT_ERROR_MENTIONS(read_policy(bad, 2), "network.sizes", "maps 29 observations");
  bad = j;
  bad["network"]["parameters"].erase(0);
  EXPECT_ERROR_MENTIONS(read_policy(bad, 2), "network.parameters", "must have");
  bad = j;
  bad["network"]["normalizer"]["var"][3] = -1.0;
  EXPECT_ERROR_MENTIONS(read_policy(bad, 2), "network.normalizer.var", ">= 0");
  bad = j;
  bad["network"]["activation"] = "sigmoid";
  EXPECT_ERROR_MENTIONS(read_policy(bad, 2), "network.activation", "tanh or relu");
  bad = j;
  bad.erase("robot_base");
  EXPECT_ERROR_MENTIONS(read_policy(bad, 2), "robot_base");
}

TEST(PolicyFile, ReadsActionsAndTheChosenGraspAndRefusesMismatches) {
  const auto p = read_policy(valid_policy(3), 3);
  ASSERT_EQ(p.actions.size(), 3u);
  EXPECT_EQ(p.actions[2].size(), 38);
  EXPECT_DOUBLE_EQ(p.actions[2](0), 0.2);
  EXPECT_EQ(p.chosen_candidate, 2u);
  EXPECT_FALSE(p.provenance.has_value());

  EXPECT_ERROR_MENTIONS(read_policy(valid_policy(3), 2), "policy.json", "actions",
                        "has 3 entries but the run has 2 candidates");
  Json j = valid_policy(2);
  j["actions"][1]["action"] = std::vector<double>(37, 0.0);
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "actions[1].action", "must have 38 values");
  j = valid_policy(2);
  j["chosen_candidate"] = 2;
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "chosen_candidate", "[0, 1]");
  j["chosen_candidate"] = -1;
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "chosen_candidate", "[0, 1]");
  j["chosen_candidate"] = 1.5;
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "chosen_candidate", "must be an integer");
  j["chosen_candidate"] = 1e10;
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "chosen_candidate");
  j = valid_policy(2);
  j["actions"][0]["candidate"] = 1;
  EXPECT_ERROR_MENTIONS(read_policy(j, 2), "actions[0].candidate", "must be 0");
}

TEST(PolicyFile, ReadsTheGraspOrderAndRefusesOneThatIsNotEachCandidateOnce) {
  Json j = valid_policy(3);
  EXPECT_TRUE(read_policy(j, 3).candidate_order.empty());  // a file from before
  EXPECT_FALSE(read_policy(j, 3).grasp_per_start);
  j["candidate_order"] = {2, 0, 1};
  j["grasp_per_start"] = true;
  const auto p = read_policy(j, 3);
  EXPECT_EQ(p.candidate_order, (std::vector<std::size_t>{2, 0, 1}));
  EXPECT_TRUE(p.grasp_per_start);
  j["candidate_order"] = {2, 0};
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "candidate_order", "each of the run's 3 candidates");
  j["candidate_order"] = {2, 0, 0};
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "candidate_order", "candidate 0 twice");
  j["candidate_order"] = {2, 0, 3};
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "candidate_order[2]", "[0, 2]");
  j["candidate_order"] = {0, 2, 1};
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "candidate_order", "begin with chosen_candidate (2)");
  j["candidate_order"] = {2, 0, 1};
  j["grasp_per_start"] = "yes";
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "grasp_per_start", "true or false");
  j.erase("candidate_order");
  j["grasp_per_start"] = true;
  EXPECT_ERROR_MENTIONS(read_policy(j, 3), "grasp_per_start", "needs candidate_order");
}

TEST(GoalAndTrainingFiles, ReadValidFilesAndRefuseBadOnes) {
  const Pose T = make_pose<double>(Matrix3(Eigen::AngleAxisd(1.0, Vector3::UnitZ())),
                                   Vector3(0.3, 0.1, 0.2));
  Json goal = {{"T_world_object_goal", run::pose_json(T)}, {"score", 1.0}};
  const auto g = run::read_goal_file(run::RunFileReader("goal.json", goal.dump()));
  EXPECT_LT((g.T_world_object_goal.matrix() - T.matrix()).norm(), 1e-12);
  goal["T_world_object_goal"]["quaternion_wxyz"] = {0, 0, 0, 0};
  EXPECT_ERROR_MENTIONS(run::read_goal_file(run::RunFileReader("goal.json", goal.dump())),
                        "goal.json", "T_world_object_goal.quaternion_wxyz", "unit quaternion");

  const Json t = {{"training_seconds", 12.5}, {"episodes", 64}, {"updates", 2}};
  const auto r = run::read_training_file(run::RunFileReader("training.json", t.dump()));
  EXPECT_DOUBLE_EQ(r.training_seconds, 12.5);
  EXPECT_EQ(r.episodes, 64);
  Json bad = t;
  bad["training_seconds"] = "12";
  EXPECT_ERROR_MENTIONS(run::read_training_file(run::RunFileReader("training.json", bad.dump())),
                        "training.json", "training_seconds", "must be a number");
  bad = t;
  bad["episodes"] = -3;
  EXPECT_ERROR_MENTIONS(run::read_training_file(run::RunFileReader("training.json", bad.dump())),
                        "episodes");
}

TEST(RunProvenance, RefusesAnotherTaskAnotherVersionAndUnrecordedFiles) {
  const run::RunProvenance expected{"glue_wood", "00000000000000aa"};
  Json j = valid_candidates();  // made for spray_plant
  EXPECT_ERROR_MENTIONS(run::check_run_provenance(run::RunFileReader("c.json", j.dump()), expected),
                        "task.name", "'spray_plant'", "another task than 'glue_wood'");
  j["task"]["name"] = "glue_wood";
  EXPECT_ERROR_MENTIONS(run::check_run_provenance(run::RunFileReader("c.json", j.dump()), expected),
                        "task.fingerprint", "the task file changed");
  j["task"]["fingerprint"] = "00000000000000aa";
  run::check_run_provenance(run::RunFileReader("c.json", j.dump()), expected);  // no throw
  j.erase("task");
  EXPECT_ERROR_MENTIONS(run::check_run_provenance(run::RunFileReader("c.json", j.dump()), expected),
                        "records no task");
}

// The run id and seed read back as written; files of two runs are refused, naming both files and
// both runs; files from before run ids were recorded pass; a malformed id is named.
TEST(RunProvenance, OneRunsFilesPassAndTwoRunsFilesAreRefusedByName) {
  const auto file = [](const char* name, const std::string& run_id, std::uint64_t seed) {
    return run::RunFileReader(
        name, Json{{"task", run::provenance_json({"glue_wood", "00000000000000aa", run_id, seed})}}
                  .dump());
  };
  const auto goal = file("goal.json", "00000000000000a1", 3);
  const run::RunProvenance p = goal.provenance();
  EXPECT_EQ(p.run_id, "00000000000000a1");
  EXPECT_EQ(p.seed, std::optional<std::uint64_t>(3));
  const auto same = file("policy.json", "00000000000000a1", 3);
  const auto other = file("policy.json", "00000000000000b2", 4);
  const auto unrecorded = run::RunFileReader(
      "candidates.json",
      Json{{"task", run::provenance_json({"glue_wood", "00000000000000aa"})}}.dump());
  run::check_one_run({&goal, &same, &unrecorded});  // no throw
  run::check_one_run({&unrecorded, &other});        // no throw
  EXPECT_ERROR_MENTIONS(run::check_one_run({&goal, &unrecorded, &other}),
                        "'goal.json' was written by run 00000000000000a1 (seed 3)",
                        "'policy.json' by run 00000000000000b2 (seed 4)",
                        "mixes the files of two runs");
  for (const char* bad : {"a1", "00000000000000A1", "00000000000000g1"})
    EXPECT_ERROR_MENTIONS(file("goal.json", bad, 1).provenance(), "goal.json", "task.run_id",
                          "16 hexadecimal digits");
  const std::string id = run::new_run_id();
  EXPECT_EQ(file("goal.json", id, 1).provenance().run_id, id);
  // The largest seed codex-demo's --seed takes reads back.
  const std::uint64_t largest = std::numeric_limits<long long>::max();
  EXPECT_EQ(file("goal.json", id, largest).provenance().seed,
            std::optional<std::uint64_t>(largest));
}

// Random byte edits of a valid file: every outcome is either a file that passes every check or a
// codex::Error naming the file; nothing else escapes and nothing invalid is returned.
TEST(RunFilesFuzz, MutatedFilesAreReadCorrectlyOrRefusedByName) {
  const LeapHand hand;
  const std::string candidates = valid_candidates().dump(1);
  const std::string policy = valid_policy(2).dump(1);
  std::mt19937_64 gen(2026);
  const std::string alphabet = "0123456789.-+eE,[]{}\":nulltruefalse \n\x01\xff";
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const bool cand = trial % 2 == 0;
    std::string bytes = cand ? candidates : policy;
    const int edits = 1 + static_cast<int>(gen() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = gen() % bytes.size();
      switch (gen() % 4) {
        case 0:
          bytes[at] = alphabet[gen() % alphabet.size()];
          break;
        case 1:
          bytes.erase(at, 1 + gen() % 8);
          break;
        case 2:
          bytes.insert(at, 1, alphabet[gen() % alphabet.size()]);
          break;
        default:
          bytes.resize(at);
          break;
      }
      if (bytes.empty()) bytes = "{";
    }
    const std::string name = cand ? "fuzz_candidates.json" : "fuzz_policy.json";
    try {
      const run::RunFileReader reader(name, bytes);
      if (cand) {
        const auto file = run::read_candidates_file(reader, hand);
        ASSERT_FALSE(file.candidates.empty());
        for (const auto& c : file.candidates) {
          ASSERT_EQ(c.q.size(), 16);
          ASSERT_TRUE(c.q.allFinite());
          ASSERT_TRUE((c.q.array() >= hand.tree().lower_limits().array() - 1e-6).all());
          ASSERT_TRUE((c.q.array() <= hand.tree().upper_limits().array() + 1e-6).all());
          ASSERT_TRUE(c.T_object_palm.matrix().allFinite());
          ASSERT_NEAR(c.T_object_palm.linear().determinant(), 1.0, 1e-9);
        }
      } else {
        const auto file = run::read_policy_file<LeapHand>(reader, 2);
        ASSERT_EQ(file.actions.size(), 2u);
        for (const auto& a : file.actions) {
          ASSERT_EQ(a.size(), 38);
          ASSERT_TRUE(a.allFinite());
        }
        if (file.chosen_candidate) {
          ASSERT_LT(*file.chosen_candidate, 2u);
        }
      }
      ++accepted;
    } catch (const Error& e) {
      ASSERT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      ++refused;
    }
  }
  // Both outcomes occurred, so the check above was exercised both ways.
  EXPECT_GT(accepted, 50);
  EXPECT_GT(refused, 1000);
}

}  // namespace
