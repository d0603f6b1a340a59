"""The flutter search on its default k-grid against the same search on a 400-point grid, wing by wing.

    .venv/bin/python benchmarks/audit.py [paper|calibration|plates] [N]

``paper``: the paper wing on a 5-degree ply-angle grid, 4 sweeps, 3 store combinations, both theories;
``calibration``: N random wings of the calibration's space (seed 2) at 6 conditions; ``plates``: the
graphite-epoxy plate with a 10 % tip store, 5-degree grid, 3 sweeps, 8 and 14 terms. Prints every wing
where the default search (full or reduced) and the dense grid differ (speed 1e-7 or branch), and the count.
"""
import itertools
import random
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from wingaero.cases import assign, parse_case
from wingaero.flutter import FlutterSystem
from wingaero.galerkin import Discretization
from wingaero.paper import load_paper_case
from wingaero.studies.calibration import UNKNOWNS, paper_case
from wingaero.studies.numerical import plate_with_tip_store

CONDITIONS = [(0.0, "clean", True), (0.0, "clean", False), (0.0, "tip store", True), (45.0, "tip store", True),
              (-30.0, "clean", True), (30.0, "wing and tip stores", True)]


def _system(item):
    kind, spec, terms = item
    if kind == "plates":
        phi, sweep = spec
        case = parse_case(assign(plate_with_tip_store(phi), "geometry.sweep", sweep))
        return FlutterSystem(case.wing, case.flow, Discretization(terms)), case.max_speed
    point, phi, sweep, configuration, shear = spec
    case = paper_case(point) if point else load_paper_case()
    return FlutterSystem(case.wing(phi, sweep, configuration, shear=shear), case.flow, Discretization(terms)), case.max_speed


def compare(item):
    system, limit = _system(item)
    points = [system.flutter(limit, pk_check=False, search="full"), system.flutter(limit, pk_check=False),
              system.flutter(limit, points=400, pk_check=False, search="full")]
    return item, [(p.speed, p.mode) for p in points]


def items(kind, n):
    if kind == "paper":
        return [("paper", (None, float(p), s, c, t), 8) for p, s, c, t in itertools.product(
            np.arange(-90.0, 90.1, 5.0), (0.0, 15.0, 30.0, 45.0), ("clean", "tip store", "wing and tip stores"), (True, False))]
    if kind == "plates":
        return [("plates", (float(p), s), n) for p, s, n in itertools.product(np.arange(-90.0, 90.1, 5.0), (-30.0, 0.0, 30.0), (8, 14))]
    rng = random.Random(2)
    return [("calibration", ({k: rng.choice(list(u.grid)) for k, u in UNKNOWNS.items()},
                             float(rng.choice(np.arange(-90.0, 90.1, 5.0))), *rng.choice(CONDITIONS)), 8) for _ in range(n)]


def same(a, b):
    return (a[0] is None and b[0] is None) or (a[0] is not None and b[0] is not None and abs(a[0] / b[0] - 1) < 1e-7
                                               and a[1] == b[1])


if __name__ == "__main__":
    kind = sys.argv[1] if sys.argv[1:] else "paper"
    grid = items(kind, int(sys.argv[2]) if sys.argv[2:] else 1500)
    differ = 0
    with ProcessPoolExecutor(2) as pool:
        for item, (full, reduced, dense) in pool.map(compare, grid, chunksize=4):
            if not (same(full, dense) and same(reduced, dense)):
                differ += 1
                print(item[:2], "full", full, "reduced", reduced, "400-point grid", dense, flush=True)
    print(f"{kind}: {len(grid)} wings, {differ} differ from the 400-point grid")
