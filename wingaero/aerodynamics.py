r"""Strip-theory aerodynamics of a swept wing: Theodorsen's function and the load coefficients.

Sign convention (the paper's): :math:`h` positive up, :math:`\theta` positive nose up, lift up,
moment about the elastic axis positive nose up, :math:`(\,)' = d/dx_2` along the swept axis,
:math:`U = V\cos\Lambda` normal to it, :math:`k = \omega b / U`, motion :math:`\propto e^{i\omega t}`.
"""
from dataclasses import dataclass
import numbers

import numpy as np
from scipy.special import hankel2

from .checks import require_choice, require_int, require_positive, require_range
from .lattice import DoubletLattice
from .section import IDX

LOADS = ("L", "M")
#: the aerodynamic models, :attr:`Flow.aerodynamics`
AERODYNAMICS = ("strip", "doublet-lattice")
#: most panels along the chord or the span of the doublet lattice's half wing (:attr:`Flow.panels`)
MAX_PANELS = 64
MOTIONS = ("h", "h1", "theta", "theta1")


def theodorsen(k, kind="exact"):
    """Theodorsen's function C(k) = F + iG.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency k = ω b / U [-], finite and ≥ 0.
    kind : {"exact", "rational"}
        ``"exact"``: H₁(k) / (H₁(k) + i H₀(k)) with Hankel functions of the second kind;
        ``"rational"``: the paper's rational approximation, Eq. (18). Both are exactly 1 at
        k = 0 (steady flow).

    Returns
    -------
    complex or numpy.ndarray
        C(k) [-], of the shape of ``k``.

    Raises
    ------
    ValueError
        When ``k`` is negative or not finite, or ``kind`` is neither choice.

    References
    ----------
    Theodorsen (1935); Gern and Librescu (2000), Eq. (18).
    """
    require_choice("flow.theodorsen", kind, ("exact", "rational"))
    k = np.asarray(k, dtype=float)
    positive = k > 0
    if not (positive | (k == 0)).all() or np.isinf(k).any():  # NaN is neither positive nor zero
        raise ValueError("reduced frequency k: must be finite and >= 0")
    kk = np.where(positive, k, 1.0)
    if kind == "exact":
        H1, H0 = hankel2(1, kk), hankel2(0, kk)
        C = H1 / (H1 + 1j * H0)
    else:  # Eq. (18)
        F = ((0.021573 + 0.210400 * kk + 0.512607 * kk**2 + 0.500502 * kk**3)
             / (0.021508 + 0.251239 * kk + 1.035378 * kk**2 + kk**3))
        G = -((0.001995 + 0.327214 * kk + 0.122397 * kk**2 + 0.000146 * kk**3)
              / (0.089318 + 0.934530 * kk + 2.481481 * kk**2 + kk**3))
        C = F + 1j * G
    return np.where(positive, C, 1.0 + 0j)


