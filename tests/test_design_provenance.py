"""A designed case keeps the record of the fins folded into its derivatives."""

import re

import pytest

import tethercs as tc
from tethercs.design import DesignResult
from tethercs.fins import FinGeometry, apply_fins


@pytest.fixture(scope="module")
def designed(delaurier):
    """A design result as optimize returns it: horizontal fins and a moved attachment point."""
    fins = FinGeometry(aspect_ratio=1.5, efficiency=0.9, drag_coefficient=0.012)
    sizes = dict(horizontal_fin_area=40.0, horizontal_fin_arm=21.5)
    system = apply_fins(delaurier, fins, **sizes).replace("body.attachment.x", 5.0)
    roots = {(0, plane): tc.roots(system, plane) for plane in tc.PLANES}
    before = {(0, plane): tc.roots(delaurier, plane) for plane in tc.PLANES}
    return DesignResult(
        system=system, variables={**sizes, "body.attachment.x": 5.0},
        initial_abscissa=max(r.spectral_abscissa for r in before.values()),
        final_abscissa=max(r.spectral_abscissa for r in roots.values()), certified=True,
        roots_before=before, roots_after=roots, active_constraints=[],
        stats=dict(status="ok", iterations=0, rounds=0, evaluations=0, time=0.0),
        operating_points=[{"environment.wind_speed": 3.048}], fins=fins)


def test_saved_case_loads_and_records_the_fins(designed, delaurier, tmp_path):
    path = designed.save(tmp_path / "designed.toml")
    text = path.read_text()
    assert tc.load_case(path) == designed.system  # the record is comments: ignored on load
    record = [line[2:] for line in text.splitlines() if line.startswith("# ")]
    assert any("do not add them again" in line for line in record)
    # the record is enough to rebuild the case from the original: fin sizes and geometry
    fins_line = next(line for line in record if line.startswith("fins: "))
    sizes = {name: float(value) for name, value in
             re.findall(r"(\w+) = ([-+0-9.e]+) m", fins_line)}
    assert sizes == {"horizontal_fin_area": 40.0, "horizontal_fin_arm": 21.5}
    geometry_line = next(line for line in record if line.startswith("fin geometry: "))
    geometry = {name: float(value) for name, value in
                re.findall(r"(\w+) = ([-+0-9.e]+)", geometry_line)}
    rebuilt = apply_fins(delaurier, FinGeometry(**geometry), **sizes).replace(
        "body.attachment.x", 5.0)
    assert rebuilt == tc.load_case(path)
    assert any("body.attachment.x = 5" in line for line in record)
    assert any(line.startswith("operating point 0: environment.wind_speed") for line in record)


def test_design_save_on_the_command_line_writes_the_record(capsys, tmp_path):
    # the CLI's --save goes through DesignResult.save
    from cli_helpers import run

    spec, saved = tmp_path / "design.toml", tmp_path / "designed.toml"
    spec.write_text('planes = ["lateral"]\n[[variables]]\nname = "horizontal_fin_area"\n'
                    'lower = 0\nupper = 20\n[fins]\nhorizontal_arm = 20.0\n')
    code, _, err = run(capsys, "design", "delaurier1972", "--spec", str(spec),
                       "--save", str(saved))
    assert code == 0, err
    text = saved.read_text()
    assert "# fins: horizontal_fin_area = " in text and "horizontal_arm = 20.0" in text
    tc.load_case(saved)
