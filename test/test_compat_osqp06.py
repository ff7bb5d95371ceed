"""The BCBF-QP under osqp 0.6, the API of pip's osqp on ROS Noetic (issue 11, item 10).

osqp 1.x renamed polish/warm_start and added solve(raise_error=...); mbcbf.qp maps the names
(osqp_settings) and reads 0.6's object array of None for an infeasible problem.  The QP is held
against brute force in an interpreter whose osqp is 0.6 (scripts/test_osqp06.sh makes one), and
the name map is checked here whatever osqp is installed.
"""
import os
import shutil
import subprocess

import pytest

from mbcbf import qp

OSQP06 = os.environ.get("OSQP06_PYTHON") or "/tmp/mbcbf-osqp06/bin/python"
HERE = os.path.dirname(os.path.abspath(__file__))


def test_settings_use_the_installed_osqps_names(monkeypatch):
    monkeypatch.setattr(qp, "_SETTING", {"polishing": "polish", "warm_starting": "warm_start"})
    assert qp.osqp_settings(polishing=False, warm_starting=True, eps_abs=1e-3) == {
        "polish": False, "warm_start": True, "eps_abs": 1e-3}
    import osqp

    if qp.OSQP_1:
        assert osqp.__version__.split(".")[0] != "0"


@pytest.mark.skipif(not shutil.which(OSQP06), reason="no osqp 0.6 interpreter: run scripts/test_osqp06.sh")
def test_qp_against_brute_force_under_osqp_06():
    version = subprocess.run([OSQP06, "-c", "import osqp; print(osqp.__version__)"], capture_output=True,
                             text=True, timeout=60).stdout.strip()
    assert version.startswith("0.6"), version
    tests = [f"{HERE}/test_core_qp.py::{name}" for name in (
        "test_random_qps_match_brute_force", "test_infeasible_qp_is_reported")]
    run = subprocess.run([OSQP06, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests], capture_output=True,
                         text=True, timeout=600, cwd=os.path.dirname(HERE))
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "2 passed" in run.stdout