@dataclass(frozen=True)
class Flow:
    """Free stream and aerodynamic model.

    Parameters
    ----------
    density : float
        Air density ρ [kg/m³], in [0, 1e4]; 0 gives vacuum.
    lift_curve_slope : {"2pi", "finite-span"} or float or callable
        a₀ [1/rad]: 2π, the finite-span a₀ = 2π AR / (AR + 4 cos Λ) (the paper's Eq. 12), a
        number in (0, 4π), or a function of η.
    theodorsen : {"exact", "rational"}
        Theodorsen's function, see :func:`theodorsen`.
    aerodynamic_center : float
        Chord fraction from the leading edge [-] (0.25).
    swept_apparent_mass : {"downwash", "substitution"}
        The apparent-mass term in θ′ of the swept strip (book, chapter "Derivation", section
        "Unsteady strip theory with sweep").
    prandtl_glauert_mach : float
        Normal Mach number M_n = V cos Λ / a [-] at which the lift-curve slope is
        a₀ / √(1 − M_n²); 0 (default) is incompressible, a₀ itself. The doublet lattice is
        computed at the free-stream Mach number M_n / cos Λ.
    aerodynamics : {"strip", "doublet-lattice"}
        Strip theory (:class:`StripTheory`, the paper's) or the lifting surface of
        :class:`wingaero.lattice.DoubletLattice`; :func:`operator` builds the one named.
    panels : tuple of two int, optional
        Chordwise and spanwise panels of the doublet lattice's half wing (None: its default).

    Raises
    ------
    ValueError
        When a field is outside its range; the message names the case-file key
        (``flow.density`` and so on).

    References
    ----------
    Barmby, Cunningham and Garrick (1951) and Yates (1966) for the strip theory of swept
    wings; Gern and Librescu (2000), Eqs. (12) and (16)–(18).
    """

    density: float = 1.225
    lift_curve_slope: object = "2pi"
    theodorsen: str = "exact"
    aerodynamic_center: float = 0.25
    swept_apparent_mass: str = "downwash"
    prandtl_glauert_mach: float = 0.0
    aerodynamics: str = "strip"
    panels: tuple = None

    def __post_init__(self):
        require_positive("flow.density", self.density, allow_zero=True, hi=1e4)
        a0 = self.lift_curve_slope
        if isinstance(a0, str):
            require_choice("flow.lift_curve_slope", a0, ("2pi", "finite-span"))
        elif isinstance(a0, numbers.Real):
            require_range("flow.lift_curve_slope", a0, 0.0, 4 * np.pi, open_=True)
        elif not callable(a0):
            raise ValueError("flow.lift_curve_slope: must be '2pi', 'finite-span', a number or a function of eta")
        require_choice("flow.theodorsen", self.theodorsen, ("exact", "rational"))
        require_range("flow.aerodynamic_center", self.aerodynamic_center, 0.0, 1.0)
        require_choice("flow.swept_apparent_mass", self.swept_apparent_mass, ("downwash", "substitution"))
        require_range("flow.prandtl_glauert_mach", self.prandtl_glauert_mach, 0.0, 1.0)
        if self.prandtl_glauert_mach == 1.0:
            raise ValueError("flow.compressibility: the Prandtl-Glauert correction is infinite at normal Mach 1")
        require_choice("flow.aerodynamics", self.aerodynamics, AERODYNAMICS)
        if self.panels is not None:
            if isinstance(self.panels, str) or not hasattr(self.panels, "__len__") or len(self.panels) != 2:
                raise ValueError(f"flow.panels: must be [chordwise, spanwise] (got {self.panels!r})")
            object.__setattr__(self, "panels", tuple(require_int("flow.panels", n, 1, MAX_PANELS) for n in self.panels))

    def slope(self, wing):
        """Lift-curve slope a0(eta) [1/rad] as a function of eta, corrected by Prandtl-Glauert when asked."""
        base = self._incompressible_slope(wing)
        if self.prandtl_glauert_mach == 0.0:
            return base
        factor = 1.0 / np.sqrt(1.0 - self.prandtl_glauert_mach**2)
        return lambda eta: factor * base(eta)

    def _incompressible_slope(self, wing):
        a0 = self.lift_curve_slope
        if a0 == "2pi":
            return lambda eta: np.full_like(np.asarray(eta, float), 2 * np.pi)
        if a0 == "finite-span":
            AR = wing.aspect_ratio
            value = 2 * np.pi * AR / (AR + 4 * np.cos(wing.sweep_rad))
            return lambda eta: np.full_like(np.asarray(eta, float), value)
        if callable(a0):
            return lambda eta: np.asarray(a0(np.asarray(eta, float)), float)
        return lambda eta: np.full_like(np.asarray(eta, float), float(a0))


def section_geometry(wing, flow):
    """a (elastic axis aft of mid-chord), e (AC to EA) and d (EA to the 3/4-point), in semichords."""
    x_ea = wing.section.elastic_axis
    x_ac = flow.aerodynamic_center
    return 2 * x_ea - 1, 2 * (x_ea - x_ac), 2 * (x_ac + 0.5 - x_ea)


#: the functions of k that the strip coefficients are linear combinations of (:func:`strip_coefficient_terms`)
K_TERMS = ("1", "1/k", "1/k^2", "C/k", "C/k^2")


