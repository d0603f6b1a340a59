"""The paper's claims, each decided by a criterion written down before the numbers.

Every qualitative or quantitative statement of the paper's "Numerical Illustrations"
and "Conclusions" is a :class:`Claim`: the statement, the figure, a criterion in
words, and a function of the figure datasets returning the deciding number (as text)
and the verdict, one of :data:`VERDICTS`. A claim that the model satisfies whatever
the wing (its equations contain no term that could break it) is ``by construction``
when the computation confirms it and ``not`` when it does not (a defect of the code).

The paper's wing is not given; it was recovered from some of these statements
(:data:`wingaero.landmarks.CALIBRATION`). A claim that states what a calibration landmark
states (:attr:`Claim.landmarks`) cannot be evidence for the model: where its criterion holds it
is ``fitted``, never ``reproduced``. Only claims independent of the calibration can be reproduced.

The paper's figures are not legible in its text; the ply-angle range of each figure
is read from its statements (:data:`PLY_RANGES`) and used for every claim of that figure.
"""
from collections.abc import Mapping
from dataclasses import dataclass, field
import json
import re
from typing import Callable

import numpy as np
import xarray as xr

from . import landmarks as lm
from .landmarks import runs

#: the verdicts a claim can get, which mean
#: reproduced: the criterion holds and the claim is independent of the calibration; fitted: it holds, but the wing
#: was chosen to make it hold; partly: the effect with another range or magnitude; not: the criterion fails;
#: by construction: the model's structure makes it hold for any wing
VERDICTS = ("reproduced", "fitted", "partly", "not", "by construction")
#: ply-angle range [deg] of each figure; Figs. 2-5 concern the symmetry in phi and the
#: divergence-free range, so -90..90; Figs. 6-9 and 11-12 speak of "0 deg as well as
#: 90 deg", so 0..90; Fig. 10 shows 5 and 6 deg, computed over 0..20.
PLY_RANGES = {"2": (-90, 90), "3": (-90, 90), "4": (-90, 90), "5": (-90, 90), "6": (0, 90), "7": (0, 90),
              "8": (0, 90), "9": (0, 90), "10": (0, 20), "11": (0, 90), "12": (0, 90)}
#: the datasets the claims read (names as in ``data/``)
DATASETS = ("fig02_divergence", "fig03_warping", "fig04_05_store_frequencies", "fig06_07_clean_flutter",
            "fig08_09_store_flutter", "fig10_hump", "fig11_12_store_flutter")
SHEAR, KIRCHHOFF = "transverse shear (R = 81)", "Kirchhoff (R -> 0)"
#: the tip store's mode-3 band [deg] the paper states (Figs. 8-9), lower and upper edge
TIP_MODE3_BAND = (6.0, 20.0)
#: how far [deg] each edge of the band computed may lie from :data:`TIP_MODE3_BAND` for the claim
#: ``tip_store_mode3_band`` to be reproduced (its criterion)
TIP_MODE3_SLACK = (3.0, 5.0)
#: datasets that add context to a deciding number (read when present; they decide nothing)
CONTEXT = ("shear_thickness",)


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims and the criterion that decides it.

    Parameters
    ----------
    name : str
        A short identifier (stable: the JSON of ``wingaero claims`` carries it).
    claim : str
        The paper's statement, in its words.
    figure : str
        The paper's figure it concerns (``"6"``, ``"8-9"``, ...).
    criterion : str
        How it is decided, in words, written before the numbers.
    decide : callable
        The figure datasets (a :class:`Selection`) to (deciding number as text, verdict),
        the verdict one of :data:`VERDICTS` other than ``fitted``.
    landmarks : tuple of str
        The landmarks (:data:`wingaero.landmarks.LANDMARKS`) that state the same thing; when one of
        them calibrated the wing, a ``reproduced`` of ``decide`` reads ``fitted`` (:meth:`verdict`).
    context : callable, optional
        The figure datasets to a clause of context for the deciding number (read from :data:`CONTEXT`);
        it decides nothing.

    References
    ----------
    Gern and Librescu (2000), sections "Numerical Illustrations" and "Conclusions".
    """

    name: str
    claim: str
    figure: str
    criterion: str
    decide: Callable  # datasets -> (number, verdict)
    landmarks: tuple = ()
    context: Callable = None  # datasets -> a clause that adds to the number and decides nothing

    @property
    def calibration_targets(self):
        """The claim's landmarks that calibrated the paper wing (:data:`wingaero.landmarks.CALIBRATION`)."""
        return tuple(n for n in self.landmarks if n in lm.CALIBRATION)

    def verdict(self, decided):
        """The verdict of a decided criterion: ``reproduced`` reads ``fitted`` for a calibration target."""
        return "fitted" if decided == "reproduced" and self.calibration_targets else decided


@dataclass(frozen=True)
class Selection:
    """The figure datasets and the ply-angle range [deg] each figure's claims are decided on."""
    datasets: dict
    ranges: dict
    used: list = field(default_factory=list)  # the ply angles the claim's selections held

    def __getitem__(self, name):
        return self.datasets[name]

    def get(self, name, default=None):
        return self.datasets.get(name, default)

    def span(self):
        """'LO to HI deg' of the ply angles selected so far, or None if none was."""
        if not self.used:
            return None
        return f"{min(a.min() for a in self.used):g} to {max(a.max() for a in self.used):g} deg"


def ply(d, name, figure):
    """Dataset ``name`` of the :class:`Selection` ``d`` restricted to the figure's ply-angle range."""
    lo, hi = d.ranges[figure]
    selected = d[name].sel(ply_angle=slice(lo, hi))
    d.used.append(selected.ply_angle.values)
    return selected


