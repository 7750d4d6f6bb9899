"""fracnet.numba_start: the direct solver's compiled kernels loaded from numba's cache
without numba's compiler start, giving what the dispatcher gives, and falling back to
the dispatcher's own path whenever that load cannot be done."""

import json
import os
import subprocess
import sys

import numba
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg  # noqa: F401  (sp.linalg below)

from fracnet import direct, gallery, numba_start

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _grid(g):
    """The 5-point Laplacian of a g x g grid plus its diagonal (SPD) and the nodes."""
    n = g * g
    A = sp.diags([np.full(n - 1, -1.0), np.full(n, 4.5), np.full(n - 1, -1.0), np.full(n - g, -1.0),
                  np.full(n - g, -1.0)], [-1, 0, 1, -g, g]).tocsr()
    for i in range(g, n, g):  # no coupling across the rows' ends
        A[i, i - 1] = A[i - 1, i] = 0.0
    A.eliminate_zeros()
    xy = np.column_stack([np.arange(n) % g, np.arange(n) // g]).astype(float)
    return A, xy


def _lattice_system():
    """A 6 x 6 lattice's flow problem in the arguments of ``fracnet.solve``'s
    ``assemble``: left and right sides at fixed pressure (1 on the left, 0 on the
    right), conductances 1 to 2, every node active, Morton rows."""
    net = gallery.lattice(6, 6)
    fixed = np.zeros(net.n_nodes, dtype=bool)
    fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
    value = np.where(fixed & (net.nodes[:, 0] < net.nodes[:, 0].mean()), 1.0, 0.0)
    c = np.linspace(1.0, 2.0, net.n_edges)
    return net, fixed, value, np.zeros(net.n_nodes), c, np.ones(net.n_nodes, dtype=bool), True


# Run in a fresh process: factorise and solve through :func:`fracnet.direct.factorize`,
# report whether numba refreshed its target context (loaded its compiler's registries:
# what the quick load avoids), whether the quick load is on for this numba (the version
# gate), how often a broken quick load raised, and the solution.  ``{setup}`` puts the
# variant in place before the first compiled call.
_CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, {root!r})
from numba.core.base import BaseContext
refreshes = []
refresh = BaseContext.refresh
def counted(self):
    refreshes.append(type(self).__name__)
    return refresh(self)
BaseContext.refresh = counted
from tests.fracnet.test_numba_start import _grid, _lattice_system
from fracnet import direct, numba_start
import fracnet.multifrontal as mf
raised = []
{setup}
# The compiled assembly of a lattice's flow system (reduced_system of
# fracnet.ordering_kernels), as the multifrontal path runs it first, then the
# factorisation and solve of a grid.
solve_module = sys.modules["fracnet.solve"]
A_net, b_net, _ = solve_module.assemble(*_lattice_system(), compiled=True)
# Loaded (quick or by the dispatcher) only if the compiled kernel ran.
kernels = sys.modules.get("fracnet.ordering_kernels")
assembled = kernels is not None and bool(kernels.reduced_system.overloads)
A, xy = _grid(12)
f = direct.factorize(A, backend="multifrontal", coordinates=xy)
x = f.solve(np.arange(A.shape[0], dtype=float))
print(json.dumps(dict(refreshes=refreshes, backend=f.backend, checked=numba_start._quick_load_checked(),
                      raised=len(raised), x=x.tolist(), arrayobj="numba.np.arrayobj" in sys.modules,
                      assembled=assembled, b_net=b_net.tolist())))
"""

_VARIANTS = {
    # The quick load as shipped.
    "quick": "",
    # The version gate forced off, as on a numba the quick load was not checked on.
    "gate off": "numba_start.CHECKED_NUMBA = ()",
    # The dispatcher's own path for every kernel (the quick load reports failure).
    "dispatcher": "numba_start._load_cached = lambda d, a: False",
    # The quick load of the back-solve fails inside numba's private interface, as on a
    # numba whose internals differ.  Only the quick load's use of it raises: numba's
    # own path calls the same method (after the refresh), and must still work.
    "broken": """
load = mf._solve._cache._load_overload
def broken(*args, **kwargs):
    if sys._getframe(1).f_code is numba_start._load_cached.__code__:
        raised.append(1)
        raise AttributeError("not this numba")
    return load(*args, **kwargs)
mf._solve._cache._load_overload = broken
""",
}


def _children(variants):
    """Run one fresh process per variant (side by side); their reports by variant.  A
    child that fails, or prints no report, fails the test with its stderr."""
    processes = {name: subprocess.Popen([sys.executable, "-c", _CHILD.format(root=ROOT, setup=_VARIANTS[name])],
                                        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for name in variants}
    reports = {}
    for name, process in processes.items():
        out, err = process.communicate(timeout=600)
        assert process.returncode == 0, f"child {name!r} failed ({process.returncode}):\n{err}"
        try:
            reports[name] = json.loads(out.strip().splitlines()[-1])
        except (IndexError, ValueError):
            raise AssertionError(f"child {name!r} printed no report:\n{out}\n{err}") from None
        reports[name]["stderr"] = err
    return reports


def test_fresh_processes_factorise_without_the_compiler_start_where_the_gate_allows():
    """Four fresh processes assemble a lattice's flow system by the compiled kernel and
    factorise and solve the same system: with the quick load, with the version gate
    forced off, through the dispatcher's own path, and with the back-solve's quick
    load failing.

    * Where the gate is on (this numba is in ``CHECKED_NUMBA``) the quick load puts all
      four kernels (assembly, ordering, factorisation, solve) in place from the cache
      (the assembly's right-hand side is numpy's, to the bit): had any of
      them gone through the dispatcher's path, numba would have refreshed its registries
      and the child would say so.  Where it is off, numba refreshes.  Nor does the quick
      load import numba's array implementations (``numba.np.arrayobj``) to rebuild the
      environments of their compiled code; the dispatcher's path does.
    * With the gate forced off, and with the back-solve's quick load failing, numba
      refreshes (the dispatcher's path ran) and the solution is the same.
    * The quick-loaded solution is bit for bit the dispatcher's (same machine code,
      loaded two ways), and it is SuperLU's to rounding.
    """
    A, xy = _grid(12)
    b = np.arange(A.shape[0], dtype=float)
    # This process compiles (or loads) the kernels first, so the children find a cache.
    direct.factorize(A, backend="multifrontal", coordinates=xy).solve(b)
    solve_module = sys.modules["fracnet.solve"]
    args = _lattice_system()
    solve_module.assemble(*args, compiled=True)
    _, b_net, _ = solve_module.assemble(*args)  # numpy's: the reference for the children's
    # The grid's matrix has eigenvalues in (0.5, 8.5): condition number < 17, so any
    # two backward-stable solves agree to a few ulps of the largest entry.
    reference = sp.linalg.splu(A.tocsc()).solve(b)
    children = _children(["quick", "gate off", "dispatcher", "broken"])
    quick = children["quick"]
    for name, child in children.items():
        why = f"child {name!r}; its stderr:\n{child['stderr']}"
        assert child["backend"] == "multifrontal", why
        assert child["assembled"], why
        np.testing.assert_array_equal(np.array(child["b_net"]), b_net, err_msg=why)
        np.testing.assert_array_equal(np.array(child["x"]), np.array(quick["x"]), err_msg=why)
        np.testing.assert_allclose(np.array(child["x"]), reference, rtol=0, atol=1e-12 * np.abs(reference).max(),
                                   err_msg=why)
    checked = quick["checked"]
    assert checked == (".".join(numba.__version__.split(".")[:2]) in numba_start.CHECKED_NUMBA)
    why = f"child 'quick' (gate {'on' if checked else 'off'}); its stderr:\n{quick['stderr']}"
    assert (quick["refreshes"] == []) == checked, why
    # Nor did the quick load import numba's array implementations to rebuild the
    # environments of their compiled code (numba_start._environments_without_imports);
    # the dispatcher's path imports them.
    assert quick["arrayobj"] is not checked, why
    assert children["dispatcher"]["arrayobj"], children["dispatcher"]["stderr"]
    assert children["gate off"]["refreshes"] != [], children["gate off"]["stderr"]
    assert children["gate off"]["checked"] is False
    assert children["dispatcher"]["refreshes"] != [], children["dispatcher"]["stderr"]
    # The broken load was tried (and raised) exactly where the gate lets the quick load run.
    broken = children["broken"]
    assert broken["raised"] == (1 if checked else 0), broken["stderr"]
    assert broken["refreshes"] != [], broken["stderr"]


class _BrokenCache:
    """A dispatcher cache whose every use fails, as numba internals of another version
    might."""

    def _load_overload(self, *args):
        raise AttributeError("not this numba")


class _Dispatcher:
    """Stands in for a numba dispatcher: callable, with a cache that fails."""

    _cache = _BrokenCache()
    overloads = {}
    targetctx = None

    def __init__(self, function):
        self.function = function
        self.calls = 0

    def typeof_pyval(self, value):
        return type(value)

    def __call__(self, *args):
        self.calls += 1
        return self.function(*args)


def test_a_failed_quick_load_leaves_the_dispatcher_to_its_own_path():
    """``_load_cached`` reports failure instead of raising, and ``call`` still calls
    the dispatcher (every time: the quick load is tried once only)."""
    dispatcher = _Dispatcher(lambda a, b: a + b)
    assert numba_start._load_cached(dispatcher, (1, 2)) is False
    assert numba_start.call(dispatcher, 1, 2) == 3
    assert numba_start.call(dispatcher, 3, 4) == 7
    assert dispatcher.calls == 2
    # A plain Python function (numba's NUMBA_DISABLE_JIT) goes through as well.
    assert numba_start.call(lambda a: 2 * a, 21) == 42


def test_the_quick_load_is_tried_only_on_a_checked_numba(monkeypatch):
    """The version gate: ``call`` tries the quick load where numba's major.minor is in
    ``CHECKED_NUMBA`` and goes straight to the dispatcher elsewhere."""
    tried = []
    monkeypatch.setattr(numba_start, "_load_cached", lambda d, a: tried.append(d) or True)
    this_numba = ".".join(numba.__version__.split(".")[:2])
    monkeypatch.setattr(numba_start, "CHECKED_NUMBA", ("0.0",))
    unchecked = _Dispatcher(lambda a: a + 1)
    assert numba_start.call(unchecked, 1) == 2
    assert tried == [] and unchecked.calls == 1
    monkeypatch.setattr(numba_start, "CHECKED_NUMBA", ("0.0", this_numba))
    checked = _Dispatcher(lambda a: a + 2)
    assert numba_start.call(checked, 1) == 3
    assert tried == [checked] and checked.calls == 1


def test_llvm_lock_events_are_off_only_while_loading(monkeypatch):
    """``_llvm_lock_events_off`` empties llvmlite's list of lock callbacks (numba's
    ``numba:llvm_lock`` events) for the duration of a load, LLVM still answers inside
    it, and the same list, numba's callbacks in it, is back afterwards, also after an
    exception.  And ``_load_cached`` uses it: a fresh dispatcher's cached code is
    loaded with the list empty (a recording wrapper around the context manager sees
    it entered once, the list empty inside, the load done within it)."""
    import contextlib

    import pytest
    from llvmlite import binding
    from llvmlite.binding import ffi

    from fracnet import ordering_kernels

    codes = np.array([5, 3, 7, 3], dtype=np.uint64)
    numba_start.call(ordering_kernels._stable_order, codes, 8)  # in the cache from here on
    fresh = numba.njit(cache=True)(ordering_kernels._stable_order.py_func)  # nothing loaded yet
    assert not fresh.overloads
    lock = ffi.lib._lock
    original = numba_start._llvm_lock_events_off
    inside = []  # per entry: the callbacks inside, and whether the code was loaded by its end

    @contextlib.contextmanager
    def recording():
        with original():
            entry = [list(lock._cblist), False]
            inside.append(entry)
            yield
            entry[1] = bool(fresh.overloads)

    monkeypatch.setattr(numba_start, "_llvm_lock_events_off", recording)
    assert numba_start._load_cached(fresh, (codes, 8))
    assert inside == [[[], True]]
    np.testing.assert_array_equal(fresh(codes, 8), np.argsort(codes, kind="stable"))
    monkeypatch.setattr(numba_start, "_llvm_lock_events_off", original)

    lock = ffi.lib._lock
    before = lock._cblist
    assert before, "numba registers its llvm_lock event callbacks at import"
    fired = []
    probe = (lambda: fired.append("acquire"), lambda: fired.append("release"))
    before.append(probe)
    try:
        with numba_start._llvm_lock_events_off():
            assert lock._cblist == []
            assert binding.get_process_triple()  # a call into LLVM's C API
            assert fired == []
        assert lock._cblist is before
        binding.get_process_triple()
        assert fired and fired == ["acquire", "release"] * (len(fired) // 2)  # one pair per C call
        with pytest.raises(RuntimeError):
            with numba_start._llvm_lock_events_off():
                raise RuntimeError("a failed load")
        assert lock._cblist is before
    finally:
        before.remove(probe)


# Run in a fresh process: load a cached kernel through the quick load, counting the
# bitcode modules LLVM parses, then compile a new function that calls the loaded kernel
# (numba links the kernel's module into it, inlining it).
_LINKING_CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, {root!r})
from llvmlite import binding
parsed = []
parse = binding.parse_bitcode
def counted(data):
    parsed.append(len(data))
    return parse(data)
binding.parse_bitcode = counted
import numba
from fracnet import numba_start, ordering_kernels
{setup}
codes = np.array([5, 3, 7, 3, 0, 9], dtype=np.uint64)
loaded = numba_start.call(ordering_kernels._stable_order, codes, 8)
at_load = len(parsed)
# the cfunc wrapper (what a first-class function use of the kernel asks for): a name
# only the deferred parse lists, so the look-up must trigger it, not answer 0
cres = next(iter(ordering_kernels._stable_order.overloads.values()))
wrapper = cres.library.get_pointer_to_function(cres.fndesc.llvm_cfunc_wrapper_name)
@numba.njit
def reversed_order(c, depth):
    return ordering_kernels._stable_order(c, depth)[::-1].copy()
linked = reversed_order(codes, 8)
print(json.dumps(dict(at_load=at_load, after=len(parsed), wrapper=wrapper, loaded=loaded.tolist(), linked=linked.tolist(),
                      checked=numba_start._quick_load_checked())))
"""


