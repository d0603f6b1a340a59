"""Validation against experiment: Hollowell & Dugundji's graphite-epoxy plates in the wind tunnel.

Six-ply AS/3501-6 plates, 305 mm clamped span by 76 mm chord, tested for flutter and divergence
in a 0-32 m/s tunnel (Hollowell and Dugundji 1984, from Hollowell's S.M. thesis, MIT 1981). The
measured speeds (:data:`MEASURED`) are as transcribed, with the thesis's table numbers, in a
secondary source (the public notes ``docs/research/flutter-measured-onsets.md`` of the GitHub
repository nrdptel/fusionspace-eridanus); every input the transcription leaves open is a named
field of :class:`HollowellPlate`.

Hollowell measures his ply angles theta from the span axis, and +theta outer plies make the plate
twist nose down when it bends up (wash-out). Our angle turns the fibres counter-clockwise from the
chordwise x1 axis (aft), seen from above: fibres swept forward of the span axis (+theta) are at
90 + theta (:func:`fibre_angle`; book, "Validation: graphite-epoxy plates", where the coupling sign
is derived).
"""
from dataclasses import asdict, dataclass, replace

import numpy as np
import xarray as xr

from ..aerodynamics import Flow
from ..convergence import DEFAULT_TOLERANCE, certified_analysis
from ..datasets import finalize
from ..materials import Material, Ply
from ..schema import collect, missing_as_nan
from ..section import LaminateSection
from ..wing import Wing
from .common import _certification, _coord, _var, engine_map
from .lattice import PANEL_TOLERANCE, lattice_point

SOURCE_PAPER = ("Hollowell, S. J. and Dugundji, J., Aeroelastic Flutter and Divergence of Stiffness Coupled, "
                "Graphite/Epoxy Cantilevered Plates, J. Aircraft 21(1), 1984, 69-76")
SOURCE_THESIS = "Hollowell, S. J., S.M. thesis, Massachusetts Institute of Technology, 1981"
TRANSCRIPTION = ("values as transcribed from the thesis in a secondary source (nrdptel/fusionspace-eridanus, "
                 "docs/research/flutter-measured-onsets.md), not read from the thesis itself")
#: the tunnel's top speed [m/s]; "did not flutter" means none up to it
TUNNEL_TOP_SPEED = 32.0


@dataclass(frozen=True)
class HollowellPlate:
    """The inputs of the plate model; each one either measured (transcribed) or an assumption of ours.

    Parameters
    ----------
    semispan, chord : float
        Clamped span and chord [m] (transcribed: 305 mm by 76 mm).
    ply_thickness : float
        [m] (transcribed: 0.134 mm, six plies).
    E1, E2, G12, nu12 : float
        The ply's "Turner" properties of the thesis's analyses [Pa, Pa, Pa, -] (transcribed:
        98 GPa, 7.9 GPa, 5.6 GPa and 0.28).
    transverse_shear_modulus : float
        G13 [Pa]; not transcribed. Assumed equal to G12, 5.6 GPa (a transversely isotropic ply
        shears like its plane containing the fibres).
    transverse_shear_ratio : float
        G23 / G13 [-]; not transcribed, assumed 1 (as :mod:`wingaero.materials`).
    density : float
        Ply density [kg/m³]; not transcribed. 1520 gives the 11 Hz first bending of the
        [0₂/90]s plate the transcription mentions (an assumption).
    air_density : float
        [kg/m³]; the tests ran at about sea level, not tabulated: 1.225 assumed.
    warping : {"restrained", "free"}
        The root is clamped by a bonded tab: restrained.
    chordwise : {"rigid", "free"}
        The plate-beam's chord (:class:`wingaero.section.LaminateSection`).
    max_speed : float
        Flutter and divergence search limit [m/s], 60 by default.

    References
    ----------
    Hollowell and Dugundji (1984); Hollowell (1981).
    """

    semispan: float = 0.305
    chord: float = 0.076
    ply_thickness: float = 0.134e-3
    E1: float = 98e9
    E2: float = 7.9e9
    G12: float = 5.6e9
    nu12: float = 0.28
    transverse_shear_modulus: float = 5.6e9
    transverse_shear_ratio: float = 1.0
    density: float = 1520.0
    air_density: float = 1.225
    warping: str = "restrained"
    chordwise: str = "rigid"
    max_speed: float = 60.0

    @property
    def material(self):
        G13 = self.transverse_shear_modulus
        return Material(E1=self.E1, E2=self.E2, G12=self.G12, G13=G13, G23=self.transverse_shear_ratio * G13,
                        nu12=self.nu12, density=self.density)

    def wing(self, layup):
        """The plate of one layup.

        Parameters
        ----------
        layup : sequence of float
            Hollowell's angles [deg] of one half of the symmetric stack, outside in (a value of
            :data:`LAYUPS`).

        Returns
        -------
        wingaero.wing.Wing
            The clamped plate.
        """
        half = [Ply(self.material, fibre_angle(theta), self.ply_thickness) for theta in layup]
        section = LaminateSection(tuple(half + half[::-1]), chordwise=self.chordwise)
        return Wing(self.semispan, self.chord, section, warping=self.warping)

    def flow(self, lift_curve_slope):
        return Flow(density=self.air_density, lift_curve_slope=lift_curve_slope)


