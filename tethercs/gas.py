"""Lifting gas and ballonet: the body's mass properties at an altitude.

A ballonet aerostat keeps its hull full: the lifting gas, at the hull's internal pressure (the
ambient ISA pressure plus a superpressure) and its own temperature (the ambient plus a
superheat), fills the volume the gas law gives; a ballonet of air at the same pressure and the
ambient temperature fills the rest. Climbing, the gas expands and the ballonet blows air out; at
the pressure ceiling the ballonet is empty and the gas fills the hull. Above it the hull would
have to vent gas or burst: the model has no equilibrium there.

The total mass is the structure's, the gas's and the ballonet air's; the mass centre and the
inertia about it are the sums over the three parts (each part's own inertia, the gas and the
ballonet as bodies of given radii of gyration at their centroids, and the parallel-axis terms).
Positions of a gas body are given from a datum fixed in the hull (body axes, x forward, z down);
:class:`MassProperties` returns them from the mass centre of the moment, as the fixed-mass body
states them.

The gas mass is constant; the ballonet air follows the altitude in the statics. In the dynamics
the mass properties of the equilibrium are held (blowers and valves are slow against the
oscillations): no term for the ballonet's air exchange.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .atmosphere import ISA_CEILING, isa_pressure, isa_temperature
from .errors import EquilibriumError

__all__ = ["MassProperties", "GasState", "GAS_CONSTANTS", "AIR_GAS_CONSTANT",
           "gas_constant", "gas_mass", "gas_state", "pressure_ceiling", "mass_properties"]

R_UNIVERSAL = 8.314462618  # molar gas constant [J/(mol K)] (CODATA 2018, exact)
# specific gas constants R/M [J/(kg K)]: helium 4.002602 g/mol, hydrogen H2 2.01588 g/mol
GAS_CONSTANTS = {"helium": R_UNIVERSAL / 4.002602e-3, "hydrogen": R_UNIVERSAL / 2.01588e-3}
AIR_GAS_CONSTANT = 287.05287  #: dry air, as the ISA [J/(kg K)]
_LOWEST = -5000.0  # lowest altitude of the standard atmosphere [m]


@dataclass(frozen=True)
class GasState:
    """The lifting gas and the ballonet at one altitude (SI).

    Attributes
    ----------
    altitude : float
        Altitude above sea level [m].
    pressure : float
        Pressure inside the hull, ambient plus superpressure [Pa].
    temperature : float
        Temperature of the lifting gas, ambient plus superheat [K].
    gas_mass, gas_volume : float
        Mass [kg] and volume [m^3] of the lifting gas.
    ballonet_mass, ballonet_volume : float
        Mass [kg] and volume [m^3] of the ballonet air (at the hull pressure and the ambient
        temperature).
    ballonet_fill : float
        Ballonet volume as a fraction of the hull volume (0 at the pressure ceiling).
    pressure_ceiling : float
        Altitude at which the ballonet is empty [m] (inf when above the standard atmosphere).
    """

    altitude: float
    pressure: float
    temperature: float
    gas_mass: float
    gas_volume: float
    ballonet_mass: float
    ballonet_volume: float
    ballonet_fill: float
    pressure_ceiling: float


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Mass, mass centre and inertia of a body, with its positions from the mass centre.

    Attributes
    ----------
    mass : float
        Total mass [kg].
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the mass centre in body axes [kg m^2].
    attachment, center_of_buoyancy : ndarray, shape (3,)
        The attachment point and the centre of buoyancy from the mass centre, body axes [m].
    center : ndarray, shape (3,)
        The mass centre from the body's datum [m] (zero for a body without gas, whose
        positions are from its mass centre).
    gas : GasState or None
        The lifting gas and ballonet (None for a body without gas).
    """

    mass: float
    inertia: np.ndarray
    attachment: np.ndarray
    center_of_buoyancy: np.ndarray
    center: np.ndarray
    gas: GasState | None = None

    @property
    def pressure_ceiling(self):
        """Altitude of the pressure ceiling [m], or None for a body without gas."""
        return None if self.gas is None else self.gas.pressure_ceiling

    @property
    def ballonet_fill(self):
        """Ballonet volume / hull volume, or None for a body without gas."""
        return None if self.gas is None else self.gas.ballonet_fill


def gas_constant(gas):
    """Specific gas constant of the lifting gas [J/(kg K)]."""
    return gas.gas_constant if gas.gas == "custom" else GAS_CONSTANTS[gas.gas]


def _inside(gas, altitude):
    """Internal pressure [Pa] and gas temperature [K] at ``altitude`` [m] (ISA)."""
    return (float(isa_pressure(altitude)) + gas.superpressure,
            float(isa_temperature(altitude)) + gas.superheat)


