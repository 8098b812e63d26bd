"""``tethercs feedback CASE --controller FILE``: the closed loop's certified roots and the
exact loop's margins, against the hand-derived closed loop of a body on a light string."""

import dataclasses
import json

import control
import numpy as np
import pytest
from cli_helpers import one_line_error, run
from systems import KD, KP, TAU, hand_closed_loop, hand_loop, hanging_body

import tethercs as tc

PD = f"""\
[controller]
inputs = "x_cm"
outputs = "F_x"
plane = "longitudinal"
kp = {KP}
kd = {KD}
derivative_filter = {TAU}
"""
REGION = ["--region", "-10", "1", "-6", "6", "--omega-limits", "1e-3", "1e3"]


@pytest.fixture()
def files(tmp_path):
    case = tmp_path / "hanging.toml"
    tc.save_case(hanging_body().replace("analysis.in_plane", "delaurier")
                 .replace("analysis.tolerance", 1e-11), case)
    controller = tmp_path / "pd.toml"
    controller.write_text(PD)
    return str(case), str(controller)


def test_json_roots_and_margins_match_the_hand_closed_loop(capsys, files):
    code, out, err = run(capsys, "feedback", files[0], "--controller", files[1], *REGION,
                         "--json")
    assert code == 0, err
    data = json.loads(out)
    assert (data["inputs"], data["outputs"], data["sign"]) == (["F_x"], ["x_cm"], -1)
    roots = np.array([complex(*r) for r in data["roots"]["roots"]])
    hand = np.linalg.eigvals(hand_closed_loop()[0])
    order = lambda z: z[np.lexsort((z.real, z.imag))]  # noqa: E731
    np.testing.assert_allclose(order(roots), order(hand), rtol=1e-9)
    assert data["roots"]["certified"] and data["roots"]["count"] == 5
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(hand_loop())
    np.testing.assert_allclose([data["margins"][k] for k in ("pm", "sm", "wgc", "wms")],
                               [pm, sm, wgc, wms], rtol=1e-6)
    assert data["disk_margins"]["loop_at_a_time"]["F_x"] == pytest.approx(
        data["disk_margins"]["DM"])


def test_text_names_the_certificate_and_the_margins(capsys, files):
    code, out, _ = run(capsys, "feedback", files[0], "--controller", files[1], *REGION)
    assert code == 0
    assert "found 5: certified" in out
    assert "phase margin" in out and "disk margin" in out and "deg" in out


@pytest.mark.parametrize("text, field", [
    (PD + "gain = 2\n", "controller.gain"),
    (PD.replace("kp", "num = [1.0]\nkp"), "exactly one form"),
    ("[controller]\ninputs = 'x_cm'\noutputs = 'F_x'\nnum = [1, 2, 3]\nden = [1, 1]\n",
     "proper"),
    (PD.replace(f"derivative_filter = {TAU}", "derivative_filter = 0"),
     "controller.derivative_filter"),
    (PD.replace('"x_cm"', '"psi"'), "plane"),
    (PD.replace(f"kp = {KP}", "kp = nan"), "controller.kp"),
    ("[control]\n", "controller"),
    ("not toml [", "TOML"),
])
def test_bad_controller_files_are_one_line_errors(capsys, files, tmp_path, text, field):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    code, _, err = run(capsys, "feedback", files[0], "--controller", str(bad), *REGION)
    assert field in one_line_error(code, err)


def test_a_missing_controller_file_is_a_one_line_error(capsys, files, tmp_path):
    code, _, err = run(capsys, "feedback", files[0], "--controller",
                       str(tmp_path / "none.toml"))
    one_line_error(code, err)


def test_uncertified_closed_loop_roots_exit_with_status_3(capsys, files, monkeypatch):
    from tethercs.feedback import ClosedLoop

    certified = ClosedLoop.roots
    monkeypatch.setattr(ClosedLoop, "roots", lambda self, region=None: dataclasses.replace(
        certified(self, region), certified=False))
    code, out, _ = run(capsys, "feedback", files[0], "--controller", files[1], *REGION)
    assert code == 3 and "phase margin" in out


def test_a_winch_loop_on_the_paper_lumped_model_is_one_line_naming_the_way_out(capsys,
                                                                               tmp_path):
    # the paper's theory has no lumped model of a tension loop on the winch (improper there)
    controller = tmp_path / "winch.toml"
    controller.write_text('[controller]\ninputs = "tension_anchor"\noutputs = "winch_l"\n'
                          "num = [-2.5e-4]\nden = [1.0, 0.7, 0.25, 0.0]\n")
    code, out, err = run(capsys, "feedback", "delaurier1972", "--controller", str(controller))
    one_line_error(code, err)
    assert "in_plane='coupled'" in err and "winch_l" in err
