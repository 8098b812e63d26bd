"""The HTML report and ``tethercs report`` of a free system (no anchor, no wind).

The numbers the report prints are the library's own (its public calls, made here), and they
are checked against references written here: the terminal speed of the hand force balance in
the ICAO standard atmosphere, the pendulum mode of the two bodies on a massless string (their
Lagrangian and Rayleigh function written here).
"""

import contextlib
import html.parser
import io
import math
import re
from importlib import resources

import numpy as np
import pytest
from cli_helpers import one_line_error, run

import tethercs as tc
from tethercs.cli import REPORT_DIRECTORY_FILES, main
from tethercs.free_linear import free_linearize
from tethercs.free_sweep import pendulum_root
from tethercs.report import report_kind
from tethercs.report_html import find_roots
from tethercs.report_html import page as html_page

G = 9.80665
HOSTILE = "<b>co</b> & <script>alert(1)</script> $\\frac{a}{$"  # markup, and mathtext that fails
DESCRIPTION = '"><img src=x onerror=alert(1)> "quoted"'


class _Checker(html.parser.HTMLParser):
    """Tags balanced (void elements aside), every element and attribute as parsed."""

    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.tags, self.sources, self.text = [], [], [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.sources += [v for k, v in attrs if k in ("src", "href")]
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(tag)

    def handle_data(self, data):
        self.text.append(data)


def checked(page):
    """Parse a page with html.parser: balanced, offline (every source an embedded PNG)."""
    checker = _Checker()
    checker.feed(page)
    checker.close()
    assert checker.errors == [] and checker.stack == []
    assert page.startswith("<!DOCTYPE html>")
    assert checker.sources and all(s.startswith("data:image/png;base64,")
                                   for s in checker.sources)
    assert "script" not in checker.tags and "http:" not in page and "https:" not in page
    return checker


def isa_density(z):
    """ICAO standard atmosphere below 11 km: geometric altitude to geopotential (r0 =
    6356766 m), lapse 6.5 K/km from 288.15 K and 101325 Pa, R = 287.05287 J/(kg K)."""
    h = 6356766.0 * z / (6356766.0 + z)
    t = 288.15 - 0.0065 * h
    return 101325.0 * (t / 288.15) ** (G / (287.05287 * 0.0065)) / (287.05287 * t)


def hand_terminal_speed(sys, top_drag_area, low_drag_area, top_volume=0.0):
    """The force balance of the vertical path: |N| = U^2 (rho1 A1 + rho2 A2 + d C_t int rho)/2,
    N = B - (m1 + m2) g - int w, the line straight along the stream (Simpson's rule over its
    80 m or 30 m: the density's curvature there is far below the tolerance)."""
    cable, z0 = sys.cable, sys.lower_end.altitude
    rho = [isa_density(z0 + f * cable.length) for f in (0.0, 0.5, 1.0)]
    rho_line = cable.length * (rho[0] + 4 * rho[1] + rho[2]) / 6
    line_weight = cable.mass_per_length * G * cable.length - math.pi / 4 * cable.diameter**2 \
        * G * rho_line
    net = rho[2] * top_volume * G - (sys.body.mass + sys.lower_end.body.mass) * G - line_weight
    per_u2 = 0.5 * (rho[2] * top_drag_area + rho[0] * low_drag_area
                    + cable.diameter * cable.tangential_drag_coefficient * rho_line)
    return math.sqrt(abs(net) / per_u2), net


def massless_pendulum(eq, plane="longitudinal"):
    """The horizontal modes of both bodies on a massless string, from their Lagrangian in the
    mass centres' coordinates (x1, theta1, x2[, theta2]) written here: kinetic energy
    m x'^2/2 + I theta'^2/2; the string's T_eff (A1 - A2)^2/(2 L) with A = x + a theta and
    T_eff = L / int ds/T for the tension linear between the ends; each constant vertical force
    F_up at a depth z below its mass centre adds -F_up z theta^2/2 (the cable's pulls at the
    attachments: down on the top body, up on the lower one); Rayleigh's function of the drags
    D/U through the centres of buoyancy (at the mass centres in these cases)."""
    sys = eq.system
    axis = "yy" if plane == "longitudinal" else "xx"
    length = sys.cable.length
    t_eff = (eq.tension_top - eq.tension_bottom) / math.log(eq.tension_top / eq.tension_bottom)
    # per coordinate: inertia, damping, stiffness, its lever on A1 - A2
    coordinates = []
    for body, state, pull, sign in ((sys.body, eq.bodies[0], -eq.tension_top, 1.0),
                                    (sys.lower_end.body, eq.bodies[1], eq.tension_bottom, -1.0)):
        assert getattr(body, "center_of_buoyancy", tc.Point()).z == 0.0
        coordinates.append((body.mass, state.drag / eq.stream_speed, 0.0, sign))
        if getattr(body, "is_rigid", True):  # the top body is rigid
            a = body.attachment.z
            coordinates.append((getattr(body.inertia, axis), 0.0, -pull * a, sign * a))
    mass, damping, stiffness, lever = (np.array(c) for c in zip(*coordinates))
    K = np.diag(stiffness) + t_eff / length * np.outer(lever, lever)
    n = len(mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-K / mass[:, None], -np.diag(damping / mass)]])
    return np.linalg.eigvals(A)