def onset(delta):
    """Flutter onset on a damping curve: where the damping first turns from negative to non-negative.

    Parameters
    ----------
    delta : xarray.DataArray
        Damping [-] along the dimension ``speed_parameter`` (λ = V / (b ω_h) [-]).

    Returns
    -------
    float
        The lowest speed parameter at which ``delta`` turns from < 0 to ≥ 0 (the first grid
        value past the crossing); ``numpy.inf`` when it never does.
    """
    d = np.asarray(delta)
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    return float(delta.speed_parameter[up[0] + 1]) if up.size else np.inf


def asymmetry(freq, each=False):
    """The largest ``abs(omega(phi) - omega(-phi))`` over the largest omega, over the other dimensions left; over
    ``omega(phi)`` itself, frequency by frequency, when ``each``.

    Parameters
    ----------
    freq : xarray.DataArray
        Frequencies [rad/s] over ``ply_angle`` (a grid symmetric about 0) and any other dimensions.
    each : bool
        Relative to each frequency instead of the largest.

    Returns
    -------
    float
        The asymmetry [-].
    """
    mirrored = freq.sel(ply_angle=-freq.ply_angle.values).values
    scale = freq.values if each else float(freq.max())
    return float((np.abs(freq.values - mirrored) / scale).max())


def _share(hits, total):
    """``hits`` of ``total`` as a count and a percentage that never rounds to 0 or 100 % unless it is."""
    pct = 100 * hits / total
    digits = 0 if hits in (0, total) or 1 <= pct <= 99 else 1
    return f"{hits} of {total} ({pct:.{digits}f} %)"


def _lam(onset_lambda):
    """An onset speed parameter as text; one past the damping curves' largest lambda is said so."""
    return f"{onset_lambda:.1f}" if np.isfinite(onset_lambda) else "beyond the largest lambda"


def _share_verdict(share, partly=0.5):
    return "reproduced" if share == 1 else ("partly" if share > partly else "not")


def bands(mask):
    """Runs of consecutive ply angles (on the dataset's grid) where a condition holds.

    Parameters
    ----------
    mask : xarray.DataArray
        Booleans along the dimension ``ply_angle`` [deg].

    Returns
    -------
    list of (float, float)
        (first, last) ply angle [deg] of each run, in ascending order.
    """
    return runs(mask.ply_angle.values, mask.values)


# --- the deciding computations, one per claim ------------------------------------------------------

def _forward_sweep(d):
    div = ply(d, "fig02_divergence", "2").sel(theory=SHEAR)
    free = [int((1 - div.has_divergence.sel(sweep=s)).sum()) for s in (0.0, -15.0, -30.0)]
    monotone = free[0] >= free[1] >= free[2]
    verdict = "reproduced" if monotone and free[0] > free[2] else ("partly" if free[0] > free[2] else "not")
    return f"divergence-free ply angles at Lambda = 0, -15, -30 deg: {free[0]}, {free[1]}, {free[2]}", verdict


def _visible(d, variable):
    """How thick the calibrated wing must be for the Kirchhoff excess of ``variable`` to reach the landmark's
    visible 2 % (dataset shear_thickness): a claim's context; empty without the dataset."""
    ds = d.get("shear_thickness")
    if ds is None:
        return ""
    excess = ds[variable].sel(aspect_ratio=ds.attrs["calibrated_aspect_ratio"])
    t = ds.attrs["calibrated_thickness_ratio"]
    here = (f"on the unswept calibrated wing, at its weakest ply angle, the excess is {100 * float(excess.sel(thickness_ratio=t)):.2f} % at the "
            f"calibrated t/c = {100 * t:g} % and" if t in excess.thickness_ratio.values else "on the unswept calibrated wing the excess")
    reached = excess.thickness_ratio.values[excess.values >= ds.attrs["visible_excess"]]
    where = (f"reaches {100 * ds.attrs['visible_excess']:g} % (visible) from t/c = {100 * reached.min():g} % on the grid"
             if reached.size else f"stays below {100 * ds.attrs['visible_excess']:g} % up to t/c = "
             f"{100 * float(excess.thickness_ratio.max()):g} %")
    return (f"{here} {where} (flutter speed: from t/c = {100 * ds.attrs['visible_thickness_ratio']:.1f} %, "
            f"dataset shear_thickness)")


def _overestimate(r):
    """Deciding number and verdict of "neglecting shear overestimates": ``r`` the Kirchhoff / shear ratios at the
    points where both exist. The paper says the overestimation "can be seen" in its figures, so the smallest
    excess must reach :data:`wingaero.landmarks.VISIBLE` (the book's threshold of a visible gap, the calibration
    landmark's) as well as the sign hold at every point."""
    higher, n = int((r > 1).sum()), int(r.count())
    smallest, median = float(r.min()) - 1, float(r.median()) - 1
    share = higher / n
    verdict = "reproduced" if share == 1 and smallest >= lm.VISIBLE else ("partly" if share > 0.5 else "not")
    return (f"Kirchhoff higher at {_share(higher, n)} points; ratio {float(r.min()):.4f}-{float(r.max()):.4f}, "
            f"median excess {100 * median:.2f} % (visible: {100 * lm.VISIBLE:g} %)"), verdict


def _kirchhoff_divergence(d):
    div = ply(d, "fig02_divergence", "2").divergence_pressure
    r = div.sel(theory=KIRCHHOFF) / div.sel(theory=SHEAR)
    if int(r.count()) == 0:
        return "no (phi, Lambda) point where both theories diverge below the limit", "not"
    number, verdict = _overestimate(r)
    return number.replace("points", "(phi, Lambda) points where both diverge", 1), verdict


