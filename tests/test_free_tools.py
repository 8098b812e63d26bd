"""Maps, design and the nonlinear model of free systems (lower_end.kind = "free").

References: fresh certified root searches at every point of a map, the closed form of two
point masses on a massless string (the quartic of their Lagrangian, written out here), and the
exact free theory's roots for the nonlinear model's linearisation.
"""

import warnings

import numpy as np
import pytest

import tethercs as tc
from cli_helpers import one_line_error, run

G = 9.80665
LENGTHS, MASSES = [40.0, 80.0, 120.0], [1000.0, 2000.0]


@pytest.fixture(scope="module")
def train():
    return tc.load_case("balloon_flight_train")


@pytest.fixture(scope="module")
def train_map(train):
    return tc.sweep(train, {"cable.length": LENGTHS, "lower_end.body.mass": ["1 t", "2 t"]},
                    progress=False)


def free_pair(*, m1=50.0, m2=80.0, length=40.0, drag2=1.5, density=1.2):
    """A top body of 2000 N buoyancy and a free point body on a nearly massless string: no
    drag on the top body or the string, the lower body's drag damps the translation."""
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=1e-6, mass_per_length=1e-12,
                       tangential_drag_coefficient=0.0),
        body=tc.Body(mass=m1, buoyancy=2000.0, inertia=tc.Inertia(20.0, 30.0, 10.0),
                     attachment=tc.Point(0.0, 0.0),
                     center_of_buoyancy=tc.Point(0.0, -1.0), reference_length=2.0,
                     reference_area=2.0),
        environment=tc.Environment(fluid="constant", density=density),
        lower_end=tc.LowerEnd(kind="free", body=tc.FreePointBody(
            mass=m2, drag_area=drag2, name="pod")))


def two_mass_roots(m1, m2, c2, k):
    """The two masses' horizontal roots: det [[m1 s^2 + k, -k], [-k, m2 s^2 + c2 s + k]] = 0,
    i.e. m1 m2 s^4 + m1 c2 s^3 + k (m1 + m2) s^2 + c2 k s = 0."""
    return np.roots([m1 * m2, m1 * c2, k * (m1 + m2), c2 * k, 0.0])


# -- 1. maps and sweeps -----------------------------------------------------------------------

def test_a_free_map_against_fresh_certified_searches(train, train_map):
    """Each point of the 3 x 2 map: the dominant root of the motions (the position root left
    out) equals a fresh certified search's to the roots' tolerance, its verdict too; the
    pendulum mode is one of the search's roots; the steady flight is the point's own."""
    assert train_map.is_free and train_map.mode_names == ("pendulum",)
    tolerance = train_map.options["tolerance"]
    for plane in ("longitudinal", "lateral"):
        pm = train_map[plane]
        assert (pm.status == "ok").all() and pm.certified.all()
        for i, length in enumerate(LENGTHS):
            for j, mass in enumerate(MASSES):
                point = train.replace({"cable.length": length, "lower_end.body.mass": mass})
                rs = tc.roots(point, plane)
                assert rs.certified and rs.rigid_body_roots.tolist() == [0j]
                bar = tolerance * abs(rs.dominant) + rs.errors.max()
                assert abs(pm.root[i, j] - rs.dominant) <= bar
                assert pm.stability[i, j] == rs.stability == "stable"
                pendulum = pm.modes["pendulum"][i, j]
                assert np.min(np.abs(rs.roots - pendulum)) <= tolerance * abs(pendulum) \
                    + rs.errors.max()
                eq = point.equilibrium()
                assert train_map.equilibrium("stream_speed")[i, j] == eq.stream_speed
                assert train_map.data["tension_bottom"][i, j] == eq.tension_bottom
    assert np.isnan(train_map.longitudinal.asymptote).all()  # the verdict reads the roots


