r"""Branch tracking: eigenpairs of a stacked eigenproblem followed from point to point by their shapes.

A branch is continued from one point of a grid (of reduced frequencies, or of speeds) to the next by the
eigenvector whose shape correlates best with its shape at the point before, by the modal assurance criterion

.. math::

    \mathrm{MAC}(x, y) = \frac{|x^H y|^2}{\|x\|^2\,\|y\|^2},

the branches kept one-to-one. Between the points of a local refinement an eigenpair is followed by
Rayleigh-quotient iteration instead of solving the whole eigenproblem. Nothing here knows the wing or the air:
the eigenproblems are handed in (:mod:`wingaero.kmethod`, :mod:`wingaero.refine`, :mod:`wingaero.pk`).
"""
import numpy as np
import scipy.optimize


def mac(X, Y):
    r"""Modal assurance criterion between the columns of ``X`` and ``Y``.

    numpy's eigenvectors have unit 2-norm, so for them this is just :math:`|X^H Y|^2`, entry by entry.
    """
    nx = np.linalg.norm(X, axis=0)
    ny = np.linalg.norm(Y, axis=0)
    return np.abs(X.conj().T @ Y) ** 2 / (nx[:, None] * ny[None, :]) ** 2


def assign(corr):
    """Column of ``corr`` continuing each row's branch: the best one-to-one assignment.

    When every row's best column is distinct that is the assignment (each row at its
    maximum); otherwise the Hungarian method (linear_sum_assignment) decides.
    """
    best = np.argmax(corr, axis=1)
    if len(set(best.tolist())) == best.size:
        return best
    rows, cols = scipy.optimize.linear_sum_assignment(-corr)
    return cols[np.argsort(rows)]


def track(k, eigen, lift, start, min_mac, max_points):
    """Branches of ``eigen`` (k -> eigenvalues, vectors) followed along the decreasing grid ``k`` from the
    ``start`` shapes by MAC of ``lift`` (vectors) -> the unit shapes compared, bisecting where a
    step's MAC falls below ``min_mac``. Returns k, every eigenvalue and vector, and each point's column of each
    branch (point, branch)."""
    mu, vec = eigen(k)
    start = start / np.linalg.norm(start, axis=0)
    n = start.shape[1]
    rows = np.arange(n)
    sel, kept = np.empty((0, n), dtype=int), 0
    while True:
        shapes = lift(vec)
        # MAC of unit vectors: the start shapes against the first point's, and every point's against the next's
        step = np.abs(np.swapaxes(shapes[:-1], 1, 2).conj() @ shapes[1:]) ** 2
        corr = np.abs(start.conj().T @ shapes[0]) ** 2
        sel = np.concatenate([sel[:kept], np.empty((k.size - kept, n), dtype=int)])
        if kept == 0:
            sel[0] = assign(corr)
        # each eigenvector's best match at the next point: where the branches' best matches are distinct that is
        # assign's choice, without a call (the points before the first bisection keep their branches)
        best = np.argmax(step, axis=2).tolist()
        chain = sel[:max(kept, 1)].tolist()
        for j in range(max(kept, 1), k.size):
            choice = [best[j - 1][c] for c in chain[-1]]
            chain.append(choice if len(set(choice)) == n else assign(step[j - 1][chain[-1]]).tolist())
        sel = np.array(chain, dtype=int).reshape(k.size, n)
        worst = np.concatenate([[corr[rows, sel[0]].min()],
                                step[np.arange(k.size - 1)[:, None], sel[:-1], sel[1:]].min(axis=1)])
        bad = np.flatnonzero(worst[1:] < min_mac)
        if bad.size == 0 or k.size + bad.size > max_points:
            return k, mu, vec, sel
        kept = bad[0] + 1
        k_new = np.sqrt(k[bad] * k[bad + 1])
        mu_new, vec_new = eigen(k_new)
        order = np.argsort(-np.concatenate([k, k_new]), kind="stable")
        k = np.concatenate([k, k_new])[order]
        mu = np.concatenate([mu, mu_new])[order]
        vec = np.concatenate([vec, vec_new])[order]


def assignment_margins(start, shapes, sel):
    """How clearly each point's branch assignment of :func:`track` was made, branch by branch (point, branch):
    the least MAC that swapping the branch with another, or putting an unassigned eigenvector in its place, would
    lose against the assignment made. Small where branches coalesce (flutter is one) and either choice is about
    as good. ``shapes``: (point, unknown, eigenvector), unit columns."""
    start = start / np.linalg.norm(start, axis=0)
    before = np.concatenate([start[None], np.take_along_axis(shapes[:-1], sel[:-1, None, :], axis=2)])
    corr = np.abs(np.swapaxes(before, 1, 2).conj() @ shapes) ** 2  # (point, branch, eigenvector)
    chosen = np.take_along_axis(corr, sel[:, None, :], axis=2)  # (point, branch, branch)
    d = np.diagonal(chosen, axis1=1, axis2=2)
    n = sel.shape[1]
    swap = d[:, :, None] + d[:, None, :] - chosen - np.swapaxes(chosen, 1, 2) + np.diag(np.full(n, np.inf))
    free = corr.copy()
    np.put_along_axis(free, np.broadcast_to(sel[:, None, :], chosen.shape), -np.inf, axis=2)
    return np.minimum(swap.min(axis=2), d - free.max(axis=2))


#: a followed eigenpair (:func:`follow`) stands for a branch only while its shape matches the branch's
#: reference shape by at least this MAC; otherwise every eigenpair is solved and the best match taken.
#: Two eigenvectors can both match a reference that well (near a coalescence), so every result found on
#: followed pairs is confirmed on the whole eigenproblem at its end
FOLLOW_MAC = 0.95


def follow(C, mu, x, iterations=10):
    """The eigenpair of ``C`` nearest ``mu`` by Rayleigh-quotient iteration from ``x``, or None if it does not settle.

    Each step solves one linear system (C - mu I) y = x instead of the whole
    eigenproblem; from the eigenpair of a nearby k (or speed) it settles to round-off
    in two to four steps, quadratically.
    """
    eye = np.eye(C.shape[0])
    for _ in range(iterations):
        try:
            y = np.linalg.solve(C - mu * eye, x)
        except np.linalg.LinAlgError:  # mu is an eigenvalue to working precision
            return mu, x
        x = y / np.linalg.norm(y)
        new = np.vdot(x, C @ x)
        if abs(new - mu) <= 1e-13 * abs(new):
            return new, x
        mu = new
    return None


def confirms(pairs, ref, mu):
    """Whether ``mu`` is the eigenvalue whose shape best matches ``ref`` among the whole eigenproblem's ``pairs``
    (eigenvalues, vectors): what solving the whole eigenproblem picks."""
    best = best_of(pairs, ref)[0]
    return abs(mu - best) <= 1e-8 * abs(best)


def best_of(pairs, ref):
    """The eigenpair (mu, unit shape) of the whole eigenproblem's ``pairs`` (eigenvalues, vectors) whose shape best
    matches ``ref``."""
    mu, vec = pairs
    i = np.argmax(mac(ref[:, None], vec)[0])
    return mu[i], vec[:, i]


def best_match(C, ref, last=None):
    """The eigenpair (mu, unit shape) of ``C`` whose shape best matches ``ref``: followed from ``last`` (mu, shape)
    when given and still matching by :data:`FOLLOW_MAC`, else the best of all eigenpairs."""
    pair = None if last is None else follow(C, *last)
    if pair is None or mac(ref[:, None], pair[1][:, None])[0, 0] < FOLLOW_MAC:
        pair = best_of(np.linalg.eig(C), ref)
    return pair
