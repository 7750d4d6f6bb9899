"""`fracrock reproduce`: tables of the papers in one command."""

import json

import pytest

import fracrock.reproduce as reproduce_module
from fracrock.cli import main
from fracrock.reproduce import Row, Table


def test_list_names_the_paper_tables(capsys):
    assert main(["reproduce", "--list"]) == 0
    out = capsys.readouterr().out
    for name in ("paper1-table3", "paper1-table4", "paper2-table2", "paper2-table4", "paper2-field", "paper2-breakdown",
                 "paper3-shear", "paper4-lame"):
        assert name in out


def test_paper1_table4_fast_json_and_markdown(tmp_path, capsys):
    assert main(["reproduce", "paper1-table4", "--fast", "--workers", "1", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["name"] == "paper1-table4" and out["engine"] == "serial" and out["workers"] == 1
    assert set(out["rows"][0]) == {"quantity", "paper", "theory", "this_code", "rel_error", "tolerance", "pass"}
    assert all(row["pass"] for row in out["rows"])
    # Steady flow is linear in dP and every conductance goes as a^3: exact ratios.
    assert out["rows"][0]["this_code"] == pytest.approx(8.0, rel=1e-12)
    text = (tmp_path / "paper1-table4.md").read_text()
    assert "| quantity | paper | theory | this code |" in text and "fracrock reproduce paper1-table4" in text


def test_a_failing_row_gives_exit_1_and_bad_names_exit_2(monkeypatch, tmp_path, capsys):
    def wrong(fast, workers, scheduler, out):
        return Table("wrong", "a table that disagrees", [Row("Q", 1.0, None, 1.5, 0.1), Row("shown", 2.0, None, 9.0)])

    monkeypatch.setattr(reproduce_module, "registered_tables", lambda group=None: {"wrong": wrong})
    assert main(["reproduce", "wrong", "--out", str(tmp_path)]) == 1
    assert "FAIL" in capsys.readouterr().out
    assert main(["reproduce", "nosuch", "--out", str(tmp_path)]) == 2
    assert "no reproducible table 'nosuch'" in capsys.readouterr().err
    assert main(["reproduce", "wrong", "--workers", "0", "--out", str(tmp_path)]) == 2


def test_row_checks_against_theory_first():
    assert Row("x", paper=10.0, theory=8.0, this_code=8.0, tolerance=1e-9).passed
    assert not Row("x", paper=8.0, theory=10.0, this_code=8.0, tolerance=1e-3).passed
    assert Row("x", paper=1.0, theory=None, this_code=5.0).passed is None  # shown, not checked


def test_paper4_lame_table_passes(tmp_path, capsys):
    assert main(["reproduce", "paper4-lame", "--fast", "--out", str(tmp_path), "--json"]) == 0
    rows = {row["quantity"]: row for row in json.loads(capsys.readouterr().out)["rows"]}
    row = rows["hoop stress at r_i / outer pressure"]
    assert row["theory"] == pytest.approx(2 * 0.0189**2 / (0.0189**2 - 0.01065**2)) and row["pass"]


def test_a_table_shorter_than_a_cluster_start_runs_serially_and_says_why(monkeypatch, tmp_path, capsys):
    import fracrock.sweep as sweep_module

    monkeypatch.setattr(sweep_module, "_running", lambda n_workers: False)  # as in a fresh process
    monkeypatch.setattr(sweep_module.os, "cpu_count", lambda: 4)
    assert main(["reproduce", "paper1-table4", "--fast", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "serial, 1 worker(s) (ran serially: " in out and "pays back only on runs of" in out


def test_a_table_without_a_sweep_gives_no_reason_for_running_serially(tmp_path, capsys):
    assert main(["reproduce", "paper4-lame", "--fast", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "serial, 1 worker(s), " in out and "pays back" not in out


def test_a_short_sweep_warning_becomes_one_note_line(monkeypatch, tmp_path, capsys):
    import warnings

    from fracrock.sweep import ShortSweepWarning

    def short(fast, workers, scheduler, out):
        warnings.warn("3 runs predicted at 0.01 s of CPU in all", ShortSweepWarning)
        return Table("short", "a short table", [Row("Q", 1.0, None, 1.0, 0.1)], engine="dask.distributed", workers=2)

    monkeypatch.setattr(reproduce_module, "registered_tables", lambda group=None: {"short": short})
    assert main(["reproduce", "short", "--workers", "2", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert err == "fracrock reproduce: note: 3 runs predicted at 0.01 s of CPU in all\n"
