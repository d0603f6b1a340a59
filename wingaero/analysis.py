"""The standard analysis of a case: certified frequencies, divergence and flutter of each of its wings.

:func:`analyze` is the Python entry point behind ``wingaero analyze``: it returns a
:class:`CaseAnalysis`, whose :meth:`~CaseAnalysis.to_json` is exactly what
``wingaero analyze --json`` prints. The figure data of ``--plot`` and ``--animate`` are
built from it here too.
"""
from dataclasses import dataclass, replace
import math
import warnings

import numpy as np

from .atmosphere import equivalent_airspeed
from .convergence import certified_analysis, continued, matched_point, numbers, relative_change
from .galerkin import element_breaks
from .lattice import MESH_ORDER, PANEL_LEVELS, mesh_error
from .modes import system_labels
from .results import ERROR_KEYS, FLUTTER_ERRORS, CertifiedAnalysis


def _float(x):
    return None if x is None else float(x)


#: Mach number above which a reported point is warned about, since the strip theory is incompressible
MACH_WARNING = 0.5


@dataclass(frozen=True, kw_only=True)
class WingAnalysis:
    """The certified analysis of one wing of a case (the case's own, or one store configuration).

    Attributes
    ----------
    certified : wingaero.results.CertifiedAnalysis
        Frequencies [Hz], divergence and flutter with their error estimates; with the Prandtl-Glauert
        correction each point at its own Mach number.
    mode_labels : tuple of str
        Names of the in-vacuo modes (:mod:`wingaero.modes`), lowest first.
    case : wingaero.cases.Case
        The case the wing belongs to (its air, search limit and tolerance).
    breaks : tuple of float
        Element breaks x2/l of the discretization [-].
    flow : wingaero.aerodynamics.Flow
        The flow the results are those of: the case's, with the doublet lattice's panel mesh.
    panels_converged : bool or None
        Whether the panel mesh's estimated error of every number is within ``flow.panel_tolerance``; None
        when the mesh was not refined (strip theory, or ``flow.panels`` given: no mesh error estimated).
    """

    certified: CertifiedAnalysis
    mode_labels: tuple
    case: object
    breaks: tuple
    flow: object
    panels_converged: object = None

    @property
    def flutter(self):
        """The certified :class:`~wingaero.results.FlutterPoint`."""
        return self.certified.flutter

    @property
    def divergence(self):
        """The certified :class:`~wingaero.results.Divergence`."""
        return self.certified.divergence

    def mach(self, speed):
        """Mach number of a free-stream ``speed`` [m/s] in the case's air (None: None)."""
        return None if speed is None else speed / self.case.air.speed_of_sound

    def equivalent_airspeed(self, speed):
        """Equivalent airspeed [m/s] of a free-stream ``speed`` [m/s] at the case's density (None: None)."""
        return None if speed is None else float(equivalent_airspeed(speed, self.case.flow.density))

    def margin(self):
        """min(V_F, V_D) [m/s], the search limit standing for a result that does not exist below it."""
        limit = self.case.max_speed
        return min(self.flutter.speed or limit, self.divergence.speed or limit)

    def to_json(self):
        """The keys of ``wingaero analyze --json`` for this wing (SI; free-stream speeds; None: none)."""
        r, case = self.certified, self.case
        f, d = r.flutter, r.divergence
        disc = r.discretization
        return {
            "natural_frequencies_hz": [float(x) for x in r.natural_frequencies],
            "mode_labels": list(self.mode_labels[:len(r.natural_frequencies)]),
            "divergence_speed_m_s": _float(d.speed),
            "divergence_dynamic_pressure_pa": _float(d.dynamic_pressure),
            "divergence_search_limit_m_s": case.max_speed,
            "flutter_speed_m_s": _float(f.speed),
            "flutter_frequency_hz": _float(f.frequency),
            "flutter_reduced_frequency": _float(f.reduced_frequency),
            "flutter_mode": None if f.mode is None else int(f.mode),
            "flutter_mode_label": None if f.mode is None else self.mode_labels[int(f.mode) - 1],
            "flutter_speed_pk_m_s": _float(f.pk_speed),
            "flutter_search_limit_m_s": case.max_speed,
            "density_kg_m3": case.flow.density,
            "altitude_m": case.air.altitude,
            "speed_of_sound_m_s": case.air.speed_of_sound,
            "compressibility": case.air.compressibility,
            "flutter_mach": self.mach(f.speed),
            "flutter_equivalent_airspeed_m_s": self.equivalent_airspeed(f.speed),
            "divergence_mach": self.mach(d.speed),
            "divergence_equivalent_airspeed_m_s": self.equivalent_airspeed(d.speed),
            "aerodynamics": self.flow.aerodynamics,
            "panels": None if self.flow.aerodynamics == "strip" else {
                "chordwise": self.flow.panels[0], "spanwise": self.flow.panels[1],
                "tolerance": None if case.fixed_panels else case.panel_tolerance, "converged": self.panels_converged,
                "mesh_error_included": not case.fixed_panels},
            "discretization_error": r.error.to_json(),
            "discretization": {"elements": disc.elements, "basis": disc.basis, "terms": disc.terms,
                               "element_breaks": [float(x) for x in self.breaks],
                               "unknowns": r.unknowns, "tolerance": case.tolerance, "converged": r.converged,
                               "certificate": r.certificate},
        }

    def mach_warning(self):
        """One line on the points above Mach :data:`MACH_WARNING`, or None."""
        high = [f"{kind} at {point.speed:.4g} m/s is Mach {self.mach(point.speed):.3g}"
                for kind, point in (("flutter", self.flutter), ("divergence", self.divergence))
                if (self.mach(point.speed) or 0) > MACH_WARNING]
        if not high:
            return None
        corrected = self.case.air.compressibility == "prandtl-glauert"
        if self.flow.aerodynamics == "doublet-lattice":
            return " and ".join(high) + f" (> {MACH_WARNING:g}): " + (
                "the doublet lattice is computed at each point's Mach number" if corrected else
                "the doublet lattice is incompressible (flow.compressibility = 'prandtl-glauert' computes it at "
                "each point's Mach number)")
        return (" and ".join(high) + f" (> {MACH_WARNING:g}): the strip theory is "
                + ("incompressible but for the Prandtl-Glauert lift-curve slope" if corrected else
                   "incompressible (flow.compressibility = 'prandtl-glauert' corrects its lift-curve slope)"))


