"""Free vibration in vacuo: K q = omega^2 M q on the exactly condensed coordinates."""
import numpy as np
import xarray as xr

from .galerkin import Discretization, GalerkinModel


def modes(model):
    """Angular frequencies [rad/s] (ascending) and full coefficient vectors (columns)."""
    T = model.reduction()
    w2, a = model.vacuum_modes()
    return np.sqrt(w2), T @ a


def natural_frequencies(wing, discretization=Discretization(), count=None):
    """Natural frequencies [Hz], lowest first."""
    omega, _ = modes(GalerkinModel(wing, discretization))
    f = omega / (2 * np.pi)
    return f if count is None else f[:count]


def vibration_dataset(wing, discretization=Discretization(), count=5, eta=None):
    """Frequencies and mode shapes as an xarray Dataset (dims ``mode``, ``eta``).

    Each mode is scaled so that the larger of max|h|/b and max|theta| is 1, positive.
    """
    model = GalerkinModel(wing, discretization)
    omega, q = modes(model)
    count = min(count, omega.size)
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta, float)
    shapes = model.fields_at(q[:, :count].T, eta)
    b = wing.semichord
    size = np.stack([shapes["h"] / b, shapes["theta"]], axis=-1).reshape(count, -1)
    scale = size[np.arange(count), np.argmax(np.abs(size), axis=1)]
    units = {"h": "m", "theta": "rad", "f2": "rad", "g2": "rad m-1"}
    names = {"h": "plunge (up) mode shape", "theta": "twist (nose up) mode shape",
             "f2": "normal-rotation mode shape", "g2": "warping-measure mode shape"}
    ds = xr.Dataset(
        {name: (("mode", "eta"), shapes[name] / scale[:, None], {"units": units[name], "long_name": names[name]})
         for name in units},
        coords={"mode": ("mode", np.arange(1, count + 1), {"long_name": "mode number, by frequency"}),
                "eta": ("eta", eta, {"units": "1", "long_name": "spanwise station x2/l"})})
    ds["angular_frequency"] = ("mode", omega[:count], {"units": "rad s-1", "long_name": "natural circular frequency"})
    ds["frequency"] = ("mode", omega[:count] / (2 * np.pi), {"units": "Hz", "long_name": "natural frequency"})
    ds.attrs["semichord"] = float(b)
    return ds