def test_a_quick_loaded_kernel_parses_its_linking_module_only_when_a_compilation_links_it():
    """numba caches a kernel's LLVM bitcode beside its machine code, for later
    compilations to inline, and parses it at every load (0.04 CPU s for the dense
    DFN's four kernels).  The quick load defers that parse
    (``numba_start._linking_modules_on_demand``): in a fresh process the cached
    ``_stable_order`` is loaded and called with no bitcode parsed, and a function
    compiled afterwards that calls it (numba links the kernel's module into it) still
    compiles, the bitcode parsed then, and gives the same order.  With the deferral
    off, the load itself parses the bitcode (what the first assertion would see if the
    deferral did nothing)."""
    codes = np.array([5, 3, 7, 3, 0, 9], dtype=np.uint64)
    from fracnet import ordering_kernels

    numba_start.call(ordering_kernels._stable_order, codes, 8)  # in the cache from here on
    expected = np.argsort(codes, kind="stable")
    reports = {}
    for name, setup in (("deferred", ""), ("at load", "numba_start.LINKING_MODULES_ON_DEMAND = False")):
        out = subprocess.run([sys.executable, "-c", _LINKING_CHILD.format(root=ROOT, setup=setup)], cwd=ROOT,
                             capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, f"child {name!r} failed:\n{out.stderr}"
        reports[name] = json.loads(out.stdout.strip().splitlines()[-1])
    for name, report in reports.items():
        assert report["loaded"] == expected.tolist(), name
        assert report["linked"] == expected[::-1].tolist(), name
        assert report["wrapper"] != 0, name  # every symbol of the object code is found
    deferred, at_load = reports["deferred"], reports["at load"]
    if not deferred["checked"]:  # an unchecked numba: the dispatcher's own path, which parses
        assert deferred["at_load"] >= 1
        return
    assert deferred["at_load"] == 0, deferred
    assert deferred["after"] > 0, deferred  # parsed when the compilation linked it
    assert at_load["at_load"] >= 1, at_load
