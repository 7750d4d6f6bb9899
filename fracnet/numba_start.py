"""Calling numba's cached compiled code without paying for its compiler's start.

The direct solver's compiled kernels (:func:`fracnet.ordering_kernels.reduced_system`,
:func:`fracnet.ordering_kernels.matrix_dissection_keys`,
:func:`fracnet.multifrontal._cholesky` and :func:`fracnet.multifrontal._solve`) are
compiled once and cached on disk (``cache=True``).  Yet the first call of a cached
dispatcher in a process still costs about 0.5 CPU s, whatever the function: before it
reads the cache, numba "refreshes" its target context, i.e. imports some 40 modules of
typing and lowering rules and installs their registries (``numba.core.base.BaseContext
.refresh``).  Those rules are what the *compiler* needs; machine code read from the
cache needs only numba's runtime (the allocator of its arrays, ``rtsys.initialize``).

:func:`call` therefore loads a dispatcher's cached machine code itself the first time
(the same steps as ``Dispatcher.compile`` on a cache hit, minus the refresh, and
with the parse of its cached bitcode deferred until a compilation links it:
:func:`_linking_modules_on_demand`) and then
calls the dispatcher as usual.  Where anything is missing (no cache entry, a stale one,
a numba whose internals differ, ``NUMBA_DISABLE_JIT``) it does nothing and the
dispatcher's own path runs: the full start, and a compilation on a miss.  So the result
is the same machine code either way; only the start differs.

Measured (fresh processes, one thread, CPU s, load 1-3): the first call of
``_cholesky`` on a 4 x 4 matrix 0.69 through the dispatcher, 0.20 through :func:`call`
(of it about 0.03 numba's runtime and 0.07 the first library LLVM loads in a process);
the first factorisation and solve of a 30 x 30 grid with coordinates (three kernels,
numba's import included) 0.82-0.89 before, 0.51-0.63 through it (4 interleaved pairs,
load 3.6).  Since the quick load also rebuilds the environments of numba's library code
without importing its modules (:func:`_environments_without_imports`), the three first
calls of a 30 x 30 grid's factorisation and solve with coordinates, numba imported
already, take 0.20-0.24 CPU s against 0.35-0.36 (3 interleaved pairs of fresh
processes, load 2-3).

**The version gate.**  The quick load uses numba's private interfaces (the dispatcher's
``_cache._load_overload``, ``targetctx``, ``add_overload``, ``rtsys``), written and
checked against numba 0.68: that the four kernels' cached object code needs only
numba's runtime (``NRT_*``), its C helpers (``numba_*``), CPython's C API and libc
(``nm -u`` on the object code in the cached ``.nbc`` files), and that the loaded code
gives what the dispatcher's own path gives.  Another numba may keep the same
names and change what they do, or need a symbol that only the refresh installs, and an
unresolved symbol in machine code crashes the process instead of raising.  So the quick
load is tried only where ``numba.__version__``'s major.minor is in
:data:`CHECKED_NUMBA`; on any other version :func:`call` goes straight to the
dispatcher (the full start, same results).  On a numba upgrade: add the new major.minor
to :data:`CHECKED_NUMBA` and run ``python -m pytest tests/fracnet/test_numba_start.py``;
keep it there if the tests pass, take it out again if they do not.
"""

from __future__ import annotations

import builtins
import contextlib
import sys

__all__ = ["call", "kernel_indices"]

#: The numba versions (major.minor) on which the quick load was checked
#: (``tests/fracnet/test_numba_start.py``); on any other the dispatcher's own path runs.
CHECKED_NUMBA = ("0.68",)

#: The dispatchers whose cache this module has tried to load (once each).
_tried: set = set()


def _quick_load_checked() -> bool:
    """Whether the installed numba's major.minor is one the quick load was checked on
    (:data:`CHECKED_NUMBA`, read at each call so that a test can change it)."""
    try:
        import numba
    except ImportError:  # nothing compiled to load: plain functions
        return False
    major_minor = ".".join(str(numba.__version__).split(".")[:2])
    return major_minor in CHECKED_NUMBA


#: The packages whose modules a cached kernel's environments name, loaded without being
#: imported (see :func:`_environments_without_imports`).
UNIMPORTED_ENVIRONMENTS = ("numba.",)


