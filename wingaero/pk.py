r"""The p-k method: the roots p of the reduced system at given speeds, iterated to a consistent reduced frequency.

For given :math:`V` the reduced system, Eq. (20), is written for the motion :math:`a\,e^{pt}`,

.. math::

    p^2 M a + \left[K - \left(\frac{V \cos\Lambda}{b}\right)^2 k^2 A(k)\right] a = 0, \qquad
    k = \frac{b\,\mathrm{Im}\,p}{V \cos\Lambda},

and :math:`k` is iterated to consistency with the root. The damping :math:`2\,\mathrm{Re}\,p / \mathrm{Im}\,p` is
the counterpart of the k-method's :math:`g` (positive: unstable), zero at the same flutter point, which makes the
p-k root a check of the k-method's (:func:`pk_flutter`) and the source of the V-g diagrams (:func:`vg_dataset`).
Branches are followed by their shapes (:mod:`wingaero.tracking`).

All functions but :func:`pk_matrix` take the ``system`` (a :class:`wingaero.flutter.FlutterSystem`) whose
matrices they solve.
"""
import numpy as np
import scipy.optimize
import xarray as xr

from .tracking import best_match, confirms, mac


def pk_matrix(K, M, loads, rate, k):
    r"""The matrix :math:`S^{-1} M`, stacked over ``k``, whose eigenvalues :math:`\lambda = -1/p^2` give the
    roots :math:`p` of :math:`p^2 M + S = 0` with :math:`S = K - (V \cos\Lambda / b)^2 k^2 A(k)`: as well
    conditioned as :math:`K` whatever the conditioning of :math:`M` (short elements, heavy stores).

    Parameters
    ----------
    K, M : numpy.ndarray
        Stiffness and mass matrices (n, n).
    loads : callable
        k -> A(k), stacked over the shape of k (n, n each) [kg].
    rate : float
        :math:`V \cos\Lambda / b` [1/s].
    k : numpy.ndarray
        Reduced frequencies [-].

    Returns
    -------
    numpy.ndarray
        (..., n, n), stacked over ``k``.
    """
    k = np.asarray(k, float)
    S = K - rate ** 2 * k[..., None, None] ** 2 * loads(k)
    return np.linalg.solve(S, np.broadcast_to(M, S.shape))


def _p(lam):
    """The root p (Im p >= 0) of an eigenvalue lambda = -1/p^2 of :func:`pk_matrix`."""
    p = np.sqrt(-1 / np.where(lam == 0, 1e-300, lam) + 0j)
    return np.where(p.imag < 0, -p, p)


def pk_track(system, speed, omega, ref, tol=1e-10, iterations=40, follow=True):
    r"""Converge the p-k iteration at ``speed`` for branches starting at ``omega`` with shapes ``ref``.

    For each branch, :math:`\omega` is the root of :math:`f(\omega) = \mathrm{Im}\, p(k(\omega)) - \omega` with
    :math:`k = \omega b / (V \cos\Lambda)`; the plain fixed-point step is accelerated by the
    secant method and a branch drops out of the batch once :math:`|f| \le` ``tol`` :math:`\omega`. With
    ``follow`` each step follows the branch's eigenpair from the step before
    (:func:`wingaero.tracking.follow`), and the last step's choice is confirmed on the whole eigenproblem
    (else the whole iteration is redone on whole eigenproblems). Returns p (branch,) and the shapes.
    """
    omega = np.array(omega, float)
    start = omega.copy(), np.array(ref, dtype=complex)
    ref = start[1].copy()
    last = [None] * omega.size  # each branch's last step: (k, shape it was chosen against, lambda)
    p_sel = omega * 1j
    prev = np.full((2, omega.size), np.nan)  # previous omega and f
    todo = np.arange(omega.size)
    for _ in range(iterations):
        k = np.maximum(omega[todo], 1e-9) * system.b / (speed * system.cos)
        C = system.pk_matrix(speed, k)
        for n, i in enumerate(todo):  # each branch's root followed from its last (lambda = -1/p^2, shape)
            chosen_against = ref[:, i].copy()
            lam, ref[:, i] = best_match(C[n], chosen_against, (-1 / p_sel[i] ** 2, chosen_against) if follow else None)
            p_sel[i], last[i] = _p(lam), (k[n], chosen_against, lam)
        w, f = omega[todo], p_sel[todo].imag - omega[todo]
        done = np.abs(f) <= tol * np.maximum(np.abs(p_sel[todo].imag), 1.0)
        w0, f0 = prev[0, todo], prev[1, todo]
        slope = (f - f0) / (w - w0)
        secant = np.isfinite(slope) & (np.abs(slope + 1) > 1e-3) & (slope < 0.5)
        step = np.where(secant, w - f / np.where(secant, slope, 1.0), w + f)
        prev[:, todo] = w, f
        omega[todo] = np.where(done, w, step)
        todo = todo[~done]
        if todo.size == 0:
            break
    if follow:
        C = system.pk_matrix(speed, np.array([k for k, _, _ in last]))
        if not all(confirms(np.linalg.eig(C[i]), r, lam) for i, (_, r, lam) in enumerate(last)):
            return pk_track(system, speed, *start, tol, iterations, follow=False)
    return p_sel, ref


