#!/usr/bin/env bash
# The QP against osqp 0.6 (the API of pip's osqp on ROS Noetic's Python 3.8), in a throwaway venv:
#   bash scripts/test_osqp06.sh            (make test-osqp06; needs PyPI once for osqp 0.6.7 and qdldl)
# The venv (default /tmp/mbcbf-osqp06, or $OSQP06_VENV) sees the project's .venv and the system
# packages after its own osqp, so only osqp differs.  test/test_compat_osqp06.py runs the QP tests in
# it whenever it exists.
set -eu
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${OSQP06_VENV:-/tmp/mbcbf-osqp06}"
if [ ! -x "$VENV/bin/python" ]; then
  "$ROOT/.venv/bin/python" -m venv "$VENV"
  "$VENV/bin/pip" install -q --no-deps "osqp==0.6.7.post3" "qdldl==0.1.9.post1"
  site=$("$VENV/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
  main=$("$ROOT/.venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
  printf '%s\n' "$main" /usr/local/lib/python3/dist-packages /usr/lib/python3/dist-packages > "$site/mbcbf_main.pth"
fi
"$VENV/bin/python" -c "import osqp; v = osqp.__version__; assert v.startswith('0.6'), v; print('osqp', v)"
OSQP06_PYTHON="$VENV/bin/python" exec bash "$ROOT/scripts/with_env.sh" python -m pytest -q test/test_compat_osqp06.py
