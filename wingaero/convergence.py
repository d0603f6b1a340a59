"""Certified results: every number with an estimate of its discretization error, below the tolerance asked.

A discretization of n polynomial terms per field is accepted on its own when the estimated change of every
result to n + ``STEP`` terms (:mod:`wingaero.enrichment`: the next terms' effect, from the solved eigenpairs
and the finer matrices, without solving the finer problem), times :data:`ESTIMATE_GUARD`, is below the
tolerance; that product is the error reported. Otherwise the finer discretization is solved and the two are
compared (the two-level rule): when they agree within the tolerance the finer is reported, with their relative
change as its error, and else the refinement goes on from the finer one. With the element layout
(``solution.elements = "stores"``) the error falls exponentially in the number of terms, so the change from n
to n + STEP terms is a sharp estimate of the error of the result of n terms and a safe (pessimistic) one of the
finer one's. The paper's single polynomial converges only algebraically with a store away from the tip; there
the estimate is honest about the coarse result but can understate the error of the fine one (book,
"Numerical checks").
"""
from dataclasses import dataclass, replace
from typing import Optional
import warnings

import numpy as np

from .flutter import FlutterSystem
from .enrichment import estimated_errors
from .galerkin import MOST_TERMS, Discretization
from .results import ERROR_KEYS, CertifiedAnalysis, Divergence, ErrorEstimate, FlutterPoint
from .static import divergence_pressure, divergence_speed

#: relative agreement asked of two successive discretizations (``solution.tolerance``)
DEFAULT_TOLERANCE = 1e-6
#: polynomial terms per field of the first discretization tried
START_TERMS = 8
#: polynomial terms per field added from one try to the next
STEP = 2
#: the most polynomial terms per field tried
MAX_TERMS = 24
#: the quantities :func:`certified_analysis` can compute
QUANTITIES = ("frequencies", "divergence", "flutter")
#: the error reported of a discretization accepted on its own, ESTIMATE_GUARD times the estimated change of the
#: result to STEP more terms (:mod:`wingaero.enrichment`), which must be within the tolerance. The estimate is
#: sharp, not a bound: the change to the exact solution is larger by the further terms' share (book,
#: "Numerical checks", where its ratio to the true change is measured on the audit sets)
ESTIMATE_GUARD = 3.0
#: a failed level whose every finite guarded error is within NEAR times the tolerance takes one step of STEP terms
#: without the rate (a second estimate, to 2 STEP more terms) to predict more: one step then almost always does (on
#: the audit sets, for 99 % of such levels; benchmarks/README.md), and the rest take one more level, certified alike
NEAR = 10.0
#: the most steps of STEP terms one prediction skips (:func:`predicted_steps`); a poorly resolved level's rate is
#: pessimistic (the error falls faster than geometrically, and its estimates are rough), so a longer jump overshoots.
#: Overshooting costs a little more per level, stopping short a whole level and its estimates: on samples of the
#: audit sets a cap of 4 solved a quarter fewer levels and estimates than 2, and a larger cap none fewer
#: (benchmarks/README.md)
MAX_JUMP = 4


@dataclass(frozen=True, kw_only=True)
class Level:
    """The results of one discretization, before certification (what :func:`certify` compares).

    ``natural_frequencies`` [Hz], ``divergence``, ``flutter``: None when not asked for;
    ``unknowns``: degrees of freedom; ``system``: the reduced matrices they come from.
    """

    natural_frequencies: Optional[np.ndarray] = None
    divergence: Optional[Divergence] = None
    flutter: Optional[FlutterPoint] = None
    unknowns: int
    system: Optional[FlutterSystem] = None

    def numbers(self):
        """Error-estimate field (:class:`wingaero.results.ErrorEstimate`) -> the value it estimates."""
        return numbers(self)