@contextlib.contextmanager
def _environments_without_imports():
    """While loading from the cache: the *environments* of numba's own library code
    that the machine code names are rebuilt without importing the modules they belong
    to.

    Each compiled function has an environment: the globals of the module it was
    written in and a list of Python constants, which only object-mode code and the
    boxing of Python objects read.  numba's cache rebuilds it by importing that module
    (``numba.core.environment._rebuild_env``).  For the kernels' ``np.empty``,
    ``np.cumsum``, ``np.argsort`` ... these are numba's implementation modules
    (``numba.np.arrayobj``, ``arraymath``, ``npyimpl``), whose import registers
    hundreds of typing and lowering rules: 0.1 CPU s that loaded code never uses (it
    is nopython code: its calls of those implementations are compiled in).  Their
    environments get the module's name as their globals instead, and their constants
    as cached; the kernels' own environments (``fracnet.*``) are rebuilt as numba
    does.  Checked with the rest of the quick load (:data:`CHECKED_NUMBA`)."""
    from numba.core import environment

    rebuild = environment._rebuild_env

    def rebuild_without_import(modname, consts, env_name):
        env = environment.lookup_environment(env_name)
        if env is not None or modname in sys.modules or not modname.startswith(UNIMPORTED_ENVIRONMENTS):
            return rebuild(modname, consts, env_name)
        # With the builtins, an object-mode read of these globals (none today) would
        # raise a NameError rather than crash the process.
        env = environment.Environment({"__name__": modname, "__builtins__": builtins.__dict__})
        env.consts[:] = consts
        env.env_name = env_name
        environment.Environment._memo[env_name] = env
        return env

    environment._rebuild_env = rebuild_without_import  # what the cache's pickles call
    try:
        yield
    finally:
        environment._rebuild_env = rebuild


@contextlib.contextmanager
def _llvm_lock_events_off():
    """While loading from the cache: llvmlite's lock callbacks off, i.e. numba's
    ``"numba:llvm_lock"`` events, which it fires (two Python event objects, their
    broadcast to no listener) around *every* call into LLVM's C API.  Loading cached
    code makes ~1200 such calls per kernel (the symbols of its object code listed one
    by one), and the events cost more than the calls: measured, the first factorisation
    and solve of a 30 x 30 grid with coordinates, numba's runtime included, 0.12-0.18
    CPU s with them against 0.10 without (3 interleaved pairs of fresh processes, load
    2).  Only numba's compile statistics listen to these events, and nothing compiles
    here (the compiler lock is held).  The list of callbacks is swapped for an empty
    one and put back, the same list, on leaving.  Checked with the rest of the quick
    load (:data:`CHECKED_NUMBA`); where llvmlite keeps no such list, nothing changes."""
    try:
        from llvmlite.binding import ffi

        lock = ffi.lib._lock
        callbacks = lock._cblist
    except Exception:  # not the llvmlite this was written against: leave it alone
        yield
        return
    lock._cblist = []
    try:
        yield
    finally:
        lock._cblist = callbacks


#: Whether :func:`_load_cached` parses a loaded library's linking module only on demand
#: (:func:`_linking_modules_on_demand`).
LINKING_MODULES_ON_DEMAND = True


