// Everything in codex that needs no optional dependency. Include single modules (codex/grasp/...,
// codex/rl/...) to depend on less. Not here, because each needs a library codex::codex does not
// bring: codex/run/run_files.hpp, codex/run/synthesis_json.hpp and codex/task/task_file.hpp
// (codex::io, nlohmann_json), codex/grasp/ferrari_canny.hpp (codex::qhull),
// codex/geometry/mesh_loading.hpp (codex::assimp), codex/io/mp4_video.hpp (codex::video),
// codex/kinematics/arm_planner.hpp and codex/env/planned_arm_motion.hpp (codex::ompl) and
// codex/distributed/mpi_communicator.hpp (codex::mpi).
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/callbacks.hpp>
#include <codex/cem/anchor.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/geometric_scorer.hpp>
#include <codex/cem/pivot_proposer.hpp>
#include <codex/cem/search.hpp>
#include <codex/cem/spaces.hpp>
#include <codex/distributed/communicator.hpp>
#include <codex/env/backend.hpp>
#include <codex/env/domain_randomisation.hpp>
#include <codex/env/executor.hpp>
#include <codex/env/learning_signal.hpp>
#include <codex/env/primitive_env.hpp>
#include <codex/error.hpp>
#include <codex/eval/evaluation.hpp>
#include <codex/eval/grasp_screening.hpp>
#include <codex/eval/grasp_selection.hpp>
#include <codex/geometry/collision.hpp>
#include <codex/geometry/convex_decomposition.hpp>
#include <codex/geometry/frames.hpp>
#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/mesh_repair.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/geometry/scene_box.hpp>
#include <codex/geometry/se3.hpp>
#include <codex/geometry/segment_distance.hpp>
#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/so3_sampling.hpp>
#include <codex/geometry/triangle_mesh.hpp>
#include <codex/grasp/batch.hpp>
#include <codex/grasp/contact.hpp>
#include <codex/grasp/min_weight.hpp>
#include <codex/grasp/min_weight_lp.hpp>
#include <codex/grasp/wrench_matrix.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/html_report.hpp>
#include <codex/io/utf8.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/arm_motion.hpp>
#include <codex/kinematics/arm_workspace.hpp>
#include <codex/kinematics/fingertip_force.hpp>
#include <codex/kinematics/hand_collision.hpp>
#include <codex/kinematics/hand_model.hpp>
#include <codex/kinematics/kinematic_tree.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/kinematics/panda.hpp>
#include <codex/kinematics/panda_collision.hpp>
#include <codex/optim/dual_active_set_qp.hpp>
#include <codex/optim/sqp.hpp>
#include <codex/parallel.hpp>
#include <codex/primitive/action.hpp>
#include <codex/primitive/primitive.hpp>
#include <codex/primitive/reward.hpp>
#include <codex/primitive/squeeze.hpp>
#include <codex/random_unit.hpp>
#include <codex/rl/adam.hpp>
#include <codex/rl/adaptive_budget.hpp>
#include <codex/rl/envs/contextual_bandit.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/gae.hpp>
#include <codex/rl/gaussian_policy.hpp>
#include <codex/rl/mlp.hpp>
#include <codex/rl/normalizer.hpp>
#include <codex/rl/policy_snapshot.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/rl/training_log.hpp>
#include <codex/rl/vector_env.hpp>
#include <codex/synthesis/functional_grasp_problem.hpp>
#include <codex/synthesis/object_spec.hpp>
#include <codex/synthesis/synthesizer.hpp>
#include <codex/task/functional_task.hpp>
#include <codex/task/goal_search.hpp>
#include <codex/task/object_shape.hpp>
#include <codex/task/scenery_shapes.hpp>
#include <codex/task/task_grasps.hpp>
#include <codex/task/task_squeeze.hpp>
