"""codex.synthesize from Python: the same candidates as codex-synthesize for the same request,
contacts on the surface, the three ways to give an object, and bad input."""
import json
import os
import subprocess

import numpy as np
import pytest

import codex

TRIGGER = {"p_act": [0.03, 0, 0.02], "d_act": [-1, 0, 0], "fingers": ["index"]}


def box_mesh(h):
    """A closed box of half extents h: 8 vertices, 12 counter-clockwise triangles."""
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * h
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def box_distance(p, h):
    q = np.abs(p) - h
    return np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0)


@pytest.fixture(scope="module")
def trigger_result():
    return codex.synthesize("box:0.03,0.04,0.06", count=2, seed=5, threads=2, actuation=TRIGGER)


def test_candidates_press_the_trigger_and_touch_the_surface(trigger_result):
    r = trigger_result
    assert r["hand"] == "leap" and r["reason"] == ""
    assert len(r["candidates"]) == 2
    h = np.array([0.03, 0.04, 0.06])
    for c in r["candidates"]:
        assert c["actuation_finger"] == "index"
        assert len(c["q_motor_order"]) == 16 and len(c["contacts"]) == 4
        for contact in c["contacts"]:
            assert abs(box_distance(np.array(contact["p"]), h)) < 1e-3
        T = codex.pose_matrix(c["T_object_palm"])
        assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9)
    assert r["candidates"][0]["l_bar"] >= r["candidates"][1]["l_bar"]


def test_same_request_same_candidates_as_the_cli(trigger_result, tmp_path):
    cli = os.environ.get("CODEX_SYNTHESIZE")
    if not cli:
        pytest.skip("codex-synthesize was not built")
    out = tmp_path / "c.json"
    subprocess.run([cli, "--object", "box:0.03,0.04,0.06", "--p-act", "0.03,0,0.02", "--d-act",
                    "-1,0,0", "--count", "2", "--seed", "5", "--threads", "2", "--out", str(out)],
                   check=True, capture_output=True)
    expected = json.loads(out.read_text())
    assert expected.keys() == trigger_result.keys()
    assert len(expected["candidates"]) == len(trigger_result["candidates"])
    for a, b in zip(expected["candidates"], trigger_result["candidates"]):
        assert a.keys() == b.keys()
        assert a["attempt"] == b["attempt"]
        np.testing.assert_allclose(a["q_motor_order"], b["q_motor_order"], atol=1e-12)
        np.testing.assert_allclose(a["T_object_palm"]["position"], b["T_object_palm"]["position"],
                                   atol=1e-12)
        assert a["l_bar"] == pytest.approx(b["l_bar"], abs=1e-12)


def test_the_codex_solver_gives_the_cli_candidates_and_says_so(trigger_result, tmp_path):
    r = codex.synthesize("box:0.03,0.04,0.06", count=2, seed=5, threads=2, actuation=TRIGGER,
                         solver="codex")
    assert trigger_result["synthesis"]["solver"] == "nlopt_slsqp"
    assert r["synthesis"] == {"solver": "codex_sqp", "step_regularisation": True,
                              "l_star_smoothing": 3e-3}
    assert len(r["candidates"]) == 2 and r["reason"] == ""
    h = np.array([0.03, 0.04, 0.06])
    for c in r["candidates"]:
        assert c["actuation_finger"] == "index" and c["l_bar"] > 0
        for contact in c["contacts"]:
            assert abs(box_distance(np.array(contact["p"]), h)) < 1e-3
    cli = os.environ.get("CODEX_SYNTHESIZE")
    if not cli:
        pytest.skip("codex-synthesize was not built")
    out = tmp_path / "c.json"
    subprocess.run([cli, "--object", "box:0.03,0.04,0.06", "--p-act", "0.03,0,0.02", "--d-act",
                    "-1,0,0", "--count", "2", "--seed", "5", "--threads", "2",
                    "--synthesis-solver", "codex", "--out", str(out)],
                   check=True, capture_output=True)
    expected = json.loads(out.read_text())
    assert expected["synthesis"] == r["synthesis"]
    for a, b in zip(expected["candidates"], r["candidates"], strict=True):
        assert a["attempt"] == b["attempt"]
        np.testing.assert_allclose(a["q_motor_order"], b["q_motor_order"], atol=1e-12)