@dataclass(frozen=True, kw_only=True)
class CaseAnalysis:
    """The certified analysis of a case: its own wing and each store configuration's.

    Attributes
    ----------
    title : str
    wing : WingAnalysis
        The wing with the case's top-level stores.
    configurations : dict
        Configuration name -> :class:`WingAnalysis`, in the case file's order (empty without
        ``[[configurations]]``).
    """

    title: str
    wing: WingAnalysis
    configurations: dict

    def per_configuration(self):
        """Configuration name -> :class:`WingAnalysis`; ``{"case": wing}`` for a case without configurations."""
        return dict(self.configurations) or {"case": self.wing}

    def to_json(self):
        """Exactly what ``wingaero analyze --json`` prints: the wing's keys, ``title`` and ``configurations``."""
        out = {"title": self.title, **self.wing.to_json()}
        if self.configurations:
            out["configurations"] = {name: w.to_json() for name, w in self.configurations.items()}
        return out

    def mach_warnings(self):
        """One-line warnings for the points above Mach :data:`MACH_WARNING`, one per wing."""
        out = []
        for name, w in [(None, self.wing), *self.configurations.items()]:
            line = w.mach_warning()
            if line:
                out.append(("" if name is None else f"configuration {name!r}: ") + line)
        return out


def _certified_wing(case, flow, wing, frequencies, disc):
    """The certified analysis of ``wing`` in ``flow``, each point at its own Mach number when the case asks for it."""
    r = certified_analysis(wing, flow, case.max_speed, count=frequencies, discretization=disc,
                           tolerance=case.tolerance, fixed=case.fixed_terms)
    if case.air.compressibility == "prandtl-glauert":
        def matched(kind):
            return matched_point(wing, flow, case.max_speed, case.air.speed_of_sound, kind, r, count=frequencies,
                                 discretization=disc, tolerance=case.tolerance, fixed=case.fixed_terms)
        divergence, r = matched("divergence"), matched("flutter")
        r = replace(r, divergence=divergence.divergence,
                    error=replace(r.error, divergence_speed=divergence.error.divergence_speed,
                                  divergence_dynamic_pressure=divergence.error.divergence_dynamic_pressure))
    return r


