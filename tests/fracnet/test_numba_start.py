"""fracnet.numba_start: the direct solver's compiled kernels loaded from numba's cache
without numba's compiler start, giving what the dispatcher gives, and falling back to
the dispatcher's own path whenever that load cannot be done."""

import json
import os
import subprocess
import sys

import numpy as np
import scipy.sparse as sp

from fracnet import direct, numba_start
from fracnet.multifrontal import MultifrontalCholesky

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


# Run in a fresh process: factorise and solve through the quick load, report whether
# numba refreshed its target context (loaded its compiler's registries: what the quick
# load avoids) and the solution.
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
from tests.fracnet.test_numba_start import _grid
from fracnet import direct
A, xy = _grid(12)
f = direct.factorize(A, backend="multifrontal", coordinates=xy)
x = f.solve(np.arange(A.shape[0], dtype=float))
print(json.dumps(dict(refreshes=refreshes, backend=f.backend, x=x.tolist())))
"""


def test_a_fresh_process_factorises_without_the_compiler_start():
    """The quick load must put all three kernels (ordering, factorisation, solve) in
    place from the cache: if any of them went through the dispatcher's own path, numba
    would have refreshed its registries, and the child would say so.  Its solution must
    be the one this process computes (same machine code: bit for bit)."""
    A, xy = _grid(12)
    b = np.arange(A.shape[0], dtype=float)
    # This process compiles (or loads) the kernels first, so the cache is filled.
    x = direct.factorize(A, backend="multifrontal", coordinates=xy).solve(b)
    out = subprocess.run([sys.executable, "-c", _CHILD.format(root=ROOT)], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    child = json.loads(out.stdout.strip().splitlines()[-1])
    assert child["backend"] == "multifrontal"
    assert child["refreshes"] == []
    np.testing.assert_array_equal(np.array(child["x"]), x)
    np.testing.assert_allclose(A @ x, b, rtol=0, atol=1e-10 * np.abs(b).max())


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


def test_the_quick_loaded_factor_solves_as_superlu():
    """The factorisation behind the quick load against SuperLU on the same system."""
    A, _ = _grid(20)
    rng = np.random.default_rng(3)
    b = rng.standard_normal(A.shape[0])
    x = MultifrontalCholesky(A, np.random.default_rng(4).permutation(A.shape[0])).solve(b)
    reference = sp.linalg.splu(A.tocsc()).solve(b)
    np.testing.assert_allclose(x, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
