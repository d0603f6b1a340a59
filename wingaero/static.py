"""Static aeroelasticity with steady strip theory, Eqs. (12)-(14): response and divergence."""
import numpy as np
import scipy.linalg
import xarray as xr

from .aerodynamics import section_geometry
from .section import IDX
from .wing import STANDARD_GRAVITY


def static_aero_matrix(model, flow):
    """A_s with generalized aerodynamic force q_n A_s q (Eqs. 12-13, theta_0 = 0).

    L = q_n c a0 (theta - h' tan Lambda), M = e L, e = x_EA - x_AC;
    virtual work int (L delta h + M delta theta) dx2.
    """
    wing = model.wing
    c, t = wing.chord, np.tan(wing.sweep_rad)
    e = section_geometry(wing, flow)[1] * wing.semichord
    a0 = flow.slope(wing)
    A = np.zeros((model.ndof, model.ndof))
    for row, arm in (("h", 1.0), ("theta", e)):
        A += c * arm * (model.pair(row, "theta", a0) - t * model.pair(row, "h1", a0))
    return A


def rigid_incidence_load(model, flow):
    """Generalized force per unit q_n of a rigid angle of attack theta_0 = 1 rad."""
    wing = model.wing
    e = section_geometry(wing, flow)[1] * wing.semichord
    a0 = flow.slope(wing)(model.eta)
    w = model.weights * wing.semispan * wing.chord * a0
    return w @ (model.N[:, IDX["h"]] + e * model.N[:, IDX["theta"]])


def weight_load(model, gravity=STANDARD_GRAVITY):
    """Generalized force of the wing's and the stores' weights (gravity along -x3)."""
    wing = model.wing
    mass = wing.section.mass(wing.chord)
    # U3 of the section CG is h - (x_cg - x_ea) theta: the weight per span acts there
    w = model.weights * wing.semispan
    f = -gravity * w @ (mass[IDX["h"], IDX["h"]] * model.N[:, IDX["h"]]
                        + mass[IDX["h"], IDX["theta"]] * model.N[:, IDX["theta"]])
    for store in wing.stores:
        Ns = model.state_matrix([store.position])[0]
        f += Ns.T @ store.weight(wing.sweep_rad, wing.chord, gravity)
    return f


def divergence_mode(model, flow):
    """Smallest positive normal dynamic pressure q_n at which K - q_n A_s is singular [Pa], and its shape.

    Solved as the generalized eigenproblem A_s q = mu K q (K positive definite),
    q_n = 1 / mu for the largest real positive mu. Returns (None, None) when no real
    positive root exists (no divergence, typical of swept-back wings). Whether a root
    is a result or an artefact of the discretization is decided by refining
    (:mod:`wingaero.convergence`): a root that moves is none.
    """
    return _divergence(model, flow, shape=True)


def divergence_pressure(model, flow):
    """q_n at divergence [Pa], or None (:func:`divergence_mode`, the eigenvalues alone: the same to the last bit,
    for less than half the work of the shapes)."""
    return _divergence(model, flow, shape=False)[0]


def _divergence(model, flow, shape):
    # on every coordinate, the massless ones too: the condensed problem has the same roots but other round-off,
    # and where several store configurations share a divergence speed (stores do not change it) round-off
    # decides which one a design map calls critical
    out = scipy.linalg.eig(static_aero_matrix(model, flow), model.K, right=shape)
    mu, vec = out if shape else (out, None)
    ok = np.isfinite(mu)
    mu = mu[ok]
    scale = np.max(np.abs(mu)) if mu.size else 0.0
    real = np.flatnonzero((np.abs(mu.imag) <= 1e-9 * scale) & (mu.real > 1e-12 * scale))
    if real.size == 0:
        return None, None
    i = real[np.argmax(mu.real[real])]
    return float(1.0 / mu[i].real), (vec[:, ok][:, i].real if shape else None)


def strain_energy_density(model, q):
    """Strain energy per unit span of each strain component at the quadrature points, (len(eta), strains) [N].

    The diagonal share 1/2 eps_i (C eps)_i of each strain eps_i; the rows sum to the energy density.
    """
    E, C = model.wing.section.strains(model.wing.chord)
    eps = np.einsum("ij,pja,a->pi", E, model.N, q)
    return 0.5 * eps * (eps @ C.T)


def divergence_speed(q_n, density, sweep_rad):
    """Free-stream speed for a normal dynamic pressure: q_n = rho V^2 cos^2(Lambda) / 2 [m/s]."""
    if q_n is None or density == 0:
        return None
    return float(np.sqrt(2 * q_n / density) / np.cos(sweep_rad))


def static_response(model, flow, speed, angle_of_attack=0.0, gravity=STANDARD_GRAVITY, eta=None):
    """Deformation under a rigid angle of attack [rad] and the weights, at free-stream ``speed``.

    Solves (K - q_n A_s) q = q_n r theta_0 + f_weight (Eq. 14). Returns a Dataset of
    h, theta, f2, g2 along eta, or raises ValueError at or beyond divergence.
    """
    wing = model.wing
    q_n = 0.5 * flow.density * (speed * np.cos(wing.sweep_rad)) ** 2
    qD = divergence_pressure(model, flow)
    if qD is not None and q_n >= qD:
        raise ValueError(f"speed: {speed:g} m/s is at or beyond divergence "
                         f"({divergence_speed(qD, flow.density, wing.sweep_rad):.4g} m/s)")
    lhs = model.K - q_n * static_aero_matrix(model, flow)
    rhs = q_n * angle_of_attack * rigid_incidence_load(model, flow) + weight_load(model, gravity)
    q = np.linalg.solve(lhs, rhs)
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta)
    fields = model.fields_at(q, eta)
    units = {"h": "m", "theta": "rad", "f2": "rad", "g2": "rad m-1"}
    names = {"h": "vertical displacement of the elastic axis (up)", "theta": "elastic twist (nose up)",
             "f2": "normal rotation about the chordwise axis", "g2": "chordwise gradient of the normal rotation"}
    ds = xr.Dataset({k: ("eta", v, {"units": units[k], "long_name": names[k]}) for k, v in fields.items()},
                    coords={"eta": ("eta", eta, {"units": "1", "long_name": "spanwise station x2/l"})})
    ds["lift"] = ("eta", q_n * wing.chord * flow.slope(wing)(eta)
                  * (angle_of_attack + fields["theta"] - np.tan(wing.sweep_rad) * _slope(model, q, eta)),
                  {"units": "N m-1", "long_name": "section lift per unit span (Eq. 12a)"})
    ds.attrs.update(speed=float(speed), dynamic_pressure_normal=float(q_n),
                    angle_of_attack=float(angle_of_attack))
    return ds


def _slope(model, q, eta):
    return model.state_matrix(eta)[:, IDX["h1"]] @ q
