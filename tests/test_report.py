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
@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (Debian: apt-get install chromium)")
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
