#include <codex/cem/anchor.hpp>
#include <codex/geometry/so3_sampling.hpp>

#include <gtest/gtest.h>

namespace {

TEST(AnchorInit, FunctionPointOnTheLineAtTheStandoffAimedAtTheTarget) {
  std::mt19937_64 gen(401);
  for (int k = 0; k < 100; ++k) {
    const codex::Pose start =
        codex::make_pose<double>(codex::random_rotation(gen), 0.3 * codex::random_normal3(gen));
    codex::FunctionalFrame frame{0.05 * codex::random_normal3(gen),
                                 codex::random_normal3(gen).normalized()};
    const codex::Vector3 target(0.6, 0.1, 0.2);
    codex::AnchorOptions options;
    options.standoff_m = 0.12;
    options.roll_about_aim_rad = 0.3 * k / 100.0;
    const codex::Pose T = codex::anchor_init(start, frame, target, options);
    const codex::Vector3 p_start = start * frame.p_fnc_object, p_goal = T * frame.p_fnc_object;
    const codex::Vector3 aim = (target - p_start).normalized();
    EXPECT_NEAR((target - p_goal).norm(), 0.12, 1e-12);
    EXPECT_NEAR((target - p_goal).normalized().dot(aim), 1.0, 1e-12);     // on the line
    EXPECT_NEAR((T.linear() * frame.d_fnc_object).dot(aim), 1.0, 1e-12);  // aimed
    EXPECT_NEAR((T.linear().transpose() * T.linear() - codex::Matrix3::Identity()).norm(), 0.0,
                1e-12);
  }
}

TEST(AnchorInit, WithoutRollItIsTheSmallestReorientation) {
  const codex::Pose start = codex::Pose::Identity();
  codex::FunctionalFrame frame{codex::Vector3::Zero(), codex::Vector3::UnitX()};
  const codex::Pose T = codex::anchor_init(start, frame, codex::Vector3(0, 1, 0));
  // Aiming +x at +y is a quarter turn about z.
  EXPECT_NEAR(codex::rotation_angle(T.linear()), M_PI / 2, 1e-12);
  EXPECT_NEAR(codex::so3_log(codex::Matrix3(T.linear())).normalized().z(), 1.0, 1e-12);
}

TEST(AnchorInit, BadInputIsRejectedByName) {
  const codex::Pose start = codex::Pose::Identity();
  codex::FunctionalFrame frame;
  const auto expect = [](auto f, const std::string& name) {
    try {
      f();
      FAIL() << "accepted bad " << name;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expect([&] { codex::anchor_init(start, frame, codex::Vector3(std::nan(""), 0, 0)); },
         "p_tgt_world");
  expect([&] { codex::anchor_init(start, frame, frame.p_fnc_object); }, "p_tgt_world");
  codex::FunctionalFrame bad = frame;
  bad.d_fnc_object = codex::Vector3(0, 0, 0);
  expect([&] { codex::anchor_init(start, bad, codex::Vector3(1, 0, 0)); }, "d_fnc_object");
  codex::AnchorOptions o;
  o.standoff_m = 0.0;
  expect([&] { codex::anchor_init(start, frame, codex::Vector3(1, 0, 0), o); }, "standoff_m");
  codex::Pose nan_start = start;
  nan_start.translation().x() = std::nan("");
  expect([&] { codex::anchor_init(nan_start, frame, codex::Vector3(1, 0, 0)); },
         "T_world_object_start");
}

}  // namespace
