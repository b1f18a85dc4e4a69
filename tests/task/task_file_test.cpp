// Task files read into the library's FunctionalTask: the fields land in the library's own structs,
// finger names are the hand's, and bad files are refused naming the field.
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/task/task_file.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "../support/three_finger_hand.hpp"

namespace {

nlohmann::json minimal_task() {
  return nlohmann::json::parse(R"({
    "name": "press_block",
    "object": {"mass_kg": 0.1,
               "parts": [{"shape": "box", "size": [0.03, 0.03, 0.05], "pos": [0, 0, 0.05]}],
               "mechanism": {"joint": "button", "type": "slide", "pos": [0, 0, 0.1],
                             "axis": [0, 0, -1], "range": [0, 0.01], "stiffness": 100,
                             "mass_kg": 0.01,
                             "parts": [{"shape": "cylinder", "size": [0.01, 0.003],
                                        "pos": [0, 0, 0.102]}]}},
    "actuation": {"p_act": [0, 0, 0.105], "d_act": [0, 0, -2], "threshold": 0.004,
                  "fingers": ["thumb", "index"], "press_depth_m": 0.008},
    "function": {"p_fnc": [0.03, 0, 0.08], "d_fnc": [1, 0, 0]},
    "target": {"name": "wall", "p_tgt": [0.8, 0, 0.2], "parts": []},
    "start": {"pos": [0.5, 0, 0], "yaw_deg": 90, "position_noise_m": 0.02, "yaw_noise_deg": 10},
    "success": {"goal_position_tolerance_m": 0.04, "goal_angle_tolerance_deg": 30},
    "goal_search": {"standoff_max_m": 0.3},
    "reward": {"w_force": 2}
  })");
}

TEST(TaskFile, FieldsLandInTheLibrarysStructs) {
  const auto t = codex::io::parse_functional_task(minimal_task().dump(), "inline.json");
  EXPECT_EQ(t.name, "press_block");
  EXPECT_EQ(t.description, "press_block");
  EXPECT_EQ(t.source, "inline.json");
  EXPECT_FALSE(t.fingerprint.empty());
  ASSERT_EQ(t.body_parts.size(), 1u);
  ASSERT_EQ(t.mechanism_parts.size(), 1u);
  EXPECT_EQ(t.all_object_parts().size(), 2u);
  EXPECT_EQ(t.actuation.d_act_object, -codex::Vector3::UnitZ());  // normalised
  EXPECT_EQ(t.actuation.allowed_fingers,
            (std::vector<codex::LeapFinger>{codex::LeapFinger::kThumb, codex::LeapFinger::kIndex}));
  EXPECT_DOUBLE_EQ(t.reward.actuation_threshold, 0.004);
  EXPECT_DOUBLE_EQ(t.reward.goal_angle_tolerance_rad, 30 * M_PI / 180);
  EXPECT_DOUBLE_EQ(t.reward.w_force, 2.0);
  EXPECT_DOUBLE_EQ(t.geometry.press_depth_m, 0.008);
  EXPECT_DOUBLE_EQ(t.timing.press_start_fraction, 1.0);  // the default: after the move
  EXPECT_DOUBLE_EQ(t.timing.press_hold_s, 0.5);
  EXPECT_DOUBLE_EQ(t.goal_search.standoff_max_m, 0.3);
  EXPECT_DOUBLE_EQ(t.goal_search.min_height_m, 0.05);
  EXPECT_EQ(t.function.d_fnc_object, codex::Vector3::UnitX());
  EXPECT_NEAR(t.start_yaw_noise_rad, 10 * M_PI / 180, 1e-15);
  EXPECT_TRUE(t.T_world_object_start.linear().isApprox(
      Eigen::AngleAxisd(M_PI / 2, codex::Vector3::UnitZ()).toRotationMatrix()));
  // What a run needs from it.
  const codex::LeapHand hand;
  EXPECT_DOUBLE_EQ(codex::make_primitive(hand, t).geometry().press_depth_m, 0.008);
  const auto pt = codex::make_primitive_task(t, t.T_world_object_start);
  EXPECT_EQ(pt.p_act_object, t.actuation.p_act_object);
  EXPECT_DOUBLE_EQ(codex::make_reward_params(t, t.T_world_object_start).max_tilt_rad,
                   codex::RewardParams{}.max_tilt_rad);
}

