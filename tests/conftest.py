"""Shared fixtures: the packaged DeLaurier case, and one HTML report of it built through the
API and one through the command line."""

import contextlib
import io
from importlib import resources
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


@pytest.fixture(scope="session")
def cli_report(tmp_path_factory):
    """One ``tethercs report`` run (in-process) of the paper case renamed to a name that
    mathtext cannot parse, over a 2 x 1 map (10 to 40 ft/s at 4000 ft), for the tests that
    read the command's report.

    Attributes: ``code``, ``out`` and ``err`` (the command's exit code, stdout and stderr),
    ``page`` (the report's text) and ``name`` (the case's).
    """
    from tethercs.cli import main

    name = r"$\frac{a}{$"  # unbalanced
    text = resources.files("tethercs.cases").joinpath("delaurier1972.toml").read_text(
        encoding="utf-8").replace('name = "delaurier1972"', f"name = '{name}'", 1)
    root = tmp_path_factory.mktemp("cli-report")
    case = root / "case.toml"
    case.write_text(text, encoding="utf-8")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["report", str(case), "-o", str(root / "r"), "--wind", "10:40:2 ft/s",
                     "--length", "4000:4000:1 ft"])
    page = (root / "r" / "report.html").read_text(encoding="utf-8") if code == 0 else ""
    return SimpleNamespace(code=code, out=out.getvalue(), err=err.getvalue(), page=page,
                           name=name)
