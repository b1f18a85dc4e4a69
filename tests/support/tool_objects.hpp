// Objects for synthesis tests and benchmarks: analytic shapes, a spray-bottle-like composite tool
// with an actuation point on its trigger, and meshes.
#pragma once

#include <codex/geometry/signed_distance.hpp>

namespace codex::testing {

// A spray-bottle-like tool: body (cylinder r 3.5 cm, 16 cm tall), a head box on top, and a trigger
// box in front of the head. The trigger's front face is the actuation surface.
inline Composite spray_bottle() {
  Composite tool;
  tool.add(Cylinder(0.035, 0.08));
  tool.add(Box(Vector3(0.03, 0.02, 0.02)),
           make_pose<double>(Matrix3::Identity(), Vector3(0.01, 0, 0.10)));
  tool.add(Box(Vector3(0.006, 0.01, 0.02)),
           make_pose<double>(Matrix3::Identity(), Vector3(0.045, 0, 0.065)));
  return tool;
}
inline Eigen::AlignedBox3d spray_bottle_bounds() {
  return {Vector3(-0.035, -0.035, -0.08), Vector3(0.051, 0.035, 0.12)};
}
// The trigger's front face centre and the pressing direction into it.
inline Vector3 spray_bottle_p_act() { return Vector3(0.051, 0, 0.065); }
inline Vector3 spray_bottle_d_act() { return Vector3(-1, 0, 0); }

}  // namespace codex::testing
