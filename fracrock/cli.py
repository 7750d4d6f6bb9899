"""Command line of the project: ``fracrock verify`` and ``fracrock reproduce``.

``fracrock verify`` runs every verification case that the installed packages register
(``fracnet``, ``dem``, ``fem_check``) and prints case, quantity, expected, computed,
relative error, tolerance and pass/fail; it exits with 1 if any check fails.
``--package NAME`` runs one package's cases; ``--list`` names the cases without running
them.

``fracrock reproduce --list`` names every reproducible table of the papers;
``fracrock reproduce NAME [--fast] [--workers N | --scheduler ADDRESS] [--out DIR]
[--json]`` computes one (see :mod:`fracrock.reproduce`), prints it, writes it as
Markdown with its figures to DIR, and exits with 1 when a row fails.

Without ``--workers`` a table whose runs are predicted shorter than starting worker
processes would pay back (a second or two, :data:`fracrock.sweep.CLUSTER_START_SECONDS`)
runs serially, and the command says so; ``--workers N`` always uses N processes, and
then says on stderr when the table would have finished sooner serially.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from importlib import metadata

from .verification import GROUP, registered_cases, report


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fracrock", description="fracrock: fractured-rock flow, discs and checks.")
    sub = parser.add_subparsers(dest="command", required=True)
    verify = sub.add_parser("verify", help="run every registered verification case (each model against theory)")
    verify.add_argument("--package", help="only this package's cases (e.g. fracnet, dem, fem_check)")
    verify.add_argument("--list", action="store_true", help="name the cases, do not run them")
    verify.add_argument("--json", action="store_true", help="print the checks as JSON")
    rep = sub.add_parser("reproduce", help="compute a table of the papers and compare it with paper and theory")
    rep.add_argument("name", nargs="?", help="the table, e.g. paper1-table3 (see --list)")
    rep.add_argument("--list", action="store_true", help="name every reproducible table")
    rep.add_argument("--fast", action="store_true", help="fewer and smaller runs (minutes become seconds)")
    where = rep.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="local worker processes (default one per core, or none when the "
                       "table's runs are predicted shorter than starting them; 1: no dask)")
    where.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://host:8786 (start its "
                       "workers as python -c \"import fracrock.sweep as s; print(s.worker_command('ADDRESS'))\" "
                       "prints: one thread each, as a local cluster's)")
    rep.add_argument("--out", default="reproduced", help="folder for the Markdown table and figures")
    rep.add_argument("--json", action="store_true", help="print the table as JSON")
    return parser


def cmd_reproduce(args) -> int:
    from .reproduce import as_json, plain_text, registered_tables, reproduce

    tables = registered_tables()
    if args.list or not args.name:
        for name in sorted(tables):
            summary = (tables[name].__doc__ or "").strip().splitlines()
            print(f"{name:18s} {summary[0] if summary else ''}")
        return 0
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    from .sweep import ShortSweepWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ShortSweepWarning)
        table, seconds = reproduce(args.name, args.fast, args.workers, args.scheduler, args.out)
    for warning in caught:  # ours as one line, any other as Python shows it
        if issubclass(warning.category, ShortSweepWarning):
            print(f"fracrock reproduce: note: {warning.message}", file=sys.stderr)
        else:
            warnings.showwarning(warning.message, warning.category, warning.filename, warning.lineno)
    if args.json:
        print(as_json(table, seconds))
    else:
        print(plain_text(table))
        # Only a sweep that chose to run serially says why (a table with no sweep is serial anyway).
        why = f" ({table.engine_note}; --workers N starts them anyway)" if table.engine_note else ""
        print(f"\n{table.engine}, {table.workers} worker(s){why}, {seconds:.1f} s; written to {args.out}/{args.name}.md")
    return 0 if table.passed else 1


def _cases(package: str | None):
    if package is None:
        return registered_cases()
    entries = {e.name: e for e in metadata.entry_points(group=GROUP)}
    if package not in entries:
        raise ValueError(f"no verification cases registered for {package!r}; registered: {sorted(entries)}")
    return entries[package].load()()


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "reproduce":
        try:
            return cmd_reproduce(args)
        except (ValueError, RuntimeError) as error:
            print(f"fracrock reproduce: error: {error}", file=sys.stderr)
            return 2
    try:
        cases = _cases(args.package)
    except ValueError as error:
        print(f"fracrock verify: error: {error}", file=sys.stderr)
        return 2
    if not cases:
        print("fracrock verify: error: no verification cases are registered (is the package installed?)",
              file=sys.stderr)
        return 2
    if args.list:
        for case in cases:
            summary = (case.__doc__ or "").strip().splitlines()
            print(f"{case.__module__}.{case.__name__}" + (f"  {summary[0]}" if summary else ""))
        return 0
    return report(cases, args.json)


if __name__ == "__main__":
    sys.exit(main())