def _floats(pattern, page):
    match = re.search(pattern, page)
    assert match, pattern
    return [float(v) for v in match.groups()]


@pytest.fixture(scope="module")
def balloon_cli(tmp_path_factory):
    """``tethercs report CASE -o DIR`` in-process over a 2 x 1 map, CASE the packaged
    balloon_flight_train under a hostile name and description."""
    root = tmp_path_factory.mktemp("free-report")
    text = resources.files("tethercs.cases").joinpath("balloon_flight_train.toml").read_text(
        encoding="utf-8")
    for key, value in (("name", HOSTILE), ("description", DESCRIPTION)):
        text = re.sub(f"(?m)^{key} = .*$", lambda _: f"{key} = '{value}'", text, count=1)
    case = root / "case.toml"
    case.write_text(text, encoding="utf-8")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["report", str(case), "-o", str(root / "r"), "--length", "80:120:2",
                     "--mass", "2:2:1 t"])
    page = (root / "r" / "report.html").read_text(encoding="utf-8") if code == 0 else ""
    return dict(code=code, out=out.getvalue(), err=err.getvalue(), root=root / "r", page=page)


@pytest.fixture(scope="module")
def capsule_page():
    """The capsule and drogue's steady flight and pendulum sections in a page (the report's
    provider; the roots' and maps' sections are the balloon's)."""
    sys = tc.load_case("capsule_drogue")
    kind = report_kind(sys)
    steps = dict(kind.steps(sys, sys.equilibrium()))
    sections = [steps[what]() for what in ("steady flight", "pendulum and pointing")]
    return sys, html_page(sys, sections)


def test_the_command_line_writes_every_report_file_of_a_free_system(balloon_cli):
    assert balloon_cli["code"] == 0, balloon_cli["err"]
    assert {p.name for p in balloon_cli["root"].iterdir()} == set(REPORT_DIRECTORY_FILES)
    text = (balloon_cli["root"] / "report.txt").read_text(encoding="utf-8")
    assert text.strip() in balloon_cli["out"] and "axial         stable" in text
    assert tc.load_sweep(balloon_cli["root"] / "map.npz").shape == (2, 1)
    page = balloon_cli["page"]
    for anchor in ("inputs", "flight", "roots-longitudinal", "roots-lateral", "pendulum",
                   "axial", "maps"):
        assert f'<section id="{anchor}">' in page
    figures = set(re.findall(r'<figure id="fig-([^"]+)">', page))
    assert figures == {"flight", "root-locus-longitudinal", "root-locus-lateral",
                       "bode-pointing", "stability-map", "frequency-map", "pendulum-map"}
    assert "bode-w_gust" not in page and 'id="turbulence"' not in page  # no gust inputs
    # the case's markup is text, in the page and its title; the figures' titles draw it as
    # written (a '$' starts no mathtext)
    checker = checked(page)
    assert "<script>" not in page and "<b>co</b>" not in page and "<img src=x" not in page
    assert html.escape(HOSTILE) in page and HOSTILE in "".join(checker.text)
    assert DESCRIPTION in "".join(checker.text)


