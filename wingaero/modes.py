r"""Names of mode shapes: bending, torsion or coupled, and their order by node count.

A mode's character is read from its strain energy. Every section model writes its
strain energy per span as :math:`\tfrac12 e^T C e` with strains :math:`e = E u` (``section.strains``), and
every strain is made of the bending fields alone (:math:`h`, :math:`f_2` and their derivatives: the
curvature :math:`h''` or :math:`f_2'`, the transverse shear :math:`f_2 + h'`) or of the twist fields alone
(:math:`\theta`, :math:`g_2` and their derivatives: the twist rate :math:`\theta'` or :math:`\theta' + g_2`, the
warping measures :math:`\theta''` or :math:`g_2'`, the shear :math:`g_2 - \theta'`). Splitting :math:`C` into its
bending block, its twist block and the coupling between them (:math:`K` of a beam, :math:`D_{26}` of a laminate)
splits the energy of a shape :math:`q` into

.. math::

    U = U_b + U_t + U_{bt}, \qquad U_b = \tfrac12 q^T K_b q, \qquad U_t = \tfrac12 q^T K_t q,

and the *bending share* is :math:`U_b / (U_b + U_t)`, the two uncoupled energies compared
(:math:`U_{bt}`, of either sign, belongs to neither). A decoupled beam (K = 0) has modes of
share exactly 1 or 0 when its centre of gravity lies on the elastic axis.

A mode is named for the kind that holds at least :data:`DOMINANT` (80 %) of the two
uncoupled energies, else "coupled bending–torsion"; a named mode's order is one plus
the number of nodes (sign changes along 0 < eta <= 1) of its dominant field: h for
bending, theta for torsion ("1st bending" has none, "2nd torsion" one).
"""
import numpy as np

from .aerodynamics import Flow
from .convergence import DEFAULT_TOLERANCE, certified_analysis
from .section import IDX

#: share of the uncoupled strain energy that names a mode for its kind
DOMINANT = 0.8
#: the state entries of the bending fields; every other entry is a twist field's
BENDING_STATE = ("h", "h1", "h2", "f2", "f21")
#: below this fraction of a field's largest magnitude a station counts as neither sign (the clamped root)
NODE_FLOOR = 1e-3


def energy_split_matrices(model):
    """The bending and twist stiffness matrices K_b, K_t of a Galerkin model (module docstring).

    Parameters
    ----------
    model : wingaero.galerkin.GalerkinModel
        The wing's matrices.

    Returns
    -------
    K_b, K_t : numpy.ndarray
        (ndof, ndof) matrices, ½ qᵀ K_b q the strain energy of the bending strains alone and
        ½ qᵀ K_t q that of the twist strains [J per unit of q squared].
    """
    E, C = model.wing.section.strains(model.wing.chord)
    bending = np.zeros(E.shape[1], bool)
    bending[[IDX[s] for s in BENDING_STATE]] = True
    touches_b, touches_t = np.any(E[:, bending] != 0, axis=1), np.any(E[:, ~bending] != 0, axis=1)
    if np.any(touches_b & touches_t):
        raise ValueError("a strain of this section mixes bending and twist fields; the energy does not split")
    out = []
    for rows in (touches_b, touches_t):
        Cpart = np.where(np.outer(rows, rows), C, 0.0)
        out.append(model.integral(E.T @ Cpart @ E))
    return tuple(out)


def bending_share(model, q):
    """The bending share U_b / (U_b + U_t) of mode shapes (module docstring).

    Parameters
    ----------
    model : wingaero.galerkin.GalerkinModel
        The wing's matrices.
    q : numpy.ndarray
        Coefficient vector(s), shape (ndof,) or (ndof, count); complex shapes count by their
        amplitudes.

    Returns
    -------
    float or numpy.ndarray
        The bending share [-] in [0, 1], one per column.
    """
    K_b, K_t = energy_split_matrices(model)
    q = np.asarray(q)
    u_b = np.real(np.einsum("i...,ij,j...->...", q.conj(), K_b, q))
    u_t = np.real(np.einsum("i...,ij,j...->...", q.conj(), K_t, q))
    return u_b / (u_b + u_t)


def nodes(values):
    """Sign changes of a real field sampled along the span, stations below :data:`NODE_FLOOR` of its largest skipped."""
    values = np.asarray(values, float)
    big = values[np.abs(values) > NODE_FLOOR * np.max(np.abs(values))]
    return int(np.count_nonzero(np.diff(np.sign(big))))


def ordinal(n):
    """1 -> "1st", 2 -> "2nd", 11 -> "11th", 23 -> "23rd"."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def label(share, h, theta):
    """The name of one mode from its bending share and its real h and theta along the span."""
    if share >= DOMINANT:
        return f"{ordinal(nodes(h) + 1)} bending"
    if share <= 1 - DOMINANT:
        return f"{ordinal(nodes(theta) + 1)} torsion"
    return "coupled bending–torsion"


def mode_labels(model, q, stations=401):
    """Names of real mode shapes: "1st bending", "2nd torsion", "coupled bending–torsion".

    A share of at least 80 % is a bending mode, at most 20 % a torsion mode, numbered by the
    nodes of h or θ along the span; anything between is coupled.

    Parameters
    ----------
    model : wingaero.galerkin.GalerkinModel
        The wing's matrices.
    q : numpy.ndarray
        Real coefficient vectors of the modes, shape (ndof, count)
        (:func:`wingaero.vibration.modes`).
    stations : int
        Points along 0 ≤ η ≤ 1 at which the nodes are counted.

    Returns
    -------
    list of str
        One name per column of ``q``.
    """
    q = np.asarray(q, float)
    share = np.atleast_1d(bending_share(model, q))
    fields = model.fields_on_span(q.T, stations)
    return [label(s, h, t) for s, h, t in zip(share, fields["h"], fields["theta"])]


def system_labels(system, count):
    """Names of the lowest ``count`` in-vacuo modes of a :class:`wingaero.flutter.FlutterSystem` (its branches)."""
    return mode_labels(system.model, system.T @ system.vacuum_shapes[:, :count])


def certified_mode_labels(wing, count=3, tolerance=DEFAULT_TOLERANCE):
    """Names of the lowest in-vacuo modes of a wing, on the discretization that certifies them.

    The frequencies are certified to ``tolerance`` (:func:`wingaero.convergence.certified_analysis`)
    and the shapes of that discretization are named by :func:`mode_labels`.

    Parameters
    ----------
    wing : wingaero.wing.Wing
        The wing, with its stores.
    count : int
        Modes named, lowest first.
    tolerance : float
        Relative discretization error asked of every result [-] (:func:`wingaero.convergence.certify`).

    Returns
    -------
    list of str
        ``count`` names, lowest frequency first.
    """
    r = certified_analysis(wing, Flow(), 1.0, ("frequencies",), count, tolerance=tolerance, warn=False)
    return system_labels(r.system, count)
