r"""The k-method's global search: branches tracked over a grid of reduced frequencies, and their crossings.

The paper's reduced system, Eq. (20),

.. math::

    K a = \omega^2 \left[M + A(k)\right] a, \qquad k = \frac{\omega b}{V \cos\Lambda},

is solved for given :math:`k`: :math:`\mu = 1/\omega^2` are the eigenvalues of :math:`K^{-1} (M + A(k))`;
:math:`\mu = (1 + i g) / \omega^2` defines the frequency :math:`\omega` and the artificial damping :math:`g`
required for harmonic motion (:math:`g > 0`: unstable). On a decreasing grid of :math:`k` the branches are followed
by their shapes (:mod:`wingaero.tracking`), numbered by their in-vacuo frequency, and every place where one may
reach :math:`g = 0` is a :class:`Crossing`, refined by :mod:`wingaero.refine`. The grid may also be solved on the
lowest in-vacuo modes (:func:`modal_sweep`), with the truncation's effect estimated, and trusted only where that
estimate cannot change a crossing (:func:`decided`); :func:`modal_branch` gives one of its branches at any k.

The grid's functions (:func:`k_grid`, :func:`k_sweep`, :func:`modal_sweep`) take the ``system`` (a
:class:`wingaero.flutter.FlutterSystem`) whose matrices they solve.
"""
from dataclasses import dataclass

import numpy as np

from .tracking import assignment_margins, mac, track


@dataclass(frozen=True)
class KGrid:
    """Tracked k-method branches on a decreasing grid of reduced frequencies (:func:`k_sweep`).

    ``k`` (point,); ``omega`` [rad/s], ``g`` [-] and ``speed`` V [m/s] (point, branch); ``shapes``
    (point, unknown, branch): each branch's eigenvector, branches numbered by in-vacuo frequency from 0.
    """

    k: np.ndarray
    omega: np.ndarray
    g: np.ndarray
    speed: np.ndarray
    shapes: np.ndarray


@dataclass(frozen=True)
class Crossing:
    r"""Where the flutter search refines a branch of a :class:`KGrid`.

    ``kind`` "root": g changes sign between ``bracket`` = (k[j + 1], k[j]). "hump": g has an interior
    maximum just below zero at k[j], so it may be positive somewhere in ``bracket`` = (k[j + 1], k[j - 1]).
    "pole": at one end of ``bracket`` = (k[j + 1], k[j]) the real part of the eigenvalue :math:`\mu` is not
    positive (no real frequency) and its imaginary part changes sign across the bracket, so
    :math:`g = \mathrm{Im}\,\mu / \mathrm{Re}\,\mu` may reach zero before :math:`\mathrm{Re}\,\mu` does.
    ``speed``: the lowest grid speed of the bracket [m/s]; ``branch``: 0-based; ``shape``: the branch's
    eigenvector at k[j], which the refinement follows.
    """

    speed: float
    branch: int
    kind: str
    bracket: tuple
    shape: np.ndarray


@dataclass(frozen=True)
class ModalGrid(KGrid):
    r"""A :class:`KGrid` of the reduced search (:func:`modal_sweep`) on the lowest ``modes``
    in-vacuo modes, its ``omega``, ``g`` and ``speed`` from the eigenvalues ``mu`` :math:`= (1 + i g) / \omega^2`
    [s²] corrected by the truncation estimate. ``correction`` [s²] and ``g_change`` [-] (point, branch): that
    correction of ``mu`` and how much it moved ``g``, the estimate of the truncation's effect. ``reach`` (point,):
    :math:`(b / (k \cos\Lambda))^2` [m²], so that a branch is at the speed :math:`V` [m/s] where
    :math:`\mathrm{Re}\,\mu = \mathrm{reach} / V^2`. ``assignment_margin`` (point, branch): how clearly each branch
    was told apart from the others there, the least MAC that swapping it with another eigenvector would lose.
    ``shapes`` are on the reduced coordinates of the full discretization."""

    modes: int
    mu: np.ndarray
    correction: np.ndarray
    g_change: np.ndarray
    reach: np.ndarray
    assignment_margin: np.ndarray


