// Must NOT compile: the backend lacks object_pose(). The compile-fail test checks that the error
// names the missing member.
#include <codex/env/executor.hpp>

#include "no_object_pose.hpp"

static_assert(codex::check_simulator<NoObjectPose>());

int main() { return 0; }
