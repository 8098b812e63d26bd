"""Shared fixtures: small analytic systems and the packaged DeLaurier case."""

import pytest

import tethercs as tc


@pytest.fixture(scope="session")
def delaurier():
    """The packaged DeLaurier (1972) case: L = 4000 ft, U = 20 ft/s."""
    return tc.load_case("delaurier1972")


