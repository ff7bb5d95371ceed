"""A node-keyed overlay over the filter's YAML (mbcbf.config.deep_merge, overlay_section, FilterConfig.from_yaml's
``overlay``): what `mbcbf eval --overlay config/scene_building.yaml` and sensed_eval run with."""
import pytest

from mbcbf import FilterConfig
from mbcbf.config import deep_merge, load_yaml, overlay_section, repo_path, yaml_section

DEFAULT = repo_path("config", "default.yaml")
SCENE = repo_path("config", "scene_building.yaml")


def test_deep_merge_sets_leaves_as_rosparam_load_does():
    base = {"a": {"b": 1, "c": {"d": 2, "e": 3}}, "f": [1, 2], "g": 4}
    out = deep_merge(base, {"a": {"c": {"e": 30}, "x": 5}, "f": [9], "g": {"h": 1}})
    assert out == {"a": {"b": 1, "c": {"d": 2, "e": 30}, "x": 5}, "f": [9], "g": {"h": 1}}
    assert base == {"a": {"b": 1, "c": {"d": 2, "e": 3}}, "f": [1, 2], "g": 4}  # not changed in place


def test_the_building_overlay_merges_key_by_key():
    """Every key of the scene's filter section is taken, every other key is default.yaml's, nested sections too."""
    scene = load_yaml(SCENE)["safety_filter"]["filter"]
    base = yaml_section(DEFAULT, "filter")
    merged = FilterConfig.from_yaml(DEFAULT, overlay=SCENE)
    assert merged == FilterConfig.from_dict(deep_merge(base, scene)) != FilterConfig.from_yaml(DEFAULT)
    assert list(merged.backups) == scene["backups"] and merged.terminal == scene["terminal"]
    assert merged.unblock.switch_turns is True and merged.unblock.backoff.speed == scene["unblock"]["backoff"]["speed"]
    assert merged.unblock.backoff.after == base["unblock"]["backoff"]["after"]
    assert merged.horizon == base["horizon"] and merged.alpha == base["alpha"]


def test_overlay_section_of_a_missing_or_bad_path(tmp_path):
    p = tmp_path / "o.yaml"
    p.write_text("safety_filter:\n  other: 1\nstatic_obstacles: [1, 2]\n")
    assert overlay_section(str(p), "safety_filter", "filter") == {}
    assert overlay_section(str(p), "nowhere") == {}
    with pytest.raises(ValueError, match="'static_obstacles' must be a mapping"):
        overlay_section(str(p), "static_obstacles")
    with pytest.raises(OSError):
        overlay_section(str(tmp_path / "missing.yaml"), "safety_filter")
