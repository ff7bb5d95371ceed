"""Every config/*.yaml (and config/maps/*.yaml) is something the ROS parameter server can hold: roslaunch uploads
them over XML-RPC, which cannot marshal None, so a `null` (or an empty value) in one of them stops every node of a
launch before it starts (session 22: `static_weight: null` failed all rostests).  Off is written as [] or ""."""
import glob
import os
import xmlrpc.client

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = sorted(glob.glob(os.path.join(ROOT, "config", "*.yaml"))
               + glob.glob(os.path.join(ROOT, "config", "maps", "*.yaml")))


def _nones(value, path=""):
    if value is None:
        yield path or "<root>"
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _nones(v, f"{path}/{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _nones(v, f"{path}[{i}]")


def test_there_are_config_files():
    assert len(FILES) >= 5


@pytest.mark.parametrize("path", FILES, ids=[os.path.relpath(f, ROOT) for f in FILES])
def test_no_null_and_marshallable(path):
    with open(path) as f:
        data = yaml.safe_load(f)
    assert list(_nones(data)) == [], f"{os.path.relpath(path, ROOT)} holds null values"
    xmlrpc.client.dumps((data,), allow_none=False)  # what roslaunch's upload does