#: the tolerance the two divergence pressures of ``stores_do_not_change_divergence`` are certified to [-], a tenth
#: of the agreement its criterion asks, so that their discretization errors cannot decide it
STORES_DIVERGENCE_TOLERANCE = 1e-9


def _stores_divergence(d):
    from .convergence import certified_analysis
    from .paper import load_paper_case
    case = load_paper_case()
    r = [certified_analysis(case.wing(20.0, -30.0, c), case.flow, case.max_speed, ("divergence",),
                            tolerance=STORES_DIVERGENCE_TOLERANCE, warn=False) for c in ("clean", "wing and tip stores")]
    change = abs(r[1].divergence.dynamic_pressure / r[0].divergence.dynamic_pressure - 1)
    errors = [x.error.divergence_dynamic_pressure for x in r]
    # the converged pressures differ by at most the change plus both errors
    return (f"phi = 20, Lambda = -30 deg: relative change {change:.1e} (estimated errors {errors[0]:.1e}, "
            f"{errors[1]:.1e})", "by construction" if change + sum(errors) < 1e-8 else "not")


def resolution(ds):
    """The least difference, relative, between two numbers of the dataset ``ds`` that it can decide [-]: each
    number's estimated error is within the dataset's ``discretization_tolerance`` (or its largest estimated error,
    ``discretization_error_max``, where that is larger), so two whose exact values agree can differ by about twice
    that (neighbouring wings are computed on different discretizations).

    Parameters
    ----------
    ds : xarray.Dataset
        A dataset with the attributes ``discretization_tolerance`` and ``discretization_error_max``.

    Returns
    -------
    float
        The least decidable relative difference [-].
    """
    return 2 * max(float(ds.attrs["discretization_tolerance"]), float(ds.attrs["discretization_error_max"]))


def _ratio(x):
    """A ratio near 1 as its difference from 1, which five digits would hide."""
    return f"1 {'-' if x < 1 else '+'} {abs(x - 1):.1e}" if abs(x - 1) < 1e-4 else f"{x:.5f}"


def _warping(d):
    ds = ply(d, "fig03_warping", "3")
    w, least = ds.angular_frequency, resolution(ds)
    gain = float((w.sel(warping="restrained") / w.sel(warping="free")).min())
    return (f"smallest restrained / free frequency ratio {_ratio(gain)} (decidable to {least:.0e})",
            "by construction" if gain >= 1 - least else "not")


def _stores_lower(d):
    ds = ply(d, "fig04_05_store_frequencies", "4")
    w, least = ds.angular_frequency, resolution(ds)
    stores = [c for c in w.configuration.values if c != "clean"]
    ratio = float((w.sel(configuration=stores) / w.sel(configuration="clean")).max())
    return (f"largest loaded / clean frequency ratio {_ratio(ratio)} (decidable to {least:.0e})",
            "by construction" if ratio <= 1 + least else "not")


def _symmetry(d):
    ds = ply(d, "fig04_05_store_frequencies", "4")
    w, least = ds.angular_frequency.sel(sweep=0.0), resolution(ds)
    clean = asymmetry(w.sel(configuration="clean"), each=True)
    loaded = asymmetry(w.sel(configuration="wing and tip stores"))
    verdict = "reproduced" if clean <= least and loaded > 1e-3 else "not"
    return (f"asymmetry clean {clean:.1e} of each frequency (decidable to {least:.0e}), wing and tip stores "
            f"{loaded:.1e} of the largest", verdict)


def _max_near_30(d):
    speed = ply(d, "fig06_07_clean_flutter", "6").sel(theory=SHEAR).flutter_speed_parameter
    near, text = [], []
    for sweep in speed.sweep.values:
        s = speed.sel(sweep=sweep)
        peak = float(s.idxmax("ply_angle"))
        ends = max(float(s.sel(ply_angle=a) / s.max()) for a in (0.0, 90.0))
        plateau = runs(s.ply_angle.values, (s >= 0.99 * s.max()).values)
        flat = next(f"{a:g}-{b:g}" for a, b in plateau if a <= peak <= b)
        near.append(20 <= peak <= 40 and ends < 0.8)
        text.append(f"Lambda = {sweep:g} deg: maximum at phi = {peak:g} deg (within 1 % of it: {flat} deg), "
                    f"ends / max = {ends:.2f}")
    straight = near[list(speed.sweep.values).index(0.0)]
    verdict = "reproduced" if all(near) else ("partly" if straight or any(near) else "not")
    return "; ".join(text), verdict


def _kirchhoff_flutter(variable, figure):
    def decide(d):
        ds = ply(d, "fig06_07_clean_flutter", figure)
        both = ds.has_flutter.sel(theory=SHEAR) * ds.has_flutter.sel(theory=KIRCHHOFF) == 1
        r = (ds[variable].sel(theory=KIRCHHOFF) / ds[variable].sel(theory=SHEAR)).where(both)
        number, verdict = _overestimate(r)
        return number.replace("points", "(phi, Lambda) points", 1), verdict
    return decide


def _stores_up_down(d):
    lam = ply(d, "fig08_09_store_flutter", "8").flutter_speed_parameter
    stores = [c for c in lam.configuration.values if c != "clean"]
    diff = lam.sel(configuration=stores) - lam.sel(configuration="clean")
    up, down = int((diff > 0).sum()), int((diff < 0).sum())
    return f"(phi, store) points above the clean wing: {up}, below: {down}", "reproduced" if up and down else "not"


def _mode_change(d):
    m = ply(d, "fig08_09_store_flutter", "8").flutter_mode
    stores = [c for c in m.configuration.values if c != "clean"]
    n = int((m.sel(configuration=stores) != m.sel(configuration="clean")).sum())
    return f"(phi, store) points whose critical branch differs from the clean wing's: {n}", "reproduced" if n else "not"