def test_the_pendulum_trend_against_the_two_mass_closed_form():
    """Over the string's length and the lower mass, the pendulum pair of the quartic at each
    point to 1e-8 (the string's mass is 1e-12 kg/m: the closed form is the exact limit)."""
    lengths, masses = [20.0, 40.0, 80.0], [60.0, 80.0]
    result = tc.sweep(free_pair(), {"cable.length": lengths, "lower_end.body.mass": masses},
                      planes=["lateral"], progress=False)
    pendulum = result.lateral.modes["pendulum"]
    for i, length in enumerate(lengths):
        for j, m2 in enumerate(masses):
            eq = free_pair(length=length, m2=m2).equilibrium()
            c2 = 0.5 * 1.2 * 1.5 * eq.stream_speed  # D/U of the pod
            closed = two_mass_roots(50.0, m2, c2, eq.tension_top / length)
            pair = closed[closed.imag > 1e-9][0]
            assert abs(pendulum[i, j] - pair) < 1e-8 * abs(pair), (length, m2)
    # the trend: a longer string swings slower, a heavier pod damps less per cycle
    assert np.all(np.diff(pendulum.imag, axis=0) < 0)
    assert np.all(np.diff(result.lateral.mode_damping_ratio("pendulum"), axis=1) < 0)


def test_continuation_and_processes_on_a_free_map(train):
    """With a cadence the dominant root is continued between certified searches (lengths
    close enough that no new string mode enters the region): fresh searches to 1e-6; two
    processes give the serial numbers exactly."""
    from concurrent.futures import ProcessPoolExecutor

    grid = {"cable.length": [78.0, 80.0, 82.0], "lower_end.body.mass": [1900.0, 2000.0]}
    serial = tc.sweep(train, grid, planes=["lateral"], certify_every=4, progress=False)
    pm = serial.lateral
    assert (pm.method == "continuation").sum() == 4 and (pm.status == "ok").all()
    for i, length in enumerate(grid["cable.length"]):
        point = train.replace({"cable.length": length, "lower_end.body.mass": 1900.0})
        dominant = tc.roots(point, "lateral").dominant
        assert abs(pm.root[i, 0] - dominant) < 1e-6 * abs(dominant)
    with ProcessPoolExecutor(2) as pool:
        parallel = tc.sweep(train, grid, planes=["lateral"], certify_every=4,
                            executor=pool, progress=False)
    assert parallel.equals(serial)


def test_the_drogues_pendulum_is_heavily_damped_then_overdamped():
    """capsule_drogue: the light drogue's drag damps the pendulum to a ratio of 0.95 on 20 m
    of line and overdamps it on 40 m (a real root); either is a root of a fresh certified
    search, not the drag-damped translation (the slowest real root)."""
    sys = tc.load_case("capsule_drogue")
    result = tc.sweep(sys, {"cable.length": [20.0, 40.0]}, planes=["lateral"],
                      progress=False)
    pendulum = result.lateral.modes["pendulum"]
    assert 0.9 < result.lateral.mode_damping_ratio("pendulum")[0] < 0.99
    assert pendulum[1].imag == 0.0 and pendulum[1].real < 0.0
    for length, root in zip((20.0, 40.0), pendulum):
        rs = tc.roots(sys.replace("cable.length", length), "lateral")
        assert np.min(np.abs(rs.roots - root)) < 1e-6 * abs(root)
        real = rs.roots[(rs.roots.imag == 0) & (rs.roots != 0)]
        assert abs(root) > 5 * abs(real).min()


def test_a_free_map_saves_and_loads(train_map, tmp_path):
    again = tc.load_sweep(train_map.save(tmp_path / "map.npz"))
    assert again.equals(train_map) and again.is_free
    assert again.lateral.modes["pendulum"].shape == (3, 2)
    header = train_map.to_csv().splitlines()[0]
    assert "stream_speed [m/s]" in header and "lateral pendulum damping ratio" in header
    assert "tension_anchor" not in header


def test_the_figures_of_a_free_map(train_map):
    from matplotlib.figure import Figure

    from tethercs.mapplot import plot_maps

    fig = plot_maps(train_map, ("stability", "frequency", "pendulum"), fig=Figure())
    axes = fig.axes
    mode = [a for a in axes if a.get_ylabel().startswith("damping ratio of the pendulum")]
    assert len(mode) == 2 and len(mode[0].lines) == 2  # one line per mass
    assert np.allclose(mode[0].lines[1].get_ydata(),
                       train_map.longitudinal.mode_damping_ratio("pendulum")[:, 1])
    assert "(coupled)" not in mode[0].get_title()  # one theory on a straight line
    with pytest.raises(tc.CaseError, match="'pendulum'"):
        train_map.plot("swing")


