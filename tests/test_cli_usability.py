"""What users meet around the results: figures that pyplot shows, case names drawn as plain
text, units printed and parsed by one rule, progress bars, warnings kept out of errors, and
negative numbers in exponent form."""

import re
import warnings

import matplotlib
import numpy as np
import pytest
from cli_helpers import SMALL_CASE, one_line_error, run, write_case

import tethercs as tc
import tethercs.cli as cli
from tethercs.errors import CaseError

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FT = 0.3048
MATHTEXT_NAME = r"$\frac{a}{$"  # unbalanced: mathtext cannot parse it


@pytest.fixture
def pyplot_clean():
    plt.close("all")
    yield
    plt.close("all")


def _small_case(tmp_path, name="small"):
    text = SMALL_CASE.format(mass=20.0).replace('name = "small"', f"name = '{name}'")
    return write_case(tmp_path, text)


# -- figures: registered with pyplot, returned, or drawn on the axes given -------------------

def test_every_plot_draws_on_a_pyplot_figure(pyplot_clean, tmp_path):
    system = tc.load_case(_small_case(tmp_path))
    eq_ax = system.equilibrium().plot()
    rs_ax = tc.roots(system, "lateral").plot(grid=30)
    m = tc.stability_map(system, wind_speed=[0.0, 1.0], cable_length=[100.0, 120.0],
                         progress=False)
    map_axes = m.plot("stability")
    freq_ax = m.plot("frequency", "lateral")
    figures = [eq_ax.figure, rs_ax.figure, map_axes[0].figure, freq_ax.figure]
    assert len({id(f) for f in figures}) == 4
    assert sorted(plt.get_fignums()) == sorted(f.number for f in figures)
    assert all(plt.figure(f.number) is f for f in figures)  # pyplot manages each one


def test_axes_given_are_used_and_no_figure_is_made(pyplot_clean, tmp_path):
    from matplotlib.figure import Figure

    system = tc.load_case(_small_case(tmp_path))
    m = tc.stability_map(system, wind_speed=[0.0, 1.0], cable_length=[100.0, 120.0],
                         progress=False)
    fig = Figure()
    ax = fig.add_subplot()
    assert m.plot("stability", "lateral", ax=ax) is ax
    assert system.equilibrium().plot(ax=ax) is ax
    assert plt.get_fignums() == []


# -- case names are plain text in figures ----------------------------------------------------

def test_a_mathtext_breaking_name_draws_as_text(pyplot_clean, tmp_path):
    system = tc.load_case(_small_case(tmp_path, MATHTEXT_NAME))
    assert system.name == MATHTEXT_NAME
    ax = system.equilibrium().plot()
    ax.figure.canvas.draw()  # mathtext would raise ValueError here
    assert ax.get_title().startswith(MATHTEXT_NAME.replace("$", r"\$"))


def test_mathtext_name_in_plot_and_report_commands(capsys, tmp_path, cli_report):
    case = _small_case(tmp_path, MATHTEXT_NAME)
    code, _, err = run(capsys, "equilibrium", case, "--plot", str(tmp_path / "eq.png"))
    assert code == 0, err
    # the shared ``report`` run (conftest): the paper case under this name, every figure
    assert cli_report.name == MATHTEXT_NAME
    assert cli_report.code == 0, cli_report.err
    page = cli_report.page
    assert r"$\frac{a}{$" in page and page.count("data:image/png;base64,") >= 5


# -- units: plain numbers are SI, units accepted and printed ----------------------------------

def test_gust_and_times_take_units(capsys, tmp_path):
    out_csv = tmp_path / "sim.csv"
    code, out, err = run(capsys, "simulate", _small_case(tmp_path), "--gust", "0",
                         f"{1 / FT} ft/s", "0", "--rise", "0.5 s", "--duration", "0.05 min",
                         "--elements", "3", "-o", str(out_csv))
    assert code == 0, err
    with out_csv.open() as handle:
        header = handle.readline().strip().split(",")
    times = np.loadtxt(out_csv, delimiter=",", skiprows=1)[:, 0]
    assert header[0] == "t [s]" and times[-1] == pytest.approx(3.0, rel=1e-12)
    assert re.search(r"^tension_A\s+final\s+\S+ N$", out, re.M)