def fibre_angle(theta):
    """Our ply angle of Hollowell's fibre angle.

    Parameters
    ----------
    theta : float
        Hollowell's angle [deg], from the span axis, positive wash-out (fibres swept forward of it).

    Returns
    -------
    float
        Our ply angle [deg], counter-clockwise from the chordwise x1 axis.

    References
    ----------
    Hollowell and Dugundji (1984).
    """
    return 90.0 + theta


#: the plates, by name, as Hollowell's angles of the outer half of the stack, outside in
LAYUPS = {
    "[0_2/90]s": (0.0, 0.0, 90.0),
    "[+15_2/0]s": (15.0, 15.0, 0.0), "[-15_2/0]s": (-15.0, -15.0, 0.0),
    "[+30_2/0]s": (30.0, 30.0, 0.0), "[-30_2/0]s": (-30.0, -30.0, 0.0),
    "[+45_2/0]s": (45.0, 45.0, 0.0), "[-45_2/0]s": (-45.0, -45.0, 0.0),
    "[+-45/0]s": (45.0, -45.0, 0.0),
}
LIFT_SLOPES = ("2pi", "finite-span")
#: measured onsets [m/s] (thesis Table 6a for flutter, Table 5 for divergence), transcribed
MEASURED = {"flutter_speed": {"[0_2/90]s": 25.9, "[+45_2/0]s": 27.7, "[+30_2/0]s": 27.1},
            "divergence_speed": {"[-30_2/0]s": 11.7, "[-45_2/0]s": 12.5},
            "no_flutter_up_to": {"[+-45/0]s": TUNNEL_TOP_SPEED}}
#: the unknown inputs moved for the sensitivity table, name -> changes to HollowellPlate
_DEFAULT = HollowellPlate()
PERTURBATIONS = {
    "plate density -5 %": {"density": 0.95 * _DEFAULT.density},
    "plate density +5 %": {"density": 1.05 * _DEFAULT.density},
    "transverse shear moduli x 0.5": {"transverse_shear_modulus": 0.5 * _DEFAULT.transverse_shear_modulus},
    "transverse shear moduli x 2": {"transverse_shear_modulus": 2 * _DEFAULT.transverse_shear_modulus},
    "air density -5 %": {"air_density": 0.95 * _DEFAULT.air_density},
    "air density +5 %": {"air_density": 1.05 * _DEFAULT.air_density},
    "chord free to bend": {"chordwise": "free"},
}
MODES = 4


def bending_twist_coupling(wing):
    """The bending–twist coupling K of a plate's Kirchhoff-limit beam.

    K as in ½ (EI h″² + 2 K h″ θ′ + GJ θ′²): K < 0 is wash-in (bending up twists nose up),
    K > 0 wash-out.

    Parameters
    ----------
    wing : wingaero.wing.Wing
        A wing with a laminate section.

    Returns
    -------
    float
        K [N m²].
    """
    return wing.section.beam_equivalent(wing.chord)["coupling_stiffness"]