def pk_sweep(system, speeds, branches=None):
    """p-k roots of the lowest ``branches`` (default: the tracked ones) on an increasing speed grid: p (speed, mode)."""
    n = system.n_modes if branches is None else min(branches, system.n_modes)
    omega = system.omega_vacuum[:n].copy()
    ref = system.vacuum_shapes[:, :n].astype(complex)
    out = np.empty((len(speeds), n), dtype=complex)
    for j, V in enumerate(speeds):
        if j >= 2:  # start from the straight line through the last two roots: fewer iterations
            t = (V - speeds[j - 1]) / (speeds[j - 1] - speeds[j - 2])
            guess = out[j - 1].imag + t * (out[j - 1].imag - out[j - 2].imag)
            omega = np.where(guess > 0, guess, out[j - 1].imag)
        p, ref = pk_track(system, V, omega, ref)
        out[j] = p
        omega = p.imag
    return out


def root_derivative(system, speed, p, shape):
    r"""The speed derivative :math:`dP/dV` [1/m] of a consistent p-k root :math:`P(V)` (right eigenvector
    ``shape``) at ``speed``, by first-order perturbation of its eigenproblem; None where it cannot be taken.

    Write the p-k problem at speed :math:`V` as :math:`F(p; \omega, V)\,a = 0` with

    .. math::

        F = p^2 M + K - \omega^2 A(k), \qquad k = \frac{\omega b}{V \cos\Lambda}, \qquad
        \omega = \mathrm{Im}\,p,

    (:func:`pk_matrix`'s :math:`(V\cos\Lambda/b)^2 k^2` is :math:`\omega^2`). Held at a frequency
    :math:`\omega` and speed :math:`V`, a simple root :math:`p(\omega, V)` with left eigenvector :math:`w`
    (:math:`w^T F = 0`) moves by :math:`p_\theta = -w^T F_\theta a / (w^T F_p a)`, :math:`F_p = 2 p M`, with

    .. math::

        F_\omega = -\omega \left[2 A + k A'(k)\right], \qquad F_V = \frac{\omega^2 k}{V} A'(k),

    since :math:`\partial k/\partial\omega = k/\omega` and :math:`\partial k/\partial V = -k/V`. The p-k root is
    the consistent one, :math:`\omega(V) = \mathrm{Im}\,p(\omega(V), V)`; differentiating that identity,

    .. math::

        \frac{d\omega}{dV} = \frac{\mathrm{Im}\,p_V}{1 - \mathrm{Im}\,p_\omega}, \qquad
        \frac{dP}{dV} = p_V + p_\omega \frac{d\omega}{dV},

    and :math:`\mathrm{Im}\,dP/dV = d\omega/dV`. The denominators vanish where the root is double (:math:`w^T M a
    \to 0`, a coalescence) or where the consistency iteration has no unique fixed point
    (:math:`\mathrm{Im}\,p_\omega \to 1`): there the derivative grows without bound, which a caller bounding it
    sees. :math:`A'(k)` is the three-point backward difference of the operator's weights (step :math:`10^{-5} k`,
    below k so as to stay inside a tabulated operator's range): relative error about :math:`10^{-10}`.
    :math:`w` is one inverse-iteration step on :math:`F^T` from :math:`\bar a`, exact to the tolerance to which
    ``p`` is consistent.
    """
    omega, b = p.imag, system.b
    k = omega * b / (speed * system.cos)
    h = 1e-5
    W = system.aero.k_weights(k * np.array([1.0, 1.0 - h, 1.0 - 2 * h]))
    dW = (3 * W[0] - 4 * W[1] + W[2]) / (2 * h * k)
    H = system.aero.term_matrices
    F = p ** 2 * system.M + system.K - omega ** 2 * np.tensordot(W[0], H, axes=1)
    try:
        w = np.linalg.solve(F.T, shape.conj())
    except np.linalg.LinAlgError:  # p is a root of F to working precision, and w^T F's null vector not found
        return None
    wHa = np.einsum("i,mij,j->m", w, H, shape)
    wAa, wdAa, wMa = W[0] @ wHa, dW @ wHa, w @ system.M @ shape
    p_omega = omega * (2 * wAa + k * wdAa) / (2 * p * wMa)
    p_speed = -omega ** 2 * k * wdAa / (speed * 2 * p * wMa)
    return p_speed + p_omega * p_speed.imag / (1 - p_omega.imag)


