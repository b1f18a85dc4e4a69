// The synthesizer's instantiations that codex's own programs use, compiled once (the explicit-
// instantiation pattern of Pinocchio). The synthesizer is a template over the object's field, the
// hand and the field candidates are checked on; a translation unit that runs it instantiates its
// solver, problem and metric for those types, which costs a program about a minute of compilation
// per hand and object kind. The target codex::synthesis_instances (src/synthesis/, built in
// codex's build tree only when something links it) compiles the types below once and gives its
// users CODEX_SYNTHESIS_INSTANCES=1, under which this header declares them `extern template`: every
// translation unit that includes it (synthesis_json.hpp and task_grasps.hpp do) then calls the
// compiled members instead of instantiating them again. Without the target nothing changes: the
// library stays header-only and any other type instantiates as usual.
//
// The types: each object kind that codex-synthesize and the Python package take (the four
// primitives, a mesh's grid and its exact field, and a composite tool) with candidates checked on a
// MeshSdf, for both hands; and the pipeline's Composite with the LEAP hand (task_grasps.hpp).
#pragma once

#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/signed_distance.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/synthesis/synthesizer.hpp>

// X(Object, Hand, Exact) for each instantiation, in three lists (one source file each, so that the
// two cores compile them side by side).
#define CODEX_SYNTHESIZER_INSTANCES_LEAP_PRIMITIVES(X) \
  X(Sphere, LeapHand, MeshSdf)                         \
  X(Box, LeapHand, MeshSdf)                            \
  X(Cylinder, LeapHand, MeshSdf)                       \
  X(Capsule, LeapHand, MeshSdf)                        \
  X(Composite, LeapHand, MeshSdf)
#define CODEX_SYNTHESIZER_INSTANCES_LEAP_FIELDS(X) \
  X(GridSdf, LeapHand, MeshSdf)                    \
  X(MeshSdf, LeapHand, MeshSdf)                    \
  X(Composite, LeapHand, Composite)
#define CODEX_SYNTHESIZER_INSTANCES_ALLEGRO(X) \
  X(Sphere, AllegroHand, MeshSdf)              \
  X(Box, AllegroHand, MeshSdf)                 \
  X(Cylinder, AllegroHand, MeshSdf)            \
  X(Capsule, AllegroHand, MeshSdf)             \
  X(GridSdf, AllegroHand, MeshSdf)             \
  X(MeshSdf, AllegroHand, MeshSdf)

// The explicit instantiation definitions of one list (src/synthesis/ expands each list once).
#define CODEX_DEFINE_SYNTHESIZER_INSTANCE(Object, Hand, Exact) \
  template class FunctionalGraspSynthesizer<Object, Hand, Exact>;
#define CODEX_DEFINE_SYNTHESIZER_INSTANCES(LIST) \
  namespace codex {                              \
  LIST(CODEX_DEFINE_SYNTHESIZER_INSTANCE)        \
  }

#if defined(CODEX_SYNTHESIS_INSTANCES)
#define CODEX_DECLARE_SYNTHESIZER_INSTANCE(Object, Hand, Exact) \
  extern template class FunctionalGraspSynthesizer<Object, Hand, Exact>;
namespace codex {
CODEX_SYNTHESIZER_INSTANCES_LEAP_PRIMITIVES(CODEX_DECLARE_SYNTHESIZER_INSTANCE)
CODEX_SYNTHESIZER_INSTANCES_LEAP_FIELDS(CODEX_DECLARE_SYNTHESIZER_INSTANCE)
CODEX_SYNTHESIZER_INSTANCES_ALLEGRO(CODEX_DECLARE_SYNTHESIZER_INSTANCE)
}  // namespace codex
#undef CODEX_DECLARE_SYNTHESIZER_INSTANCE
#endif
