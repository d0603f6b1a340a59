r"""Refinement: the crossings of a k-grid refined to neutral points on the full discretization.

A :class:`wingaero.kmethod.Crossing` brackets a place where one branch of the k-method, Eq. (20),

.. math::

    K a = \omega^2 \left[M + A(k)\right] a, \qquad \mu = \frac{1 + i g}{\omega^2},

may reach :math:`g = 0`. The branch is followed by its shape (:mod:`wingaero.tracking`) while Brent's method finds
:math:`g(k) = 0` in the bracket; a hump is maximised first, and a step across which the branch's shape is lost, or a
pole, is tracked again on a finer grid. A sign change of a grid on the in-vacuo modes is refined on them first,
and from there by the secant method on the full discretization (:func:`modal_root`). :func:`flutter_near` finds a
neutral point locally from a nearby one (a coarser discretization's, a neighbouring wing's) by the secant method.

The functions take the ``system`` (a :class:`wingaero.flutter.FlutterSystem`) whose matrices they solve.
"""
from dataclasses import dataclass, replace

import numpy as np
import scipy.optimize

from .kmethod import GUARD, ModalGrid, crossings, k_branch, modal_branch, neutral_steps
from .results import FlutterPoint
from .tracking import best_match, confirms, mac, track


@dataclass(frozen=True)
class Root:
    """A neutral point g = 0 of one branch refined in a bracket: reduced frequency ``k``, circular frequency
    ``omega`` [rad/s] and eigenvector ``shape``, or ``k`` None when the branch has none there; ``evaluations``:
    eigenproblems (whole or followed, on the full discretization or on its in-vacuo modes) spent."""

    k: object
    omega: object
    shape: object
    evaluations: int

    @property
    def found(self):
        return self.k is not None


#: points on which a step of the k-grid is tracked again where the refinement of its root cannot follow the
#: branch (its shape changes so much across the step that the reference shape picks another eigenvalue at the
#: far end), and across a pole step; where that is lost too, the sub-step is tracked again, up to
#: :data:`RETRACK_DEPTH` times, and a sign change still lost re-tracks the whole grid with these points inside
#: its step (:meth:`wingaero.flutter.FlutterSystem.flutter`)
RETRACK_POINTS = 9
#: how many times the tracking on :data:`RETRACK_POINTS` points is repeated, nested within a lost step and over
#: the whole grid, before the search gives up on a sign change
RETRACK_DEPTH = 3


def lowest_point(system, grid, max_speed, branch):
    """The lowest neutral point of the crossings of ``grid``, refined on the full discretization: the point (or
    None), its shape, the eigenproblems spent, and the brackets of the sign changes of the grid (or positive humps)
    below it that hold no root there. ``branch`` (1-based): that branch's crossings alone; None: all."""
    candidates = [c for c in crossings(grid, max_speed) if branch is None or c.branch == branch - 1]
    evaluations, best, shape, lost = 0, None, None, []
    for c in sorted(candidates, key=lambda c: c.speed):
        if best is not None and c.speed > best.speed:
            break
        root, expected = crossing_root(system, c, grid)
        evaluations += root.evaluations
        if not root.found:
            lost += [c.bracket] if expected else []
            continue
        vf = root.omega * system.b / (root.k * system.cos)
        if vf <= max_speed and (best is None or vf < best.speed):
            best, shape = FlutterPoint(max_speed=max_speed, speed=float(vf), angular_frequency=float(root.omega),
                                       reduced_frequency=float(root.k), mode=int(c.branch + 1)), root.shape
    return best, shape, evaluations, lost


def crossing_root(system, c, grid=None):
    """The :class:`Root` of one :class:`wingaero.kmethod.Crossing` on the full discretization, and whether one must
    exist: a sign change of g, or a hump found positive, must hold a root; a pole may have none, or a hump stay
    negative. ``grid``: the crossing's grid; when it is on the in-vacuo modes (a
    :class:`wingaero.kmethod.ModalGrid`), a sign change is refined on them first (:func:`modal_root`)."""
    k_lo, k_hi = c.bracket
    if c.kind == "pole":  # is there a root before Re mu reaches zero?
        return retracked_root(system, k_lo, k_hi, c.shape), False
    spent = 0
    if c.kind == "root" and isinstance(grid, ModalGrid):
        root = modal_root(system, c, grid)
        if root.found:
            return root, True
        spent = root.evaluations
    if c.kind == "hump":  # is g positive anywhere between the grid points?
        k_lo, spent = hump(system, k_lo, k_hi, c.shape)
        if k_lo is None:
            return Root(None, None, None, spent), False
    root = k_root(system, k_lo, k_hi, c.shape)
    if not root.found:  # the branch's reference shape did not pick it at both ends: track it across the step
        spent += root.evaluations
        root = retracked_root(system, k_lo, k_hi, c.shape)
    return replace(root, evaluations=root.evaluations + spent), True


