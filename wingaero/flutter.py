r"""Flutter: the reduced system of one wing in one flow, and the search for its flutter onset.

The paper's reduced system, Eq. (20),

.. math::

    K a = \omega^2 \left[M + A(k)\right] a, \qquad k = \frac{\omega b}{V \cos\Lambda},

with :math:`A(k)` from the aerodynamic operator it is handed (:func:`wingaero.aerodynamics.operator`), is solved
by the paper's k-method (eigenvalues :math:`\mu = (1 + i g)/\omega^2` of :math:`K^{-1}(M + A(k))`, flutter at
:math:`g = 0`) and checked by the p-k method. :class:`FlutterSystem` holds the matrices; the search is composed
of one module a job:

* :mod:`wingaero.tracking`: branches followed by their shapes (MAC), on any stacked eigenproblem;
* :mod:`wingaero.kmethod`: the branches on a grid of reduced frequencies, on the full discretization or its
  lowest in-vacuo modes, and their crossings of :math:`g = 0`;
* :mod:`wingaero.refine`: the crossings refined to neutral points, and a neutral point found near a known one;
* :mod:`wingaero.pk`: the p-k roots at given speeds, the p-k flutter point and the V-g dataset.

The methods of :class:`FlutterSystem` named like the functions of those modules call them on the system.
"""
from dataclasses import replace
from functools import cached_property

import numpy as np

from . import kmethod, pk, refine
from .aerodynamics import Flow, operator
from .galerkin import Discretization, GalerkinModel
from .results import FlutterPoint


