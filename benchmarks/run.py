"""Benchmarks: the cost of a flutter point against one complex eigen-solve, sweep costs and scaling.

Run with `make benchmarks` (or `.venv/bin/python benchmarks/run.py`); the numbers are
recorded by hand in benchmarks/README.md, never asserted in tests.
"""
import os
import platform
import time

#: the solver's stages a LAPACK call is counted under (:func:`stages`): the first of these on its call stack
STAGES = ("modal_sweep", "k_sweep", "modal_root", "k_root", "hump", "flutter_near", "pk_flutter", "estimated_errors",
          "divergence_pressure", "__init__")


def stages():
    """The time a point of ``points``' 37-angle ply sweep spends inside LAPACK (numpy's and SciPy's eig, eigh, solve,
    inv, LU and null-space calls, their wrappers included), by the solver's stage (:data:`STAGES`, the first on the
    call stack): what the point would still cost with no Python around them."""
    import collections
    import traceback
    import scipy.linalg
    eig = min(eig_reference() for _ in range(5))
    whole, points = min(_sweep_point() for _ in range(3))
    spent = collections.Counter()

    def timed(module, name):
        solver = getattr(module, name)

        def call(*args, **kwargs):
            t = time.perf_counter()
            out = solver(*args, **kwargs)
            t = time.perf_counter() - t
            names = {frame.name for frame in traceback.extract_stack()}
            spent[next((s for s in STAGES if s in names), "other")] += t
            return out
        setattr(module, name, call)
    for name in ("eig", "eigh", "solve", "inv"):
        timed(np.linalg, name)
    for name in ("eig", "eigh", "lu_factor", "lu_solve", "null_space"):
        timed(scipy.linalg, name)
    _sweep_point()
    inside = sum(spent.values()) / points
    print(f"one complex 16 x 16 eig: {1e6 * eig:.0f} us; a point of the sweep: {1e3 * whole:.2f} ms = "
          f"{whole / eig:.0f} eigen-solves, of them inside LAPACK {1e3 * inside:.2f} ms = {inside / eig:.0f} "
          f"({100 * inside / whole:.0f} %)")
    for stage, t in spent.most_common():
        print(f"  {stage}: {1e3 * t / points:.2f} ms = {t / points / eig:.1f} eigen-solves")


if __name__ == "__main__":  # one BLAS thread, as the command line runs (the eig-ratio method)
    for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_variable, "1")

import numpy as np

from wingaero.flutter import FlutterSystem
from wingaero.galerkin import Discretization
from wingaero.paper import load_paper_case
from wingaero.convergence import certified_analysis
from wingaero.engine import Engine
from wingaero.studies import goland_wing
from wingaero.studies.common import _flutter, along_ply_angle, continued_map, ply_angles
from wingaero.aerodynamics import Flow


def best(fn, repeat=7, number=1):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t) / number)
    return min(times)


def flutter_point_cost(name, system, vmax):
    n = system.K.shape[0]
    A = system.K + 1j * system.M
    eig = best(lambda: np.linalg.eig(A), number=50)
    point = best(lambda: system.flutter(vmax), number=5)
    k_only = best(lambda: system.flutter(vmax, pk_check=False), number=5)
    r = system.flutter(vmax)
    print(f"{name}: reduced size {n}; one complex eig {1e6 * eig:.0f} us; flutter point {1e3 * point:.2f} ms "
          f"= {point / eig:.0f} eigen-solves ({r.evaluations} k-method solves); without the p-k check "
          f"{1e3 * k_only:.2f} ms = {k_only / eig:.0f}")


