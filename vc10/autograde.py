"""``vc10 grade`` and ``vc10 grade-batch``: sandboxed grading, results.json, report, batches.

Whatever happens (bad input, a timeout, a crash, a GL failure), a valid Gradescope results.json
is written, atomically; the exit code says what happened: 0 graded (whatever the score), 2 bad
input, 3 infrastructure failure.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from . import gradescope
from .grade import load_rubric
from .images import load_rgba
from .report import ReportCase, write_report
from .sandbox import run_child
from .tasks import TEST_NAMES, TEST_TAGS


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


def to_results(outcome: dict[str, Any], rubric_weights: dict[str, float], elapsed: float,
               webgl_policy: str = "warn") -> tuple[dict, int]:
    """Gradescope results and the exit code for a child's outcome."""
    status = outcome.get("status")
    if status == "graded":
        rejected = webgl_policy == "fail" and bool(outcome.get("webgl", {}).get("findings"))
        tests = []
        for t in outcome["tasks"]:
            passed = t["passed"] and not rejected
            text = _task_output(t) + ("\nNot credited: the rubric fails shaders a browser's WebGL 1 would "
                                      "reject (see the findings above)." if rejected and t["passed"] else "")
            tests.append(gradescope.test_entry(t["name"], t["max_score"] if passed else 0.0, t["max_score"],
                                               passed, text, tags=[t["tag"]]))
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
        return gradescope.results(tests, "\n".join(out), elapsed), 0
    message = outcome.get("message", "grading failed")
    tests = [gradescope.test_entry(name, 0.0, rubric_weights.get(name, 0.0), False,
                                   f"Not graded: {message}", tags=[TEST_TAGS[name]]) for name in TEST_NAMES]
    code = {"input": 2, "infrastructure": 3}.get(str(status), 0)
    return gradescope.results(tests, f"Not graded: {message}", elapsed), code


def grade_submission(submission: Path, out: Path, report: Path | None = None, assets: Path | None = None,
                     rubric_path: Path | None = None, work: Path | None = None,
                     quality: str | None = None) -> tuple[int, dict]:
    start = time.monotonic()
    try:
        rubric = load_rubric(rubric_path)
    except Exception as exc:  # a broken rubric is bad input, and still gets a results.json
        res, _ = to_results({"status": "input", "message": str(exc)}, {}, 0.0)
        gradescope.write_json_atomic(out, res)
        return 2, res
    own = work is None
    work = Path(tempfile.mkdtemp(prefix="vc10-grade-")) if work is None else work
    try:
        request = {"submission": str(Path(submission).resolve()), "assets": str(assets.resolve()) if assets else None,
                   "rubric": str(rubric_path.resolve()) if rubric_path else None, "quality": quality}
        outcome = run_child(request, work, rubric.timeout_s, rubric.memory_mb)
        res, code = to_results(outcome, rubric.weights, time.monotonic() - start, rubric.webgl)
        problems = gradescope.validate(res)
        assert not problems, problems
        gradescope.write_json_atomic(out, res)
        if report:
            cases = []
            for t in outcome.get("tasks", []):
                ev = t.get("evidence") or []
                exp = load_rgba(ev[0]["expected"]) if ev else None
                got = load_rgba(ev[0]["obtained"]) if ev else None
                cases.append(ReportCase(t["name"], "pass" if t["passed"] else "fail", _task_output(t), None, exp, got))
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


def grade_batch(roots: list[Path], out_dir: Path, jobs: int = 2, force: bool = False,
                assets: Path | None = None, rubric_path: Path | None = None, progress=sys.stderr,
                quality: str | None = None) -> list[dict]:
    """Grade every submission under ``roots`` (each a submission, or a folder of them)."""
    subs: list[Path] = []
    for root in roots:
        if root.is_dir() and not (root / "shaders").is_dir() and not (root / "fragmentShader.js").is_file():
            subs += sorted(p for p in root.iterdir() if not p.name.startswith(".") and not p.is_symlink()
                           and (p.is_dir() or p.suffix.lower() in SUBMISSION_SUFFIXES))
        else:
            subs.append(root)
    names = _names(subs)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    todo = []
    for s in subs:
        res_path = out_dir / names[s] / "results.json"
        data = None
        if res_path.is_file() and not force:
            try:
                data = json.loads(res_path.read_text(encoding="utf-8"))
                if gradescope.validate(data):
                    data = None
            except (OSError, ValueError):
                data = None  # a truncated results.json from a stopped run: grade again
        if data is not None:
            rows.append({"submission": names[s], "score": data["score"], "exit": "skipped (already graded)"})
        else:
            todo.append(s)
    done = 0

    def one(s: Path) -> dict:
        name = names[s]
        try:
            code, res = grade_submission(s, out_dir / name / "results.json", out_dir / name / "report.html",
                                         assets, rubric_path, quality=quality)
        except Exception as exc:  # one broken submission never stops the batch
            res, code = to_results({"status": "infrastructure", "message": repr(exc)}, {}, 0.0)
            gradescope.write_json_atomic(out_dir / name / "results.json", res)
        return {"submission": name, "score": res["score"], "exit": code}

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:  # each job is its own child process
        futures = {pool.submit(one, s): s for s in todo}
        for fut in as_completed(futures):
            rows.append(fut.result())
            done += 1
            width = 30
            filled = int(width * done / max(1, len(todo)))
            print(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{len(todo)} {rows[-1]['submission'][:30]:<30}",
                  end="", file=progress, flush=True)
    if todo:
        print(file=progress)
    rows.sort(key=lambda r: r["submission"])
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["submission", "score", "exit"])
    w.writeheader()
    w.writerows(rows)
    tmp = out_dir / ".summary.csv.tmp"
    tmp.write_text(buf.getvalue(), encoding="utf-8")
    tmp.replace(out_dir / "summary.csv")
    gradescope.write_json_atomic(out_dir / "summary.json", {"submissions": rows})
    return rows
