// Compiled once for the targets that link codex::synthesis_instances: the leap fields list of
// codex/synthesis/synthesizer_instances.hpp.
#include <codex/synthesis/synthesizer_instances.hpp>

#if defined(CODEX_SYNTHESIS_INSTANCES)
#error \
    "codex::synthesis_instances defines the instantiations; it must not see their extern declarations"
#endif

#define CODEX_DEFINE_SYNTHESIZER_INSTANCE(Object, Hand, Exact) \
  template class FunctionalGraspSynthesizer<Object, Hand, Exact>;
namespace codex {
CODEX_SYNTHESIZER_INSTANCES_LEAP_FIELDS(CODEX_DEFINE_SYNTHESIZER_INSTANCE)
}  // namespace codex
