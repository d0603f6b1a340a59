r"""Extended Galerkin discretisation (Eq. 11): trial functions, quadrature and matrices.

Each independent field (h, theta, and with transverse shear f2, g2) is expanded in
piecewise polynomials on spanwise elements. Two layouts (``solution.elements``):

* ``"stores"`` (default): the span is split at every store station; on each element
  the field is a Legendre series of one degree, and neighbouring elements are joined
  with exactly the continuity the strain energy requires (book, "Elements"). A
  concentrated store makes the shear force, torque (and, with transverse shear, the
  rotations' resultants) jump at its station; those jumps are natural conditions of
  the variational statement, so the discrete solution kinks where the exact one does
  and converges exponentially in the degree.
* ``"single"``: the paper's method, one polynomial per field over the whole span
  (``basis``: the paper's :math:`\eta^j`, or Legendre functions spanning the same space). A
  store away from the tip is then a kink that no polynomial represents, and the error
  falls only algebraically.

Both vanish at the root to the order the geometric boundary conditions (Eq. 7)
demand; the natural (tip) conditions follow from the variational statement.
"""
from dataclasses import dataclass
import functools
import warnings

import numpy as np
from numpy.polynomial import Legendre, Polynomial
from numpy.polynomial import legendre as leg
import scipy.linalg

from .section import IDX, STATE
from .checks import require_choice, require_int

BASES = ("legendre", "monomial")
ELEMENTS = ("stores", "single")
#: derivatives of each field that enter the state vector u (section.STATE)
DERIVATIVES = {"h": ("h", "h1", "h2"), "theta": ("theta", "theta1", "theta2"),
               "f2": ("f2", "f21"), "g2": ("g2", "g21")}


def root_orders(wing):
    """Number of vanishing derivatives at the root for each independent field."""
    restrained = wing.warping == "restrained"
    if wing.section.transverse_shear:
        return {"h": 1, "theta": 1, "f2": 1, "g2": 1 if restrained else 0}
    return {"h": 2, "theta": 2 if restrained else 1}


def continuity_orders(wing):
    """Number of derivatives of each field continuous where two elements meet.

    One less than the highest derivative in the strain energy (the field must be in
    H^m for an energy in its m-th derivative): with transverse shear every strain is a
    first derivative, so h, theta, f2, g2 are continuous; in the Kirchhoff limit h''
    enters, so h and h' are continuous, and theta' too when a warping stiffness
    multiplies theta'' (always for a plate, through c^3 D22 / 12; for a beam when
    EGamma > 0). The derivative above that is free to jump, which is where a store's
    inertia force and moment act.
    """
    if wing.section.transverse_shear:
        return dict.fromkeys(root_orders(wing), 1)
    E, C = wing.section.strains(wing.chord)
    energy = np.abs(E.T @ C @ E)
    warping = energy[IDX["theta2"], IDX["theta2"]] + energy[IDX["g21"], IDX["g21"]] > 0
    return {"h": 2, "theta": 2 if warping else 1}


def element_breaks(wing):
    """Element end points on eta: 0, every station of a store with mass inside the span, 1.

    Stations closer than 1e-9 to each other or to an end count as one; a massless
    store exerts no force, so the fields do not kink there and it needs no break.
    """
    breaks = [0.0]
    for x in sorted(s.position for s in wing.stores if s.mass > 0):
        if breaks[-1] + 1e-9 < x < 1.0 - 1e-9:
            breaks.append(x)
    return np.array(breaks + [1.0])


def _legendre_derivatives(xi, degree, order, scale):
    """d^order/d eta^order of P_0..P_degree at local points xi, with d xi/d eta = ``scale``."""
    if order > degree:
        return np.zeros((np.size(xi), degree + 1))
    D = leg.legder(np.eye(degree + 1), m=order, scl=scale) if order else np.eye(degree + 1)
    return leg.legvander(np.asarray(xi, float), degree - order) @ D


@functools.lru_cache(maxsize=1024)
def _local_table(breaks, degree, eta_bytes, order):
    """:meth:`FieldBasis.local`, cached: a sweep that keeps the stations (ply angle, stiffness, mass,
    flow) evaluates the same polynomials at the same quadrature points for every wing."""
    breaks, eta = np.array(breaks), np.frombuffer(eta_bytes)
    elements = breaks.size - 1
    e = np.clip(np.searchsorted(breaks, eta, side="right") - 1, 0, elements - 1)
    p1 = degree + 1
    out = np.zeros((eta.size, elements * p1))
    for k in np.unique(e):
        a, b = breaks[k], breaks[k + 1]
        rows = e == k
        out[np.ix_(rows, np.arange(k * p1, (k + 1) * p1))] = _legendre_derivatives(
            2 * (eta[rows] - a) / (b - a) - 1, degree, order, 2 / (b - a))
    out.setflags(write=False)
    return out


