"""The numerical examples of Gern & Librescu (2000): the paper wing, its stores and normalisations.

The paper gives the material and the store data (Table 1) but not the wing's
geometry nor the air density. Those are inputs of ours, held in one case
file, ``wingaero/examples/paper-wing.toml`` (also ``data/cases/``), read by :func:`load_paper_case`, and set to
the wing whose results best match the paper's statements (book, "Which wing did the paper compute?");
the chapter "Assumptions and sensitivity" shows how the results move when they change.
"""
from dataclasses import astuple, dataclass, replace
from functools import cached_property
from importlib import resources
import tomllib

import numpy as np

from .aerodynamics import Flow
from .convergence import DEFAULT_TOLERANCE, certified_analysis, continued
from .materials import GRAPHITE_EPOXY, Ply
from .section import LaminateSection
from .checks import require_choice, require_positive
from .wing import Store, Wing

#: the packaged case file of the paper wing, ``wingaero/examples/paper-wing.toml``
CASE_FILE = resources.files("wingaero") / "examples" / "paper-wing.toml"  # package data

#: Store combinations of Figs. 4-5, 8-12 (Table 1, mu_W = 0.3 at eta_W = 0.5, mu_T = 0.1, eps = -0.4).
CONFIGURATIONS = ("clean", "wing store", "tip store", "wing and tip stores")
#: flutter and divergence search limit of the paper-wing sweeps, as a speed parameter lambda = V / (b omega_h)
LAMBDA_MAX = 150.0


@dataclass(frozen=True)
class PaperCase:
    """Geometry and flight condition of the paper's composite wing (defaults: paper-wing.toml's).

    Parameters
    ----------
    semispan, chord, thickness : float
        l, c and the laminate's thickness [m].
    air_density : float
        ρ [kg/m³].
    store_radius_of_gyration : float
        K_p of both stores, in chords [-].
    ply_angle_sense : {"clockwise", "counter-clockwise"}
        The sense, in our axes (x1 aft, x2 outboard, x3 up, seen from above), in which the
        paper's ply angle turns the fibres away from the chordwise x1 axis. The paper's text
        says counter-clockwise; its Figs. 6–10 are reproduced with clockwise, a mirror image
        (book, "Assumptions").
    store_offset_reading : {"aft", "ahead"}
        How the paper's ε = E_p / c is read: ``"aft"`` as its definition says (our store's
        ``cg_offset`` = ε), ``"ahead"`` as its printed equations couple the store
        (``cg_offset`` = −ε; book, "Derivation", "Where the printed paper differs").
    warping : {"restrained", "free"}
        The root's warping condition (the paper's Fig. 3 compares both).
    wing_store_mass, tip_store_mass : float
        μ_W, μ_T: store mass over the clean wing's [-].
    wing_store_offset, tip_store_offset : float
        ε_W, ε_T [-].
    wing_store_position : float
        η_W [-].
    tolerance : float
        Relative discretization error asked of every result [-]
        (book, "Numerical checks").

    Raises
    ------
    ValueError
        When a field is outside its range (``paper.semispan`` and so on).

    References
    ----------
    Gern and Librescu (2000), Table 1 and section "Numerical Illustrations".
    """

    semispan: float = 2.375
    chord: float = 1.0
    thickness: float = 0.03
    air_density: float = 1.225
    store_radius_of_gyration: float = 0.4
    ply_angle_sense: str = "clockwise"
    store_offset_reading: str = "aft"
    warping: str = "restrained"
    wing_store_mass: float = 0.3
    tip_store_mass: float = 0.1
    wing_store_offset: float = -0.4
    tip_store_offset: float = -0.4
    wing_store_position: float = 0.5
    tolerance: float = DEFAULT_TOLERANCE

    def __post_init__(self):
        for name in ("semispan", "chord", "thickness", "air_density"):
            require_positive(f"paper.{name}", getattr(self, name))
        require_positive("paper.store_radius_of_gyration", self.store_radius_of_gyration, allow_zero=True)
        require_choice("paper.ply_angle_sense", self.ply_angle_sense, ("clockwise", "counter-clockwise"))
        require_choice("paper.store_offset_reading", self.store_offset_reading, ("aft", "ahead"))
        require_choice("section.warping", self.warping, ("restrained", "free"))

    def fibre_angle(self, phi):
        """Our ply angle (counter-clockwise from x1) [deg] for the paper's angle ``phi`` [deg]."""
        return -phi if self.ply_angle_sense == "clockwise" else phi

    def store_offset(self, epsilon):
        """Our store's cg_offset (aft of the elastic axis, in chords) for the paper's ``epsilon``."""
        return epsilon if self.store_offset_reading == "aft" else -epsilon

    def wing(self, phi, sweep=0.0, configuration="clean", shear=True, warping=None):
        """The paper's single-ply graphite-epoxy wing.

        Parameters
        ----------
        phi : float
            The paper's ply angle φ [deg] (turned by :attr:`ply_angle_sense`).
        sweep : float
            Λ [deg], positive swept back.
        configuration : str
            One of :data:`CONFIGURATIONS`.
        shear : bool
            Transverse shear (R = E1/G13 as the material's); False for the Kirchhoff limit.
        warping : {"restrained", "free"}, optional
            Root warping; the case's by default.

        Returns
        -------
        wingaero.wing.Wing
            The wing with the configuration's stores.
        """
        require_choice("configuration", configuration, CONFIGURATIONS)
        section = LaminateSection((Ply(GRAPHITE_EPOXY, self.fibre_angle(phi), self.thickness),),
                                  transverse_shear=shear)
        clean = Wing(self.semispan, self.chord, section, sweep=sweep, warping=warping or self.warping)
        m, K = clean.mass, self.store_radius_of_gyration * self.chord
        stores = []
        if configuration in ("wing store", "wing and tip stores"):
            stores.append(Store(self.wing_store_position, self.wing_store_mass * m,
                                self.store_offset(self.wing_store_offset), K))
        if configuration in ("tip store", "wing and tip stores"):
            stores.append(Store(1.0, self.tip_store_mass * m, self.store_offset(self.tip_store_offset), K))
        return clean.with_(stores=tuple(stores))

    @property
    def flow(self):
        return Flow(density=self.air_density)

    @cached_property
    def omega_h(self):
        """The plunge (first bending) frequency omega_h of the clean wing at phi = 0, shear-deformable [rad/s].

        At phi = 0 the single ply has no bending-twist coupling and its centre of
        gravity lies on the elastic axis, so this mode is pure plunge. Certified to
        ``tolerance``; computed once.
        """
        r = certified_analysis(self.wing(0.0), self.flow, 1.0, ("frequencies",), 1, tolerance=self.tolerance)
        return float(2 * np.pi * r.natural_frequencies[0])

    @property
    def max_speed(self):
        """The search limit of flutter and divergence, lambda = V / (b omega_h) = LAMBDA_MAX [m/s]."""
        return LAMBDA_MAX * self.semichord * self.omega_h

    def analysis(self, wing, quantities, count=3, pk_check=False, start=None):
        """Certified results of one of the paper's wings (:func:`wingaero.convergence.certified_analysis`); ``start``:
        a neighbouring wing's :class:`wingaero.results.CertifiedAnalysis`, whose discretization the refinement starts
        from (:func:`wingaero.convergence.continued`)."""
        return certified_analysis(wing, self.flow, self.max_speed, quantities, count,
                                  None if start is None else continued(None, start), tolerance=self.tolerance,
                                  pk_check=pk_check, warn=False)

    @property
    def semichord(self):
        return self.chord / 2


