// Must NOT compile: a user's simulator lacks object_pose() and is used the way users use one,
// through PrimitiveEnv. The compile-fail test checks that the error names the missing member.
#include <codex/env/primitive_env.hpp>

#include "no_object_pose.hpp"

int main() {
  const codex::LeapHand hand;
  const codex::GraspMoveActuatePrimitive primitive(hand);
  codex::PrimitiveEnv<NoObjectPose> env(primitive, {NoObjectPose{}}, {codex::PrimitiveCandidate{}},
                                        codex::PrimitiveEnvConfig{});
  return env.num_envs();
}
