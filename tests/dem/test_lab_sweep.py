"""Lab tests as a sweep: the same figures as a direct call, materials as parameters."""

import pytest

from dem.lab import lab_sweep, material_fields, material_from_fields, run_lab_test
from dem.materials import COAL, GRANITE


def test_material_fields_round_trip():
    for material in (COAL, GRANITE.scaled(n=300, rate=3, cohesion=1e7)):
        assert material_from_fields(material_fields(material)) == material


def test_a_lab_sweep_gives_the_figures_of_a_direct_call(tmp_path):
    small = COAL.scaled(n=120)
    job = dict(test="brazilian", material=small, n=120, fast=True, seed=1)
    direct = run_lab_test("brazilian", small, n=120, fast=True, seed=1)
    swept = lab_sweep([job], record=tmp_path / "runs.jsonl", workers=1)
    assert swept.engine == "serial"
    result = swept.results[0]
    assert result["tensile_strength"] == direct["tensile_strength"] > 0
    assert result["cracks"] == direct["cracks"] and result["particles"] == direct["particles"]
    again = lab_sweep([job], record=tmp_path / "runs.jsonl", workers=1)
    assert again.resumed == 1 and again.results == swept.results


def test_an_older_procedure_is_refused():
    from dem.lab import PROCEDURE_VERSION, lab_run

    with pytest.raises(ValueError, match="procedure version"):
        lab_run("uniaxial", material_fields(COAL), procedure=PROCEDURE_VERSION - 1)


def test_curves_come_back_as_lists_equal_to_the_result_arrays(tmp_path):
    import json

    import numpy as np

    from dem.export import disc_snapshot

    small = COAL.scaled(n=120)
    kept = run_lab_test("uniaxial", small, n=120, fast=True, seed=2, keep=True, curves=True)
    result, curves = kept["result"], kept["curves"]
    for name in ("axial_strain", "lateral_strain", "axial_stress", "cracks"):
        assert np.array_equal(np.array(curves[name]), getattr(result, name))
    assert kept["discs"] == disc_snapshot(kept["specimen"].sim)
    assert len(kept["discs"]["crack_type"]) == kept["cracks"] and len(kept["discs"]["radius"]) == kept["particles"]
    # A sweep records them: read back from the file, they are the same lists.
    job = dict(test="uniaxial", material=small, n=120, fast=True, seed=2, curves=True)
    lab_sweep([job], record=tmp_path / "runs.jsonl", workers=1)
    again = lab_sweep([job], record=tmp_path / "runs.jsonl", workers=1)
    assert again.resumed == 1 and again.results[0]["curves"] == json.loads(json.dumps(curves))


def test_lab_cost_ranks_tests_by_discs_times_steps():
    from dem.lab.run import lab_cost

    cost = lambda **job: lab_cost(dict(job, material=material_fields(COAL)))  # noqa: E731
    # The paper's 3006-disc sample at the paper's platen speed against a 600-disc fast one:
    # 5x the discs, 3x slower platens, radii 2.2x smaller (time step): ~34x the work.
    assert 25 < cost(test="uniaxial") / cost(test="uniaxial", fast=True) < 45
    assert cost(test="uniaxial") > cost(test="brazilian") > 0


def test_workers_share_their_packings_through_the_sweep_folder(tmp_path, monkeypatch):
    """A packing made by one worker is read back by another, identical to the last bit
    (dem.lab.specimens, SHARED_FOLDER); outside a cluster nothing is written."""
    import numpy as np

    from dem.lab import specimens

    material = COAL.scaled(n=60)
    w, h = material.uniaxial_size
    monkeypatch.setattr(specimens, "_PACKINGS", {})
    monkeypatch.delenv(specimens.SHARED_FOLDER, raising=False)
    alone = specimens._packing(material, w, h, 0, 1.0)
    monkeypatch.setenv(specimens.SHARED_FOLDER, str(tmp_path))
    monkeypatch.setattr(specimens, "_PACKINGS", {})
    made = specimens._packing(material, w, h, 0, 1.0)   # this "worker" makes it ...
    assert len(list(tmp_path.glob("packing-*.pickle"))) == 1 and not list(tmp_path.glob("*.partial"))
    monkeypatch.setattr(specimens, "_PACKINGS", {})     # ... another one, with nothing in memory,

    def must_not_pack(*args, **kwargs):
        raise AssertionError("the packing was made again")

    monkeypatch.setattr(specimens, "_make_packing", must_not_pack)
    shared = specimens._packing(material, w, h, 0, 1.0)  # reads it
    for sample in (made, shared):
        assert np.array_equal(sample.position, alone.position) and np.array_equal(sample.radius, alone.radius)
        assert sample.porosity == alone.porosity
    with pytest.raises(AssertionError, match="made again"):
        specimens._packing(material, w, h, 1, 1.0)     # another seed is another packing


def test_a_local_cluster_gives_its_workers_a_shared_folder(monkeypatch):
    import os

    from dem.lab.specimens import SHARED_FOLDER
    from fracrock.sweep import SCRATCH_VARIABLE, sweep
    from tests.sweep_functions import environment_variable

    assert SHARED_FOLDER == SCRATCH_VARIABLE  # the name the packings look for is the one the sweep sets
    folder = sweep(environment_variable, [dict(name=SCRATCH_VARIABLE)], workers=2).results[0]["value"]
    assert folder is not None and os.path.isdir(folder)
    monkeypatch.delenv(SCRATCH_VARIABLE, raising=False)
    assert sweep(environment_variable, [dict(name=SCRATCH_VARIABLE)], workers=1).results[0]["value"] is None
