"""A quicker ``import scipy``: numpy's tool modules loaded when first used, not at once.

scipy (1.15 and later, through its bundled ``array_api_compat``) copies every public name
of numpy into a module of its own at import time (``from numpy import *``).  numpy's
``__all__`` names its submodules, which numpy itself loads only when they are first
used, so that copy imports all of them, among them two that no computation of this
package (nor of scipy's parts that it uses) touches: ``numpy.f2py``, the Fortran wrapper
generator, and ``numpy.testing``.  Measured (numpy 2.4, scipy 1.17, fresh processes, CPU
s of ``import scipy.sparse, scipy.sparse.csgraph`` after numpy's import, 5 interleaved
runs at load 5): 0.40-0.47 as scipy does it, 0.25-0.28 with these two deferred (and at a
slower time of the machine, load 3: 0.68-0.72 against 0.40-0.44 with ``numpy.ma``
deferred too).  ``numpy.ma`` (0.02-0.03 s) is not deferred: ``np.unique`` reads
``np.ma.is_masked`` (numpy 2.4), so a solve would load it inside ``fracnet.solve``.
Every ``python -m fracnet`` command and every program that imports fracnet pays it.

:func:`defer_unused_numpy_modules` registers those two as *lazy* modules
(``importlib.util.LazyLoader``, the standard library's own mechanism) before scipy is
imported: each stays an empty module object until the first attribute is read from it,
and then loads as usual.  ``np.testing.assert_allclose(...)``, ``from numpy.testing
import ...`` and ``import numpy.f2py`` work unchanged; the only difference is when the
module's code runs.  A module already imported (a program that imported numpy.testing
or scipy before fracnet) is left alone.
"""

from __future__ import annotations

import importlib.util
import sys

__all__ = ["DEFERRED", "defer_unused_numpy_modules"]

#: numpy's submodules that are loaded at their first use instead of at scipy's import.
DEFERRED = ("numpy.f2py", "numpy.testing")


def _lazy_module(name: str):
    """The module ``name`` registered in ``sys.modules`` unloaded, to load at its first
    attribute access (``importlib.util.LazyLoader``); ``None`` where it cannot be found."""
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        return None
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)  # marks it lazy: nothing of the module runs yet
    return module


def defer_unused_numpy_modules() -> None:
    """Register the modules of :data:`DEFERRED` not imported yet as lazy modules, and as
    the attributes of numpy by which numpy's own loader would find them."""
    import numpy

    for name in DEFERRED:
        if name in sys.modules:
            continue
        module = _lazy_module(name)
        if module is not None:
            setattr(numpy, name.rpartition(".")[2], module)