#: in-vacuo modes of the reduced global search beyond the tracked branches (:func:`modal_sweep`)
SEARCH_EXTRA_MODES = 2
#: the reduced search's crossings are accepted when every decision of :func:`crossings` below the flutter
#: speed stays the same for any change of g up to GUARD times its estimated truncation effect (and of mu
#: likewise, for which points may lie below it); below flutter the second-order estimate was measured at 0.78-1.14
#: times the true effect (book, "Numerical checks"), so GUARD = 3 leaves a wide margin
GUARD = 3.0
#: the reduced search's branch assignments are accepted where they beat any other by at least this much MAC
#: (``ModalGrid.assignment_margin``); near a coalescence the choice is a toss-up, which the truncation to the
#: lowest modes can turn either way
ASSIGNMENT_MARGIN = 0.05


def k_branch(mu):
    """Circular frequency omega [rad/s] (NaN where Re mu <= 0) and damping g [-] of the eigenvalues ``mu`` [s²]."""
    omega = 1 / np.sqrt(np.where(mu.real > 0, mu.real, np.nan))
    return omega, mu.imag / mu.real


def k_grid(system, max_speed, points=24):
    """Reduced frequencies covering speeds from ~max_speed/60 to max_speed for every tracked branch, no higher
    than the aerodynamic operator holds (``aero.k_max``: the doublet lattice's table ends there)."""
    w = system.omega_vacuum[: system.n_modes]
    k_min = 0.4 * w[0] * system.b / (max_speed * system.cos)
    k_max = min(60 * w[-1] * system.b / (max_speed * system.cos), system.aero.k_max)
    return np.geomspace(k_max, k_min, points)


def k_sweep(system, k, min_mac=0.9, max_points=400):
    """Tracked k-method branches on a decreasing grid of k (a :class:`KGrid`).

    Where a branch's shape changes between neighbouring grid points by more than
    ``min_mac`` allows (a frequency veering or crossing), the grid is bisected
    until every step is followed unambiguously.
    """
    k, mu, vec, sel = track(np.asarray(k, float), system.k_eigen, lambda v: v, system.vacuum_shapes[:, : system.n_modes],
                            min_mac, max_points)
    return _grid(system, k, np.take_along_axis(mu, sel, axis=1), np.take_along_axis(vec, sel[:, None, :], axis=2))


def _grid(system, k, mu, shapes):
    omega, g = k_branch(mu)
    return KGrid(k, omega, g, omega * system.b / (k[:, None] * system.cos), shapes)


def modal_sweep(system, k, modes=None, min_mac=0.9, max_points=400):
    r"""The k-method branches on the lowest in-vacuo modes, with the truncation's effect estimated (a :class:`ModalGrid`).

    The eigenproblem of :func:`k_sweep` written on all in-vacuo modes :math:`\Phi` (K-normalised,
    :math:`\Phi^T K \Phi = I`) is :math:`D(k) = \mathrm{diag}(1/\omega_i^2) + \Phi^T A(k) \Phi`, with the same
    eigenvalues. Its leading ``modes`` x ``modes`` block :math:`D_{11}` (default: the tracked branches and
    :data:`SEARCH_EXTRA_MODES` more) is solved and tracked like :func:`k_sweep` (shapes
    compared on the reduced coordinates, :math:`\Phi_1 y`). For each tracked eigenpair :math:`(\lambda, y)`,
    with left eigenvector :math:`x` normalised to :math:`x^H y = 1`, the rest of :math:`D`, eliminated exactly,
    changes :math:`\lambda` to a root of
    :math:`\lambda = x^H [D_{11} + D_{12} (\lambda - D_{22})^{-1} D_{21}] y`; its first step, with :math:`D_{22}`
    replaced by its diagonal (the higher modes' :math:`1/\omega^2`, barely coupled by the air),

    .. math::

        \delta = x^H D_{12} (\lambda - \mathrm{diag}\, D_{22})^{-1} D_{21}\, y,

    is the truncation's estimated effect: the grid holds :math:`\lambda + \delta` (book, "Derivation", the grid on
    the in-vacuo modes).

    Parameters
    ----------
    system : wingaero.flutter.FlutterSystem
        The matrices, with their in-vacuo modes.
    k : numpy.ndarray
        Decreasing reduced frequencies [-] (bisected where the tracking needs it, as for :func:`k_sweep`).
    modes : int, optional
        In-vacuo modes kept [-].
    min_mac, max_points
        As for :func:`k_sweep`.

    Returns
    -------
    ModalGrid
        ``mu`` = lambda + delta, ``correction`` = delta [s^2], ``g_change`` how much delta moved g [-].
    """
    flexibility = system.modal_flexibility
    m = min(system.n_modes + SEARCH_EXTRA_MODES if modes is None else modes, flexibility.size)
    if m < system.n_modes:
        raise ValueError(f"modes: at least the {system.n_modes} tracked branches (got {modes})")
    phi = system.vacuum_shapes[:, :m]

    def eigen(kk):
        return np.linalg.eig(_modal_matrix(system, system.aero.k_weights(kk), m))
    def lift(v):  # unit shapes on the full discretization's coordinates
        shapes = phi @ v
        return shapes / np.linalg.norm(shapes, axis=-2, keepdims=True)
    k, lam, V, sel = track(np.asarray(k, float), eigen, lift, phi[:, : system.n_modes], min_mac, max_points)
    margin = assignment_margins(phi[:, : system.n_modes], lift(V), sel)
    y = np.take_along_axis(V, sel[:, None, :], axis=2)  # (point, mode, branch)
    xh = np.take_along_axis(np.linalg.inv(V), sel[:, :, None], axis=1)  # left eigenvectors, x^H y = 1
    lam = np.take_along_axis(lam, sel, axis=1)
    delta = _truncation(system, system.aero.k_weights(k), lam, y, xh)
    reduced, grid = _grid(system, k, lam, phi @ y), _grid(system, k, lam + delta, phi @ y)
    return ModalGrid(**vars(grid), modes=m, mu=lam + delta, correction=delta, g_change=np.abs(grid.g - reduced.g),
                     reach=(system.b / (k * system.cos)) ** 2, assignment_margin=margin)


