"""``tethercs map`` and the HTML report of ``tethercs report -o``: files written, ranges parsed in
the case's units, malformed ranges rejected in one line."""

import numpy as np
import pytest
from cli_helpers import run

from tethercs.cli import parse_range
from tethercs.errors import TethercsError
from tethercs.sweep import load_sweep

FT = 0.3048


def test_map_writes_the_figure_and_the_data(capsys, tmp_path):
    png, data = tmp_path / "map.png", tmp_path / "map.npz"
    code, out, err = run(capsys, "map", "delaurier1972", "--wind", "20:50:3 ft/s", "--length",
                         "3000:4000:2 ft", "-o", str(png), "--data", str(data))
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    m = load_sweep(data)
    # a US case, with the units given: ft/s and ft
    assert "wind speeds: 6.096 m/s .. 15.24 m/s (20 ft/s .. 50 ft/s), 3 values" in out
    np.testing.assert_allclose(m.coordinate("environment.wind_speed"), [20 * FT, 35 * FT,
                                                                      50 * FT], rtol=1e-12)
    np.testing.assert_allclose(m.coordinate("cable.length"), [3000 * FT, 4000 * FT],
                               rtol=1e-12)
    assert "3 wind speeds x 2 cable lengths" in out and "6 points ok" in out
    assert "lateral" in out and "6 stable" in out


def test_plain_numbers_are_si_even_for_a_us_case(capsys, tmp_path):
    data = tmp_path / "map.npz"
    code, out, err = run(capsys, "map", "delaurier1972", "--wind", "6:8:2", "--length",
                         "1000:1000:1", "-o", str(data))
    assert code == 0, err
    m = load_sweep(data)
    np.testing.assert_allclose(m.coordinate("environment.wind_speed"), [6.0, 8.0], rtol=0)
    np.testing.assert_allclose(m.coordinate("cable.length"), [1000.0], rtol=0)


def test_ranges_take_explicit_units():
    np.testing.assert_allclose(parse_range("0:18:3 m/s", "--wind", "ft/s", "m/s"),
                               [0.0, 9.0, 18.0])
    np.testing.assert_allclose(parse_range("1:2:2 km", "--length", "ft", "m"), [1000, 2000])


@pytest.mark.parametrize("text", ["0:60", "0:60:0", "a:60:3", "0:60:3.5", "0:60:3 kg",
                                  "0:inf:3", ""])
def test_malformed_range_is_one_line_exit_2(capsys, text):
    code, out, err = run(capsys, "map", "delaurier1972", "--wind", text)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tethercs: error: --wind")
    assert "START:STOP:COUNT" in lines[0]


def test_bad_workers_is_rejected(capsys):
    code, _, err = run(capsys, "map", "delaurier1972", "--workers", "0")
    assert code == 2 and "--workers" in err


def test_parse_range_raises_a_tethercs_error():
    with pytest.raises(TethercsError):
        parse_range("1:2", "--length", "m", "m")


def test_report_command_writes_the_html_report(cli_report):
    # the shared run (conftest): ``report`` on the paper case, 10 to 40 ft/s at 4000 ft
    assert cli_report.code == 0, cli_report.err
    page = cli_report.page
    assert page.count("data:image/png;base64,") == 9  # with the fluid and turbulence figures
    assert "report.html" in cli_report.out
