r"""Cross-section models: stiffness and inertia per unit span.

Every section speaks the same language to the Galerkin assembly (book, "Derivation"):
the local state vector ``u`` of :data:`STATE` (displacements and their x2-derivatives
at the elastic axis), a strain operator ``E`` (strains :math:`\varepsilon = E u`), a stiffness matrix
``C`` (strain energy per span :math:`\tfrac12\,\varepsilon^T C\,\varepsilon`, with :math:`\varepsilon` the strains), and the mass matrix of
``u`` per unit span.
"""
from dataclasses import dataclass
import functools

import numpy as np

from .materials import Ply, laminate_stiffness
from .checks import require_choice, require_positive, require_range

#: The local state, h, theta, f2, g2 and their derivatives d/dx2 (suffix 1, 2).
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
    r"""A Kirchhoff beam given by its stiffnesses (Goland's wing is one).

    Strain energy per unit span ½ (EI h″² + 2 K h″ θ′ + GJ θ′² + EΓ θ″²), h up.

    Parameters
    ----------
    bending_stiffness : float
        EI [N m²], in (0, 1e16].
    torsional_stiffness : float
        GJ [N m²], in (0, 1e16].
    mass_per_length : float
        m [kg/m].
    elastic_axis, center_of_gravity : float
        Chord fractions from the leading edge [-], in [0, 1].
    pitch_inertia : float
        I_θ about the elastic axis per unit span [kg m]; it must exceed m d², d the
        distance from the elastic axis to the centre of gravity (checked by :class:`~wingaero.wing.Wing`).
    coupling_stiffness : float
        Bending–twist coupling K [N m²], :math:`|K| < \sqrt{EI\,GJ}`.
    warping_stiffness : float
        EΓ [N m⁴], used with restrained warping.

    Raises
    ------
    ValueError
        When a stiffness, the mass or a chord fraction is outside its range; the message names
        the case-file key (``section.bending_stiffness`` and so on).

    References
    ----------
    Goland (1945), whose wing is the example of this model.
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
    """A laminated plate of the full chord, rigid in its own plane (the paper's Eq. 3).

    The elastic axis and the centre of gravity of a uniform plate lie at mid-chord.

    Parameters
    ----------
    plies : tuple of Ply
        The stack, bottom to top.
    transverse_shear : bool
        False gives the exact Kirchhoff limit f2 = −h′, g2 = θ′.
    chordwise : {"rigid", "free"}
        ε₁₁ = 0 (the kinematics of the paper's Eq. 3, default) or N₁₁ = M₁₁ = 0 (a chord free
        to strain and bend in its own direction).
    shear_correction : float
        Factor on the transverse shear stiffness A₄₄ [-], in (0, 1].

    Raises
    ------
    ValueError
        When a ply is not a :class:`~wingaero.materials.Ply`, the stack is empty or an option
        is outside its range.

    References
    ----------
    Gern and Librescu (2000), Eq. (3), the kinematics of the plate-beam.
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
        """Condensed plate stiffness per unit chord (read-only; computed once a section).

        From the 6 × 6 ABD matrix (ε₁₁, ε₂₂, γ₁₂, κ₁₁, κ₂₂, κ₁₂): the in-plane shear γ₁₂⁰ is
        zero by the paper's Eq. (3); the axial strain ε₂₂ is condensed out with N₂₂ = 0 (u2
        eliminated exactly, any stacking); with ``chordwise="free"`` ε₁₁ and κ₁₁ are
        condensed too (N₁₁ = M₁₁ = 0).

        Returns
        -------
        D : numpy.ndarray
            [[D22, D26], [D26, D66]] after condensation [N m].
        A44 : float
            Transverse shear stiffness times the shear correction [N/m].
        laminate : dict
            The through-thickness integrals of :func:`~wingaero.materials.laminate_stiffness`.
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
        """Strain operator and stiffness of the plate-beam's strains (κ₀, κ₁, ψ, γ₀, γ₁).

        ε₂₂ = u2′ + x3 (f2′ + x1 g2′), γ₁₂ = x3 (θ′ + g2), γ₂₃ = (f2 + h′) + x1 (g2 − θ′), with
        x1 from mid-chord (the elastic axis).

        Parameters
        ----------
        chord : float
            c [m].

        Returns
        -------
        E : numpy.ndarray
            Strains = E u on the local state of :data:`STATE`.
        C : numpy.ndarray
            Strain energy per unit span = ½ strainsᵀ C strains [SI per strain].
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
        """Stiffnesses of the beam the plate becomes in the Kirchhoff limit.

        With f2 = −h′, g2 = θ′: EI = c D22, K = −2 c D26, GJ = 4 c D66, EΓ = c³ D22 / 12
        (the book's equation of the equivalent beam, chapter "Derivation").

        Parameters
        ----------
        chord : float
            c [m].

        Returns
        -------
        dict
            ``bending_stiffness``, ``coupling_stiffness``, ``torsional_stiffness`` [N m²] and
            ``warping_stiffness`` [N m⁴], the keywords of :class:`BeamSection`.
        """
        D, _, _ = self.plate_stiffness()
        return {"bending_stiffness": chord * D[0, 0],
                "coupling_stiffness": -2 * chord * D[0, 1],
                "torsional_stiffness": 4 * chord * D[1, 1],
                "warping_stiffness": chord**3 / 12 * D[0, 0]}
