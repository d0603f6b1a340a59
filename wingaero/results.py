"""What an analysis yields: frozen, typed results with their units and error estimates.

Every layer above :mod:`wingaero.convergence` receives these objects, never tuples or
string-keyed dicts. A result that was not asked for is absent (``None`` in the
containing object); a result that was computed but does not exist below the search
limit is an object whose ``found`` is False. The JSON keys of :meth:`to_json` are the
stable interface printed by ``wingaero analyze --json``.
"""
from dataclasses import dataclass, fields
from typing import Optional

import numpy as np


@dataclass(frozen=True, kw_only=True)
class FlutterPoint:
    r"""The k-method flutter onset of one wing on one discretization, or that there is none.

    Attributes
    ----------
    max_speed : float
        Search limit [m/s]: the lowest neutral point below it is the onset.
    speed : float or None
        Free-stream flutter speed V_F [m/s]; None exactly when ``found`` is False.
    angular_frequency : float or None
        Flutter circular frequency omega_F [rad/s].
    reduced_frequency : float or None
        :math:`k_F = \omega_F b / (V_F \cos\Lambda)` [-].
    mode : int or None
        Critical branch, 1-based, numbered by in-vacuo frequency.
    pk_speed, pk_angular_frequency : float or None
        The same point found by the p-k method on the same matrices [m/s, rad/s]: a consistency check,
        None when it was not run or p-k found no neutral point within 2 % of ``speed``.
    evaluations : int
        Whole eigenproblems the k-method search solved (of the reduced search's size or the full one).
    search : str or None
        Which global search decided the critical crossing: "reduced" (on the lowest in-vacuo modes, its
        guard satisfied) or "full"; None when the point was refined from a nearby one's, or in vacuum (no search).
    """

    max_speed: float
    speed: Optional[float] = None
    angular_frequency: Optional[float] = None
    reduced_frequency: Optional[float] = None
    mode: Optional[int] = None
    pk_speed: Optional[float] = None
    pk_angular_frequency: Optional[float] = None
    evaluations: int = 0
    search: Optional[str] = None

    @property
    def found(self):
        """Whether a branch goes unstable below the search limit."""
        return self.speed is not None

    @property
    def frequency(self):
        """Flutter frequency f_F [Hz], or None."""
        return None if self.angular_frequency is None else self.angular_frequency / (2 * np.pi)


@dataclass(frozen=True, kw_only=True)
class Divergence:
    """The static divergence of one wing, or that there is none below the search limit.

    Attributes
    ----------
    max_speed : float
        Search limit [m/s]; a root above it is reported as none, like flutter.
    speed : float or None
        Free-stream divergence speed V_D [m/s]; None exactly when ``found`` is False.
    dynamic_pressure : float or None
        Divergence dynamic pressure of the normal flow, q_D [Pa].
    """

    max_speed: float
    speed: Optional[float] = None
    dynamic_pressure: Optional[float] = None

    @property
    def found(self):
        """Whether the wing diverges below the search limit."""
        return self.speed is not None


#: the error estimate's fields and the JSON keys (``discretization_error``) they are printed under
ERROR_KEYS = {"natural_frequencies": "natural_frequencies_hz", "divergence_speed": "divergence_speed_m_s",
              "divergence_dynamic_pressure": "divergence_dynamic_pressure_pa", "flutter_speed": "flutter_speed_m_s",
              "flutter_frequency": "flutter_frequency_hz", "flutter_reduced_frequency": "flutter_reduced_frequency",
              "flutter_mode": "flutter_mode"}
FLUTTER_ERRORS = ("flutter_speed", "flutter_frequency", "flutter_reduced_frequency", "flutter_mode")
DIVERGENCE_ERRORS = ("divergence_speed", "divergence_dynamic_pressure")


def _error_json(e):
    e = np.asarray(e, float)
    values = [float(x) if np.isfinite(x) else None for x in np.atleast_1d(e)]
    return values if e.ndim else values[0]