def _tip_mode3_band(d):
    m = ply(d, "fig08_09_store_flutter", "8").flutter_mode.sel(configuration="tip store")
    runs = bands(m == 3)
    if not runs:
        return "mode 3 never critical with the tip store", "not"
    text = "mode 3 critical at phi = " + ", ".join(f"{a:g}-{b:g}" if a != b else f"{a:g}" for a, b in runs) + " deg"
    close = len(runs) == 1 and all(abs(a - b) <= s for a, b, s in zip(runs[0], TIP_MODE3_BAND, TIP_MODE3_SLACK))
    return text, "reproduced" if close else "partly"


def _others_mode2(d):
    m = ply(d, "fig08_09_store_flutter", "8").flutter_mode
    tip3 = (m.configuration == "tip store") & (m == 3)
    others = m.where(~tip3 & (m > 0))
    share = float((others == 2).sum() / others.count())
    return (f"other (phi, store) points with mode 2 critical: {_share(int((others == 2).sum()), int(others.count()))}",
            _share_verdict(share, 0.6))


def _hump_switch(d):
    tip = ply(d, "fig10_hump", "10").delta.sel(configuration="tip store")
    rows = [(float(p), onset(tip.sel(ply_angle=p, mode=2)), onset(tip.sel(ply_angle=p, mode=3)))
            for p in tip.ply_angle.values]
    switch = next((r for r in rows if r[2] < r[1]), None)
    if switch is None:
        return "mode 3 never unstable below mode 2", "not"
    phi, l2, l3 = switch
    d3 = tip.sel(ply_angle=phi, mode=3).values
    hump = bool(np.any((d3[:-1] > 0) & (d3[1:] <= 0)))  # unstable, then stable again
    step = float(np.diff(tip.speed_parameter.values[:2])[0])
    text = (f"mode 3 first below mode 2 at phi = {phi:g} deg, unstable from lambda = {l3:.1f} (mode 2 from {_lam(l2)}; "
            f"the first p-k grid value past the crossing, every {step:g} of lambda); "
            f"{'a hump (restabilises)' if hump else 'no restabilisation below the largest lambda'}")
    close = 5 <= phi <= 7 and abs(l3 / 19.5 - 1) <= 0.1 and hump
    return text, "reproduced" if close else ("partly" if hump else "not")


def _clean_mode2_lower(d):
    delta = ply(d, "fig10_hump", "10").delta.sel(ply_angle=6.0, method="nearest").sel(mode=2)
    c2, t2 = (onset(delta.sel(configuration=c)) for c in ("clean", "tip store"))
    return (f"phi = {float(delta.ply_angle):g} deg: mode 2 unstable from lambda = {_lam(c2)} clean, {_lam(t2)} with "
            "the tip store"), (
        "reproduced" if c2 < t2 else "not")


def _swept_no_mode3(d):
    swept = ply(d, "fig11_12_store_flutter", "11").flutter_mode.sel(configuration="tip store")
    straight = ply(d, "fig08_09_store_flutter", "8").flutter_mode.sel(configuration="tip store")
    n45, n0 = int((swept == 3).sum()), int((straight == 3).sum())
    verdict = "reproduced" if n45 == 0 else ("partly" if n45 < n0 else "not")
    return f"ply angles with mode 3 critical with the tip store: {n45} at 45 deg, {n0} straight", verdict


def _swept_mode2(d):
    m = ply(d, "fig11_12_store_flutter", "11").flutter_mode
    share = float((m == 2).sum() / (m > 0).sum())
    return (f"(phi, store) points with mode 2 critical: {_share(int((m == 2).sum()), int((m > 0).sum()))}",
            _share_verdict(share, 0.6))


def _frequency_jump(d):
    ds = ply(d, "fig08_09_store_flutter", "9")
    omega = ds.flutter_frequency_parameter
    mode3 = (ds.configuration == "tip store") & (ds.flutter_mode == 3)
    if not bool(mode3.any()):
        return "mode 3 never critical with the tip store", "not"
    high, low = omega.where(mode3), omega.where(ds.flutter_mode == 2)
    gap = float(high.min() / low.max())
    medians = float(high.median() / low.median())
    verdict = "reproduced" if gap > 1 else ("partly" if medians > 1 else "not")
    return (f"Omega_F with mode 3 critical (tip store) {float(high.min()):.3g}-{float(high.max()):.3g}, with mode 2 "
            f"critical (any store) {float(low.min()):.3g}-{float(low.max()):.3g}; lowest of the first over highest of "
            f"the second {gap:.2f}, medians' ratio {medians:.2f}"), verdict


#: the wings whose node lines are compared (paper ply angle [deg], configuration); the ply angle turned, then the
#: stores added
NODE_WINGS = ((0.0, "clean"), (30.0, "clean"), (0.0, "wing and tip stores"))
#: a node line counts as moved when it moves by more than this fraction of the chord (half a grid cell of a
#: figure of the wing a few centimetres wide)
NODE_SHIFT = 0.02