def numbers(result):
    """Error-estimate field (:class:`wingaero.results.ErrorEstimate`) -> the value it estimates, of a :class:`Level`
    or a :class:`~wingaero.results.CertifiedAnalysis`."""
    out = {}
    if result.natural_frequencies is not None:
        out["natural_frequencies"] = result.natural_frequencies
    if result.divergence is not None:
        d = result.divergence
        out.update(divergence_speed=d.speed, divergence_dynamic_pressure=d.dynamic_pressure)
    if result.flutter is not None:
        f = result.flutter
        out.update(flutter_speed=f.speed, flutter_frequency=f.frequency, flutter_reduced_frequency=f.reduced_frequency,
                   flutter_mode=f.mode)
    return out


def relative_change(a, b):
    """Relative difference of two results of the same quantity (arrays elementwise).

    None against None is 0 (both say "does not exist"); None against a number is infinite;
    integers (branch labels) are 0 when equal and infinite otherwise; arrays of unequal
    length are infinite where one lacks an entry.
    """
    if a is None or b is None:
        return 0.0 if a is None and b is None else np.inf
    if isinstance(a, (int, np.integer)):
        return 0.0 if a == b else np.inf
    scalar = np.ndim(a) == 0 and np.ndim(b) == 0
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    n = min(a.size, b.size)
    out = np.full(max(a.size, b.size), np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        change = np.abs(a[:n] - b[:n]) / np.maximum(np.abs(b[:n]), 1e-300)
    out[:n] = np.where(np.isnan(a[:n]) & np.isnan(b[:n]), 0.0, np.where(np.isnan(change), np.inf, change))
    return float(out[0]) if scalar else out


def _certified(level, error, disc, tolerance, converged, certificate="two discretizations"):
    return CertifiedAnalysis(natural_frequencies=level.natural_frequencies, divergence=level.divergence,
                             flutter=level.flutter, error=ErrorEstimate(**error), discretization=disc,
                             unknowns=level.unknowns, tolerance=tolerance, converged=converged, system=level.system,
                             certificate=certificate)


def certify(compute, discretization=None, tolerance=DEFAULT_TOLERANCE, fixed=False, max_terms=MAX_TERMS,
            estimate=None):
    """The :class:`Level` of ``compute(discretization, coarser)`` certified by its error estimates.

    ``coarser`` is the previous, coarser discretization's :class:`Level` (None for the
    first), e.g. for its flutter point to start from. ``fixed``: the results of
    ``discretization`` itself, their error the change to ``STEP`` more terms (both solved).
    Otherwise from ``discretization`` (default ``START_TERMS`` terms, element layout):

    * with ``estimate(level, terms)`` (the estimated changes of the results of ``level`` to ``terms``
      terms, keyed like :func:`numbers`), a level is returned when its error, :data:`ESTIMATE_GUARD`
      times the estimated change to ``STEP`` more terms, is within ``tolerance``; else the next level
      solved is the one its estimates predict (:func:`predicted_steps`; one step on when every finite error is
      within :data:`NEAR` times the tolerance);
    * without, the next level has ``STEP`` more terms;
    * either way, two successive levels that agree within ``tolerance`` return the finer.

    If ``max_terms`` is reached first, the finest, with ``converged = False``.

    Returns
    -------
    wingaero.results.CertifiedAnalysis
    """
    def within(error):
        return all(np.all(np.asarray(e) <= tolerance) for e in error.values())

    disc = discretization or Discretization(START_TERMS)
    level = compute(disc, None)
    if fixed:  # at the most terms allowed, compared with STEP fewer instead
        finer = disc.with_terms(disc.terms + STEP if disc.terms + STEP <= MOST_TERMS else disc.terms - STEP)
        error = changes(level, compute(finer, level))
        return _certified(level, error, disc, tolerance, within(error))
    while True:
        steps = 1
        if estimate is not None:
            change = estimate(level, disc.terms + STEP)
            error = guarded(change)
            if within(error) or disc.terms + STEP > max_terms:
                return _certified(level, error, disc, tolerance, within(error), "estimate")
            # only results without an estimate (no flutter below the limit) fail: one step, to search for them;
            # and one step where every finite estimate is within NEAR of the target: it will almost surely do
            falling = any(np.any(np.isfinite(e) & (np.asarray(e) > NEAR * tolerance)) for e in error.values())
            try:  # the rate: the change to two steps more
                further = (estimate(level, disc.terms + 2 * STEP)
                           if falling and disc.terms + 2 * STEP <= MOST_TERMS else None)
            except ValueError:  # that basis is singular (monomials at high order): no prediction
                further = None
            steps = min(predicted_steps(change, further, tolerance / ESTIMATE_GUARD), MAX_JUMP,
                        (max_terms - disc.terms) // STEP)
        finer = disc.with_terms(disc.terms + steps * STEP)
        finer_level = compute(finer, level)
        error = changes(level, finer_level)
        if within(error) or (estimate is None and finer.terms + STEP > max_terms):
            return _certified(finer_level, error, finer, tolerance, within(error))
        disc, level = finer, finer_level


def guarded(change):
    """The errors reported of a level accepted on its own: :data:`ESTIMATE_GUARD` times its estimated changes to
    ``STEP`` more terms (keyed like :func:`numbers`), rounded up to two digits (:func:`significant`).

    Parameters
    ----------
    change : dict
        Error-estimate field -> estimated relative change [-].

    Returns
    -------
    dict
        The same fields -> reported relative error [-]; a level is accepted when all are within the tolerance.
    """
    return {k: significant(ESTIMATE_GUARD * np.asarray(e)) for k, e in change.items()}


def significant(error, digits=2):
    """``error`` rounded up to ``digits`` significant digits: all an estimate holds, and the same on every
    machine and process count (its last digits are round-off of the eigenvectors it is made of).

    Parameters
    ----------
    error : float or numpy.ndarray
        Relative errors [-] (zero and infinity kept as they are).
    digits : int

    Returns
    -------
    float or numpy.ndarray
    """
    e = np.asarray(error, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = 10.0 ** (np.floor(np.log10(np.where(e > 0, e, 1.0))) - digits + 1)
        out = np.where(np.isfinite(e) & (e > 0), np.ceil(np.round(e / unit, 6)) * unit, e)
    return out if out.ndim else float(out)


def changes(level, finer):
    """The relative change of every result of ``level`` to the ``finer`` level's (keyed like :func:`numbers`)."""
    coarse, fine = level.numbers(), finer.numbers()
    return {k: relative_change(coarse[k], fine[k]) for k in fine}


def predicted_steps(error, further, target):
    r"""How many steps of ``STEP`` terms bring a level's estimated errors within ``target``.

    ``error`` and ``further``: the estimated changes of every result to ``STEP`` and to ``2 STEP`` more terms
    (keyed like :func:`numbers`). Where the error falls geometrically, by :math:`\rho` a step, they are
    :math:`e (1 - \rho)` and :math:`e (1 - \rho^2)`, so :math:`\rho` = ``further / error`` - 1, and the change a
    step after :math:`s` steps is ``error`` :math:`\rho^s`. One step where no rate below 1 shows (``further``
    None, or a result not yet falling); never more than the largest need of any result.
    """
    if further is None:
        return 1
    need = 1
    for key, e in error.items():
        e, f = np.atleast_1d(np.asarray(e, float)), np.atleast_1d(np.asarray(further.get(key, np.inf), float))
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = f[: e.size] / e[: f.size] - 1
            s = np.log(target / e[: f.size]) / np.log(rate)
        s = np.where((e[: f.size] > target) & (rate > 0) & (rate < 1), np.ceil(s), 1)
        need = max(need, int(np.max(s, initial=1)))
    return need


def continued(discretization, previous):
    """Where the refinement of a wing near an already certified one starts (continuation along a sweep).

    ``previous``: the :class:`wingaero.results.CertifiedAnalysis` of a neighbouring wing (None: none). The
    refinement starts at the discretization reported there, the one this wing most likely needs, unless that
    wing's results can only be certified by two solved discretizations: a flutter point absent below the limit
    (never accepted on one level) and the paper's single polynomial (no estimate). There it starts ``STEP`` terms
    below, the coarser of the pair, where this wing's pair most likely starts; without the step down a run of such
    wings would climb ``STEP`` terms a wing. (Elsewhere a two-level certificate comes from an estimate that failed,
    and the finer level reported is where the estimates pointed.) Never below ``discretization`` (default
    ``START_TERMS`` terms, the element layout); from ``discretization`` itself when ``previous`` did not
    converge (its level says nothing of what this wing needs). The result is certified as any other
    (:func:`certify`). It may be finer than a refinement from ``START_TERMS`` would have stopped at; along a block
    of a sweep the levels rise, and fall by ``STEP`` only after such a two-level-only neighbour.

    Returns
    -------
    wingaero.galerkin.Discretization
    """
    disc = discretization or Discretization(START_TERMS)
    if previous is None or not previous.converged:
        return disc
    pair_only = (previous.discretization.elements == "single"
                 or previous.flutter is not None and not previous.flutter.found)
    return disc.with_terms(max(disc.terms, previous.discretization.terms - (STEP if pair_only else 0)))


#: consecutive grid points (of a sweep in C order, so a block may wrap to the next row; of a study along one curve) one
#: worker analyses in turn, each refinement starting from the discretization certified at the point before
#: (:func:`continued`); the first point of a block starts afresh. The blocks are fixed by the grid alone, so a dataset does not depend on how many
#: processes or workers run it, nor on a worker dying (its blocks are recomputed whole, elsewhere)
BLOCK = 8


def blocks(items, size=BLOCK):
    """``items`` cut into consecutive runs of ``size`` (the last may be shorter)."""
    return [items[i:i + size] for i in range(0, len(items), size)]


def in_turn(analyse, items, continuation=True):
    """``[analyse(item, start) for item in items]`` in order, ``start`` the result for the item before (None for
    the first, and for every item without ``continuation``): a block of a sweep, each point continued from the one
    before."""
    out = []
    for item in items:
        out.append(analyse(item, out[-1] if continuation and out else None))
    return out


def in_blocks(analyse, items):
    """:func:`in_turn` over each of the :func:`blocks` of ``items``: a curve continued on one worker, restarting
    every :data:`BLOCK` points as a sweep does, so that its levels rise no further than along a sweep's block."""
    return [out for block in blocks(items) for out in in_turn(analyse, block)]


def analysis(wing, flow, discretization, max_speed, quantities=QUANTITIES, count=8, near=None):
    """Natural frequencies, divergence and flutter of one wing at one discretization (a :class:`Level`).

    Speeds are free-stream speeds [m/s]; a divergence root or flutter onset above
    ``max_speed`` is reported as none. ``near``: a nearby discretization's
    :class:`Level`, whose flutter point is refined locally instead of searched for.
    """
    system = FlutterSystem(wing, flow, discretization)
    out = {}
    if "frequencies" in quantities:
        out["natural_frequencies"] = system.omega_vacuum[:count] / (2 * np.pi)
    if "divergence" in quantities:
        q = divergence_pressure(system.model, flow) if flow.density > 0 else None
        speed = divergence_speed(q, flow.density, wing.sweep_rad)
        below = speed is not None and speed <= max_speed
        out["divergence"] = (Divergence(max_speed=max_speed, speed=speed, dynamic_pressure=q) if below
                             else Divergence(max_speed=max_speed))
    if "flutter" in quantities:
        point = None
        if near is not None and near.flutter.found:
            point = system.flutter_near(near.flutter, max_speed)
        out["flutter"] = point if point is not None else system.flutter(max_speed, pk_check=False)
    return Level(**out, unknowns=system.model.ndof, system=system)


def _with_pk_check(result):
    """``result`` with the p-k flutter speed and frequency found from its flutter point on the same matrices."""
    point, system = result.flutter, result.system
    if not point.found:
        return result
    speed, omega = system.pk_flutter(point.speed, point.angular_frequency, system.neutral_shape(point))
    return replace(result, flutter=replace(point, pk_speed=speed, pk_angular_frequency=omega))


def certified_analysis(wing, flow, max_speed, quantities=QUANTITIES, count=8, discretization=None,
                       tolerance=DEFAULT_TOLERANCE, fixed=False, pk_check=True, warn=True):
    """:func:`analysis` refined until certified to ``tolerance`` (see :func:`certify`).

    A divergence root that still moves by more than the tolerance at the finest
    discretization is not a result: it is reported as none (with a warning when
    ``warn``); with ``fixed`` terms it is reported with its estimated error. Such roots are the discrete
    trace of eigenvalues that accumulate at infinite pressure (book, "Fig. 2"); a real divergence
    converges like every other root.

    Parameters
    ----------
    wing : wingaero.wing.Wing
    flow : wingaero.aerodynamics.Flow
    max_speed : float
        Flutter and divergence search limit [m/s].
    quantities : tuple of str
        Any of :data:`QUANTITIES`.
    count : int
        Natural frequencies reported.
    discretization : wingaero.galerkin.Discretization, optional
        Where the refinement starts (``START_TERMS`` terms, the element layout, by default).
    tolerance : float
        Relative discretization error asked of every result.
    fixed : bool
        Report ``discretization`` itself, its error estimated against ``STEP`` more terms.
    pk_check : bool
        Find the flutter point by p-k too (``FlutterPoint.pk_speed``).
    warn : bool
        Warn when the tolerance is not reached or a divergence root is dropped.

    Returns
    -------
    wingaero.results.CertifiedAnalysis
    """
    def compute(disc, near):
        return analysis(wing, flow, disc, max_speed, quantities, count, near)

    def estimate(level, terms):
        return estimated_errors(level, flow, terms, count)

    # the paper's single polynomial converges only algebraically with a store inside the span: the change to two more
    # terms is then a small part of the error, and only two solved discretizations certify a result
    algebraic = discretization is not None and discretization.elements == "single"
    result = certify(compute, discretization, tolerance, fixed, estimate=None if algebraic else estimate)
    if pk_check and "flutter" in quantities:  # once, on the discretization reported
        result = _with_pk_check(result)
    messages = []
    if not result.converged:
        worst = max(result.error.present(), key=lambda ne: float(np.max(ne[1], initial=0.0)))[0]
        messages.append(f"solution.tolerance: not reached at {result.discretization.terms} terms "
                        f"(estimated relative error {result.worst:.1e} of {ERROR_KEYS[worst]}, asked {tolerance:.0e})")
    if not fixed and "divergence" in quantities and result.error.divergence_speed > tolerance:
        v = result.divergence.speed
        if v is not None:
            messages.append(f"divergence: the root at {v:.4g} m/s moves with the discretization (estimated "
                            f"relative error {result.error.divergence_speed:.1e}); reported as none")
        result = replace(result, divergence=Divergence(max_speed=max_speed),
                         error=replace(result.error, divergence_speed=np.inf, divergence_dynamic_pressure=np.inf))
    if warn:
        for m in messages:
            warnings.warn(m, RuntimeWarning, stacklevel=2)
    return result


#: most fixed-point steps of a Prandtl-Glauert matched point
MATCH_ITERATIONS = 50


def matched_point(wing, flow, max_speed, speed_of_sound, kind, result=None, count=8, discretization=None,
                  tolerance=DEFAULT_TOLERANCE, fixed=False):
    r"""The flutter or divergence point (``kind``) at its own Mach number, the lift-curve slope Prandtl-Glauert corrected.

    Fixed-point iteration from the incompressible point: its normal Mach number :math:`M_n = V \cos\Lambda / a`
    sets the slope :math:`a_0 / \sqrt{1 - M_n^2}` (:attr:`wingaero.aerodynamics.Flow.prandtl_glauert_mach`), whose
    certified point gives the next :math:`M_n`, until two successive speeds agree within ``tolerance`` (the point
    returned is then at the Mach number of the one before, within that tolerance of its own).

    Parameters
    ----------
    wing : Wing
    flow : Flow  the incompressible flow (its ``prandtl_glauert_mach`` is replaced)
    max_speed : float  search limit [m/s]
    speed_of_sound : float  a [m/s]
    kind : "flutter" | "divergence"
    result : CertifiedAnalysis, optional  the incompressible :func:`certified_analysis` to start from
    count, discretization, tolerance, fixed : as for :func:`certified_analysis`

    Returns
    -------
    wingaero.results.CertifiedAnalysis  at the matched point: every quantity for flutter, the divergence alone for
    divergence

    Raises
    ------
    ValueError  naming ``flow.compressibility`` when M_n reaches 1 or the iteration does not settle
    """
    quantities = QUANTITIES if kind == "flutter" else ("divergence",)

    def compute(mach):
        return certified_analysis(wing, replace(flow, prandtl_glauert_mach=mach), max_speed, quantities, count,
                                  discretization, tolerance, fixed)
    result = compute(0.0) if result is None else result
    cos = np.cos(wing.sweep_rad)
    for _ in range(MATCH_ITERATIONS):
        v = getattr(result, kind).speed
        if v is None:
            return result
        mach = float(v * cos / speed_of_sound)
        if mach >= 1:
            raise ValueError(f"flow.compressibility: the {kind} point reaches normal Mach {mach:.3g} >= 1, "
                             f"where the Prandtl-Glauert correction does not hold")
        following = compute(mach)
        w = getattr(following, kind).speed
        if w is None or abs(w - v) <= tolerance * v:
            return following
        result = following
    raise ValueError(f"flow.compressibility: the {kind} point's Mach number did not settle in {MATCH_ITERATIONS} "
                     f"steps (last {v:.6g} m/s)")


@dataclass(frozen=True)
class CertifiedRoots:
    """p-k roots along a speed grid, certified like :func:`certify`.

    ``roots``: p (speed, branch) [1/s], Im p the branch's circular frequency; ``system``: the finer
    discretization's matrices they are those of; ``error``: the largest change of any root between the
    last two discretizations over the lowest in-vacuo circular frequency [-]; ``converged``: within the tolerance.
    """

    system: FlutterSystem
    roots: np.ndarray
    error: float
    converged: bool


def certified_pk_sweep(wing, flow, speeds, tolerance=DEFAULT_TOLERANCE, branches=4):
    """p-k roots of the lowest ``branches`` along ``speeds`` [m/s], refined like :func:`certify` (:class:`CertifiedRoots`).

    The damping crosses zero, so the error is measured absolutely: the largest change
    of any root between two discretizations, over the lowest in-vacuo frequency.
    """
    # the in-vacuo frequencies of the branches converge first and are certified on one discretization: the sweeps
    # start at it, rather than repeating every level below
    vacuum = certified_analysis(wing, flow, 1.0, ("frequencies",), branches, tolerance=tolerance, warn=False)
    terms = max(START_TERMS, vacuum.discretization.terms)
    system = FlutterSystem(wing, flow, Discretization(terms))
    p = system.pk_sweep(speeds, branches)
    while True:
        finer = FlutterSystem(wing, flow, Discretization(terms + STEP))
        q = finer.pk_sweep(speeds, branches)
        error = float(np.max(np.abs(q - p)) / finer.omega_vacuum[0])
        if error <= tolerance or terms + 2 * STEP > MAX_TERMS:
            return CertifiedRoots(finer, q, error, error <= tolerance)
        terms, p = terms + STEP, q
