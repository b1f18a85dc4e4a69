// Compiled once for the targets that link codex::synthesis_instances: the leap fields list of
// codex/synthesis/synthesizer_instances.hpp.
#include <codex/synthesis/synthesizer_instances.hpp>

CODEX_DEFINE_SYNTHESIZER_INSTANCES(CODEX_SYNTHESIZER_INSTANCES_LEAP_FIELDS)
