"""The numba cache key is set by mbcbf itself, from the core's source (issue 11, item 9).

Under a plain ``roslaunch`` (no scripts/with_env.sh) an edited flow or backup must not keep running
the old compiled math: the cache directory changes with any core file.
"""
import os
import shutil
import subprocess
import sys

from mbcbf import _kernel_cache

CORE = os.path.dirname(os.path.realpath(_kernel_cache.__file__))


def test_an_edit_of_any_core_file_changes_the_key(tmp_path):
    pkg = tmp_path / "mbcbf"
    shutil.copytree(CORE, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    key = _kernel_cache.kernel_key(str(pkg))
    assert key == _kernel_cache.kernel_key(CORE)
    for rel in ("backups/straight_away.py", "plant.py", "flow.py"):
        before = _kernel_cache.kernel_key(str(pkg))
        with open(pkg / rel, "a") as f:
            f.write("# edited\n")
        assert _kernel_cache.kernel_key(str(pkg)) != before, rel
    (pkg / "ros" / "bridge.py").write_text("# not a kernel source\n")
    edited = _kernel_cache.kernel_key(str(pkg))
    assert _kernel_cache.kernel_key(str(pkg)) == edited != key


def test_importing_mbcbf_sets_numba_cache_without_with_env(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["MBCBF_NUMBA_CACHE_BASE"] = str(tmp_path)
    code = "import os, mbcbf.filter, numba; print(os.environ['NUMBA_CACHE_DIR']); print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    expected = os.path.join(str(tmp_path), _kernel_cache.kernel_key(CORE))
    assert out.stdout.split() == [expected, expected]


def test_numba_imported_first_is_configured_too(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["MBCBF_NUMBA_CACHE_BASE"] = str(tmp_path)
    code = "import numba, mbcbf; print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == os.path.join(str(tmp_path), _kernel_cache.kernel_key(CORE))
