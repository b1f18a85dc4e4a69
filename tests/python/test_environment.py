"""codex.mujoco.PrimitiveEnv: the Gymnasium-style contract of the primitive environment."""
import json

import numpy as np
import pytest

import codex

if not codex.has_mujoco:
    pytest.skip("built without the MuJoCo adapter", allow_module_level=True)

import codex.mujoco  # noqa: E402


@pytest.fixture(scope="module")
def env():
    return codex.mujoco.PrimitiveEnv("spray_plant", num_candidates=2, seed=1, threads=2)


def test_spaces_and_reset(env):
    assert env.action_space.shape == (38,)  # 2 x 16 joints + 6 for the LEAP hand
    # the candidate (9 + 16 + 4) and the object's start pose in the robot's base frame (9)
    assert env.observation_space.shape == (9 + 16 + 4 + 9,)
    obs, info = env.reset(seed=4)
    assert obs.shape == env.observation_space.shape and np.all(np.isfinite(obs))
    assert isinstance(info, dict)
    assert env.goal.shape == (4, 4) and len(env.candidates) == 2


def test_step_runs_one_whole_episode(env):
    obs, _ = env.reset(seed=4)
    obs2, reward, terminated, truncated, info = env.step(np.zeros(38))
    assert terminated is True and truncated is False
    assert np.isfinite(reward)
    np.testing.assert_array_equal(obs2, obs)  # the finished episode's observation
    for key in ("success", "dropped", "correct_movement", "correct_actuation", "stability",
                "mechanism_displacement", "force_along_d_act_n"):
        assert key in info
    assert isinstance(info["success"], bool)


def test_a_seed_reproduces_episodes(env):
    first = [env.reset(seed=11)[0]] + list(env.step(np.zeros(38))[1:2])
    again = [env.reset(seed=11)[0]] + list(env.step(np.zeros(38))[1:2])
    np.testing.assert_array_equal(first[0], again[0])
    assert first[1] == again[1]
    # reset() without a seed continues with the episode the last step drew.
    nxt, _ = env.reset()
    assert nxt.shape == (38,)


def test_bad_actions_are_refused(env):
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"action must have shape \(38,\), got \(37,\)"):
        env.step(np.zeros(37))
    with pytest.raises(ValueError, match="action"):
        env.step(np.full(38, np.nan))


def test_step_before_reset_and_bad_tasks():
    with pytest.raises(ValueError, match="no task 'no_such_task'"):
        codex.mujoco.PrimitiveEnv("no_such_task")


def test_run_files_of_another_task_are_refused(tmp_path):
    # A goal.json that records the task it was made for: another task's is refused by name.
    goal = tmp_path / "goal.json"
    goal.write_text(json.dumps({
        "T_world_object_goal": {"position": [0.0, 0.0, 0.2], "quaternion_wxyz": [1, 0, 0, 0]},
        "task": {"name": "glue_wood", "fingerprint": "0123456789abcdef"}}))
    with pytest.raises(ValueError, match="made for another task than 'spray_plant'"):
        codex.mujoco.PrimitiveEnv("spray_plant", goal=goal)


def test_vector_environments(env, tmp_path):
    # Reuse the first environment's goal so that only the candidates are synthesised again.
    venv = codex.mujoco.PrimitiveEnv("spray_plant", goal=env.goal, num_envs=2, num_candidates=1,
                                     seed=1, threads=2)
    with pytest.raises(ValueError, match=r"reset\(\) before"):
        venv.step(np.zeros((2, 38)))
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (2, 38)
    obs2, rewards, terminated, truncated, info = venv.step(np.zeros((2, 38)))
    assert obs2.shape == (2, 38) and rewards.shape == (2,)
    assert terminated.all() and not truncated.any()
    assert info["final_observation"].shape == (2, 38) and info["success"].shape == (2,)
    with pytest.raises(ValueError, match=r"\(num_envs, 38\)"):
        venv.step(np.zeros(38))


def test_the_synthesis_solver_is_chosen_by_name(env):
    with pytest.raises(ValueError, match="synthesis_solver: .*synthesis solver 'ipopt' is not "
                                         "one of nlopt"):
        codex.mujoco.PrimitiveEnv("spray_plant", goal=env.goal, synthesis_solver="ipopt")
    # The same goal, seed and screening with codex's fast setting: its own candidates (the option
    # reaches the synthesis), and a working environment.
    fast = codex.mujoco.PrimitiveEnv("spray_plant", goal=env.goal, num_candidates=2, seed=1,
                                     threads=2, synthesis_solver="codex")
    assert len(fast.candidates) == 2
    assert not any(np.array_equal(a["T_object_palm"], b["T_object_palm"])
                   for a in fast.candidates for b in env.candidates)
    obs, _ = fast.reset(seed=4)
    assert obs.shape == env.observation_space.shape
    assert np.isfinite(fast.step(np.zeros(38))[1])
