"""The instructor's side: a Moodle export and a Gradescope export in, summary.csv, a filled
Moodle worksheet, the changes after a rubric change and overview.html out.

The fixtures follow the platforms' documented layouts byte for byte: Moodle's "Download all
submissions" (one folder per student, ``Full Name_<participant>_assignsubmission_file_``, the
upload inside) and its offline grading worksheet (quoted CSV, UTF-8 with a BOM, ``Identifier``
reading ``Participant <number>``); Gradescope's "Export submissions" (``submission_metadata.yml``
with Ruby-symbol keys beside ``submission_<id>`` folders).
"""

from __future__ import annotations

import csv
import io
import json
import shutil
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from vc10.browser.chromium import chromium_path
from vc10.grading.classroom.batch import BatchOptions, SimilarityOptions, grade_batch
from vc10.grading.handin.exports import discover
from vc10.grading.options import GradingOptions

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "submissions"
SHADER = Path("shaders/fragmentShader.js")

WORKSHEET_HEADER = (
    '"Identifier","Full name","Email address","Status","Grade","Maximum Grade","Grade can be changed",'
    '"Last modified (submission)","Last modified (grade)","Feedback comments"\r\n'
)


def _zip_folder(folder: Path, dest: Path, prefix: str) -> Path:
    with zipfile.ZipFile(dest, "w") as zf:
        for p in sorted(folder.rglob("*")):
            rel = p.relative_to(folder).as_posix()
            name = rel if prefix == "." else f"{prefix}/{rel}"
            if p.is_file():
                zf.write(p, name)
            elif not any(p.iterdir()):
                zf.writestr(name + "/", b"")  # an empty folder: a student who handed in nothing
    return dest


def moodle_export(root: Path) -> Path:
    """A Moodle "Download all submissions" folder: five students, each upload as students make it."""
    ex = root / "moodle"
    ada = ex / "Ada Lovelace_100001_assignsubmission_file_"
    ada.mkdir(parents=True)
    _zip_folder(CORPUS / "ok_solution", ada / "exercise11.zip", "exercise11")  # a zip of the folder
    bob = ex / "Bob Brown_100002_assignsubmission_file_"  # loose files, no shaders/ folder
    bob.mkdir()
    shutil.copy(CORPUS / "bad_texture_flipped" / "ex11.js", bob / "ex11.js")
    shutil.copy(CORPUS / "bad_texture_flipped" / SHADER, bob / "fragmentShader.js")
    (ex / "Cleo Empty_100003_assignsubmission_file_").mkdir()  # handed in nothing
    dan = ex / "Dan Deep_100004_assignsubmission_file_" / "W11" / "code"  # the folder, nested
    shutil.copytree(CORPUS / "bad_exponent_40", dan)
    eve = ex / "=HYPERLINK(1)<i>Eve_100005_assignsubmission_file_"  # a name that must stay text
    shutil.copytree(CORPUS / "ok_solution", eve / "ex")
    return ex


def gradescope_export(root: Path) -> Path:
    ex = root / "gradescope"
    for sid, name in ((201, "ok_solution"), (202, "bad_skybox_ignored")):
        shutil.copytree(CORPUS / name, ex / f"submission_{sid}")
    (ex / "submission_metadata.yml").write_text(
        "submission_201:\n"
        "  :submitters:\n"
        "  - :name: Grace Hopper\n"
        "    :sid: '20-111-222'\n"
        "    :email: grace@example.edu\n"
        "  :created_at: 2024-12-12 10:00:00.000000000 +01:00\n"
        "  :score: \n"
        "submission_202:\n"
        "  :submitters:\n"
        "  - :name: Alan Turing\n"
        "    :sid: '20-333-444'\n"
        "    :email: alan@example.edu\n"
        "  :created_at: 2024-12-12 11:00:00.000000000 +01:00\n"
        "  :score: \n",
        encoding="utf-8",
    )
    return ex


