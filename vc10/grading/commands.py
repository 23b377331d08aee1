"""The grading commands of the CLI (``vc10 grade``, ``grade-batch``, ``gradescope build``): what
they print and the exit code; ``vc10.cli`` parses their arguments. Each imports what it uses,
so `vc10 grade` (a parent that only starts the sandboxed child) stays light."""

from __future__ import annotations

import argparse
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

from vc10.core.console import say
from vc10.grading.sandbox.process import Prestart

if TYPE_CHECKING:
    from vc10.grading.options import GradingOptions


def existing_folder(text: str) -> Path:
    """An ``--assets`` folder: one that does not exist is said as such, before anything runs."""
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"{text}: no such folder")
    if not path.is_dir():
        raise argparse.ArgumentTypeError(
            f"{text}: not a folder (the exercise folder holds decorations.obj, textures/, cubemaps/)"
        )
    return path


def reference_folder(text: str) -> Path:
    """A ``--similar-to`` folder: one that does not exist is said as such, before anything runs."""
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(
            f"{text}: no such folder (a folder of hand-ins, an export's folder or a hand-in's folder)"
        )
    return path


def percent(text: str) -> float:
    """A share given in percent (``60``, ``60%``), as the fraction 0..1."""
    try:
        value = float(text.strip().rstrip("%"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text}: not a percentage (e.g. 60)") from None
    if not 0 < value <= 100:
        raise argparse.ArgumentTypeError(f"{text}: a percentage above 0 and at most 100")
    return value / 100


def existing_file(text: str) -> Path:
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text}: no such file")
    return path


ASSETS_HELP = (
    "the course's exercise folder (decorations.obj, textures/, cubemaps/), e.g. ../shared/exercise; "
    "without it, vc10's own generated scene, which is not the course's"
)
RUBRIC_HELP = "a rubric TOML: weights, times, tolerances, accepted variants (default: the exercise's own)"
EXERCISE_HELP = "the exercise: lighting (the course's, default), package.module:NAME or file.py:NAME (an Exercise)"
USER_HELP = "run the sandboxed child(ren) as this account (when vc10 runs as root, as on Gradescope)"
NO_CACHE_HELP = "decode every asset again and ask the browser again (no disk cache)"
WEBGL_HELP = (
    "who decides what the course page compiles, in place of the rubric's webgl key: page (Chromium's "
    "own WebGL compiler, where installed; the autograder's judge) or rules (vc10's WebGL 1 rules, "
    "glslang where installed, and Mesa's compile: no browser). Measured by scripts/webgl_judges.py "
    "over the {shaders} shaders the tests and corpus hold: the rules agree with the page on {agree}; "
    "{saving}"
)
WEBGL_MEASURED = {  # docs/grading.md "Who decides, measured"; docs/performance.md
    "shaders": "116",
    "agree": "114 (98.3 %%; the other two, hostile hand-ins, the page compiles and the rules refuse)",
    "saving": "the page's verdict is kept on disk (a re-grade of the same files starts no browser), and where it "
    "is not, the browser starts beside the grade's child, 1.8 s to its first verdict on a loaded two-core machine "
    "(docs/performance.md)",
}
EXPORTS = """submissions it reads (each ROOT):
  a Moodle "Download all submissions" zip, or its extracted folder
      (one folder per student: "Full Name_123456_assignsubmission_file_", holding a zip of the
      exercise folder, the folder itself or its loose files)
  a Gradescope "Export submissions" folder (submission_metadata.yml beside submission_<id>/ folders)
  a folder of hand-ins (each a folder, a .zip or a fragmentShader.js), or one hand-in

Moodle's grading worksheet is not a submission: pass it with --moodle-worksheet.
"""


def _grading_options(p: argparse.ArgumentParser, qualities: tuple[str, ...]) -> None:
    """The options ``grade`` and ``grade-batch`` share: what is graded against, and how."""
    p.add_argument("--assets", type=Path, help=ASSETS_HELP)
    p.add_argument("--rubric", type=Path, help=RUBRIC_HELP)
    p.add_argument(
        "--quality",
        choices=qualities,
        help="grading renders' size, times and AA (fast | default | exact; default: as the rubric says)",
    )
    p.add_argument("--user", help=USER_HELP)
    p.add_argument("--no-cache", action="store_true", help=NO_CACHE_HELP)
    p.add_argument("--exercise", help=EXERCISE_HELP)


