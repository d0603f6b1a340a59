"""Doublet-lattice aerodynamics of the swept wing: the generalized loads of a lifting surface (book, "Derivation",
section "Doublet-lattice aerodynamics").

The pressure jumps come from the vortex- and doublet-lattice method of ``panelaero`` (DLR): for the normalwash
w_j / V at the panels' control points (three-quarter chord, Eq. dlm-normalwash) it gives the pressure coefficients
Δc_p of the panels (lift up), acting on their quarter-chord lines. The half wing is mirrored at the root (a
symmetric motion). :class:`DoubletLattice` has the interface of :class:`~wingaero.aerodynamics.StripTheory`: A(k) =
Σ_j w_j(k) H_j, the H_j the generalized matrices on a table of reduced frequencies and the w_j an interpolation in k.
"""
import functools
import hashlib
from importlib import metadata
import json
import os
from pathlib import Path
import tempfile
import zipfile

import numpy as np
from scipy.interpolate import CubicSpline

from .galerkin import state_matrix_of
from .section import IDX

#: the meshes ``analyze`` computes (chordwise, spanwise), each the first times 1, 1.5 and 2 in both directions; the
#: finest one's numbers are reported, with the three meshes' error estimate :func:`mesh_error`
PANEL_LEVELS = ((4, 12), (6, 18), (8, 24))
#: the lowest order of convergence in the panels :func:`mesh_error` assumes (Eq. dlm-mesh-error), a guard below the
#: orders the unswept paper wing and Goland's wing show (book, "How far is strip theory?"); the swept wing shows no
#: consistent order, and there the larger of the two changes' predictions is the scale of their scatter
MESH_ORDER = 1.0
#: chordwise and spanwise panels of the half wing when the flow does not fix them, the finest level
DEFAULT_PANELS = PANEL_LEVELS[-1]
#: the reduced frequencies k = omega b / (V cos Lambda) the table covers, and its number of points (Eq. dlm-table)
K_MAX, K_POINTS = 2.0, 17


def _panelaero():
    """panelaero's VLM and DLM modules; importing DLM silences numpy's floating-point warnings for the whole
    process (np.seterr), which is undone here: its singular kernels are evaluated under :func:`numpy.errstate`."""
    state = np.geterr()
    from panelaero import DLM, VLM
    np.seterr(**state)
    return VLM, DLM


def planform(semispan, chord, sweep, panels):
    """The lattice of the half wing (Eq. dlm-planform), in the stream axes X (aft), Y (outboard), Z (up) [m].

    The wing's leading and trailing edges, swept by Λ, cut streamwise at the root (Y = 0, through the root's
    mid-chord) and at the tip (Y = l cos Λ): the wing's area and mid-chord line. Chordwise panels are equal;
    spanwise strips follow Y = l cos Λ sin(π i / 2 n), the control points at the angular midpoints (Eq. dlm-strips).

    Returns
    -------
    dict
        panelaero's aerogrid (``n``, ``offset_j`` control points, ``offset_l`` midpoints of the doublet lines,
        ``offset_P1``/``offset_P3`` ends of the doublet lines, ``N`` normals, ``l`` chords, ``A`` areas).
    """
    nc, ns = panels
    cos, tan = np.cos(sweep), np.tan(sweep)
    span, streamwise = semispan * cos, chord / cos
    Y = span * np.sin(0.5 * np.pi * np.arange(ns + 1) / ns)
    Yc = span * np.sin(0.5 * np.pi * (np.arange(ns) + 0.5) / ns)
    s = np.arange(nc)[:, None] / nc  # leading edge of each chordwise panel, as a chord fraction

    def points(Yv, fraction):
        X = -0.5 * streamwise + Yv * tan + fraction * streamwise
        return np.stack(np.broadcast_arrays(X, Yv, 0.0 * X), axis=-1).reshape(-1, 3)
    quarter = s + 0.25 / nc
    load = points(0.5 * (Y[:-1] + Y[1:]), quarter)
    lengths = np.broadcast_to(np.full((nc, 1), streamwise / nc), (nc, ns)).ravel()
    n = nc * ns
    return {"n": n, "offset_j": points(Yc, s + 0.75 / nc), "offset_l": load,
            "offset_P1": points(Y[:-1], quarter), "offset_P3": points(Y[1:], quarter),
            "N": np.tile([0.0, 0.0, 1.0], (n, 1)), "l": lengths.copy(),
            "A": (lengths * np.broadcast_to(np.diff(Y), (nc, ns)).ravel()).copy()}