def node_lines(case, phi, configuration, modes=(2, 3), chord_points=41, span_points=201):
    """The node lines of in-vacuo modes: where U3 = h - (x1 - x0) theta vanishes on the planform.

    Parameters
    ----------
    case : wingaero.paper.PaperCase
        The paper wing.
    phi : float
        The paper's ply angle [deg].
    configuration : str
        One of :data:`wingaero.paper.CONFIGURATIONS`.
    modes : tuple of int
        1-based mode numbers, by frequency.
    chord_points, span_points : int
        The planform grid.

    Returns
    -------
    list of numpy.ndarray
        Per mode, the node points (x1 / c from the leading edge, x2 / c from the root), shape (n, 2):
        midpoints of the grid edges across which U3 changes sign.
    """
    from .convergence import certified_analysis
    wing = case.wing(phi, configuration=configuration)
    r = certified_analysis(wing, case.flow, 1.0, ("frequencies",), max(modes), tolerance=case.tolerance, warn=False)
    system = r.system
    q = (system.T @ system.vacuum_shapes[:, [m - 1 for m in modes]]).real.T
    eta = np.linspace(0.0, 1.0, span_points)
    fields = system.model.fields_at(q, eta)
    x = np.linspace(0.0, 1.0, chord_points)
    y = eta * case.semispan / case.chord
    out = []
    for h, theta in zip(fields["h"], fields["theta"]):
        w = h[None, :] - (x[:, None] - 0.5) * case.chord * theta[None, :]  # Eq. (1): U3, elastic axis at mid-chord
        across = [(np.flatnonzero(np.diff(np.sign(w), axis=a).ravel()), a) for a in (0, 1)]
        points = []
        for flat, axis in across:
            i, j = np.unravel_index(flat, (w.shape[0] - (axis == 0), w.shape[1] - (axis == 1)))
            points.append(np.column_stack([x[i] + (axis == 0) * 0.5 * (x[1] - x[0]),
                                           y[j] + (axis == 1) * 0.5 * (y[1] - y[0])]))
        out.append(np.vstack(points))
    return out


def _node_lines(d):
    from scipy.spatial.distance import directed_hausdorff
    from .paper import load_paper_case
    case = load_paper_case()
    base, turned, loaded = (node_lines(case, phi, c) for phi, c in NODE_WINGS)

    def moved(a, b):  # per mode, the Hausdorff distance of the two node sets [chords]
        return [max(directed_hausdorff(p, q)[0], directed_hausdorff(q, p)[0]) for p, q in zip(a, b)]

    ply_shift, mass_shift = moved(base, turned), moved(base, loaded)
    verdict = ("reproduced" if min(max(ply_shift), max(mass_shift)) > NODE_SHIFT
               else "partly" if max(ply_shift + mass_shift) > NODE_SHIFT else "not")
    return (f"largest distance between the node lines of modes 2, 3 (planform grid c/40 x l/200): "
            f"{ply_shift[0]:.2f} c, {ply_shift[1]:.2f} c from phi = 0 to 30 deg (clean), {mass_shift[0]:.2f} c, "
            f"{mass_shift[1]:.2f} c when the wing and tip stores are added (phi = 0)"), verdict


