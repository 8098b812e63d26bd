"""The ISA against the published tables of the U.S. Standard Atmosphere, 1976 (Table I,
geometric altitudes), which the ICAO standard atmosphere equals below 32 km."""

import numpy as np
import pytest

from tethercs.atmosphere import ISA_CEILING, isa_density, isa_pressure, isa_temperature
from tethercs.errors import EquilibriumError

# geometric altitude [m], density [kg/m^3] as printed (5 significant figures)
DENSITY_TABLE = [
    (0.0, 1.2250),
    (1000.0, 1.1117),
    (3000.0, 0.90925),
    (5000.0, 0.73643),
    (11000.0, 0.36480),
    (15000.0, 0.19476),
    (20000.0, 0.088910),
]
# geometric altitude [m], temperature [K] as printed
TEMPERATURE_TABLE = [(0.0, 288.150), (5000.0, 255.676), (11000.0, 216.774), (15000.0, 216.650),
                     (20000.0, 216.650)]
# The table rounds to 5 significant figures: up to 5e-5 relative for a leading digit 1.
TABLE_RTOL = 5e-5


@pytest.mark.parametrize("altitude, density", DENSITY_TABLE)
def test_density_matches_the_1976_table(altitude, density):
    assert isa_density(altitude) == pytest.approx(density, rel=TABLE_RTOL)


@pytest.mark.parametrize("altitude, temperature", TEMPERATURE_TABLE)
def test_temperature_matches_the_1976_table(altitude, temperature):
    # printed to 1 mK; 11 km geometric is still below the tropopause (10.98 km geopotential)
    assert isa_temperature(altitude) == pytest.approx(temperature, abs=5e-4)


def test_sea_level_is_the_defining_state():
    assert isa_pressure(0.0) == 101325.0
    assert isa_temperature(0.0) == 288.15


def test_density_is_vectorised_over_altitude():
    altitudes = np.array([z for z, _ in DENSITY_TABLE])
    expected = np.array([d for _, d in DENSITY_TABLE])
    np.testing.assert_allclose(isa_density(altitudes), expected, rtol=TABLE_RTOL)
    assert isinstance(isa_density(1000.0), float)


@pytest.mark.parametrize("altitude", [ISA_CEILING + 1.0, -6000.0, float("nan")])
def test_outside_the_modelled_atmosphere_is_an_error(altitude):
    with pytest.raises(EquilibriumError, match="standard atmosphere"):
        isa_density(altitude)


def test_one_altitude_gives_the_density_of_the_array_path():
    # a float takes a math-function path (the trim and the shooting's guess call it often)
    altitudes = np.linspace(-5000.0, ISA_CEILING, 2001)
    one_at_a_time = np.array([isa_density(float(z)) for z in altitudes])
    np.testing.assert_allclose(one_at_a_time, isa_density(altitudes), rtol=1e-15, atol=0)
    assert isinstance(isa_density(1000.0), float)
