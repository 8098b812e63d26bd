"""Shared checks of a discretised model's roots against the exact theory's."""

import numpy as np


def nearest(values, targets):
    """For each target, the value nearest to it."""
    return np.array([values[np.argmin(np.abs(values - t))] for t in targets])


def slowest_oscillatory(rs, count=3):
    """The ``count`` oscillatory roots of a root set nearest the origin (upper half plane)."""
    exact = rs.roots[rs.roots.imag > 1e-6]
    return exact[np.argsort(np.abs(exact))][:count]


def assert_extrapolates_to(coarse, fine, exact, *, fine_bar=None, bar=2e-5):
    """Eigenvalues of a second-order model at N and 2N links, extrapolated in N^2, within
    ``bar`` (relative) of the exact roots; ``fine_bar`` bounds the 2N model alone (it must
    be second-order close, not only extrapolate close)."""
    coarse, fine = nearest(coarse, exact), nearest(fine, exact)
    if fine_bar is not None:
        assert np.all(np.abs(fine / exact - 1.0) < fine_bar)
    extrapolated = (4.0 * fine - coarse) / 3.0
    np.testing.assert_array_less(np.abs(extrapolated / exact - 1.0), bar)
