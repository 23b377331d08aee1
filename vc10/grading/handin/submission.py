"""Reading a submission: a shader module or file, a folder in the course's layout, or a zip.

Submissions are data: vc10 reads the GLSL out of them and never runs them as Python; of their
JavaScript only the main file is ever run, sandboxed, as the page runs it (``vc10.grading.checks.jsrun``). Zips are
checked member by member (absolute paths, ``..``, links, sizes, counts) before anything is
extracted, and no symbolic link in a folder is followed.
"""

from __future__ import annotations

import re
import stat
import zipfile
import zlib
from dataclasses import dataclass, replace
from pathlib import Path, PurePosixPath

from vc10.core.console import readable
from vc10.core.shaders import ShaderSource, load_shader
from vc10.errors import InputError, ShaderError
from vc10.exercise.lighting import LIGHTING
from vc10.exercise.model import Exercise
from vc10.grading.handin.javascript import find_main_js

SHADER_SUFFIXES = (".js", ".mjs", ".glsl", ".frag")
MAX_MEMBER_BYTES = 8 * 1024 * 1024
MAX_TOTAL_BYTES = 64 * 1024 * 1024
MAX_MEMBERS = 2000


class SubmissionError(InputError):
    """The submission cannot be read (its message says why, naming the file)."""


def check_zip(
    path: Path, max_members: int = MAX_MEMBERS, max_member: int = MAX_MEMBER_BYTES, max_total: int = MAX_TOTAL_BYTES
) -> list[zipfile.ZipInfo]:
    """Every member of a zip that may be extracted; raise on the first that may not (the limits
    are a submission's; a class's export has larger ones)."""
    MAX_MEMBERS, MAX_MEMBER_BYTES, MAX_TOTAL_BYTES = max_members, max_member, max_total  # noqa: N806
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise SubmissionError(f"{path}: not a readable zip file ({exc})") from None
    with zf:
        infos = zf.infolist()
    if len(infos) > MAX_MEMBERS:
        raise SubmissionError(f"{path}: {len(infos)} members, more than the {MAX_MEMBERS} allowed")
    total = 0
    for info in infos:
        name = info.filename
        pure = PurePosixPath(name.replace("\\", "/"))
        if pure.is_absolute() or name.startswith(("/", "\\")) or (len(name) > 1 and name[1] == ":"):
            raise SubmissionError(f"{path}: member {name!r} has an absolute path")
        if ".." in pure.parts:
            raise SubmissionError(f"{path}: member {name!r} climbs out of the archive with '..'")
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise SubmissionError(f"{path}: member {name!r} is a symbolic link")
        if info.file_size > MAX_MEMBER_BYTES:
            raise SubmissionError(f"{path}: member {name!r} is {info.file_size} bytes, more than {MAX_MEMBER_BYTES}")
        total += info.file_size
        if total > MAX_TOTAL_BYTES:
            raise SubmissionError(f"{path}: more than {MAX_TOTAL_BYTES} bytes once extracted")
    return infos


def extract_zip(path: Path, dest: Path, **limits: int) -> Path:
    """Extract a checked zip into ``dest`` (which must be empty or new); ``limits`` as :func:`check_zip`'s."""
    infos = check_zip(path, **limits)
    dest.mkdir(parents=True, exist_ok=True)
    try:
        _extract(path, infos, dest, limits.get("max_member", MAX_MEMBER_BYTES))
    except SubmissionError:
        raise
    except RuntimeError as exc:  # zipfile: "File ... is encrypted, password required"
        raise SubmissionError(f"{path}: cannot be extracted ({exc}); hand in an unencrypted zip") from None
    except (zipfile.BadZipFile, EOFError, zlib.error) as exc:
        raise SubmissionError(f"{path}: damaged or truncated zip ({exc})") from None
    except NotImplementedError as exc:
        raise SubmissionError(f"{path}: uses a compression method vc10 cannot read ({exc})") from None
    except (IsADirectoryError, NotADirectoryError, FileExistsError) as exc:
        raise SubmissionError(
            f"{path}: a member is both a file and a folder ({Path(exc.filename or '?').name})"
        ) from None
    except OSError as exc:
        raise SubmissionError(f"{path}: cannot be extracted ({exc.strerror or exc})") from None
    return dest