#: every claim of the paper's "Numerical Illustrations" and "Conclusions", in the paper's order
CLAIMS = (
    Claim("forward_sweep_narrows_divergence_free_range",
          "With increasing forward sweep the range of ply angles for which divergence is not critical decreases", "2",
          "shear model, divergence below the search limit: the count of divergence-free ply angles does not increase "
          "from Lambda = 0 to -15 to -30 deg and is smaller at -30 than at 0 (reproduced); smaller at -30 but not "
          "monotone (partly); otherwise not", _forward_sweep, ("forward_sweep_narrows",)),
    Claim("kirchhoff_overestimates_divergence", "Neglecting transverse shear overestimates divergence speeds",
          "2, Conclusions", "at every (phi, Lambda) point where both theories diverge below the search limit the "
          "Kirchhoff divergence pressure exceeds the shear model's, by at least 2 % "
          "everywhere (the paper's overestimate 'can be seen'; 2 % is the book's threshold of a visible gap) (reproduced); higher at more than half, or at every point by less (partly); "
          "otherwise, or with no such point, not", _kirchhoff_divergence, (),
          lambda d: _visible(d, "divergence_speed_excess")),
    Claim("stores_do_not_change_divergence", "External stores do not change the divergence speed", "Conclusions",
          "the model's stiffness and steady aerodynamic matrices contain no store term; confirmed when the certified "
          "divergence pressures of the clean and the loaded wing (phi = 20, Lambda = -30 deg) agree to 1e-8 with "
          "their estimated errors added (each certified to 1e-9: the stores' element breaks make the two "
          "discretizations differ, and the case's tolerance cannot decide 1e-8)",
          _stores_divergence),
    Claim("warping_restraint_raises_frequencies", "Warping restraint raises the eigenfrequencies", "3",
          "restraint is an added root constraint, so by Rayleigh's principle no frequency can fall; confirmed when "
          "no restrained frequency is below the free one by more than the two frequencies' estimated errors (twice "
          "the dataset's tolerance)", _warping),
    Claim("stores_lower_frequencies", "Stores lower the vibration frequencies", "4, 5",
          "stores add mass and no stiffness, so by Rayleigh's principle no frequency can rise; confirmed when no "
          "loaded frequency exceeds the clean one by more than the two frequencies' estimated errors (twice the "
          "dataset's tolerance)", _stores_lower),
    Claim("offset_stores_break_ply_symmetry",
          "Offset stores destroy the symmetry of the vibration behaviour with respect to the ply angle", "4",
          "straight wing: the clean wing's largest |omega(phi) - omega(-phi)| / omega(phi) within the two "
          "frequencies' estimated errors (twice the dataset's tolerance; a smaller difference cannot be told from "
          "zero), and with wing and tip stores the largest |omega(phi) - omega(-phi)| over the largest omega above "
          "1e-3 (reproduced); otherwise not", _symmetry),
    Claim("stores_and_ply_angle_shift_node_lines", "The node lines of the higher modes shift with the ply angle and "
          "with the added mass of the stores", "4",
          "node lines of in-vacuo modes 2 and 3 (zero lines of the deflection over the planform): both move by more "
          "than 2 % of the chord from phi = 0 to 30 deg (clean wing) and when the wing and tip stores are added at "
          "phi = 0 (reproduced); one of the two (partly); neither (not)", _node_lines),
    Claim("clean_flutter_speed_peaks_near_30", "The clean wing's flutter speed is largest near phi = 30 deg and "
          "falls rapidly towards 0 and 90 deg", "6",
          "clean wing, shear model, at every sweep angle of the figure: the maximum of lambda_F over 0-90 deg lies in "
          "20-40 deg and lambda_F at 0 and at 90 deg are both below 0.8 of it (reproduced); so at some sweep angles "
          "(partly); at none (not)", _max_near_30, ("clean_peak_angle", "clean_falls_at_ends")),
    Claim("kirchhoff_overestimates_flutter_speed", "Neglecting transverse shear overestimates flutter speeds "
          "for all ply angles", "6, Conclusions",
          "Kirchhoff lambda_F above the shear model's at every (phi, Lambda) point where both flutter, by at least "
          "2 % everywhere (the paper's overestimate 'can be seen'; 2 % is the book's threshold of a visible gap) (reproduced); higher at more than half, or "
          "at every point by less (partly); otherwise not",
          _kirchhoff_flutter("flutter_speed_parameter", "6"), ("shear_effect",),
          lambda d: _visible(d, "flutter_speed_excess")),
    Claim("kirchhoff_overestimates_flutter_frequency", "... and flutter frequencies", "7, Conclusions",
          "Kirchhoff Omega_F above the shear model's at every (phi, Lambda) point where both flutter, by at least "
          "2 % everywhere (the paper's overestimate 'can be seen'; 2 % is the book's threshold of a visible gap) (reproduced); higher at more than half, or "
          "at every point by less (partly); otherwise not",
          _kirchhoff_flutter("flutter_frequency_parameter", "7"), (),
          lambda d: _visible(d, "flutter_frequency_excess")),
    Claim("stores_raise_or_lower_flutter_speed", "Depending on the ply angle, stores decrease or increase the "
          "flutter speed", "8", "straight wing: some (phi, store) points above the clean lambda_F and some below "
          "(reproduced); otherwise not", _stores_up_down),
    Claim("stores_change_critical_mode", "Changing the store configuration can change the critical flutter mode",
          "8, 9", "straight wing: at least one (phi, store) point whose critical branch differs from the clean "
          "wing's (reproduced); otherwise not", _mode_change),
    Claim("tip_store_mode3_band", "A tip store makes mode 3 critical for ply angles between 6 and 20 deg", "8, 9",
          "straight wing, tip store: one band of mode-3 criticality with edges within 3 deg of 6 and 5 deg of 20 "
          "(reproduced); any mode-3 criticality in 0-90 deg (partly); none (not)", _tip_mode3_band,
          ("tip_mode3_band", "switch_angle")),
    Claim("flutter_frequency_jumps_to_mode3", "Where mode 3 is critical the flutter frequency jumps to the much "
          "higher frequency range of mode 3", "9",
          "straight wing: the lowest Omega_F of the tip-store points with mode 3 critical above the highest Omega_F of "
          "any (phi, store) point with mode 2 critical (reproduced); the median of the first above the median of the "
          "second (partly); otherwise, or no mode-3 point, not", _frequency_jump),
    Claim("other_points_mode2", "For all other ply angles and store combinations mode 2 is critical", "8, 9",
          "share of the straight-wing (phi, store) points with flutter, outside the tip store's mode-3 points, "
          "with mode 2 critical: 100 % (reproduced); above 60 % (partly); otherwise not", _others_mode2),
    Claim("hump_mode_switch", "Mode 3 is a hump mode that becomes critical as phi passes from 5 to 6 deg, at "
          "lambda = 19.5", "10", "tip store, p-k damping over 0-20 deg: the first ply angle where mode 3 turns "
          "unstable below mode 2 lies in 5-7 deg, at a lambda within 10 % of 19.5, and mode 3 restabilises "
          "(reproduced); such a switch with a restabilising mode 3 elsewhere (partly); otherwise not", _hump_switch,
          ("switch_angle", "switch_speed")),
    Claim("clean_mode2_below_tip_store_mode2", "At phi = 6 deg mode 2 of the clean wing goes unstable at a lower "
          "speed than mode 2 with a tip store", "10", "onset lambda of mode 2 at phi = 6 deg: clean below tip "
          "store (reproduced); otherwise not", _clean_mode2_lower, ("clean_mode2_first_at_6",)),
    Claim("no_jump_at_45_sweep", "At 45 deg sweep-back the discontinuity does not occur (the tip store no longer "
          "makes mode 3 critical)", "11, 12", "45-deg wing, tip store: no ply angle in 0-90 deg with mode 3 "
          "critical (reproduced); fewer than on the straight wing (partly); otherwise not", _swept_no_mode3,
          ("swept_mode2",)),
    Claim("mode2_critical_at_45_sweep", "At 45 deg sweep-back mode 2 is critical for all ply angles", "11, 12",
          "45-deg wing: share of (phi, store) points with flutter where mode 2 is critical: 100 % (reproduced); "
          "above 60 % (partly); otherwise not", _swept_mode2, ("swept_mode2",)),
)


#: the ASCII names of the claims' texts and the symbols a reader of the book sees for them
SYMBOLS = {r"\blambda_F\b": "λ_F", r"\bOmega_F\b": "Ω_F", r"\bLambda\b": "Λ", r"\blambda\b": "λ", r"\bphi\b": "φ",
           r"\bomega\b": "ω", r"\bepsilon\b": "ε", r"(\d) deg\b": r"\1°", r"(\d)-(-?\d)": r"\1 to \2",
           r"(^|[\s(,=])-(\d)": r"\1−\2"}