def main():
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    flutter_point_cost("Goland, 8 terms", FlutterSystem(goland_wing(), Flow(), Discretization(8)), 400.0)
    case = load_paper_case()
    vmax = case.max_speed
    flutter_point_cost("paper wing phi=30, 8 terms, shear",
                       FlutterSystem(case.wing(30.0), case.flow, Discretization(8)), vmax)
    for conf in ("clean", "tip store", "wing and tip stores"):
        wing = case.wing(30.0, 0.0, conf)
        r = certified_analysis(wing, case.flow, vmax, ("flutter",), pk_check=False)
        t = best(lambda: certified_analysis(wing, case.flow, vmax, ("flutter",), pk_check=False), 3)
        print(f"certified flutter point (paper wing phi=30, {conf}): {1e3 * t:.1f} ms, {r.discretization.terms} terms, "
              f"estimated error {r.worst:.1e}")

    print("cost against Galerkin terms (paper wing, phi = 30, shear):")
    for n in (4, 6, 8, 12, 16):
        s = FlutterSystem(case.wing(30.0), case.flow, Discretization(n))
        print(f"  terms {n:2d}: reduced size {s.K.shape[0]:2d}, flutter point {1e3 * best(lambda: s.flutter(vmax), 3):.1f} ms")

    angles = ply_angles(False)
    grid = [(case, p, 0.0, "clean", True) for p in angles]
    t = time.perf_counter()
    continued_map(Engine(1), _flutter, grid, None, along_ply_angle)
    print(f"181-ply-angle certified flutter sweep (a study's continued map), 1 process: {time.perf_counter() - t:.1f} s")
    big = [(case, p, s, "clean", True) for p in angles for s in (0.0, 15.0, 30.0, 45.0)]
    times = {}
    for jobs in (1, 2):
        t = time.perf_counter()
        continued_map(Engine(jobs), _flutter, big, None, along_ply_angle)
        times[jobs] = time.perf_counter() - t
        print(f"724-point flutter sweep (181 ply angles x 4 sweeps), {jobs} process(es): {times[jobs]:.1f} s")
    print(f"  parallel speed-up on 2 cores: {times[1] / times[2]:.2f}")
    for size in (45, 91, 181):
        sub = grid[:: 181 // size][:size]
        t = time.perf_counter()
        continued_map(Engine(1), _flutter, sub, None, along_ply_angle)
        print(f"  sweep of {len(sub)} points, 1 process: {time.perf_counter() - t:.2f} s")


def sweeps():
    """wingaero sweep of the plate wing with a tip store: points per second on 1 and 2 processes and on a
    2-worker Dask LocalCluster, 181 ply angles and 181 ply angles x 45 sweep angles."""
    from wingaero.cases import read_case_data
    from wingaero.engine import open_engine
    from wingaero.sweep import parse_vary, sweep
    data = read_case_data("graphite-epoxy-plate")
    data["stores"] = [{"position": 1.0, "mass_ratio": 0.1, "cg_offset": -0.4, "radius_of_gyration": 0.25}]
    ply = [parse_vary("section.plies.0.angle=-90:90:1", data)]
    grid = ply + [parse_vary("geometry.sweep=-44:44:2", data)]
    for label, varies, engines in (("181 points", ply, ((1, None), (2, None), (2, "local"))),
                                   ("181 x 45 points", grid, ((2, None),))):
        for jobs, dask in engines:
            with open_engine(jobs, dask) as engine:
                t = time.perf_counter()
                ds = sweep(data, varies, engine)
                t = time.perf_counter() - t
            n = ds.flutter_speed.size
            where = f"{jobs} processes" if dask is None else f"a {jobs}-worker LocalCluster"
            print(f"sweep, {label}, {where}: {t:.1f} s = {n / t:.1f} points/s ({1e3 * t / n:.1f} ms a point); "
                  f"{int(ds.has_flutter.sum())} flutter, largest error {float(ds.discretization_error.max()):.1e}")


def two_ply_map(row_step=1.0, jobs=2):
    """The two-ply tailoring map of the paper wing (``wingaero.tailor.design_map``), four store configurations, on
    ``jobs`` processes: the second ply's angle -90:90 every degree (the continued axis), the first's every
    ``row_step`` degrees (1: the whole 181 x 181 map; 4: every fourth row, a quarter of it). Its wall time, and the
    whole map's at the same cost a point."""
    from wingaero.cases import read_case_data
    from wingaero.paper import CASE_FILE
    from wingaero.studies.tailoring import laminate
    from wingaero.tailor import design_map
    rows, angles = np.arange(-90.0, 90.0 + 1e-9, row_step), np.arange(-90.0, 90.0 + 1e-9, 1.0)
    varies = [("section.plies.0.angle", rows), ("section.plies.1.angle", angles)]
    t = time.perf_counter()
    ds = design_map(laminate(read_case_data(CASE_FILE), 2), varies, Engine(jobs))
    t = time.perf_counter() - t
    n = ds.flutter_speed.size
    print(f"two-ply map, {rows.size} x {angles.size} designs x {ds.configuration.size} configurations = {n} certified "
          f"points, {jobs} processes: {t:.0f} s ({1e3 * t * jobs / n:.1f} ms of one core a point; the 181 x 181 map at "
          f"that cost: {t * 181 / rows.size / 60:.1f} min); largest error {float(ds.discretization_error.max()):.1e}")


def eig_reference(repeat=7, number=200):
    """The best time of one numpy.linalg.eig of a random complex 16 x 16 matrix [s]: the unit of the point costs."""
    rng = np.random.default_rng(0)
    A = rng.standard_normal((16, 16)) + 1j * rng.standard_normal((16, 16))
    return best(lambda: np.linalg.eig(A), repeat, number)


def _plate_with_tip_store():
    from wingaero.studies.numerical import plate_with_tip_store
    return plate_with_tip_store()


def _sweep_point():
    """The time of a point of a 37-angle ply sweep of the plate with a 10 % tip store (``wingaero sweep --jobs 1``, in
    process) [s], and the count of points."""
    from wingaero.engine import open_engine
    from wingaero.sweep import parse_vary, sweep
    data = _plate_with_tip_store()
    with open_engine(1, None) as engine:
        t = time.perf_counter()
        ds = sweep(data, [parse_vary("section.plies.0.angle=-90:90:5", data)], engine)
        return (time.perf_counter() - t) / ds.flutter_speed.size, ds.flutter_speed.size


def points(rounds=3):
    """The issue's two costs in complex 16 x 16 eigen-solves timed in the same run (one process, one BLAS thread):
    a certified ``analyze`` point of the plate wing with a 10 % tip store (the median over 9 ply angles of each
    angle's best time) and a point of a 37-angle ply sweep (``wingaero sweep --jobs 1``, in process). Each is
    measured ``rounds`` times, interleaved with the eig reference, and the best round kept (the machine is shared)."""
    import statistics
    from wingaero.analysis import analyze
    from wingaero.cases import assign, parse_case
    data = _plate_with_tip_store()
    cases = [parse_case(assign(data, "section.plies.0.angle", float(a))) for a in np.linspace(-80, 80, 9)]
    eig, point, swept = np.inf, np.inf, np.inf
    for _ in range(rounds):
        eig = min(eig, eig_reference())
        point = min(point, statistics.median(best(lambda: analyze(c), 3) for c in cases))
        swept = min(swept, _sweep_point()[0])
    print(f"one complex 16 x 16 eig: {1e6 * eig:.0f} us")
    print(f"certified analyze point, plate + 10 % tip store, median of 9 ply angles: {1e3 * point:.2f} ms = "
          f"{point / eig:.0f} eigen-solves")
    print(f"point of a 37-angle ply sweep, 1 process: {1e3 * swept:.2f} ms = {swept / eig:.0f} eigen-solves")


def solves(rounds=3):
    """What a point of ``points``' 37-angle ply sweep asks of LAPACK: the eigen-solves, linear solves and
    factorizations by size, counted a point (a batched call counts each of its matrices), the time inside them and
    the point's whole time, measured without the counting. What is neither is Python around them."""
    import collections
    import scipy.linalg
    eig = eig_reference()
    whole, points = min(_sweep_point() for _ in range(rounds))
    calls, spent = collections.Counter(), collections.Counter()

    def counted(module, name):
        solver, label = getattr(module, name), f"{module.__name__.split('.')[0]}.{name}"

        def call(a, *args, **kwargs):
            a = np.asarray(a)
            t = time.perf_counter()
            out = solver(a, *args, **kwargs)
            spent[label, a.shape[-1]] += time.perf_counter() - t
            calls[label, a.shape[-1]] += int(np.prod(a.shape[:-2], initial=1))
            return out
        setattr(module, name, call)
    for name in ("eig", "eigh", "solve", "inv"):
        counted(np.linalg, name)
    for name in ("eig", "eigh", "lu_factor", "null_space"):
        counted(scipy.linalg, name)
    _sweep_point()
    print(f"one complex 16 x 16 eig: {1e6 * eig:.0f} us; a point of the sweep: {1e3 * whole:.2f} ms = "
          f"{whole / eig:.0f} eigen-solves")
    for name in sorted({kind for kind, _ in calls}):
        sizes = sorted(n for kind, n in calls if kind == name)
        if sizes:
            time_in = sum(spent[name, n] for n in sizes) / points
            print(f"  {name}: {sum(calls[name, n] for n in sizes) / points:.1f} a point, {1e3 * time_in:.2f} ms = "
                  f"{time_in / eig:.1f} eigen-solves (" + ", ".join(f"n = {n}: {calls[name, n] / points:.1f} in "
                                                            f"{1e3 * spent[name, n] / points:.2f} ms" for n in sizes) + ")")
    inside = sum(spent.values()) / points
    print(f"  inside LAPACK: {1e3 * inside:.2f} ms = {inside / eig:.0f} eigen-solves a point, "
          f"{100 * inside / whole:.0f} % of the point")


if __name__ == "__main__":
    import sys
    if sys.argv[1:2] == ["map"]:  # benchmarks/run.py map [ROW_STEP]
        two_ply_map(float(sys.argv[2]) if sys.argv[2:] else 1.0)
    else:
        {"sweep": sweeps, "points": points, "solves": solves, "stages": stages}.get(sys.argv[1] if sys.argv[1:] else "", main)()
