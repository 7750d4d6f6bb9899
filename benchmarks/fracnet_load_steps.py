"""Where the CPU of one CLI solve goes, function by function, with numba's cache loads
split into their steps: no profiler, so numba's many small Python calls are not slowed.

Run:  python benchmarks/fracnet_load_steps.py FILE.npz [--tree TREE] [--repeats 2]

Each repeat runs, in a fresh process (one thread, ``PYTHONPATH=TREE``, default: this
repository), what ``python -m fracnet solve FILE --json`` runs, with a clock
(``time.thread_time``, CPU ms) wrapped around the functions of ``fracnet.solve`` that
make the phases of a solve (dead ends, assembly, components, direct solve, fluxes ...),
the geometric ordering, the multifrontal backend, and the steps by which
:func:`fracnet.numba_start.call` loads a cached kernel: the index and data files read and
unpickled, numba's runtime started (``rtsys.initialize``, which compiles numba's
runtime module), the library rebuilt (``unserialize_library``) and in it the parse of the
cached LLVM bitcode (``parse_bitcode``), the listing of its symbols and MCJIT's load of
the object code.  Times are inclusive (a step inside another counts in both); "load X"
is the whole quick load of kernel X, "call X" that and its run.  Used for the figures of
``fracnet.numba_start._linking_modules_on_demand``, e.g. on the dense 1e6-edge DFN that
``benchmarks/fracnet_speed.py --keep DIR`` keeps; run it for two trees alternately to
compare them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

CHILD = r"""
import collections, contextlib, functools, io, sys, time
clock, count = collections.defaultdict(float), collections.Counter()
def wrap(owner, name, label=None):
    function, label = getattr(owner, name), label or name
    @functools.wraps(function)
    def timed(*args, **kwargs):
        t = time.thread_time()
        try:
            return function(*args, **kwargs)
        finally:
            clock[label] += time.thread_time() - t
            count[label] += 1
    setattr(owner, name, timed)
sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None  # a plain install
sys.argv[:] = ["fracnet", "solve", sys.argv[1], "--json"]  # as the console script
from fracnet import cli, direct, numba_start, ordering
solve_module = sys.modules["fracnet.solve"]
for name in ["_boundary_arrays", "cubic_law_conductance", "_system_nodes", "_auto_choice", "_spatial_rows",
             "_boundary_edges", "_compiled_assembly", "assemble", "_without_isolated", "_components", "_direct",
             "_fill_dead_ends", "_fluxes", "_global_balance"]:
    wrap(solve_module, name)
wrap(ordering, "compiled_morton_arguments")
wrap(ordering, "matrix_nested_dissection")
wrap(direct._Multifrontal, "__init__", "multifrontal factorisation")
wrap(direct._Multifrontal, "solve", "multifrontal solve")
load = numba_start._load_cached
def timed_load(dispatcher, args):
    import llvmlite.binding as ll
    import numba.core.caching as caching, numba.core.codegen as codegen
    from numba.core.runtime import rtsys
    if not count["load steps wrapped"]:
        count["load steps wrapped"] = 1
        wrap(caching.IndexDataCacheFile, "_load_index", "  index read+unpickle")
        wrap(caching.IndexDataCacheFile, "_load_data", "  data read+unpickle")
        wrap(rtsys, "initialize", "  rtsys.initialize")
        wrap(codegen.Codegen, "unserialize_library", "  unserialize_library")
        wrap(ll, "parse_bitcode", "    parse_bitcode")
        wrap(codegen.JitEngine, "_load_defined_symbols", "    symbols listed")
        wrap(codegen.JITCodeLibrary, "_finalize_specific", "    MCJIT load")
    t = time.thread_time()
    try:
        return load(dispatcher, args)
    finally:
        clock["load " + dispatcher.__name__] += time.thread_time() - t
        count["load " + dispatcher.__name__] += 1
numba_start._load_cached = timed_load
call = numba_start.call
def timed_call(dispatcher, *args):
    t = time.thread_time()
    try:
        return call(dispatcher, *args)
    finally:
        clock["call " + dispatcher.__name__] += time.thread_time() - t
        count["call " + dispatcher.__name__] += 1
numba_start.call = timed_call  # before fracnet.multifrontal imports it
wrap(cli, "solve", "SOLVE (fracnet.solve)")
with contextlib.redirect_stdout(io.StringIO()):
    cli.main()
for label, seconds in clock.items():
    print(f"{label:36s} {seconds * 1e3:8.1f} ms  x{count[label]}")
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("file")
    parser.add_argument("--tree", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    tree = os.path.abspath(args.tree)
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    for repeat in range(args.repeats):
        out = subprocess.run([sys.executable, "-c", CHILD, os.path.abspath(args.file)], env=env, cwd=tree,
                             capture_output=True, text=True, check=True)
        print(f"\n{os.path.basename(args.file)}, tree {tree}, repeat {repeat + 1}, load {os.getloadavg()[0]:.1f}")
        print(out.stdout, end="")


if __name__ == "__main__":
    main()
