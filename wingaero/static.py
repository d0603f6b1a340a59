"""Static aeroelasticity with steady strip theory, Eqs. (12)-(14): response and divergence."""
import numpy as np
import scipy.linalg
import xarray as xr

from .aerodynamics import section_geometry
from .lattice import steady_matrix
from .section import IDX
from .wing import STANDARD_GRAVITY


def static_aero_matrix(model, flow):
    """A_s with generalized aerodynamic force q_n A_s q (Eqs. 12-13, theta_0 = 0).

    L = q_n c a0 (theta - h' tan Lambda), M = e L, e = x_EA - x_AC;
    virtual work int (L delta h + M delta theta) dx2. With ``flow.aerodynamics = "doublet-lattice"``, the
    steady lattice's instead (:func:`wingaero.lattice.steady_matrix`).
    """
    if flow.aerodynamics == "doublet-lattice":
        return steady_matrix(model, flow)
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
        Ns = model.station_state(store.position)
        f += Ns.T @ store.weight(wing.sweep, wing.chord, gravity)
    return f


def divergence_mode(model, flow):
    """Divergence: the smallest positive normal dynamic pressure at which K − q_n A_s is singular.

    Solved as the generalized eigenproblem A_s q = μ K q (K positive definite), q_n = 1 / μ
    for the largest real positive μ. Whether a root is a result or an artefact of the
    discretization is decided by refining (:mod:`wingaero.convergence`): a root that moves
    is none.

    Parameters
    ----------
    model : GalerkinModel
        The wing's matrices.
    flow : Flow
        The aerodynamic model (its density does not enter: the result is a pressure).

    Returns
    -------
    q_n : float or None
        Normal dynamic pressure ½ ρ (V cos Λ)² at divergence [Pa]; None when no real positive
        root exists (no divergence, typical of swept-back wings).
    shape : numpy.ndarray or None
        The divergence mode as a coefficient vector; None with ``q_n``.

    References
    ----------
    Gern and Librescu (2000), Eqs. (12)–(14); Diederich and Budiansky (1948) for the
    divergence of swept wings.
    """
    return _divergence(model, flow, shape=True)


def divergence_pressure(model, flow):
    """The normal dynamic pressure at divergence (the eigenvalues of :func:`divergence_mode` alone).

    Parameters
    ----------
    model : GalerkinModel
        The wing's matrices.
    flow : Flow
        The aerodynamic model.

    Returns
    -------
    float or None
        q_n [Pa] of :func:`divergence_mode`, None when the wing does not diverge.
    """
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
    """Strain energy per unit span of each strain component at the quadrature points.

    The diagonal share ½ εᵢ (C ε)ᵢ of each strain εᵢ; the rows sum to the energy density.

    Parameters
    ----------
    model : GalerkinModel
        The wing's matrices (its quadrature points ``model.eta``).
    q : numpy.ndarray
        A real coefficient vector.

    Returns
    -------
    numpy.ndarray
        Shape (len(model.eta), number of strains) [J/m], in the order of the section's
        strains (:meth:`~wingaero.section.LaminateSection.strains`).
    """
    E, C = model.wing.section.strains(model.wing.chord)
    eps = np.einsum("ij,pja,a->pi", E, model.N, q)
    return 0.5 * eps * (eps @ C.T)


def divergence_speed(q_n, density, sweep_rad):
    """The free-stream speed of a normal dynamic pressure, q_n = ½ ρ V² cos²Λ.

    Parameters
    ----------
    q_n : float or None
        Normal dynamic pressure [Pa].
    density : float
        Air density ρ [kg/m³].
    sweep_rad : float
        Sweep Λ [rad].

    Returns
    -------
    float or None
        V [m/s]; None when ``q_n`` is None or the density is zero.
    """
    if q_n is None or density == 0:
        return None
    return float(np.sqrt(2 * q_n / density) / np.cos(sweep_rad))


def static_response(model, flow, speed, angle_of_attack=0.0, gravity=STANDARD_GRAVITY, eta=None):
    """Static deformation under a rigid angle of attack and the weights.

    Solves (K − q_n A_s) q = q_n r θ₀ + f_weight (the paper's Eq. 14).

    Parameters
    ----------
    model : GalerkinModel
        The wing's matrices.
    flow : Flow
        Free stream and aerodynamic model.
    speed : float
        Free-stream speed V [m/s].
    angle_of_attack : float
        Rigid angle of attack θ₀ [rad].
    gravity : float
        Gravitational acceleration along −x3 [m/s²].
    eta : array_like, optional
        Spanwise stations η [-]; 41 equally spaced by default.

    Returns
    -------
    xarray.Dataset
        ``h`` [m], ``theta`` [rad], ``f2`` [rad], ``g2`` [rad/m] and ``lift`` [N/m] along
        ``eta``; attributes ``speed``, ``dynamic_pressure_normal`` and ``angle_of_attack``.

    Raises
    ------
    ValueError
        When ``speed`` is at or beyond the divergence speed.

    References
    ----------
    Gern and Librescu (2000), Eqs. (12)–(14).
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