def test_a_mesh_from_arrays_and_from_a_file_give_candidates(tmp_path):
    h = np.array([0.03, 0.03, 0.05])
    v, f = box_mesh(h)
    from_arrays = codex.synthesize((v, f), count=1, seed=3, threads=2)
    assert from_arrays["candidates"], from_arrays["reason"]
    assert from_arrays["object"].startswith("arrays:8 vertices,12 faces")
    obj = tmp_path / "box.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v / 0.01) +
                   "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    from_file = codex.synthesize(obj, count=1, seed=3, threads=2, scale=0.01)  # a pathlib.Path
    assert from_file["candidates"]
    for contact in from_file["candidates"][0]["contacts"]:
        assert abs(box_distance(np.array(contact["p"]), h)) < 1e-3
    # The same object gives the same candidate, however it was given.
    np.testing.assert_allclose(from_file["candidates"][0]["q_motor_order"],
                               from_arrays["candidates"][0]["q_motor_order"], atol=1e-9)


def test_the_allegro_hand():
    r = codex.synthesize("sphere:0.04", count=1, seed=2, threads=2, hand="allegro")
    assert r["hand"] == "allegro" and len(r["candidates"][0]["q_motor_order"]) == 16


def test_bad_requests_are_refused_by_name():
    with pytest.raises(ValueError, match="unknown object kind 'cone'"):
        codex.synthesize("cone:1")
    with pytest.raises(ValueError, match="box needs 3 sizes, got 2"):
        codex.synthesize("box:0.1,0.2")
    with pytest.raises(ValueError, match="Sphere radius"):
        codex.synthesize("sphere:-1")
    with pytest.raises(ValueError, match="hand must be one of leap, allegro"):
        codex.synthesize("sphere:0.04", hand="shadow")
    with pytest.raises(ValueError, match="unknown finger 'pinky'"):
        codex.synthesize("sphere:0.04", actuation={**TRIGGER, "fingers": ["pinky"]})
    with pytest.raises(ValueError, match="actuation: unknown key 'p'"):
        codex.synthesize("sphere:0.04", actuation={"p": [0, 0, 0]})
    with pytest.raises(ValueError, match=r"actuation\['d_act'\] must have shape \(3,\)"):
        codex.synthesize("sphere:0.04", actuation={"p_act": [0.04, 0, 0], "d_act": [1, 0]})
    with pytest.raises(ValueError, match=r"faces\[0\] refers to vertex 9 of 8"):
        v, f = box_mesh(np.array([0.03, 0.03, 0.05]))
        f = f.copy()
        f[0, 0] = 9
        codex.synthesize((v, f))
    with pytest.raises(ValueError, match="count must be >= 1"):
        codex.synthesize("sphere:0.04", count=0)
    with pytest.raises(ValueError, match="synthesis solver 'ipopt' is not one of nlopt"):
        codex.synthesize("sphere:0.04", solver="ipopt")
    with pytest.raises(ValueError, match="scale applies to meshes only"):
        codex.synthesize("sphere:0.04", scale=2.0)
    # p_act off the surface: no candidates, and the reason says why.
    r = codex.synthesize("sphere:0.04", actuation={"p_act": [1, 0, 0], "d_act": [-1, 0, 0]})
    assert r["candidates"] == [] and "p_act" in r["reason"]


def open_cup(radius, height, segments, rings):
    """The side of a cylinder and its bottom disc, no lid: an open mesh."""
    phi = 2 * np.pi * np.arange(segments) / segments
    side = [[radius * np.cos(a), radius * np.sin(a), height * i / rings]
            for i in range(rings + 1) for a in phi]
    v = np.array(side + [[0.0, 0.0, 0.0]])
    idx = lambda i, j: i * segments + j % segments
    f = []
    for i in range(rings):
        for j in range(segments):
            f += [[idx(i, j), idx(i, j + 1), idx(i + 1, j + 1)], [idx(i, j), idx(i + 1, j + 1), idx(i + 1, j)]]
    centre = len(side)
    f += [[centre, idx(0, j + 1), idx(0, j)] for j in range(segments)]
    return v, np.array(f)


def test_an_open_mesh_gets_the_winding_number_sign_and_contacts_on_its_surface():
    radius, height = 0.03, 0.08
    v, f = open_cup(radius, height, 48, 8)
    r = codex.synthesize((v, f), count=2, seed=3, threads=2)
    model = r["object_model"]
    assert model["sign"] == "winding number" and not model["repair"]["closed"]
    assert model["repair"]["boundary_edges"] == 48  # the rim
    assert len(r["candidates"]) == 2, r["reason"]
    for c in r["candidates"]:
        for contact in c["contacts"]:
            p = np.array(contact["p"])
            rho = np.hypot(p[0], p[1])
            wall = np.hypot(rho - radius, max(0.0, p[2] - height, -p[2]))
            bottom = np.hypot(max(0.0, rho - radius), p[2])
            assert min(wall, bottom) <= 0.5e-3 + 1e-4, p  # contact tolerance + the facets' chord
