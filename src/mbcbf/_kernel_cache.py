"""Where numba caches the compiled kernels: a directory keyed on the core's source (no numba import).

numba's ``cache=True`` checks only the cached function's own file, but the flow kernels inline code
from the other core files (plant, obstacles, flow, backups), so an edit there could keep running the
old compiled math.  :func:`configure` runs when ``mbcbf`` is imported, before any kernel is compiled
(under a plain ``roslaunch`` as under scripts/with_env.sh): it sets the cache to
``<base>/<key>``, with key the hash of every ``src/mbcbf/*.py`` and ``src/mbcbf/backups/*.py``, and
base ``$MBCBF_NUMBA_CACHE_BASE``, else ``<repo>/build/numba_cache``, else ``~/.cache/mbcbf/numba``.
"""
import glob
import hashlib
import os
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
KERNEL_SOURCES = ("*.py", os.path.join("backups", "*.py"))


def kernel_key(package_dir: str = HERE) -> str:
    """12 hex digits of the md5 of the core sources (sorted by path, the path included)."""
    digest = hashlib.md5()
    for pattern in KERNEL_SOURCES:
        for path in sorted(glob.glob(os.path.join(package_dir, pattern))):
            digest.update(os.path.relpath(path, package_dir).encode())
            with open(path, "rb") as f:
                digest.update(f.read())
    return digest.hexdigest()[:12]


def cache_base(package_dir: str = HERE) -> str:
    base = os.environ.get("MBCBF_NUMBA_CACHE_BASE")
    if base:
        return base
    repo_build = os.path.join(os.path.dirname(os.path.dirname(package_dir)), "build")
    if os.access(repo_build if os.path.isdir(repo_build) else os.path.dirname(repo_build), os.W_OK):
        return os.path.join(repo_build, "numba_cache")
    return os.path.join(os.path.expanduser("~"), ".cache", "mbcbf", "numba")


def configure(package_dir: str = HERE) -> str:
    """Point numba's cache at ``<base>/<kernel_key>``; returns that directory."""
    path = os.path.join(cache_base(package_dir), kernel_key(package_dir))
    os.environ["NUMBA_CACHE_DIR"] = path  # read by numba when it is imported
    numba = sys.modules.get("numba")
    if numba is not None:  # numba already imported: its config was read; set it there too
        numba.config.CACHE_DIR = path
    return path