#: the relative tolerance of the root on the in-vacuo modes (:func:`modal_root`); it only starts the secant on the
#: full discretization, which converges from within the truncation's effect on k whatever the start's last digits
MODAL_RTOL = 1e-6


def modal_root(system, c, grid):
    r"""The root of the sign change ``c`` of ``grid`` (a :class:`wingaero.kmethod.ModalGrid`) on the full
    discretization, refined first on the grid's in-vacuo modes: a :class:`Root`, or one not found (with the
    eigenproblems spent) wherever this fails, for :func:`crossing_root` to refine ``c`` as on the full grid.

    Brent's method finds the root :math:`k_m` of the grid's own :math:`g`, from the corrected eigenvalue
    :math:`\mu = \lambda + \delta` of Eq. (eq-truncation) (:func:`wingaero.kmethod.modal_branch`), in the
    bracket, whose ends are the grid's points, to the relative tolerance :data:`MODAL_RTOL`. The full
    discretization's :math:`g_f` differs from that :math:`g` by what the truncation estimate leaves out, which the
    grid's guard takes to be at most ``GUARD`` times the change :math:`|\Delta g|` that :math:`\delta` made
    (:func:`wingaero.kmethod.decided`; the grid is kept only where that holds; measured below flutter at 0.29 times
    it at most, book, "Numerical checks"). With :math:`g(k_m) = 0` at the modes' exact root, :math:`s` the chord
    slope of :math:`g` from :math:`k_m` to the nearest point evaluated on the modes (the grid's or Brent's) and
    :math:`g_f' \approx s`, to first order in :math:`k_f - k_m`

    .. math::

        |k_f - k_m| \approx \frac{|g_f(k_m)|}{|s|}, \qquad w = \mathrm{GUARD}\,\frac{|\Delta g(k_m)|}{|s|}.

    So the full root is sought within :math:`w` plus the tolerance of :math:`k_m` (and in the bracket), by the
    secant method on followed eigenpairs started from the modal eigenpair at :math:`k_m`, its first step Newton's
    with the slope :math:`s`, which lands within :math:`w` exactly when :math:`|g_f(k_m)| \le` ``GUARD``
    :math:`|\Delta g(k_m)|`: the window tests at :math:`k_m` what the guard assumed at the grid's points (a test,
    not a bound). Its second point is off the root by :math:`|k_f - k_m|` times the slope's relative error, so a
    few more steps end it, at the tolerance of :func:`flutter_near`, tighter than Brent's in :func:`k_root`. The
    root is kept only where the whole eigenproblem
    confirms it neutral on the branch of ``c``'s shape, as :func:`k_root` keeps its own (book, "The flutter search
    and its guards", a root refined on the modes first).
    """
    (k_lo, k_hi), b = c.bracket, c.branch
    j = np.flatnonzero(grid.k == k_hi)[0]
    seen = {grid.k[i]: (grid.mu[i, b], grid.correction[i, b], grid.shapes[i][:, b]) for i in (j, j + 1)}

    def modal(k):
        if k not in seen:
            seen[k] = modal_branch(system, k, c.shape, grid.modes)
        return seen[k]

    def g_modal(k):
        return k_branch(modal(k)[0])[1]

    # the ends are the grid's own mu, whose g changes sign there; this guards Brent's method against a grid whose g
    # and mu disagree (only a test plants one)
    if not g_modal(k_lo) * g_modal(k_hi) <= 0:
        return Root(None, None, None, 0)
    try:
        k_m = scipy.optimize.brentq(g_modal, k_lo, k_hi, xtol=1e-12, rtol=MODAL_RTOL)
    except (RuntimeError, np.linalg.LinAlgError):  # no convergence, or a defective eigenbasis on the modes
        return Root(None, None, None, len(seen) - 2)
    mu, delta, shape = modal(k_m)
    near = min((k for k in seen if k != k_m), key=lambda k: abs(k - k_m))
    slope = (g_modal(near) - g_modal(k_m)) / (near - k_m)
    width = GUARD * abs(g_modal(k_m) - k_branch(mu - delta)[1]) / abs(slope) + MODAL_RTOL * k_m  # the docstring's
    on_branch = _on_branch(system, c.shape, (mu, shape))
    # the eigenproblems spent: the evaluations on the modes (the grid's two points cost nothing) and k_m's full one
    k0, g0, evaluations = k_m, on_branch(k_m)[1], len(seen) - 2 + 1
    k1 = k0 - g0 / slope
    for _ in range(20):  # the secant method, confined to the window
        if not (np.isfinite(k1) and abs(k1 - k_m) <= width and k_lo <= k1 <= k_hi):
            break
        omega, g1, vec, mu = on_branch(k1)
        evaluations += 1
        if g1 == g0:
            break
        k0, g0, step = k1, g1, -g1 * (k1 - k0) / (g1 - g0)
        if abs(step) < 1e-12 * k_m:  # converging superlinearly, k1 is nearer the root than its next step
            evaluations += 1
            if _neutral_here(system, k1, c.shape, mu):
                return Root(k1, omega, vec, evaluations)
            break
        k1 += step
    return Root(None, None, None, evaluations)