def test_the_balloon_report_states_the_terminal_speed_and_the_pendulum(balloon_cli):
    sys = tc.load_case("balloon_flight_train")
    eq = sys.equilibrium()
    speed, net = hand_terminal_speed(sys, 635 * 0.8, 4 * 1.05, top_volume=12000.0)
    assert net > 0 and eq.ascending
    assert eq.stream_speed == pytest.approx(speed, rel=1e-9)
    page = balloon_cli["page"]
    assert f"U = {eq.stream_speed:.6g} m/s" in page
    assert f"climb rate {eq.climb_rate:.4g} m/s" in page
    # the pendulum root of the library (Newton from the massless swing), as printed
    lin = free_linearize(sys)
    for plane in ("longitudinal", "lateral"):
        rs = tc.roots(sys, plane)
        root = pendulum_root(rs.function, lin.plane(plane))
        shown = complex(*_floats(r"root (-[\d.e-]+) ± ([\d.e-]+)i rad/s, natural frequency",
                                 page.split(f"<h3>{plane.capitalize()} plane</h3>")[1]))
        assert shown == pytest.approx(root, rel=1e-5)
        # against the two rigid bodies on a massless string: the line's 120 kg (2.7 % of the
        # bodies') moves the swing by 0.4 % (measured); 2 % bounds it
        modes = massless_pendulum(eq, plane)
        assert abs(root - modes[np.argmin(np.abs(modes - root))]) < 0.02 * abs(root)
        # the table names it, the position root and the drag-damped translation (on the
        # massless string too: the line's mass moves it by 2.7 %)
        rows = page.split(f'<table class="roots roots-{plane}">')[1].split("</table>")[0]
        assert rows.count("<td>pendulum</td>") == 2
        assert "<tr><td>0</td><td>0</td>" in rows and "position (rigid-body)" in rows
        drift = modes[(modes.imag == 0) & (modes.real < -1e-9)].real
        translation = rs.roots[np.argmin(np.abs(rs.roots - drift[0]))]
        assert drift.size == 1 and abs(translation - drift[0]) < 0.05 * abs(drift[0])
        row = next(r for r in rows.split("</tr>") if "drag-damped translation" in r)
        assert f"<tr><td>{translation.real:.6g}</td><td>0</td>" in row
    # the gondola's pointing per newton on it at the pendulum's frequency: the exact response
    H = tc.frequency_response(sys, [abs(root)], "lateral", inputs=["gondola_F_y"],
                              outputs=["gondola_phi"])
    turn = abs(H.frdata[0, 0, 0])
    assert f"turns its pointing (gondola_phi) by {turn:.4g} rad" in page
    ax = tc.free_axial_motion(sys)
    assert f"<td>{ax.heave_root:.6g}</td>" in page


