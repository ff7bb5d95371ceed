"""mbcbf.geometry and mbcbf.plant.unicycle_step against references written out literally."""
import math
from collections import namedtuple

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from mbcbf.geometry import quaternion_from_yaw, quaternion_norm, rotate_by_quaternion, yaw_from_quaternion
from mbcbf.plant import unicycle_step

Q = namedtuple("Q", "x y z w")


@pytest.mark.parametrize("theta", [-3.1, -1.57, 0.0, 0.4, 1.57, 3.1])
@pytest.mark.parametrize("scale", [1.0, 2.0, 0.3])
def test_yaw_of_a_scaled_yaw_quaternion_is_its_yaw(theta, scale):
    q = Q(*(scale * c for c in quaternion_from_yaw(theta)))
    assert yaw_from_quaternion(q) == pytest.approx(theta, abs=1e-12)
    assert quaternion_norm(q) == pytest.approx(scale)


def test_yaw_and_rotation_match_scipy_for_random_3d_rotations():
    rng = np.random.default_rng(3)
    for _ in range(50):
        r = Rotation.from_euler("ZYX", rng.uniform(-0.3, 0.3, 3) + [rng.uniform(-3, 3), 0, 0])
        x, y, z, w = r.as_quat()
        q = Q(x, y, z, w)
        v = rng.normal(size=3)
        np.testing.assert_allclose(rotate_by_quaternion(q, v), r.apply(v), atol=1e-12)
        assert yaw_from_quaternion(q) == pytest.approx(r.as_euler("ZYX")[0], abs=1e-9)


@pytest.mark.parametrize("bad", [Q(0, 0, 0, 0), Q(0, 0, math.nan, 1), Q(0, 0, math.inf, 1)])
def test_a_quaternion_without_orientation_raises(bad):
    with pytest.raises(ValueError, match="no orientation"):
        yaw_from_quaternion(bad)
    with pytest.raises(ValueError, match="no orientation"):
        rotate_by_quaternion(bad, [1, 0, 0])


@pytest.mark.parametrize("u", [(1.0, 0.0), (0.7, 1.5), (-0.5, -1.2), (0.3, 1e-12), (0.0, 1.0)])
def test_unicycle_step_matches_numerical_integration(u):
    x0 = np.array([0.3, -1.2, 2.0])
    ref = solve_ivp(lambda t, s: [u[0] * math.cos(s[2]), u[0] * math.sin(s[2]), u[1]], (0, 0.8), x0,
                    rtol=1e-11, atol=1e-12).y[:, -1]
    np.testing.assert_allclose(unicycle_step(x0, u, 0.8), ref, atol=1e-8)
