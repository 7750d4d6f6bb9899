"""Command line, file formats, export and the verification runner."""

import json
import subprocess
import sys

import numpy as np
import pytest

from fracnet import gallery, solve, voronoi_joints
from fracnet.cli import main
from fracnet.io import load_network, plot_network, save_network, write_vtu


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_voronoi_json(capsys):
    code, out, _ = run_cli(capsys, "voronoi", "--size", "0.1", "0.1", "--blocks", "122", "--aperture", "2e-5",
                           "--dp", "2e5", "--viscosity", "1.1e-5", "--seed", "1", "--realizations", "3", "--json")
    data = json.loads(out)
    assert code == 0 and len(data["Q"]) == 3
    assert data["Q_mean"] == pytest.approx(np.mean(data["Q"]))
    # k from Darcy on the mean flow: k = Q mu L / (A dP) for this square sample.
    assert data["k_mean"] == pytest.approx(data["Q_mean"] * 1.1e-5 / 2e5, rel=1e-12)
    assert data["balance_max"] < 1e-8 and data["n_nodes"] > 200 and data["n_edges"] > 300
    # The paper's Table 3 value for N = 122 is 1.06e-3 m^2/s; this code is within 10 %.
    assert data["Q_mean"] == pytest.approx(1.06e-3, rel=0.10)


@pytest.mark.parametrize("suffix", [".npz", ".vtu"])
def test_solve_file(tmp_path, capsys, suffix):
    net = gallery.lattice(12, 8, spacing=0.01)
    path = tmp_path / f"net{suffix}"
    save_network(net, path)
    code, out, _ = run_cli(capsys, "solve", str(path), "--direction", "y", "--dp", "1e5", "--viscosity", "1e-3", "--json")
    data = json.loads(out)
    c = (1e-4) ** 3 / (12e-3 * 0.01)
    assert code == 0 and data["Q_in"] == pytest.approx(12 * c * 1e5 / 7, rel=1e-10)
    assert data["Q_out"] == pytest.approx(data["Q_in"], rel=1e-10)
    assert set(data["seconds"]) == {"assemble", "setup", "solve", "total"}
    assert data["n_isolated"] == 0 and data["solver"] == "direct"


def test_dfn_then_solve(tmp_path, capsys):
    path = tmp_path / "dfn.npz"
    code, out, _ = run_cli(capsys, "dfn", "--size", "1", "1", "--seed", "3", "-o", str(path), "--json")
    assert code == 0 and path.exists()
    code, out, _ = run_cli(capsys, "solve", str(path), "--solver", "amg", "--json")
    assert code == 0 and json.loads(out)["balance"] < 1e-8 and json.loads(out)["converged"] is True


def test_errors_are_messages_not_tracebacks(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, nodes=np.zeros((2, 2)), edges=np.array([[0, 1]]), aperture=np.array([-1.0]))
    for argv in (["solve", str(tmp_path / "missing.npz")], ["solve", str(bad)],
                 ["voronoi", "--blocks", "1"], ["dfn", "--set", "intensity=-1,length=1", "-o", str(tmp_path / "x.npz")]):
        proc = subprocess.run([sys.executable, "-m", "fracnet", *argv], capture_output=True, text=True)
        assert proc.returncode == 2, argv
        assert "Traceback" not in proc.stderr and "error:" in proc.stderr


def test_vtu_round_trip_and_picture(tmp_path):
    net = voronoi_joints(0.1, 0.1, blocks=50, seed=0)
    result = solve(net, {"left": 1.0, "right": 0.0})
    write_vtu(net, tmp_path / "flow.vtu", result)
    back = load_network(tmp_path / "flow.vtu")
    np.testing.assert_allclose(back.nodes, net.nodes)
    np.testing.assert_allclose(back.aperture, net.aperture)
    import meshio

    mesh = meshio.read(tmp_path / "flow.vtu")
    np.testing.assert_allclose(mesh.cell_data["flux"][0], result.flux)
    image = plot_network(net, result, filename=tmp_path / "flow.png", window_size=(300, 300))
    assert image.shape[:2] == (300, 300) and (tmp_path / "flow.png").stat().st_size > 1000
    assert image.std() > 0  # something was drawn




def test_solve_command_loads_no_compiler_or_optimiser(tmp_path):
    """``python -m fracnet solve`` imports only what a steady solve needs: numba alone
    costs ~0.5 s of CPU to import (more than the solve of a 1e5-edge network), and
    scipy.optimize and scipy.spatial are for other commands."""
    path = tmp_path / "net.npz"
    save_network(gallery.lattice(6, 5).boundary_sets(), path)
    code = ("import sys, runpy; sys.argv = ['fracnet', 'solve', sys.argv[1], '--json']\n"
            "try:\n    runpy.run_module('fracnet', run_name='__main__')\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('numba', 'scipy.optimize', 'scipy.spatial') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert proc.stdout.strip().splitlines()[-1] == "[]"


def _recording_mallopt(monkeypatch):
    """``ctypes.CDLL(None).mallopt`` replaced by one that records its calls and
    changes nothing, on Linux as far as fracnet.memory can tell."""
    import ctypes
    import types

    calls, real = [], ctypes.CDLL
    fake = types.SimpleNamespace(mallopt=lambda *a: calls.append(a) or 1)
    # Only the process's own symbols are faked: numba's llvmlite loads its library too.
    monkeypatch.setattr(ctypes, "CDLL", lambda name, *a, **k: fake if name is None else real(name, *a, **k))
    monkeypatch.setattr(sys, "platform", "linux")
    return calls


def test_solve_keeps_freed_memory_only_as_the_process_entry(tmp_path, capsys, monkeypatch):
    """``main([...])`` called from Python (tests, a user's program) leaves the caller's
    malloc settings alone, since they are process-wide and cannot be undone; run as a
    program (``python -m fracnet``, or the ``fracnet`` console script: ``main()`` on
    ``sys.argv``) ``solve`` sets the mmap threshold first, then the trim threshold."""
    import runpy

    path = tmp_path / "net.npz"
    save_network(gallery.lattice(6, 5), path)
    calls = _recording_mallopt(monkeypatch)
    code, out, _ = run_cli(capsys, "solve", str(path), "--json")
    assert code == 0 and json.loads(out)["converged"] and calls == []
    monkeypatch.setattr(sys, "argv", ["fracnet", "solve", str(path), "--json"])
    assert main() == 0 and [param for param, _ in calls] == [-3, -1]  # the console script
    calls.clear()
    with pytest.raises(SystemExit) as exit_:
        runpy.run_module("fracnet", run_name="__main__")
    assert exit_.value.code == 0 and [param for param, _ in calls] == [-3, -1]
    calls.clear()
    monkeypatch.setattr(sys, "argv", ["fracnet", "voronoi", "--blocks", "1"])  # bad input: quick
    assert main() == 2 and calls == []  # other commands: not asked for
    capsys.readouterr()
