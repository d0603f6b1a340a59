"""The flutter search on its default k-grid against the same search on a 400-point grid, wing by wing.

    .venv/bin/python benchmarks/audit.py [paper|calibration|plates] [N]

``paper``: the paper wing on a 5-degree ply-angle grid, 4 sweeps, 3 store combinations, both theories;
``calibration``: N random wings of the calibration's space (seed 2) at 6 conditions; ``plates``: the
graphite-epoxy plate with a 10 % tip store, 5-degree grid, 3 sweeps, 8 and 14 terms. Prints every wing
where the default search (full or reduced) and the dense grid differ (speed 1e-7 or branch), and the count.
"""
import sys
from concurrent.futures import ProcessPoolExecutor

from wingaero.flutter import FlutterSystem
from wingaero.galerkin import Discretization
from wingaero.studies.certificate import audit_wing, audit_wings


def compare(item):
    spec, terms = item
    wing, flow, limit = audit_wing(spec)
    system = FlutterSystem(wing, flow, Discretization(terms))
    points = [system.flutter(limit, pk_check=False, search="full"), system.flutter(limit, pk_check=False),
              system.flutter(limit, points=400, pk_check=False, search="full")]
    return item, [(p.speed, p.mode) for p in points]


def items(kind, n):
    """The audit set's wings (:func:`wingaero.studies.certificate.audit_wings`) at 8 terms; the plates at 8 and 14."""
    wings = audit_wings(kind)[:n] if kind == "calibration" else audit_wings(kind)
    return [(spec, terms) for spec in wings for terms in ((8, 14) if kind == "plates" else (8,))]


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
                print(item, "full", full, "reduced", reduced, "400-point grid", dense, flush=True)
    print(f"{kind}: {len(grid)} wings, {differ} differ from the 400-point grid")