def _on_branch(system, ref, last=None, follow=True):
    """g(k) on the branch resembling ``ref``: a function returning omega, g, shape and mu at k. With
    ``follow``, each call follows the eigenpair of the call before (:func:`best_match`), starting from
    ``last`` (mu, shape) if given; without, every call solves the whole eigenproblem."""
    state = [last]

    def at(k):
        state[0] = best_match(system.k_matrix(k), ref, state[0] if follow else None)
        omega, g = k_branch(state[0][0])
        return float(omega), float(g), state[0][1], state[0][0]
    return at


#: the largest abs g at a root found by Brent's method on whole eigenproblems; where the shape-matched eigenvalue
#: switches between two branches, g jumps and Brent's method converges to the jump, with g of percent there
JUMP_G = 1e-6


def _neutral_here(system, k, ref, mu):
    """Whether the followed ``mu`` at ``k`` is the whole eigenproblem's branch and neutral there."""
    return confirms(system.k_eigen(np.array(k)), ref, mu) and abs(mu.imag / mu.real) <= 1e-8


def k_root(system, k_lo, k_hi, ref, last=None, follow=True):
    """Refine g(k) = 0 on the branch resembling ``ref`` inside [k_lo, k_hi] (Brent's method), a :class:`Root`.
    With ``follow`` each step follows the eigenpair of the step before, from ``last`` (mu, shape) if given; a root
    found on followed eigenpairs, or their verdict that there is none, is confirmed on whole eigenproblems, or redone
    on them."""
    seen = {}
    on_branch = _on_branch(system, ref, last, follow)

    def g_of(k):  # memoised: Brent asks again for the two end points checked here
        if k not in seen:
            seen[k] = on_branch(k)[1]
        return seen[k]

    if g_of(k_lo) * g_of(k_hi) <= 0:
        k = scipy.optimize.brentq(g_of, k_lo, k_hi, xtol=1e-12, rtol=1e-10)
        omega, _, vec, mu = on_branch(k)
        if _neutral_here(system, k, ref, mu) if follow else abs(mu.imag / mu.real) <= JUMP_G:
            return Root(k, omega, vec, len(seen) + 1 + follow)
        if not follow:  # g jumps across k between two eigenvalues the shape matches alike: no root of either here
            return Root(None, None, None, len(seen) + 1)
    elif not follow:  # the branch was lost between the grid points
        return Root(None, None, None, len(seen))
    root = k_root(system, k_lo, k_hi, ref, follow=False)
    return replace(root, evaluations=root.evaluations + len(seen) + 1)


def retracked_root(system, k_lo, k_hi, ref, depth=RETRACK_DEPTH):
    """The root of g in [k_lo, k_hi] that :func:`k_root` lost on the branch of shape ``ref`` at ``k_hi``: the
    branch is tracked across the bracket on :data:`RETRACK_POINTS` points (bisected like the k-grid), each sign
    change of it refined, and tracked again, ``depth`` times at most, where that is lost too. The lowest-speed
    root, or a :class:`Root` not found when the branch changes no sign across the bracket."""
    k, mu, vec, sel = track(np.geomspace(k_hi, k_lo, RETRACK_POINTS), system.k_eigen, lambda v: v, ref[:, None],
                            0.9, 400)
    omega, g = (a[:, 0] for a in k_branch(np.take_along_axis(mu, sel, axis=1)))
    shapes = np.take_along_axis(vec, sel[:, None, :], axis=2)[:, :, 0]
    best, evaluations = Root(None, None, None, 0), k.size
    root_steps, pole_steps = neutral_steps(g, omega)
    for j in np.flatnonzero(root_steps | pole_steps & (depth > 1)):
        root = k_root(system, k[j + 1], k[j], shapes[j]) if root_steps[j] else Root(None, None, None, 0)
        if not root.found and depth > 1:
            root = retracked_root(system, k[j + 1], k[j], shapes[j], depth - 1)
        evaluations += root.evaluations + root.found
        if root.found and _neutral_root(system, root) and (not best.found or root.omega / root.k < best.omega / best.k):
            best = root
    return replace(best, evaluations=evaluations)


