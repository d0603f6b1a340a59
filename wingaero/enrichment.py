r"""A result's discretization error estimated on its own discretization, from the next terms of every field.

The trial functions nest: the space of n terms per field lies inside that of n + ``STEP`` (Legendre bubbles
of higher degree are added, the end functions stay). Write the finer space as the coarser one, embedded by
:math:`E`, plus a complement :math:`F`. Every result here is an eigenvalue :math:`\lambda` of a pencil
:math:`L(\lambda) = A - \lambda B`; on the finer space it is a root of the Schur complement

.. math::

    S(\lambda) = E^H L E - E^H L F \,(F^H L F)^{-1} F^H L E .

From the coarser eigenpair :math:`(\lambda_0, x)`, left eigenvector :math:`y`, one Newton step on
:math:`y^H S(\lambda) x = 0` gives the enrichment's change of the eigenvalue without solving the finer problem,

.. math::

    \delta\lambda = -\frac{s^H (F^H L(\lambda_0) F)^{-1} r}{Y^H B X},

with :math:`r = F^H L(\lambda_0) X`, :math:`s = F^H L(\lambda_0)^H Y`, :math:`X = E x`, :math:`Y = E y`,

second order in the residual :math:`r` (book, "Derivation", the certificate on one discretization). The
residual's part on the coarser space vanishes (it is a Galerkin solution), so only :math:`F^H L X` enters. The
step is sharp only when the coupling :math:`F^H L E` is small: the complement is taken K-orthogonal to the
coarser space (:math:`F^H K E = 0`, the hierarchical surplus), so that only mass and air couple the two; with the
plain orthogonal complement the thin plate's shear stiffness couples them strongly and the step falls short by
an order of magnitude.
The pencils are Eq. (20) in the k-method's form :math:`M + A(k) - \mu K` (flutter, at the neutral point), the
in-vacuo :math:`K - \omega^2 M` and the static :math:`A_s - \mu K` (divergence, :math:`q_n = 1/\mu`), all on the
coefficient vector q; the condensed coordinates a of the solver enter through q = T a, which is exact.
"""
import functools

import numpy as np
import scipy.linalg

from .aerodynamics import operator
from .galerkin import GalerkinModel
from .refine import JUMP_G
from .static import divergence_pressure, divergence_speed, static_aero_matrix

#: largest residual of representing the coarser trial functions on the finer ones [-] (they nest exactly)
NESTED = 1e-9


def embedding(coarse, fine):
    """The matrix E with q_fine = E q_coarse for the same fields (both :class:`~wingaero.galerkin.GalerkinModel` of one wing).

    Each field's coarser functions, written as Legendre coefficients element by element, are solved for on the
    finer basis; they nest, so the fit is exact (checked against :data:`NESTED`).

    Parameters
    ----------
    coarse, fine : wingaero.galerkin.GalerkinModel
        The same wing with fewer and more terms per field.

    Returns
    -------
    numpy.ndarray
        E (fine.ndof, coarse.ndof), read-only.

    Raises
    ------
    ValueError
        Naming ``solution.terms``, when the coarser functions are not among the finer ones (another wing's breaks).
    """
    return _nesting(tuple(coarse.bases.items()), tuple(fine.bases.items()))[0]