def worksheet(root: Path) -> Path:
    rows = [
        '"Participant 100001","Ada Lovelace","ada@example.edu","Submitted for grading","","100.00","Yes","1 December 2024, 10:00","-",""\r\n',
        '"Participant 100002","Bob Brown","bob@example.edu","Submitted for grading","","100.00","Yes","1 December 2024, 10:05","-",""\r\n',
        '"Participant 100003","Cleo Empty","cleo@example.edu","No submission","","100.00","Yes","-","-",""\r\n',
        '"Participant 100004","Dan Deep","dan@example.edu","Submitted for grading","","100.00","Yes","1 December 2024, 11:00","-",""\r\n',
        '"Participant 100005","=HYPERLINK(1)<i>Eve","eve@example.edu","Submitted for grading","","100.00","Yes","-","-",""\r\n',
        '"Participant 100009","Zoë Zürcher","zoe@example.edu","No submission","","100.00","Yes","-","-","kept, as it was"\r\n',
    ]
    path = root / "grades.csv"
    path.write_bytes(b"\xef\xbb\xbf" + (WORKSHEET_HEADER + "".join(rows)).encode("utf-8"))
    return path


def test_exports_are_read_as_the_platforms_lay_them_out(tmp_path):
    entries = {e.identifier: e for e in discover([moodle_export(tmp_path)], tmp_path / "x", SHADER)}
    assert set(entries) == {"100001", "100002", "100003", "100004", "100005"}
    assert entries["100001"].student == "Ada Lovelace" and entries["100001"].path.suffix == ".zip"
    assert entries["100003"].path is None and "holds no files" in entries["100003"].problem
    assert all("/" not in e.key and ".." not in e.key for e in entries.values())
    gs = {e.identifier: e for e in discover([gradescope_export(tmp_path)], tmp_path / "y", SHADER)}
    assert {e.student for e in gs.values()} == {"Grace Hopper", "Alan Turing"} and "20-111-222" in gs


def test_a_moodle_zip_that_climbs_out_is_refused_before_anything_is_extracted(tmp_path):
    from vc10.grading.handin.submission import SubmissionError

    bad = tmp_path / "export.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("Ada_100001_assignsubmission_file_/ex11.js", "x")
        zf.writestr("Ada_100001_assignsubmission_file_/../../evil.js", "x")
    with pytest.raises(SubmissionError, match="climbs out"):
        discover([bad], tmp_path / "x", SHADER)
    assert not (tmp_path / "evil.js").exists()


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    ex = moodle_export(root)
    export_zip = _zip_folder(ex, root / "moodle.zip", ".")  # as Moodle hands it out
    sheet = worksheet(root)
    out = root / "out"
    rows, code = grade_batch([export_zip], out, BatchOptions(moodle_worksheet=sheet), progress=None)
    return root, out, rows, code, sheet


