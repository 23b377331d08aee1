"""The comparison commands of the CLI (``vc10 compare``, ``vc10 refs``): what they print and the
exit code; ``vc10.cli`` parses their arguments. Each imports what it uses."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from typing import Any

from vc10.compare.tolerance import Tolerance
from vc10.errors import InputError


def parse_tolerance(text: str) -> Tolerance:
    try:
        return Tolerance.parse(text)
    except ValueError as exc:
        raise InputError(f"--tolerance: {exc}") from None


def compare_frames(args: argparse.Namespace) -> int:
    """``vc10 compare``: two frames, their figures and verdict; 0 match, 1 mismatch, 2 sizes differ."""
    from vc10.compare.artifacts import clear_artifacts, write_artifacts
    from vc10.compare.metrics import compare
    from vc10.compare.report import ReportCase, write_report
    from vc10.core.images import load_frame, load_rgba

    expected, obtained = load_frame(args.expected), load_frame(args.obtained)
    mask = None
    if args.mask:
        mask = load_rgba(args.mask)[..., :3].max(axis=-1) > 0
        if args.invert_mask:
            mask = ~mask
    tol = parse_tolerance(args.tolerance)
    if mask is not None and mask.shape != expected.shape[:2]:
        raise InputError(
            f"{args.mask}: mask is {mask.shape[1]}x{mask.shape[0]}, "
            f"{args.expected} is {expected.shape[1]}x{expected.shape[0]}"
        )
    result = compare(expected, obtained, tol, mask=mask, flip=args.flip)
    name = args.obtained.stem
    if args.artifacts:
        if result.passed:
            clear_artifacts(args.artifacts, name)
        else:
            write_artifacts(args.artifacts, name, expected, obtained)
    if args.report:
        write_report(
            args.report,
            [ReportCase(name, "pass" if result.passed else "fail", result.summary(), result, expected, obtained)],
        )
    if args.json:
        print(json.dumps(result.as_dict(), indent=2))
    else:
        print(f"{args.obtained} against {args.expected}: {result.summary()}")
    if not result.size_ok:
        return 2
    return 0 if result.passed else 1


def refs(args: argparse.Namespace, open_browser: Callable[[], Any]) -> int:
    """``vc10 refs list|update|check``: the reference images and their check against vc10's
    renders. ``open_browser`` starts the Chromium renderer of ``--backend chromium`` (a later
    stage's: the CLI hands it in)."""
    from vc10.compare import references
    from vc10.compare.artifacts import clear_artifacts, write_artifacts
    from vc10.compare.report import ReportCase, write_report
    from vc10.core.context import context_info, create_context
    from vc10.core.presets import render_options
    from vc10.core.render import Renderer

    if args.refs_command == "list":
        for name, case in references.CASES.items():
            print(f"{name}  t={case.time:g} aa={case.options.aa} format={case.options.format}")
        return 0
    ctx = create_context()
    try:
        renderer = Renderer(ctx)
        if args.refs_command == "update":
            override = render_options(args.quality) if args.quality else None
            if args.backend == "chromium":
                with open_browser() as browser:
                    written = references.update(
                        renderer, context_info(ctx), args.names, options=override, browser=browser
                    )
            else:
                written = references.update(renderer, context_info(ctx), args.names, options=override)
            for path in written:
                print(f"wrote {path}")
            renderer.release()
            return 0
        frames: dict[str, tuple] = {}

        def keep(name, expected, obtained, comp) -> None:
            frames[name] = (expected, obtained)
            if args.artifacts:
                if comp.passed:
                    clear_artifacts(args.artifacts, name)
                else:
                    write_artifacts(args.artifacts, name, expected, obtained)

        results = references.check(renderer, args.names, on_compared=keep)
        if args.assets:
            results += references.check_browser(renderer, args.assets, on_compared=keep)
        renderer.release()
    finally:
        ctx.release()
    print(references.table(results))
    if args.report:
        write_report(
            args.report,
            [ReportCase(r.name, r.status, r.detail, r.comparison, *frames.get(r.name, (None, None))) for r in results],
            title="vc10 refs check",
        )
        print(f"wrote {args.report}")
    return 0 if all(r.ok for r in results) else 1
