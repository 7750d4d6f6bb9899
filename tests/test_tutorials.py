"""Every tutorial runs in fast mode and its check cell passes (a failed assert fails it)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

TUTORIALS = sorted((Path(__file__).resolve().parents[1] / "tutorials").glob("[0-9][0-9]_*.py"))


def test_there_are_tutorials():
    assert len(TUTORIALS) >= 3


@pytest.mark.parametrize("path", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs_fast(path, tmp_path):
    # The tutorial imports this repository's packages, the copy every other test checks
    # (from its own folder it would import the installed copy): one numba cache serves
    # both, so CI compiles the kernels once, not once per copy.
    root = str(path.parents[1])
    env = dict(os.environ, FAST="1", MPLBACKEND="Agg", FIGURES_DIR=str(tmp_path),
               PYTHONPATH=os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, path.name], cwd=path.parent, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "all checks passed" in proc.stdout
    assert any(tmp_path.iterdir()), "the tutorial drew no figure"


def test_tutorials_are_jupytext_notebooks():
    import jupytext

    for path in TUTORIALS:
        notebook = jupytext.read(path)
        kinds = {cell.cell_type for cell in notebook.cells}
        assert kinds == {"markdown", "code"}, path.name
        assert notebook.cells[0].cell_type == "markdown" and notebook.cells[0].source.startswith("# ")


def test_tutorials_stand_alone():
    """A user has the repository only: no tutorial may send readers to the project's notes."""
    tools = TUTORIALS[0].parent / "tutorial_tools.py"
    for path in TUTORIALS + [tools]:
        text = path.read_text()
        for outside in ("shared/", "/work/", "papers/0"):
            assert outside not in text, f"{path.name} points to {outside!r}"


PAPER_TITLES = {
    "1": "Discrete Element Numerical Simulation Method for Permeability Stress Sensitivity of "
         "Persistent Fractured Coal Samples",
    "2": "Simulation of hydraulic fracturing using particle flow method and application in a coal mine",
    "3": "Experimental and Numerical Investigations of the Dynamic Permeability Evolution of a Fracture in "
         "Granite During Shearing Under Different Normal Stress Conditions",
    "4": "Modelling of hydraulic fracturing process by coupled discrete element and fluid dynamic methods",
}


def test_tutorials_cite_their_papers_by_title():
    """Every paper a tutorial's first cell refers to ("paper 2") is named there by its title."""
    import re

    import jupytext

    for path in TUTORIALS:
        first = " ".join(jupytext.read(path).cells[0].source.split())
        for number in set(re.findall(r"[Pp]aper (\d)", first)):
            assert PAPER_TITLES[number] in first, f"{path.name}: paper {number} is not cited by title"