@pytest.mark.gl
def test_the_rows_are_keyed_by_student_with_a_column_per_test_and_its_cause(graded):
    root, out, rows, code, _ = graded
    assert code == 0
    by = {r["identifier"]: r for r in rows}
    assert by["100001"]["score"] == 100 and by["100002"]["score"] == 75 and by["100004"]["score"] == 75
    assert by["100003"]["exit"] == "no submission" and by["100003"]["score"] == 0
    with (out / "summary.csv").open(newline="", encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    bob = next(r for r in table if r["identifier"] == "100002")
    assert bob["student"] == "Bob Brown" and bob["Task 2: Texture"] == "0" and bob["Task 1: Phong"] == "25"
    assert "flipped vertically" in bob["Task 2: Texture: cause"]
    eve = next(r for r in table if r["identifier"] == "100005")
    assert eve["student"].startswith("'=")  # text in a spreadsheet, never a formula


def _words(rows: list[dict]) -> dict[str, tuple[dict[str, str], str]]:
    return {r["folder"]: ({n: t["cause"] for n, t in r["tests"].items()}, r["problem"]) for r in rows}


@pytest.mark.gl
def test_the_rows_words_are_what_each_results_json_leads_with_and_a_rerun_keeps_them(graded, tmp_path):
    """The rows' causes and problems come from the grades' fields; on these real grades they are
    what the class book read off results.json before (each failed test's output's first line; the
    overall output's, after the line naming the student, where the exit code is not 0). A re-run
    that keeps every grade keeps them: from the rows its run wrote, and without that summary.json,
    from each grade's causes.json."""
    root, out, rows, code, sheet = graded
    for r in rows:
        res = json.loads((out / r["folder"] / "results.json").read_text(encoding="utf-8"))
        for t in res["tests"]:
            first = "" if t["status"] == "passed" else t["output"].split("\n", 1)[0].strip()
            assert r["tests"][t["name"]]["cause"] == first, (r["folder"], t["name"])
        said = res["output"].split("\n")[1 if res.get("extra_data", {}).get("student") else 0]
        assert r["problem"] == ("" if r["exit"] == 0 else said) or r["exit"] == "no submission", r
    assert any(t["cause"] for r in rows for t in r["tests"].values())
    again = tmp_path / "again"
    shutil.copytree(out, again)
    for summary in (True, False):
        if not summary:
            (again / "summary.json").unlink()
        kept, _ = grade_batch([root / "moodle.zip"], again, BatchOptions(moodle_worksheet=sheet), progress=None)
        assert {r["exit"] for r in kept} == {"skipped (already graded)", "no submission"}
        assert _words(kept) == _words(rows), summary


@pytest.mark.gl
def test_the_worksheet_is_filled_for_the_graded_and_byte_for_byte_the_same_elsewhere(graded):
    root, out, rows, code, sheet = graded
    before, after = sheet.read_bytes(), (out / "moodle_worksheet.csv").read_bytes()
    assert after.startswith(b"\xef\xbb\xbf")
    old_lines, new_lines = before.split(b"\r\n"), after.split(b"\r\n")
    assert old_lines[0] == new_lines[0]  # the header, its order and quoting
    filled = list(csv.reader(io.StringIO(after.decode("utf-8-sig"))))
    head = filled[0]
    by = {r[0]: dict(zip(head, r)) for r in filled[1:]}
    assert by["Participant 100001"]["Grade"] == "100.00" and by["Participant 100002"]["Grade"] == "75.00"
    assert (
        "Task 2: Texture: 0/25. Your texture looks flipped vertically" in by["Participant 100002"]["Feedback comments"]
    )
    for ident in ("Participant 100001", "Participant 100002"):  # filled: the columns before Grade as they were
        old = next(line for line in old_lines if line.startswith(f'"{ident}"'.encode()))
        new = next(line for line in new_lines if line.startswith(f'"{ident}"'.encode()))
        prefix, rest = old.split(b',"",', 1)  # the empty Grade, then the rest of the record
        assert new.startswith(prefix + b',"') and rest.split(b',"-",')[0] in new
    for ident in ("Participant 100003", "Participant 100009"):  # not graded: the raw record is kept
        raw = next(line for line in old_lines if line.startswith(f'"{ident}"'.encode()))
        assert raw in new_lines
    assert "Zoë Zürcher" in after.decode("utf-8-sig")
    eve = by["Participant 100005"]
    assert eve["Full name"] == "=HYPERLINK(1)<i>Eve" and not eve["Feedback comments"].startswith("=")


@pytest.mark.gl
def test_a_rubric_change_lists_who_changed_by_how_much_and_in_which_test(graded, tmp_path):
    root, out, rows, code, sheet = graded
    rubric = tmp_path / "r.toml"
    rubric.write_text("[phong]\nexponents = [50, 40]\n")  # accept the exponent-40 answer
    new = tmp_path / "again"
    rows2, _ = grade_batch(
        [root / "moodle.zip"], new, BatchOptions(GradingOptions(rubric=rubric), compare_with=out), progress=None
    )
    changes = json.loads((new / "summary.json").read_text())["changes"]
    assert [(c["student"], c["delta"]) for c in changes] == [("Dan Deep", 25.0)]
    assert "Task 1: Phong: 0.0 -> 25.0" in changes[0]["tests"]
    assert (new / "changes.csv").read_text().splitlines()[1].startswith("Dan_Deep_100004,Dan Deep,75,100,25")
    assert rows2 and all(r["folder"] for r in rows2)


@pytest.mark.gl
def test_a_gradescope_export_is_graded_by_student(tmp_path):
    out = tmp_path / "out"
    rows, code = grade_batch([gradescope_export(tmp_path)], out, BatchOptions(overview=False), progress=None)
    by = {r["student"]: r for r in rows}
    assert by["Grace Hopper"]["score"] == 100 and by["Alan Turing"]["score"] == 75
    assert by["Alan Turing"]["identifier"] == "20-333-444"
    assert "Graded for Alan Turing." in json.loads((out / "submission_202" / "results.json").read_text())["output"]


@pytest.mark.gl
def test_the_overview_loads_in_a_browser_its_links_resolve_and_its_numbers_are_the_summarys(graded, chromium):

    root, out, rows, code, _ = graded
    page_path = out / "overview.html"
    with (out / "summary.csv").open(newline="", encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    errors: list[str] = []
    with _browser_page(errors) as page:
        page.goto(page_path.as_uri())
        links = page.eval_on_selector_all("a", "as => as.map(a => a.getAttribute('href'))")
        page_ids = page.eval_on_selector_all("[id]", "es => es.map(e => e.id)")
        n = int(page.inner_text("#n-submissions"))
        scores = page.eval_on_selector_all(".card", "cs => cs.map(c => Number(c.dataset.score))")
        texture = page.get_attribute('#tests tr[data-test="Task 2: Texture"]', "data-passed")
        names = page.inner_text("#gallery")
        broken_images = page.evaluate(
            "() => [...document.images].filter(i => !i.complete || i.naturalWidth === 0).length"
        )
    assert errors == []
    ids = set(page_ids)
    assert links and all((out / h).is_file() if not h.startswith("#") else h[1:] in ids for h in links), links
    assert n == len(table) and sorted(scores, reverse=True) == scores
    assert sorted(scores) == sorted(float(r["score"]) for r in table if r["exit"] != "no submission")
    assert int(texture) == sum(r["Task 2: Texture"] == "25" for r in table)
    assert "=HYPERLINK(1)<i>Eve" in names and broken_images == 0  # escaped: shown, not markup


@pytest.mark.parametrize("wrong", ["compare-with a folder without summary.json", "a worksheet without Identifier"])
def test_a_wrong_optional_input_is_refused_before_anyone_is_graded(tmp_path, wrong):
    """It was read after the batch: a ValueError's traceback (exit 1), and no summary.csv for
    the submissions just graded."""
    import subprocess
    import sys

    out = tmp_path / "out"
    if wrong.startswith("compare-with"):
        (tmp_path / "old").mkdir()
        extra, words = ["--compare-with", str(tmp_path / "old")], "no summary of an earlier grade-batch there"
    else:
        sheet = tmp_path / "sheet.csv"
        sheet.write_text("Full name,Grade,Feedback comments\nAda,,\n", encoding="utf-8")
        extra, words = ["--moodle-worksheet", str(sheet)], "no `Identifier` column"
    r = subprocess.run(
        [sys.executable, "-m", "vc10.cli", "grade-batch", str(HERE / "submissions" / "ok_solution"), "--out", str(out)]
        + extra,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not out.exists()  # nobody graded


@pytest.mark.gl
def test_the_overview_keeps_no_submission_apart_from_a_zero_and_speaks_per_test(graded):
    """Issue 30: the empty hand-in (Cleo) and the worksheet's participant with no export row (Zoë)
    are listed apart and counted nowhere; each test has its mean points and pass rate; full marks
    have a bar of their own; the axes are labelled; "To look at" appears only with a reason."""
    import re

    root, out, rows, code, _ = graded
    page = (out / "overview.html").read_text()
    graded_rows = [r for r in rows if r["exit"] != "no submission"]
    assert re.search(r'id="n-graded">(\d+)<', page).group(1) == str(len(graded_rows))
    mean = sum(r["score"] for r in graded_rows) / len(graded_rows)
    assert f'id="mean">{mean:.1f}<' in page
    missing = page[page.index('<table id="missing">') : page.index("</table>", page.index('<table id="missing">'))]
    assert "Cleo Empty" in missing and "Zoë Zürcher" in missing and "in the worksheet, not in the export" in missing
    assert "Cleo Empty" not in page[page.index('id="gallery"') :]
    bars = dict(re.findall(r'data-label="([^"]+)" data-count="(\d+)"', page))
    assert bars["100"] == str(sum(r["score"] == 100 for r in graded_rows)) and bars["90-99"] == "0"
    assert sum(int(c) for c in bars.values()) == len(graded_rows)
    assert ">total points<" in page and ">students<" in page
    texture = re.search(r'data-test="Task 2: Texture" data-passed="(\d+)" data-of="(\d+)" data-mean="([\d.]+)"', page)
    done = [r["tests"]["Task 2: Texture"] for r in graded_rows if "Task 2: Texture" in r["tests"]]
    assert int(texture.group(2)) == len(done) and float(texture.group(3)) == pytest.approx(
        sum(t["score"] for t in done) / len(done), abs=0.005
    )
    assert ("To look at" in page) == any(r["human_look"] or r["graders_fault"] for r in rows)
    assert "course solution</span>" in page and "click a pair to see it larger" in page
    summary = json.loads((out / "summary.json").read_text())
    assert summary["worksheet"]["participants_without_a_submission"] == [
        {"identifier": "100009", "student": "Zoë Zürcher"}
    ]


# --- spreadsheet cells that a spreadsheet must not run (issue 39) -------------------------------


@pytest.mark.parametrize(
    ("value", "written"),
    [
        ("=HYPERLINK(1)", "'=HYPERLINK(1)"),
        ("+A1", "'+A1"),
        ("-2_3", "'-2_3"),  # float() reads it as -23: a number to Python, a formula to a spreadsheet
        ("@SUM(A1)", "'@SUM(A1)"),
        ("\tx", "'\tx"),
        ("\rx", "'\rx"),
        ("-inf", "'-inf"),
        ("-2.5", "-2.5"),
        ("1e-06", "1e-06"),
        (-2.5, "-2.5"),
        (25.0, "25"),
        ("Ada", "Ada"),
        ("x;=1+1", "x;'=1+1"),  # a spreadsheet splitting on ; gets a cell =1+1
        ("a\t=1", "a\t'=1"),
        ("a, -cmd|' /C calc'!A0", "a, '-cmd|' /C calc'!A0"),
        ("b|@SUM(A1)", "b|'@SUM(A1)"),
        ("got (0.5, -0.2) at x", "got (0.5, -0.2) at x"),  # a negative number: no formula anywhere
        ("=a;+b", "'=a;'+b"),
    ],
)
def test_a_text_cell_a_spreadsheet_would_run_gets_an_apostrophe_and_a_number_stays(value, written):
    from vc10.grading.spreadsheet import cell

    assert cell(value) == written


def test_a_hand_in_named_like_a_formula_stays_text_in_summary_csv(tmp_path):
    from vc10.grading.classroom import classbook

    root = tmp_path / "class"
    root.mkdir()
    shutil.copy(CORPUS / "ok_shader_only.js", root / "-2+3.js")
    (entry,) = discover([root], tmp_path / "x", SHADER)
    classbook.write_summary(tmp_path, [classbook.row(entry, None, "x")], ["Task 1: Phong"])
    first = next(csv.DictReader(io.StringIO((tmp_path / "summary.csv").read_text(encoding="utf-8"))))
    assert first["submission"] == "'-2+3" and first["folder"] == "'-2_3"


def test_similarity_csv_names_are_text_too(tmp_path):
    """A Moodle name that starts with = in similarity.csv: a pair of one hand-in and its copy."""
    from vc10.exercise.lighting import LIGHTING
    from vc10.grading.classroom import classbook
    from vc10.grading.similarity import output
    from vc10.grading.similarity.classwide import compare_class

    ex = tmp_path / "moodle"
    shutil.copytree(CORPUS / "ok_mat3_tbn", ex / "=HYPERLINK(1)<i>Eve_100005_assignsubmission_file_" / "ex")
    shutil.copytree(CORPUS / "ok_mat3_tbn", ex / "Bob Brown_100002_assignsubmission_file_" / "ex")
    shutil.copytree(CORPUS / "ok_js_scale_and_add", ex / "Cleo Cole_100003_assignsubmission_file_" / "ex")
    entries = discover([ex], tmp_path / "x", SHADER)
    found = compare_class(entries, [], tmp_path / "s", LIGHTING)
    output.write(tmp_path, found, [classbook.row(e, None, "x") for e in entries])
    table = list(csv.DictReader(io.StringIO((tmp_path / "similarity.csv").read_text(encoding="utf-8"))))
    normals = [r for r in table if r["task"] == "Task 3: Normal mapping"]
    assert len(normals) == 1 and "'=HYPERLINK(1)<i>Eve" in (normals[0]["a_student"], normals[0]["b_student"])
    assert float(normals[0]["share_percent"]) == 100 and (tmp_path / normals[0]["page"]).is_file()


@pytest.mark.gl
def test_similar_hand_ins_and_a_kept_grade_in_the_overview_pages_that_load_offline(tmp_path):
    """Issue 39 end to end: two students handed in the same normal mapping, one of them the
    published solution's JavaScript; the overview lists them per task, neutrally, each linking to
    a side-by-side page with the shared text marked; a re-run on a worksheet in which the TA
    changed one grade keeps that grade and says so, in changes.csv and the overview."""

    ex = tmp_path / "moodle"
    shutil.copytree(CORPUS / "ok_mat3_tbn", ex / "=HYPERLINK(1)<i>Eve_100005_assignsubmission_file_" / "ex")
    shutil.copytree(CORPUS / "ok_mat3_tbn", ex / "Bob Brown_100002_assignsubmission_file_" / "ex")
    shutil.copytree(CORPUS / "ok_js_scale_and_add", ex / "Cleo Cole_100003_assignsubmission_file_" / "ex")
    refs = tmp_path / "Solutions"
    shutil.copytree(CORPUS / "ok_js_scale_and_add", refs / "W11")
    rows = [
        '"Participant 100002","Bob Brown","b@x","-","","100.00","Yes","-","-",""\r\n',
        '"Participant 100003","Cleo Cole","c@x","-","","100.00","Yes","-","-",""\r\n',
        '"Participant 100005","=HYPERLINK(1)<i>Eve","e@x","-","","100.00","Yes","-","-",""\r\n',
    ]
    sheet = tmp_path / "grades.csv"
    sheet.write_bytes(b"\xef\xbb\xbf" + (WORKSHEET_HEADER + "".join(rows)).encode("utf-8"))
    out = tmp_path / "out"
    _, code = grade_batch(
        [ex], out, BatchOptions(moodle_worksheet=sheet, similarity=SimilarityOptions((refs,))), progress=None
    )
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    listed = {(p["task"], p["reference"]) for p in summary["similarity"]["pairs"]}
    # Eve and Bob: the same normal mapping and tangents; Cleo and the published W11: tangents
    assert ("Task 3: Normal mapping", False) in listed and ("Task 3: Tangents (JavaScript)", True) in listed
    assert all(r["score"] == 100 for r in summary["submissions"])  # similarity changes no grade
    page = (out / "overview.html").read_text()
    # a class of three and a reference: too few hand-ins to weigh by rarity, and said so
    assert "are 100 % alike in their Task 3: Normal mapping region (all their code" in page
    assert "too few hand-ins to weigh by rarity" in page and "copied" not in page.lower()

    # round 2: the worksheet downloaded again, Bob's grade changed by hand in Moodle
    again = (out / "moodle_worksheet.csv").read_bytes().decode("utf-8-sig")
    bob = next(line for line in again.split("\r\n") if "Participant 100002" in line)
    changed = again.replace(bob, bob.replace('"100.00","100.00"', '"55.00","100.00"', 1))
    assert changed != again
    sheet2 = tmp_path / "grades-again.csv"
    sheet2.write_bytes(b"\xef\xbb\xbf" + changed.encode("utf-8"))
    out2 = tmp_path / "out2"
    shutil.copytree(out, out2)  # already graded: the re-run reads the results
    grade_batch(
        [ex],
        out2,
        BatchOptions(moodle_worksheet=sheet2, compare_with=out, similarity=SimilarityOptions((refs,))),
        progress=None,
    )
    filled = {r[0]: r for r in csv.reader(io.StringIO((out2 / "moodle_worksheet.csv").read_text("utf-8-sig")))}
    assert filled["Participant 100002"][4] == "55.00" and filled["Participant 100003"][4] == "100.00"
    changes = list(csv.DictReader(io.StringIO((out2 / "changes.csv").read_text(encoding="utf-8"))))
    assert [(c["student"], c["worksheet"]) for c in changes] == [
        ("Bob Brown", "kept the grade you entered: 55.00; vc10 now gives 100.00")
    ]
    overview = out2 / "overview.html"
    assert "kept the grade you entered: 55.00; vc10 now gives 100.00" in overview.read_text()

    errors: list[str] = []
    with _browser_page(errors) as page:
        page.goto(overview.as_uri())
        section = page.inner_text("#similar-h") and page.eval_on_selector_all(
            "section.similar", "ss => ss.map(s => [s.dataset.task, Number(s.dataset.pairs)])"
        )
        pair_links = page.eval_on_selector_all("section.similar a", "as => as.map(a => a.getAttribute('href'))")
        normals = page.get_attribute('section.similar[data-task="Task 3: Normal mapping"] a', "href")
        page.goto((out2 / str(normals)).as_uri())
        heading = page.inner_text("#sentence")
        sides = page.eval_on_selector_all("section.side", "ss => ss.map(s => s.dataset.who)")
        marked = page.eval_on_selector_all("mark", "ms => ms.map(m => m.textContent)")
    assert errors == []
    # Eve and Bob; Cleo and W11 (the same file); unweighed, the one-line Task 2 that all four
    # wrote alike is every pair's (6)
    assert dict(section)["Task 3: Normal mapping"] == 2 and dict(section)["Task 2: Texture"] == 6
    assert all((out2 / h).is_file() for h in pair_links)
    assert heading.startswith(("=HYPERLINK(1)<i>Eve and Bob Brown", "Bob Brown and =HYPERLINK(1)<i>Eve"))
    assert "=HYPERLINK(1)<i>Eve" in sides and "mat3(T, B, N)" in "".join(marked)  # escaped: text, not markup


@contextmanager
def _browser_page(errors: list[str]) -> Iterator[Any]:
    """A page of headless Chromium whose console errors and uncaught exceptions go to ``errors``."""
    from playwright.sync_api import sync_playwright

    from vc10.browser.chromium import CHROMIUM_ARGS

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium_path(), headless=True, args=CHROMIUM_ARGS)
        page = browser.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        try:
            yield page
        finally:
            browser.close()
