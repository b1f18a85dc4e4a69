// The JSON files codex-demo writes for a task (goal.json, candidates.json, policy.json) and that
// codex-run-policy reads back: poses as position + quaternion (w, x, y, z), read with errors that
// name the file.
#pragma once

#include <codex/geometry/se3.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace codex::mujoco {

inline nlohmann::json pose_json(const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{"position", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

inline Pose pose_from_json(const nlohmann::json& j) {
  const auto& p = j.at("position");
  const auto& q = j.at("quaternion_wxyz");
  const Eigen::Quaterniond quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                q[3].get<double>());
  return make_pose<double>(quat.normalized().toRotationMatrix(),
                           Vector3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()));
}

inline nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path.string() + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + path.string() + "' is not valid JSON: " + e.what());
  }
}

}  // namespace codex::mujoco
