"""``vc10 grade-batch``: a class's submissions (an export of the course's platform, or folders)
graded one sandboxed child each, and what the course staff read of them: summary.csv and
summary.json (a row per student, a column per test and the cause each failing test named), a
filled copy of Moodle's grading worksheet, the changes against an earlier run, and overview.html.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vc10.browser.verdicts import hand_in_digest
from vc10.core.console import say
from vc10.core.diskcache import default_root
from vc10.errors import SetupError
from vc10.exercise.load import load_exercise
from vc10.exercise.model import Exercise
from vc10.grading import pagejudge
from vc10.grading.child import forked_main
from vc10.grading.classroom import classbook, worksheet
from vc10.grading.handin.exports import Entry, discover
from vc10.grading.handin.submission import SubmissionError
from vc10.grading.options import GradingOptions
from vc10.grading.outcome import CAUSES_FILE, Outcome, Status
from vc10.grading.platforms import gradescope
from vc10.grading.platforms.autograde import ChildRun, Graded, Grading, grade_submission, prepare
from vc10.grading.platforms.results_json import said, to_results
from vc10.grading.sandbox import preflight
from vc10.grading.sandbox.preflight import Setup
from vc10.grading.sandbox.process import Forker
from vc10.grading.sandbox.stopping import Children, Stopped, stop_on_signals

if TYPE_CHECKING:  # imported where the pass runs, as the overview is
    from vc10.grading.similarity.classwide import ClassSimilarity

OWN_SCENE = "vc10's own generated scene (no --assets): not the course's assets"


def shown(name: str) -> str:
    """A name for a terminal line: control characters (newlines, ANSI escapes) made visible."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in name)


class Progress:
    """A progress line with an ETA on a terminal; on a pipe or a file, one plain line per
    submission (no carriage returns in logs)."""

    def __init__(self, stream: Any, total: int) -> None:
        self.stream, self.total, self.done = stream, total, 0
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.start = time.monotonic()

    def step(self, row: dict) -> None:
        self.done += 1
        if self.stream is None:
            return
        name = shown(row["student"] or row["submission"])
        if not self.tty:  # a stream that has gone stops the lines, never the batch
            self.stream = say(self.stream, f"{self.done}/{self.total} {name}: {row['score']:g} (exit {row['exit']})")
            return
        elapsed = time.monotonic() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        width = 30
        filled = int(width * self.done / max(1, self.total))
        self.stream = say(
            self.stream,
            f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} ETA {eta:4.0f} s {name[:30]:<30}",
            end="",
        )

    def close(self) -> None:
        if self.tty and self.done:
            self.stream = say(self.stream)


@dataclass
class Outputs:
    """What a batch writes besides each hand-in's results: the worksheet to fill, the earlier run
    to compare with (its rows and the worksheet grades it wrote), the overview, the similarities."""

    moodle_worksheet: Path | None = None
    earlier: list[dict] | None = None
    earlier_grades: dict[str, dict] | None = None
    overview: bool = True
    similarity: ClassSimilarity | None = None


@dataclass(frozen=True)
class SimilarityOptions:
    """The similarity pass asked for (``--similar-to``, ``--similarity-threshold``,
    ``--no-similarity``): the reference folders, the threshold (None: the measured default)."""

    references: tuple[Path, ...] = ()
    threshold: float | None = None
    enabled: bool = True


def similarities(
    entries: list[Entry], options: SimilarityOptions, scratch: Path, defined: Exercise, progress: Any
) -> ClassSimilarity | None:
    """The class's similarities (None where not asked for). The pass reads hostile text and
    decides no grade: a failure of it is said on ``progress`` and in the overview, and the class
    is graded all the same."""
    if not options.enabled:
        return None
    from vc10.grading.similarity.classwide import DEFAULT_THRESHOLD, ClassSimilarity, compare_class

    try:
        return compare_class(entries, list(options.references), scratch, defined, options.threshold)
    except Exception as exc:  # noqa: BLE001  similarity never stops a grade
        why = f"{type(exc).__name__}: {exc}"
        if progress is not None:
            say(progress, f"vc10: the similarity pass failed ({shown(why)}); the class is graded without it")
        threshold = DEFAULT_THRESHOLD if options.threshold is None else options.threshold
        return ClassSimilarity(threshold, [], list(defined.test_names), {}, [], error=why)


