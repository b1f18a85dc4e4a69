// A simulator that lacks object_pose(), for the compile-fail tests.
#pragma once

#include <codex/env/backend.hpp>

struct NoObjectPose {
  void command(const codex::Pose&, const Eigen::VectorXd&) {}
  void advance(double) {}
  codex::Pose palm_pose() const { return codex::Pose::Identity(); }
  Eigen::VectorXd joint_positions() const { return Eigen::VectorXd::Zero(16); }
  double mechanism_displacement() const { return 0; }
  codex::Vector3 fingertip_force(codex::LeapFinger) const { return codex::Vector3::Zero(); }
  void reset(const codex::Pose&, std::uint64_t) {}
};