// Without fingers or a force-closure option the pipeline tries every finger and both options
// (the pipeline chooses); a file that sets either restricts it.
TEST(TaskFile, TheMethodsChoicesAreLeftToThePipelineUnlessTheFileRestrictsThem) {
  auto j = minimal_task();
  j["actuation"].erase("fingers");
  const auto open = codex::io::parse_functional_task(j.dump(), "open.json");
  EXPECT_EQ(open.actuation.allowed_fingers, codex::all_fingers<codex::LeapHand>());
  EXPECT_EQ(open.force_closure_options, (std::vector<bool>{false, true}));
  const auto three =
      codex::io::parse_functional_task<codex::testing::ThreeFingerHand>(j.dump(), "t.json");
  EXPECT_EQ(three.actuation.allowed_fingers.size(), 3u);
  j["actuation"]["exclude_from_force_closure"] = false;
  EXPECT_EQ(codex::io::parse_functional_task(j.dump(), "set.json").force_closure_options,
            (std::vector<bool>{false}));
  j["actuation"]["exclude_from_force_closure"] = true;
  EXPECT_EQ(codex::io::parse_functional_task(j.dump(), "set.json").force_closure_options,
            (std::vector<bool>{true}));
}

TEST(TaskFile, FingerNamesAreTheHandsOwn) {
  auto j = minimal_task();
  const auto allegro = codex::io::parse_functional_task<codex::AllegroHand>(j.dump(), "a.json");
  EXPECT_EQ(allegro.actuation.allowed_fingers[0], codex::AllegroFinger::kThumb);
  j["actuation"]["fingers"] = {"b"};
  const auto three =
      codex::io::parse_functional_task<codex::testing::ThreeFingerHand>(j.dump(), "t.json");
  EXPECT_EQ(three.actuation.allowed_fingers[0], codex::testing::ThreeFinger::kB);
  j["actuation"]["fingers"] = {"thumb"};
  try {
    codex::io::parse_functional_task<codex::testing::ThreeFingerHand>(j.dump(), "t.json");
    ADD_FAILURE() << "accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'actuation.fingers[0]' must be a, b or c (got 'thumb')"),
              std::string::npos)
        << e.what();
  }
}

void expect_refused(const nlohmann::json& j, const std::string& needle) {
  try {
    codex::io::parse_functional_task(j.dump(), "bad.json");
    ADD_FAILURE() << "accepted; expected an error with: " << needle;
  } catch (const codex::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("task file 'bad.json'"), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(TaskFile, BadFilesAreRefusedNamingTheField) {
  auto j = minimal_task();
  j.erase("actuation");
  expect_refused(j, "field 'actuation' is missing");
  j = minimal_task();
  j["start"]["pos"] = {0.5, 0, 0.03};
  expect_refused(j, "field 'start.pos' puts the object's lowest point at z = 0.0");
  j = minimal_task();
  j["name"] = "../escape";
  expect_refused(j, "field 'name' must be one word");
  j = minimal_task();
  j["actuation"]["press_start_fraction"] = 1.5;
  expect_refused(j, "'actuation.press_start_fraction' must be at most 1");
  j = minimal_task();
  j["actuation"]["press_hold_s"] = 0.0;
  expect_refused(j, "'actuation.press_hold_s' is 0 with press_start_fraction 1");
  j = minimal_task();
  j["object"]["mechanism"]["parts"] = nlohmann::json::array();
  expect_refused(j, "'object.mechanism.parts' must hold at least one part");
  j = minimal_task();
  j["function"]["d_fnc"] = {0, 0, 0};
  expect_refused(j, "'function.d_fnc' must be a non-zero direction");
  j = minimal_task();
  j["reward"] = {{"w_stability", 0}, {"w_lifting", 0}, {"w_alignment", 0}, {"w_force", 0}};
  expect_refused(j, "'reward' needs at least one positive weight");
  try {
    codex::io::parse_functional_task("{\"name\": ", "cut.json");
    ADD_FAILURE();
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("task file 'cut.json' is not valid JSON"),
              std::string::npos);
  }
  EXPECT_THROW(codex::io::load_functional_task("/nonexistent/task.json"), codex::Error);
}

// A key the format does not have is refused, with the nearest known key when one is close: a
// misspelt optional field would otherwise be left at its default without a word.
TEST(TaskFile, UnknownKeysAreRefusedWithTheNearestKnownOne) {
  auto j = minimal_task();
  j["actuation"]["treshold"] = 0.004;
  expect_refused(j, "field 'actuation.treshold' is not a field of 'actuation' (did you mean "
                    "'threshold'?)");
  j = minimal_task();
  j["start"]["yaw_range"] = 45;
  expect_refused(j, "'start.yaw_range' is not a field of 'start' (did you mean 'yaw_range_deg'?)");
  j = minimal_task();
  j["object"]["parts"][0]["rpy"] = {0, 0, 90};
  expect_refused(j, "'object.parts[0].rpy' is not a field of 'object.parts[]'");
  j = minimal_task();
  j["object"]["mechanism"]["stifness"] = 50;
  expect_refused(j, "did you mean 'stiffness'?");
  j = minimal_task();
  j["simulation"] = {{"timestep", 0.002}};
  expect_refused(j, "'simulation.timestep' is not a field of 'simulation' (did you mean "
                    "'timestep_s'?)");
  // Nothing near: the object's fields are listed.
  j = minimal_task();
  j["notes"] = "hand-made";
  expect_refused(j, "'notes' is not a field of a task file (its fields: actuation, ");
  // A misspelt required field is named as unknown, not only as missing.
  j = minimal_task();
  j["function"]["d_fnc_"] = j["function"]["d_fnc"];
  j["function"].erase("d_fnc");
  expect_refused(j, "'function.d_fnc_' is not a field of 'function' (did you mean 'd_fnc'?)");
  EXPECT_EQ(codex::io::nearest_key("w_forse", {"w_force", "w_lifting"}), "w_force");
  EXPECT_EQ(codex::io::nearest_key("tihs", {"this"}), "this");  // two neighbours swapped
  EXPECT_EQ(codex::io::nearest_key("zzzzzz", {"w_force", "w_lifting"}), "");
}

// Every task file the project ships reads without an unknown key.
TEST(TaskFile, EveryShippedTaskFileUsesOnlyKnownKeys) {
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(CODEX_TASKS_DIR)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    const auto j = nlohmann::json::parse(in);
    if (!j.contains("object")) continue;  // not a task (e.g. a suite's index)
    ++files;
    EXPECT_NO_THROW(codex::io::refuse_unknown_keys(j, codex::io::TaskFileReader(e.path().string())))
        << e.path();
  }
  EXPECT_GE(files, 18);
}