def member_name(info: zipfile.ZipInfo) -> str:
    """A member's name as its maker meant it: a zip without the UTF-8 flag (Info-ZIP's, Windows')
    has its names read as cp437 by zipfile; where those bytes are valid UTF-8, they are UTF-8
    (as Info-ZIP's unzip reads them), so ``Chloé`` is not ``Chlo├⌐``."""
    if info.flag_bits & 0x800:
        return info.filename
    try:
        return info.filename.encode("cp437").decode("utf-8")
    except (UnicodeEncodeError, UnicodeDecodeError):
        return info.filename


def _extract(path: Path, infos: list[zipfile.ZipInfo], dest: Path, max_member: int = MAX_MEMBER_BYTES) -> None:
    import os
    import time as _time

    with zipfile.ZipFile(path) as zf:
        for info in infos:
            target = dest.joinpath(*PurePosixPath(member_name(info).replace("\\", "/")).parts)
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, open(target, "wb") as out:
                remaining = max_member + 1
                while chunk := src.read(1 << 16):  # the header's size could lie: count the bytes
                    remaining -= len(chunk)
                    if remaining < 0:
                        raise SubmissionError(f"{path}: member {info.filename!r} is larger than it claims")
                    out.write(chunk)
            try:  # the member's own time: which of two copies holds the newest changes
                stamp = _time.mktime((*info.date_time, 0, 0, -1))
                os.utime(target, (stamp, stamp))
            except (OverflowError, ValueError, OSError):
                pass


def find_fragment_shader(folder: Path, exercise: Exercise = LIGHTING) -> Path:
    """The exercise's layout first (the course's ``shaders/fragmentShader.js``), then the same
    file name anywhere, then a lone shader file."""
    wanted = exercise.fragment_shader_file
    for candidate in (folder / wanted, folder / wanted.name):
        if candidate.is_symlink() or (candidate.exists() and not candidate.resolve().is_relative_to(folder.resolve())):
            raise SubmissionError(
                f"{candidate}: is (or lies behind) a symbolic link; vc10 reads only the submission's own files"
            )
        if candidate.is_file():
            return candidate
    named = sorted(p for p in folder.rglob(wanted.name) if p.is_file() and not p.is_symlink())
    if named:
        return choose_copy(folder, named, exercise)[0]
    shaders = sorted(
        p for p in folder.rglob("*") if p.suffix in (".frag", ".glsl") and p.is_file() and not p.is_symlink()
    )
    if len(shaders) == 1:
        return shaders[0]
    raise SubmissionError(f"{folder}: no {wanted} (nor a single .frag/.glsl file) found")


def _exercise_root(shader: Path, exercise: Exercise) -> Path:
    """The exercise folder a shader belongs to (``x/shaders/fragmentShader.js`` -> ``x``)."""
    depth = len(exercise.fragment_shader_file.parts)
    return shader.parents[depth - 1] if len(shader.parents) >= depth else shader.parent


def choose_copy(folder: Path, shaders: list[Path], exercise: Exercise = LIGHTING) -> tuple[Path, str]:
    """One of several copies of the exercise in a hand-in, by a documented rule: the copies that
    hold both files (the shader and the main JavaScript file) first, then the newest changes (the
    latest modification time of the two), then the shorter path. Returns the shader and a note
    naming the copy graded and the ones ignored ("" when there was one)."""
    if len(shaders) == 1:
        return shaders[0], ""

    def rank(p: Path) -> tuple:
        root = _exercise_root(p, exercise)
        js = find_main_js(root, exercise.javascript) if exercise.javascript is not None else None
        newest = max([p.stat().st_mtime] + ([js.stat().st_mtime] if js else []))
        return (js is not None, newest, -len(p.parts), str(p))

    ordered = sorted(shaders, key=rank, reverse=True)
    rel = lambda p: _exercise_root(p, exercise).relative_to(folder).as_posix() or "."  # noqa: E731
    note = (
        f"This hand-in holds {len(shaders)} copies of the exercise: graded {rel(ordered[0])}/ (by vc10's rule: "
        f"the copy with both files, then the newest changes); ignored: {', '.join(rel(p) + '/' for p in ordered[1:])}"
    )
    return ordered[0], note


@dataclass(frozen=True)
class Submission:
    """What a student handed in: the fragment shader and, for a folder or zip of the exercise,
    the main JavaScript file (None when absent)."""

    fragment: ShaderSource
    javascript: Path | None = None
    javascript_label: str = ""
    notes: tuple[str, ...] = ()  # what the student should know about how the hand-in was read


def _relabel(source: ShaderSource, label: str) -> ShaderSource:
    return replace(source, label=label)


