"""dem.lab: the virtual laboratory — specimens, test procedures and their records.

Each module is one kind of test, built on the DEM core (:mod:`dem.simulation`) and,
for the tests with water, on the pore fluid (:mod:`dem.fluid`):

* :mod:`~dem.lab.specimens` — bonded rectangular and Brazilian specimens of a material;
* :mod:`~dem.lab.procedures` — uniaxial and biaxial compression, the Brazilian test
  (platens, servo confinement, the figures read from the curves);
* :mod:`~dem.lab.run` — one call per test of a preset material (``run_lab_test``) and
  sweeps of such tests with a record file (``lab_sweep``);
* :mod:`~dem.lab.calibration` — micro-parameters fitted to lab figures (E, nu, UCS,
  tensile strength), each round one lab sweep;
* :mod:`~dem.lab.injection` — injection into a borehole and hydraulic fracturing (paper 2);
* :mod:`~dem.lab.hollow` — a hollow cylinder failed by external fluid pressure (paper 4);
* :mod:`~dem.lab.rough_shear` — direct shear of a rough fracture between two bonded
  blocks, with the permeability along it (paper 3);
* :mod:`~dem.lab.slices` — the same fracture sheared as parallel slices of one rough
  surface, with the flow through its aperture map (flow round the closed spots).

The names of :mod:`~dem.lab.run` are importable from ``dem.lab`` itself
(``from dem.lab import run_lab_test, lab_sweep``).
"""

from .run import (FAST_DISCS, FAST_RATE, PROCEDURE_VERSION, TESTS, lab_run, lab_sweep, material_fields,
                  material_from_fields, run_lab_test, warm_kernels)

__all__ = ["FAST_DISCS", "FAST_RATE", "PROCEDURE_VERSION", "TESTS", "lab_run", "lab_sweep", "material_fields",
           "material_from_fields", "run_lab_test", "warm_kernels"]