def _mirrored(grid):
    """The whole wing: ``grid`` and its mirror image in Y = 0, both halves' doublet lines running left to right."""
    def mirror(p):
        return p * np.array([1.0, -1.0, 1.0])
    left = {key: mirror(grid[key]) for key in ("offset_j", "offset_l")}
    left["offset_P1"], left["offset_P3"] = mirror(grid["offset_P3"]), mirror(grid["offset_P1"])
    out = {key: np.concatenate([grid[key], left.get(key, grid[key])]) for key in grid if key != "n"}
    out["n"] = 2 * grid["n"]
    return out


@functools.lru_cache(maxsize=16)
def pressure_tables(semispan, chord, sweep, mach, panels, k_bar):
    """Q(k̄) with Δc_p = Q w / V on the half wing in symmetric motion, one (n, n) matrix per k̄ = ω / V [1/m] (Eq. dlm-aic).

    The influence of the whole wing's panels on the half wing's control points, the mirror half's columns added to
    their images' (a symmetric motion), inverted: Q = −(A_RR + A_RL)^-1, A the steady vortex-lattice influence
    plus the doublet-lattice increment at k̄. They depend on the planform, the Mach number, the mesh and the
    frequencies alone, not on the structure: cached in memory (read-only) and in :func:`cache_dir`
    (:func:`stored_tables`).
    """
    out = stored_tables(semispan, chord, sweep, mach, panels, k_bar)
    out.setflags(write=False)
    return out


#: the cache's format; a file of another version is recomputed
CACHE_VERSION = 1


