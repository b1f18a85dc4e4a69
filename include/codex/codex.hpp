// Everything in codex. Include single modules (codex/grasp/..., codex/rl/...) to depend on less.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/frames.hpp>
#include <codex/geometry/se3.hpp>
#include <codex/geometry/so3_sampling.hpp>
#include <codex/grasp/batch.hpp>
#include <codex/grasp/min_weight.hpp>
#include <codex/parallel.hpp>
#include <codex/cem/anchor.hpp>
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/geometric_scorer.hpp>
#include <codex/cem/pivot_proposer.hpp>
#include <codex/cem/search.hpp>
#include <codex/cem/spaces.hpp>
#include <codex/rl/adam.hpp>
#include <codex/rl/envs/contextual_bandit.hpp>
#include <codex/rl/envs/pendulum.hpp>
#include <codex/rl/gae.hpp>
#include <codex/rl/gaussian_policy.hpp>
#include <codex/rl/mlp.hpp>
#include <codex/rl/normalizer.hpp>
#include <codex/rl/ppo.hpp>
#include <codex/rl/vector_env.hpp>
#include <codex/kinematics/kinematic_tree.hpp>
#include <codex/kinematics/leap_hand.hpp>
#include <codex/kinematics/panda.hpp>
