"""Output files of the command line: every command x every output extension, checked before
the work; symbolic links, replaced files, interrupted saves and Ctrl-C.

A good extension must give a file that its format's own reader accepts (PNG/PDF/SVG magic
bytes, ``csv``, ``json``, ``numpy.load``, ``scipy.io.loadmat``) with the numbers the library
computes; a bad one must exit 2 with one line, before the case is even loaded, and leave the
directory as it was.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_error, run, write_case
from scipy.io import loadmat

import tethercs as tc
import tethercs.cli as cli
from tethercs.files import FIGURE_FORMATS, OutputError, atomic_open, save_figure
from tethercs.frequency import frequency_response
from tethercs.lumped import load_statespace, lumped_ss

MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF", ".svg": b"<?xml"}
SIGNAL = ["--plane", "lateral", "--input", "F_y", "--output", "y_A", "--omega",
          "1e-3:1:12"]


def command(name, case, option, path):
    """argv of a small, fast run of ``name`` writing ``path`` through ``option``."""
    rest = {"equilibrium": [], "bode": SIGNAL, "nyquist": SIGNAL,
            "statespace": ["--plane", "lateral", "--elements", "3"],
            "simulate": ["--duration", "2", "--elements", "3", "--gust", "0", "0.1", "0"],
            "map": ["--wind", "0:1:2", "--length", "100:100:1"],
            "design": ["--spec", "spec.toml"]}[name]
    return [name, case, *rest, option, str(path)]


GOOD = [("equilibrium", "--plot", ext) for ext in (".png", ".pdf", ".svg")]
GOOD += [(name, "-o", ext) for name in ("bode", "nyquist") for ext in (".png", ".csv")]
GOOD += [("statespace", "-o", ext) for ext in (".mat", ".npz", ".json")]
GOOD += [("simulate", "-o", ext) for ext in (".png", ".csv", ".npz")]
GOOD += [("map", "-o", ext) for ext in (".png", ".csv", ".npz")]
GOOD += [("map", "--data", ext) for ext in (".csv", ".npz")]


@pytest.mark.parametrize("name, option, ext", GOOD)
def test_good_extensions_write_a_valid_file(capsys, tmp_path, monkeypatch, name, option, ext):
    monkeypatch.chdir(tmp_path)  # map's default figure
    case = write_case(tmp_path)
    path = tmp_path / f"out{ext}"
    code, out, err = run(capsys, *command(name, case, option, path))
    assert code == 0, err
    assert f"written to {path}" in out and "replaced" not in out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["case.toml", path.name] + (["map.png"] if option == "--data" else []))
    if ext in MAGIC:
        assert path.read_bytes().startswith(MAGIC[ext])
    elif ext == ".csv":
        rows = list(csv.reader(path.open(encoding="utf-8")))
        assert all("[" in h or h in ("status", "reason") or h.endswith(
            ("stability", "method", "status", "ratio")) for h in rows[0])
        assert len(rows) - 1 == {"bode": 12, "nyquist": 12, "simulate": 400, "map": 2}[name]
    elif ext == ".json":
        data = json.loads(path.read_text())
        assert data["units"]["v_gust"] == "m/s" and data["units"]["y_A"] == "m"
    elif ext == ".mat":
        assert loadmat(path)["A"].shape == (10, 10)  # 2 inner nodes and 3 body dof, rates
    else:
        with np.load(path, allow_pickle=False) as f:
            assert f.files


def test_bode_table_holds_the_exact_response(capsys, tmp_path):
    case, path = write_case(tmp_path), tmp_path / "bode.csv"
    assert run(capsys, *command("bode", case, "-o", path))[0] == 0
    header, *rows = list(csv.reader(path.open(encoding="utf-8")))
    assert header[:4] == ["omega [rad/s]", "magnitude [m per N]", "magnitude_db [dB]",
                          "phase [deg]"]
    table = np.array(rows, dtype=float)
    omega = np.logspace(-3, 0, 12)
    H = frequency_response(tc.load_case(case), omega, "lateral", inputs="F_y",
                           outputs="y_A").frdata[0, 0]
    np.testing.assert_allclose(table[:, 0], omega, rtol=1e-15)
    np.testing.assert_allclose(table[:, 4] + 1j * table[:, 5], H, rtol=1e-12)
    np.testing.assert_allclose(table[:, 2], 20 * np.log10(np.abs(H)), rtol=1e-12)


def test_statespace_json_reads_back_to_the_same_model(capsys, tmp_path):
    case, path = write_case(tmp_path), tmp_path / "model.json"
    assert run(capsys, *command("statespace", case, "-o", path))[0] == 0
    G = lumped_ss(tc.load_case(case), "lateral", elements=3)
    H = load_statespace(path)
    for m in "ABCD":
        np.testing.assert_array_equal(getattr(H, m), getattr(G, m))  # JSON floats round-trip
    assert list(H.input_labels) == list(G.input_labels)


def test_map_csv_has_one_row_per_point_with_si_units(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case, path = write_case(tmp_path), tmp_path / "map.csv"
    assert run(capsys, *command("map", case, "--data", path))[0] == 0
    rows = list(csv.DictReader(path.open(encoding="utf-8")))
    assert [float(r["environment.wind_speed [m/s]"]) for r in rows] == [0.0, 1.0]
    # calm air, vertical cable: the top tension is the net lift 500 N - 20 kg g
    assert float(rows[0]["tension_top [N]"]) == pytest.approx(500 - 20 * 9.80665, rel=1e-9)


BAD = [("equilibrium", "--plot", p) for p in ("eq.txt", "eqnoext", "eq.csv")]
BAD += [(name, "-o", p) for name in ("bode", "nyquist") for p in ("b.npz", "b", "b.mat")]
BAD += [("statespace", "-o", p) for p in ("m.csv", "m", "m.png")]
BAD += [("simulate", "-o", p) for p in ("s.mat", "s", "s.json")]
BAD += [("map", "-o", p) for p in ("m.mat", "m", "m.json")]
BAD += [("map", "--data", p) for p in ("m.png", "m.mat", "m")]
BAD += [("design", "--save", p) for p in ("d.json", "d")]


@pytest.mark.parametrize("name, option, target", BAD)
def test_bad_extensions_fail_before_the_work(capsys, tmp_path, monkeypatch, name, option,
                                              target):
    case = write_case(tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "load_system", _no_work)
    message = one_line_error(*run(capsys, *command(name, case, option, target))[::2])
    assert option in message and repr(target) in message and "allowed" in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def _no_work(*args, **kwargs):
    raise AssertionError("the case was loaded before the output path was checked")


@pytest.mark.parametrize("target, reason", [
    ("", "an empty file name"),
    ("/dev/full", "not a regular file"),
    ("missing/eq.png", "does not exist"),
    ("adir.png", "not a regular file"),
    ("link.png", "symbolic link"),
])
def test_unwritable_targets_are_one_line(capsys, tmp_path, monkeypatch, target, reason):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir.png").mkdir()
    (tmp_path / "link.png").symlink_to(tmp_path / "victim.png")
    monkeypatch.setattr(cli, "load_system", _no_work)
    message = one_line_error(*run(capsys, "equilibrium", "delaurier1972", "--plot",
                                  target)[::2])
    assert reason in message
    assert not (tmp_path / "victim.png").exists()
    assert not os.path.exists("/dev/full.png")


def test_statespace_into_a_missing_directory(capsys, monkeypatch):
    monkeypatch.setattr(cli, "load_system", _no_work)
    message = one_line_error(*run(capsys, "statespace", "delaurier1972", "--plane", "lateral",
                                  "-o", "/nonexistent/m.mat")[::2])
    assert "'/nonexistent' does not exist" in message


def test_an_existing_file_is_replaced_and_said_so(capsys, tmp_path):
    case, path = write_case(tmp_path), tmp_path / "eq.png"
    path.write_bytes(b"old")
    path.chmod(0o640)
    code, out, _ = run(capsys, "equilibrium", case, "--plot", str(path))
    assert code == 0
    assert f"written to {path} (replaced the existing file)" in out
    assert path.read_bytes().startswith(MAGIC[".png"])
    assert path.stat().st_mode & 0o777 == 0o640  # the replaced file's permissions are kept


# -- reports -----------------------------------------------------------------------------------

def test_report_refuses_symbolic_links_in_its_directory(capsys, tmp_path):
    case = write_case(tmp_path)
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out_dir = tmp_path / "rep_link"
    out_dir.mkdir()
    (out_dir / "report.html").symlink_to("../victim.txt")
    (out_dir / "equilibrium.json").symlink_to("../victim_new.json")
    message = one_line_error(*run(capsys, "report", case, "-o", str(out_dir))[::2])
    assert "symbolic link" in message
    assert victim.read_text() == "precious" and not (tmp_path / "victim_new.json").exists()
    assert sorted(p.name for p in out_dir.iterdir()) == ["equilibrium.json", "report.html"]


def test_report_api_refuses_links_too(tmp_path):
    (tmp_path / "map.npz").symlink_to(tmp_path / "elsewhere.npz")
    with pytest.raises(OutputError, match="symbolic link"):
        tc.report(tc.load_case(write_case(tmp_path)), tmp_path)
    assert not (tmp_path / "elsewhere.npz").exists()


def test_failed_report_leaves_no_directory(capsys, tmp_path, monkeypatch):
    report = sys.modules["tethercs.report"]  # the attribute tethercs.report is the function

    def fail(*args, **kwargs):
        raise tc.TethercsError("no map today")

    monkeypatch.setattr(report, "_inputs_section", fail)  # after the text files
    out_dir = tmp_path / "new" / "report"
    one_line_error(*run(capsys, "report", write_case(tmp_path), "-o", str(out_dir),
                        "--wind", "0:1:2", "--length", "100:100:1")[::2])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def _sigint_default():
    """Ctrl-C as a terminal delivers it, whatever the test runner inherited: a suite started
    in the background of a non-interactive shell ignores SIGINT, and its children would too."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_interrupted_report_keeps_the_old_one(tmp_path):
    """Ctrl-C in the middle of the work: one line, exit 130, the old report untouched and no
    new file beside it."""
    case = write_case(tmp_path)
    out_dir = tmp_path / "report"
    out_dir.mkdir()
    (out_dir / "report.html").write_text("old")
    process = subprocess.Popen(
        [sys.executable, "-m", "tethercs", "report", case, "-o", str(out_dir), "--wind",
         "0:5:40", "--length", "50:150:6"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_sigint_default)
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".tethercs-") for p in out_dir.iterdir()):
        assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert err.strip() == "tethercs: interrupted"
    assert [p.name for p in out_dir.iterdir()] == ["report.html"]
    assert (out_dir / "report.html").read_text() == "old"