#: the relative speed step between the two p-k tracks of :func:`pk_flutter`
TRACK_STEP = 1e-4
#: how far apart (relative) the roots of the two tracks may lie for them to have followed one branch; a step of
#: :data:`TRACK_STEP` moves a branch's root by about that much
ONE_BRANCH = 1e-3
#: how near the one track's root must land to the k-method's, :math:`|P - i\omega_k| / \omega_k`, and its shape to the
#: k-method's, 1 - MAC, for the Newton step to decide the check (:func:`newton_check`): on the same matrices both are
#: at the root finding's tolerance
ON_ROOT = 1e-6


def newton_check(system, speed, omega, vec, p, shape, tol=1e-10):
    r"""The p-k flutter point (speed [m/s], circular frequency [rad/s]) one Newton step from the consistent root
    ``p`` (shape ``shape``) at ``speed``, when that step decides it; else None.

    With :math:`P' = dP/dV` (:func:`root_derivative`) the damping :math:`g = 2\,\mathrm{Re}\,P/\mathrm{Im}\,P` has
    :math:`g' = 2 (\mathrm{Re}\,P' \,\mathrm{Im}\,P - \mathrm{Re}\,P\,\mathrm{Im}\,P') / (\mathrm{Im}\,P)^2`; the
    step :math:`\Delta = -g/g'` decides the point when :math:`|\Delta| \le` ``tol`` :math:`V`, and then the speed is
    :math:`V + \Delta` and the frequency :math:`\mathrm{Im}\,P + \mathrm{Im}\,P'\,\Delta`. The step errs by the
    curvature's :math:`|g''| \Delta^2 / (2 |g'|)`, and a relative error :math:`\epsilon` of the slope moves the
    point by :math:`\epsilon \Delta`: both far smaller than the step, itself at most ``tol`` :math:`V`.

    The guard stands in for that of the two tracks (their roots within :data:`ONE_BRANCH` of each other): the root
    linearised to the second track's speed must lie as near, :math:`|P'|\,` :data:`TRACK_STEP` :math:`V \le`
    :data:`ONE_BRANCH` :math:`|P|`. That bounds the root's sensitivity, which grows without bound towards a
    coalescence (near a square-root branch point at a distance :math:`\delta` in speed, :math:`|P'| \propto
    \delta^{-1/2}` and :math:`V |g''/g'| \approx V / (2\delta)`) and where the consistency has no unique fixed
    point, the two places where the linearisation's range could shrink to the step. The track itself cannot
    change branch between two speeds, as the second track could; instead it is asked to have landed on the
    k-method's root, :math:`|P - i\omega_k| \le` :data:`ON_ROOT` :math:`\omega_k` with its shape matching the k-method's,
    :math:`1 - \mathrm{MAC} \le` :data:`ON_ROOT`: on the same matrices
    that root is :math:`i\omega_k` itself, to the root finding's tolerance.
    """
    dp = root_derivative(system, speed, p, shape)
    if dp is None or not np.isfinite(dp):
        return None
    g, dg = 2 * p.real / p.imag, 2 * (dp.real * p.imag - p.real * dp.imag) / p.imag ** 2
    step = -g / dg if dg != 0 else np.inf
    on_branch = (abs(p - 1j * omega) <= ON_ROOT * omega and mac(vec[:, None], shape[:, None])[0, 0] >= 1 - ON_ROOT
                 and abs(dp) * TRACK_STEP * speed <= ONE_BRANCH * abs(p))
    if not (on_branch and abs(step) <= tol * speed):
        return None
    return float(speed + step), float(p.imag + dp.imag * step)


