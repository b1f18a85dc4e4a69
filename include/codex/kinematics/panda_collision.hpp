// The Franka Panda's collision geometry as codex models it: one or two capsules per link, of 4.5-6
// cm radius along the link's axes (the Panda's ~12 cm tube diameter), in the link frames of
// PandaArm's tree (modified DH, which are also MuJoCo Menagerie's franka_emika_panda body frames),
// and the flange as a sphere. The simulated arm collides with these capsules
// (examples/mujoco/panda_scene.hpp), and the workspace check (arm_workspace.hpp) keeps them above
// the table on the real arm and in simulation alike. An approximation of the link meshes: contacts
// with the arm are found a few millimetres early or late.
#pragma once

#include <codex/kinematics/hand_model.hpp>
#include <codex/kinematics/panda.hpp>

#include <vector>

namespace codex {

// The capsules of links 1 to 7 (link indices of PandaArm::tree(), which are the DH link numbers);
// the base (link 0) stands on the table and has none.
inline const std::vector<LinkCapsule>& panda_link_capsules() {
  static const std::vector<LinkCapsule> capsules = {
      {1, Vector3(0, 0, -0.20), Vector3(0, 0, -0.03), 0.06},
      {2, Vector3(0, 0, -0.06), Vector3(0, 0, 0.06), 0.06},
      {2, Vector3(0, -0.02, 0), Vector3(0, -0.15, 0), 0.06},
      {3, Vector3(0, 0, -0.17), Vector3(0, 0, -0.03), 0.06},
      {3, Vector3(0, 0, 0), Vector3(0.0825, 0, 0), 0.06},
      {4, Vector3(0, 0, -0.055), Vector3(0, 0, 0.055), 0.06},
      {4, Vector3(-0.02, 0.03, 0), Vector3(-0.0825, 0.13, 0), 0.055},
      {5, Vector3(0, 0, -0.25), Vector3(0, 0, -0.04), 0.05},
      {5, Vector3(0, 0.06, -0.10), Vector3(0, 0.06, -0.02), 0.035},
      {6, Vector3(0, 0, -0.05), Vector3(0, 0, 0.03), 0.05},
      {6, Vector3(0.02, 0, 0), Vector3(0.088, 0, 0), 0.045},
      {7, Vector3(0, 0, 0.0), Vector3(0, 0, 0.075), 0.045},
  };
  return capsules;
}

// The flange (link 8): the 63 mm mounting disc, as a sphere of its radius at the flange frame.
inline LinkCapsule panda_flange_sphere() { return {8, Vector3::Zero(), Vector3::Zero(), 0.0315}; }

}  // namespace codex