def test_the_map_command_on_the_flight_train(capsys, tmp_path):
    out = tmp_path / "train.npz"
    code, text, _ = run(capsys, "map", "balloon_flight_train", "--length", "60:100:2",
                        "--mass", "2000:2000:1", "-o", str(out), "--data",
                        str(tmp_path / "train.csv"))
    assert code == 0 and "2 cable lengths x 1 lower-body masses" in text
    assert "pendulum mode: damping ratio" in text
    result = tc.load_sweep(out)
    assert result.parameters == ("cable.length", "lower_end.body.mass") and result.ok.all()
    assert (tmp_path / "train.csv").read_text().count("\n") == 3
    line = one_line_error(*run(capsys, "map", "balloon_flight_train", "--wind", "0:5:2",
                               "-o", str(out))[::2])
    assert "--wind" in line and "free system" in line
    line = one_line_error(*run(capsys, "map", "delaurier1972", "--mass", "1:2:2",
                               "-o", str(out))[::2])
    assert "--mass" in line


def test_wind_maps_and_the_old_free_map(train):
    with pytest.raises(tc.CaseError) as err:
        tc.stability_map(train, cable_length=[60.0])
    assert err.value.field == "environment.wind_speed"
    with pytest.raises(tc.CaseError) as err:
        tc.sweep(train, {"environment.wind_speed": [1.0]}, progress=False)
    assert err.value.field == "environment.wind_speed"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        old = tc.free_map(train, {"cable.length": [80.0]}, "lateral")
    assert caught[0].category is DeprecationWarning
    rs = tc.roots(train, "lateral")
    assert np.min(np.abs(rs.roots - old.roots[0])) < 1e-6 * abs(old.roots[0])


# -- 2. design ----------------------------------------------------------------------------------

def _pendulum_of(rs, eq, m1, m2, length):
    """The certified root nearest the two bodies' swing on a massless string,
    sqrt(T/L (1/m1 + 1/m2)) (upper half-plane)."""
    rate = np.sqrt(eq.tension_top / length * (1.0 / m1 + 1.0 / m2))
    upper = rs.roots[rs.roots.imag > 0]
    return upper[np.argmin(np.abs(upper.imag - rate))]


def test_the_line_length_that_best_damps_the_swing_against_a_dense_scan(train):
    """The optimum over 40..200 m against the maximum of a quartic through a scan of 7
    certified searches 2 m apart around it (the scan's fit is good to ~3e-3 m: it moves by
    that from the 10 m scan's parabola); the optimum is as good as every scanned point."""
    from tethercs.design import Variable

    d = tc.design.optimize(train, [Variable("cable.length", 40.0, 200.0)], planes=["lateral"],
                           objective="damping_ratio")
    assert d.certified and d.stats["success"] and d.active_constraints == []
    lengths = np.linspace(98.0, 110.0, 7)
    zeta = []
    for length in lengths:
        point = train.replace("cable.length", length)
        rs = tc.roots(point, "lateral")
        assert rs.certified
        root = _pendulum_of(rs, point.equilibrium(), 2500.0, 2000.0, length)
        zeta.append(-root.real / abs(root))
    fit = np.polyfit(lengths, zeta, 4)
    fine = np.linspace(98.0, 110.0, 120001)
    best = fine[np.argmax(np.polyval(fit, fine))]
    assert abs(d.variables["cable.length"] - best) < 0.05
    assert d.final_damping_ratio >= max(zeta) - 1e-12
    assert d.final_damping_ratio - np.polyval(fit, best) < 1e-8
    assert d.final_damping_ratio > d.initial_damping_ratio
    assert d.system.cable.length == d.variables["cable.length"]
    assert "damping ratio of the pendulum mode 0.105694 -> 0.108059" in repr(d)
    assert "(certified)" in str(d)


