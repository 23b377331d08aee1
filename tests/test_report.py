"""The HTML report: self-contained, loads in headless Chromium without console errors."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from vc10.cli import main
from vc10.core.images import load_rgba, save_png

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--enable-logging=stderr",
    "--v=0",
    "--window-size=1000,900",
]


def _frames(tmp_path: Path) -> tuple[Path, Path]:
    a = np.full((60, 80, 4), 255, np.uint8)
    a[..., :3] = 40
    b = a.copy()
    b[20:30, 20:40, :3] = 220
    return save_png(tmp_path / "expected.png", a), save_png(tmp_path / "obtained.png", b)


def test_report_is_self_contained(tmp_path):
    exp, obt = _frames(tmp_path)
    report = tmp_path / "report.html"
    assert main(["compare", str(exp), str(obt), "--report", str(report)]) == 1
    text = report.read_text()
    assert "<table" in text and "MISMATCH" in text and text.count("data:image/png;base64,") == 4
    assert not re.search(r"""(src|href)=["'](?!data:|#)""", text)  # nothing fetched from outside


def _chromium(tmp_path: Path, page: Path, shot: Path) -> str:
    r = subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}", page.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return r.stderr


@pytest.mark.gl
@pytest.mark.usefixtures("chromium")
def test_report_in_headless_chromium(tmp_path):
    # The console check can fail: a page that logs an error is caught.
    control = tmp_path / "control.html"
    control.write_text('<html><body><script>console.error("vc10-control")</script></body></html>')
    assert "vc10-control" in _chromium(tmp_path, control, tmp_path / "control.png")

    exp, obt = _frames(tmp_path)
    report = tmp_path / "report.html"
    main(["compare", str(exp), str(obt), "--report", str(report)])
    shot = tmp_path / "shot.png"
    log = _chromium(tmp_path, report, shot)
    console = [line for line in log.splitlines() if ":CONSOLE" in line]
    assert not console, console
    img = load_rgba(shot)[..., :3].astype(int)
    assert img.shape[:2] == (900, 1000)
    # The page is not blank: dark text and the table's borders on a white background, and the
    # red "fail" status colour (#b00020) of the summary table is on screen.
    assert (img.sum(-1) < 200).mean() > 0.002
    red = np.abs(img - [176, 0, 32]).max(-1) < 40
    assert red.sum() > 20


@pytest.mark.gl
def test_a_grade_report_shows_the_whole_frames_with_the_crop_and_the_counterexample(tmp_path):
    """Issue "Feedback that teaches": each failing task's whole frame beside the solution's, the
    crop marked, the probe's counterexample beside the pictures; the student's paths relative."""
    import base64
    import io
    import json
    import re
    import subprocess
    import sys

    from PIL import Image

    sub = Path(__file__).resolve().parent / "submissions" / "bad_tb_swapped"
    out, report = tmp_path / "r.json", tmp_path / "r.html"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "vc10.cli",
            "grade",
            str(sub),
            "--out",
            str(out),
            "--report",
            str(report),
            "--webgl",
            "rules",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    page = report.read_text()
    assert page.count("<figcaption>course solution, whole frame (the crop marked)") == 1
    assert page.count("<figcaption>yours, whole frame (the crop marked)") == 1
    assert "<h3>Counterexample</h3>" in page and "<tr><td>inputs</td><td>world_tang = (" in page
    # the marked whole frame carries the magenta rectangle
    uri = re.search(
        r'alt="[^"]*the course solution&#39;s whole frame, the crop marked[^"]*" src="data:image/png;base64,([^"]+)"',
        page,
    )
    img = np.asarray(Image.open(io.BytesIO(base64.b64decode(uri.group(1)))).convert("RGB")).astype(int)
    magenta = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] > 200)
    assert magenta.sum() > 100
    res = json.loads(out.read_text())
    assert str(tmp_path) not in json.dumps(res) and str(sub.parent) not in res["output"]
    assert "bad_tb_swapped/shaders/fragmentShader.js" in res["output"]