def _refined_panels(case, wing, frequencies, disc):
    """The certified analysis on the finest of :data:`~wingaero.lattice.PANEL_LEVELS`, its error estimates the sums
    of the Galerkin estimate and the panel mesh's (:func:`_mesh_errors`); with the flow of that mesh and whether the
    mesh's estimates are within ``flow.panel_tolerance``."""
    flows = [replace(case.flow, panels=panels) for panels in PANEL_LEVELS]
    levels = [_certified_wing(case, flow, wing, frequencies, disc) for flow in flows]
    fine, mesh = levels[-1], _mesh_errors([numbers(r) for r in levels])
    converged = all(np.all(np.asarray(e) <= case.panel_tolerance) for e in mesh.values())
    if not converged:
        worst = max(mesh, key=lambda k: float(np.max(mesh[k], initial=0.0)))
        warnings.warn(f"flow.panel_tolerance: not reached at {flows[-1].panels[0]} x {flows[-1].panels[1]} panels "
                      f"(estimated relative error {float(np.max(mesh[worst])):.1e} of {ERROR_KEYS[worst]}, asked "
                      f"{case.panel_tolerance:.0e})", RuntimeWarning, stacklevel=3)
    error = {name: e + mesh[name] for name, e in fine.error.present()}
    return replace(fine, error=replace(fine.error, **error)), flows[-1], converged


def _mesh_errors(levels):
    """Error-estimate field -> the panel mesh's estimated relative error of the finest level's value, from the
    values of every level (:func:`numbers`, coarsest first).

    A number the three meshes all find gets :func:`~wingaero.lattice.mesh_error`. Otherwise (a branch label, a
    number the coarsest mesh lacks, or a flutter number it finds on another branch: another point, not a coarser
    value of this one) the last two meshes' :func:`~wingaero.convergence.relative_change` over r^p − 1 as in
    :func:`~wingaero.lattice.mesh_error`: 0 when both agree that it does not exist, or on the branch, infinite when
    they disagree. A flutter number the two finer meshes find on different branches has no estimate (infinite):
    their change is the distance between two points, not an error of either.
    """
    counts = [chordwise for chordwise, _ in PANEL_LEVELS]
    out = {}
    for key, value in levels[-1].items():
        values = [level[key] for level in levels]
        branch = key not in FLUTTER_ERRORS or levels[0].get("flutter_mode") == levels[-1].get("flutter_mode")
        measured = branch and all(v is not None and not isinstance(v, (int, np.integer)) for v in values)
        if key in FLUTTER_ERRORS and levels[-2].get("flutter_mode") != levels[-1].get("flutter_mode"):
            out[key] = np.inf
        elif measured and len({np.shape(v) for v in values}) == 1:
            out[key] = mesh_error(values, counts)
        else:
            out[key] = relative_change(values[-2], values[-1]) / ((counts[-1] / counts[-2]) ** MESH_ORDER - 1)
    return out


