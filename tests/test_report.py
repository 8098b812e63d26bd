"""The HTML report: every promised figure and table, escaping of case text, its directory only."""

import html
import re

import matplotlib
import numpy as np
import pytest

from tethercs.model import PLANES
from tethercs.report import REPORT_FILE, report
from tethercs.sweep import load_sweep

matplotlib.use("Agg")

FT = 0.3048


@pytest.fixture(scope="module")
def written(hostile_report):
    """The shared report of the paper case with markup in its text (conftest)."""
    return hostile_report.root, hostile_report.path, hostile_report.page


def test_report_has_every_figure_and_table(written):
    _, path, page = written
    assert path.name == REPORT_FILE
    figures = re.findall(r'<figure id="fig-([^"]+)"><img alt="[^"]*" '
                         r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    names = {name for name, _ in figures}
    assert names == {"equilibrium", "fluid", "root-locus-longitudinal", "root-locus-lateral",
                     "bode-w_gust-theta", "bode-v_gust-psi", "turbulence-psd", "stability-map",
                     "frequency-map"}
    assert all(len(data) > 2000 for _, data in figures)  # real images, embedded
    for table in ("inputs", "roots roots-longitudinal", "roots roots-lateral", "turbulence",
                  "turbulence-tension"):
        assert f'<table class="{table}">' in page
    for section in ("inputs", "equilibrium", "fluid", "roots-longitudinal", "roots-lateral", "bode",
                    "turbulence", "maps"):
        assert f'<section id="{section}">' in page


def test_report_states_the_inputs_in_the_case_units_and_the_results(written):
    _, _, page = written
    assert "<td>cable.length</td><td>4000 ft</td>" in page
    assert "<td>environment.wind_speed</td><td>20 ft/s</td>" in page
    # the dominant longitudinal root of the completed paper case (MODEL.md 8: -0.0149 +-
    # 0.0175i rad/s, quoted to 3 digits)
    match = re.search(r"dominant root (-0\.01\d+)\+(0\.017\d+)j rad/s", page)
    assert match and float(match.group(1)) == pytest.approx(-0.0149, abs=2e-4)


def test_case_text_is_escaped(written, hostile_report):
    _, _, page = written
    assert "<script>" not in page and "<b>co</b>" not in page and "<i>text</i>" not in page
    assert html.escape(hostile_report.name) in page
    assert "&quot;quoted&quot; &lt;i&gt;text&lt;/i&gt;" in page


def test_report_writes_only_into_its_directory(written):
    root, path, _ = written
    assert {p.name for p in root.iterdir()} == {"out"}
    assert {p.name for p in path.parent.iterdir()} == {"report.html", "map.npz"}
    m = load_sweep(path.parent / "map.npz")
    assert m.shape == (3, 2) and np.all(m.status == "ok")


def test_report_with_the_coupled_model_says_so_and_gives_everything(delaurier, tmp_path):
    coupled = delaurier.replace("analysis.in_plane", "coupled")
    path = report(coupled, tmp_path / "coupled", wind_speed=[20 * FT, 40 * FT],
                  cable_length=[4000 * FT])
    page = path.read_text(encoding="utf-8")
    assert 'id="fig-root-locus-longitudinal"' in page and 'id="fig-bode-v_gust-psi"' in page
    assert 'id="fig-bode-w_gust-theta"' in page
    assert page.count("curvature-coupled in-plane model") == 2  # said in both sections
    m = load_sweep(tmp_path / "coupled" / "map.npz")
    assert m.planes == PLANES and m.in_plane == "coupled"
    assert "-0.016736" in page or "-0.01674" in page  # the coupled dominant root