@functools.lru_cache(maxsize=64)
def _nesting(coarse, fine):
    """E (:func:`embedding`) and an orthonormal basis of its complement (the null space of E^T) for the fields'
    ``coarse`` and ``fine`` bases ((field, FieldBasis) pairs in block order). Both depend on the layout alone, not
    on the laminate, the stores' inertia or the flow, so a sweep's points share them; the bases are cached and
    immutable, which makes them the key."""
    sizes = [[b.size for _, b in bases] for bases in (coarse, fine)]
    rows, cols = (np.concatenate([[0], np.cumsum(n)]) for n in sizes[::-1])
    E = np.zeros((rows[-1], cols[-1]))
    if [field for field, _ in coarse] != [field for field, _ in fine]:
        raise ValueError("solution.terms: the two discretizations are of wings with other fields "
                         f"({[f for f, _ in coarse]} against {[f for f, _ in fine]})")
    for i, ((field, bc), (_, bf)) in enumerate(zip(coarse, fine)):
        pc, pf = bc.degree + 1, bf.degree + 1
        Zc = np.zeros((bf.elements * pf, bc.size))
        for e in range(bc.elements):
            Zc[e * pf: e * pf + pc] = bc.Z[e * pc:(e + 1) * pc]
        P = np.linalg.lstsq(bf.Z, Zc, rcond=None)[0]
        misfit = np.max(np.abs(bf.Z @ P - Zc), initial=0.0) / max(np.max(np.abs(Zc)), 1e-300)
        if misfit > NESTED:
            raise ValueError(f"solution.terms: the {bc.size} {field} functions do not nest in the {bf.size} finer "
                             f"ones (misfit {misfit:.1e})")
        E[rows[i]:rows[i + 1], cols[i]:cols[i + 1]] = P
    F = scipy.linalg.null_space(E.T)
    E.flags.writeable = F.flags.writeable = False
    return E, F


def eigenvalue_change(L, B, X, Y, F):
    r"""The enrichment's change :math:`\delta\lambda` of eigenvalues, one per column of ``X`` (module docstring).

    Parameters
    ----------
    L : numpy.ndarray
        :math:`L(\lambda_0)` on the finer coordinates, one per eigenpair (pair, n, n) or shared (n, n).
    B : numpy.ndarray
        :math:`-dL/d\lambda` (n, n).
    X, Y : numpy.ndarray
        Right and left eigenvectors of the coarser problem on the finer coordinates (n, pair).
    F : numpy.ndarray
        The complement of the coarser space (n, m).

    Returns
    -------
    numpy.ndarray
        :math:`\delta\lambda` (pair,).
    """
    L = np.broadcast_to(L, (X.shape[1],) + B.shape)
    FL = F.conj().T @ L  # (pair, m, n)
    r = np.einsum("pmn,np->pm", FL, X)
    s = np.einsum("pnm,np->pm", L @ F, Y.conj())  # s^H = Y^H L F
    z = np.linalg.solve(FL @ F, r[..., None])[..., 0]
    return -np.einsum("pm,pm->p", s, z) / np.einsum("np,nm,mp->p", Y.conj(), B, X)


#: the solver's own relative precision, below which no estimate goes [-], set by the eigen-solves' round-off and,
#: for the flutter point, by the tolerance on k of the neutral point's root finding (Brent's method, rtol 1e-10)
PRECISION = {"natural_frequencies": 1e-12, "divergence_speed": 1e-12, "divergence_dynamic_pressure": 1e-12,
             "flutter_speed": 1e-10, "flutter_frequency": 1e-10, "flutter_reduced_frequency": 1e-10,
             "flutter_mode": 0.0}

#: the relative shift of an eigenvalue that keeps its pencil invertible for inverse iteration [-]
SHIFT = 1e-10


def null_vectors(L, B, steps=2):
    """Right and left eigenvectors x, y of the pencil ``L`` (n, n) at an eigenvalue already known, -dL/dlambda ``B``:
    ``steps`` of inverse iteration each, from a fixed start. The caller shifts the eigenvalue by :data:`SHIFT` so
    that ``L`` stays invertible; the vectors are then exact to about that shift over the eigenvalue's gap."""
    x = y = np.random.default_rng(0).standard_normal(L.shape[0]).astype(complex)
    lu = scipy.linalg.lu_factor(L)
    for _ in range(steps):
        x = scipy.linalg.lu_solve(lu, B @ x)
        y = scipy.linalg.lu_solve(lu, B.conj().T @ y, trans=2)
        x, y = x / np.linalg.norm(x), y / np.linalg.norm(y)
    return x, y