MOODLE_FOLDER = re.compile(r"^(?P<name>.+)_(?P<id>\d+)_assign(?:submission|feedback)_\w+?_?$")
"""A student's folder in Moodle's "Download all submissions": Moodle's name, not the student's."""


def shown_root(path: Path) -> str:
    """How a hand-in's own files are named to the student: under the folder or zip they handed in
    (``alice/shaders/...``, ``exercise.zip/...``); a Moodle upload folder is Moodle's, so its loose
    files are named as the student uploaded them (``shaders/...``)."""
    name = path.resolve().name
    return "" if path.is_dir() and MOODLE_FOLDER.match(name) else f"{name}/"


def read_submission(path: str | Path, scratch: Path, exercise: Exercise = LIGHTING) -> Submission:
    """Any accepted form; zips are extracted under ``scratch``, and files inside a zip are named
    ``name.zip/member/path`` in every message, never by the scratch folder."""
    path = Path(path)
    if not path.exists():
        raise SubmissionError(f"{path}: no such file or folder")
    if path.is_dir() or path.suffix.lower() == ".zip":
        try:
            folder = path if path.is_dir() else extract_zip(path, scratch / "unzipped")
        except SubmissionError as exc:  # the zip named as the student knows it, not where the grader keeps it
            raise SubmissionError(readable(str(exc).replace(str(path), path.name, 1))) from None
        # named from the submission itself (alice/shaders/fragmentShader.js), never by where the
        # grader keeps it: the student reads these names
        root_name = shown_root(path)
        inner = _inner_zip(folder, exercise)
        if inner is not None:  # a zip inside the zip handed in: opened once, with the same limits
            root_name += f"{inner.relative_to(folder).as_posix()}/"
            try:
                folder = extract_zip(inner, scratch / "unzipped-inner")
            except SubmissionError as exc:
                raise SubmissionError(readable(str(exc).replace(str(inner), root_name.rstrip("/"), 1))) from None
        shown = lambda p: readable(f"{root_name}{p.relative_to(folder).as_posix()}")  # noqa: E731
        try:
            frag = find_fragment_shader(folder, exercise)
            named = sorted(
                p for p in folder.rglob(exercise.fragment_shader_file.name) if p.is_file() and not p.is_symlink()
            )
            frag, note = choose_copy(folder, named, exercise) if len(named) > 1 else (frag, "")
            # the main JavaScript file of the copy graded, before any other in the hand-in
            root = _exercise_root(frag, exercise) if frag.name == exercise.fragment_shader_file.name else folder
            js = (
                (find_main_js(root, exercise.javascript) or find_main_js(folder, exercise.javascript))
                if exercise.javascript is not None
                else None
            )
            if js is not None and not js.is_relative_to(root):
                note = (note + "; " if note else "") + f"the main JavaScript file was taken from {shown(js)}"
            shader = load_shader(frag)
        except (SubmissionError, ShaderError) as exc:  # named from the submission, never the scratch folder
            raise type(exc)(_submission_names(str(exc), folder, path)) from None
        return Submission(_relabel(shader, shown(frag)), js, shown(js) if js else "", (note,) if note else ())
    if path.suffix.lower() in SHADER_SUFFIXES:
        return Submission(_relabel(load_shader(path), readable(path.name)))
    raise SubmissionError(f"{path}: not a shader (.js, .glsl, .frag), a folder or a .zip")


def _inner_zip(folder: Path, exercise: Exercise) -> Path | None:
    """The one zip of a hand-in that holds no shader of its own (a zip of the exercise folder,
    zipped again): the hand-in is that zip's contents."""
    files = [p for p in folder.rglob("*") if p.is_file() and not p.is_symlink()]
    zips = [p for p in files if p.suffix.lower() == ".zip"]
    shaders = [p for p in files if p.suffix.lower() in SHADER_SUFFIXES or p.name == exercise.fragment_shader_file.name]
    return zips[0] if len(zips) == 1 and not shaders else None


def _submission_names(message: str, folder: Path, path: Path) -> str:
    """``message`` with the grader's own paths (the scratch folder a zip was extracted to, the
    absolute path of a folder) made the submission's: ``student.zip/...``, ``alice/...``."""
    root = shown_root(path)
    for where in {str(folder.resolve()), str(folder)}:
        message = message.replace(where + "/", root).replace(where, root.rstrip("/") or "your upload")
    return readable(message)


def load_submission(path: str | Path, scratch: Path) -> ShaderSource:
    """The student's fragment shader from any accepted form (see :func:`read_submission`)."""
    return read_submission(path, scratch).fragment