def _modal_matrix(system, W, m):
    """D_11 of Eq. (eq-modal-k) on the lowest ``m`` in-vacuo modes at the aerodynamic operator's weights ``W``
    (``aero.k_weights`` of the reduced frequencies, (..., term)), stacked over them."""
    A = system.modal_term_matrices[:, :m, :m].reshape(len(system.modal_term_matrices), -1)
    return np.diag(system.modal_flexibility[:m]) + (W @ A).reshape(W.shape[:-1] + (m, m))


def _truncation(system, W, lam, y, xh):
    """delta of Eq. (eq-truncation) (point, branch) for the eigenvalues ``lam`` (point, branch) of D_11 at the
    weights ``W`` (point, term), their right eigenvectors ``y`` (point, mode, branch) and left ones ``xh``
    (point, branch, mode)."""
    m, A, flexibility = y.shape[1], system.modal_term_matrices, system.modal_flexibility
    D12 = np.einsum("pt,tij->pij", W, A[:, :m, m:])
    D21 = np.einsum("pt,tij->pij", W, A[:, m:, :m])
    d22 = flexibility[m:] + np.einsum("pt,ti->pi", W, np.diagonal(A[:, m:, m:], axis1=1, axis2=2))
    with np.errstate(divide="ignore", invalid="ignore"):  # an exact tie gives inf, which decided() refuses
        z = (D21 @ y) / (lam[:, None, :] - d22[:, :, None])
    return np.einsum("pbi,pij,pjb->pb", xh, D12, z)


def modal_branch(system, k, ref, modes):
    """The eigenvalue mu [s²] of the branch whose shape best matches ``ref`` at the reduced frequency ``k``, on the
    lowest ``modes`` in-vacuo modes corrected by the truncation estimate as on :func:`modal_sweep`'s grid, its
    correction delta [s²] and its unit shape on the full discretization's coordinates: the grid's branch between its
    points."""
    W = system.aero.k_weights(np.array([k]))
    lam, V = np.linalg.eig(_modal_matrix(system, W, modes))
    shapes = system.vacuum_shapes[:, :modes] @ V[0]
    i = np.argmax(mac(ref[:, None], shapes)[0])  # the branch by the tracking's own rule
    xh = np.linalg.inv(V[0])[i]
    delta = _truncation(system, W, lam[:, i:i + 1], V[:, :, i:i + 1], xh[None, None, :])[0, 0]
    return lam[0, i] + delta, delta, shapes[:, i] / np.linalg.norm(shapes[:, i])