def _write_outputs(
    out_dir: Path,
    rows: list[dict],
    names: list[str],
    outputs: Outputs,
    progress: Any,
    assets: Path | None,
    time: float | None,
) -> None:
    """summary.csv/.json, the filled worksheet, changes.csv, similarity.csv and its pages, overview.html."""
    changes = classbook.compare(outputs.earlier, rows, names) if outputs.earlier is not None else None
    extra: dict[str, Any] = {"scene": f"the exercise folder {assets}" if assets is not None else OWN_SCENE}
    absent: list[dict] = []  # in the worksheet, not in the export: no submission either
    notes: dict[str, str] = {}
    sheet = outputs.moodle_worksheet
    if sheet is not None:
        ws = worksheet.read(sheet)
        before = None
        if outputs.earlier is not None:  # the grades vc10 wrote last time: one that differs now is the TA's
            before = outputs.earlier_grades or worksheet.scaled_grades(outputs.earlier, ws)
        done = worksheet.fill(sheet, out_dir / "moodle_worksheet.csv", rows, before)
        notes, unmatched = done.notes, done.unmatched
        seen = {r["identifier"] for r in rows}
        absent = [{"identifier": i, "student": n} for i, n in ws.participants.items() if i not in seen]
        extra["worksheet"] = {
            "graded_without_a_row": [{"student": r["student"], "identifier": r["identifier"]} for r in unmatched],
            "participants_without_a_submission": absent,
            "grades": done.grades,
        }
        if unmatched and progress is not None:
            say(
                progress,
                f"vc10: {len(unmatched)} graded student(s) have no row in {sheet.name}, so their grade is not "
                "in moodle_worksheet.csv: "
                + ", ".join(shown(f"{r['student']} ({r['identifier']})") for r in unmatched),
            )
    if changes is not None or notes:
        changes = classbook.with_worksheet(changes or [], rows, notes)
    similar = outputs.similarity
    if similar is not None:
        from vc10.grading.similarity import output as similarity_output

        extra["similarity"] = similarity_output.write(out_dir, similar, rows)
    classbook.write_summary(out_dir, rows, names, changes, **extra)
    if changes is not None:
        classbook.write_changes(out_dir / "changes.csv", changes)
    if outputs.overview:
        from vc10.grading.classroom.overview import write_overview

        write_overview(
            out_dir, rows, names, scene=extra["scene"], absent=absent, time=time, changes=changes or [],
            similarity=extra.get("similarity"),
        )  # fmt: skip


