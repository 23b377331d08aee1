"""The grading commands of the CLI (``vc10 grade``, ``grade-batch``, ``gradescope build``): what
they print and the exit code; ``vc10.cli`` parses their arguments. Each imports what it uses,
so `vc10 grade` (a parent that only starts the sandboxed child) stays light."""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from vc10.core.console import say
from vc10.grading.sandbox.process import Prestart


@contextmanager
def early_child() -> Iterator[Prestart]:
    """``vc10 grade``'s sandboxed child, started before the arguments are parsed (it imports
    the grader meanwhile); closed, and its scratch folder removed, where no run took it (a
    parse error, ``--help``, a grade that ends before its child runs)."""
    prestart = Prestart()
    try:
        yield prestart
    finally:
        prestart.close()
        shutil.rmtree(prestart.work, ignore_errors=True)


def grade(args: argparse.Namespace) -> int:
    """``vc10 grade``: one submission, sandboxed; results.json whatever happens."""
    from vc10.grading.sandbox.process import Stopped, stop_on_signals, stopped_outcome

    res: dict | None = None
    prestart: Prestart | None = getattr(args, "prestart", None)
    try:
        with stop_on_signals():  # a stop kills the child and still writes results.json ("stopped")
            # The child first: its interpreter starts while this process reads the rubric and
            # checks the set-up (and a grade that ends before any child runs just closes it).
            if prestart is None:
                prestart = Prestart()
            from vc10.grading.platforms.autograde import grade_submission

            code, res = grade_submission(
                args.submission,
                args.out,
                args.report,
                args.assets,
                args.rubric,
                quality=args.quality,
                user=args.user,
                cache=not args.no_cache,
                exercise=args.exercise,
                student=_student(args.metadata),
                prestart=prestart,
            )
    except Stopped as stop:
        from vc10.grading.platforms import gradescope
        from vc10.grading.platforms.autograde import to_results

        if res is None:  # stopped before grade_submission could write it
            res, code = to_results({**stopped_outcome(stop.signum), "signal": stop.signum}, {}, 0.0)
            gradescope.write_json_atomic(args.out, res)
        print(f"vc10: stopped ({stop}); wrote {args.out}", file=sys.stderr)
        return 128 + stop.signum
    finally:
        if prestart is not None:  # a child no run took; its scratch folder, if no run removed it
            prestart.close()
            shutil.rmtree(prestart.work, ignore_errors=True)
    if res.get("extra_data", {}).get("status") != "graded":
        print(f"vc10: {res['output']}", file=sys.stderr)
    for t in res["tests"]:
        print(f"{t['name']:<30} {t['score']:g}/{t['max_score']:g}  {t['status']}")
    print(f"score {res['score']:g}; wrote {args.out}" + (f" and {args.report}" if args.report else ""))
    return code


def _student(metadata: Path | None) -> str:
    """The names in Gradescope's submission_metadata.json ("users": [{"name": ...}]), or ""."""
    if metadata is None:
        return ""
    import json

    try:
        users = json.loads(metadata.read_text(encoding="utf-8")).get("users") or []
        return ", ".join(str(u.get("name")) for u in users if isinstance(u, dict) and u.get("name"))
    except (OSError, ValueError, AttributeError):
        return ""


def gradescope_build(args: argparse.Namespace) -> int:
    """``vc10 gradescope build``: the autograder zip."""
    from vc10.grading.platforms.autograder_zip import build

    out = build(args.out, args.assets, args.rubric, args.exercise)
    print(f"wrote {out}: upload it as the assignment's autograder (Gradescope: Configure Autograder, Zip file upload)")
    return 0


def grade_batch(args: argparse.Namespace) -> int:
    """``vc10 grade-batch``: a class's export or folders; the summary, worksheet, changes, overview."""
    import json

    from vc10.grading.classroom.batch import grade_batch as run_batch

    rows, code = run_batch(
        args.roots,
        args.out,
        args.jobs,
        args.force,
        args.assets,
        args.rubric,
        quality=args.quality,
        user=args.user,
        cache=not args.no_cache,
        warm=not args.cold,
        exercise=args.exercise,
        moodle_worksheet=args.moodle_worksheet,
        compare_with=args.compare_with,
        overview=not args.no_overview,
    )
    if args.compare_with is not None:
        from vc10.grading.classroom.batch import shown

        changes = json.loads((args.out / "summary.json").read_text()).get("changes", [])
        for c in changes:
            who = shown(c["student"] or c["submission"])
            print(f"{who}: {c['old']:g} -> {c['new']:g} ({c['delta']:+g}) {c['tests']}")
        print(f"{len(changes)} changed scores; listed in {args.out / 'changes.csv'}")
    if (args.out / "overview.html").is_file():
        print(f"class overview: {args.out / 'overview.html'}")
    faulty = [r["submission"] for r in rows if r.get("graders_fault")]
    print(f"{len(rows)} submissions; summary in {args.out / 'summary.csv'}")
    if faulty:
        say(
            sys.stderr,
            f"vc10: {len(faulty)} not graded for the grader's own reasons (set-up, vc10 error, stop; "
            f"no student score, listed first in summary.csv): {', '.join(faulty)}",
        )
    return code
