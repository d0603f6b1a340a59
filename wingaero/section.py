"""Cross-section models: stiffness and inertia per unit span.

Every section speaks the same language to the Galerkin assembly (book, "Derivation"):
the local state vector ``u`` of :data:`STATE` (displacements and their x2-derivatives
at the elastic axis), a strain operator ``E`` (strains = E u), a stiffness matrix
``C`` (strain energy per span = 1/2 strains^T C strains), and the mass matrix of
``u`` per unit span.
"""
from dataclasses import dataclass
import functools

import numpy as np

from .materials import Ply, laminate_stiffness
from .checks import require_choice, require_positive, require_range

#: Local state: h, theta, f2, g2 and their derivatives d/dx2 (suffix 1, 2).
STATE = ("h", "h1", "h2", "theta", "theta1", "theta2", "f2", "f21", "g2", "g21")
IDX = {name: i for i, name in enumerate(STATE)}


def _rows(*names_and_coefs):
    """Build operator rows from sparse {state name: coefficient} dicts."""
    E = np.zeros((len(names_and_coefs), len(STATE)))
    for r, terms in enumerate(names_and_coefs):
        for name, coef in terms.items():
            E[r, IDX[name]] = coef
    return E


def _mass(m, static_moment, pitch_inertia):
    """Mass per span of the state vector: T = 1/2 (m hdot^2 - 2 S hdot thetadot + I thetadot^2).

    U3 = h - (x1 - x0) theta, so a centre of gravity aft of the elastic axis (S > 0)
    moves down under nose-up pitch.
    """
    M = np.zeros((len(STATE), len(STATE)))
    h, t = IDX["h"], IDX["theta"]
    M[h, h] = m
    M[h, t] = M[t, h] = -static_moment
    M[t, t] = pitch_inertia
    return M


@dataclass(frozen=True)
class BeamSection:
    """A Kirchhoff beam given by its stiffnesses (Goland's wing is one).

    Strain energy per span 1/2 (EI h''^2 + 2 K h'' theta' + GJ theta'^2 + EGamma theta''^2), h up.

    Parameters
    ----------
    bending_stiffness : float  EI [N m^2]
    torsional_stiffness : float  GJ [N m^2]
    mass_per_length : float  m [kg/m]
    elastic_axis, center_of_gravity : float  chord fractions from the leading edge [-]
    pitch_inertia : float  I_theta about the elastic axis per unit span [kg m]
    coupling_stiffness : float  K [N m^2]; |K| < sqrt(EI GJ)
    warping_stiffness : float  EGamma [N m^4]; used with restrained warping
    """

    bending_stiffness: float
    torsional_stiffness: float
    mass_per_length: float
    elastic_axis: float
    center_of_gravity: float
    pitch_inertia: float
    coupling_stiffness: float = 0.0
    warping_stiffness: float = 0.0
    transverse_shear = False

    def __post_init__(self):
        require_positive("section.bending_stiffness", self.bending_stiffness)
        require_positive("section.torsional_stiffness", self.torsional_stiffness)
        require_positive("section.mass_per_length", self.mass_per_length, hi=1e7)
        require_range("section.elastic_axis", self.elastic_axis, 0.0, 1.0)
        require_range("section.center_of_gravity", self.center_of_gravity, 0.0, 1.0)
        require_positive("section.warping_stiffness", self.warping_stiffness, allow_zero=True, hi=1e18)
        limit = float(np.sqrt(self.bending_stiffness * self.torsional_stiffness))
        require_range("section.coupling_stiffness", self.coupling_stiffness, -limit, limit, open_=True)
        require_positive("section.pitch_inertia", self.pitch_inertia, hi=1e8)

    def strains(self, chord):
        E = _rows({"h2": 1.0}, {"theta1": 1.0}, {"theta2": 1.0})
        C = np.array([[self.bending_stiffness, self.coupling_stiffness, 0.0],
                      [self.coupling_stiffness, self.torsional_stiffness, 0.0],
                      [0.0, 0.0, self.warping_stiffness]])
        return E, C

    def mass(self, chord):
        offset = (self.center_of_gravity - self.elastic_axis) * chord
        return _mass(self.mass_per_length, self.mass_per_length * offset, self.pitch_inertia)