def _already_graded(path: Path) -> dict | None:
    """A results.json worth keeping: valid, and not the grader's own failure (a stop, a set-up
    problem, vc10's error)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # missing, or truncated by a stopped run: grade again
    if not isinstance(data, dict) or gradescope.validate(data):
        return None
    extra = data.get("extra_data", {})
    # a stop, a set-up problem or vc10's own error is no grade: a re-run grades them again
    return None if extra.get("status") == "stopped" or extra.get("graders_fault") else data


@dataclass(frozen=True)
class BatchOptions:
    """A batch's command line: the grading options every grade shares, and the batch's own
    (``jobs`` graded at once, ``force`` grades again what is graded, ``warm`` forks the children
    from a warm server, and the outputs besides each hand-in's)."""

    grading: GradingOptions = GradingOptions()
    jobs: int = 2
    force: bool = False
    warm: bool = True
    moodle_worksheet: Path | None = None
    compare_with: Path | None = None
    overview: bool = True
    similarity: SimilarityOptions = SimilarityOptions()


def grade_batch(
    roots: list[Path], out_dir: Path, options: BatchOptions = BatchOptions(), progress: Any = sys.stderr
) -> tuple[list[dict], int]:
    """Grade every submission under ``roots`` (an export, a submission, or a folder of them).

    Returns the summary rows and the exit code: 0 when every submission was graded (whatever
    its score), 2 when a root does not exist, 3 when one could not be graded for the grader's
    own reason, 128 + the signal when stopped (SIGTERM, SIGINT, SIGHUP: the queue is cancelled,
    running children are killed, and their results.json say "stopped")."""
    missing = [r for r in roots if not r.exists()]
    if missing:
        raise SubmissionError(f"{missing[0]}: no such file or folder")
    grading = prepare(options.grading)
    if grading.exercise is None:
        load_exercise(options.grading.exercise)  # raises what it raised: the staff's bad input, said at once
    defined = grading.exercise
    assert defined is not None
    # the optional inputs read before anyone is graded: a wrong one is said at once
    outputs = Outputs(options.moodle_worksheet, overview=options.overview)
    if options.compare_with is not None:
        outputs.earlier = classbook.earlier_run(options.compare_with)
        outputs.earlier_grades = classbook.earlier_grades(options.compare_with)
    if options.moodle_worksheet is not None:
        worksheet.read(options.moodle_worksheet)
    similarity = options.similarity
    missing_refs = [f for f in similarity.references if not f.is_dir()]
    if missing_refs:
        raise SubmissionError(f"--similar-to {missing_refs[0]}: no such folder (a folder of hand-ins or solutions)")
    scratch = Path(tempfile.mkdtemp(prefix="vc10-batch-"))
    try:
        entries = discover(roots, scratch, defined.fragment_shader_file)
        # Before anyone is graded, from the hand-ins' text alone: it never changes a grade.
        outputs.similarity = similarities(entries, similarity, scratch / "similarity", defined, progress)
        return _grade_entries(entries, out_dir, grading, options, outputs, progress)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _grade_entries(
    entries: list[Entry], out_dir: Path, grading: Grading, options: BatchOptions, outputs: Outputs, progress: Any
) -> tuple[list[dict], int]:
    defined, rubric = grading.exercise, grading.rubric  # no rubric: every results.json says why, as for one grade
    assert defined is not None
    user, assets = grading.options.user, grading.options.assets
    # Before anyone is graded: a part the rubric needs that is missing would be every student's zero.
    root = default_root() if grading.options.cache else None
    setup = (
        preflight.check(rubric, defined, gl=True, log=progress, user=user, assets=assets, cache_root=root)
        if rubric
        else Setup([])
    )
    if setup.problems:
        raise SetupError(preflight.not_set_up(setup.problems) + "; no submission was graded")
    out_dir.mkdir(parents=True, exist_ok=True)
    rows, todo = _kept_rows(entries, out_dir, options.force, defined)
    run = ChildRun(setup, Children(), _forker(options.warm and len(todo) > 1, progress))
    bar = Progress(progress, len(todo))
    if setup.browser and todo:  # one browser for the class, unless every hand-in was judged before
        run.page = pagejudge.BrowserJudge(cache=default_root() if grading.options.cache else None, start=False)
        if not all(run.page.knows(hand_in_digest(e.path)) for e in todo if e.path is not None):
            run.page.start()

    def one(e: Entry) -> dict:
        return _grade_one(e, out_dir, grading, run, outputs.overview)

    try:
        rows += _run_all(todo, one, run, options.jobs, bar)
    finally:
        bar.close()
        if run.page is not None:
            run.page.close()
    # The grader's failures first: those students have no score yet, and someone must look.
    rows.sort(key=lambda r: (not r["graders_fault"], r["submission"]))
    time = rubric.times[-1] if rubric is not None else None
    _write_outputs(out_dir, rows, list(defined.test_names), outputs, progress, assets, time)
    stopped = run.children.stopped if run.children is not None else None
    if stopped is not None:
        return rows, 128 + stopped
    return rows, 3 if any(r["exit"] == 3 or r["graders_fault"] for r in rows) else 0


def _kept_rows(entries: list[Entry], out_dir: Path, force: bool, defined: Exercise) -> tuple[list[dict], list[Entry]]:
    """The rows of the entries with nothing to grade (no submission, graded already), and the
    entries to grade."""
    rows: list[dict] = []
    todo = []
    before = {} if force else classbook.earlier_rows(out_dir)
    for e in entries:
        data = None if force else _already_graded(out_dir / e.key / "results.json")
        if e.path is None:
            nothing = Outcome(Status.INPUT, e.problem)
            res, _ = to_results(nothing, {}, 0.0, exercise=defined)
            gradescope.write_json_atomic(out_dir / e.key / "results.json", res)
            rows.append(classbook.row(e, res, "no submission", said(nothing, defined)))
        elif data is not None:
            kept = classbook.kept(out_dir / e.key, data, before.get(e.key))
            rows.append(classbook.row(e, data, "skipped (already graded)", kept))
        else:
            todo.append(e)
    return rows, todo


def _forker(wanted: bool, progress: Any) -> Forker | None:
    """A warm fork server for the children, where ``wanted`` and it starts."""
    if not wanted:
        return None
    try:
        return Forker(forked_main)
    except OSError as exc:  # e.g. a TMPDIR too long for the fork server's socket: run cold
        if progress is not None:
            print(f"vc10: no warm children ({exc}); starting an interpreter per submission", file=progress)
        return None


def _grade_one(e: Entry, out_dir: Path, grading: Grading, run: ChildRun, overview: bool) -> dict:
    """One hand-in graded: its row (one broken submission never stops the batch)."""
    assert run.children is not None and grading.exercise is not None
    if run.children.stopped is not None:
        return {**classbook.row(e, None, "not started (stopped)"), "graders_fault": "yes"}
    try:
        graded = grade_submission(
            e.path,  # type: ignore[arg-type]
            out_dir / e.key / "results.json",
            grading,
            run,
            report=out_dir / e.key / "report.html",
            thumbnails=out_dir / e.key if overview else None,
            student=e.student,
            causes=out_dir / e.key,
        )
    except Exception as exc:  # one broken submission never stops the batch
        failed = Outcome(Status.INFRASTRUCTURE, f"{type(exc).__name__}: {exc}")
        (out_dir / e.key / CAUSES_FILE).unlink(missing_ok=True)  # not this grade's causes
        res, code = to_results(failed, {}, 0.0, exercise=grading.exercise)
        gradescope.write_json_atomic(out_dir / e.key / "results.json", res)
        graded = Graded(code, res, said(failed, grading.exercise))
    return classbook.row(e, graded.results, graded.code, graded.said)


def _run_all(todo: list[Entry], one: Any, run: ChildRun, jobs: int, bar: Progress) -> list[dict]:
    """Every entry of ``todo`` graded, ``jobs`` at once (each its own child process); on a stop,
    the queue cancelled and every entry not graded a row that says so."""
    assert run.children is not None
    rows: list[dict] = []
    pool = ThreadPoolExecutor(max_workers=max(1, jobs))
    started: dict = {}
    try:
        with stop_on_signals():
            started = {pool.submit(one, e): e for e in todo}
            for fut in as_completed(started):
                rows.append(fut.result())
                bar.step(rows[-1])
    except Stopped as stop:
        run.children.stop(stop.signum)
        pool.shutdown(wait=True, cancel_futures=True)
        done = {id(r) for r in rows}
        rows += [f.result() for f in started if f.done() and not f.cancelled() and id(f.result()) not in done]
        graded = {r["folder"] for r in rows}
        # every submission the stop kept from starting is a row too: not graded
        rows += [
            {**classbook.row(e, None, "not started (stopped)"), "graders_fault": "yes"}
            for e in todo
            if e.key not in graded
        ]
    finally:
        pool.shutdown(wait=True)
    return rows
