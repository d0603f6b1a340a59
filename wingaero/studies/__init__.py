"""The parameter sweeps behind every dataset in ``data/``: one function per dataset.

Each function takes ``fast`` (a subset of the full grid: every coordinate of the fast grid
is on the full grid, so a fast run can be checked against the committed file) and
``engine`` (:class:`wingaero.engine.Engine`: where the grid points run; default, a local
process pool on every core), and returns a finalized :class:`xarray.Dataset`.

``figures`` holds the paper's Figs. 2-12 and the sensitivity study, ``validation`` Goland's
wing, the tip weights and the interior stores against the exact solutions, ``hollowell`` the
graphite-epoxy plates against wind-tunnel measurements, ``numerical``
the convergence and conditioning checks, ``certificate`` the error estimate on one discretization against the truth, ``tailoring``
the robust laminates across store configurations and ``calibration`` the search for the wing the paper computed (beyond the paper), ``thickness`` how thick
that wing must be for the shear effect to show, ``lattice`` how far strip theory is from the doublet lattice, and the audit of its panel-mesh error. :data:`STUDIES` is the one registry of them.
"""
from . import calibration, certificate, figures, hollowell, lattice, numerical, tailoring, thickness, validation
from .validation import TIP_GYRATION, goland_wing

__all__ = ["STUDIES", "TIP_GYRATION", "goland_wing", "calibration", "certificate", "figures", "hollowell", "lattice", "numerical", "tailoring",
           "thickness", "validation"]

#: dataset name (cited, so stable) -> the function that computes it, in the order ``reproduce`` runs them
STUDIES = {
    "goland_vg": validation.goland_vg,
    "goland_convergence": validation.goland_convergence,
    "tip_weight": validation.tip_weight,
    "hollowell": hollowell.hollowell,
    "interior_stores": validation.interior_stores,
    "fig02_divergence": figures.fig02_divergence,
    "fig03_warping": figures.fig03_warping,
    "fig04_05_store_frequencies": figures.fig04_05_store_frequencies,
    "fig06_07_clean_flutter": figures.fig06_07_clean_flutter,
    "fig08_09_store_flutter": figures.fig08_09_store_flutter,
    "fig10_hump": figures.fig10_hump,
    "fig11_12_store_flutter": figures.fig11_12_store_flutter,
    "numerical_checks": numerical.numerical_checks,
    "certificate_audit": certificate.certificate_audit,
    "sensitivity": figures.sensitivity,
    "tailoring": tailoring.tailoring,
    "calibration": calibration.calibration,
    "shear_thickness": thickness.shear_thickness,
    "doublet_lattice": lattice.doublet_lattice,
    "panel_audit": lattice.panel_audit,
}
