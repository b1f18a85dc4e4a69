# The codex package under test comes from PYTHONPATH (build/python, set by ctest).
import numpy as np
import pytest


def sphere_grasp(rng, n=4, radius=0.05):
    """n contacts on a sphere, inward normals."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return radius * d, -d


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