class Enrichment:
    """The finer discretization of a solved one, assembled but not solved, and the estimates made with it.

    Parameters
    ----------
    system : wingaero.flutter.FlutterSystem
        The solved (coarser) discretization's matrices.
    terms : int
        Terms per field of the finer one.
    """

    def __init__(self, system, terms):
        self.system = system
        self.fine = GalerkinModel(system.model.wing, system.model.discretization.with_terms(terms))
        E, F = _nesting(tuple(system.model.bases.items()), tuple(self.fine.bases.items()))
        # the complement made K-orthogonal to the coarser space: the stiffness then couples neither way, and the
        # pencils' coupling is mass and air alone, small, so that one Newton step is sharp
        self.E, K = E, self.fine.K
        self.F = F - E @ np.linalg.solve(E.T @ K @ E, E.T @ K @ F)

    def on_fine(self, a):
        """Shapes on the solver's condensed coordinates a (n_a, ...) as finer coefficient vectors."""
        return self.E @ (self.system.T @ a)

    def natural_frequencies(self, count):
        """Estimated relative errors of the lowest ``count`` in-vacuo frequencies [-]: half those of omega^2."""
        s = self.system
        w2 = s.omega_vacuum[:count] ** 2
        X = self.on_fine(s.vacuum_shapes[:, :count])
        K, M = self.fine.K, self.fine.M
        change = eigenvalue_change(K - w2[:, None, None] * M, M, X, X, self.F).real
        return np.abs(change / w2) / 2

    def divergence(self, dynamic_pressure, flow):
        """Estimated relative errors of the divergence pressure and speed [-] (pencil A_s - mu K, q_n = 1/mu)."""
        model = self.system.model
        mu = 1 / dynamic_pressure
        x, y = null_vectors(static_aero_matrix(model, flow) - mu * (1 + SHIFT) * model.K, model.K)
        L = static_aero_matrix(self.fine, flow) - mu * self.fine.K
        d = eigenvalue_change(L, self.fine.K, self.E @ x[:, None], self.E @ y[:, None], self.F)[0]
        relative = abs(d / mu)  # q = 1/mu; V ~ sqrt(q)
        return relative, relative / 2

    def no_divergence(self, max_speed, flow):
        """The errors of "no divergence below ``max_speed``" [-]: 0 when the finer matrices find none there either,
        infinite when they do (two discretizations disagree whether it exists)."""
        q = divergence_pressure(self.fine, flow) if flow.density > 0 else None
        v = divergence_speed(q, flow.density, self.fine.wing.sweep_rad)
        return (0.0, 0.0) if v is None or v > max_speed else (np.inf, np.inf)

    def flutter(self, point, flow):
        r"""Estimated relative errors of the flutter speed, frequency and reduced frequency [-] at ``point``.

        The enrichment changes :math:`\mu = (1 + i g)/\omega^2` at the neutral :math:`k_F` by :math:`\delta\mu`;
        the neutral point moves to where :math:`g = \mathrm{Im}\,\mu / \mathrm{Re}\,\mu` is zero again,
        :math:`\delta k = -(\mathrm{Im}\,\mu + \mathrm{Im}\,\delta\mu) / \mathrm{Im}\,\mu'` (:math:`\mathrm{Im}\,\mu`:
        what the root finding left of g) with :math:`\mu' = d\mu/dk` (the
        eigenvalue's derivative, :math:`y^H A'(k) x / y^H K x`), so that, against the reported
        :math:`\mu_F = 1/\omega_F^2`,
        :math:`\delta\omega/\omega = -\tfrac12 (\mathrm{Re}\,\mu + \mathrm{Re}\,\delta\mu + \mathrm{Re}\,\mu'\,\delta k - \mu_F)/\mu_F`
        and, with :math:`V = \omega b / (k \cos\Lambda)`, :math:`\delta V / V = \delta\omega/\omega - \delta k / k`.
        Infinite when the eigenvalue nearest :math:`1/\omega_F^2` at :math:`k_F` is farther from it than
        :data:`wingaero.refine.JUMP_G`: the point is then no neutral eigenpair of this discretization (a jump between two branches
        the root finding converged to), and only solving the finer one can say what it is.
        """
        s, k = self.system, point.reduced_frequency
        reported = 1 / point.angular_frequency**2  # neutral: g = 0, to the root finding's tolerance
        x, y = null_vectors(s.M + s.aero.matrix(k) - reported * (1 + SHIFT) * s.K, s.K)
        mu = (y.conj() @ (s.M + s.aero.matrix(k)) @ x) / (y.conj() @ s.K @ x)  # the eigenvalue there
        if not abs(mu / reported - 1) <= JUMP_G:  # no neutral eigenpair: nothing to perturb
            return np.inf, np.inf, np.inf
        h = 1e-6 * k  # A(k) is smooth: a central difference, to ~1e-10 (round-off over h); one-sided at the table's end
        hi = k + h if k + h <= s.aero.k_max else k
        dA = (s.aero.matrix(hi) - s.aero.matrix(hi - 2 * h)) / (2 * h)
        dmu = (y.conj() @ dA @ x) / (y.conj() @ s.K @ x)
        L = self.fine.M + operator(self.fine, flow).matrix(k) - mu * self.fine.K
        d = eigenvalue_change(L, self.fine.K, self.on_fine(x[:, None]), self.on_fine(y[:, None]), self.F)[0]
        # the finer root: Im(mu + d) + Im(mu') dk = 0, from the coarse eigenvalue (g within JUMP_G of 0)
        dk = -(mu.imag + d.imag) / dmu.imag
        dw = -0.5 * (mu.real + d.real + dmu.real * dk - reported) / reported
        return abs(dw - dk / k), abs(dw), abs(dk / k)


