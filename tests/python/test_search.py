"""codex.cross_entropy_search with Python scorers on R^n and SE(3): it finds the optimum of
closed-form objectives, a seed reproduces a search, failed scores are recorded and never chosen."""
import numpy as np
import pytest

import codex


def test_finds_the_maximum_of_a_quadratic_on_rn():
    target = np.array([0.3, -0.2, 0.5])
    space = codex.EuclideanSpace(np.zeros(3), np.full(3, 0.5), elite_fraction=0.2)
    r = codex.cross_entropy_search(space, lambda x: -float(np.sum((x - target) ** 2)), rounds=10,
                                   per_round=40, seed=3)
    assert r["found_valid"] and r["rounds_completed"] == 10
    assert len(r["history"]) == 1 + 10 * 40
    np.testing.assert_allclose(r["best"], target, atol=0.05)
    assert r["history"][0]["round"] == 0  # the anchor (the mean) is scored first
    np.testing.assert_array_equal(r["history"][0]["candidate"], np.zeros(3))


def test_finds_a_pose_on_se3_with_4x4_candidates():
    goal = np.eye(4)
    c, s = np.cos(0.4), np.sin(0.4)
    goal[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    goal[:3, 3] = [0.05, -0.03, 0.1]

    def score(T):
        assert T.shape == (4, 4)
        R = goal[:3, :3].T @ T[:3, :3]
        angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
        return -np.linalg.norm(T[:3, 3] - goal[:3, 3]) - 0.05 * angle

    anchor = np.eye(4)
    space = codex.Se3Space(anchor, [0.05, 0.05, 0.05, 0.3, 0.3, 0.3], elite_fraction=0.2)
    r = codex.cross_entropy_search(space, score, rounds=12, per_round=40, seed=1)
    assert r["best_score"] > score(anchor) + 0.05
    assert np.linalg.norm(r["best"][:3, 3] - goal[:3, 3]) < 0.02
    R = r["best"][:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)


def test_a_seed_reproduces_the_search_and_batch_scoring_is_the_same():
    space = codex.EuclideanSpace([1.0, 2.0], [0.3, 0.3])
    f = lambda x: -float(x @ x)  # noqa: E731
    a = codex.cross_entropy_search(space, f, rounds=3, per_round=8, seed=9)
    b = codex.cross_entropy_search(space, f, rounds=3, per_round=8, seed=9)
    c = codex.cross_entropy_search(space, lambda xs: [f(x) for x in xs], rounds=3, per_round=8,
                                   seed=9, batch=True)
    d = codex.cross_entropy_search(space, f, rounds=3, per_round=8, seed=10)
    for x, y, z in zip(a["history"], b["history"], c["history"]):
        np.testing.assert_array_equal(x["candidate"], y["candidate"])
        np.testing.assert_array_equal(x["candidate"], z["candidate"])
    assert not np.array_equal(a["history"][5]["candidate"], d["history"][5]["candidate"])


def test_failed_scores_are_recorded_and_never_chosen():
    def score(x):
        if x[0] > 0:
            return None
        if x[1] > 0.5:
            raise RuntimeError("the renderer crashed")
        return float("nan") if x[1] < -0.5 else 10.0 - abs(x[0])

    space = codex.EuclideanSpace([0.0, 0.0], [1.0, 1.0])
    r = codex.cross_entropy_search(space, score, rounds=4, per_round=20, seed=2)
    failures = {h["failure"].split(":")[0] for h in r["history"] if h["failure"]}
    assert "the scorer returned None" in failures
    assert any("the renderer crashed" in h["failure"] for h in r["history"])
    assert any(h["failure"].startswith("the scorer returned nan") for h in r["history"])
    assert r["best"][0] <= 0 and -0.5 <= r["best"][1] <= 0.5


def test_bad_spaces_and_scorers_are_refused_by_name():
    with pytest.raises(ValueError, match=r"std must have shape \(6,\) or \(6, 6\)"):
        codex.Se3Space(np.eye(4), [0.1, 0.1])
    with pytest.raises(ValueError, match=r"mean must have shape \(4, 4\)"):
        codex.Se3Space(np.eye(3), np.ones(6))
    not_rigid = np.eye(4)
    not_rigid[0, 0] = 2
    with pytest.raises(ValueError, match="mean"):
        codex.Se3Space(not_rigid, np.ones(6))
    with pytest.raises(ValueError, match="elite_fraction"):
        codex.EuclideanSpace([0.0], [1.0], elite_fraction=2.0)
    with pytest.raises(ValueError, match="give both lower and upper"):
        codex.EuclideanSpace([0.0], [1.0], lower=[-1.0])
    with pytest.raises(ValueError, match="scorer must be callable"):
        codex.cross_entropy_search(codex.EuclideanSpace([0.0], [1.0]), 3)
    with pytest.raises(ValueError, match="rounds"):
        codex.cross_entropy_search(codex.EuclideanSpace([0.0], [1.0]), lambda x: 0.0, rounds=0)


def test_keyboard_interrupt_stops_the_search():
    calls = []

    def score(x):
        calls.append(1)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return 0.0

    with pytest.raises(KeyboardInterrupt):
        codex.cross_entropy_search(codex.EuclideanSpace([0.0], [1.0]), score, rounds=50,
                                   per_round=10)
    assert len(calls) < 20
