"""Shared fixtures: small analytic systems, the packaged DeLaurier case and one HTML report."""

from types import SimpleNamespace

import pytest

import tethercs as tc


@pytest.fixture(scope="session")
def delaurier():
    """The packaged DeLaurier (1972) case: L = 4000 ft, U = 20 ft/s."""
    return tc.load_case("delaurier1972")




@pytest.fixture(scope="session")
def hostile_report(delaurier, tmp_path_factory):
    """One HTML report of the paper case over a 3 x 2 map, with markup in its name (a script
    last) and its description (an attribute breaker, quotes, a tag), for the tests that read
    a report: building one takes most of a report test's time.

    Attributes: ``root`` (its directory's parent, holding nothing else), ``path``, ``page``
    (its text), ``name`` and ``description`` (the case's).
    """
    from tethercs.report import report

    ft = 0.3048
    name = "<b>co</b> & <script>alert(1)</script>"
    description = '"><img src=x onerror=alert(1)> "quoted" <i>text</i>'
    case = delaurier.replace({"name": name, "description": description})
    root = tmp_path_factory.mktemp("reports")
    path = report(case, root / "out", wind_speed=[10 * ft, 30 * ft, 50 * ft],
                  cable_length=[3000 * ft, 4000 * ft])
    return SimpleNamespace(root=root, path=path, page=path.read_text(encoding="utf-8"),
                           name=name, description=description)
