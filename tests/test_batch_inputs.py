"""Exports and command lines as the course staff really use them (issue 30): a zip inside the
upload's zip, zip names without the UTF-8 flag, a worksheet passed as the export, names as
written, the reason in summary.csv's problem column, and options that explain themselves."""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from vc10.cli import build_parser
from vc10.grading.handin.exports import discover
from vc10.grading.handin.submission import SubmissionError, read_submission

CORPUS = Path(__file__).resolve().parent / "submissions"
SHADER = Path("shaders/fragmentShader.js")


def _vc10(*args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vc10.cli", *map(str, args)], capture_output=True, text=True, timeout=300, **kw
    )


def zip_folder(folder: Path, dest: Path, prefix: str = "") -> Path:
    with zipfile.ZipFile(dest, "w") as zf:
        for p in sorted(folder.rglob("*")):
            if p.is_file():
                zf.write(p, f"{prefix}{p.relative_to(folder).as_posix()}")
    return dest


def test_a_zip_inside_the_zip_handed_in_is_opened(tmp_path):
    inner = zip_folder(CORPUS / "ok_solution", tmp_path / "exercise11.zip", "exercise11/")
    outer = tmp_path / "upload.zip"
    with zipfile.ZipFile(outer, "w") as zf:
        zf.write(inner, "exercise11.zip")
    sub = read_submission(outer, tmp_path / "scratch")
    assert sub.fragment.label == "upload.zip/exercise11.zip/exercise11/shaders/fragmentShader.js"
    assert sub.javascript is not None and sub.javascript_label.endswith("exercise11/ex11.js")


def test_zip_names_without_the_utf8_flag_are_read_as_utf8_where_they_are(tmp_path):
    """Info-ZIP (and macOS' Archive Utility) write UTF-8 names without the flag; zipfile reads
    them as cp437 ("Chlo├⌐"), Info-ZIP's unzip as UTF-8."""
    made = zip_folder(CORPUS / "ok_solution", tmp_path / "made.zip", "ChloXX/")
    raw = made.read_bytes().replace(b"ChloXX/", "Chloé/".encode())  # same length: 6 bytes
    z = tmp_path / "chloe.zip"
    z.write_bytes(raw)
    with zipfile.ZipFile(z) as zf:
        assert not zf.infolist()[0].flag_bits & 0x800 and zf.namelist()[0].startswith("Chlo├⌐")
    sub = read_submission(z, tmp_path / "scratch")
    assert sub.fragment.label == "chloe.zip/Chloé/shaders/fragmentShader.js"


def test_a_worksheet_given_as_the_export_is_refused_naming_the_option(tmp_path):
    sheet = tmp_path / "grades.csv"
    sheet.write_text('"Identifier","Full name","Grade","Maximum Grade","Feedback comments"\n', encoding="utf-8")
    with pytest.raises(SubmissionError, match="--moodle-worksheet"):
        discover([sheet], tmp_path / "x", SHADER)
    r = _vc10("grade-batch", sheet, "--out", tmp_path / "out")
    assert r.returncode == 2 and "--moodle-worksheet" in r.stderr and not (tmp_path / "out").exists()


def _actions(parser: argparse.ArgumentParser, *path: str) -> list[argparse.Action]:
    for name in path:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices[name]
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]


@pytest.mark.parametrize("command", [("grade",), ("grade-batch",), ("gradescope", "build")])
def test_every_grading_option_has_help(command):
    for action in _actions(build_parser(), *command):
        assert action.help and action.help != argparse.SUPPRESS, (command, action.dest)


def test_grade_batch_help_names_the_export_forms():
    r = _vc10("grade-batch", "--help")
    assert r.returncode == 0
    for words in ("Moodle", "Download all submissions", "Gradescope", "submission_metadata.yml", "--moodle-worksheet"):
        assert words in r.stdout, words