TEST(TaskFile, TheFingerprintFollowsTheContentNotItsLayout) {
  const auto j = minimal_task();
  const auto a = codex::io::parse_functional_task(j.dump(), "a.json");
  const auto b = codex::io::parse_functional_task(j.dump(2), "b.json");
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  auto edited = j;
  edited["actuation"]["threshold"] = 0.005;
  EXPECT_NE(codex::io::parse_functional_task(edited.dump(), "c.json").fingerprint, a.fingerprint);
}

#if defined(CODEX_HAS_ASSIMP)
// A mesh part: the file relative to the task file, scaled, repaired and signed; the object's SDF
// and bounds include it; its bytes enter the fingerprint; a missing file names the field.
TEST(TaskFile, AMeshPartIsReadRelativeToTheTaskFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("codex_task_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "meshes");
  // A 6 x 6 x 10 cm box in millimetres, as CAD exports write it, with the bottom at z = 0.
  const auto write_box = [&](double hz) {
    std::ofstream obj(dir / "meshes" / "block.obj");
    for (int k = 0; k < 8; ++k)
      obj << "v " << ((k & 1) ? 30 : -30) << " " << ((k & 2) ? 30 : -30) << " "
          << ((k & 4) ? 2 * hz : 0) << "\n";
    obj << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  };
  write_box(50);
  auto j = minimal_task();
  j["object"]["parts"][0] = {{"shape", "mesh"}, {"file", "meshes/block.obj"}, {"scale", 0.001},
                             {"pos", {0, 0, 0}}};
  const auto task_path = dir / "press_block.json";
  std::ofstream(task_path) << j.dump(2);
  const auto task = codex::io::load_functional_task(task_path);
  ASSERT_EQ(task.body_parts[0].kind, codex::ShapeKind::kMesh);
  EXPECT_EQ(task.body_parts[0].mesh->triangles(), 12);
  EXPECT_TRUE(task.body_parts[0].mesh->repair().closed);
  const auto sdf = codex::object_sdf(task);
  EXPECT_NEAR(sdf.distance(codex::Vector3(0, 0, 0.05)), -0.03, 1e-9);
  EXPECT_NEAR(sdf.distance(codex::Vector3(0.05, 0, 0.05)), 0.02, 1e-9);
  const auto box = codex::bounds_of(codex::part_corners(task.body_parts));
  EXPECT_NEAR(box.max().z(), 0.1, 1e-12);
  // Another version of the mesh is another task.
  write_box(40);
  EXPECT_NE(codex::io::load_functional_task(task_path).fingerprint, task.fingerprint);
  j["object"]["parts"][0]["file"] = "meshes/missing.obj";
  std::ofstream(task_path) << j.dump(2);
  try {
    codex::io::load_functional_task(task_path);
    ADD_FAILURE() << "a missing mesh file was accepted";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'object.parts[0].file' cannot be used"),
              std::string::npos)
        << e.what();
  }
  // Targets are scenery made of primitives.
  j = minimal_task();
  j["target"]["parts"] = {{{"shape", "mesh"}, {"file", "meshes/block.obj"}, {"pos", {1, 0, 0}}}};
  std::ofstream(task_path) << j.dump(2);
  EXPECT_THROW(codex::io::load_functional_task(task_path), codex::Error);
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