class FieldBasis:
    r"""One field's trial functions: a Legendre series of one degree on each element, combined by Z.

    The function with coefficient vector a is, on element e, sum_j (Z a)_(e, j) P_j(xi),
    xi mapping the element onto [-1, 1]. ``Z`` holds the root and continuity conditions
    (its columns span their null space) or, for the paper's single polynomial, the
    Legendre coefficients of the paper's :math:`\eta^j` functions.
    """

    def __init__(self, breaks, degree, Z):
        self.breaks, self.degree, self.Z = np.asarray(breaks, float), degree, Z
        self.size = Z.shape[1]
        self.breaks.flags.writeable = self.Z.flags.writeable = False  # shared by every model with these breaks

    @property
    def elements(self):
        return self.breaks.size - 1

    def local(self, eta, order=0):
        """Element-wise Legendre derivatives at ``eta``: (len(eta), elements * (degree + 1)), read-only."""
        eta = np.atleast_1d(np.asarray(eta, float))
        return _local_table(tuple(self.breaks), self.degree, eta.tobytes(), order)

    def values(self, eta, order=0):
        """d^order/d eta^order of every trial function at ``eta``: (len(eta), size)."""
        return self.local(eta, order) @ self.Z

    @functools.cached_property
    def gram_condition(self):
        r"""Condition number of the Gram matrix :math:`\int_0^1 \phi_i \phi_j \, d\eta`, diagonally scaled (exact).

        The scaling makes it a measure of near linear dependence alone, blind to how
        each function happens to be normalised (unit diagonal).
        """
        h = np.repeat(np.diff(self.breaks), self.degree + 1)
        G = self.Z.T @ (self.Z * (h / (2 * np.tile(np.arange(self.degree + 1), self.elements) + 1))[:, None])
        d = 1 / np.sqrt(np.diag(G))
        return float(np.linalg.cond(G * d[:, None] * d[None, :]))


@functools.lru_cache(maxsize=256)
def _single_polynomial(root_order, terms, kind):
    """The paper's one polynomial per field on [0, 1]: eta^(r+j) or eta^r P_j(2 eta - 1), j < terms."""
    degree = root_order + terms - 1
    Z = np.zeros((degree + 1, terms))
    for j in range(terms):
        if kind == "monomial":
            f = Polynomial.basis(root_order + j, domain=[0, 1], window=[0, 1]).convert(kind=Legendre, domain=[0, 1])
        else:
            f = Legendre.basis(j, domain=[0, 1]) * Legendre.identity(domain=[0, 1]) ** root_order
        Z[: f.coef.size, j] = f.coef
    return FieldBasis([0.0, 1.0], degree, Z)


@functools.lru_cache(maxsize=256)
def _elementwise(breaks, root_order, continuity, terms):
    """Legendre series of one degree on each element, joined C^(continuity - 1) (a p-version element).

    The unknowns are the first ``continuity`` derivatives at every break but the tip,
    each times L^j with L the shorter adjoining element, and each element's own
    functions. An element between two breaks carries the 2 * continuity Hermite
    interpolants of those end values (degree 2 continuity - 1) and bubbles
    (1 - xi^2)^continuity P_j(xi) that vanish at both ends to that order; the tip
    element carries the Taylor polynomials of its inboard end values and functions
    (1 + xi)^continuity P_j(xi) free at the tip. Shared end values make the field
    C^(continuity - 1) exactly; the basis stays local and scaled, so that a short
    element (a store near the root, the tip or another store) keeps the matrices well
    conditioned. The root's first ``root_order`` end values are zero and left out. With
    one element this spans the space of the single Legendre polynomial. Cached (``breaks``
    a tuple): a sweep that keeps the stations builds each basis once.
    """
    breaks, c = np.array(breaks), continuity
    degree = max(root_order + terms - 1, 2 * c - 1)
    p1, n_el = degree + 1, breaks.size - 1
    h = np.diff(breaks)
    L = np.minimum(np.concatenate([h[:1], h]), np.concatenate([h, h[-1:]]))  # length scale at each break
    ends = [(b, j) for b in range(n_el) for j in range(c) if b > 0 or j >= root_order]
    index = {e: i for i, e in enumerate(ends)}
    own = [p1 - 2 * c] * (n_el - 1) + [p1 - c]
    first = len(ends) + np.concatenate([[0], np.cumsum(own)])
    Z = np.zeros((n_el * p1, first[-1]))
    for e in range(n_el):
        tip = e == n_el - 1
        shared = [(e, -1.0)] if tip else [(e, -1.0), (e + 1, 1.0)]
        # end functions: the Legendre combinations whose scaled end derivatives are the unit vectors
        V = np.array([_legendre_derivatives([x], c * len(shared) - 1, j, 2 / h[e])[0] * L[b] ** j
                      for b, x in shared for j in range(c)])
        H = np.linalg.inv(V)
        for k, key in enumerate((b, j) for b, _ in shared for j in range(c)):
            if key in index:
                Z[e * p1: e * p1 + H.shape[0], index[key]] = H[:, k]
        Z[e * p1:(e + 1) * p1, first[e]:first[e + 1]] = _bubbles(c, degree, tip)
    return FieldBasis(breaks, degree, Z)