@pytest.mark.parametrize("variable, field", [
    (("environment.wind_speed", 0.0, 5.0), "design.variables[0].name"),
    (("horizontal_fin_area", 0.0, 10.0), "design.variables[0].name"),
    (("cable.bodies", 0.0, 1.0), "design.variables[0].name"),
    (("lower_end.body.nose", 0.0, 1.0), "design.variables[0].name"),
    (("cable.length", -10.0, 100.0), "cable.length"),
    (("cable.length", 90.0, 60.0), "design.variables[0].upper"),
])
def test_bad_variables_of_a_free_design_name_the_field(train, variable, field):
    from tethercs.design import Variable

    with pytest.raises(tc.CaseError) as err:
        tc.design.optimize(train, [Variable(*variable)])
    assert err.value.field == field
    assert variable[0] in str(err.value) or field != "design.variables[0].name"


def test_a_free_design_refuses_what_it_does_not_take(train):
    from tethercs.design import Constraints, Variable

    length = [Variable("cable.length", 60.0, 100.0)]
    for kwargs, field in ((dict(objective="fin_area"), "design.objective"),
                          (dict(track=[(0, "lateral", 0.4j)]), "design.track"),
                          (dict(constraints=Constraints(tension_top_max=1e5)),
                           "design.constraints")):
        with pytest.raises(tc.CaseError) as err:
            tc.design.optimize(train, length, **kwargs)
        assert err.value.field == field


# -- 3. a rigid lower body in the nonlinear model ------------------------------------------------

def test_the_rigid_gondola_in_the_nonlinear_model_linearises_to_the_exact_roots(train):
    """balloon_flight_train with its rigid gondola, 20 and 40 stiff links (strain 1e-7),
    linearised by central differences and extrapolated as N^-2: every exact root below
    6 rad/s (the pendulum, the gondola's and the balloon's rocking, the drag-damped
    translation, the first string mode) to 2e-5 (measured: 1.7e-6)."""
    exact = tc.roots(train, "longitudinal").roots
    wanted = exact[(exact.imag >= 0) & (np.abs(exact) < 6.0) & (exact != 0)]
    assert len(wanted) == 5
    eigs = []
    for n in (20, 40):
        nl = tc.free_nonlinear_system(train, n, stretch=1e-7)
        assert np.abs(nl.model.accelerations(nl.x_eq, nl.u_eq)).max() < 1e-5 * G  # at rest
        eigs.append(np.linalg.eigvals(nl.model.jacobian()))
    for root in wanted:
        r1, r2 = (e[np.argmin(np.abs(e - root))] for e in eigs)
        assert abs((4 * r2 - r1) / 3 - root) / abs(root) < 2e-5, (root, r1, r2)
    assert nl.input_labels[3:] == ["gondola_F_x", "gondola_F_z", "gondola_M_y"]
    assert nl.output_labels[-1] == "gondola_theta" and "gondola_theta_dot" in nl.state_labels


def test_a_pitched_gondola_flies_on_bounded(train):
    """20 s after a pitch rate of 0.05 rad/s given to the gondola (6 links): it rocks at its
    own mode (5.98 rad/s, damping ratio 3e-5: amplitude 0.05/5.98 = 8.4e-3 rad, a few per
    cent more with the coupled swing) without growing, the train where its steady flight
    is."""
    from scipy.integrate import solve_ivp

    nl = tc.free_nonlinear_system(train, 6, stretch=1e-4)
    model = nl.model
    x0 = nl.x_eq.copy()
    x0[nl.state_labels.index("gondola_theta_dot")] = 0.05
    inputs = np.zeros(6)
    sol = solve_ivp(lambda t, x: model.accelerations(x, inputs), (0.0, 20.0), x0,
                    method="BDF", jac=model.jacobian(), rtol=1e-6, atol=1e-8)
    assert sol.status == 0
    out = np.array([model.outputs(x) for x in sol.y.T])
    pitch = np.abs(out[:, nl.output_labels.index("gondola_theta")])
    early, late = pitch[sol.t < 5.0].max(), pitch[sol.t > 15.0].max()
    assert 8.0e-3 < early < 9.0e-3 and late < 1.02 * early
    assert np.abs(out[:, nl.output_labels.index("z_cm")] - out[0, 1]).max() < 1e-3
    assert np.abs(out[:, nl.output_labels.index("gondola_x_cm")]).max() < 0.01
