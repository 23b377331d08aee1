"""``vc10 grade`` and ``vc10 grade-batch``: sandboxed grading, results.json, report, batches.

Whatever happens (bad input, a timeout, a crash, a GL failure), a valid Gradescope results.json
is written, atomically; the exit code says what happened: 0 graded (whatever the score), 2 bad
input, 3 infrastructure failure.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from vc10.core.atomic import write_atomic
from vc10.core.diskcache import default_root
from vc10.errors import InputError, SetupError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.load import load_exercise
from vc10.exercise.model import Exercise
from vc10.grading import gradescope, preflight
from vc10.grading.preflight import GRADERS_FAULT_STATUSES, Setup
from vc10.grading.rubric import load_rubric
from vc10.grading.sandbox import Children, Forker, Stopped, run_child, stop_on_signals, stopped_outcome
from vc10.grading.submission import SubmissionError


def _task_output(task: dict[str, Any]) -> str:
    """A plain sentence first, then what the student can act on, then how it was graded and
    the figures for the instructor."""
    lines = ([task["summary"]] if task.get("summary") else []) + list(task["output"])
    if task.get("region"):
        lines.append(f"Region: {task['region']}.")
    if task.get("method"):
        lines.append(f"Graded by: {task['method']}.")
    lines += [f"Details: {d}" for d in task.get("details", [])]
    return "\n".join(lines)


EXIT_CODES = {
    "graded": 0,
    "timeout": 0,
    "crash": 0,
    "memory": 0,
    "input": 2,
    "infrastructure": 3,
    "error": 3,
    "setup": 3,
}
"""A stop by signal exits 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)."""


def _extra(outcome: dict[str, Any], tests: dict[str, Any] | None = None) -> dict[str, Any]:
    from vc10 import __version__

    extra = {
        "vc10_version": __version__,
        "status": outcome.get("status", "?"),
        "renderer": outcome.get("renderer"),
        "gl_version": outcome.get("gl_version"),
    }
    if tests:
        extra["tests"] = tests
    # The grader's own failures are never the student's score: a field an instructor filters on.
    faulty = [t["name"] for t in outcome.get("tasks", []) if t.get("graders_fault")]
    if outcome.get("status") in GRADERS_FAULT_STATUSES or faulty:
        extra["graders_fault"] = True
        extra["graders_fault_reason"] = (
            outcome.get("message") or f"not graded by the grader's fault: {', '.join(faulty)}"
        )
    if outcome.get("setup_problems"):
        extra["setup_problems"] = outcome["setup_problems"]
    return {k: v for k, v in extra.items() if v is not None}


def to_results(
    outcome: dict[str, Any],
    rubric_weights: dict[str, float],
    elapsed: float,
    webgl_policy: str = "warn",
    visibility: dict[str, str] | None = None,
    exercise: Exercise = LIGHTING,
) -> tuple[dict, int]:
    """Gradescope results and the exit code for a child's outcome (``exercise`` names the tests
    of an outcome that has none)."""
    status = str(outcome.get("status"))
    vis = visibility or {}
    if status == "graded":
        rejected = webgl_policy == "fail" and bool(outcome.get("webgl", {}).get("findings"))
        tests = []
        for t in outcome["tasks"]:
            passed = t["passed"] and not rejected
            text = _task_output(t) + (
                "\nNot credited: the rubric fails shaders a browser's WebGL 1 would reject (see the findings above)."
                if rejected and t["passed"]
                else ""
            )
            entry = gradescope.test_entry(
                t["name"],
                t["max_score"] if passed else 0.0,
                t["max_score"],
                passed,
                text,
                tags=[t["tag"]],
                visibility=vis.get(t["name"], "visible"),
            )
            entry["extra_data"] = {k: t.get(k) for k in ("region", "method", "details")}
            if t.get("graders_fault"):
                entry["extra_data"]["graders_fault"] = True
            if t.get("human_look"):  # the probe and the render disagree: for the course staff
                entry["extra_data"]["human_look"] = t["human_look"]
            tests.append(entry)
        out = [f"Graded {outcome['source']}" + (f" and {outcome['javascript']}." if outcome.get("javascript") else ".")]
        if outcome.get("compile_errors"):
            out.append("Your shader does not compile:")
            out += [f"  {d}" for d in outcome["compile_errors"]]
        out += outcome.get("notes", [])
        web = outcome.get("webgl", {})
        if web.get("findings"):
            out.append("A browser (WebGL 1) would reject or treat differently:")
            out += [f"  {f}" for f in web["findings"]]
        if web.get("checks"):
            out.append("WebGL checks run: " + "; ".join(web["checks"]))
        res = gradescope.results(tests, "\n".join(out), elapsed, visibility=vis.get("overall", "visible"))
        res["extra_data"] = _extra(outcome, {t["name"]: t.get("details", []) for t in outcome["tasks"]})
        look = {t["name"]: t["human_look"] for t in outcome["tasks"] if t.get("human_look")}
        if look:
            res["extra_data"]["human_look"] = look
        return res, 0
    message = outcome.get("message", "grading failed")
    tests = [
        gradescope.test_entry(
            name,
            0.0,
            rubric_weights.get(name, 0.0),
            False,
            f"Not graded: {message}",
            tags=[exercise.test_tags[name]],
            visibility=vis.get(name, "visible"),
        )
        for name in exercise.test_names
    ]
    res = gradescope.results(tests, f"Not graded: {message}", elapsed, visibility=vis.get("overall", "visible"))
    res["extra_data"] = _extra(outcome)
    if status == "stopped":
        return res, 128 + int(outcome.get("signal", 15))
    return res, EXIT_CODES.get(status, 3)


def _check_out(out: Path) -> str | None:
    """Why results.json cannot be written at ``out`` (None when it can)."""
    if out.is_dir():
        return f"{out}: is a folder; --out names the results.json file to write"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"{out}: cannot be written (its folder cannot be made: {exc.strerror or exc})"
    if not os.access(out.parent, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        return f"{out}: cannot be written (permission denied)"
    return None


def grade_submission(
    submission: Path,
    out: Path,
    report: Path | None = None,
    assets: Path | None = None,
    rubric_path: Path | None = None,
    work: Path | None = None,
    quality: str | None = None,
    children: Children | None = None,
    user: str | None = None,
    cache: bool = True,
    forker: Forker | None = None,
    exercise: str | None = None,
    setup: Setup | None = None,
) -> tuple[int, dict]:
    """Grade one submission in a sandboxed child and write its results.json, whatever happens.

    ``setup`` is the preflight's finding (``grade-batch`` makes it once); without it, this
    checks the rubric's parts itself. A missing part grades nobody: results.json says so, every
    test 0 and ``extra_data.graders_fault``, exit 3.
    A stop (SIGTERM, SIGINT, SIGHUP, or ``children.stop``) kills the child and writes a
    results.json saying "stopped"; a later run grades it again."""
    start = time.monotonic()
    problem = _check_out(Path(out))
    if problem:
        raise SubmissionError(problem)
    try:
        defined = load_exercise(exercise)  # the staff's own module
    except InputError as exc:  # a broken one is bad input too: results.json says so (no tests to name)
        res = gradescope.results([], f"Not graded: {exc}", 0.0)
        res["extra_data"] = _extra({"status": "input", "message": str(exc)})
        gradescope.write_json_atomic(out, res)
        return 2, res
    try:
        rubric = load_rubric(rubric_path, defined)
    except Exception as exc:  # a broken rubric is bad input, and still gets a results.json
        res, _ = to_results({"status": "input", "message": str(exc)}, {}, 0.0, exercise=defined)
        gradescope.write_json_atomic(out, res)
        return 2, res
    setup = setup or preflight.check(rubric, defined)
    if setup.problems:
        outcome: dict[str, Any] = {
            "status": "setup",
            "message": preflight.summary(setup.problems).removeprefix("Not graded: "),
            "setup_problems": [str(p) for p in setup.problems],
        }
        res, code = to_results(
            outcome, rubric.weights, time.monotonic() - start, visibility=rubric.visibility, exercise=defined
        )
        gradescope.write_json_atomic(out, res)
        return code, res
    own = work is None
    work = Path(tempfile.mkdtemp(prefix="vc10-grade-")) if work is None else work
    try:
        root = default_root() if cache else None
        gl_matrix = None
        if setup.gl_matrix is not None:  # a copy in the scratch folder: readable by the sandbox's account
            work.mkdir(parents=True, exist_ok=True)
            gl_matrix = shutil.copyfile(setup.gl_matrix, work / "gl-matrix-min.js")
        request = {
            "submission": str(Path(submission).resolve()),
            "assets": str(assets.resolve()) if assets else None,
            "rubric": str(rubric_path.resolve()) if rubric_path else None,
            "quality": quality,
            "cache": str(root) if root else None,
            "exercise": exercise,
            "gl_matrix": str(gl_matrix) if gl_matrix else None,
            "report": report is not None,
        }
        try:
            outcome = run_child(request, work, rubric.timeout_s, rubric.memory_mb, children, user, forker)
        except Stopped as stop:
            outcome = {**stopped_outcome(stop.signum, time.monotonic() - start), "signal": stop.signum}
        if outcome.get("status") == "stopped" and "signal" not in outcome and children and children.stopped:
            outcome["signal"] = children.stopped
        res, code = to_results(
            outcome, rubric.weights, time.monotonic() - start, rubric.webgl, rubric.visibility, defined
        )
        problems = gradescope.validate(res)
        assert not problems, problems
        gradescope.write_json_atomic(out, res)
        if report and outcome.get("status") != "stopped":
            from vc10.compare.report import ReportCase, write_report
            from vc10.core.images import load_rgba

            cases = []
            for t in outcome.get("tasks", []):
                evidence = t.get("evidence") or [None]
                for ev in evidence:
                    exp = load_rgba(ev["expected"]) if ev else None
                    got = load_rgba(ev["obtained"]) if ev else None
                    name = ev["label"] if ev else t["name"]
                    whole = (
                        (load_rgba(ev["full_expected"]), load_rgba(ev["full_obtained"]), tuple(ev["box"]))
                        if ev and ev.get("full_expected")
                        else None
                    )
                    cases.append(
                        ReportCase(
                            name,
                            "pass" if t["passed"] else "fail",
                            _task_output(t),
                            None,
                            exp,
                            got,
                            whole=whole,
                            counterexample=ev.get("counterexample", "") if ev else "",
                        )
                    )
            if not cases:
                cases = [ReportCase("submission", "fail", res["output"])]
            write_report(report, cases, title=f"vc10 grade: {Path(submission).name} ({res['score']:g} points)")
        return code, res
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)


SUBMISSION_SUFFIXES = (".js", ".mjs", ".glsl", ".frag", ".zip")


def submission_name(path: Path) -> str:
    return path.stem if path.is_file() else path.name


def _names(subs: list[Path]) -> dict[Path, str]:
    """One results folder per submission: ``alice.js`` and ``alice.zip`` keep their suffixes."""
    stems: dict[str, int] = {}
    for s in subs:
        stems[submission_name(s)] = stems.get(submission_name(s), 0) + 1
    return {s: submission_name(s) if stems[submission_name(s)] == 1 else s.name for s in subs}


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
        if not self.tty:
            print(
                f"{self.done}/{self.total} {row['submission']}: {row['score']:g} (exit {row['exit']})",
                file=self.stream,
                flush=True,
            )
            return
        elapsed = time.monotonic() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        width = 30
        filled = int(width * self.done / max(1, self.total))
        print(
            f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} ETA {eta:4.0f} s "
            f"{row['submission'][:30]:<30}",
            end="",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        if self.tty and self.done:
            print(file=self.stream)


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


def grade_batch(
    roots: list[Path],
    out_dir: Path,
    jobs: int = 2,
    force: bool = False,
    assets: Path | None = None,
    rubric_path: Path | None = None,
    progress: Any = sys.stderr,
    quality: str | None = None,
    user: str | None = None,
    cache: bool = True,
    warm: bool = True,
    exercise: str | None = None,
) -> tuple[list[dict], int]:
    """Grade every submission under ``roots`` (each a submission, or a folder of them).

    Returns the summary rows and the exit code: 0 when every submission was graded (whatever
    its score), 2 when a root does not exist, 3 when one could not be graded for an
    infrastructure reason, 128 + the signal when stopped (SIGTERM, SIGINT, SIGHUP: the queue
    is cancelled, running children are killed, and their results.json say "stopped")."""
    missing = [r for r in roots if not r.exists()]
    if missing:
        raise SubmissionError(f"{missing[0]}: no such file or folder")
    subs: list[Path] = []
    defined = load_exercise(exercise)
    shader = defined.fragment_shader_file
    for root in roots:
        if root.is_dir() and not (root / shader.parts[0]).is_dir() and not (root / shader.name).is_file():
            subs += sorted(
                p
                for p in root.iterdir()
                if not p.name.startswith(".")
                and not p.is_symlink()
                and (p.is_dir() or p.suffix.lower() in SUBMISSION_SUFFIXES)
            )
        else:
            subs.append(root)
    names = _names(subs)
    # Before anyone is graded: a part the rubric needs that is missing would be every student's zero.
    try:
        rubric = load_rubric(rubric_path, defined)
    except Exception:  # a broken rubric: every submission's results.json says so, as for one grade
        rubric = None
    setup = preflight.check(rubric, defined, gl=True, log=progress) if rubric else Setup([])
    if setup.problems:
        raise SetupError(preflight.summary(setup.problems).removeprefix("Not graded: ") + "; no submission was graded")
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    todo = []
    for s in subs:
        data = None if force else _already_graded(out_dir / names[s] / "results.json")
        if data is not None:
            rows.append(
                {
                    "submission": names[s],
                    "score": data["score"],
                    "exit": "skipped (already graded)",
                    "graders_fault": "yes" if data.get("extra_data", {}).get("graders_fault") else "",
                }
            )
        else:
            todo.append(s)
    children = Children()
    forker = None
    if warm and len(todo) > 1:
        try:
            forker = Forker()
        except OSError as exc:  # e.g. a TMPDIR too long for the fork server's socket: run cold
            if progress is not None:
                print(f"vc10: no warm children ({exc}); starting an interpreter per submission", file=progress)
    bar = Progress(progress, len(todo))

    def one(s: Path) -> dict:
        name = names[s]
        if children.stopped is not None:
            return {"submission": name, "score": 0.0, "exit": "not started (stopped)", "graders_fault": "yes"}
        try:
            code, res = grade_submission(
                s,
                out_dir / name / "results.json",
                out_dir / name / "report.html",
                assets,
                rubric_path,
                quality=quality,
                children=children,
                user=user,
                cache=cache,
                forker=forker,
                exercise=exercise,
                setup=setup,
            )
        except Exception as exc:  # one broken submission never stops the batch
            res, code = to_results(
                {"status": "infrastructure", "message": f"{type(exc).__name__}: {exc}"}, {}, 0.0, exercise=defined
            )
            gradescope.write_json_atomic(out_dir / name / "results.json", res)
        fault = "yes" if res.get("extra_data", {}).get("graders_fault") else ""
        return {"submission": name, "score": res["score"], "exit": code, "graders_fault": fault}

    pool = ThreadPoolExecutor(max_workers=max(1, jobs))  # each job is its own child process
    try:
        with stop_on_signals():
            futures = [pool.submit(one, s) for s in todo]
            for fut in as_completed(futures):
                rows.append(fut.result())
                bar.step(rows[-1])
    except Stopped as stop:
        children.stop(stop.signum)
        pool.shutdown(wait=True, cancel_futures=True)
        rows += [f.result() for f in futures if f.done() and not f.cancelled() and f.result() not in rows]
    finally:
        pool.shutdown(wait=True)
        bar.close()
    # The grader's failures first: those students have no score yet, and someone must look.
    rows.sort(key=lambda r: (not r["graders_fault"], r["submission"]))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["submission", "score", "exit", "graders_fault"])
    w.writeheader()
    w.writerows(rows)
    write_atomic(out_dir / "summary.csv", buf.getvalue())
    gradescope.write_json_atomic(out_dir / "summary.json", {"submissions": rows})
    if children.stopped is not None:
        return rows, 128 + children.stopped
    return rows, 3 if any(r["exit"] == 3 or r["graders_fault"] for r in rows) else 0