def analyze_wing(case, wing, frequencies=8, start=None):
    """The :class:`WingAnalysis` of one wing of ``case``, certified to the case's ``solution.tolerance``; ``start``: a
    neighbouring wing's :class:`WingAnalysis`, whose discretization the refinement starts from
    (:func:`wingaero.convergence.continued`; not with fixed ``solution.terms``). With the doublet lattice and no
    ``flow.panels``, every mesh of :data:`~wingaero.lattice.PANEL_LEVELS` is computed (:func:`_refined_panels`)."""
    disc = case.discretization if case.fixed_terms or start is None else continued(case.discretization, start.certified)
    flow, panels_converged = case.flow, None
    if flow.aerodynamics == "doublet-lattice" and not case.fixed_panels:
        r, flow, panels_converged = _refined_panels(case, wing, frequencies, disc)
    else:
        r = _certified_wing(case, flow, wing, frequencies, disc)
    values = [x for x in (*r.natural_frequencies, r.divergence.dynamic_pressure, r.flutter.speed,
                          r.flutter.frequency) if x is not None]
    if not np.all(np.isfinite(values)):
        raise FloatingPointError("a result is not finite")
    labels = system_labels(r.system, max(frequencies, r.system.n_modes))
    breaks = element_breaks(wing) if r.discretization.elements == "stores" else (0.0, 1.0)
    return WingAnalysis(certified=r, mode_labels=tuple(labels), case=case, breaks=tuple(float(x) for x in breaks),
                        flow=flow, panels_converged=panels_converged)


def analyze(case, frequencies=8, start=None):
    """The certified analysis of a case (SI; speeds are free-stream V).

    Unless the case fixes ``solution.terms``, the discretization is refined until two
    successive ones agree within ``solution.tolerance`` on every reported number; each
    result carries its estimated relative error.

    Parameters
    ----------
    case : wingaero.cases.Case
        From :func:`wingaero.cases.load_case` or :func:`~wingaero.cases.parse_case`.
    frequencies : int
        Natural frequencies reported per wing.
    start : CaseAnalysis, optional
        The analysis of a neighbouring case (the previous point of a sweep): each wing's refinement
        starts from the discretization certified there, configuration by configuration
        (:func:`wingaero.convergence.continued`). The results are certified alike, but may come from a
        finer discretization than without ``start``.

    Returns
    -------
    CaseAnalysis
        ``to_json()`` is what ``wingaero analyze --json`` prints.
    """
    before = {} if start is None else start.configurations
    configurations = {name: analyze_wing(case, wing, frequencies, before.get(name)) for name, wing in case.configurations}
    return CaseAnalysis(title=case.title, wing=analyze_wing(case, case.wing, frequencies, start and start.wing),
                        configurations=configurations)


def _flutter_flow(case, result):
    """The flow of the flutter point of ``result`` (a :class:`WingAnalysis`): the case's, its slope corrected at the
    point's normal Mach number when the case asks for Prandtl-Glauert."""
    speed = result.flutter.speed
    if case.air.compressibility != "prandtl-glauert" or speed is None:
        return result.flow
    return replace(result.flow, prandtl_glauert_mach=result.mach(speed) * math.cos(case.wing.sweep_rad))


def _system(case, result):
    from .flutter import FlutterSystem
    return FlutterSystem(case.wing, _flutter_flow(case, result), result.certified.discretization)


