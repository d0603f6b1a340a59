"""The cached and affine assembly equals the straightforward one to round-off.

The package builds a model from cached parameter-free parts (the quadrature and the state
matrix N of each layout, the laminate integrals, the condensation T once a model) and writes
the strip-theory load matrices as five fixed matrices weighted by 1, 1/k, 1/k^2, C/k, C/k^2.
The reference functions here assemble everything from scratch the plain way, as the
package did before, so that any difference is a defect of the fast path: K, M, the
condensation, A(k) must agree to 1e-12 relative to their largest entry, K^-1 (M + A(k)) to 1e-12
of |K^-1| |M + A(k)|, the divergence eigenvalue 1/q_n to 1e-12 of the largest and a flutter point (speed, frequency, p-k
speed, branch) to 1e-10.
"""
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from numpy.polynomial import legendre as leg

from wingaero.aerodynamics import MOTIONS, Flow, section_geometry, theodorsen
from wingaero.cases import assign, load_case, parse_case, read_case_data
from wingaero.flutter import FlutterSystem
from wingaero.galerkin import DERIVATIVES, Discretization
from wingaero.materials import _laminate
from wingaero.paper import load_paper_case
from wingaero.section import IDX, STATE
from wingaero.static import divergence_pressure, static_aero_matrix
from wingaero.studies import goland_wing

TOL = 1e-12
K_VALUES = (0.005, 0.07, 0.4, 1.3, 6.0)


def reference_state_matrix(model, eta):
    """N(eta) from the bases' polynomials, no cache."""
    l = model.wing.semispan
    N = np.zeros((eta.size, len(STATE), model.ndof))
    for field, basis in model.bases.items():
        for order, row in enumerate(DERIVATIVES[field]):
            N[:, IDX[row], model.block(field)] = basis.values(eta, order) / l**order
    if not model.wing.section.transverse_shear:
        N[:, IDX["f2"]], N[:, IDX["f21"]] = -N[:, IDX["h1"]], -N[:, IDX["h2"]]
        N[:, IDX["g2"]], N[:, IDX["g21"]] = N[:, IDX["theta1"]], N[:, IDX["theta2"]]
    return N


def reference_assembly(model):
    """(eta, weights, N, K, M): Gauss quadrature, N and the integrals of the section's matrices, from scratch."""
    wing = model.wing
    x, w = leg.leggauss(max(b.degree for b in model.bases.values()) + 3)
    breaks = model.breaks
    h = np.diff(breaks)
    eta = (breaks[:-1, None] + h[:, None] * (x + 1) / 2).ravel()
    weights = (h[:, None] * w / 2).ravel() * wing.semispan
    N = reference_state_matrix(model, eta)
    _laminate.cache_clear()
    E, C = wing.section.strains(wing.chord)
    K = np.einsum("p,pia,ij,pjb->ab", weights, N, E.T @ C @ E, N, optimize=True)
    M = np.einsum("p,pia,ij,pjb->ab", weights, N, wing.section.mass(wing.chord), N, optimize=True)
    for store in wing.stores:
        Ns = reference_state_matrix(model, np.array([store.position]))[0]
        M += Ns.T @ store.mass_matrix(wing.sweep, wing.chord) @ Ns
    return eta, weights, N, (K + K.T) / 2, (M + M.T) / 2


def reference_reduction(K, model):
    """The condensation of the massless coordinates (:meth:`GalerkinModel.reduction`), computed afresh."""
    wing = model.wing
    massive = [np.eye(model.ndof)[:, model.block(f)] for f in ("h", "theta")]
    if wing.section.transverse_shear:  # a swept store's pitch inertia on f2, as the package decides it
        pitch = wing.section.mass(wing.chord)[IDX["theta"], IDX["theta"]] * wing.semispan
        Nf = [reference_state_matrix(model, np.array([s.position]))[0, IDX["f2"]] for s in wing.stores
              if s.mass * ((s.cg_offset * wing.chord) ** 2 + s.radius_of_gyration**2) * np.sin(wing.sweep_rad) ** 2
              > 1e-10 * pitch]
        if Nf:
            massive.append(np.linalg.qr(np.array(Nf).T)[0])
    Y = np.linalg.qr(np.hstack(massive))[0]
    Z = np.linalg.svd(Y.T)[2][Y.shape[1]:].T
    if Z.shape[1]:
        Y = Y - Z @ np.linalg.solve(Z.T @ K @ Z, (K @ Z).T @ Y)
    return Y / np.sqrt(np.einsum("ij,ik,kj->j", Y, K, Y))