def strip_coefficient_terms(a, e, d, sweep, apparent_mass="downwash"):
    """The strip coefficients of :func:`strip_coefficients` as combinations of the :data:`K_TERMS`, shape (5, 2, 4).

    Every coefficient is N0 + N1 / k + N2 / k^2 (noncirculatory) or C(k) (Q1 / k + Q2 / k^2)
    (circulatory, C Theodorsen's function): entries 0-2 are N0, N1, N2 and 3-4 are Q1, Q2,
    [load (L, M), motion (h, h', theta, theta')] as in :func:`strip_coefficients`. A model's
    load matrices are then five fixed matrices whose weights are the only thing that
    changes with k.
    """
    t = np.tan(sweep)
    out = np.zeros((5, 2, 4), dtype=complex)
    N0, N1, N2, Q1, Q2 = out
    N0[0, 0], N0[0, 2], N0[1, 0], N0[1, 2] = 1.0, a, a, 1 / 8 + a**2
    N1[0, 1], N1[0, 2], N1[0, 3] = -1j * t, 1j, -1j * a * t
    N1[1, 1], N1[1, 2], N1[1, 3] = -1j * a * t, -1j * (0.5 - a), -1j * (1 / 8 + a**2) * t
    N2[1, 3] = -0.5 * t
    if apparent_mass == "substitution":  # theta_dot -> theta_dot + V sin(Lambda) theta' everywhere
        N2[0, 3] += t
        N2[1, 3] += a * t
    Q1[0, 0], Q1[0, 2] = -2j, 2j * d
    Q2[0, 1], Q2[0, 2], Q2[0, 3] = -2 * t, 2.0, 2 * d * t
    Q1[1], Q2[1] = e * Q1[0], e * Q2[0]
    return out


def k_terms(k, C):
    """The values of the :data:`K_TERMS` at reduced frequencies ``k`` with Theodorsen's ``C`` there: k.shape + (5,)."""
    inv = 1 / np.asarray(k, dtype=float)
    out = np.empty(inv.shape + (5,), dtype=complex)
    out[..., 0] = 1.0
    out[..., 1] = inv
    out[..., 2] = inv * inv
    out[..., 3] = C * inv
    out[..., 4] = C * (inv * inv)
    return out


def strip_coefficients(k, a, e, d, sweep, C, apparent_mass="downwash"):
    """Coefficients of the unsteady lift and moment of a swept strip (book, Eq. strip-loads).

        L = pi rho omega^2 b^3 [l_h h/b + l_h' h' + l_t theta + l_t' b theta']
        M = pi rho omega^2 b^4 [m_h h/b + m_h' h' + m_t theta + m_t' b theta']

    Returned as (noncirculatory, circulatory) arrays of shape k.shape + (2, 4)
    [load (L, M), motion (h, h', theta, theta')]; the circulatory part is for
    a0 = 2 pi and scales with a0 / (2 pi). ``a`` is the elastic axis aft of mid-chord,
    ``e`` the aerodynamic centre to the elastic axis and ``d`` the elastic axis to the
    collocation point, in semichords; with the quarter-chord AC (e = a + 1/2, d = 1/2 - a)
    these are Theodorsen's coefficients, and for sweep they agree with Barmby,
    Cunningham & Garrick (NACA Rep. 1014) as coded by Yates (book, "Derivation").
    Evaluated as the combination of :func:`strip_coefficient_terms` at k.
    """
    terms = strip_coefficient_terms(a, e, d, sweep, apparent_mass)
    w = k_terms(k, np.asarray(C))
    nc = np.tensordot(w[..., :3], terms[:3], axes=1)
    circ = np.tensordot(w[..., 3:], terms[3:], axes=1)
    return nc, circ


