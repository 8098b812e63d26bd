"""The figure functions of the plotting modules that commands and the report call: each draws
on a new pyplot figure without ``fig`` (so Jupyter shows it) and on the figure given with it,
making no pyplot figure then."""

import control
import matplotlib
import numpy as np
import pytest
from cli_helpers import SMALL_CASE, write_case

import tethercs as tc
from tethercs.mapplot import plot_equilibrium_maps, plot_maps
from tethercs.plot import plot_fluid_profile
from tethercs.responseplot import plot_bode, plot_gust_bode, plot_nyquist, plot_simulation
from tethercs.signals import NONLINEAR_OUTPUTS

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

NAME = r"$\frac{a}{$"  # mathtext cannot parse it: drawn as plain text


@pytest.fixture
def pyplot_clean():
    plt.close("all")
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    return tc.load_case(write_case(tmp_path_factory.mktemp("case"),
                                   SMALL_CASE.format(mass=20.0)))


@pytest.fixture(scope="module")
def sweep(system):
    return tc.stability_map(system, wind_speed=[0.0, 1.0], cable_length=[100.0, 120.0],
                            progress=False)


def _response():
    return control.frd(control.tf([1.0], [1.0, 0.2, 1.0]), np.logspace(-1, 1, 50))


def _drawings(system, sweep):
    t = np.linspace(0.0, 1.0, 5)
    y = np.outer(t, np.arange(len(NONLINEAR_OUTPUTS)))
    return {
        "bode": lambda fig: plot_bode(_response(), NAME, "m per m/s", fig=fig),
        "nyquist": lambda fig: plot_nyquist(_response(), NAME, "m per m/s", fig=fig),
        "gust bode": lambda fig: plot_gust_bode(_response(), "w_gust", "theta", "gust to pitch",
                                                fig=fig),
        "simulation": lambda fig: plot_simulation(t, y, ("x_cm", "theta"), NAME, fig=fig),
        "maps": lambda fig: plot_maps(sweep, fig=fig),
        "stability maps": lambda fig: plot_maps(sweep, ("stability",), fig=fig),
        "equilibrium maps": lambda fig: plot_equilibrium_maps(sweep, ("altitude",), fig=fig),
        "fluid": lambda fig: plot_fluid_profile(system.equilibrium(), fig=fig),
    }


KINDS = ("bode", "nyquist", "gust bode", "simulation", "maps", "stability maps",
         "equilibrium maps", "fluid")


@pytest.mark.parametrize("kind", KINDS)
def test_without_a_figure_it_draws_on_a_new_pyplot_figure(pyplot_clean, system, sweep, kind):
    fig = _drawings(system, sweep)[kind](None)
    assert plt.get_fignums() == [fig.number] and plt.figure(fig.number) is fig
    assert fig.axes
    fig.canvas.draw()  # a case name's "$" would raise in mathtext


@pytest.mark.parametrize("kind", KINDS)
def test_with_a_figure_it_draws_there_and_makes_none(pyplot_clean, system, sweep, kind):
    given = Figure(layout="constrained")
    assert _drawings(system, sweep)[kind](given) is given
    assert given.axes and plt.get_fignums() == []


def test_the_grids_of_the_map_figures(pyplot_clean, sweep):
    fig = plot_maps(sweep, fig=Figure())
    assert len(fig.axes) >= 2 * len(sweep.planes)  # colour bars may add axes


def test_titles_are_plain_text(pyplot_clean):
    fig = plot_bode(_response(), NAME, "m per m/s")
    assert fig.axes[0].get_title() == NAME.replace("$", r"\$")
    fig = plot_simulation(np.zeros(2), np.zeros((2, len(NONLINEAR_OUTPUTS))), ("theta",), NAME)
    assert fig.axes[0].get_title() == NAME.replace("$", r"\$")
    assert fig.axes[0].get_ylabel() == "theta [rad]"


@pytest.mark.parametrize("in_plane, tag", [("coupled", " (coupled)"), ("delaurier", "")])
def test_map_titles_name_the_theory_by_its_figure_label(pyplot_clean, sweep, in_plane, tag):
    import dataclasses

    result = dataclasses.replace(sweep, options={**sweep.options, "in_plane": in_plane})
    assert result.theory("longitudinal").name == in_plane
    assert result.theory("lateral").name == "delaurier"
    for kind in ("stability", "frequency"):
        for plane in result.planes:
            title = result.plot(kind, plane, ax=Figure().add_subplot()).get_title()
            assert title.startswith(f"{plane}{tag if plane == 'longitudinal' else ''} {kind}")
