"""Reproducible tables: one command per table or figure of the four papers.

A package registers its tables under the entry-point group ``fracrock.tables``
(``setup.cfg``): the entry point is a callable returning ``{name: function}``, and each
function ``function(fast, workers, scheduler, out) -> Table`` computes one table (its
runs through :func:`fracrock.sweep.sweep`, so they go to a dask cluster when asked) and
draws its figures into the folder ``out``.  ``fracrock reproduce NAME`` runs it, prints
"quantity / paper / theory / this code / rel. error / tolerance / pass", writes the
table as Markdown next to its figures, and exits non-zero when a row fails.  The
tutorials call the same functions, so a notebook and the command never disagree.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Callable

__all__ = ["Row", "Table", "registered_tables", "reproduce", "format_rows", "markdown"]

#: The entry-point group that packages register their tables in.
GROUP = "fracrock.tables"


@dataclass(frozen=True)
class Row:
    """One compared quantity.

    ``this_code`` is checked against ``theory`` when there is one, else against
    ``paper``: it passes when ``|this_code - reference| <= tolerance |reference| +
    absolute``.  A row without a tolerance is shown, not checked (``passed`` is None):
    a number the paper gives that this code cannot be held to, said so in ``note``.
    """

    quantity: str
    paper: float | None
    theory: float | None
    this_code: float
    tolerance: float | None = None
    absolute: float = 0.0
    note: str = ""

    @property
    def reference(self) -> float | None:
        return self.theory if self.theory is not None else self.paper

    @property
    def rel_error(self) -> float | None:
        ref = self.reference
        if ref is None or ref == 0:
            return None
        return abs(self.this_code - ref) / abs(ref)

    @property
    def passed(self) -> bool | None:
        ref = self.reference
        if self.tolerance is None or ref is None:
            return None
        return bool(abs(self.this_code - ref) <= self.tolerance * abs(ref) + self.absolute)

    def as_dict(self) -> dict:
        return dict(quantity=self.quantity, paper=self.paper, theory=self.theory, this_code=self.this_code,
                    rel_error=self.rel_error, tolerance=self.tolerance, **{"pass": self.passed})


@dataclass
class Table:
    """A computed table: rows, the figures drawn (paths), how it was run (``engine``,
    ``workers``, and ``engine_note``: why it ran so when that is not what was asked,
    the sweep's :attr:`fracrock.sweep.SweepResult.note`)."""

    name: str
    title: str
    rows: list[Row]
    figures: list[Path] = field(default_factory=list)
    notes: str = ""
    engine: str = "serial"
    workers: int = 1
    engine_note: str = ""

    @property
    def passed(self) -> bool:
        return all(row.passed is not False for row in self.rows)


def registered_tables(group: str = GROUP) -> dict[str, Callable]:
    """``{name: function}`` of every table the installed packages register."""
    tables = {}
    for entry in sorted(metadata.entry_points(group=group), key=lambda e: e.name):
        tables.update(entry.load()())
    return tables


def _number(value) -> str:
    return "-" if value is None else f"{value:.4g}"


def format_rows(rows: list[Row]) -> list[list[str]]:
    """Rows as text cells: quantity, paper, theory, this code, rel. error, tolerance, pass."""
    cells = []
    for row in rows:
        verdict = {True: "pass", False: "FAIL", None: "-"}[row.passed]
        tolerance = "-" if row.tolerance is None else f"{row.tolerance:.2g}"
        if row.absolute:
            tolerance += f" + {row.absolute:.2g} abs"
        rel = "-" if row.rel_error is None else f"{row.rel_error:.2e}"
        cells.append([row.quantity, _number(row.paper), _number(row.theory), _number(row.this_code), rel,
                      tolerance, verdict])
    return cells


HEADER = ["quantity", "paper", "theory", "this code", "rel. error", "tolerance", "pass"]


def plain_text(table: Table) -> str:
    cells = format_rows(table.rows)
    widths = [max(len(r[i]) for r in cells + [HEADER]) for i in range(len(HEADER))]

    def line(row):
        return "  ".join(v.ljust(w) for v, w in zip(row, widths))

    return "\n".join([table.title, line(HEADER), line(["-" * w for w in widths])] + [line(r) for r in cells])


def markdown(table: Table, seconds: float) -> str:
    """The table as Markdown (readable on GitHub), with its figures and notes."""
    lines = [f"# {table.name}: {table.title}", "", "| " + " | ".join(HEADER) + " |",
             "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in format_rows(table.rows)]
    notes = [row for row in table.rows if row.note]
    if notes:
        lines += [""] + [f"* {row.quantity}: {row.note}" for row in notes]
    if table.notes:
        lines += ["", table.notes]
    lines += ["", f"Computed by `fracrock reproduce {table.name}` ({table.engine}, {table.workers} worker(s), "
              f"{seconds:.1f} s)."]
    lines += [f"\n![{figure.stem}]({figure.name})" for figure in table.figures]
    return "\n".join(lines) + "\n"


def reproduce(name: str, fast: bool = False, workers: int | None = None, scheduler: str | None = None,
              out=None) -> tuple[Table, float]:
    """Compute the table ``name`` and write ``out/NAME.md`` with its figures.

    Returns the table and the seconds it took.  ``out`` defaults to ``reproduced/``
    in the current folder.
    """
    tables = registered_tables()
    if name not in tables:
        raise ValueError(f"no reproducible table {name!r}; available: {sorted(tables)}")
    out = Path(out if out is not None else "reproduced")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    table = tables[name](fast=fast, workers=workers, scheduler=scheduler, out=out)
    seconds = time.perf_counter() - t0
    (out / f"{name}.md").write_text(markdown(table, seconds))
    return table, seconds


def as_json(table: Table, seconds: float) -> str:
    return json.dumps(dict(name=table.name, rows=[r.as_dict() for r in table.rows], engine=table.engine,
                           workers=table.workers, seconds=seconds), indent=1)