def estimated_errors(level, flow, terms, count):
    """The estimated relative errors of a :class:`wingaero.convergence.Level`'s results (keyed like
    :func:`wingaero.convergence.numbers`) against ``terms`` terms per field, from its own discretization.

    A flutter point that does not exist below the limit has an infinite error: only a search on the finer
    discretization can say there is none there either. A divergence that does not exist is looked for on the
    finer matrices (one eigen-solve): error 0 when they find none below the limit either, infinite otherwise.
    A branch label cannot change under a change this small, so its error is 0. No estimate of a result that
    exists is below the solver's :data:`PRECISION`. Non-finite estimates (a pencil singular on the complement, a
    point that is no neutral eigenpair) are infinite: the caller then solves the finer discretization.

    Parameters
    ----------
    level : wingaero.convergence.Level or wingaero.results.CertifiedAnalysis
        The solved results and their ``system``.
    flow : wingaero.aerodynamics.Flow
        The flow they were solved in.
    terms : int
        Terms per field of the finer discretization.
    count : int
        Natural frequencies estimated.

    Returns
    -------
    dict
        Error-estimate field -> estimated relative change [-] (an array for the frequencies).
    """
    enrich = Enrichment(level.system, terms)
    out = {}
    if level.natural_frequencies is not None:
        out["natural_frequencies"] = enrich.natural_frequencies(min(count, level.natural_frequencies.size))
    if level.divergence is not None:
        d = level.divergence
        q, v = enrich.divergence(d.dynamic_pressure, flow) if d.found else enrich.no_divergence(d.max_speed, flow)
        out.update(divergence_speed=v, divergence_dynamic_pressure=q)
    if level.flutter is not None:
        f = level.flutter
        # no flutter below the limit: only a search of the finer discretization can confirm it
        v, w, k = enrich.flutter(f, flow) if f.found else (np.inf, np.inf, np.inf)
        out.update(flutter_speed=v, flutter_frequency=w, flutter_reduced_frequency=k, flutter_mode=0.0)

    def bounded(key, e):  # 0 stays 0 (confirmed not to exist); inf stays inf
        e = np.asarray(e, float)
        e = np.where(np.isfinite(e), np.where(e == 0, 0.0, np.maximum(e, PRECISION[key])), np.inf)
        return e if e.ndim else float(e)
    return {key: bounded(key, e) for key, e in out.items()}
