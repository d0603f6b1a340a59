r"""The U.S. Standard Atmosphere, 1976, below 84.852 km: temperature, pressure, density, speed of sound.

The standard is a table of layers in geopotential altitude :math:`H`, each with a constant
temperature gradient :math:`L` (:data:`LAYERS`); hydrostatic equilibrium of a perfect gas gives
the pressure in each layer from its base,

.. math::

    p = p_b \left(\frac{T}{T_b}\right)^{-g_0 / (R L)} \quad (L \ne 0), \qquad
    p = p_b \exp\left(-\frac{g_0 (H - H_b)}{R T_b}\right) \quad (L = 0),

with :math:`T = T_b + L (H - H_b)`, density :math:`\rho = p / (R T)` and speed of sound :math:`a = \sqrt{\gamma R T}`.
Below 84.852 km these are the ICAO standard atmosphere's too. ``altitude`` is
geopotential (what an altimeter set to 1013.25 hPa reads as pressure altitude); it
differs from geometric height :math:`z` by :math:`z - H = z^2 / (r_0 + z)`, 19 m at 11 km.

References
----------
U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562, U.S. Government Printing Office,
Washington D.C., 1976 (Table 4 and Eqs. 23, 33a, 33b, 42, 50).
"""
import numpy as np

#: sea-level temperature [K], pressure [Pa] and the standard's constants, g0 [m s-2],
#: R = R* / M0 [J kg-1 K-1] (8.31432 / 0.0289644), gamma [-]
T0, P0, G0, R, GAMMA = 288.15, 101325.0, 9.80665, 8.31432 / 0.0289644, 1.4
#: (base geopotential altitude [m], temperature gradient [K/m]) of each layer, to the top at 84.852 km
LAYERS = ((0.0, -0.0065), (11000.0, 0.0), (20000.0, 0.001), (32000.0, 0.0028),
          (47000.0, 0.0), (51000.0, -0.0028), (71000.0, -0.002))
#: the altitudes [m] the functions accept; the standard's table starts at -5 km, its layers end at 84.852 km
ALTITUDE_RANGE = (-5000.0, 84852.0)


def _bases():
    """Temperature [K] and pressure [Pa] at the base of every layer."""
    T, p, out = T0, P0, []
    for (h, lapse), (top, _) in zip(LAYERS, LAYERS[1:] + ((ALTITUDE_RANGE[1], 0.0),)):
        out.append((T, p))
        T_top = T + lapse * (top - h)
        p = p * (T_top / T) ** (-G0 / (R * lapse)) if lapse else p * np.exp(-G0 * (top - h) / (R * T))
        T = T_top
    return out


_BASES = _bases()


def standard_atmosphere(altitude):
    """Temperature, pressure, density and speed of sound of the 1976 standard atmosphere.

    Parameters
    ----------
    altitude : float or array_like
        Geopotential altitude H [m], in [−5000, 84852] (:data:`ALTITUDE_RANGE`); below sea
        level the troposphere's gradient is continued.

    Returns
    -------
    dict
        ``temperature`` [K], ``pressure`` [Pa], ``density`` [kg/m³] and ``speed_of_sound``
        [m/s]; floats for a float ``altitude``, arrays of its shape otherwise.

    Raises
    ------
    ValueError
        When an altitude is outside the range or not finite (``flow.altitude``).

    References
    ----------
    U.S. Standard Atmosphere, 1976 (NOAA, NASA and USAF), its layers below 84.852 km.
    """
    H = np.asarray(altitude, float)
    lo, hi = ALTITUDE_RANGE
    if not np.all(np.isfinite(H)) or np.any((H < lo) | (H > hi)):
        raise ValueError(f"flow.altitude: must be in [{lo:g}, {hi:g}] m (got {altitude!r})")
    layer = np.searchsorted([h for h, _ in LAYERS], H, side="right") - 1
    layer = np.maximum(layer, 0)  # below sea level: the troposphere's gradient continued
    base = np.array([h for h, _ in LAYERS])[layer]
    lapse = np.array([L for _, L in LAYERS])[layer]
    Tb, pb = (np.array(x)[layer] for x in zip(*_BASES))
    T = Tb + lapse * (H - base)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(lapse != 0, (T / Tb) ** (-G0 / (R * np.where(lapse != 0, lapse, 1.0))),
                         np.exp(-G0 * (H - base) / (R * Tb)))
    p = pb * ratio
    out = {"temperature": T, "pressure": p, "density": p / (R * T), "speed_of_sound": np.sqrt(GAMMA * R * T)}
    return {k: float(v) for k, v in out.items()} if np.ndim(altitude) == 0 else out


#: sea-level density [kg m-3] and speed of sound [m s-1] of the standard, the references of EAS and Mach
SEA_LEVEL_DENSITY = 1.225  # the standard's rho_0 as tabulated (p0 / (R T0) = 1.2249992)
#: sea-level speed of sound of the standard [m s-1], 340.294 m/s to the standard's digits
SEA_LEVEL_SPEED_OF_SOUND = standard_atmosphere(0.0)["speed_of_sound"]


def equivalent_airspeed(speed, density):
    """The equivalent airspeed V √(ρ / ρ₀) of a true airspeed.

    Parameters
    ----------
    speed : float or array_like
        True airspeed V [m/s].
    density : float or array_like
        Air density ρ [kg/m³].

    Returns
    -------
    float or numpy.ndarray
        Equivalent airspeed [m/s], ρ₀ = 1.225 kg/m³ the standard's sea-level density.
    """
    return speed * np.sqrt(density / SEA_LEVEL_DENSITY)