def operator(model, flow, T=None):
    """The unsteady aerodynamic operator that ``flow.aerodynamics`` names, on the coordinates q = T a.

    Either has ``term_matrices`` H_i, ``k_weights(k)`` w_i(k) with A(k) = Σ_i w_i(k) H_i, ``matrix(k)`` and
    ``k_max``, the largest reduced frequency it holds.
    """
    if flow.aerodynamics == "doublet-lattice":
        return DoubletLattice(model, flow, T)
    return StripTheory(model, flow, T)


class StripTheory:
    """Unsteady strip-theory load matrices of a Galerkin model on coordinates q = T a.

    :meth:`matrix` returns A(k) with generalized aerodynamic force ω² A(k) a, so that flutter
    is K a = ω² (M + A(k)) a (the paper's Eq. 20). Store aerodynamics are neglected, as in
    the paper.

    Parameters
    ----------
    model : GalerkinModel
        The wing's matrices.
    flow : Flow
        Free stream and aerodynamic model.
    T : numpy.ndarray, optional
        The reduction q = T a (:meth:`~wingaero.galerkin.GalerkinModel.reduction`); the
        identity by default.

    References
    ----------
    Barmby, Cunningham and Garrick (1951), as coded by Yates (1966); Gern and Librescu
    (2000), Eqs. (16)–(20), whose signs differ from ours (book, chapter "Derivation", section
    "Unsteady strip theory with sweep").
    """

    k_max = np.inf

    def __init__(self, model, flow, T=None):
        wing = model.wing
        T = np.eye(model.ndof) if T is None else T
        self.flow = flow
        self.wing = wing
        self.geometry = section_geometry(wing, flow)
        b = wing.semichord
        slope = flow.slope(wing)
        # dimensional factor of each (load, motion) entry and its row in the virtual work
        powers = np.array([[2, 3, 3, 4], [3, 4, 4, 5]])
        self.size = T.shape[1]
        # (noncirculatory, circulatory) x (load, motion) shape matrices, kept as one (16, n * n) array so that
        # A(k) is one matrix product
        # the state entries at the quadrature points on the coordinates a (q = T a): every shape matrix
        # l int N_row^T w N_col d eta is then a product of two (points, n) arrays
        rows = np.concatenate([model.N[:, IDX[r]] @ T for r in ("h", "theta")], axis=1)  # delta W = L dh + M dtheta
        cols = np.concatenate([model.N[:, IDX[c]] @ T for c in MOTIONS], axis=1)
        w = model.weights * wing.semispan
        scale = np.pi * flow.density * b ** powers[:, :, None, None]
        n = self.size
        G = np.stack([scale * ((rows.T * weight) @ cols).reshape(2, n, 4, n).transpose(0, 2, 1, 3)
                      for weight in (w, w * slope(model.eta) / (2 * np.pi))])
        a, e, d = self.geometry
        terms = strip_coefficient_terms(a, e, d, wing.sweep_rad, flow.swept_apparent_mass)
        # A(k) = sum over the K_TERMS of their value at k times a fixed matrix: nc terms on G[0], circ on G[1]
        self._H = np.concatenate([terms[:3].reshape(3, 8) @ G[0].reshape(8, -1),
                                  terms[3:].reshape(2, 8) @ G[1].reshape(8, -1)])

    @property
    def term_matrices(self):
        """The five fixed matrices (5, n, n) [kg] whose combination with the :data:`K_TERMS` at k is A(k)."""
        return self._H.reshape(5, self.size, self.size)

    def k_weights(self, k):
        """The :data:`K_TERMS` at ``k`` (Theodorsen's function of the flow), k.shape + (5,)."""
        k = np.asarray(k, dtype=float)
        return k_terms(k, theodorsen(k, self.flow.theodorsen))

    def coefficients(self, k):
        C = theodorsen(k, self.flow.theodorsen)
        a, e, d = self.geometry
        return strip_coefficients(k, a, e, d, self.wing.sweep_rad, C, self.flow.swept_apparent_mass)

    def matrix(self, k):
        """A(k), stacked over the shape of ``k`` [kg]: the :data:`K_TERMS` at k times the model's five matrices."""
        k = np.asarray(k, dtype=float)
        return (self.k_weights(k) @ self._H).reshape(k.shape + (self.size, self.size))