def add_parsers(sub: argparse._SubParsersAction, qualities: tuple[str, ...]) -> None:
    """``grade``, ``gradescope build`` and ``grade-batch``: every option explained."""
    g = sub.add_parser(
        "grade",
        help="grade a student's fragment shader (sandboxed); writes results.json",
        description="Grade one hand-in in a sandboxed child, as Gradescope runs it: results.json whatever happens.",
    )
    g.add_argument("submission", type=Path, help="fragmentShader.js, a .glsl/.frag file, a folder or a .zip")
    _grading_options(g, qualities)
    g.add_argument(
        "--out", type=Path, default=Path("results.json"), help="where results.json goes (default: ./results.json)"
    )
    g.add_argument("--report", type=Path, help="also write the student's report, a self-contained HTML page")
    g.add_argument("--webgl", choices=("page", "rules"), help=WEBGL_HELP.format(**WEBGL_MEASURED))
    g.add_argument(
        "--metadata",
        type=Path,
        help="Gradescope's submission_metadata.json: the student's name goes into the output (nothing breaks without it)",
    )

    gs = sub.add_parser("gradescope", help="Gradescope: build the autograder zip")
    gsub = gs.add_subparsers(dest="gradescope_command", required=True)
    gb = gsub.add_parser(
        "build",
        help="write the zip Gradescope accepts as an autograder (setup.sh, run_autograder, a vc10 wheel, the assets)",
        description="Write the autograder zip: upload it under Configure Autograder, Zip file upload.",
    )
    gb.add_argument(
        "--assets",
        type=existing_folder,
        required=True,
        help="the course's exercise folder (decorations.obj, textures/, cubemaps/)",
    )
    gb.add_argument("--rubric", type=existing_file, help=RUBRIC_HELP + "; travels in the zip")
    gb.add_argument("--exercise", help="another week of the course: file.py:NAME (its folder travels in the zip)")
    gb.add_argument(
        "--out", type=Path, default=Path("autograder.zip"), help="the zip to write (default: ./autograder.zip)"
    )

    _grade_batch_parser(sub, qualities)


