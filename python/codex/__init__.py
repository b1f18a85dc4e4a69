"""codex from Python: the min-weight force-closure metric l* (with exact gradients) and the
Ferrari-Canny epsilon on NumPy arrays, functional grasp synthesis, the CoDex goal-pose search with a
Python scorer, and (codex.mujoco) the grasp-move-actuate primitive of a MuJoCo task as a
Gymnasium-style environment. The C++ library's documentation applies; errors in arguments raise
ValueError with codex's message.
"""

from ._core import (  # noqa: F401
    MinWeightResult,
    SearchSpace,
    EuclideanSpace,
    Se3Space,
    cross_entropy_search,
    has_ferrari_canny,
    has_mujoco,
    min_weight_metric,
    min_weight_metric_batch,
    synthesize,
)

if has_ferrari_canny:
    from ._core import ferrari_canny, ferrari_canny_batch  # noqa: F401

__version__ = "@PROJECT_VERSION@"


def pose_matrix(pose):
    """A 4x4 array from a pose as codex's JSON files write it ({'position', 'quaternion_wxyz'})."""
    import numpy as np

    w, x, y, z = (float(v) for v in pose["quaternion_wxyz"])
    n = (w * w + x * x + y * y + z * z) ** 0.5
    if not n > 0:
        raise ValueError("pose: quaternion_wxyz must not be zero")
    w, x, y, z = w / n, x / n, y / n, z / n
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    T[:3, 3] = [float(v) for v in pose["position"]]
    return T
