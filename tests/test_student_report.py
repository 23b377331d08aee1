"""The student's report (issue 29): one section per test with its own pictures, a headline and a
counterexample table, how it was graded folded away, a picture for Task 1, names as the student
knows them, and a page that opens offline and passes the basics of an accessibility check."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

from vc10.grading.handin.submission import read_submission
from vc10.grading.outcome import Outcome
from vc10.grading.report import student

CORPUS = Path(__file__).resolve().parent / "submissions"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class Page(HTMLParser):
    """The parts of a page the checks read: headings, images by section, ids, links."""

    def __init__(self) -> None:
        super().__init__()
        self.headings: list[int] = []
        self.images: dict[str, list[dict[str, str]]] = {}
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.section = ""
        self.svg_titles = 0

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "section":
            self.section = a.get("id", "")
        if re.fullmatch(r"h[1-6]", tag):
            self.headings.append(int(tag[1]))
        if tag == "img":
            self.images.setdefault(self.section, []).append(a)
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        if tag == "title" and self.section:
            self.svg_titles += 1


def parse(text: str) -> Page:
    p = Page()
    p.feed(text)
    return p


def outcome(summary: str = "Your txtColor is <b>grey</b>.") -> tuple[Outcome, dict]:
    task = {
        "max_score": 25.0,
        "task": 2,
        "tag": "task2",
        "name": "Task 2: Texture",
        "passed": False,
        "summary": summary,
        "change": "The exercise's txtColor is texture2D(uSamplerTexture, texCoord), as it is.",
        "output": [
            "The exercise's txtColor is texture2D(uSamplerTexture, texCoord), as it is.",
            "Counterexample:\ninputs: texCoord = (0.5, 0.5)\nyours: txtColor = (0.3, 0.3, 0.3)\nexpected: from uSamplerTexture",
            "Also: one\nline break kept.",
        ],
        "region": "found by its markers",
        "method": "rendered your file",
        "details": ["differs in 5 of 5 renders; worst: MISMATCH: RMS 18.5"],
        "evidence": [],
        "counterexample": {
            "inputs": "texCoord = (0.5, 0.5)",
            "yours": "txtColor = (0.3, 0.3, 0.3)",
            "expected": "from uSamplerTexture",
        },
    }
    res = {"score": 0, "tests": [{"name": "Task 2: Texture", "score": 0, "max_score": 25}], "output": ""}
    return Outcome.from_json({"status": "graded", "tasks": [task], "notes": []}), res


def test_a_section_leads_with_the_headline_then_what_to_change_then_the_counterexample_table():
    page = student.render(*outcome(), who="Bruno Beispiel")
    head = page.index("Your txtColor is")
    change = page.index("<h3>What to change</h3>")
    table = page.index('<table class="example">')
    details = page.index("<summary>How it was graded</summary>")
    assert head < change < table < details
    rows = re.findall(r"<tr><td>(\w+)</td><td>([^<]*)</td>", page[table:])
    assert rows == [
        ("inputs", "texCoord = (0.5, 0.5)"),
        ("yours", "txtColor = (0.3, 0.3, 0.3)"),
        ("expected", "from uSamplerTexture"),
    ]
    assert "Counterexample:" not in page  # the output's line of it: the table says it
    # the metrics only inside the folded part, the change only once in the section
    assert page.index("MISMATCH: RMS") > details and page.count("as it is.") == 1
    assert "white-space: pre-line" in page and "one\nline break kept." in page


def test_the_page_is_autoescaped():
    page = student.render(*outcome("Your <script>alert(1)</script> txtColor"), who="<img src=x>")
    assert "<script>alert(1)" not in page and "&lt;script&gt;" in page
    assert "<img src=x>" not in page


def test_pass_and_fail_are_said_in_words_not_only_by_colour():
    page = student.render(*outcome(), who="x")
    assert "✗ failed" in page and page.count('class="status failed"') == 2


def test_a_moodle_upload_folder_is_not_part_of_the_names_the_student_reads(tmp_path):
    upload = tmp_path / "Bruno Beispiel_100002_assignsubmission_file_"
    shutil.copytree(CORPUS / "ok_solution", upload)
    sub = read_submission(upload, tmp_path / "scratch")
    assert sub.fragment.label == "shaders/fragmentShader.js" and sub.javascript_label == "ex11.js"
    # a folder the student named keeps its name
    alice = tmp_path / "alice"
    shutil.copytree(CORPUS / "ok_solution", alice)
    assert read_submission(alice, tmp_path / "scratch2").fragment.label == "alice/shaders/fragmentShader.js"


@pytest.fixture(scope="module")
def graded_report(tmp_path_factory):
    """A hand-in failing Task 1 (Blinn-Phong), Task 3's shader (green flipped) and Task 3's
    tangents (swapped), graded with --report as a student's would be."""
    tmp = tmp_path_factory.mktemp("report")
    sub = tmp / "carla"
    shutil.copytree(CORPUS / "bad_blinn_and_green_flipped", sub)
    shutil.copyfile(CORPUS / "bad_js_swapped" / "ex11.js", sub / "ex11.js")
    out, report = tmp / "results.json", tmp / "report.html"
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
    return report, report.read_text()


@pytest.mark.gl
def test_each_test_shows_its_own_pictures(graded_report):
    _, text = graded_report
    page = parse(text)
    task3, js = page.images.get("test-task3", []), page.images.get("test-task3-js", [])
    assert task3 and js
    assert not {i["src"] for i in task3} & {i["src"] for i in js}  # never one test's picture in another's
    assert "the solution's shader with your tangents" in " ".join(i["alt"] for i in js)
    assert all(i["alt"].startswith("Task 3: Normal mapping") for i in task3)


@pytest.mark.gl
def test_task_1_has_a_picture_and_a_plot(graded_report):
    _, text = graded_report
    page = parse(text)
    alts = [i["alt"] for i in page.images.get("test-task1", [])]
    assert len(alts) == 3 and any("your shading" in a for a in alts)
    section = text[text.index('<section id="test-task1"') : text.index('<section id="test-task2"')]
    assert "<svg" in section and "angle between R and V (degrees)" in section and section.count("<circle") > 20


@pytest.mark.gl
def test_summary_links_resolve_headings_are_in_order_and_every_picture_has_alt_text(graded_report):
    _, text = graded_report
    page = parse(text)
    for href in page.links:
        assert href.startswith("#") and href[1:] in page.ids, href
    assert page.headings[0] == 1 and all(b <= a + 1 for a, b in zip(page.headings, page.headings[1:]))
    assert all(i.get("alt") for imgs in page.images.values() for i in imgs)
    assert not re.search(r"""(src|href)=["'](?!data:|#)""", text)  # opens offline
    summary = text[text.index('<table id="tests">') : text.index("</table>")]
    assert "MISMATCH" not in summary and "RMS" not in summary  # the headline only


@pytest.mark.gl
@pytest.mark.usefixtures("chromium")
def test_the_report_opens_in_chromium_without_a_console_error(graded_report, tmp_path):
    report, _ = graded_report
    r = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--screenshot={tmp_path / 'shot.png'}",
            "--window-size=1100,1600",
            report.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert (tmp_path / "shot.png").is_file()
    assert not [line for line in r.stderr.splitlines() if ":CONSOLE" in line]
