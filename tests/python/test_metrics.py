"""codex.min_weight_metric and codex.ferrari_canny from Python: closed-form cases, the C++ CLI's
numbers, gradients against finite differences, the batch forms and bad input."""
import json
import os
import subprocess

import numpy as np
import pytest

import codex
from conftest import sphere_grasp

TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) / np.sqrt(3)
OCTAHEDRON = np.vstack([np.eye(3), -np.eye(3)])


@pytest.mark.parametrize("directions", [TETRAHEDRON, OCTAHEDRON], ids=["tetrahedron", "octahedron"])
@pytest.mark.parametrize("edges", [3, 4, 8])
def test_symmetric_grasps_reach_the_maximum(directions, edges):
    # Normals through the centre that sum to zero: uniform weights balance every wrench, so
    # l* = 1/m exactly (its upper bound), l_bar = 1, and the grasp is in force closure.
    r = codex.min_weight_metric(0.04 * directions, -directions, mu=0.5, edges=edges)
    m = len(directions) * edges
    assert r.status == "optimal"
    assert r.l_star == pytest.approx(1.0 / m, abs=1e-14)
    assert r.l_bar == pytest.approx(1.0, abs=1e-12)
    assert r.force_closure and r.full_rank


def test_two_antipodal_contacts_are_not_force_closure():
    p = np.array([[0.03, 0, 0], [-0.03, 0, 0]])
    r = codex.min_weight_metric(p, -p / 0.03, edges=8)
    assert not r.full_rank and not r.force_closure


def test_normals_in_one_half_space_are_infeasible():
    p = np.array([[0.0, 0, 0.05], [0.01, 0, 0.05], [0, 0.01, 0.05]])
    n = np.tile([0.0, 0, -1], (3, 1))
    r = codex.min_weight_metric(p, n)
    assert r.status == "infeasible" and r.l_star == -np.inf and not r.force_closure
    assert np.all(r.gradient_positions == 0)


def test_invariant_under_rigid_motion_and_permutation(rng):
    p, n = sphere_grasp(rng, 5)
    # With explicit tangents (the default tangent follows the object frame's x axis, so it does
    # not move with the grasp).
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    t = rng.normal(size=3)
    tang = np.cross(n, [0.3, 0.5, 0.7])
    l1 = codex.min_weight_metric(p, n, tangents=tang).l_star
    moved = codex.min_weight_metric(p @ q.T + t, n @ q.T, tangents=tang @ q.T).l_star
    assert moved == pytest.approx(l1, abs=1e-12)
    perm = rng.permutation(5)
    assert codex.min_weight_metric(p[perm], n[perm], tangents=tang[perm]).l_star == pytest.approx(
        l1, abs=1e-12)


def test_agrees_with_the_cpp_cli_on_random_grasps(rng):
    cli = os.environ.get("CODEX_GRASP_METRICS")
    if not cli:
        pytest.skip("codex-grasp-metrics was not built")
    for _ in range(20):
        p, n = sphere_grasp(rng, int(rng.integers(3, 7)))
        csv = "\n".join(",".join(repr(float(v)) for v in np.hstack([pi, ni])) for pi, ni in zip(p, n))
        out = subprocess.run([cli, "--mu", "0.4", "--edges", "6"], input=csv, text=True,
                             capture_output=True, check=True)
        expected = json.loads(out.stdout)
        r = codex.min_weight_metric(p, n, mu=0.4, edges=6)
        assert r.force_closure == expected["force_closure"]
        if np.isfinite(r.l_star):
            assert r.l_star == pytest.approx(expected["l_star"], rel=1e-9, abs=1e-12)
            assert r.l_bar == pytest.approx(expected["l_bar"], rel=1e-9, abs=1e-12)
        if codex.has_ferrari_canny and expected.get("ferrari_canny") is not None:
            eps = codex.ferrari_canny(p, n, mu=0.4, edges=6)["epsilon"]
            assert eps == pytest.approx(expected["ferrari_canny"], rel=1e-9, abs=1e-12)