def _point(args):
    """Certified frequencies, divergence and flutter of one plate (inputs ``changes`` to the defaults)."""
    layup, slope, changes = args
    plate = replace(_DEFAULT, **changes)
    wing = plate.wing(layup)
    r = certified_analysis(wing, plate.flow(slope), plate.max_speed, count=MODES, pk_check=False, warn=False)
    return {"frequency": np.asarray(r.natural_frequencies[:MODES], float),
            "divergence": missing_as_nan(r.divergence.speed), "flutter": missing_as_nan(r.flutter.speed),
            "flutter_frequency": missing_as_nan(r.flutter.frequency), "mode": int(r.flutter.mode or 0),
            "coupling": bending_twist_coupling(wing), "error": r.worst, "terms": r.discretization.terms,
            "converged": r.converged}


def _lattice_results(rows, none):
    """The plates' divergence and flutter with the doublet lattice (:func:`wingaero.studies.lattice.lattice_point`)."""
    cert = {kind: {"comment": none, "discretization_error": max(r[f"{kind}_error"] for r in rows)}
            for kind in ("flutter", "divergence")}
    what = " with the doublet lattice (certified, panel mesh included: lattice_error_max, lattice_converged)"
    return {
        "lattice_divergence_speed": _var(("plate",), collect(rows, "divergence", (len(rows),)), "m s-1",
                                         f"divergence speed{what}", **cert["divergence"]),
        "lattice_flutter_speed": _var(("plate",), collect(rows, "speed", (len(rows),)), "m s-1",
                                      f"flutter speed{what}", **cert["flutter"]),
        "lattice_flutter_frequency": _var(("plate",), collect(rows, "angular_frequency", (len(rows),)) / (2 * np.pi),
                                          "Hz", f"flutter frequency{what}", **cert["flutter"]),
        "lattice_flutter_mode": _var(("plate",), collect(rows, "mode", (len(rows),), np.int16), "1",
                                     f"critical branch, by in-vacuo frequency (0: none){what}"),
    }