def as_symbols(text):
    """A claim's, criterion's or number's text with symbols for its ASCII names.

    Parameters
    ----------
    text : str
        Text that spells ``phi``, ``lambda_F``, ``deg`` and so on.

    Returns
    -------
    str
        The same text with Greek letters, subscripts and degree signs (φ, λ_F, °).
    """
    for pattern, symbol in SYMBOLS.items():
        text = re.sub(pattern, symbol, text)
    return text


def figures_of(figure):
    """The paper figures a claim's ``figure`` text names.

    Parameters
    ----------
    figure : str
        A :attr:`Claim.figure` (``"8, 9"``, ``"6, Conclusions"``).

    Returns
    -------
    list of str
        The figures named (``["8", "9"]``, ``["6", "Conclusions"]``).
    """
    return [part.strip() for part in figure.split(",")]


def evaluate(datasets, figures=None):
    """The claims table: every claim decided on the figure datasets.

    ``number`` is decided on the figure's ply-angle range (:data:`PLY_RANGES`), which it names;
    ``number_all`` and ``verdict_all`` apply the same criterion to every ply angle the datasets
    hold (−90 to 90°), for the reader to see what happens outside the range; the verdict stays
    the range's, as the criterion is written.

    Parameters
    ----------
    datasets : dict
        Dataset name to :class:`xarray.Dataset`, as :func:`load_datasets` returns them.
    figures : collection of str, optional
        Only the claims about these paper figures (``"6"``, ``"Conclusions"``, ...); all by default.

    Returns
    -------
    list of dict
        One per claim, with the keys of ``wingaero claims --json``: ``name``, ``claim``,
        ``figure``, ``criterion``, ``number``, ``verdict``, ``ply_angles``, ``number_all``,
        ``verdict_all``, ``ply_angles_all``, ``landmarks`` (the landmarks stating the same) and
        ``calibration_targets`` (those of them that calibrated the wing: the verdict is then
        ``fitted`` where the criterion holds) and ``context`` (a clause that decides nothing; may be empty).
    """
    everywhere = {figure: (-90, 90) for figure in PLY_RANGES}
    rows = []
    for c in CLAIMS:
        if figures is not None and not set(figures) & set(figures_of(c.figure)):
            continue
        ranged, full = Selection(datasets, PLY_RANGES), Selection(datasets, everywhere)
        (number, decided), (number_all, decided_all) = c.decide(ranged), c.decide(full)
        assert {decided, decided_all} <= set(VERDICTS) - {"fitted"}, (decided, decided_all)
        verdict, verdict_all = c.verdict(decided), c.verdict(decided_all)
        span = ranged.span()
        rows.append({"name": c.name, "claim": c.claim, "figure": c.figure, "criterion": c.criterion,
                     "number": f"phi = {span}: {number}" if span else number, "verdict": verdict,
                     "ply_angles": span, "ply_angles_all": full.span(),
                     "number_all": number_all, "verdict_all": verdict_all,
                     "landmarks": list(c.landmarks), "calibration_targets": list(c.calibration_targets),
                     "context": c.context(ranged) if c.context else ""})
    return rows


# --- the claims under another aerodynamic model: the dataset doublet_lattice -------------------------------------

#: the dataset that holds the paper wing's flutter under both aerodynamic models (:mod:`wingaero.studies.lattice`)
AERODYNAMICS_DATASET = "doublet_lattice"
_KIRCHHOFF_ONLY = "it compares the Kirchhoff theory with the shear model; the dataset holds the shear model alone"
_IN_VACUO = "it reads in-vacuo vibration, which no aerodynamic model enters"
#: the claims the dataset :data:`AERODYNAMICS_DATASET` cannot decide, and why. It holds the shear model's flutter
#: (speed, frequency, branch) and divergence of the paper wing swept back 0-45 deg, over phi = 0-90 deg
NOT_FROM_AERODYNAMICS_DATASET = {
    "forward_sweep_narrows_divergence_free_range": "it compares forward-swept wings (Lambda = -15, -30 deg); the "
                                                   "dataset's wings are swept back",
    "kirchhoff_overestimates_divergence": _KIRCHHOFF_ONLY,
    "stores_do_not_change_divergence": "its criterion recomputes one forward-swept wing (phi = 20, Lambda = -30 deg) "
                                       "to 1e-9, to decide an agreement of 1e-8, finer than the dataset's error "
                                       "estimates",
    "warping_restraint_raises_frequencies": _IN_VACUO,
    "stores_lower_frequencies": _IN_VACUO,
    "offset_stores_break_ply_symmetry": _IN_VACUO + ", and negative ply angles",
    "stores_and_ply_angle_shift_node_lines": _IN_VACUO,
    "kirchhoff_overestimates_flutter_speed": _KIRCHHOFF_ONLY,
    "kirchhoff_overestimates_flutter_frequency": _KIRCHHOFF_ONLY,
    "hump_mode_switch": "it reads the p-k damping curves of phi = 0-20 deg; the dataset holds flutter points only",
    "clean_mode2_below_tip_store_mode2": "it reads the p-k damping curves at phi = 6 deg; the dataset holds flutter "
                                         "points only",
}
#: the figure datasets a flutter claim reads, as slices (sweep [deg], configuration) of :data:`AERODYNAMICS_DATASET`
FIGURE_SLICES = {"fig06_07_clean_flutter": (None, "clean"), "fig08_09_store_flutter": (0.0, None),
                 "fig11_12_store_flutter": (45.0, None)}


class NotInDataset(LookupError):
    """A claim asked for a figure dataset that the aerodynamic model's dataset does not hold."""


