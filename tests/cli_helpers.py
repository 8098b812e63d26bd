"""Helpers shared by the command-line tests."""

from tethercs.cli import main


def run(capsys, *argv):
    """main(argv) in-process: (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err):
    """Assert the contract for bad input (exit 2, one line, no traceback); return the line."""
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("tethercs: error: ")
    assert "Traceback" not in err
    return lines[0]


# A small balloon on a light cable in calm air of constant density: the cable hangs vertically.
SMALL_CASE = """\
name = "small"
description = "a small balloon on a light cable in calm air"

[environment]
fluid = "constant"
density = 1.225

[cable]
length = 100.0
diameter = 0.005
mass_per_length = 0.02

[body]
mass = {mass}
buoyancy = 500.0

[body.inertia]
xx = 5.0
yy = 8.0
zz = 8.0

[body.attachment]
z = 1.0
"""


def write_case(tmp_path, text=None, mass=20.0, name="case.toml"):
    path = tmp_path / name
    path.write_text(SMALL_CASE.format(mass=mass) if text is None else text, encoding="utf-8")
    return str(path)