@dataclass(frozen=True, kw_only=True)
class ErrorEstimate:
    """Estimated relative discretization errors [-] of each result (None: not computed).

    Each is either ``ESTIMATE_GUARD`` times the result's estimated relative change to ``STEP``
    more terms, from its own discretization (:mod:`wingaero.enrichment`), or the relative change
    between two solved discretizations ``STEP`` terms apart (:mod:`wingaero.convergence`). It is 0
    where a result does not exist and the finer discretization confirms it, infinite where only one
    of two finds it. ``natural_frequencies`` is an array, one per mode; the branch label
    ``flutter_mode`` is 0 when it cannot change and infinite otherwise.

    Attributes
    ----------
    natural_frequencies : numpy.ndarray or None
        One per mode [-].
    divergence_speed : float or None
        Of the divergence speed [-].
    divergence_dynamic_pressure : float or None
        Of the divergence dynamic pressure [-].
    flutter_speed : float or None
        Of the flutter speed [-].
    flutter_frequency : float or None
        Of the flutter frequency [-].
    flutter_reduced_frequency : float or None
        Of the flutter point's reduced frequency [-].
    flutter_mode : float or None
        Of the flutter branch's number: 0 or infinite.
    """

    natural_frequencies: Optional[np.ndarray] = None
    divergence_speed: Optional[float] = None
    divergence_dynamic_pressure: Optional[float] = None
    flutter_speed: Optional[float] = None
    flutter_frequency: Optional[float] = None
    flutter_reduced_frequency: Optional[float] = None
    flutter_mode: Optional[float] = None

    def present(self):
        """(field name, error) of the computed results, in field order."""
        return [(f.name, getattr(self, f.name)) for f in fields(self) if getattr(self, f.name) is not None]

    def largest(self, *names):
        """The largest error of the named fields (all computed ones by default); 0 when none is computed."""
        chosen = [e for n, e in self.present() if not names or n in names]
        return max((float(np.max(e, initial=0.0)) for e in chosen), default=0.0)

    @property
    def worst(self):
        """The largest estimated relative error of any result."""
        return self.largest()

    def to_json(self):
        """``discretization_error`` of ``analyze --json``: JSON key -> error (None where infinite)."""
        return {ERROR_KEYS[n]: _error_json(e) for n, e in self.present()}


@dataclass(frozen=True, kw_only=True)
class CertifiedAnalysis:
    """Natural frequencies, divergence and flutter of one wing, certified by their error estimates.

    Attributes
    ----------
    natural_frequencies : numpy.ndarray or None
        In-vacuo natural frequencies [Hz], lowest first; None when not asked for.
    divergence : Divergence or None
        None when not asked for (or the flow has no density).
    flutter : FlutterPoint or None
        None when not asked for.
    error : ErrorEstimate
        Estimated relative discretization error of each result.
    discretization : wingaero.galerkin.Discretization
        The discretization the results are those of.
    unknowns : int
        Degrees of freedom of that discretization.
    tolerance : float
        Relative discretization error asked of every result.
    converged : bool
        Whether every error estimate is within ``tolerance``.
    system : wingaero.flutter.FlutterSystem
        The reduced matrices of ``discretization`` (for mode shapes, labels and V-g diagrams).
    certificate : str
        How the errors were found: "estimate" (on ``discretization`` alone, :mod:`wingaero.enrichment`) or
        "two discretizations" (the change from the coarser one solved, or to the finer one with fixed terms).
    """

    natural_frequencies: Optional[np.ndarray]
    divergence: Optional[Divergence]
    flutter: Optional[FlutterPoint]
    error: ErrorEstimate
    discretization: object
    unknowns: int
    tolerance: float
    converged: bool
    system: object
    certificate: str = "two discretizations"

    @property
    def worst(self):
        """The largest estimated relative error of any result."""
        return self.error.worst
