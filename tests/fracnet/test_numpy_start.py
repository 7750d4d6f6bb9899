"""fracnet.numpy_start: under fracnet's command line (``python -m fracnet``, the
``fracnet`` console script) importing fracnet, and through it scipy, leaves numpy's f2py
and testing unloaded until first used, they work as usual when used, and a solve does
not load them; a plain ``import fracnet`` in a program leaves numpy's modules ordinary."""

import json
import os
import subprocess
import sys
import types

import pytest

from fracnet import gallery, numpy_start
from fracnet.io import save_network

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
lazy = type(sys.modules["numpy.testing"]).__name__ == "_LazyModule"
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
print(json.dumps(dict(lazy=lazy, loaded=loaded, masked_sum=float(again.sum()), f2py=callable(numpy.f2py.run_main))))
"""


def _as_console_script(tmp_path, before=""):
    """The child run as the ``fracnet`` console script runs (a program named
    ``fracnet``), its report."""
    script = tmp_path / "fracnet"
    script.write_text(_CHILD.format(root=ROOT, before=before))
    out = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_command_line_defers_numpys_tool_modules_and_they_work_when_used(tmp_path):
    """Without the deferral scipy's import runs both (scipy >= 1.15 copies numpy's
    namespace, submodules included); with it neither has run after fracnet's and
    scipy's imports and two solves, and each works at its first use (and numpy.ma,
    not deferred, as before: a masked array survives a pickle round trip, its sum
    skipping the masked 2.0)."""
    report = _as_console_script(tmp_path)
    assert report["lazy"] is True and report["loaded"] == []
    assert report["masked_sum"] == 4.0
    assert report["f2py"] is True


def test_modules_imported_before_fracnet_are_left_alone(tmp_path):
    """A program that imported numpy.testing itself keeps it loaded as it was."""
    report = _as_console_script(tmp_path, before="import numpy.testing")
    assert report["lazy"] is False and report["loaded"] == ["numpy.testing._private.utils"]
    assert report["masked_sum"] == 4.0


def test_a_failing_deferral_does_not_fail_the_import(tmp_path):
    """The deferral only saves time: where it raises (here importlib's LazyLoader made
    uncallable) fracnet still imports, with numpy's modules loaded the usual way."""
    report = _as_console_script(tmp_path, before="import importlib.util; importlib.util.LazyLoader = None")
    assert report["lazy"] is False and report["loaded"] == ["numpy.f2py.crackfortran", "numpy.testing._private.utils"]
    assert report["f2py"] is True


#: A program that imports fracnet, then reads numpy.testing from 8 threads at once.
_PROGRAM = """
import sys, threading, types
sys.path.insert(0, {root!r})
import fracnet
import numpy as np
ordinary = type(sys.modules["numpy.testing"]) is types.ModuleType
errors, barrier = [], threading.Barrier(8)
def check():
    barrier.wait()
    try:
        np.testing.assert_allclose(1.0, 1.0)
    except Exception as error:
        errors.append(repr(error))
threads = [threading.Thread(target=check) for _ in range(8)]
[t.start() for t in threads]
[t.join() for t in threads]
print(ordinary, len(errors))
"""


def test_a_program_importing_fracnet_keeps_numpys_modules_ordinary():
    """``import fracnet`` outside the command line leaves numpy.testing an ordinary
    module (loaded by scipy's import), so 8 threads using it at once all succeed: a
    lazy module's first load is not thread-safe on Python 3.11.0-3.11.8 and
    3.12.0-3.12.2 (CPython gh-114763; 7 of the 8 got AttributeError there)."""
    out = subprocess.run([sys.executable, "-c", _PROGRAM.format(root=ROOT)], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "0"]


def _imported(argv, tmp_path):
    """The modules a fresh ``python -X importtime ARGV`` imported (its exit code, stdout
    and their names)."""
    out = subprocess.run([sys.executable, "-X", "importtime", *argv], cwd=tmp_path, capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=ROOT), timeout=300)
    names = {line.rsplit("|", 1)[1].strip() for line in out.stderr.splitlines() if line.startswith("import time:")}
    return out.returncode, out.stdout, names


def test_python_m_fracnet_solve_defers_them_and_solves(tmp_path):
    """``python -m fracnet solve`` (interpreter options before ``-m`` too) imports
    neither numpy.testing nor numpy.f2py and solves (the flow balances); a plain
    ``import fracnet`` in the same way imports both (scipy's import), which shows that
    the check sees them."""
    path = tmp_path / "net.npz"
    save_network(gallery.lattice(6, 5).boundary_sets(), path)
    code, out, names = _imported(["-m", "fracnet", "solve", str(path), "--json"], tmp_path)
    assert code == 0 and json.loads(out)["balance"] < 1e-10
    assert {"numpy.testing", "numpy.f2py"}.isdisjoint(names) and "scipy.sparse" in names
    code, _, names = _imported(["-c", "import fracnet"], tmp_path)
    assert code == 0 and {"numpy.testing", "numpy.f2py"} <= names