@dataclass(frozen=True)
class LaminateSection:
    """A laminated plate of the full chord, rigid in its own plane (Eq. 3).

    The elastic axis and the centre of gravity of a uniform plate lie at mid-chord.

    Parameters
    ----------
    plies : tuple of Ply, bottom to top
    transverse_shear : bool  False gives the exact Kirchhoff limit f2 = -h', g2 = theta'
    chordwise : "rigid" | "free"  eps11 = 0 (the kinematics of Eq. 3, default) or
        N11 = M11 = 0 (a chord free to strain and bend in its own direction)
    shear_correction : float  factor on the transverse shear stiffness [-]
    """

    plies: tuple
    transverse_shear: bool = True
    chordwise: str = "rigid"
    shear_correction: float = 1.0
    elastic_axis = 0.5
    center_of_gravity = 0.5

    def __post_init__(self):
        if not all(isinstance(p, Ply) for p in self.plies):
            raise ValueError("section.plies: every entry must be a Ply")
        require_choice("section.chordwise", self.chordwise, ("rigid", "free"))
        require_positive("section.shear_correction", self.shear_correction, hi=1.0)
        laminate_stiffness(self.plies)

    @functools.lru_cache(maxsize=256)
    def plate_stiffness(self):
        """Condensed plate stiffness [[D22, D26], [D26, D66]] (read-only) and A44 per unit chord, computed once a
        section.

        From the 6x6 ABD matrix (eps11, eps22, gamma12, kappa11, kappa22, kappa12):
        the in-plane shear gamma12^0 is zero by Eq. (3); the axial strain eps22 is
        condensed out with N22 = 0 (u2 eliminated exactly, any stacking); with
        ``chordwise="free"`` eps11 and kappa11 are condensed too (N11 = M11 = 0).
        """
        lam = laminate_stiffness(self.plies)
        ABD = np.block([[lam["A"], lam["B"]], [lam["B"], lam["D"]]])
        keep = [4, 5]
        condense = [1] if self.chordwise == "rigid" else [0, 1, 3]
        Kkk = ABD[np.ix_(keep, keep)]
        Kkc = ABD[np.ix_(keep, condense)]
        Kcc = ABD[np.ix_(condense, condense)]
        D = Kkk - Kkc @ np.linalg.solve(Kcc, Kkc.T)
        D.flags.writeable = False
        return D, self.shear_correction * lam["A44"], lam

    def strains(self, chord):
        """Strains (kappa0, kappa1, psi, gamma0, gamma1) of the plate-beam.

        eps22 = u2' + x3 (f2' + x1 g2'), gamma12 = x3 (theta' + g2),
        gamma23 = (f2 + h') + x1 (g2 - theta'), with x1 from mid-chord (= elastic axis).
        """
        D, A44, _ = self.plate_stiffness()
        c = chord
        E = _rows({"f21": 1.0}, {"g21": 1.0}, {"theta1": 1.0, "g2": 1.0},
                  {"f2": 1.0, "h1": 1.0}, {"g2": 1.0, "theta1": -1.0})
        C = np.zeros((5, 5))
        C[np.ix_([0, 2], [0, 2])] = c * D
        C[1, 1] = c**3 / 12 * D[0, 0]
        C[3, 3] = c * A44
        C[4, 4] = c**3 / 12 * A44
        return E, C

    def mass(self, chord):
        lam = laminate_stiffness(self.plies)
        m = lam["rho0"] * chord
        return _mass(m, 0.0, lam["rho0"] * chord**3 / 12 + lam["rho2"] * chord)

    def beam_equivalent(self, chord):
        """Kirchhoff-limit beam stiffnesses (book, Eq. beam-equivalent).

        With f2 = -h', g2 = theta': EI = c D22, K = -2 c D26, GJ = 4 c D66,
        EGamma = c^3 D22 / 12.
        """
        D, _, _ = self.plate_stiffness()
        return {"bending_stiffness": chord * D[0, 0],
                "coupling_stiffness": -2 * chord * D[0, 1],
                "torsional_stiffness": 4 * chord * D[1, 1],
                "warping_stiffness": chord**3 / 12 * D[0, 0]}