def figure_datasets(case, result, branches=6, points=150):
    """The V-g/V-f (p-k) and the in-vacuo mode shapes of a case's wing at the discretization ``result``
    was certified at, for :func:`wingaero.plotting.case_figure`.

    The speeds run to 1.25 V_F, or to the search limit when there is no flutter. The doublet lattice's table ends
    at a reduced frequency: its diagram shows the branches whose k, taken at 1.5 times their in-vacuo frequency, is
    within the table from half that speed on (at least the lowest), from the speed where the highest of them is.
    With the Prandtl-Glauert
    correction the lift-curve slope is that of the flutter point's Mach number (the diagram then crosses
    zero there).

    Parameters
    ----------
    case : wingaero.cases.Case
        The case (its wing, flow and search limit).
    result : WingAnalysis
        The certified analysis of the case's wing (``analyze(case).wing``).
    branches : int
        Branches of the p-k diagram, lowest in-vacuo frequency first.
    points : int
        Speeds of the diagram, equally spaced from ``top / points`` to ``top``.

    Returns
    -------
    vg : xarray.Dataset or None
        The p-k diagram (damping and frequency of each branch against speed); None in vacuum
        (``flow.density`` = 0).
    shapes : xarray.Dataset
        The first three in-vacuo modes (:func:`wingaero.vibration.vibration_dataset`).
    """
    from .vibration import vibration_dataset
    system = _system(case, result)
    v = result.flutter.speed
    top = min(1.25 * v, case.max_speed) if v is not None else case.max_speed
    reach = 1.5 * system.omega_vacuum[:branches] * system.b / (system.aero.k_max * system.cos)
    branches = max(1, int(np.sum(reach <= 0.5 * top)))
    speeds = np.linspace(max(top / points, reach[branches - 1]), top, points)
    vg = system.vg_dataset(speeds, roots=system.pk_sweep(speeds, branches)) if case.flow.density > 0 else None
    return vg, vibration_dataset(case.wing, system.model.discretization, count=3)


def flutter_shape_dataset(case, result, eta=None):
    r"""The flutter eigenvector of a case's wing as a Dataset (dim ``eta``), for
    :func:`wingaero.plotting.flutter_animation`; None when ``result`` has no flutter.

    The neutral k-method eigenvector at the certified flutter point, on the discretization it was
    certified at, gives :math:`h(\eta)` and :math:`\theta(\eta)` as complex amplitudes of the motion
    :math:`\mathrm{Re}[(h, \theta)\, e^{i\omega_F t}]`, scaled together (their ratio is the eigenvector's) so that
    the larger of :math:`\max |h| / b` and :math:`\max |\theta|` is 1, and turned so that this entry is real and
    positive.

    Parameters
    ----------
    case : wingaero.cases.Case
    result : WingAnalysis
        Of the case's own wing (``analyze(case).wing``).
    eta : array_like, optional
        Spanwise stations x2/l [-] (41 by default).

    Returns
    -------
    xarray.Dataset or None
        ``h_real``, ``h_imag`` [m], ``theta_real``, ``theta_imag`` [rad]; attributes the flutter speed
        [m/s], frequency [Hz], branch and its label, the semispan, chord, elastic axis and sweep of the wing
    """
    import xarray as xr
    point = result.flutter
    if not point.found:
        return None
    system = _system(case, result)
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta, float)
    fields = system.model.fields_at(system.T @ system.neutral_shape(point), eta)
    h, theta = fields["h"], fields["theta"]
    both = np.concatenate([h / case.wing.semichord, theta])
    h, theta = (x / both[np.argmax(np.abs(both))] for x in (h, theta))
    wing = case.wing
    return xr.Dataset(
        {"h_real": ("eta", h.real, {"units": "m", "long_name": "plunge (up), in phase"}),
         "h_imag": ("eta", h.imag, {"units": "m", "long_name": "plunge (up), a quarter period ahead"}),
         "theta_real": ("eta", theta.real, {"units": "rad", "long_name": "twist (nose up), in phase"}),
         "theta_imag": ("eta", theta.imag, {"units": "rad", "long_name": "twist (nose up), a quarter period ahead"})},
        coords={"eta": ("eta", eta, {"units": "1", "long_name": "spanwise station x2/l"})},
        attrs={"title": case.title, "flutter_speed_m_s": point.speed, "flutter_frequency_hz": point.frequency,
               "flutter_mode": point.mode, "flutter_mode_label": result.mode_labels[point.mode - 1],
               "semispan": wing.semispan, "chord": wing.chord, "elastic_axis": wing.section.elastic_axis,
               "sweep_deg": wing.sweep})