@pytest.mark.parametrize("argv, orig_argv, entry", [
    (["-m", "solve", "f.npz"], ["python", "-m", "fracnet", "solve", "f.npz"], True),
    (["-m", "solve"], ["python", "-X", "importtime", "-B", "-m", "fracnet", "solve"], True),
    (["-m"], ["python", "-mfracnet"], True),
    (["/usr/local/bin/fracnet", "solve"], ["python", "/usr/local/bin/fracnet", "solve"], True),
    (["fracnet.exe"], ["python", "fracnet.exe"], True),
    (["fracnet-script.py"], ["python", "fracnet-script.py"], True),
    (["-m", "fracnet"], ["python", "-m", "pytest", "fracnet"], False),  # pytest's own import
    (["-m"], ["python", "-m", "fracnet.verification"], False),
    (["-c", "-m", "fracnet"], ["python", "-c", "import fracnet", "-m", "fracnet"], False),
    (["fracnet.py"], ["python", "fracnet.py"], False),
    (["my_study.py"], ["python", "my_study.py"], False),
    ([""], ["python"], False),  # the interactive interpreter
])
def test_the_command_line_is_told_apart_from_a_program(monkeypatch, argv, orig_argv, entry):
    """``sys.argv`` and ``sys.orig_argv`` as Python sets them while it imports fracnet's
    package (``-m``: ``argv[0]`` is ``"-m"``, checked with Python 3.11) name fracnet's
    command line, and only it."""
    monkeypatch.setattr(sys, "argv", argv)
    monkeypatch.setattr(sys, "orig_argv", orig_argv)
    assert numpy_start.cli_is_process_entry() is entry


def test_the_deferral_is_only_for_the_command_line(monkeypatch):
    """Outside the command line nothing is deferred; in it, an exception of the
    deferral is swallowed (reported as not deferred)."""
    calls = []
    monkeypatch.setattr(numpy_start, "defer_unused_numpy_modules", lambda: calls.append(1))
    monkeypatch.setattr(sys, "argv", ["my_study.py"])
    assert numpy_start.defer_for_the_command_line() is False and calls == []
    monkeypatch.setattr(sys, "argv", ["fracnet", "solve"])
    assert numpy_start.defer_for_the_command_line() is True and calls == [1]

    def fail():
        raise RuntimeError("no lazy loading here")

    monkeypatch.setattr(numpy_start, "defer_unused_numpy_modules", fail)
    assert numpy_start.defer_for_the_command_line() is False


#: Run in a fresh process as the ``fracnet`` console script or as a program: import
#: fracnet's command line, then numba; report what numba's configuration saw of PyYAML,
#: whether PyYAML was loaded by it, that it imports afterwards, and what numba read
#: from a configuration file (``disable_performance_warnings``, 0 by default).
_NUMBA_CHILD = """
import json, sys
sys.path.insert(0, {root!r})
import fracnet.cli
import numba
from numba.core import config
loaded = "yaml" in sys.modules
import yaml
finders = [type(f).__name__ for f in sys.meta_path]
print(json.dumps(dict(have_yaml=config._HAVE_YAML, loaded=loaded, yaml=yaml.__name__, finders=finders,
                      disabled=int(config.DISABLE_PERFORMANCE_WARNINGS))))
"""


@pytest.mark.parametrize("entry, config_file", [("fracnet", False), ("fracnet", True), ("my_study.py", False)])
def test_numba_skips_pyyaml_under_the_command_line_without_a_config_file(tmp_path, entry, config_file):
    """Under the command line, numba's configuration does not import PyYAML where there
    is no ``.numba_config.yaml`` to read, PyYAML still imports afterwards, and the
    finder that answered numba is gone; with such a file numba reads it as usual (its
    setting takes effect); a program importing fracnet is left alone."""
    script = tmp_path / entry
    script.write_text(_NUMBA_CHILD.format(root=ROOT))
    if config_file:
        (tmp_path / numpy_start.NUMBA_CONFIG_FILE).write_text("disable_performance_warnings: 1\n")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                         env=env)
    assert out.returncode == 0, out.stderr
    child = json.loads(out.stdout.strip().splitlines()[-1])
    skipped = entry == "fracnet" and not config_file
    assert child["have_yaml"] is not skipped and child["loaded"] is not skipped, child
    assert child["yaml"] == "yaml" and "NoYamlForNumba" not in child["finders"], child
    assert child["disabled"] == (1 if config_file else 0), child