@pytest.mark.gl
def test_an_assets_folder_that_does_not_exist_says_so_and_prints_no_score(tmp_path):
    r = _vc10("grade", CORPUS / "ok_solution", "--assets", tmp_path / "nope", "--out", tmp_path / "r.json")
    assert r.returncode == 3 and "nope: no such folder" in r.stderr
    assert "score" not in r.stdout and "0/25" not in r.stdout and "not graded" in r.stdout


@pytest.mark.gl
def test_a_batch_names_what_it_grades_against_the_reason_and_names_as_written(tmp_path):
    """No --assets: said loudly; a hand-in that cannot be graded: its reason in `problem`, not
    the "Graded for" line; a name with letters no file-safe key keeps: as written, with its folder."""
    root = tmp_path / "class"
    shutil.copytree(CORPUS / "ok_solution", root / "Gül Deneme")
    (root / "Bruno Beispiel").mkdir(parents=True)
    (root / "Bruno Beispiel" / "notes.txt").write_text("I ran out of time\n")
    out = tmp_path / "out"
    r = _vc10("grade-batch", root, "--out", out, "--no-overview")
    assert "WARNING: no --assets" in r.stderr and "vc10's own generated scene" in r.stderr
    assert "Gül Deneme" in r.stderr  # the progress line names the hand-in as written
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scene"].startswith("vc10's own generated scene")
    with (out / "summary.csv").open(newline="", encoding="utf-8") as f:
        table = {r["submission"]: r for r in csv.DictReader(f)}
    assert table["Gül Deneme"]["folder"] == "G_l_Deneme" and (out / "G_l_Deneme" / "results.json").is_file()
    bruno = table["Bruno Beispiel"]
    assert bruno["problem"] and not bruno["problem"].startswith("Graded for"), bruno


@pytest.mark.gl
def test_the_reason_not_the_name_line_in_a_gradescope_exports_problem_column(tmp_path):
    ex = tmp_path / "gradescope"
    (ex / "submission_301").mkdir(parents=True)
    (ex / "submission_301" / "notes.txt").write_text("nothing here\n")
    (ex / "submission_metadata.yml").write_text(
        "submission_301:\n  :submitters:\n  - :name: Bruno Beispiel\n    :sid: '20-555-666'\n", encoding="utf-8"
    )
    from vc10.grading.classroom.batch import BatchOptions, grade_batch

    rows, _ = grade_batch([ex], tmp_path / "out", BatchOptions(jobs=1, overview=False), progress=None)
    assert rows[0]["student"] == "Bruno Beispiel"
    assert rows[0]["problem"] and "Graded for" not in rows[0]["problem"], rows[0]["problem"]


def test_a_hand_in_of_mode_0600_is_copied_readable_for_the_sandbox_account(tmp_path):
    """On Gradescope a zip's members may arrive 0600 and a folder 0700: the child, another
    account, could read neither (a student's 0 for one cause, an error for the other). The parent
    hands it a copy it can read, the same way for both; links are never followed."""
    import os
    import stat

    from vc10.grading.sandbox.accounts import readable_copy

    sub = tmp_path / "submission"
    shutil.copytree(CORPUS / "ok_solution", sub)
    (sub / "link").symlink_to("/etc/passwd")
    for p in sub.rglob("*"):
        if not p.is_symlink():
            p.chmod(0o700 if p.is_dir() else 0o600)
    sub.chmod(0o700)
    copy = readable_copy(sub, tmp_path / "work" / "handed-in")
    assert copy.name == "submission" and not (copy / "link").exists()
    for p in [copy, *copy.rglob("*")]:
        mode = stat.S_IMODE(p.stat().st_mode)
        assert mode == (0o755 if p.is_dir() else 0o644), (p, oct(mode))
    assert (copy / SHADER).read_bytes() == (CORPUS / "ok_solution" / SHADER).read_bytes()
    assert read_submission(copy, tmp_path / "s").fragment.label == "submission/shaders/fragmentShader.js"
    one = tmp_path / "alice.zip"
    zip_folder(CORPUS / "ok_solution", one)
    one.chmod(0o600)
    assert stat.S_IMODE(readable_copy(one, tmp_path / "w2").stat().st_mode) == 0o644
    assert os.access(copy / SHADER, os.R_OK)
