"""jsdom as one script with V8's code cache, so that the tangent test's Node child starts in a third of the CPU.

Each grade of a hand-in with its main JavaScript file starts Node twice (the student's page, and
the solution's region in the student's page: ``vc10.grading.checks.tangents``), and each Node
spent about 0.45 s of CPU resolving and compiling jsdom's 600-odd files and 0.1 s building the
DOM: about 1 s of CPU a hand-in, most of a batch's Node time. Here, once per machine and
installed jsdom, esbuild bundles the installed jsdom into one CommonJS script (jsdom's code,
unchanged, but for the one path jsdom asks ``require.resolve`` for, written in as the path it
resolves to), and a run of ``jsdomload.mjs`` with the child's V8 flags loads it, builds the
page's DOM and writes V8's code cache of every function compiled by then. The child (Node under
its permission model: it may read both files, never write them) loads the script with that cache
(``jsdomload.mjs``); V8 takes the cache only if it was made by its own version with the same
flags for a source of the same length, and compiles afresh otherwise: it does not check the
source's content, so the files are trusted as the folder is (only vc10's parent writes them). Measured (docs/performance.md): a child's
start 0.75 -> 0.22 s of CPU.

Both files are vc10's (made here, in the grading parent, from no student's input) and lie in vc10's
disk cache under ``node/``, keyed by the Node binary's version, the installed packages' lock
(``node_modules/.package-lock.json``) and this module's own inputs; without the disk cache
(``--no-cache``), without esbuild, or where a step fails, the child loads jsdom as npm installed
it, as before.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

LOADER = Path(__file__).with_name("jsdomload.mjs")
INDEX_HTML = Path(__file__).with_name("index.html")
BUNDLE_RSS_MB = 32  # Node at rest holds 119-147 MB with the bundle, 115-121 MB without (measured)
NODE_HEAP_MB = 384  # the page's heap: jsdom and its DOM (about 60 MB) and the student's file
NODE_FLAGS = ("--experimental-vm-modules", "--no-warnings", f"--max-old-space-size={NODE_HEAP_MB}")  # the child's
_RESOLVED = 'require.resolve("./xhr-sync-worker.js")'  # jsdom's one path of its own; XMLHttpRequest's sync worker
_ESBUILD = (  # node -e _ESBUILD ESBUILD_PACKAGE ENTRY OUT: jsdom's files as one CommonJS script
    "require(process.argv[1]).buildSync({entryPoints: [process.argv[2]], outfile: process.argv[3],"
    " bundle: true, platform: 'node', format: 'cjs', external: ['./xhr-sync-worker.js'], logLevel: 'error'})"
)


@dataclass(frozen=True)
class PageBundle:
    """jsdom's bundle and V8's code cache for it, as the child reads them."""

    script: Path
    code_cache: Path


def node_versions(node: str) -> str:
    """``node``'s own version and its V8's ("v26.15.1 14.1.146.11"; "" where it is no program
    that runs): what picks the page's Node (``modulepage.node_path``) and keys a code cache, V8's
    own, from one start of it, remembered per process and account (a child that runs as the
    sandbox's account asks again: a Node the grader can run may not be one that account can).
    Only an answer is remembered: a start that failed (a full process table) is tried again by
    the next caller, so a fork server's failure is not every child's. A busy machine can take
    seconds to start it: the limit is generous, and a timeout is raised."""
    try:
        return _versions(node, os.geteuid())
    except _NoAnswer:
        return ""


class _NoAnswer(Exception):
    """``node`` did not run or said nothing (never remembered: lru_cache keeps no exception)."""


@functools.lru_cache(maxsize=8)
def _versions(node: str, _euid: int) -> str:
    run = [node, "-p", "process.version + ' ' + process.versions.v8"]
    try:
        done = subprocess.run(run, capture_output=True, text=True, timeout=120)
    except OSError:
        raise _NoAnswer from None
    if done.returncode != 0 or not done.stdout.strip():
        raise _NoAnswer
    return done.stdout.strip()


def _folder(cache_root: Path, node: str, npm: Path) -> Path:
    """Where the bundle for this Node and these installed packages lies."""
    h = hashlib.sha256(f"{node_versions(node)}\0{node}\0{npm.resolve()}".encode())  # the bundle names npm's files
    for part in (npm / ".package-lock.json", npm / "jsdom" / "package.json", LOADER, Path(__file__)):
        h.update(b"\0" + (part.read_bytes() if part.is_file() else b"-"))
    h.update(" ".join(NODE_FLAGS).encode())
    return cache_root / "node" / h.hexdigest()[:24]


def find_bundle(cache_root: Path | None, node: str, npm: Path) -> PageBundle | None:
    """The bundle made for this Node and these packages, if it is made."""
    if cache_root is None:
        return None
    try:
        folder = _folder(cache_root, node, npm)
        found = PageBundle(folder / "jsdom.cjs", folder / "jsdom.v8")
        # readable by this account too: a sandbox account (--user) that cannot enter the cache
        # loads npm's jsdom, it does not fail the grade
        ok = all(p.is_file() and os.access(p, os.R_OK) for p in (found.script, found.code_cache))
    except (OSError, subprocess.SubprocessError):
        return None
    return found if ok else None


def ensure_bundle(cache_root: Path, node: str, npm: Path) -> str:
    """The bundle for the page's child of ``node`` and the npm folder ``npm``
    (:func:`make_bundle`), once per machine: "" where it is made, else why not. A failure of the
    packages (no esbuild, esbuild or V8 refusing) is kept beside it (``failed.txt``), so that
    every later grade does not try again, the child then loading npm's jsdom; a disk error or a
    time-out (a busy machine) is not kept, and the next grade tries again."""
    try:
        folder = _folder(cache_root, node, npm)
        failed = folder.with_name(folder.name + ".failed.txt")
        if failed.is_file():
            return failed.read_text(encoding="utf-8")
        made, why = make_bundle(cache_root, node, npm)
        if made is None:
            failed.parent.mkdir(parents=True, exist_ok=True)
            failed.write_text(why, encoding="utf-8")
        return why
    except (OSError, subprocess.SubprocessError) as exc:
        return f"jsdom's bundle was not made: {exc}"


def make_bundle(cache_root: Path, node: str, npm: Path, timeout_s: float = 300.0) -> tuple[PageBundle | None, str]:
    """:func:`find_bundle`'s files, made where they are not: the bundle, or None and why not (the
    child then loads npm's jsdom: slower, the same code)."""
    found = find_bundle(cache_root, node, npm)
    if found is not None:
        return found, ""
    if not (npm / "esbuild" / "package.json").is_file():
        return None, f"no esbuild in {npm} (npm ci installs it)"
    folder = _folder(cache_root, node, npm)
    folder.parent.mkdir(parents=True, exist_ok=True)
    os.chmod(folder.parent, 0o755)  # whatever the umask: the sandbox's account reads below it
    tmp = Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=folder.parent))
    try:
        entry = tmp / "entry.cjs"
        entry.write_text(f"module.exports = require({json.dumps(str(npm / 'jsdom'))});\n", encoding="utf-8")
        # esbuild's JavaScript API, run by the page's own Node: neither esbuild's install script
        # nor a `node` on the PATH is needed (vc10's own npm install runs no install script)
        run = [node, "-e", _ESBUILD, str(npm / "esbuild"), str(entry), str(tmp / "jsdom.cjs")]
        built = subprocess.run(run, capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL)
        if built.returncode != 0:
            return None, f"esbuild failed: {built.stderr.strip()[-500:]}"
        text = (tmp / "jsdom.cjs").read_text(encoding="utf-8")
        if text.count(_RESOLVED) != 1:
            return None, f"jsdom's bundle asks require.resolve for other paths than {_RESOLVED}: not bundled"
        worker = npm / "jsdom" / "lib" / "jsdom" / "living" / "xhr" / "xhr-sync-worker.js"
        (tmp / "jsdom.cjs").write_text(text.replace(_RESOLVED, json.dumps(str(worker))), encoding="utf-8")
        made = [
            node,
            *NODE_FLAGS,
            str(LOADER),
            str(npm),
            str(tmp / "jsdom.cjs"),
            str(tmp / "jsdom.v8"),
            str(INDEX_HTML),
        ]
        cached = subprocess.run(made, capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL)
        if cached.returncode != 0 or not (tmp / "jsdom.v8").is_file():
            return None, f"V8's code cache for jsdom's bundle was not made: {cached.stderr.strip()[-500:]}"
        entry.unlink()
        for name in ("jsdom.cjs", "jsdom.v8"):
            os.chmod(tmp / name, 0o644)  # the sandbox's account reads them
        os.chmod(tmp, 0o755)
        try:
            tmp.rename(folder)  # whole, or not at all; another process may have made it meanwhile
        except OSError:
            pass
    finally:  # a disk error or a time-out is raised (ensure_bundle keeps no reason for it)
        shutil.rmtree(tmp, ignore_errors=True)
    found = find_bundle(cache_root, node, npm)
    return (found, "") if found is not None else (None, f"jsdom's bundle was not made in {folder}")
