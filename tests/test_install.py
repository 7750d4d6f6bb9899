"""What a user's install holds, read from outside the repository.

Every other test imports this repository's packages (pytest puts its root on the path;
the tutorials' and command-line tests hand their subprocesses the same copy).  This one
runs a fresh interpreter in an empty folder, with no ``PYTHONPATH``, so it finds whatever
``pip install .`` put in the environment: on CI, which installs the package
non-editable, the built distribution itself.  A package left out of setup.cfg's
``packages.find``, a data file left out of ``package_data`` or an entry point naming a
function that moved fails here.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("fracrock", "fracnet", "dem", "fem_check")

PROBE = r"""
import importlib, importlib.metadata as md, json, sys
from pathlib import Path
found = {}
for name in json.loads(sys.argv[1]):
    module = importlib.import_module(name)
    found[name] = str(Path(module.__file__).parent)
entry_points = {}
for group in ("console_scripts", "fracrock.verification", "fracrock.tables"):
    for ep in md.distribution("fracrock").entry_points.select(group=group):
        entry_points[f"{group}:{ep.name}"] = callable(ep.load())
from dem.bench import STANDARD_PACKING, read_packing
width, height, position, radius = read_packing(STANDARD_PACKING)
print(json.dumps(dict(found=found, entry_points=entry_points, packing=[width, height, len(radius)])))
"""


def _subpackages():
    """Every package of this repository, dotted: the folders with an ``__init__.py``."""
    names = []
    for top in PACKAGES:
        for init in (ROOT / top).rglob("__init__.py"):
            if "__pycache__" not in init.parts:
                names.append(".".join(init.parent.relative_to(ROOT).parts))
    return sorted(names)


def test_the_install_holds_every_package_its_data_and_its_entry_points(tmp_path):
    names = _subpackages()
    assert {"dem.lab", "dem.fluid"} <= set(names)  # the walk finds nested packages
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run([sys.executable, "-c", PROBE, json.dumps(names)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    # Each package resolves to a folder holding the same modules as this repository's.
    for name, folder in report["found"].items():
        mine = {p.name for p in (ROOT / Path(*name.split("."))).glob("*.py")}
        installed = {p.name for p in Path(folder).glob("*.py")}
        assert mine <= installed, f"{name}: the install lacks {sorted(mine - installed)}"
    # The bundled 10,000-disc bed (dem/data, package_data) loads from the install.
    width, height, count = report["packing"]
    assert count == 10_000 and width > 0 and height > 0
    # Every console script and plugin entry point names something that exists.
    assert report["entry_points"] and all(report["entry_points"].values()), report["entry_points"]
    assert {"console_scripts:fracrock", "console_scripts:fracnet", "console_scripts:fem_check"} <= set(report["entry_points"])
