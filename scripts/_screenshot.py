"""Headless Chromium's screenshot of a local page, for the docs' pictures (scripts/*_screenshot.py)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path


def chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        raise SystemExit("needs Chromium (Debian: apt-get install chromium)")
    return found


def screenshot(page: Path, out: Path, width: int, height: int, profile: Path) -> None:
    """The top ``width`` x ``height`` pixels of ``page`` as ``out`` (PNG)."""
    subprocess.run(
        [
            chromium(),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--window-size={width},{height}",
            f"--screenshot={out.resolve()}",
            page.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
