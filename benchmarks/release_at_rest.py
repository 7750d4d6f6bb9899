"""Does releasing the platen specimens until at rest change the lab figures?

    NUMBA_NUM_THREADS=1 python benchmarks/release_at_rest.py [--materials coal granite limestone]
                                                             [--seeds 0 1 2]

For each preset and seed, the uniaxial test (E, nu, UCS) and the Brazilian test
(sigma_t) on the same packing twice: with the fixed release alone
(``RELEASE_STEPS``, as before ``dem.lab.specimens._settle_on_platens``; here
``RELEASE_MAX_STEPS = 0``) and released until at rest (the default).  Sizes and platen
rates as the presets were calibrated (limestone 700 discs 10x, granite 1000 discs 5x;
coal 600 discs 3x, the fast lab test's).  Prints one JSON line per test with both
figures, the change (relative; nu absolute), the steps the settling took and the load.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import dem.lab.specimens as specimens
from dem.lab.run import run_lab_test
from dem.materials import preset

SETTINGS = dict(coal=(600, 3.0), granite=(1000, 5.0), limestone=(700, 10.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--materials", nargs="+", default=list(SETTINGS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    args = parser.parse_args()
    settle_max = specimens.RELEASE_MAX_STEPS
    for name in args.materials:
        n, rate = SETTINGS[name]
        material = preset(name).scaled(rate=rate)
        for seed in args.seeds:
            for test, keys in (("uniaxial", ("E", "nu", "ucs")), ("brazilian", ("tensile_strength",))):
                figures = {}
                for variant, max_steps in (("fixed", 0), ("at_rest", settle_max)):
                    specimens.RELEASE_MAX_STEPS = max_steps
                    c0 = time.process_time()
                    try:
                        r = run_lab_test(test, material, n=n, seed=seed)
                    finally:
                        specimens.RELEASE_MAX_STEPS = settle_max
                    figures[variant] = {k: float(r[k]) for k in keys} | dict(cpu=time.process_time() - c0)
                change = {k: figures["at_rest"][k] - figures["fixed"][k] if k == "nu"
                          else figures["at_rest"][k] / figures["fixed"][k] - 1 for k in keys}
                print(json.dumps(dict(material=name, n=n, rate=rate, seed=seed, test=test, **figures, change=change,
                                      load=os.getloadavg()[0])), flush=True)


if __name__ == "__main__":
    main()
