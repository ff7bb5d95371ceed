"""The project's messages on the system python (issue 11, item 7).

/usr/bin/rostopic, rqt_plot and friends run Debian's python3, which has genpy but no numba or osqp
(the venv's).  Importing ``mbcbf.msg`` runs ``mbcbf/__init__.py``; it must not pull in the core.
"""
import os
import subprocess
import sys

import pytest

SYSTEM_PYTHON = "/usr/bin/python3"
PROBE = """
import sys
import roslib.message
cls = roslib.message.get_message_class("mbcbf/SafetyStatus")  # what rostopic echo does
assert cls is not None, "Cannot load message class"
from io import BytesIO
msg = cls(h=1.5, qp_status="ok", in_backup_set=[True, False])
buf = BytesIO(); msg.serialize(buf)
back = cls(); back.deserialize(buf.getvalue())
assert back.h == 1.5 and back.qp_status == "ok", back
heavy = sorted(m for m in ("numba", "osqp", "torch", "scipy", "mbcbf.filter") if m in sys.modules)
assert not heavy, heavy
print("loaded", cls._type)
"""


@pytest.mark.skipif(not os.path.exists(SYSTEM_PYTHON), reason="no system python")
def test_system_python_loads_the_messages_without_the_core():
    run = subprocess.run([SYSTEM_PYTHON, "-c", PROBE], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "loaded mbcbf/SafetyStatus" in run.stdout


def test_the_lazy_package_still_exports_the_api():
    import mbcbf

    assert mbcbf.BackupFilter.__name__ == "BackupFilter" and mbcbf.LEAST_INTERVENTION == "least-intervention"
    assert set(mbcbf.__all__) <= set(dir(mbcbf))
    with pytest.raises(AttributeError):
        mbcbf.NoSuchThing  # noqa: B018
    assert "mbcbf" in sys.modules