def reference_strip_coefficients(k, a, e, d, sweep, C, apparent_mass):
    """Theodorsen's and Barmby-Cunningham-Garrick's coefficients written out entry by entry."""
    t = np.tan(sweep)
    nc = np.array([[1.0, -1j * t / k, a + 1j / k, -1j * a * t / k],
                   [a, -1j * a * t / k, 1 / 8 + a**2 - 1j * (0.5 - a) / k,
                    -1j * (1 / 8 + a**2) * t / k - 0.5 * t / k**2]])
    if apparent_mass == "substitution":
        nc[0, 3] += t / k**2
        nc[1, 3] += a * t / k**2
    lift = np.array([-2j * C / k, -2 * C * t / k**2, 2 * C / k**2 + 2j * d * C / k, 2 * d * C * t / k**2])
    return nc, np.array([lift, e * lift])


def reference_load_matrix(model, flow, T, k, eta, weights, N):
    """A(k) on q = T a: every (load, motion) shape matrix integrated at full size, then reduced."""
    wing = model.wing
    a, e, d = section_geometry(wing, flow)
    nc, circ = reference_strip_coefficients(k, a, e, d, wing.sweep_rad, theodorsen(k, flow.theodorsen),
                                            flow.swept_apparent_mass)
    slope = flow.slope(wing)(eta) / (2 * np.pi)
    b, powers = wing.semichord, np.array([[2, 3, 3, 4], [3, 4, 4, 5]])
    A = np.zeros((T.shape[1], T.shape[1]), dtype=complex)
    for i, row in enumerate(("h", "theta")):
        for j, col in enumerate(MOTIONS):
            scale = np.pi * flow.density * b ** powers[i, j]
            shape = (N[:, IDX[row]].T * weights) @ N[:, IDX[col]]
            shape_a0 = (N[:, IDX[row]].T * (weights * slope)) @ N[:, IDX[col]]
            A += scale * (nc[i, j] * T.T @ shape @ T + circ[i, j] * T.T @ shape_a0 @ T)
    return A


def reference_divergence(model, flow, K):
    """q_n at divergence from the generalized eigenproblem on every (also the massless) coordinate."""
    mu = scipy.linalg.eig(static_aero_matrix(model, flow), K, right=False)
    mu = mu[np.isfinite(mu)]
    scale = np.max(np.abs(mu))
    real = mu[(np.abs(mu.imag) <= 1e-9 * scale) & (mu.real > 1e-12 * scale)]
    return (float(1 / real.real.max()) if real.size else None), scale


def relative(x, y):
    return float(np.max(np.abs(x - y)) / np.max(np.abs(y)))


def _plate_with_tip_store(angle):
    data = read_case_data("graphite-epoxy-plate")
    data["stores"] = [{"position": 1.0, "mass_ratio": 0.1, "cg_offset": -0.4, "radius_of_gyration": 0.25}]
    case = parse_case(assign(data, "section.plies.0.angle", angle))
    return case.wing, case.flow, case.max_speed


def _wings():
    paper = load_paper_case()
    goland = goland_wing()
    hollowell = load_case("hollowell-plate")
    out = {"Goland": (goland, Flow(), 400.0),
           "Goland, semispan 1.3 times": (goland.with_(semispan=1.3 * goland.semispan), Flow(), 400.0),
           "Goland swept -20, substitution apparent mass": (
               goland.with_(sweep=-20.0), Flow(swept_apparent_mass="substitution"), 400.0),
           "Hollowell plate": (hollowell.wing, hollowell.flow, hollowell.max_speed),
           "plate + 10 % tip store, ply 30": _plate_with_tip_store(30.0),
           "plate + 10 % tip store, ply -60": _plate_with_tip_store(-60.0)}
    for conf in ("clean", "tip store", "wing and tip stores"):
        for shear in (True, False):
            for sweep in (0.0, 30.0):
                out[f"paper wing, {conf}, {'shear' if shear else 'Kirchhoff'}, sweep {sweep:g}"] = (
                    paper.wing(30.0, sweep, conf, shear=shear), paper.flow, paper.max_speed)
    flow = replace(paper.flow, lift_curve_slope=lambda eta: 2 * np.pi * (1 - 0.3 * eta**2))
    out["paper wing, wing and tip stores, swept, a0(eta)"] = (paper.wing(-15.0, 30.0, "wing and tip stores"), flow,
                                                              paper.max_speed)
    return out


