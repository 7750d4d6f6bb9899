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
    env = dict(os.environ, FAST="1", MPLBACKEND="Agg", FIGURES_DIR=str(tmp_path))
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