@functools.lru_cache(maxsize=None)
def _bubbles(c, degree, tip=False):
    """Legendre coefficients of (1 - xi^2)^c P_j(xi) (vanishing to order c at both ends), or with
    ``tip`` of (1 + xi)^c P_j(xi) (at the inboard end only), up to ``degree``; each scaled to a largest of 1."""
    weight = (Legendre([1, 1]) if tip else Legendre([1, 0, -1])) ** c  # 1 + xi, or 3/2 (1 - xi^2)
    out = np.zeros((degree + 1, degree + 1 - (1 if tip else 2) * c))
    for j in range(out.shape[1]):
        coef = (weight * Legendre.basis(j)).coef
        out[: coef.size, j] = coef / np.max(np.abs(coef))
    out.flags.writeable = False
    return out


def field_bases(wing, discretization):
    """The trial functions of every independent field of ``wing``."""
    n, kind = discretization.terms, discretization.basis
    if discretization.elements == "single":
        return {f: _single_polynomial(r, n, kind) for f, r in root_orders(wing).items()}
    breaks = element_breaks(wing)
    cont = continuity_orders(wing)
    return {f: _elementwise(tuple(breaks), r, cont[f], n) for f, r in root_orders(wing).items()}


def state_matrix_of(bases, semispan, transverse_shear, eta):
    """:meth:`GalerkinModel.state_matrix` of the fields' ``bases`` ((field, FieldBasis) pairs, in block order)."""
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    sizes = [b.size for _, b in bases]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    N = np.zeros((eta.size, len(STATE), int(offsets[-1])))
    for (field, basis), start, stop in zip(bases, offsets[:-1], offsets[1:]):
        for order, row in enumerate(DERIVATIVES[field]):
            N[:, IDX[row], start:stop] = basis.values(eta, order) / semispan**order
    if not transverse_shear:
        # Kirchhoff constraint, exact: f2 = -h', g2 = theta' (gamma13 = gamma23 = 0)
        N[:, IDX["f2"]] = -N[:, IDX["h1"]]
        N[:, IDX["f21"]] = -N[:, IDX["h2"]]
        N[:, IDX["g2"]] = N[:, IDX["theta1"]]
        N[:, IDX["g21"]] = N[:, IDX["theta2"]]
    return N


def _split(massive):
    """An orthonormal basis Y of the span of the columns ``massive`` and one, Z, of its orthogonal complement."""
    Y = np.linalg.qr(massive)[0]
    return Y, np.linalg.svd(Y.T)[2][Y.shape[1]:].T


@functools.lru_cache(maxsize=64)
def _coordinate_split(ndof, blocks):
    """:func:`_split` of the unit columns of the coordinate ``blocks`` ((start, stop) pairs), read-only: it depends
    on the layout alone, which the points of a sweep share."""
    out = _split(np.hstack([np.eye(ndof)[:, start:stop] for start, stop in blocks]))
    for a in out:
        a.flags.writeable = False
    return out


def _fields(N, q):
    """The fields h, theta, f2 and g2 of coefficient vectors ``q`` (..., ndof) at the stations of ``N``."""
    u = np.moveaxis(np.tensordot(N, q, axes=([2], [-1])), (0, 1), (-2, -1))  # (..., point, state)
    return {name: u[..., IDX[name]] for name in ("h", "theta", "f2", "g2")}