WINGS = _wings()


@pytest.mark.parametrize("name", WINGS)
@pytest.mark.parametrize("terms", [8, 14])
def test_fast_assembly_equals_the_straightforward_one(name, terms):
    wing, flow, _ = WINGS[name]
    system = FlutterSystem(wing, flow, Discretization(terms))
    model = system.model
    eta, weights, N, K, M = reference_assembly(model)
    assert relative(model.K, K) <= TOL and relative(model.M, M) <= TOL
    assert relative(model.N, N) <= TOL and relative(model.weights * wing.semispan, weights) <= TOL
    # each later stage from the package's own matrices of the stage before, which were just checked: the
    # reduced K is ill-conditioned (up to 4e6 here), so round-off of K would be amplified into T and K^-1
    K, M = model.K, model.M
    T = reference_reduction(K, model)
    assert relative(system.T, T) <= TOL
    assert relative(system.K, T.T @ K @ T) <= TOL and relative(system.M, T.T @ M @ T) <= TOL
    A = np.array([reference_load_matrix(model, flow, T, k, eta, weights, N) for k in K_VALUES])
    assert relative(system.aero.matrix(np.array(K_VALUES)), A) <= TOL
    Kinv = np.linalg.inv(T.T @ K @ T)
    for k, Ak in zip(K_VALUES, A):
        assert relative(system.aero.matrix(k), Ak) <= TOL
        # K^-1 amplifies round-off of either summation order by up to cond(K) entrywise, so the
        # product is compared normwise: |difference| <= TOL |K^-1| |M + A(k)|
        B = T.T @ M @ T + Ak
        bound = TOL * np.linalg.norm(Kinv, 2) * np.linalg.norm(B, 2)
        assert np.max(np.abs(system.k_matrix(k) - Kinv @ B)) <= bound
    (q_ref, scale), q = reference_divergence(model, flow, K), divergence_pressure(model, flow)
    assert (q is None) == (q_ref is None)
    # the package solves the same full problem without eigenvectors: the eigenvalues are the same to the last bit
    # (36 of 36 models checked), but a round-off tolerance keeps the test about what matters, the root:
    # mu = 1/q_n relative to the largest |mu| of this nonsymmetric problem
    assert q is None or abs(1 / q - 1 / q_ref) <= TOL * scale


class ReferenceSystem(FlutterSystem):
    """A FlutterSystem whose load matrices are the reference ones, evaluated k by k."""

    def __init__(self, wing, flow, discretization):
        super().__init__(wing, flow, discretization)
        eta, weights, N, _, _ = reference_assembly(self.model)
        matrix = self.aero.matrix

        def reference(k):
            k = np.asarray(k, float)
            out = [reference_load_matrix(self.model, flow, self.T, kk, eta, weights, N) for kk in k.ravel()]
            return np.array(out).reshape(k.shape + 2 * (self.K.shape[0],)) if out else matrix(k)
        self.aero.matrix = reference

    def k_matrix(self, k):
        return self._Kinv @ (self.M + self.aero.matrix(np.asarray(k, float)))


@pytest.mark.parametrize("name", ["Goland", "paper wing, wing and tip stores, shear, sweep 30",
                                  "plate + 10 % tip store, ply 30", "Hollowell plate"])
def test_flutter_points_on_fast_and_reference_matrices_agree(name):
    wing, flow, vmax = WINGS[name]
    fast = FlutterSystem(wing, flow, Discretization(10)).flutter(vmax)
    slow = ReferenceSystem(wing, flow, Discretization(10)).flutter(vmax)
    assert fast.mode == slow.mode
    for x, y in ((fast.speed, slow.speed), (fast.angular_frequency, slow.angular_frequency),
                 (fast.pk_speed, slow.pk_speed)):
        assert x == pytest.approx(y, rel=1e-10)