@contextlib.contextmanager
def _linking_modules_on_demand():
    """While loading from the cache: a cached library's *linking module* is parsed
    when a compilation first links the library, not when it loads.

    Beside a kernel's machine code numba caches its LLVM bitcode, so that a later
    compilation of a caller can inline it (``CPUCodeLibrary._get_module_for_linking``).
    At load it parses that bitcode (``llvmlite.binding.parse_bitcode``) and lists the
    symbols it defines, one LLVM call per function and global (``JitEngine
    ._load_defined_symbols``), only so that the look-up of an entry point (``get_
    pointer_to_function``, which answers 0 for a name not listed, since an unknown name
    is a fatal error in LLVM) finds it.  Calling the loaded machine code needs neither:
    here the two entry points' names, read from the function descriptor cached with the
    code, are listed instead, and the bitcode is parsed, and its symbols listed, the
    first time a compilation asks for the library's linking module (a compiled caller of
    a loaded kernel, which a solve never compiles) or a look-up asks for any other name
    (the cfunc wrapper of a kernel passed as a first-class function).  Measured in the dense 1e6-edge DFN's
    CLI solve (four kernels, CPU s, one thread, load 3.3): the loads 0.090 -> 0.048, of
    which the bitcode's parse 0.027 and the listing of its symbols 0.016 are gone.
    Checked with the rest of the quick load (:data:`CHECKED_NUMBA`)."""
    from llvmlite import binding as ll
    from numba.core import codegen, compiler

    rebuild = compiler.CompileResult.__dict__["_rebuild"]
    unserialize = codegen.CPUCodeLibrary.__dict__["_unserialize"]
    entry_points = []  # the names of the compile result being rebuilt

    def rebuild_naming_entry_points(cls, target_context, libdata, fndesc, *rest):
        entry_points[:] = [fndesc.llvm_cpython_wrapper_name, fndesc.llvm_func_name]
        try:
            return rebuild.__func__(cls, target_context, libdata, fndesc, *rest)
        finally:
            entry_points.clear()

    def unserialize_without_linking_module(cls, codegen_, state):
        name, kind, data = state
        if kind != "object" or not entry_points:
            return unserialize.__func__(cls, codegen_, state)
        object_code, shared_bitcode = data
        library = codegen_.create_library(name)
        library.enable_object_caching()
        library._set_compiled_object(object_code)
        engine = codegen_._engine
        engine._defined_symbols.update(entry_points)

        def module_for_linking():
            if library._shared_module is None:
                library._shared_module = ll.parse_bitcode(shared_bitcode)
                engine._load_defined_symbols(library._shared_module)
            return library._shared_module

        def pointer_to_function(symbol, _look_up=library.get_pointer_to_function):
            # Any other name defined only in the object code (the cfunc wrapper that a
            # first-class function use asks for, say) is listed by the parse: numba
            # answers 0, not an error, for a name it has not listed.
            if not engine.is_symbol_defined(symbol):
                module_for_linking()
            return _look_up(symbol)

        library._get_module_for_linking = module_for_linking
        library.get_pointer_to_function = pointer_to_function
        library._finalize_final_module()
        return library

    compiler.CompileResult._rebuild = classmethod(rebuild_naming_entry_points)
    codegen.CPUCodeLibrary._unserialize = classmethod(unserialize_without_linking_module)
    try:
        yield
    finally:
        compiler.CompileResult._rebuild = rebuild
        codegen.CPUCodeLibrary._unserialize = unserialize


def _load_cached(dispatcher, args) -> bool:
    """Put ``dispatcher``'s cached compilation for the types of ``args`` in place without
    refreshing numba's target context; whether it did.  It uses numba's private
    interfaces (written against numba 0.68, hence :data:`CHECKED_NUMBA`): any failure leaves the dispatcher as it
    was, to its own path."""
    try:
        from numba.core.compiler_lock import global_compiler_lock
        from numba.core.runtime import rtsys

        with global_compiler_lock, _llvm_lock_events_off():
            signature = tuple(dispatcher.typeof_pyval(a) for a in args)
            if signature in dispatcher.overloads:
                return True
            context = dispatcher.targetctx
            rtsys.initialize(context)  # the runtime: what compiled code allocates with
            lazy = _linking_modules_on_demand() if LINKING_MODULES_ON_DEMAND else contextlib.nullcontext()
            with _environments_without_imports(), lazy:
                result = dispatcher._cache._load_overload(signature, context)
            if result is None or result.objectmode:
                return False
            context.insert_user_function(result.entry_point, result.fndesc, [result.library])
            dispatcher.add_overload(result)
            return True
    except Exception:  # numba's internals not as expected: its own path instead
        return False


def kernel_indices(n: int, indptr, indices):
    """A CSR matrix's index arrays (``n`` rows; ``indptr``, ``indices``) as the compiled
    kernels of the direct path take them: int32, scipy's own type, where the matrix has
    fewer than 2**31 rows and entries (the values then fit), int64 beyond; writable and
    contiguous, because numba compiles its cached forms for such arrays (a read-only or
    strided one would make it compile another form, seconds).  An array that is so
    already is passed as it is, not copied.  Why int32: the kernels were compiled for
    int64 before, and each of the two that read the dense 1e6-edge DFN's matrix (the
    ordering and the factorisation) converted its 2.4e6 indices first, 19 MB paged in
    afresh each time."""
    import numpy as np

    entries = int(indptr[-1]) if len(indptr) else 0
    itype = np.int32 if max(n, entries) < 2**31 else np.int64
    return tuple(np.require(a, dtype=itype, requirements=["C", "W"]) for a in (indptr, indices))


def call(dispatcher, *args):
    """``dispatcher(*args)``, its cached compilation loaded by :func:`_load_cached` the
    first time on a numba the quick load was checked on (:data:`CHECKED_NUMBA`)
    (``dispatcher``: a ``numba.njit(cache=True)`` function)."""
    if dispatcher not in _tried:
        _tried.add(dispatcher)
        if _quick_load_checked():
            _load_cached(dispatcher, args)
    return dispatcher(*args)