def _neutral_root(system, root):
    """Whether the eigenvalue best matching ``root``'s shape at its k is neutral (abs g <= :data:`JUMP_G`): a root,
    not a jump between two branches that Brent's method on whole eigenproblems can converge to."""
    mu, vec = system.k_eigen(np.array(root.k))
    i = np.argmax(mac(root.shape[:, None], vec)[0])
    return abs(mu[i].imag / mu[i].real) <= JUMP_G


def hump(system, k_lo, k_hi, ref):
    """Maximise g between two grid points on the branch resembling ``ref``: the k where it is positive, if any
    (else None), and the eigenproblems spent."""
    count = [0]
    on_branch = _on_branch(system, ref, follow=False)  # a maximiser's steps are too far apart to follow

    def minus_g(k):
        count[0] += 1
        return -on_branch(k)[1]

    res = scipy.optimize.minimize_scalar(minus_g, bounds=(k_lo, k_hi), method="bounded",
                                         options={"xatol": 1e-6 * k_hi})
    return (res.x if -res.fun > 0 else None), count[0]


def neutral_eigenpair(system, point):
    """The k-method eigenvalue closest to the neutral one, 1 / omega^2, at the :class:`wingaero.results.FlutterPoint`
    ``point``'s k, and its shape."""
    mu, vec = system.k_eigen(np.array(point.reduced_frequency))
    i = np.argmin(np.abs(mu - 1 / point.angular_frequency**2))
    return mu[i], vec[:, i]


def flutter_near(system, guess, max_speed=1000.0, follow=True):
    """The flutter point of ``guess`` (a nearby discretization's or wing's :class:`wingaero.results.FlutterPoint`),
    found locally.

    The branch whose eigenvalue at the guessed reduced frequency is closest to the
    neutral one, 1 / omega_F^2, is followed by its shape while the secant method finds
    g = 0 from the guessed k; should it stray more than 5 % from there, Brent's method
    takes over in a bracket widening from 0.1 % to 5 %. The global search decided which
    branch and which crossing are critical; a discretization that changes the result by
    less than the tolerance cannot reorder them except at a tie within that tolerance.
    Returns None when no root is found (the caller then searches). With ``follow`` the
    secant runs on followed eigenpairs; anything but a root confirmed on the whole
    eigenproblem sends it back to whole eigenproblems from the start.
    """
    k0 = guess.reduced_frequency
    start = neutral_eigenpair(system, guess)
    ref = start[1]
    on_branch = _on_branch(system, ref, start, follow)
    evaluations = [1]

    def g_of(k):
        if not (np.isfinite(k) and abs(k / k0 - 1) < 0.05):  # a secant step far off: Brent instead
            raise RuntimeError("the secant left the neighbourhood of the guess")
        evaluations[0] += 1
        return on_branch(k)[1]

    try:
        kf = scipy.optimize.newton(g_of, k0, x1=k0 * (1 + 1e-4), tol=1e-12 * k0, maxiter=20)
        ok = abs(kf / k0 - 1) < 0.05
    except (RuntimeError, OverflowError, ZeroDivisionError):
        ok = False
    if ok:
        wf, _, _, mu = on_branch(kf)
    if follow and not (ok and _neutral_here(system, kf, ref, mu)):  # anything but a confirmed root: on whole ones
        return flutter_near(system, guess, max_speed, follow=False)
    if not ok:
        for width in (1e-3, 1e-2, 5e-2):
            root = k_root(system, k0 * (1 - width), k0 * (1 + width), ref, follow=False)
            evaluations[0] += root.evaluations
            if root.found:
                kf, wf = root.k, root.omega
                break
        else:
            return None
    vf = wf * system.b / (kf * system.cos)
    if not np.isfinite(vf) or vf > max_speed:
        return None
    return FlutterPoint(max_speed=max_speed, speed=float(vf), angular_frequency=float(wf), reduced_frequency=float(kf),
                        mode=guess.mode, evaluations=evaluations[0])
