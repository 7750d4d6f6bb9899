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
For the command line: the whole ``python -m fracnet solve`` of a 30-node lattice took
0.64-0.69 CPU s with the deferral against 0.82-0.88 without (``fracnet.cli.main`` run
from ``python -c``), 0.16-0.23 s saved over 7 interleaved pairs, load 4, one thread.

:func:`defer_unused_numpy_modules` registers those two as *lazy* modules
(``importlib.util.LazyLoader``, the standard library's own mechanism) before scipy is
imported: each stays an empty module object until the first attribute is read from it,
and then loads.  A module already imported (numpy.testing or scipy imported before
fracnet) is left alone.

Only the command line does this (:func:`defer_for_the_command_line`, called by
fracnet's ``__init__``): when fracnet's CLI is the process's entry, ``python -m
fracnet ...`` or the ``fracnet`` console script, the process is the command's, runs one
command on one thread and ends with it.  A plain ``import fracnet`` in a user's program
leaves numpy's modules as numpy and scipy make them, because a lazy module is not
ordinary: on Python 3.11.0-3.11.8 and 3.12.0-3.12.2 its first load is not thread-safe
(CPython gh-114763: threads reading ``np.testing.assert_allclose`` at once get
AttributeError), and a first load that fails or is interrupted leaves the module empty
for the rest of the process (no retry).  Neither can happen to the command line, which
never uses numpy.testing or f2py.  Any error of the deferral itself is swallowed: it
only saves time, so it must never make ``import fracnet`` fail.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import re
import sys

__all__ = ["DEFERRED", "cli_is_process_entry", "defer_for_the_command_line", "defer_unused_numpy_modules",
           "skip_yaml_for_numba"]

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
    try:
        spec.loader.exec_module(module)  # marks it lazy: nothing of the module runs yet
    except BaseException:
        del sys.modules[name]  # no half-made module left for a later import to find
        raise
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


#: numba reads its optional configuration file (``numba.core.config``) from the working
#: directory under this name, with PyYAML.
NUMBA_CONFIG_FILE = ".numba_config.yaml"


class NoYamlForNumba:
    """A finder on ``sys.meta_path`` that answers numba's ``import yaml`` with "not
    installed" where numba would find no configuration file to read, and removes
    itself from ``sys.meta_path`` once numba's configuration is imported.

    Why: ``numba.core.config`` imports PyYAML whenever it is installed, only to read a
    ``.numba_config.yaml`` in the working directory if there is one; the import costs
    0.02-0.09 CPU s of the 0.26-0.52 of numba's own (6 interleaved pairs of fresh
    processes, load 2.5; min 0.284 against 0.261), paid by every command-line solve
    on the multifrontal path.  Where the file exists, or PyYAML is imported by
    anything else, the import goes through as usual."""

    def find_spec(self, name, path=None, target=None):
        if name != "yaml":
            return None
        importer = sys._getframe(1)
        while importer is not None and importer.f_globals.get("__name__", "").startswith("importlib"):
            importer = importer.f_back
        if importer is not None and importer.f_globals.get("__name__") == "numba.core.config":
            with contextlib.suppress(ValueError):
                sys.meta_path.remove(self)
            if not os.path.exists(NUMBA_CONFIG_FILE):
                raise ModuleNotFoundError("PyYAML is not read by numba under fracnet's command line "
                                          f"(no {NUMBA_CONFIG_FILE} here)", name="yaml")
        return None


def skip_yaml_for_numba() -> None:
    """Put :class:`NoYamlForNumba` first on ``sys.meta_path``, unless numba or PyYAML is
    imported already."""
    if "numba" in sys.modules or "yaml" in sys.modules:
        return
    if not any(isinstance(finder, NoYamlForNumba) for finder in sys.meta_path):
        sys.meta_path.insert(0, NoYamlForNumba())


def cli_is_process_entry() -> bool:
    """Whether fracnet's command line is the process's entry, as far as can be told while
    fracnet's package is being imported (before its ``main`` runs): ``python [options] -m
    fracnet ...`` or the ``fracnet`` console script.

    Under ``-m`` Python sets ``sys.argv[0]`` to ``"-m"`` while it imports the package,
    and ``sys.argv[1:]`` are the last items of ``sys.orig_argv``, so the module's name is
    the item just before them (``-m fracnet``, or ``-mfracnet`` in one).  A console
    script is run under its own name: ``sys.argv[0]`` ends in ``fracnet`` (pip's
    launchers on Windows: ``fracnet.exe`` or ``fracnet-script.py``)."""
    argv0 = sys.argv[0] if sys.argv else ""
    if argv0 == "-m":
        orig = getattr(sys, "orig_argv", [])
        if len(orig) < len(sys.argv):
            return False
        module = orig[len(orig) - len(sys.argv)]
        return module == "fracnet" or (module.startswith("-") and module.endswith("mfracnet"))
    return re.sub(r"(-script\.pyw?|\.exe)?$", "", os.path.basename(argv0)) == "fracnet"


def defer_for_the_command_line() -> bool:
    """:func:`defer_unused_numpy_modules` and :func:`skip_yaml_for_numba` where fracnet's
    command line is the process's entry (:func:`cli_is_process_entry`), nothing
    otherwise; whether it deferred.  Any
    exception of the deferral is swallowed (it only saves time): importing fracnet goes
    on with numpy's modules loaded the usual way."""
    if not cli_is_process_entry():
        return False
    try:
        defer_unused_numpy_modules()
        skip_yaml_for_numba()
    except Exception:
        return False
    return True