def cache_dir():
    """Where the pressure tables are kept: ``$WINGAERO_CACHE`` when set, else ``$XDG_CACHE_HOME/wingaero`` (by default
    ``~/.cache/wingaero``)."""
    if os.environ.get("WINGAERO_CACHE"):
        return Path(os.environ["WINGAERO_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "wingaero"


def stored_tables(semispan, chord, sweep, mach, panels, k_bar):
    """:func:`pressure_tables` through the disk cache: the file named by the sha256 of everything they depend on
    (and of the cache's and panelaero's versions) when it holds them, else computed and written.

    A file that cannot be read, is truncated, holds another key or tables of the wrong shape or with a non-finite
    entry is recomputed, never trusted. It is written to a temporary file in the same folder and moved into place
    (os.replace, atomic), so that a reader never sees half a file and two writers cannot mix theirs; a folder that
    cannot be written leaves the tables uncached.
    """
    key = json.dumps({"version": CACHE_VERSION, "panelaero": metadata.version("panelaero"),
                      "semispan": repr(float(semispan)), "chord": repr(float(chord)), "sweep": repr(float(sweep)),
                      "mach": repr(float(mach)), "panels": [int(n) for n in panels],
                      "k_bar": [repr(float(k)) for k in k_bar]}, sort_keys=True)
    path = cache_dir() / f"lattice-{hashlib.sha256(key.encode()).hexdigest()}.npz"
    shape = (len(k_bar), panels[0] * panels[1], panels[0] * panels[1])
    try:
        with np.load(path, allow_pickle=False) as stored:
            tables = stored["tables"]
            if (str(stored["key"]) == key and tables.shape == shape and tables.dtype == complex
                    and np.isfinite(tables).all()):
                return tables
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        pass
    tables = _computed_tables(semispan, chord, sweep, mach, panels, k_bar)
    temporary = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=path.stem, suffix=".tmp", delete=False) as f:
            temporary = f.name
            np.savez(f, tables=tables, key=np.array(key))
        os.replace(temporary, path)
    except OSError:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
    return tables


def _computed_tables(semispan, chord, sweep, mach, panels, k_bar):
    """:func:`pressure_tables` computed by panelaero."""
    VLM, DLM = _panelaero()
    grid = _mirrored(planform(semispan, chord, sweep, panels))
    n = grid["n"] // 2

    def fresh():  # panelaero scales coordinates in place
        return {key: (np.array(v) if isinstance(v, np.ndarray) else v) for key, v in grid.items()}
    with np.errstate(all="ignore"):  # the kernels' singular terms are masked after they are evaluated
        steady = VLM.calc_Ajj(fresh(), mach)[0]
        out = np.empty((len(k_bar), n, n), dtype=complex)
        for i, kb in enumerate(k_bar):
            A = steady + (DLM.calc_Ajj(fresh(), mach, kb) if kb > 0 else 0.0)
            out[i] = -np.linalg.inv(A[:n, :n] + A[:n, n:])
    return out


def lift_slope(aspect_ratio, panels, mach=0.0):
    """The steady lift-curve slope dC_L/dα [1/rad] of a flat rectangular wing of ``aspect_ratio`` (span² / area)."""
    grid = planform(0.5 * aspect_ratio, 1.0, 0.0, tuple(panels))
    Q = pressure_tables(0.5 * aspect_ratio, 1.0, 0.0, mach, tuple(panels), (0.0,))[0]
    return float((Q @ np.ones(grid["n"])).real @ grid["A"] / grid["A"].sum())


def mesh_error(values, counts, order=MESH_ORDER):
    """The estimated relative error of a number on the finest of three meshes, from its values on all three
    (Eq. dlm-mesh-error): the larger of the errors that convergence at ``order`` predicts from the last change
    and from the first.

    Parameters
    ----------
    values : array_like
        (3, ...): the number on the three meshes, coarsest first (finite).
    counts : sequence of three numbers
        Panels of each mesh along one direction; each mesh refines both directions by the same ratio.
    order : float
        The order p assumed, the lowest the error is taken to fall at [-].

    Returns
    -------
    numpy.ndarray or float
        The relative error of the finest mesh's value [-], shaped like one mesh's values.
    """
    coarse, middle, fine = np.asarray(values, float)
    ratio = (counts[2] / np.asarray(counts[:2], float)) ** order  # (h_i / h_3)^p
    scale = np.maximum(np.abs(fine), 1e-300)
    out = np.maximum(np.abs(fine - middle) / (ratio[1] - 1), np.abs(middle - coarse) / (ratio[0] - ratio[1])) / scale
    return out if out.ndim else float(out)


def table_frequencies(points=K_POINTS, k_max=K_MAX):
    """The reduced frequencies of the table, k_j = k_max (j / (points − 1))² (Eq. dlm-table): dense where B(k) bends."""
    return k_max * (np.arange(points) / (points - 1)) ** 2


class DoubletLattice:
    """Generalized doublet-lattice loads of a Galerkin model on coordinates q = T a (interface of
    :class:`~wingaero.aerodynamics.StripTheory`).

    A(k) = B(k) / k² with B(k) = k² A(k) interpolated by a cubic spline through its values B(k_j) on
    :func:`table_frequencies` (Eqs. dlm-gaf and dlm-table): ``term_matrices`` are the B(k_j), ``k_weights(k)`` the
    spline's basis at k over k². ``interpolation_error``: the largest change of any entry of B, relative to the
    largest entry, when the spline through every other point predicts the points left out, an upper estimate
    of the full table's interpolation error. ``k_max``: the largest reduced frequency it holds.

    Parameters
    ----------
    model : GalerkinModel
    flow : Flow
        Its density, ``panels`` (None: :data:`DEFAULT_PANELS`) and Mach number (``prandtl_glauert_mach`` / cos Λ,
        the free-stream Mach number of the normal one).
    T : numpy.ndarray, optional
        The reduction q = T a; the identity by default.
    """

    k_max = K_MAX

    def __init__(self, model, flow, T=None):
        self.nodes = table_frequencies()
        wing = model.wing
        cos = np.cos(wing.sweep_rad)
        k_bar = self.nodes * cos / wing.semichord
        moving, slope, z = _coefficient_loads(model, flow, k_bar)
        T = (np.eye(model.ndof) if T is None else T)[moving]
        self.size = T.shape[1]
        # Eq. (dlm-gaf): B(k_j) = rho b^2 / (2 cos^2 Lambda) Phi_l^T S Q(k_j) w_j, w / V = -(dz/dX + i k_bar z)
        scale = flow.density * wing.semichord**2 / (2 * cos**2)
        self._H = -scale * T.T @ (slope + 1j * k_bar[:, None, None] * z) @ T
        self._spline = _basis_spline(tuple(self.nodes))

    @functools.cached_property
    def interpolation_error(self):
        """The largest change of an entry of B, relative to the largest entry, when the spline through every other
        table point predicts the points left out [-] (an upper estimate of the whole table's)."""
        coarse = CubicSpline(self.nodes[::2], self._H[::2])(self.nodes[1::2])
        return float(np.max(np.abs(coarse - self._H[1::2])) / np.max(np.abs(self._H)))

    @property
    def term_matrices(self):
        """B(k_j) = k_j² A(k_j), (points, n, n) [kg]."""
        return self._H

    def k_weights(self, k):
        """The spline basis at ``k`` over k², k.shape + (points,); ValueError beyond the table."""
        return _k_weights(self._spline, k)

    def matrix(self, k):
        """A(k), stacked over the shape of ``k`` [kg]."""
        k = np.asarray(k, dtype=float)
        return np.tensordot(self.k_weights(k), self._H, axes=1)


def _coefficient_loads(model, flow, k_bar):
    """Phi_l^T S Q(k_bar_j) dz/dX and Phi_l^T S Q(k_bar_j) z on the model's own coefficients, read-only (Eq.
    dlm-gaf without its scale): the coefficients that move the lifting surface (an index array) and the two tables
    on those alone, (k, n, n) each; the other coefficients (shear rotations, warping) load no panel and feel none.
    :func:`_layout_loads` of the model's layout and planform."""
    wing = model.wing
    return _layout_loads(_layout(model, flow), _key(wing, flow), tuple(float(k) for k in k_bar))


@functools.lru_cache(maxsize=128)  # a sweep point of four store configurations holds ~60 entries of ~0.5-5 MB
def _layout_loads(layout, key, k_bar):
    """:func:`_coefficient_loads` of a ``layout`` (:func:`_layout`) and the pressure tables' ``key`` (:func:`_key`).

    The pressures meet the shapes once a layout: the laminate, the stores' inertia, the density and the
    condensation of massless coordinates (T) enter afterwards, so a sweep over any of them shares the
    products with the panel tables, the cost of the lattice's loads."""
    z_load, z_control, slope = _panel_shapes(*layout)
    moving = np.flatnonzero(np.any(z_load != 0, axis=0) | np.any(z_control != 0, axis=0) | np.any(slope != 0, axis=0))
    area = planform(*key[:3], key[4])["A"]
    P = (z_load[:, moving] * area[:, None]).T @ pressure_tables(*key, k_bar)  # (k, n, panels): one stacked product
    out = moving, P @ slope[:, moving], P @ z_control[:, moving]
    for a in out:
        a.flags.writeable = False
    return out


def _k_weights(spline, k):
    """The table's spline basis at ``k`` over k², k.shape + (points,); ValueError beyond the table."""
    k = np.asarray(k, dtype=float)
    if np.any(k > K_MAX * (1 + 1e-12)) or np.any(~(k > 0)):
        raise ValueError(f"reduced frequency k: the doublet-lattice table holds 0 < k <= {K_MAX:g}")
    return spline(k) / (k * k)[..., None]


@functools.lru_cache(maxsize=4)
def _basis_spline(nodes):
    """The cubic spline through the unit vectors at the table's ``nodes``: its value at k weighs the table's points."""
    return CubicSpline(np.array(nodes), np.eye(len(nodes)))


def steady_matrix(model, flow):
    """A_s with generalized aerodynamic force q_n A_s q, q_n = ½ ρ V² cos²Λ, of the steady lattice (Eq. dlm-static)."""
    moving, slope, _ = _coefficient_loads(model, flow, (0.0,))
    out = np.zeros((model.ndof, model.ndof))
    out[np.ix_(moving, moving)] = -slope[0].real / np.cos(model.wing.sweep_rad) ** 2
    return out


def _panels(flow):
    return tuple(flow.panels) if flow.panels is not None else DEFAULT_PANELS


def _key(wing, flow):
    """What the pressure tables depend on: planform, Mach number and mesh."""
    mach = flow.prandtl_glauert_mach / np.cos(wing.sweep_rad)
    if mach >= 1:
        raise ValueError(f"flow.speed_of_sound: the point is at Mach {mach:.3g} >= 1, where the doublet lattice "
                         "(subsonic) does not hold")
    return float(wing.semispan), float(wing.chord), float(wing.sweep_rad), float(mach), _panels(flow)


#: Gauss points along each panel's quarter-chord line for the virtual work of its load (Eq. dlm-gaf)
LOAD_POINTS = 4


def _layout(model, flow):
    """What the panels' shapes depend on (:func:`_panel_shapes`' arguments): the fields' bases and kinematics, the
    planform, the elastic axis and the mesh."""
    wing = model.wing
    return (tuple(model.bases.items()), wing.section.transverse_shear, float(wing.semispan), float(wing.chord),
            float(wing.sweep_rad), float(wing.section.elastic_axis), _panels(flow))


@functools.lru_cache(maxsize=64)
def _panel_shapes(bases, transverse_shear, semispan, chord, sweep, elastic_axis, panels):
    """z on the load lines, z at the control points and ∂z/∂X there, (panels, ndof) each, on the coefficients of the
    fields' ``bases`` (Eqs. dlm-normalwash, dlm-gaf); read-only, shared by every wing of this layout and planform
    (a sweep over the laminate, the stores' inertia or the flow).

    z = h − (x1 − x0) θ at the station x2 of the point, held at the root's and the tip's values beyond them
    (the lattice's root and tip triangles move with the wing's end sections); ∂z/∂X = −θ cos Λ + (h′ − (x1 − x0) θ′)
    sin Λ inside the span, −θ cos Λ beyond. On the load lines, z is the mean along each panel's quarter-chord
    line (:data:`LOAD_POINTS` Gauss points), where its pressure acts uniformly across the strip.
    """
    grid = planform(semispan, chord, sweep, panels)
    cos, sin = np.cos(sweep), np.sin(sweep)
    x0 = (elastic_axis - 0.5) * chord

    def fields(P):
        X, Y = P[:, 0], P[:, 1]
        x1, x2 = X * cos - Y * sin, X * sin + Y * cos
        N = state_matrix_of(bases, semispan, transverse_shear, np.clip(x2 / semispan, 0.0, 1.0))
        h, theta, h1, theta1 = (N[:, IDX[name]] for name in ("h", "theta", "h1", "theta1"))
        arm = (x1 - x0)[:, None]
        inside = ((x2 >= 0) & (x2 <= semispan))[:, None]
        return h - arm * theta, -cos * theta + inside * sin * (h1 - arm * theta1)
    t, w = np.polynomial.legendre.leggauss(LOAD_POINTS)
    P1, P3 = grid["offset_P1"], grid["offset_P3"]
    line = (P1[None] + 0.5 * (1 + t)[:, None, None] * (P3 - P1)[None]).reshape(-1, 3)
    z_load = np.einsum("g,gpi->pi", w / 2, fields(line)[0].reshape(LOAD_POINTS, len(P1), -1))
    out = (z_load, *fields(grid["offset_j"]))
    for a in out:
        a.flags.writeable = False
    return out