class _Slices(dict):
    """Figure dataset name to its slice; ``absent``: name to why the dataset holds none."""

    def __init__(self, absent):
        super().__init__()
        self.absent = absent

    def __missing__(self, name):
        raise NotInDataset(self.absent.get(name, f"the dataset holds no slice of {name}"))


def figure_slices(dataset, aerodynamics):
    """The figure datasets the flutter claims read, as slices of one aerodynamic model of ``dataset``.

    Parameters
    ----------
    dataset : xarray.Dataset
        The dataset :data:`AERODYNAMICS_DATASET` (flutter over ``aerodynamics``, ``sweep``, ``configuration`` and
        ``ply_angle``, the shear model).
    aerodynamics : str
        One of its ``aerodynamics`` (``"strip"``, ``"doublet-lattice"``).

    Returns
    -------
    dict
        Figure dataset name (:data:`FIGURE_SLICES`, those whose sweep angle the dataset holds) to an
        :class:`xarray.Dataset` with the variables the claims read: ``flutter_speed`` [m/s],
        ``flutter_speed_parameter`` λ_F = V_F / (b ω_h), ``flutter_frequency_parameter`` Ω_F = ω_F / ω_h,
        ``flutter_mode`` and ``has_flutter``, with ω_h and b those of the figure datasets (the dataset's
        ``parameters``); the clean wing's slice has the ``theory`` coordinate :data:`SHEAR`.
    """
    one = dataset.sel(aerodynamics=aerodynamics)
    parameters = json.loads(dataset.attrs["parameters"])
    wh, b = parameters["omega_h_rad_s"], 0.5 * parameters["paper_case"]["chord"]
    flutter = xr.Dataset({"flutter_speed": one.flutter_speed, "flutter_speed_parameter": one.flutter_speed / (b * wh),
                          "flutter_frequency_parameter": one.flutter_angular_frequency / wh,
                          "flutter_mode": one.flutter_mode, "has_flutter": one.flutter_mode > 0})
    out = _Slices({name: f"the dataset holds no wing swept {sweep:g} deg, the figure's"
                   for name, (sweep, _) in FIGURE_SLICES.items() if sweep is not None and sweep not in flutter.sweep})
    for name, (sweep, configuration) in FIGURE_SLICES.items():
        if name in out.absent:
            continue
        s = flutter if sweep is None else flutter.sel(sweep=sweep, drop=True)
        s = s if configuration is None else s.sel(configuration=configuration, drop=True).expand_dims(theory=[SHEAR])
        out[name] = s
    return out


def evaluate_aerodynamics(dataset):
    """Every claim decided on each aerodynamic model of :data:`AERODYNAMICS_DATASET`, or why it cannot be.

    A decidable claim runs its own ``decide`` (the same criterion, the same code) on :func:`figure_slices` of each
    model, on the dataset's ply-angle grid within the figure's range (:data:`PLY_RANGES`), so that a verdict that
    changes between the models changes with the aerodynamics, not with the grid. The claims of
    :data:`NOT_FROM_AERODYNAMICS_DATASET`, and those asking for a slice the dataset lacks (a coarse grid's missing
    sweep angle), are not decided.

    Parameters
    ----------
    dataset : xarray.Dataset
        The dataset :data:`AERODYNAMICS_DATASET`.

    Returns
    -------
    list of dict
        One per claim of :data:`CLAIMS`: ``name``, ``decidable`` (bool), ``reason`` (why not; None when decidable),
        ``ply_angles`` (the dataset's ply angles the claim read, 'LO to HI deg', with ' every STEP deg' on an
        even grid; None when not decidable) and, per model (the dataset's ``aerodynamics``: ``"strip"``, ``"doublet-lattice"``), a dict
        of ``number`` and ``verdict`` (:meth:`Claim.verdict`), or None when not decidable.
    """
    models = [str(m) for m in dataset.aerodynamics.values]
    slices = {m: figure_slices(dataset, m) for m in models}
    steps = np.unique(np.diff(dataset.ply_angle.values))
    grid = f" every {steps[0]:g} deg" if steps.size == 1 else ""
    rows = []
    for c in CLAIMS:
        row = {"name": c.name, "decidable": False, "reason": NOT_FROM_AERODYNAMICS_DATASET.get(c.name),
               "ply_angles": None, **dict.fromkeys(models)}
        if row["reason"] is None:
            try:
                for m in models:
                    selection = Selection(slices[m], PLY_RANGES)
                    number, decided = c.decide(selection)
                    row[m] = {"number": number, "verdict": c.verdict(decided)}
                row.update(decidable=True, ply_angles=selection.span() + grid)
            except NotInDataset as missing:
                row.update(reason=str(missing), **dict.fromkeys(models))
        rows.append(row)
    return rows


class _Datasets(Mapping):
    """The claims' datasets by name, each read (or computed) when a claim first asks for it."""

    def __init__(self, directory):
        self.directory, self._read = directory, {}

    def __getitem__(self, name):
        from .reproduce import load, load_committed
        if name not in self._read:
            if name not in DATASETS + CONTEXT:
                raise KeyError(name)
            self._read[name] = (load if name in DATASETS else load_committed)(name, self.directory)
        return self._read[name]

    def __iter__(self):
        return iter(DATASETS + CONTEXT)

    def __len__(self):
        return len(DATASETS + CONTEXT)


def load_datasets(directory=None):
    """The figure datasets the claims read, from the data directory.

    Parameters
    ----------
    directory : path-like, optional
        The data directory; :func:`wingaero.datasets.data_dir` by default.

    Returns
    -------
    collections.abc.Mapping
        Dataset name to :class:`xarray.Dataset`, each read when first asked for (computed first where
        missing), so that the claims of one figure read only the datasets they decide on.
    """
    return _Datasets(directory)
