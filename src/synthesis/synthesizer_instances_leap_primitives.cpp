// Compiled once for the targets that link codex::synthesis_instances: the leap primitives list of
// codex/synthesis/synthesizer_instances.hpp.
#include <codex/synthesis/synthesizer_instances.hpp>

CODEX_DEFINE_SYNTHESIZER_INSTANCES(CODEX_SYNTHESIZER_INSTANCES_LEAP_PRIMITIVES)