def test_bad_gust_unit_is_one_line(capsys):
    message = one_line_error(*run(capsys, "simulate", "delaurier1972", "--gust", "0", "3 kg",
                                  "0", "-o", "x.png")[::2])
    assert "--gust" in message and "'3 kg'" in message


def test_map_failure_point_is_printed_with_units():
    from tethercs.report import point_text
    from tethercs.sweep import SweepResult

    fake = SweepResult(name="us", parameters=("environment.wind_speed", "cable.length"),
                       units=("m/s", "m"), coords=(np.array([20 * FT]), np.array([1000 * FT])),
                       planes=(), data={}, display_units="US")
    assert point_text({"environment.wind_speed": 20 * FT, "cable.length": 1000 * FT},
                      fake) == ("environment.wind_speed = 6.096 m/s (20 ft/s), "
                                "cable.length = 304.8 m (1000 ft)")


def test_help_states_the_units_rule(capsys):
    for argv in (["--help"], ["map", "--help"], ["simulate", "--help"]):
        code, out, _ = run(capsys, *argv)
        assert code == 0
        assert "a plain number is SI" in " ".join(out.split())


# -- command-line parsing and errors ---------------------------------------------------------

def test_region_takes_negative_numbers_in_exponent_form():
    args = cli.build_parser().parse_args(["roots", "x", "--region", "-1e-3", "1E-3", "-2.5e+1",
                                          "-.5e1"])
    assert args.region == ["-1e-3", "1E-3", "-2.5e+1", "-.5e1"]
    args = cli.build_parser().parse_args(["roots", "x", "--region", "-1e-3", "1e-3", "0", "1"])
    assert cli.parse_region(args.region) == (-1e-3, 1e-3, 0.0, 1.0)


def test_region_with_exponent_negatives_runs(capsys, tmp_path):
    code, out, err = run(capsys, "roots", _small_case(tmp_path), "--plane", "lateral",
                         "--region", "-1e-1", "1e-3", "-1e-3", "1")
    assert code == 0, err
    assert "usage" not in err


def test_warnings_do_not_precede_the_error_line(capsys, monkeypatch):
    def noisy(*args, **kwargs):
        np.exp(np.array([1e5]))  # RuntimeWarning: overflow
        warnings.warn("something numeric", RuntimeWarning)
        raise CaseError("cable.length", -1.0, "a finite number > 0 [m]")

    monkeypatch.setattr(cli, "load_system", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        one_line_error(*run(capsys, "equilibrium", "delaurier1972")[::2])


# -- progress ----------------------------------------------------------------------------------

@pytest.mark.parametrize("tty, quiet, shown", [(True, False, True), (True, True, False),
                                                (False, False, False)])
def test_progress_only_on_a_terminal_and_not_with_quiet(capsys, tmp_path, monkeypatch, tty,
                                                         quiet, shown):
    monkeypatch.setattr(cli, "show_progress", lambda args: tty and not args.quiet)
    argv = ["map", _small_case(tmp_path), "--wind", "0:1:2", "--length", "100:100:1", "-o",
            str(tmp_path / "m.npz")] + (["--quiet"] if quiet else [])
    code, _, err = run(capsys, *argv)
    assert code == 0
    assert ("2/2" in err) is shown  # the bar stays when done: its final count is there
    if not shown:
        assert err == ""


def test_show_progress_needs_a_terminal(monkeypatch):
    args = cli.build_parser().parse_args(["map", "x"])
    monkeypatch.setattr(cli.sys.stderr, "isatty", lambda: False, raising=False)
    assert not cli.show_progress(args)