def _cpu_seconds(pid):
    """User and system CPU time of a process and its running children, from /proc."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except (FileNotFoundError, ProcessLookupError):
        return 0.0
    own = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return own + sum(_cpu_seconds(int(child)) for child in children)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("workers", ["1", "2"])
def test_interrupted_map_is_one_line_and_keeps_the_old_file(tmp_path, workers):
    """Ctrl-C to the whole process group (as a terminal sends it) in the middle of a map, in
    this process or with worker processes: one line, exit 130, the old figure untouched."""
    case = write_case(tmp_path)
    old = tmp_path / "map.png"
    old.write_bytes(b"old figure")
    process = subprocess.Popen(
        [sys.executable, "-m", "tethercs", "map", case, "--wind", "0:5:40", "--length",
         "50:150:6", "--workers", workers, "-o", str(old), "--data", str(tmp_path / "m.csv")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_sigint_default)
    deadline = time.monotonic() + 60
    while _cpu_seconds(process.pid) < 2.0:  # past the imports (~1 s), into the map (~10 s)
        assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert err.strip() == "tethercs: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml", "map.png"]
    assert old.read_bytes() == b"old figure"


# -- saves -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    case = write_case(tmp_path_factory.mktemp("case"))
    return tc.stability_map(tc.load_case(case), wind_speed=[0.0, 1.0], cable_length=[100.0],
                            progress=False)


@pytest.mark.parametrize("failure", [OSError("disk full"), KeyboardInterrupt()])
def test_interrupted_save_leaves_the_old_file_intact(tmp_path, monkeypatch, small_map,
                                                     failure):
    path = tmp_path / "map.npz"
    small_map.save(path)
    before = path.read_bytes()

    def half_then_fail(handle, **arrays):
        handle.write(b"PK\x03\x04 half a zip")
        raise failure

    monkeypatch.setattr(np, "savez_compressed", half_then_fail)
    with pytest.raises(type(failure)):
        small_map.save(path)
    assert path.read_bytes() == before
    assert tc.load_sweep(path).equals(small_map)
    assert [p.name for p in tmp_path.iterdir()] == ["map.npz"]


def test_netcdf_map_needs_xarray_and_reads_back(capsys, tmp_path):
    case, path = write_case(tmp_path), tmp_path / "map.nc"
    argv = command("map", case, "-o", path)
    try:
        import xarray  # noqa: F401
    except ModuleNotFoundError:
        message = one_line_error(*run(capsys, *argv)[::2])
        assert "xarray" in message and not path.exists()
        return
    assert run(capsys, *argv)[0] == 0
    m = tc.load_sweep(path)
    assert m.shape == (2, 1) and list(m.coordinate("environment.wind_speed")) == [0.0, 1.0]


def test_netcdf_without_xarray_is_one_line_before_the_work(capsys, tmp_path, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "xarray" else real(name, *a))
    monkeypatch.setattr(cli, "load_system", _no_work)
    message = one_line_error(*run(capsys, "map", "delaurier1972", "--data",
                                  str(tmp_path / "m.nc"))[::2])
    assert "tethercs[xarray]" in message


@pytest.mark.parametrize("ext", FIGURE_FORMATS)
def test_every_figure_format_offered_is_written(tmp_path, ext):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [1, 0])
    path = save_figure(fig, tmp_path / f"f{ext}")
    assert path.stat().st_size > 100 and [p.name for p in tmp_path.iterdir()] == [path.name]


def test_atomic_open_refuses_to_replace_a_link(tmp_path):
    (tmp_path / "link.csv").symlink_to(tmp_path / "target.csv")
    with pytest.raises(OutputError, match="not a regular file"):
        with atomic_open(tmp_path / "link.csv", "w") as handle:
            handle.write("x")
    assert not (tmp_path / "target.csv").exists()


def test_save_rejects_unknown_extensions(tmp_path, small_map):
    with pytest.raises(OutputError, match="allowed: .csv, .nc, .npz"):
        small_map.save(tmp_path / "map.zip")
    assert not any(tmp_path.iterdir())