def gas_mass(gas, hull_volume):
    """Mass of the lifting gas [kg]: as given, or the fill fraction at the launch altitude."""
    if gas.mass is not None:
        return gas.mass
    pressure, temperature = _inside(gas, gas.launch_altitude)
    return gas.fill_fraction * hull_volume * pressure / (gas_constant(gas) * temperature)


def _gas_volume(gas, mass, altitude):
    pressure, temperature = _inside(gas, altitude)
    return mass * gas_constant(gas) * temperature / pressure


def pressure_ceiling(gas, hull_volume):
    """Altitude [m] at which the gas fills the hull (the ballonet is empty).

    ``inf`` when the gas does not fill the hull below the standard atmosphere's top, -inf when
    it overfills it even at its bottom (-5 km).
    """
    mass = gas_mass(gas, hull_volume)

    def excess(altitude):
        return _gas_volume(gas, mass, altitude) / hull_volume - 1.0

    if excess(ISA_CEILING) < 0.0:
        return math.inf
    if excess(_LOWEST) > 0.0:
        return -math.inf
    return brentq(excess, _LOWEST, ISA_CEILING, xtol=1e-9, rtol=4 * np.finfo(float).eps)


def gas_state(gas, hull_volume, altitude, ceiling=None, *, clamp=False):
    """The lifting gas and the ballonet at ``altitude`` [m].

    Parameters
    ----------
    gas : tethercs.Gas
    hull_volume : float
        Hull volume [m^3].
    altitude : float
        Altitude above sea level [m].
    ceiling : float, optional
        The pressure ceiling, if known.
    clamp : bool
        Above the ceiling, give the empty ballonet (for solvers that aim across it) instead of
        raising.

    Raises
    ------
    EquilibriumError
        Above the pressure ceiling (unless ``clamp``).
    """
    ceiling = pressure_ceiling(gas, hull_volume) if ceiling is None else ceiling
    mass = gas_mass(gas, hull_volume)
    pressure, temperature = _inside(gas, altitude)
    volume = mass * gas_constant(gas) * temperature / pressure
    if volume > hull_volume and not clamp:
        raise EquilibriumError(
            f"no equilibrium: the body at {altitude:.1f} m altitude is above its pressure "
            f"ceiling at {ceiling:.1f} m: the ballonet is empty (the lifting gas would need "
            f"{volume:.6g} m^3, the hull holds {hull_volume:.6g} m^3)")
    volume = min(volume, hull_volume)
    ballonet = hull_volume - volume
    air_temperature = temperature - gas.superheat
    air = ballonet * pressure / (AIR_GAS_CONSTANT * air_temperature)
    return GasState(float(altitude), pressure, temperature, mass, volume, air, ballonet,
                    ballonet / hull_volume, ceiling)


def fixed_mass_properties(body):
    """The mass properties of a body without gas: its own fields."""
    return MassProperties(body.mass, body.inertia.tensor(), body.attachment.vector(),
                          body.center_of_buoyancy.vector(), np.zeros(3))


def _point_inertia(mass, radii):
    return mass * np.diag(np.asarray(radii, dtype=float) ** 2)


def combine(parts):
    """Mass, mass centre and inertia about it of rigid parts ``(mass, centre, inertia)``.

    Each part's inertia is about its own centre; the parallel-axis theorem moves it to the
    common mass centre: ``I += m (|d|^2 E - d d^T)``.
    """
    mass = sum(m for m, _, _ in parts)
    center = sum(m * np.asarray(c, dtype=float) for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, own in parts:
        d = np.asarray(c, dtype=float) - center
        inertia += own + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, center, inertia


def mass_properties(body, altitude, *, clamp=False):
    """Mass properties of a body with a ``gas`` section at ``altitude`` [m].

    The structure (``body.mass``, ``body.inertia`` about ``gas.structure_center``), the lifting
    gas and the ballonet air; positions of the result are from the mass centre.
    """
    gas = body.gas
    state = gas_state(gas, body.volume, altitude, gas.ceiling(body.volume), clamp=clamp)
    parts = [(body.mass, gas.structure_center.vector(), body.inertia.tensor()),
             (state.gas_mass, gas.gas_center.vector(),
              _point_inertia(state.gas_mass, gas.gas_gyration.vector())),
             (state.ballonet_mass, gas.ballonet_center.vector(),
              _point_inertia(state.ballonet_mass, gas.ballonet_gyration.vector()))]
    mass, center, inertia = combine(parts)
    return MassProperties(mass, inertia, body.attachment.vector() - center,
                          body.center_of_buoyancy.vector() - center, center, state)