@functools.lru_cache(maxsize=256)
def _state_at(bases, semispan, transverse_shear, eta):
    """The state matrix at the stations ``eta`` (a tuple), read-only, keyed like :func:`_quadrature`: a store's
    station and the mode names' span grid are the same for every wing of a sweep of one layout."""
    N = state_matrix_of(bases, semispan, transverse_shear, eta)
    N.flags.writeable = False
    return N


@functools.lru_cache(maxsize=48)  # a certified point's levels of four store configurations; N is ~0.1-2 MB
def _quadrature(bases, semispan, transverse_shear):
    """Gauss points eta and weights on each element, exact for the products of two trial functions, and the state
    matrix N there (read-only): the parameter-free part of every model with these bases, semispan and kinematics,
    which a sweep over stiffness, mass or flow shares. Keyed by the (cached, immutable) bases themselves."""
    breaks = bases[0][1].breaks
    x, w = leg.leggauss(max(b.degree for _, b in bases) + 3)
    h = np.diff(breaks)
    eta = (breaks[:-1, None] + h[:, None] * (x + 1) / 2).ravel()
    weights = (h[:, None] * w / 2).ravel()
    N = state_matrix_of(bases, semispan, transverse_shear, eta)
    for a in (eta, weights, N):
        a.flags.writeable = False
    return eta, weights, N


#: above the Gram condition number WARN_CONDITION (1e11) results lose digits (a warning); above
#: REFUSE_CONDITION (1e14) they are noise (an error)
WARN_CONDITION, REFUSE_CONDITION = 1e11, 1e14


#: the most polynomial terms per field a discretization may have
MOST_TERMS = 40


@dataclass(frozen=True)
class Discretization:
    """Polynomial terms per field (per element) and the layout of the trial functions.

    Parameters
    ----------
    terms : int
        Polynomial terms per field on each element, 1 to 40.
    basis : {"legendre", "monomial"}
        The single polynomial's basis; ``"monomial"`` is the paper's ηʲ and needs
        ``elements="single"``.
    elements : {"stores", "single"}
        Split the span at every store station (default, exponential convergence), or the
        paper's single polynomial over the whole span.

    Raises
    ------
    ValueError
        When a field is outside its range or the monomial basis is asked with elements; the
        message names the case-file key (``solution.terms`` and so on).

    References
    ----------
    Gern and Librescu (2000), Eq. (11), the extended Galerkin method.
    """

    terms: int = 8
    basis: str = "legendre"
    elements: str = "stores"

    def __post_init__(self):
        require_int("solution.terms", self.terms, 1, MOST_TERMS)
        require_choice("solution.basis", self.basis, BASES)
        require_choice("solution.elements", self.elements, ELEMENTS)
        if self.basis == "monomial" and self.elements != "single":
            raise ValueError("solution.basis: 'monomial' is the paper's single-polynomial basis; "
                             "it needs solution.elements = 'single'")

    def with_terms(self, terms):
        return Discretization(terms, self.basis, self.elements)