def _grade_batch_parser(sub: argparse._SubParsersAction, qualities: tuple[str, ...]) -> None:
    """``grade-batch``'s options."""
    b = sub.add_parser(
        "grade-batch",
        help="grade many submissions: one results.json each, a summary",
        description="Grade a class: one sandboxed child per hand-in; OUT gets a folder per student (results.json, "
        "report.html), summary.csv and summary.json, overview.html, similarity.csv (task regions that share much of "
        "their code), and a filled Moodle worksheet where one is given.",
        epilog=EXPORTS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    b.add_argument("roots", type=Path, nargs="+", metavar="ROOT", help="an export, a folder of hand-ins, or a hand-in")
    b.add_argument("--out", type=Path, required=True, help="output folder (a re-run keeps what is graded already)")
    b.add_argument("--jobs", type=int, default=2, help="hand-ins graded at once, each its own child (default 2)")
    b.add_argument("--force", action="store_true", help="re-grade submissions already graded")
    _grading_options(b, qualities)
    b.add_argument(
        "--moodle-worksheet",
        type=existing_file,
        help="Moodle's grading worksheet (CSV, as Moodle or Excel writes it): writes OUT/moodle_worksheet.csv with "
        "Grade (scaled to its Maximum Grade) and Feedback comments filled; a student with no submission keeps an "
        "empty grade",
    )
    b.add_argument(
        "--compare-with", type=Path, metavar="OLD_OUT", help="an earlier run's --out: list whose score changed, and why"
    )
    b.add_argument(
        "--similar-to",
        type=reference_folder,
        action="append",
        default=[],
        metavar="FOLDER",
        help="also compare every task region with the hand-ins of FOLDER (the published solutions, last year's "
        "class; an export or a folder of hand-ins); repeatable. The class is always compared with itself: "
        "OUT/similarity.csv and the overview's \"Similar hand-ins\" (no grade depends on them)",
    )
    b.add_argument(
        "--similarity-threshold",
        type=percent,
        metavar="PERCENT",
        help="list pairs of task regions this much alike or more (default 40, measured: docs/grading.md; a task "
        "with under 10 hand-ins, too few to weigh by rarity, from 85 on)",
    )
    b.add_argument(
        "--no-similarity",
        action="store_true",
        help="skip the similarity pass (no similarity.csv, no \"Similar hand-ins\")",
    )
    b.add_argument("--no-overview", action="store_true", help="skip overview.html (and the renders it shows)")
    b.add_argument(
        "--cold",
        action="store_true",
        help="start a new interpreter per submission "
        "(default: fork each sandboxed child from a warm server that has imported vc10)",
    )


def options(args: argparse.Namespace) -> GradingOptions:
    """The grading options of ``grade`` and ``grade-batch``'s command line (the rubric they name
    is read once, by :func:`vc10.grading.platforms.autograde.prepare`)."""
    from vc10.grading.options import GradingOptions

    return GradingOptions(
        exercise=args.exercise,
        assets=args.assets,
        rubric=args.rubric,
        quality=args.quality,
        user=args.user,
        cache=not args.no_cache,
        webgl=getattr(args, "webgl", None),
    )


def grade(args: argparse.Namespace) -> int:
    """``vc10 grade``: one submission, sandboxed; results.json whatever happens. Its sandboxed
    child is ``args.prestart`` where ``vc10.cli`` started it before parsing (it imports the
    grader meanwhile), else one started here; the ``with`` block that made it owns it."""
    prestart: Prestart | None = getattr(args, "prestart", None)
    with nullcontext(prestart) if prestart is not None else Prestart() as child:
        return _grade(args, child)


def _grade(args: argparse.Namespace, prestart: Prestart) -> int:
    from vc10.grading.sandbox.stopping import Stopped, stop_on_signals, stopped_outcome

    res: dict | None = None
    try:
        with stop_on_signals():  # a stop kills the child and still writes results.json ("stopped")
            from vc10.grading.platforms.autograde import ChildRun, grade_submission, prepare

            grading = prepare(options(args))
            graded = grade_submission(
                args.submission,
                args.out,
                grading,
                ChildRun(prestart=prestart),
                report=args.report,
                student=_student(args.metadata),
            )
            code, res = graded.code, graded.results
    except Stopped as stop:
        from vc10.grading.platforms import gradescope
        from vc10.grading.platforms.results_json import to_results

        if res is None:  # stopped before grade_submission could write it
            stopped = stopped_outcome(stop.signum)
            res, code = to_results(stopped, {}, 0.0)
            gradescope.write_json_atomic(args.out, res)
        print(f"vc10: stopped ({stop}); wrote {args.out}", file=sys.stderr)
        return 128 + stop.signum
    return _said(args, res, code)


def _said(args: argparse.Namespace, res: dict, code: int) -> int:
    """What ``vc10 grade`` prints of the results.json it wrote; its exit code."""
    status = res.get("extra_data", {}).get("status")
    if status != "graded":
        print(f"vc10: {res['output']}", file=sys.stderr)
    if res.get("extra_data", {}).get("graders_fault"):  # no score to print: the grader's set-up or error
        print(f"not graded ({status}); wrote {args.out}")
        return code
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

    from vc10.grading.classroom.batch import BatchOptions, SimilarityOptions
    from vc10.grading.classroom.batch import grade_batch as run_batch

    if args.assets is None:
        say(
            sys.stderr,
            "vc10: WARNING: no --assets: the class is graded against vc10's own generated scene, not the course's "
            "assets, and its scores are not the course page's (pass --assets with the exercise folder)",
        )
    rows, code = run_batch(
        args.roots,
        args.out,
        BatchOptions(
            options(args),
            jobs=args.jobs,
            force=args.force,
            warm=not args.cold,
            moodle_worksheet=args.moodle_worksheet,
            compare_with=args.compare_with,
            overview=not args.no_overview,
            similarity=SimilarityOptions(tuple(args.similar_to), args.similarity_threshold, not args.no_similarity),
        ),
    )
    summary = json.loads((args.out / "summary.json").read_text())
    if args.compare_with is not None or args.moodle_worksheet is not None:
        from vc10.grading.classroom.batch import shown

        changes = summary.get("changes", [])
        for c in changes:
            who = shown(c["student"] or c["submission"])
            if c["old"] != c["new"]:
                print(f"{who}: {c['old']:g} -> {c['new']:g} ({c['delta']:+g}) {c['tests']}")
            if c.get("worksheet"):
                print(f"{who}: {c['worksheet']}")
        if args.compare_with is not None or changes:
            scores = sum(c["old"] != c["new"] for c in changes)
            print(f"{scores} changed scores; listed in {args.out / 'changes.csv'}")
    pairs = (summary.get("similarity") or {}).get("pairs") or []
    if pairs:
        print(f"{len(pairs)} pairs of similar task regions; listed in {args.out / 'similarity.csv'}")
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