def test_gradients_match_finite_differences(rng):
    # l* is piecewise smooth: a probe direction is compared only where the forward and backward
    # differences agree (as the C++ test does).
    h, checked = 1e-6, 0
    for _ in range(60):
        p, n = sphere_grasp(rng, 4)
        tang = np.cross(n, rng.normal(size=3))
        r = codex.min_weight_metric(p, n, tangents=tang)
        if not r.force_closure or r.l_bar > 0.999:
            continue
        assert np.allclose(np.sum(r.gradient_normals * n, axis=1), 0, atol=1e-12)
        scale = max(np.abs(r.gradient_positions).max(), np.abs(r.gradient_normals).max())
        ok = True
        probes = []
        for i in range(4):
            for kind in ("p", "n"):
                for k in range(3):
                    v = np.eye(3)[k]
                    if kind == "n":
                        v = v - v.dot(n[i]) * n[i]

                    def l_at(t):
                        pp, nn = p.copy(), n.copy()
                        if kind == "p":
                            pp[i] += t * v
                        else:
                            nn[i] = (n[i] + t * v) / np.linalg.norm(n[i] + t * v)
                        return codex.min_weight_metric(pp, nn, tangents=tang, gradient=False).l_star

                    lp, lm = l_at(h), l_at(-h)
                    fwd, bwd = (lp - r.l_star) / h, (r.l_star - lm) / h
                    if abs(fwd - bwd) > 1e-3 * max(abs(fwd), abs(bwd), 1e-3):
                        ok = False
                    g = r.gradient_positions[i] if kind == "p" else r.gradient_normals[i]
                    probes.append((g.dot(v), (lp - lm) / (2 * h)))
        if not ok:
            continue
        for analytic, central in probes:
            assert analytic == pytest.approx(central, abs=1e-5 * scale)
        checked += 1
    assert checked >= 10


def test_batch_equals_one_at_a_time_on_any_thread_count(rng):
    grasps = [sphere_grasp(rng, 4) for _ in range(64)]
    P = np.stack([g[0] for g in grasps])
    N = np.stack([g[1] for g in grasps])
    one = codex.min_weight_metric_batch(P, N, threads=1, gradient=True)
    two = codex.min_weight_metric_batch(P, N, threads=2, gradient=True)
    for key in one:
        np.testing.assert_array_equal(one[key], two[key])
    assert one["l_star"].shape == (64,) and one["gradient_normals"].shape == (64, 4, 3)
    for b in (0, 17, 63):
        r = codex.min_weight_metric(P[b], N[b])
        assert one["l_star"][b] == r.l_star and one["force_closure"][b] == r.force_closure
        np.testing.assert_array_equal(one["gradient_positions"][b], r.gradient_positions)


@pytest.mark.skipif(not codex.has_ferrari_canny, reason="built without qhull")
def test_ferrari_canny_signs_and_batch(rng):
    good = codex.ferrari_canny(0.04 * TETRAHEDRON, -TETRAHEDRON)
    assert good["status"] == "ok" and good["epsilon"] > 0 and good["force_closure"]
    p = np.array([[0.0, 0, 0.05], [0.01, 0, 0.05], [0, 0.01, 0.05]])
    bad = codex.ferrari_canny(p, np.tile([0.0, 0, -1], (3, 1)))
    assert bad["epsilon"] <= 0 and not bad["force_closure"]
    grasps = [sphere_grasp(rng, 4) for _ in range(16)]
    P = np.stack([g[0] for g in grasps])
    N = np.stack([g[1] for g in grasps])
    batch = codex.ferrari_canny_batch(P, N, threads=2)
    for b in range(16):
        assert batch["epsilon"][b] == codex.ferrari_canny(P[b], N[b])["epsilon"]
    # Force closure by either metric agrees on clear-cut grasps.
    lstar = codex.min_weight_metric_batch(P, N)
    clear = np.abs(batch["epsilon"]) > 1e-6
    np.testing.assert_array_equal(batch["force_closure"][clear], lstar["force_closure"][clear])


def test_bad_input_is_refused_by_name():
    p = 0.04 * TETRAHEDRON
    n = -TETRAHEDRON
    with pytest.raises(ValueError, match=r"positions must have shape \(n, 3\), got \(4, 2\)"):
        codex.min_weight_metric(p[:, :2], n)
    with pytest.raises(ValueError, match=r"normals has shape \(3, 3\).*must match positions"):
        codex.min_weight_metric(p, n[:3])
    with pytest.raises(ValueError, match="normals must hold real numbers.*complex"):
        codex.min_weight_metric(p, n.astype(complex))
    with pytest.raises(ValueError, match=r"contacts\[1\]\.n_object"):
        bad = n.copy()
        bad[1] *= 2
        codex.min_weight_metric(p, bad)
    with pytest.raises(ValueError, match=r"contacts\[0\]\.p_object"):
        bad = p.copy()
        bad[0, 0] = np.nan
        codex.min_weight_metric(bad, n)
    with pytest.raises(ValueError, match="edges must be >= 3"):
        codex.min_weight_metric(p, n, edges=2)
    with pytest.raises(ValueError, match="mu must be a positive number"):
        codex.min_weight_metric(p, n, mu=-1)
    with pytest.raises(ValueError, match=r"positions must have shape \(b, n, 3\)"):
        codex.min_weight_metric_batch(p, n)
    with pytest.raises(ValueError, match=r"grasp 1: argument 'contacts\[2\]\.n_object'"):
        N = np.stack([n, n])
        N[1, 2] = [1.0, 1.0, 0.0]
        codex.min_weight_metric_batch(np.stack([p, p]), N, threads=2)
    # Lists work like arrays.
    assert codex.min_weight_metric(p.tolist(), n.tolist()).l_bar == pytest.approx(1.0)