class GalerkinModel:
    """Stiffness and mass matrices of a wing, and the state operator N(η).

    Parameters
    ----------
    wing : Wing
        The wing, with its stores.
    discretization : Discretization
        Terms, basis and element layout.

    Attributes
    ----------
    K, M : numpy.ndarray
        Stiffness and mass matrices on the coefficient vector q (strain and kinetic energy
        ½ qᵀ K q and ½ q̇ᵀ M q̇, in the SI units of the fields' coefficients).
    fields : tuple of str
        The independent fields (h, θ, and with transverse shear f2, g2), each a block of q.
    bases : dict
        The trial functions of each field.
    breaks : numpy.ndarray
        Element end points on η.

    Raises
    ------
    ValueError
        When the basis is numerically singular (Gram condition number above
        :data:`REFUSE_CONDITION`); above :data:`WARN_CONDITION` a RuntimeWarning says the
        results may be inaccurate.

    References
    ----------
    Gern and Librescu (2000), Eq. (11); the element layout is the book's (chapter
    "Derivation", section "The extended Galerkin method").
    """

    def __init__(self, wing, discretization=Discretization()):
        self.wing = wing
        self.discretization = discretization
        self.bases = field_bases(wing, discretization)
        self.fields = tuple(self.bases)
        self.breaks = self.bases["h"].breaks
        self.basis_condition = max(b.gram_condition for b in self.bases.values())
        self._check_conditioning()
        sizes = [self.bases[f].size for f in self.fields]
        self._offsets = np.concatenate([[0], np.cumsum(sizes)])
        self.ndof = int(self._offsets[-1])
        self.eta, self.weights, self.N = _quadrature(tuple(self.bases.items()), wing.semispan,
                                                     wing.section.transverse_shear)
        c = wing.chord
        E, C = wing.section.strains(c)
        self.K = self.integral(E.T @ C @ E)
        self.M = self.integral(wing.section.mass(c))
        for store in wing.stores:
            Ns = self.station_state(store.position)
            self.M += Ns.T @ store.mass_matrix(wing.sweep, c) @ Ns
        self.K = (self.K + self.K.T) / 2
        self.M = (self.M + self.M.T) / 2

    def block(self, field):
        i = self.fields.index(field)
        return slice(int(self._offsets[i]), int(self._offsets[i + 1]))

    def state_matrix(self, eta):
        """The state operator N, u(η) = N(η) q, with d/dx2 = (1/l) d/dη.

        At an element break the element on the outboard side is used; every quantity a
        store or a load needs there (h, θ, f2) is continuous.

        Parameters
        ----------
        eta : float or array_like
            Spanwise stations η = x2 / l [-].

        Returns
        -------
        numpy.ndarray
            Shape (len(eta), len(STATE), ndof).
        """
        return state_matrix_of(tuple(self.bases.items()), self.wing.semispan, self.wing.section.transverse_shear, eta)

    def station_state(self, eta):
        """:meth:`state_matrix` at one station ``eta`` (len(STATE), ndof), read-only and cached by layout: a store's
        station is the same for every wing of a sweep that does not move it."""
        return _state_at(tuple(self.bases.items()), self.wing.semispan, self.wing.section.transverse_shear,
                         (float(eta),))[0]

    def integral(self, local, weight=None):
        r"""The integral :math:`l \int_0^1 N^T L N \, d\eta` of the matrix ``local`` (:math:`L`) by Gauss quadrature;
        ``weight(eta)`` optional."""
        w = self._weights(weight)
        NtL = np.swapaxes(self.N, 1, 2) @ local
        return np.sum((NtL * w[:, None, None]) @ self.N, axis=0)

    def pair(self, row, col, weight=None):
        r"""The integral :math:`l \int_0^1 N_r^T N_c \, d\eta` for two state entries, rows :math:`r` and columns
        :math:`c` (an aerodynamic shape matrix)."""
        w = self._weights(weight)
        return (self.N[:, IDX[row]].T * w) @ self.N[:, IDX[col]]

    def _weights(self, weight):
        w = self.weights * self.wing.semispan
        return w if weight is None else w * weight(self.eta)

    def fields_at(self, q, eta):
        """The fields h, θ, f2 and g2 along the span.

        Parameters
        ----------
        q : numpy.ndarray
            Coefficient vector(s), last axis of length ndof (real or complex).
        eta : array_like
            Spanwise stations η [-].

        Returns
        -------
        dict
            ``h`` [m], ``theta`` [rad], ``f2`` and ``g2`` [rad] per unit of q, each with the
            leading axes of ``q`` and a last axis along ``eta``.
        """
        return _fields(self.state_matrix(eta), q)

    def fields_on_span(self, q, stations):
        """:meth:`fields_at` on ``stations`` equally spaced stations from root to tip, the state matrix there
        cached by layout (the mode names of every point of a sweep are read on one grid)."""
        return _fields(_state_at(tuple(self.bases.items()), self.wing.semispan, self.wing.section.transverse_shear,
                                 tuple(np.linspace(0.0, 1.0, stations))), q)

    def _check_conditioning(self):
        kind, n = self.discretization.basis, self.discretization.terms
        fix = "use solution.basis = 'legendre'" if kind == "monomial" else "use fewer terms"
        if self.basis_condition > WARN_CONDITION:
            warnings.warn(f"the {kind} basis at {n} terms has Gram condition number {self.basis_condition:.1e}: "
                          f"results may be inaccurate; {fix}", RuntimeWarning, stacklevel=3)
        if self.basis_condition > REFUSE_CONDITION:
            raise ValueError(f"solution.terms: the {kind} basis is numerically singular at {n} terms "
                             f"(Gram condition number {self.basis_condition:.1e} > {REFUSE_CONDITION:.0e}); {fix}")

    def reduced_matrices(self):
        """The matrices :math:`T^T K T` and :math:`T^T M T` on the condensed coordinates of :meth:`reduction`,
        computed once a model (read-only)."""
        if not hasattr(self, "_reduced"):
            T = self.reduction()
            self._reduced = T.T @ self.K @ T, T.T @ self.M @ T
            for a in self._reduced:
                a.flags.writeable = False
        return self._reduced

    def vacuum_modes(self):
        """In-vacuo eigenpairs of Tᵀ K T a = ω² Tᵀ M T a (T: :meth:`reduction`), guarded against round-off.

        Solved as Tᵀ M T a = μ Tᵀ K T a (μ = 1/ω²), which stays well posed when a store's
        inertia makes the mass matrix nearly singular; modes with μ at round-off level
        (numerically infinite frequency) are dropped.

        Returns
        -------
        omega2 : numpy.ndarray
            ω² [rad²/s²], ascending.
        a : numpy.ndarray
            The shapes on the reduced coordinates, one column per mode.

        Raises
        ------
        ValueError
            Naming the fix, when K itself is numerically singular (monomials at high order).
        """
        fix = ("use solution.basis = 'legendre' or fewer terms" if self.discretization.basis == "monomial"
               else "use fewer terms")
        message = (f"solution.terms: the Galerkin matrices are numerically singular at "
                   f"{self.discretization.terms} terms; {fix}")
        try:
            K, M = self.reduced_matrices()
            mu, a = scipy.linalg.eigh(M, K)
        except np.linalg.LinAlgError:
            raise ValueError(message) from None
        keep = mu > 1e-13 * mu.max()
        if mu.max() <= 0 or keep.sum() < min(3, mu.size):
            raise ValueError(message)
        order = np.argsort(-mu[keep])
        return 1.0 / mu[keep][order], a[:, keep][:, order]

    def reduction(self):
        """The exact condensation :math:`q = T a` of the massless coordinates (f2 and g2 carry no inertia,
        except through a store on a swept wing), computed once a model (read-only)."""
        if not hasattr(self, "_T"):
            self._T = self._reduction()
            self._T.flags.writeable = False
        return self._T

    def _reduction(self):
        """Exact condensation of the massless coordinates.

        f2 and g2 carry no inertia (Eq. 3 with in-plane inertia discarded), except
        through a store on a swept wing. Writing q = Y a + Z b with Z the massless
        directions, b = -(Z^T K Z)^-1 Z^T K Y a exactly, so q = T a and the reduced
        matrices T^T K T, T^T M T have a positive definite mass matrix. Aerodynamic
        loads act on h and theta only, so they never touch Z. The columns of T are
        scaled to unit diagonal of T^T K T (Jacobi scaling): eigenvalues do not change,
        and elements of very different lengths keep the matrices well conditioned.
        """
        blocks = tuple((self.block(f).start, self.block(f).stop) for f in ("h", "theta"))
        Nf = []
        if self.wing.section.transverse_shear:
            # a store on a swept wing gives f2 the pitch inertia m (E_p^2 + K_p^2) sin^2(Lambda);
            # below 1e-10 of the wing's own pitch inertia it only adds a mode of near-infinite
            # frequency that ruins the conditioning, so it is condensed with the massless ones
            wing_pitch = self.wing.section.mass(self.wing.chord)[IDX["theta"], IDX["theta"]] * self.wing.semispan
            for store in self.wing.stores:
                s = np.sin(self.wing.sweep_rad)
                inertia = store.mass * ((store.cg_offset * self.wing.chord) ** 2 + store.radius_of_gyration**2)
                if inertia * s**2 > 1e-10 * wing_pitch:
                    Nf.append(self.station_state(store.position)[IDX["f2"]])
        if Nf:
            massive = [np.eye(self.ndof)[:, start:stop] for start, stop in blocks]
            Y, Z = _split(np.hstack(massive + [np.linalg.qr(np.array(Nf).T)[0]]))
        else:  # the coordinate blocks alone: the same for every wing of this layout
            Y, Z = _coordinate_split(self.ndof, blocks)
        if Z.shape[1]:
            KZ = self.K @ Z
            Y = Y - Z @ np.linalg.solve(Z.T @ KZ, KZ.T @ Y)
        return Y / np.sqrt(np.einsum("ij,ik,kj->j", Y, self.K, Y))
