"""The HTML report as a browser shows it: headless Chromium renders every figure, no script error.

Skipped where no Chromium is installed (the report is a static page; this checks what a reader
sees, beyond the markup the other report tests read).
"""

import re
import shutil
import subprocess

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")


def _chromium(*args, tmp_path):
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
               "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=120)


def test_report_renders_every_figure_without_console_errors(tmp_path, hostile_report):
    # the shared report (conftest): its name ends in a script, its description would open an
    # image with a script
    assert hostile_report.name.endswith("<script>alert(1)</script>")
    assert hostile_report.description.startswith('"><img src=x onerror=alert(1)>')
    page = hostile_report.path
    # the DOM after the page's own processing: the figures are there and decoded images
    dom = _chromium("--dump-dom", page.as_uri(), tmp_path=tmp_path)
    assert dom.returncode == 0, dom.stderr[-2000:]
    embedded = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,', dom.stdout)
    expected = len(re.findall(r"<figure id=", page.read_text(encoding="utf-8")))
    assert expected >= 9 and len(embedded) == expected
    # the case's markup stays text: no element it names, its text visible
    assert "<script>alert(1)</script>" not in dom.stdout
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in dom.stdout
    assert '<img src="x"' not in dom.stdout
    console = [line for line in dom.stderr.splitlines()
               if "CONSOLE" in line or "Uncaught" in line]
    assert console == []
    # a screenshot: the page paints (a PNG of real size)
    shot = tmp_path / "page.png"
    run = _chromium(f"--screenshot={shot}", "--window-size=1200,3000", page.as_uri(),
                    tmp_path=tmp_path)
    assert run.returncode == 0 and shot.stat().st_size > 20000