def hollowell(fast=False, engine=None):
    """The dataset ``hollowell``: the plates computed beside the wind-tunnel measurements.

    Also a layup-angle sweep of [θ₂/0]s, the sensitivity to the unknown inputs, and the plates' flutter and
    divergence with the doublet lattice instead of strip theory.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (flutter and divergence speeds [m/s] and frequencies [Hz] per plate, computed and measured).

    References
    ----------
    Hollowell and Dugundji (1984); Hollowell (1981).
    """
    plates, slopes = list(LAYUPS), list(LIFT_SLOPES)
    angles = np.arange(-90.0, 90.1, 30.0 if fast else 2.0)
    perturbations = list(PERTURBATIONS)
    grid = [(LAYUPS[p], s, {}) for p in plates for s in slopes]
    grid += [((a, a, 0.0), s, {}) for a in angles for s in slopes]
    grid += [(LAYUPS[p], s, PERTURBATIONS[q]) for q in perturbations for p in plates for s in slopes]
    lattice_grid = [(_DEFAULT.wing(LAYUPS[p]), replace(_DEFAULT.flow("2pi"), aerodynamics="doublet-lattice"),
                     _DEFAULT.max_speed, DEFAULT_TOLERANCE) for p in plates]
    out = engine_map(engine, _point, grid, "hollowell plates")
    lattice = engine_map(engine, lattice_point, lattice_grid, "hollowell plates, doublet lattice")
    n1, n2 = len(plates) * len(slopes), len(plates) * len(slopes) + angles.size * len(slopes)
    base, sweep, sens = out[:n1], out[n1:n2], out[n2:]
    ps, ws, qs = (len(plates), len(slopes)), (angles.size, len(slopes)), (len(perturbations), len(plates), len(slopes))
    none = f"NaN: none below the search limit, {_DEFAULT.max_speed:g} m/s"
    dims, wdims, qdims = ("plate", "lift_curve_slope"), ("layup_angle", "lift_curve_slope"), \
        ("perturbation", "plate", "lift_curve_slope")

    def results(rows, d, shape, prefix, what):
        cert = {"comment": none, "discretization_error": max(r["error"] for r in rows)}
        return {
            f"{prefix}divergence_speed": _var(d, collect(rows, "divergence", shape), "m s-1",
                                              f"divergence speed{what}", **cert),
            f"{prefix}flutter_speed": _var(d, collect(rows, "flutter", shape), "m s-1", f"flutter speed{what}",
                                           **cert),
            f"{prefix}flutter_frequency": _var(d, collect(rows, "flutter_frequency", shape), "Hz",
                                               f"flutter frequency{what}", **cert),
            f"{prefix}flutter_mode": _var(d, collect(rows, "mode", shape, np.int16), "1",
                                          f"critical branch, by in-vacuo frequency (0: none){what}"),
        }

    def measured(key, long_name, table, comment):
        values = [MEASURED[key].get(p, np.nan) for p in plates]
        return _var(("plate",), values, "m s-1", long_name, source=f"{SOURCE_PAPER}; {SOURCE_THESIS}, {table}; "
                    f"{TRANSCRIPTION}", comment=comment)

    freq = collect(base, "frequency", ps + (MODES,))[:, 0, :]  # in vacuo: the same for both slopes
    data = {
        "natural_frequency": _var(("plate", "mode"), freq, "Hz", "natural frequency in vacuo (certified)",
                                  discretization_error=max(r["error"] for r in base)),
        "coupling_stiffness": _var(("plate",), collect(base, "coupling", ps)[:, 0], "N m2",
                                   "bending-twist coupling K = -2 c D26* of the Kirchhoff-limit beam",
                                   comment="K < 0: wash-in (bending up twists nose up); K > 0: wash-out"),
        **results(base, dims, ps, "", " (certified)"),
        "measured_flutter_speed": measured("flutter_speed", "measured flutter onset speed", "Table 6a",
                                           "NaN: no flutter onset measured (not tested for flutter, diverged "
                                           "first, or no flutter up to the tunnel's top speed: "
                                           "measured_no_flutter_up_to)"),
        "measured_divergence_speed": measured("divergence_speed", "measured divergence speed", "Table 5",
                                              "NaN: no divergence measured"),
        "measured_no_flutter_up_to": measured("no_flutter_up_to", "speed up to which the plate was seen not to "
                                              "flutter", "Table 6a", "NaN: not a no-flutter observation"),
        **results(sweep, wdims, ws, "sweep_", " of [theta_2/0]s (certified)"),
        **_lattice_results(lattice, none),
        **results(sens, qdims, qs, "sensitivity_", " with one unknown input moved (certified)"),
    }
    layup_strings = [", ".join(f"{a:g}" for a in LAYUPS[p]) for p in plates]
    coords = {"plate": _coord("plate", plates, "1", "laminate, Hollowell's code (angles from the span axis, "
                              "+ wash-out)"),
              "plate_half_stack": ("plate", np.array(layup_strings), {"units": "1", "long_name":
                                   "Hollowell's ply angles of the outer half of the stack, outside in [deg]"}),
              "lift_curve_slope": _coord("lift_curve_slope", slopes, "1", "flow.lift_curve_slope"),
              "mode": _coord("mode", np.arange(1, MODES + 1), "1", "mode number"),
              "layup_angle": _coord("layup_angle", angles, "degree", "theta of [theta_2/0]s, from the span axis, "
                                    "+ wash-out"),
              "perturbation": _coord("perturbation", perturbations, "1", "the unknown input moved")}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(_certification(out, DEFAULT_TOLERANCE))
    # the lattice column's own: its panel meshes are certified to a looser tolerance than the strip-theory grid
    ds.attrs.update(lattice_panel_tolerance=PANEL_TOLERANCE,
                    lattice_error_max=max(r[f"{k}_error"] for r in lattice for k in ("flutter", "divergence")),
                    lattice_converged=int(all(r["converged"] for r in lattice)))
    ds.attrs.update(tunnel_top_speed_m_s=TUNNEL_TOP_SPEED, search_limit_m_s=_DEFAULT.max_speed, measurements_source=f"{SOURCE_PAPER}; {SOURCE_THESIS}; "
                    f"{TRANSCRIPTION}")
    params = {"plate": asdict(_DEFAULT), "layups": LAYUPS, "perturbations": PERTURBATIONS,
              "fibre_angle": "ours = 90 deg + Hollowell's theta"}
    ds = finalize(ds, "Graphite-epoxy plates in the wind tunnel: computed beside measured", params,
                  "Hollowell and Dugundji's six-ply graphite-epoxy cantilever plates: certified natural frequencies, "
                  "divergence and flutter with the 2 pi and the finite-span lift slope, beside the measured onsets "
                  "(transcribed); the speeds of [theta_2/0]s against theta; the sensitivity to the unknown inputs; the "
                  "plates' divergence and flutter with the doublet-lattice lifting surface.")
    ds.attrs["references"] += f"; {SOURCE_PAPER}; {SOURCE_THESIS}"
    return ds
