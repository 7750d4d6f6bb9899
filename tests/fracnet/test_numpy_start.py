"""fracnet.numpy_start: importing fracnet (and through it scipy) leaves numpy's f2py and
testing unloaded until first used, and they work as usual when used; and a solve does
not load them."""

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: Run in a fresh process: ``{before}``, then import fracnet's command line (scipy with
#: it), report which of the deferred modules' code has run, then use each of them.
_CHILD = """
import json, pickle, sys
sys.path.insert(0, {root!r})
{before}
import fracnet.cli
import scipy.sparse.linalg
from fracnet import gallery, solve
# A direct and an AMG solve (np.unique, the sparse and linear-algebra code they run).
net = gallery.lattice(30, 30)
for solver in ("direct", "amg"):
    solve(net, {{"left": 1.0, "right": 0.0}}, solver=solver)
loaded = [name for name in ("numpy.f2py.crackfortran", "numpy.testing._private.utils") if name in sys.modules]
import numpy as np
np.testing.assert_allclose(1.0, 1.0)
from numpy.testing import assert_array_equal
assert_array_equal(np.arange(3), [0, 1, 2])
masked = np.ma.masked_array([1.0, 2.0, 3.0], mask=[False, True, False])
again = pickle.loads(pickle.dumps(masked))
import numpy.f2py
print(json.dumps(dict(loaded=loaded, masked_sum=float(again.sum()), f2py=callable(numpy.f2py.run_main))))
"""


def _child(before=""):
    out = subprocess.run([sys.executable, "-c", _CHILD.format(root=ROOT, before=before)], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_importing_fracnet_defers_numpys_tool_modules_and_they_work_when_used():
    """Without the deferral scipy's import runs both (scipy >= 1.15 copies numpy's
    namespace, submodules included); with it neither has run after fracnet's and
    scipy's imports and two solves, and each works at its first use (and numpy.ma,
    not deferred, as before: a masked array survives a pickle round trip, its sum
    skipping the masked 2.0)."""
    report = _child()
    assert report["loaded"] == []
    assert report["masked_sum"] == 4.0
    assert report["f2py"] is True


def test_modules_imported_before_fracnet_are_left_alone():
    """A program that imported numpy.testing itself keeps it loaded as it was."""
    report = _child(before="import numpy.testing")
    assert report["loaded"] == ["numpy.testing._private.utils"]
    assert report["masked_sum"] == 4.0