def load_paper_case(path=CASE_FILE, **overrides):
    """The assumed paper case from its case file (the ordinary dialect of :mod:`wingaero.cases`).

    The file's wing must be the paper's: one ply, and ``[[configurations]]`` named as
    :data:`CONFIGURATIONS` whose stores are those the fields describe.

    Parameters
    ----------
    path : path-like
        The case file; the packaged ``paper-wing.toml`` (:data:`CASE_FILE`) by default.
    **overrides
        Fields of :class:`PaperCase` to replace.

    Returns
    -------
    PaperCase
        The case.

    Raises
    ------
    wingaero.cases.CaseError
        When the file is not a valid case or its wing is not the paper's.
    """
    from .cases import CaseError, parse_case
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    case = parse_case(data)
    section = case.wing.section
    if not isinstance(section, LaminateSection) or len(section.plies) != 1:
        raise CaseError(f"{path}: section: the paper's wing is a single laminate ply")
    configurations = dict(case.configurations)
    if set(configurations) != set(CONFIGURATIONS):
        raise CaseError(f"{path}: configurations: the paper's are {', '.join(CONFIGURATIONS)}")
    both = sorted(configurations["wing and tip stores"].stores, key=lambda st: st.position)
    if len(both) != 2 or both[1].position != 1.0 or both[0].radius_of_gyration != both[1].radius_of_gyration:
        raise CaseError(f"{path}: configurations: 'wing and tip stores' needs one store inside the span and one at "
                        "the tip, of the same radius of gyration")
    wing_store, tip_store = both
    mass = case.wing.mass
    reading = data["paper"].get("store_offset_reading", "aft")
    sign = 1.0 if reading == "aft" else -1.0  # the file holds our cg_offset; the paper's epsilon is sign * it
    fields = dict(semispan=case.wing.semispan, chord=case.wing.chord, thickness=section.plies[0].thickness,
                  air_density=case.flow.density, store_radius_of_gyration=round(tip_store.radius_of_gyration / case.wing.chord, 12),
                  ply_angle_sense=data["paper"]["ply_angle_sense"], store_offset_reading=reading,
                  warping=case.wing.warping, wing_store_mass=round(float(wing_store.mass / mass), 12),
                  tip_store_mass=round(float(tip_store.mass / mass), 12), wing_store_offset=sign * wing_store.cg_offset,
                  tip_store_offset=sign * tip_store.cg_offset, wing_store_position=wing_store.position,
                  tolerance=case.tolerance)
    paper = PaperCase(**fields)
    for name, wing in configurations.items():
        expected = paper.wing(0.0, configuration=name).stores
        if not np.allclose([astuple(st) for st in wing.stores], [astuple(st) for st in expected], rtol=1e-12):
            raise CaseError(f"{path}: configurations: {name!r} must carry the stores its name says "
                            "(the same as in 'wing and tip stores')")
    return replace(paper, **overrides)