def test_the_capsule_report_descends_and_its_pendulum_is_overdamped(capsule_page):
    sys, page = capsule_page
    checked(page)
    eq = sys.equilibrium()
    speed, net = hand_terminal_speed(sys, 19.6 * 1.0, 14.0)
    assert net < 0 and not eq.ascending
    assert eq.stream_speed == pytest.approx(speed, rel=1e-9)
    assert f"U = {eq.stream_speed:.6g} m/s" in page and "a vertical descent" in page
    # the pendulum is overdamped: two real roots, as on the massless string (whose line
    # weighs 24 kg against the drogue's 40 kg: only the kind of mode is compared)
    rs = tc.roots(sys, "lateral")
    lin = free_linearize(sys)
    root = pendulum_root(rs.function, lin.lateral)
    assert root.imag == 0
    massless = massless_pendulum(eq, "lateral")
    assert np.sum((np.abs(massless.imag) < 1e-9) & (massless.real < -1.0)) == 2
    pair = _floats(r"real roots (-[\d.]+) and (-[\d.]+) 1/s",
                   page.split("<h3>Lateral plane</h3>")[1])
    assert min(abs(p - root.real) for p in pair) < 1e-5 * abs(root)
    assert all(np.min(np.abs(rs.roots - p)) < 1e-5 * abs(p) for p in pair)
    omega_n = _floats(r"natural frequency ([\d.]+) rad/s, damping ratio", page)[0]
    assert omega_n == pytest.approx(math.sqrt(pair[0] * pair[1]), rel=1e-5)


def test_a_gliding_system_reports_its_flight_and_notes_what_is_not_built(tmp_path):
    sys = tc.load_case("parafoil_payload")
    eq = sys.equilibrium()
    page = tc.report(sys, tmp_path / "glide", cable_length=[6.0], mass=[1000.0]).read_text(
        encoding="utf-8")
    checked(page)
    ratio = 1.0 / math.tan(-eq.path_angle)
    assert f"glide ratio {ratio:.4g}" in page and f"U = {eq.stream_speed:.6g} m/s" in page
    assert f"{math.degrees(eq.path_angle):+.2f} deg" in page
    # each plane's certified roots, or the reason of an analysis that refuses the glide
    # path, naming the field
    for plane in ("longitudinal", "lateral"):
        section = page.split(f'<section id="roots-{plane}">')[1].split("</section>")[0]
        found = find_roots(sys, plane)
        if isinstance(found, tc.TethercsError):
            assert "body.aerodynamics" in str(found) and html.escape(str(found)) in section
        else:
            assert found.certified and "Verdict" in section
            assert ("<td>position (rigid-body)</td>" in section) == found.rigid_body.any()
            assert f"dominant root {found.dominant:.6g} rad/s" in section
    for anchor in ("pendulum", "axial", "maps"):
        assert f'<section id="{anchor}">' in page
    with pytest.raises(tc.CaseError) as refused:  # the map of a glide path
        tc.sweep(sys, {"cable.length": [6.0]}, progress=False)
    assert html.escape(str(refused.value)) in page.split('<section id="maps">')[1]
    assert not (tmp_path / "glide" / "map.npz").exists()


def test_report_of_a_free_system_on_stdout_and_bad_input(capsys, tmp_path):
    code, out, _ = run(capsys, "report", "parafoil_payload")
    assert code == 0 and "gliding path at -17.63 deg" in out
    assert "tethercs report parafoil_payload -o report" in out
    line = one_line_error(*run(capsys, "report", "capsule_drogue", "--wind", "0:3:2")[::2])
    assert "--wind" in line and "free system" in line
    line = one_line_error(*run(capsys, "report", "delaurier1972", "--mass", "1:2:2")[::2])
    assert "--mass" in line
    line = one_line_error(*run(capsys, "report", "capsule_drogue", "--mass", "0:x:2")[::2])
    assert "--mass" in line
    (tmp_path / "file").write_text("")
    line = one_line_error(*run(capsys, "report", "capsule_drogue", "-o",
                               str(tmp_path / "file"))[::2])
    assert "-o" in line
    line = one_line_error(*run(capsys, "report", "capsule_drogue", "--set",
                               "lower_end.body.name=<b>x</b>")[::2])
    assert "lower_end.body.name" in line
    with pytest.raises(tc.CaseError, match="wind_speed"):
        tc.report(tc.load_case("capsule_drogue"), tmp_path / "w", wind_speed=[1.0])
    with pytest.raises(tc.CaseError, match="mass"):
        tc.report(tc.load_case("delaurier1972"), tmp_path / "m", mass=[1.0])
    assert not (tmp_path / "w").exists() and not (tmp_path / "m").exists()