def decided(grid, limit, guard=GUARD):
    """Whether the truncation estimate of the :class:`ModalGrid` ``grid`` cannot change what :func:`crossings`
    finds below the speed ``limit`` [m/s]: every sign of g and of Re mu and every comparison behind a hump holds for any
    change of g up to ``guard`` times ``g_change``, on this grid (the full search's grid may hold other bisection
    points), at every point that may lie below ``limit`` (where Re mu
    may reach ``reach`` / limit^2 for a change of mu up to ``guard`` times abs(``correction``)), and every
    branch with a crossing below ``limit`` was assigned there by at least :data:`ASSIGNMENT_MARGIN`.

    Parameters
    ----------
    grid : ModalGrid
    limit : float
        The flutter speed found on it, or the search limit when there is none [m/s].
    guard : float
        The factor on the estimates [-].

    Returns
    -------
    bool
    """
    g, u = grid.g, guard * grid.g_change
    with np.errstate(invalid="ignore"):
        low = ~(grid.mu.real + guard * np.abs(grid.correction) < grid.reach[:, None] / limit**2)
        pair = low[:-1] | low[1:]
        # an assignment the truncation could tip (coalescing branches) may give a crossing another label: the
        # branches with a crossing below the limit must have been told apart clearly wherever they may lie below it
        crossing = np.isin(np.arange(g.shape[1]), [c.branch for c in crossings(grid, limit)])
        steps = np.vstack([low[:1], pair])
        if np.any(steps[:, crossing] & ~(grid.assignment_margin[:, crossing] > ASSIGNMENT_MARGIN)):
            return False
        # the sign of Re mu too: where it changes lies a pole (crossings), which the truncation must not move
        sure = np.isfinite(g) & (np.abs(g) > u) & (np.abs(grid.mu.real) > guard * np.abs(grid.correction))
        if not np.all(sure[:-1] & sure[1:] | ~pair):
            return False

        def holds(a, b, ua, ub):  # a > b, or a < b, whatever the change
            return np.abs(a - b) > ua + ub
        before, here, after = g[:-2], g[1:-1], g[2:]
        ub, uh, ua = u[:-2], u[1:-1], u[2:]
        rising, falling = holds(before, here, ub, uh), holds(here, after, uh, ua)
        high = holds(here, -0.05, uh, 0.0)
        hump_sure = (rising & falling & high) | (rising & (before > here)) | (falling & (here < after)) | (high & (here <= -0.05))
        return bool(np.all(hump_sure | ~(low[:-2] | low[1:-1] | low[2:])))


def neutral_steps(g, speed):
    """Where a branch's neutral point may lie between neighbouring grid points j and j + 1 (arrays (point, ...) of g
    and speed, NaN where Re mu <= 0): ``root``, g changes sign between two points with real frequencies; ``pole``,
    Re mu <= 0 at one end only and Im mu changes sign across the step (g = Im mu / Re mu has the same sign at both
    ends), so that g may reach zero before Re mu does, between grid points too close to the pole to show it."""
    g0, g1, V0, V1 = g[:-1], g[1:], speed[:-1], speed[1:]
    with np.errstate(invalid="ignore"):
        both = np.isfinite(g0) & np.isfinite(g1)
        real0, real1 = np.isfinite(V0), np.isfinite(V1)
        return both & real0 & real1 & (g0 * g1 <= 0) & (g0 != g1), both & (real0 ^ real1) & (g0 * g1 > 0)


def crossings(grid, max_speed):
    """The :class:`Crossing` s of ``grid`` below ``max_speed``, branch by branch, in grid order.

    Every sign change of g between k[j] and k[j + 1] is a root; every step into or out of Re mu <= 0 across
    which Im mu changes sign is a pole; every interior maximum of g at k[j] just below zero,
    above -0.05, that is not a root is a hump.
    """
    g, V, k = grid.g, grid.speed, grid.k
    g0, g1, V0, V1 = g[:-1], g[1:], V[:-1], V[1:]
    root, pole = neutral_steps(g, V)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(g0) & np.isfinite(g1) & np.isfinite(V0) & np.isfinite(V1) & (np.minimum(V0, V1) <= max_speed)
        root &= ok
        pole &= np.fmin(V0, V1) <= max_speed
        before = np.vstack([np.full((1, g.shape[1]), np.nan), g[:-2]])  # g[j - 1]
        hump = ok & ~root & np.isfinite(before) & (before < g0) & (g0 > g1) & (g0 > -0.05)
        v_before = np.vstack([np.full((1, g.shape[1]), np.nan), V[:-2]])
        speed = np.where(root | pole, np.fmin(V0, V1), np.where(V1 < v_before, V1, v_before))
    kinds = np.where(root, "root", np.where(pole, "pole", "hump"))
    return [Crossing(speed[j, m], m, str(kinds[j, m]), (k[j + 1], k[j - 1]) if kinds[j, m] == "hump" else (k[j + 1], k[j]),
                     grid.shapes[j][:, m])
            for m, j in zip(*np.nonzero((root | pole | hump).T))]
