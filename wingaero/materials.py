"""Orthotropic plies and laminates: transformed stiffness and through-thickness integrals.

Axes: x1 chordwise (positive aft), x2 spanwise (positive outboard), x3 up. A ply
of angle ``phi`` has its fibre (material 1) direction rotated counter-clockwise
(seen from above, +x3) from the x1 axis by ``phi``: ``phi = 0`` means fibres
running chordwise, ``phi = 90 deg`` fibres running along the span (book,
chapter "Derivation", section "Laminate").
"""
from dataclasses import dataclass
import functools

import numpy as np

from .checks import require_positive, require_range

psi = 6894.757293168361  # Pa per lbf/in^2
slug_per_in4 = 4.4482216152605 / 0.0254**4  # kg/m^3 per lbf s^2/in^4


@dataclass(frozen=True)
class Material:
    """Orthotropic ply material, in its own axes (1 fibre, 2 transverse, 3 normal).

    Parameters
    ----------
    E1, E2 : float  Young's moduli along and across the fibres [Pa]
    G12 : float  in-plane shear modulus [Pa]
    G13, G23 : float  transverse shear moduli [Pa]
    nu12 : float  major Poisson ratio [-]
    density : float  [kg/m^3]
    """

    E1: float
    E2: float
    G12: float
    G13: float
    G23: float
    nu12: float
    density: float

    def __post_init__(self):
        for name in ("E1", "E2", "G12", "G13", "G23"):
            require_positive(f"material.{name}", getattr(self, name), hi=1e16)
        require_positive("material.density", self.density, hi=1e5)
        limit = float(np.sqrt(self.E1 / self.E2))
        require_range("material.nu12", self.nu12, -limit, limit, open_=True)

    def reduced_stiffness(self):
        """Plane-stress (sigma_33 = 0) stiffness in material axes, Voigt order (1, 2, 6) [Pa]."""
        nu21 = self.nu12 * self.E2 / self.E1
        d = 1.0 - self.nu12 * nu21
        return np.array([
            [self.E1 / d, self.nu12 * self.E2 / d, 0.0],
            [self.nu12 * self.E2 / d, self.E2 / d, 0.0],
            [0.0, 0.0, self.G12],
        ])


# Table 1 of Gern & Librescu (2000). The paper gives no G23; we take G23 = G13
# (transverse isotropy of the shear response, as in Librescu's plate theories).
# The printed density "14.3e6 lb s^2/in^4" is a misprint for 14.3e-5 (1528 kg/m^3).
GRAPHITE_EPOXY = Material(
    E1=30e6 * psi, E2=0.75e6 * psi, G12=0.45e6 * psi, G13=0.37e6 * psi,
    G23=0.37e6 * psi, nu12=0.25, density=14.3e-5 * slug_per_in4,
)


def _rotation(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def transformed_stiffness(material, phi):
    """In-plane stiffness Qbar of a ply at angle ``phi`` [rad] in wing axes, Voigt (1, 2, 6) [Pa].

    The plane-stress tensor Q_ijkl is rotated as a fourth-order tensor,
    Qbar_ijkl = R_ip R_jq R_kr R_ls Q_pqrs, which is the textbook Qbar (Jones,
    Mechanics of Composite Materials, Eq. 2.85) without sign-convention traps.
    """
    voigt = {(0, 0): 0, (1, 1): 1, (0, 1): 2, (1, 0): 2}
    Q = material.reduced_stiffness()
    tensor = np.zeros((2, 2, 2, 2))
    for (i, j), a in voigt.items():
        for (k, l), b in voigt.items():
            tensor[i, j, k, l] = Q[a, b]
    R = _rotation(phi)
    rotated = np.einsum("ip,jq,kr,ls,pqrs->ijkl", R, R, R, R, tensor)
    Qbar = np.empty((3, 3))
    for (i, j), a in voigt.items():
        for (k, l), b in voigt.items():
            Qbar[a, b] = rotated[i, j, k, l]
    return Qbar


def transverse_shear_stiffness(material, phi):
    """Transverse shear modulus Qbar_44 of the x2-x3 plane for a ply at ``phi`` [Pa].

    The x2 direction makes angle 90 deg - phi with the fibres, so
    Qbar_44 = G13 sin^2(phi) + G23 cos^2(phi).
    """
    return material.G13 * np.sin(phi) ** 2 + material.G23 * np.cos(phi) ** 2


@dataclass(frozen=True)
class Ply:
    """One layer: material, angle [deg] and thickness [m]."""

    material: Material
    angle: float
    thickness: float

    def __post_init__(self):
        require_range("ply.angle", self.angle, -360.0, 360.0)
        require_positive("ply.thickness", self.thickness, hi=10.0, lo=1e-7)


def laminate_stiffness(plies):
    """Through-thickness integrals of a stack listed bottom to top, about its mid-thickness.

    Returns a dict with A, B, D (3x3, Voigt 1, 2, 6) [N/m, N, N m], the transverse
    shear stiffness A44 [N/m], the mass per unit area rho0 [kg/m^2] and the
    rotary term rho2 = int rho x3^2 dx3 [kg]; the arrays are read-only (computed once a stack).
    """
    return dict(_laminate(tuple(plies)))


@functools.lru_cache(maxsize=256)
def _laminate(plies):
    """:func:`laminate_stiffness` of a tuple of plies, cached: a section asks for it for its stiffness and its mass
    at every discretization."""
    if len(plies) == 0:
        raise ValueError("section.plies: at least one ply is required")
    t = np.array([p.thickness for p in plies])
    z = np.concatenate([[0.0], np.cumsum(t)]) - t.sum() / 2
    A = np.zeros((3, 3))
    B = np.zeros((3, 3))
    D = np.zeros((3, 3))
    A44 = rho0 = rho2 = 0.0
    for ply, z0, z1 in zip(plies, z[:-1], z[1:]):
        phi = np.radians(ply.angle)
        Q = transformed_stiffness(ply.material, phi)
        A += Q * (z1 - z0)
        B += Q * (z1**2 - z0**2) / 2
        D += Q * (z1**3 - z0**3) / 3
        A44 += transverse_shear_stiffness(ply.material, phi) * (z1 - z0)
        rho0 += ply.material.density * (z1 - z0)
        rho2 += ply.material.density * (z1**3 - z0**3) / 3
    for a in (A, B, D):
        a.flags.writeable = False
    return {"A": A, "B": B, "D": D, "A44": A44, "rho0": rho0, "rho2": rho2,
            "thickness": t.sum()}
