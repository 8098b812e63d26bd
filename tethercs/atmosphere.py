"""The fluid: density models (the ICAO/ISO standard atmosphere (ISA) to 20 km, constant fluids),
their vertical gradients, and wind profiles.

The ISA is the 1976 US/ICAO standard: a troposphere with a lapse rate of 6.5 K/km to the
tropopause at 11 km geopotential, then an isothermal lower stratosphere at 216.65 K to 20 km.
Altitudes are geometric; they are converted to geopotential altitude with the Earth radius of the
standard, as the published tables do.
"""

import bisect
import math

import numpy as np

from .errors import CaseError, EquilibriumError

__all__ = ["isa_density", "isa_density_gradient", "isa_temperature", "isa_pressure",
           "WindProfile", "WIND_PROFILES", "AIR_SEA_LEVEL", "FRESH_WATER", "SEA_WATER",
           "ISA_CEILING"]

AIR_SEA_LEVEL = 1.225  #: ISA sea-level density [kg/m^3]
FRESH_WATER = 998.2  #: fresh water at 20 C [kg/m^3]
SEA_WATER = 1025.0  #: typical sea water [kg/m^3]
ISA_CEILING = 20000.0  #: top of the modelled atmosphere, geometric altitude [m]

_R = 287.05287  # specific gas constant of dry air [J/(kg K)]
_G0 = 9.80665
_EARTH_RADIUS = 6356766.0  # [m], of the standard's geopotential
_T0, _P0, _LAPSE = 288.15, 101325.0, 0.0065
_H_TROPOPAUSE = 11000.0
_T11 = _T0 - _LAPSE * _H_TROPOPAUSE
_P11 = _P0 * (_T11 / _T0) ** (_G0 / (_R * _LAPSE))


def _geopotential(altitude):
    h = np.asarray(altitude, dtype=float)
    if np.any(h < -5000.0) or np.any(h > ISA_CEILING) or not np.all(np.isfinite(h)):
        bad = h[(h < -5000.0) | (h > ISA_CEILING) | ~np.isfinite(h)].flat[0]
        raise EquilibriumError(
            f"altitude {bad:.1f} m is outside the standard atmosphere's range "
            f"(-5000 m to {ISA_CEILING:.0f} m)")
    return _EARTH_RADIUS * h / (_EARTH_RADIUS + h)


def isa_temperature(altitude):
    """ISA temperature [K] at geometric ``altitude`` [m]."""
    H = _geopotential(altitude)
    return np.where(H < _H_TROPOPAUSE, _T0 - _LAPSE * H, _T11)


def isa_pressure(altitude):
    """ISA pressure [Pa] at geometric ``altitude`` [m]."""
    return _pressure(_geopotential(altitude))


def _pressure(H):
    tropo = _P0 * (np.maximum(_T0 - _LAPSE * H, _T11) / _T0) ** (_G0 / (_R * _LAPSE))
    below = H < _H_TROPOPAUSE
    if np.all(below):  # the troposphere alone (the usual case): no stratosphere to evaluate
        return tropo
    strato = _P11 * np.exp(-_G0 * (H - _H_TROPOPAUSE) / (_R * _T11))
    return np.where(below, tropo, strato)


def isa_density(altitude):
    """ISA density [kg/m^3] at geometric ``altitude`` [m] (scalar or array).

    Raises
    ------
    EquilibriumError
        Outside -5 km to 20 km.
    """
    if isinstance(altitude, float) and -5000.0 <= altitude <= ISA_CEILING:
        return _scalar_density(altitude)
    H = _geopotential(altitude)  # once for the pressure and the temperature
    temperature = np.where(H < _H_TROPOPAUSE, _T0 - _LAPSE * H, _T11)
    out = _pressure(H) / (_R * temperature)
    return out if np.ndim(out) else float(out)


def _scalar_density(altitude):
    """isa_density of one float with math functions (the shooting and the trim ask for one
    altitude at a time; numpy's overhead is most of such a call)."""
    H = _EARTH_RADIUS * altitude / (_EARTH_RADIUS + altitude)
    if H < _H_TROPOPAUSE:
        temperature = _T0 - _LAPSE * H
        pressure = _P0 * (max(temperature, _T11) / _T0) ** (_G0 / (_R * _LAPSE))
    else:
        temperature = _T11
        pressure = _P11 * math.exp(-_G0 * (H - _H_TROPOPAUSE) / (_R * _T11))
    return pressure / (_R * temperature)