def pk_flutter(system, speed, omega, vec, tol=1e-10):
    """Zero of the p-k damping 2 Re(p)/Im(p) near a k-method flutter point: the speed [m/s] and circular
    frequency [rad/s].

    On the same matrices the k-method's neutral point is the p-k root to the root finding's tolerance, so the
    track at ``speed`` lands on it at once and one Newton step of its damping, with the slope from the root's
    derivative, decides the point (:func:`newton_check`). Where that does not hold, two tracks do: the secant
    step from ``speed`` and a speed :data:`TRACK_STEP` above it decides when it lands within ``tol`` of
    ``speed`` (the frequency interpolated between them) and they followed one branch (their roots within
    :data:`ONE_BRANCH` of each other); only where that does not hold either is the secant iterated.

    Returns (None, None) if p-k does not find a neutral point within 2 % of ``speed``.
    """
    ref = vec[:, None]

    def root(V):
        if not (np.isfinite(V) and abs(V / speed - 1) < 0.5):  # a secant step far off: no neutral point here
            raise RuntimeError("p-k left the neighbourhood of the k-method point")
        return pk_track(system, V, [omega], ref)[0][0]

    def damping(V):
        p = root(V)
        return 2 * p.real / p.imag

    try:
        p, shape = pk_track(system, speed, [omega], ref)
        decided = newton_check(system, speed, omega, vec, p[0], shape[:, 0], tol)
        if decided is not None:
            return decided
        p0, V1 = p[0], speed * (1 + TRACK_STEP)
        p1 = root(V1)
        g0, g1 = (2 * p.real / p.imag for p in (p0, p1))
        V = speed - g0 * (V1 - speed) / (g1 - g0)
        if abs(V - speed) <= tol * speed and abs(p1 - p0) <= ONE_BRANCH * abs(p0):
            return float(V), float(p0.imag + (p1.imag - p0.imag) * (V - speed) / (V1 - speed))
        V = scipy.optimize.newton(damping, speed, x1=V1, tol=tol * speed, maxiter=30)
    except (RuntimeError, np.linalg.LinAlgError):
        return None, None
    if not abs(V / speed - 1) < 0.02:
        return None, None
    return float(V), float(root(V).imag)


def vg_dataset(system, speeds, omega_h=None, roots=None):
    """V-g and V-f of the tracked branches (p-k), dims ``speed`` and ``mode``.

    ``roots``: p (speed, branch) already computed (e.g. certified); else p-k here.
    """
    speeds = np.asarray(speeds, float)
    p = pk_sweep(system, speeds) if roots is None else np.asarray(roots)
    omega_h = system.omega_vacuum[0] if omega_h is None else omega_h
    b = system.b
    mode = np.arange(1, p.shape[1] + 1)
    ds = xr.Dataset(
        {"frequency": (("speed", "mode"), p.imag / (2 * np.pi), {"units": "Hz", "long_name": "branch frequency"}),
         "angular_frequency": (("speed", "mode"), p.imag, {"units": "rad s-1", "long_name": "branch circular frequency"}),
         "damping": (("speed", "mode"), 2 * p.real / p.imag,
                     {"units": "1", "long_name": "damping g = 2 Re(p)/Im(p), positive unstable"}),
         "growth_rate": (("speed", "mode"), p.real, {"units": "s-1", "long_name": "Re(p), positive unstable"}),
         "speed_parameter": ("speed", speeds / (b * omega_h), {"units": "1", "long_name": "lambda = V/(b omega_h)"}),
         "frequency_parameter": (("speed", "mode"), p.imag / omega_h, {"units": "1", "long_name": "Omega = omega/omega_h"}),
         "delta": (("speed", "mode"), p.real / omega_h, {"units": "1", "long_name": "delta = Re(p)/omega_h, positive unstable"}),
         "vacuum_frequency": ("mode", system.omega_vacuum[: mode.size] / (2 * np.pi),
                              {"units": "Hz", "long_name": "in-vacuo frequency of the branch"})},
        coords={"speed": ("speed", speeds, {"units": "m s-1", "long_name": "free-stream speed V"}),
                "mode": ("mode", mode, {"units": "1", "long_name": "branch, numbered by in-vacuo frequency"})})
    ds.attrs["omega_h"] = float(omega_h)
    return ds
