"""The IMU-to-base transform before the unicycle pose (issue 11, item 11), against scipy's rotations."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mbcbf.geometry import Quaternion, quaternion_multiply
from mbcbf.ros.frames import BaseInImu


def q_of(rot: Rotation) -> Quaternion:
    return Quaternion(*rot.as_quat())  # scipy's order is (x, y, z, w)


def test_identity_is_the_childs_pose():
    p, q = SimpleNamespace(x=1.0, y=2.0, z=0.3), Quaternion(0.0, 0.0, math.sin(0.35), math.cos(0.35))
    np.testing.assert_allclose(BaseInImu().state(p, q), [1.0, 2.0, 0.7])


def test_base_pose_from_an_offset_and_tilted_imu(rng):
    for _ in range(50):
        base_xy, base_yaw = rng.uniform(-5, 5, size=2), rng.uniform(-math.pi, math.pi)
        imu_t = rng.uniform(-0.5, 0.5, size=3)  # the IMU in the base frame
        imu_r = Rotation.from_euler("zyx", [rng.uniform(-math.pi, math.pi), rng.uniform(-0.4, 0.4),
                                            rng.choice([0.0, math.pi]) + rng.uniform(-0.2, 0.2)])
        world_base = Rotation.from_euler("z", base_yaw)
        imu_p = np.append(base_xy, 0.1) + world_base.apply(imu_t)  # T_world_imu = T_world_base T_base_imu
        imu_q = world_base * imu_r
        inv = imu_r.inv()
        base = BaseInImu(xyz=list(-inv.apply(imu_t)), quaternion=list(inv.as_quat()))  # T_imu_base
        state = base.state(SimpleNamespace(x=imu_p[0], y=imu_p[1], z=imu_p[2]), q_of(imu_q))
        np.testing.assert_allclose(state[:2], base_xy, atol=1e-9)
        assert math.remainder(state[2] - base_yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_quaternion_multiply_matches_scipy(rng):
    for _ in range(20):
        a, b = Rotation.random(random_state=int(rng.integers(1 << 30))), Rotation.random(
            random_state=int(rng.integers(1 << 30)))
        got = Rotation.from_quat(list(quaternion_multiply(q_of(a), q_of(b))))
        assert (got.inv() * (a * b)).magnitude() == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("bad", [{"xyz": [0.0, 0.0]}, {"quaternion": [0, 0, 0, 0]}, {"quaternion": [0, 0, 1, 1]},
                                 {"xyz": [math.nan, 0, 0]}, {"xzy": [0, 0, 0]}])
def test_bad_base_in_imu_fails_naming_the_key(bad):
    with pytest.raises(ValueError, match=next(iter(bad)) if "xzy" not in bad else "unknown"):
        BaseInImu.from_dict(bad)