def isa_density_gradient(altitude):
    """d rho/dz of the ISA [kg/m^4] at geometric ``altitude`` [m] (scalar or array).

    From rho = p/(R T) with the hydrostatic dp/dH = -rho g0 and dT/dH = -lapse (0 in the
    stratosphere): d rho/dH = -rho (g0/R + dT/dH)/T, times dH/dz = (r/(r + z))^2 for the
    geometric altitude z. At the tropopause the gradient jumps (the lapse rate does); the
    troposphere's value is taken at it.

    Raises
    ------
    EquilibriumError
        Outside -5 km to 20 km.
    """
    H = _geopotential(altitude)
    z = np.asarray(altitude, dtype=float)
    lapse = np.where(H <= _H_TROPOPAUSE, _LAPSE, 0.0)
    temperature = np.where(H <= _H_TROPOPAUSE, _T0 - _LAPSE * H, _T11)
    density = isa_pressure(altitude) / (_R * temperature)
    out = -density * (_G0 / _R - lapse) / temperature * (_EARTH_RADIUS / (_EARTH_RADIUS + z))**2
    return out if np.ndim(out) else float(out)


WIND_PROFILES = ("uniform", "power", "logarithmic", "table")
"""Names of the wind profiles of :class:`WindProfile`."""


class WindProfile:
    """Wind speed U(z) and shear dU/dz against the height z above the ground.

    Every profile is scaled by its reference speed ``speed`` = U(reference height), so that
    changing the one wind speed of a case scales the whole profile:

    - ``"uniform"``: U = speed at every height;
    - ``"power"``: U = speed (z/z_ref)^alpha (zero at the ground);
    - ``"logarithmic"``: U = speed ln(z/z0)/ln(z_ref/z0), the neutral surface layer
      (u*/kappa) ln(z/z0) with u* fixed by the reference speed; zero below z0;
    - ``"table"``: a monotone cubic (PCHIP) through the table's (height, speed) points, scaled
      by speed/U_table(z_ref); dU/dz is continuous and the interpolant never overshoots.

    Parameters
    ----------
    kind : {"uniform", "power", "logarithmic", "table"}
    speed : float
        U at ``reference_height`` [m/s].
    reference_height : float
        [m] above the ground.
    exponent : float
        alpha of the power law.
    roughness_length : float
        z0 of the logarithmic profile [m].
    heights, speeds : sequence of float
        The table [m], [m/s].
    """

    def __init__(self, kind="uniform", speed=0.0, reference_height=10.0, exponent=1 / 7,
                 roughness_length=0.03, heights=None, speeds=None):
        if kind not in WIND_PROFILES:
            raise CaseError("environment.wind_profile", kind,
                            "one of " + ", ".join(repr(k) for k in WIND_PROFILES))
        self.kind, self.speed = kind, float(speed)
        self.reference_height = float(reference_height)
        self.exponent, self.roughness_length = float(exponent), float(roughness_length)
        self._table = None
        if kind == "table":
            from scipy.interpolate import PchipInterpolator

            self.heights = np.asarray(heights, dtype=float)
            self._table = PchipInterpolator(self.heights, np.asarray(speeds, dtype=float),
                                            extrapolate=False)
            self._breaks = self._table.x.tolist()
            self._top = self._breaks[-1]
            self._cubics = [tuple(self._table.c[:, i].tolist())
                            for i in range(self._table.c.shape[1])]
            reference = float(self._table(self.reference_height))
            self._factor = self.speed / reference if reference > 0 else 0.0
        elif kind == "logarithmic":
            self._factor = self.speed / math.log(self.reference_height / self.roughness_length)
        elif kind == "power":
            self._factor = self.speed / self.reference_height**self.exponent

    def table_speed(self, z):
        """The table's own (unscaled) speed at height ``z`` [m/s]."""
        return float(self._table(z))

    @property
    def is_uniform(self):
        """True for the uniform profile (no shear anywhere)."""
        return self.kind == "uniform"

    @property
    def knots(self):
        """Heights above the ground [m] where U(z) is less smooth than elsewhere: a table's
        points (its cubics join with a jump of d2U/dz2) and the logarithmic profile's
        roughness length (below it, no wind)."""
        if self.kind == "table":
            return tuple(self._breaks)
        return (self.roughness_length,) if self.kind == "logarithmic" else ()

    @property
    def singular_height(self):
        """Height above the ground [m] where the shear of a power or logarithmic profile grows
        without bound (0, or the roughness length), or None for a smooth profile."""
        return {"power": 0.0, "logarithmic": self.roughness_length}.get(self.kind)

    def covers(self, lo, hi):
        """Whether heights [lo, hi] lie where the profile is defined (the table's range)."""
        if self.kind != "table":
            return lo >= 0.0 or self.kind == "uniform"
        return self.heights[0] <= lo and hi <= self.heights[-1]

    def scalar(self, z):
        """U at one height, with plain floats (what the cable integrator calls per stage)."""
        kind = self.kind
        if kind == "uniform":
            return self.speed
        if kind == "power":
            return self._factor * z**self.exponent if z > 0.0 else 0.0
        if kind == "logarithmic":
            return self._factor * math.log(z / self.roughness_length) \
                if z > self.roughness_length else 0.0
        breaks = self._breaks
        z = min(max(z, breaks[0]), self._top)
        i = min(max(bisect.bisect_right(breaks, z) - 1, 0), len(self._cubics) - 1)
        x, (c3, c2, c1, c0) = z - breaks[i], self._cubics[i]
        return self._factor * (((c3 * x + c2) * x + c1) * x + c0)

    def scalar_with_shear(self, z):
        """U and dU/dz at one height, with plain floats (the cable's variational equation)."""
        kind = self.kind
        if kind == "uniform":
            return self.speed, 0.0
        if kind == "power":
            if not z > 0.0:
                return 0.0, 0.0
            u = self._factor * z**self.exponent
            return u, self.exponent * u / z
        if kind == "logarithmic":
            return (self._factor * math.log(z / self.roughness_length), self._factor / z) \
                if z > self.roughness_length else (0.0, 0.0)
        breaks = self._breaks
        inside = breaks[0] <= z <= self._top
        z = min(max(z, breaks[0]), self._top)
        i = min(max(bisect.bisect_right(breaks, z) - 1, 0), len(self._cubics) - 1)
        x, (c3, c2, c1, c0) = z - breaks[i], self._cubics[i]
        shear = self._factor * ((3.0 * c3 * x + 2.0 * c2) * x + c1) if inside else 0.0
        return self._factor * (((c3 * x + c2) * x + c1) * x + c0), shear

    def scalar_function(self, shear=False):
        """A function of one height [m] giving U (or ``(U, dU/dz)`` with ``shear``), the values
        of :meth:`scalar` / :meth:`scalar_with_shear` (a cable integration calls it a few
        hundred times). For a table it keeps the cubic piece it used last: an integrator walks
        the heights monotonically, so that the lookup is rarely needed."""
        if self.kind != "table":
            return self.scalar_with_shear if shear else self.scalar
        breaks, cubics, factor, bottom, top = (self._breaks, self._cubics, self._factor,
                                               self._breaks[0], self._top)
        edges = breaks[1:-1] + [math.inf]  # the last piece extends to the clamped top
        pieces = [(lo, hi) + c for lo, hi, c in zip(breaks, edges, cubics)]
        last = [pieces[0]]

        def piece(z):
            lo, hi, c3, c2, c1, c0 = p = last[0]
            if not lo <= z < hi:
                p = pieces[min(max(bisect.bisect_right(breaks, z) - 1, 0), len(pieces) - 1)]
                last[0] = p
            return p

        def speed(z):
            z = min(max(z, bottom), top)
            lo, _, c3, c2, c1, c0 = piece(z)
            x = z - lo
            return factor * (((c3 * x + c2) * x + c1) * x + c0)

        def speed_and_shear(z):
            inside = bottom <= z <= top
            z = min(max(z, bottom), top)
            lo, _, c3, c2, c1, c0 = piece(z)
            x = z - lo
            gradient = factor * ((3.0 * c3 * x + 2.0 * c2) * x + c1) if inside else 0.0
            return factor * (((c3 * x + c2) * x + c1) * x + c0), gradient

        return speed_and_shear if shear else speed

    def __call__(self, z):
        """U [m/s] at heights ``z`` above the ground [m] (array)."""
        return self._evaluate(z, 0)

    def shear(self, z):
        """dU/dz [1/s] at heights ``z`` above the ground [m] (array)."""
        return self._evaluate(z, 1)

    def _evaluate(self, z, nu):
        z = np.asarray(z, dtype=float)
        if self.kind == "uniform":
            return np.full(z.shape, self.speed if nu == 0 else 0.0)
        if self.kind == "table":
            inside = np.clip(z, self.heights[0], self.heights[-1])
            return self._factor * self._table(inside, nu)
        if self.kind == "power":
            a, positive = self.exponent, z > 0.0
            safe = np.where(positive, z, 1.0)
            value = self._factor * safe**a if nu == 0 else self._factor * a * safe**(a - 1.0)
            return np.where(positive, value, 0.0)
        above = z > self.roughness_length
        safe = np.where(above, z, 2.0 * self.roughness_length)
        value = (self._factor * np.log(safe / self.roughness_length) if nu == 0
                 else self._factor / safe)
        return np.where(above, value, 0.0)
