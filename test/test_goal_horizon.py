"""The driver's intermediate goal x_g: one function (mbcbf.plant.intermediate_goal) and one horizon T_g,
config/default.yaml's filter.unblock.horizon, read by the never-block law, the intention features and the markers;
the keys that set it elsewhere before (config/intention.yaml features.goal_horizon, config/ground.yaml
markers.goal_horizon) are refused with where it moved."""
import numpy as np
import pytest
import yaml

from mbcbf import FilterConfig, Obstacle
from mbcbf.config import DEFAULT_FILTER_CONFIG, goal_horizon
from mbcbf.ground.markers import goal_path
from mbcbf.intention.config import DEFAULT_CONFIG, IntentConfig, load_config
from mbcbf.intention.features import features
from mbcbf.obstacles import barrier, pack
from mbcbf.plant import intermediate_goal, unicycle_step
from mbcbf.ros import params


def test_one_horizon_read_from_config_default_yaml():
    T = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).unblock.horizon
    assert goal_horizon() == T == FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).goal_horizon
    assert load_config().features.goal_horizon == T
    assert load_config(horizon=1.7).features.goal_horizon == 1.7
    assert params.filter_goal_horizon(None) == T
    assert params.filter_goal_horizon({"unblock": {"horizon": 2.5}}) == 2.5  # the running filter's params win


def test_the_old_keys_are_refused_with_where_the_horizon_moved(tmp_path):
    with open(DEFAULT_CONFIG) as fh:
        doc = yaml.safe_load(fh)
    assert "goal_horizon" not in doc["features"]
    doc["features"]["goal_horizon"] = 1.0
    old = tmp_path / "intention.yaml"
    old.write_text(yaml.safe_dump(doc))
    with pytest.raises(ValueError, match=r"intention\.yaml: features\.goal_horizon .* removed.*"
                                         r"filter\.unblock\.horizon of config/default\.yaml"):
        load_config(str(old))
    with pytest.raises(ValueError, match="filter.unblock.horizon"):
        IntentConfig.from_dict({"features": {"goal_horizon": 2.0}})
    with open(DEFAULT_FILTER_CONFIG.replace("default.yaml", "ground.yaml")) as fh:
        assert "goal_horizon" not in yaml.safe_load(fh)["markers"]
    with pytest.raises(ValueError, match=r"~goal_horizon of markers .*filter\.unblock\.horizon"):
        params.refuse_goal_horizon({"goal_horizon": 1.0, "rate": 10.0}, "markers")
    params.refuse_goal_horizon({"rate": 10.0}, "markers")


def test_every_reader_uses_the_same_x_g():
    x, u = np.array([0.3, -0.2, 0.4]), np.array([0.8, 0.6])
    T = 1.3
    x_g = intermediate_goal(x, u, T)
    np.testing.assert_array_equal(x_g, unicycle_step(x, u, T))
    np.testing.assert_allclose(goal_path(x, u[0], u[1], T, 7)[-1], x_g, atol=1e-12)  # the markers' path ends there
    cone = Obstacle(2.0, 0.5, vx=-0.2, radius=0.4)
    cfg = load_config(horizon=T).features
    g = features([x[0], x[1], 0.0, x[2]], np.zeros(4), u, [cone], cfg)
    assert g[11] == pytest.approx(min(barrier(x_g, pack([cone]), T), cfg.h_clip))  # h(x_g) of the features
