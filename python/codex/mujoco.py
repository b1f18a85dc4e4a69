"""The grasp-move-actuate primitive of a MuJoCo task as a Gymnasium-style environment.

    env = codex.mujoco.PrimitiveEnv("spray_plant")           # a task name or a task file's path
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(action)   # action: (38,) for the LEAP hand

Every episode is one action: the primitive's parameters (joint offsets, pre-grasp percentages and
a palm offset, each squashed by tanh inside, so any real vector is valid) executed as approach,
grasp, close, move and actuate. step() therefore always returns terminated=True; the next
episode (a grasp candidate and a randomised start pose from the environment's own generator) is
drawn at once, and reset() without a seed returns its observation. info holds the episode's
outcome (success, dropped, correct_movement, correct_actuation, the reward terms, the mechanism's
displacement and the pressing force).

The goal pose is searched with codex's geometric scorer and the grasp candidates synthesised for
the task unless given (goal: a 4x4 array or a goal.json; candidates: a candidates.json from
codex-demo or codex-synthesize). Synthesised candidates are made for both force-closure options
and screened as codex-demo screens them: the num_candidates that do best as the Analytical
baseline executes them, from four screening starts each, are kept (synthesised again with fresh
restarts, up to four rounds, while none holds the tool). With num_envs > 1 the environments step
in parallel on `threads` cores, observations and actions gain a leading num_envs axis, and the
autoreset is Gymnasium's same-step one: step() returns the next episodes' observations and
info["final_observation"] the finished ones'.

synthesis_solver picks the local solver of that synthesis, as codex-demo's --synthesis-solver
does: "nlopt" (NLopt's SLSQP, the default) or "codex" (codex's SQP in its fast setting,
codex::use_fast_codex_sqp: about 4x less time per feasible candidate in the synthesis benchmark,
candidate quality per object no worse than NLopt's under its rule; benchmarks/README.md).
It does not apply to candidates read from a file.
"""

import numpy as np

from . import _core

if not _core.has_mujoco:
    raise ImportError("codex was built without the MuJoCo adapter (needs libmujoco-dev)")

tasks_dir = _core.mujoco_tasks_dir


class Box:
    """A box space in the manner of gymnasium.spaces.Box: shape, low, high, dtype."""

    def __init__(self, low, high, shape, dtype=np.float64):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self, rng=None):
        rng = rng if rng is not None else np.random.default_rng()
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return rng.uniform(low, high).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _box(shape):
    try:  # a real gymnasium space when gymnasium is installed
        import gymnasium

        return gymnasium.spaces.Box(-np.inf, np.inf, shape, np.float64)
    except ImportError:
        return Box(-np.inf, np.inf, shape)


class PrimitiveEnv:
    """PrimitiveEnv(task, goal=None, candidates=None, num_envs=1, num_candidates=2, seed=1,
    threads=0, synthesis_solver="nlopt"): see the module's documentation."""

    metadata = {"render_modes": []}

    def __init__(self, task, goal=None, candidates=None, num_envs=1, num_candidates=2, seed=1,
                 threads=0, synthesis_solver="nlopt"):
        self._env = _core.PrimitiveEnvCore(str(task), goal, None if candidates is None
                                           else str(candidates), num_envs, num_candidates, seed,
                                           threads, str(synthesis_solver))
        n, o, a = self._env.num_envs, self._env.observation_size, self._env.action_size
        self.num_envs = n
        self.observation_space = _box((o,) if n == 1 else (n, o))
        self.action_space = _box((a,) if n == 1 else (n, a))
        self.single_observation_space = _box((o,))
        self.single_action_space = _box((a,))

    def reset(self, seed=None, options=None):
        return self._env.reset(seed)

    def step(self, action):
        return self._env.step(action)

    def close(self):
        pass

    @property
    def task_name(self):
        return self._env.task_name

    @property
    def goal(self):
        """The object's goal pose T* (4x4) the episodes are judged against."""
        return self._env.goal

    @property
    def candidates(self):
        """The grasp candidates episodes draw from (T_object_palm, q_motor_order, finger)."""
        return self._env.candidates