class FlutterSystem:
    """Reduced structural and aerodynamic matrices of one wing in one flow.

    Parameters
    ----------
    wing : wingaero.wing.Wing
        The wing, with its stores.
    flow : wingaero.aerodynamics.Flow
        The air and the strip theory's options.
    discretization : wingaero.galerkin.Discretization
        Terms, basis and element layout of the Galerkin model.
    modes : int
        Flutter branches tracked, one from each in-vacuo mode, lowest frequency first (at most the
        model's number of modes).
    """

    def __init__(self, wing, flow=Flow(), discretization=Discretization(), modes=6):
        self.wing, self.flow = wing, flow
        self.model = GalerkinModel(wing, discretization)
        self.T = self.model.reduction()
        self.K, self.M = self.model.reduced_matrices()
        self.aero = operator(self.model, flow, self.T)
        w2, vac = self.model.vacuum_modes()
        self.omega_vacuum = np.sqrt(w2)
        self.vacuum_shapes = vac
        self.n_modes = min(modes, w2.size)
        self._Kinv = np.linalg.inv(self.K)
        # K^-1 (M + A(k)) is K^-1 M plus the K^-1 A_i weighted by the aerodynamic operator's functions of k
        self._Kinv_M = self._Kinv @ self.M
        self._Kinv_A = (self._Kinv @ self.aero.term_matrices).reshape(len(self.aero.term_matrices), -1)
        self.b = wing.semichord
        self.cos = np.cos(wing.sweep_rad)
        #: K^-1 M on the in-vacuo modes (K-normalised), 1/omega_i^2 [s²]
        self.modal_flexibility = 1 / w2
        self._whole = None  # (k, eigenpairs): the last whole eigenproblem at a single k (k_eigen)

    @cached_property
    def modal_term_matrices(self):
        """The aerodynamic operator's term matrices on all in-vacuo modes, Phi^T A_i Phi (only a search on the
        modes needs them)."""
        return self.vacuum_shapes.T @ self.aero.term_matrices @ self.vacuum_shapes

    # --- the matrices ---------------------------------------------------------
    def k_matrix(self, k):
        r"""The matrix :math:`K^{-1} (M + A(k))`, stacked over the shape of ``k``."""
        k = np.asarray(k, float)
        n = self.K.shape[0]
        return self._Kinv_M + (self.aero.k_weights(k) @ self._Kinv_A).reshape(k.shape + (n, n))

    def k_eigen(self, k):
        r"""Eigenvalues :math:`\mu` (..., n) and vectors (..., n, n) of :math:`K^{-1} (M + A(k))`. At a single k the last
        whole eigenproblem solved is kept, and returned read-only: the flutter point's is asked for again, for its
        shape and the p-k check, after its confirmation."""
        k = np.asarray(k, float)
        if k.ndim:
            return np.linalg.eig(self.k_matrix(k))
        if self._whole is None or self._whole[0] != float(k):
            pairs = np.linalg.eig(self.k_matrix(k))
            for a in pairs:
                a.flags.writeable = False
            self._whole = float(k), pairs
        return self._whole[1]

    def pk_matrix(self, speed, k):
        """The p-k matrix of :func:`wingaero.pk.pk_matrix` at ``speed`` [m/s], stacked over ``k``."""
        U = speed * self.cos
        return pk.pk_matrix(self.K, self.M, self.aero.matrix, U / self.b, k)

    # --- the search -----------------------------------------------------------
    def k_grid(self, max_speed, points=24):
        """:func:`wingaero.kmethod.k_grid` of this system."""
        return kmethod.k_grid(self, max_speed, points)

    def k_sweep(self, k, min_mac=0.9, max_points=400):
        """:func:`wingaero.kmethod.k_sweep` of this system."""
        return kmethod.k_sweep(self, k, min_mac, max_points)

    def modal_sweep(self, k, modes=None, min_mac=0.9, max_points=400):
        """:func:`wingaero.kmethod.modal_sweep` of this system."""
        return kmethod.modal_sweep(self, k, modes, min_mac, max_points)

    def flutter(self, max_speed=1000.0, points=24, pk_check=True, branch=None, search="reduced"):
        """Lowest speed at which a branch goes from stable (g < 0) to unstable, below ``max_speed``.

        Every branch is stable as V -> 0, so the lowest-speed neutral point (g = 0)
        of any branch is the onset of flutter, whichever way g and V run there (near
        flutter V(k) often turns back, so the sign of dg/dV along a k-branch is no
        guide). Crossings on the k-grid are refined on the full discretization, by Brent's method, or
        (a sign change of the grid on the in-vacuo modes) from the modes' root by the secant method
        (:func:`wingaero.refine.modal_root`); interior maxima of g just below zero are maximised first so that
        a hump mode unstable only between two grid points is caught. ``branch`` (1-based):
        the onset of that branch alone.

        ``search``: "full" tracks the k-grid on the full discretization; "reduced" (default)
        on its lowest in-vacuo modes (:meth:`modal_sweep`), and keeps the result only when the
        truncation estimate cannot change any crossing below it (:func:`wingaero.kmethod.decided`); otherwise
        the full search is run. Either way the point is refined on the full discretization.
        """
        if search not in ("reduced", "full"):
            raise ValueError(f"search: 'reduced' or 'full' (got {search!r})")
        if self.flow.density == 0:
            return FlutterPoint(max_speed=max_speed)
        k, spent = self.k_grid(max_speed, points), 0
        if search == "reduced" and self.modal_flexibility.size > self.n_modes + kmethod.SEARCH_EXTRA_MODES:
            grid = self.modal_sweep(k)
            best, shape, evaluations, lost = refine.lowest_point(self, grid, max_speed, branch)
            if not lost and kmethod.decided(grid, max_speed if best is None else best.speed):
                return self._finish(best, shape, evaluations + grid.k.size, max_speed, pk_check, "reduced")
            spent = evaluations + grid.k.size
        for _ in range(refine.RETRACK_DEPTH):
            grid = self.k_sweep(k)
            best, shape, evaluations, lost = refine.lowest_point(self, grid, max_speed, branch)
            spent += evaluations + grid.k.size
            if not lost:
                break
            # a sign change that no tracking of its branch reproduces: the grid's step swapped two branches (near a
            # coalescence two shapes can match across a wide step); track every branch again with points inside it
            inside = [np.geomspace(hi, lo, refine.RETRACK_POINTS)[1:-1] for lo, hi in lost]
            k = np.unique(np.concatenate([grid.k, *inside]))[::-1]
        return self._finish(best, shape, spent, max_speed, pk_check, "full")

    def _finish(self, best, shape, evaluations, max_speed, pk_check, search):
        if best is None:
            return FlutterPoint(max_speed=max_speed, evaluations=evaluations, search=search)
        if pk_check:
            pk_speed, pk_omega = self.pk_flutter(best.speed, best.angular_frequency, shape)
            best = replace(best, pk_speed=pk_speed, pk_angular_frequency=pk_omega)
        return replace(best, evaluations=evaluations, search=search)

    def flutter_near(self, guess, max_speed=1000.0, follow=True):
        """:func:`wingaero.refine.flutter_near` of this system."""
        return refine.flutter_near(self, guess, max_speed, follow)

    def neutral_shape(self, point):
        """Shape of the k-method eigenvalue closest to the neutral one, 1 / omega^2, at ``point``'s k."""
        return refine.neutral_eigenpair(self, point)[1]

    def pk_track(self, speed, omega, ref, tol=1e-10, iterations=40, follow=True):
        """:func:`wingaero.pk.pk_track` of this system."""
        return pk.pk_track(self, speed, omega, ref, tol, iterations, follow)

    def pk_sweep(self, speeds, branches=None):
        """:func:`wingaero.pk.pk_sweep` of this system."""
        return pk.pk_sweep(self, speeds, branches)

    def pk_flutter(self, speed, omega, vec):
        """:func:`wingaero.pk.pk_flutter` of this system."""
        return pk.pk_flutter(self, speed, omega, vec)

    def vg_dataset(self, speeds, omega_h=None, roots=None):
        """:func:`wingaero.pk.vg_dataset` of this system."""
        return pk.vg_dataset(self, speeds, omega_h, roots)


def flutter_point(wing, flow=Flow(), discretization=Discretization(), max_speed=1000.0, **kwargs):
    """Flutter speed, frequency, reduced frequency and mode of a wing (k-method, p-k checked)."""
    return FlutterSystem(wing, flow, discretization).flutter(max_speed, **kwargs)
